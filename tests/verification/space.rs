//! The closed form through a contact in space: one particle driven by a constant force into the
//! unit ball reaches the sphere and slides along the great circle in the plane of the force and
//! its start, where the planar closed form (`common::flight`) holds. Every integrator runs it
//! through the core written for any dimension.

use super::{assert_order_one_through_the_contact, order, sci};
use crate::common::flight::{closed_form, drive, start, unit_disk, END};
use confine::physics::contact::{ContactTracker, EventKind};
use confine::physics::energy::Energy;
use confine::physics::geometry::{BoundaryQuery, Contour, Domain, Domain3, Role, Solid, Sweep};
use confine::physics::integrator::{Integrator, Method};
use confine::physics::interaction::{Drive, Field};
use confine::physics::{Positions, Vec2, Vec3};

/// An orthonormal pair spanning a plane through the origin at an angle to every coordinate plane.
fn plane() -> (Vec3, Vec3) {
    (
        Vec3::new(1.0, 2.0, 2.0) / 3.0,
        Vec3::new(2.0, -2.0, 1.0) / 3.0,
    )
}

fn embed(p: Vec2) -> Vec3 {
    let (e1, e2) = plane();
    p.x * e1 + p.y * e2
}

fn ball() -> Domain3 {
    let section = Domain::new(vec![(Contour::circle(Vec2::zeros(), 1.0), Role::Outer)]).unwrap();
    Domain3::new(
        Solid::new(1, section, Sweep::about_x_axis()).unwrap(),
        Vec::new(),
    )
    .unwrap()
}

struct Flight {
    /// Distance to the closed form at t = END.
    error: f64,
    /// The times of the wall events the contact tracker reported, attach or detach.
    attached_at: Vec<f64>,
    detached_at: Vec<f64>,
    steps: u64,
    /// Largest distance from the plane of the force and the start over the steps.
    off_the_plane: f64,
    /// Largest signed distance to the sphere over the steps.
    outside: f64,
}

fn fly(method: Method, dt: f64) -> Flight {
    let domain = ball();
    let energy = Energy::<3>::with_fields(vec![Field::Drive(Drive::constant(embed(drive()), 1.0))]);
    let mut pos = Positions::new(&[embed(start())]);
    let mut integrator = Integrator::<3>::new(method, 1, dt);
    let (e1, e2) = plane();
    let normal = e1.cross(&e2);
    let mut contacts = ContactTracker::<3>::new();
    let mut flight = Flight {
        error: 0.0,
        attached_at: Vec::new(),
        detached_at: Vec::new(),
        steps: 0,
        off_the_plane: 0.0,
        outside: f64::NEG_INFINITY,
    };
    let mut force = Positions::<3>::zeros(1);
    energy.evaluate(0.0, &pos, &mut force, false);
    contacts.update(&domain, &pos, &force);
    let mut t = 0.0;
    let fixed = !method.chooses_its_steps();
    let count = (END / dt).round() as u64;
    while if fixed { flight.steps < count } else { t < END } {
        let step = if fixed { dt } else { (END - t).min(dt) };
        let report = integrator.advance(&energy, &domain, t, &mut pos, step);
        t = if fixed {
            (flight.steps + 1) as f64 * dt
        } else {
            t + report.dt
        };
        flight.steps += 1;
        let p = pos.get(0);
        flight.off_the_plane = flight.off_the_plane.max(p.dot(&normal).abs());
        flight.outside = flight.outside.max(domain.signed_distance(p));
        energy.evaluate(t, &pos, &mut force, false);
        contacts.update(&domain, &pos, &force);
        for event in contacts.events() {
            match event.kind {
                EventKind::Attach => flight.attached_at.push(t),
                EventKind::Detach { .. } => flight.detached_at.push(t),
            }
        }
    }
    flight.error = (pos.get(0) - embed(closed_form(END).1)).norm();
    flight
}

#[test]
fn a_particle_driven_into_the_ball_slides_along_a_great_circle_with_every_integrator() {
    let dts = [1.0 / 20.0, 1.0 / 40.0, 1.0 / 80.0, 1.0 / 160.0, 1.0 / 320.0];
    for method in [
        Method::Rk4Projection,
        Method::ProjectedEuler,
        Method::Penalty { k: 1e9 },
    ] {
        let flights: Vec<Flight> = dts.iter().map(|&dt| fly(method, dt)).collect();
        let errors: Vec<f64> = flights.iter().map(|f| f.error).collect();
        // As in the plane: order one through the contact, no stall at it.
        let label = format!("{} in the ball", method.name());
        assert_order_one_through_the_contact(&label, &dts, &errors);
        let contact = closed_form(0.0).0;
        for (f, dt) in flights.iter().zip(dts) {
            // One attach, at the first step past the contact time t*, and no detach: the drive
            // keeps the particle on the sphere.
            assert_eq!(
                f.attached_at.len(),
                1,
                "{}: {:?}",
                method.name(),
                f.attached_at
            );
            let at = f.attached_at[0];
            assert!(
                at >= contact && at < contact + dt + 1e-12,
                "{}: attach at {at}, t* = {contact}",
                method.name()
            );
            assert!(
                f.detached_at.is_empty(),
                "{}: {:?}",
                method.name(),
                f.detached_at
            );
            // The force and the sphere's normal stay in the plane: so does the particle, up to
            // the round-off of a projection per step (about 1e-17 each, over at most 320).
            assert!(
                f.off_the_plane < 1e-13,
                "{}: {:e} off the plane",
                method.name(),
                f.off_the_plane
            );
            assert!(
                f.outside <= 1e-15,
                "{}: {:e} outside",
                method.name(),
                f.outside
            );
        }
    }
    let (mut steps, mut errors) = (Vec::new(), Vec::new());
    for tolerance in [1e-4, 1e-5, 1e-6] {
        let flight = fly(Method::Adaptive { tolerance }, 0.1);
        assert!(flight.off_the_plane < 1e-13 && flight.outside <= 1e-15);
        steps.push(flight.steps as f64);
        errors.push(flight.error);
    }
    let observed = order(&steps, &errors);
    eprintln!(
        "adaptive in the ball: steps {steps:?}; errors {}; order {observed:.3}",
        sci(&errors)
    );
    assert!((0.85..1.3).contains(&observed), "adaptive {observed}");
    // The event-driven reference locates the contact and slides at its own order.
    let (mut steps, mut errors) = (Vec::new(), Vec::new());
    for tolerance in [1e-6, 1e-8, 1e-10] {
        let flight = fly(Method::EventDriven { tolerance }, 0.1);
        assert!(flight.off_the_plane < 1e-13 && flight.outside <= 1e-15);
        steps.push(flight.steps as f64);
        errors.push(flight.error);
    }
    eprintln!(
        "event in the ball: steps {steps:?}; errors {}",
        sci(&errors)
    );
    assert!(errors[2] < 1e-10, "event: {errors:?}");
}

/// The planar run of the same method, for comparison: where it ends.
fn fly_in_the_plane(method: Method, dt: f64) -> Vec2 {
    let domain = unit_disk();
    let energy = Energy::with_fields(vec![Field::Drive(Drive::constant(drive(), 1.0))]);
    let mut pos = Positions::new(&[start()]);
    let mut integrator = Integrator::new(method, 1, dt);
    for k in 0..(END / dt).round() as u64 {
        integrator.advance(&energy, &domain, k as f64 * dt, &mut pos, dt);
    }
    pos.get(0)
}

#[test]
fn the_run_in_space_is_the_planar_run_turned_into_the_plane_of_the_motion() {
    for method in [Method::Rk4Projection, Method::ProjectedEuler] {
        for dt in [1.0 / 20.0, 1.0 / 320.0] {
            let mut pos = Positions::new(&[embed(start())]);
            let energy =
                Energy::<3>::with_fields(vec![Field::Drive(Drive::constant(embed(drive()), 1.0))]);
            let mut integrator = Integrator::<3>::new(method, 1, dt);
            for k in 0..(END / dt).round() as u64 {
                integrator.advance(&energy, &ball(), k as f64 * dt, &mut pos, dt);
            }
            let planar = embed(fly_in_the_plane(method, dt));
            assert!(
                (pos.get(0) - planar).norm() < 1e-13,
                "{} at Δt {dt}: {} in space, {planar} in the plane",
                method.name(),
                pos.get(0)
            );
        }
    }
}
