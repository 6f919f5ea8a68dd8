use crate::common::points_scene;
use confine::physics::contact::{ContactState, EventKind};
use confine::physics::geometry::{BoundaryQuery, Contour, Domain, Role};
use confine::physics::integrator::Method;
use confine::physics::observer::{Frame, Observer, ObserverError};
use confine::physics::simulation;
use confine::physics::Vec2;
use confine::scene::catalog;
use confine::scene::{Overrides, Scene};

/// One particle (no pairs, so the drive is the whole force) in `domain`.
fn lone_particle(domain: Domain, start: Vec2, drive: Vec2, dt: f64, t_end: f64) -> Scene {
    let mut scene = points_scene(
        "lone particle",
        domain,
        vec![start],
        Some(drive),
        Method::Rk4Projection,
        dt,
        t_end,
    );
    scene.setup.run.log_every = 1;
    scene
}

/// Per step: the particle's position, state, F·ν at its nearest wall point, and the events.
#[derive(Default)]
struct History {
    positions: Vec<Vec2>,
    states: Vec<ContactState>,
    pushes: Vec<f64>,
    events: Vec<(u64, EventKind)>,
}

struct Recorder<'a> {
    domain: &'a Domain,
    history: History,
}

impl Observer for Recorder<'_> {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        let p = frame.positions.expect("every step").get(0);
        let normal = self.domain.nearest(p).normal;
        self.history.positions.push(p);
        self.history.states.push(frame.contacts.states()[0]);
        self.history.pushes.push(frame.forces.get(0).dot(&normal));
        for event in frame.contacts.events() {
            self.history.events.push((frame.step, event.kind));
        }
        Ok(())
    }
}

fn history(scene: &Scene) -> History {
    let mut recorder = Recorder {
        domain: &scene.setup.domain,
        history: History::default(),
    };
    simulation::run(&scene.setup, &mut recorder).unwrap();
    recorder.history
}

#[test]
fn a_driven_particle_attaches_once_then_slides_with_states_matching_f_dot_nu() {
    let disk = Domain::new(vec![(Contour::circle(Vec2::zeros(), 1.0), Role::Outer)]).unwrap();
    let drive = Vec2::new(1.0, 0.5);
    let scene = lone_particle(disk, Vec2::new(-0.5, -0.5), drive, 0.05, 10.0);
    let h = history(&scene);
    assert_eq!(h.events.len(), 1, "{:?}", h.events);
    let (attach_step, kind) = h.events[0];
    assert_eq!(kind, EventKind::Attach);
    for (k, state) in h.states.iter().enumerate() {
        if (k as u64) < attach_step {
            assert_eq!(*state, ContactState::Interior, "step {k}");
        } else {
            // On the circle the constant drive always points outward: it slides.
            assert_eq!(*state, ContactState::Sliding, "step {k}");
            assert!(h.pushes[k] > 0.0);
        }
    }
    // It slides towards the point where the drive is normal to the wall, monotonically.
    let target = drive.normalize();
    let gaps: Vec<f64> = h.positions[attach_step as usize..]
        .iter()
        .map(|p| (p - target).norm())
        .collect();
    assert!(gaps.windows(2).all(|w| w[1] <= w[0] + 1e-12), "{gaps:?}");
    assert!(
        gaps[0] > 0.1 && *gaps.last().unwrap() < 1e-3,
        "{} -> {}",
        gaps[0],
        gaps.last().unwrap()
    );
}

/// Angle of the detach event of a particle driven along +x over a round obstacle.
fn detach_angle(dt: f64) -> f64 {
    let domain = Domain::new(vec![
        (Contour::circle(Vec2::zeros(), 3.0), Role::Outer),
        (Contour::circle(Vec2::zeros(), 0.5), Role::Hole),
    ])
    .unwrap();
    let scene = lone_particle(domain, Vec2::new(-1.5, 0.1), Vec2::new(1.0, 0.0), dt, 2.5);
    let h = history(&scene);
    let kinds: Vec<EventKind> = h.events.iter().map(|e| e.1).collect();
    assert_eq!(kinds.len(), 2, "{kinds:?}");
    assert_eq!(kinds[0], EventKind::Attach);
    // While on the obstacle the drive presses into it until the very top, where F·ν = 0.
    let on_wall: Vec<usize> = (0..h.states.len())
        .filter(|&k| h.states[k].on_wall())
        .collect();
    for &k in &on_wall {
        let state = h.states[k];
        assert_eq!(
            state == ContactState::Sliding,
            h.pushes[k] > 0.0,
            "step {k}"
        );
    }
    let left_from = h.positions[*on_wall.last().unwrap()];
    assert!(
        left_from.x.abs() < 2.0 * dt && left_from.y > 0.49,
        "left from {left_from}"
    );
    match kinds[1] {
        EventKind::Detach { angle_degrees, .. } => angle_degrees,
        other => panic!("expected a detach, got {other:?}"),
    }
}

#[test]
fn a_particle_leaves_a_round_obstacle_tangentially_within_o_dt() {
    // Prop. 2.5: detachment is tangential; the discrete step deviates by about one step's turn
    // of the wall, Δt |F| / R radians.
    let coarse = detach_angle(0.05);
    let fine = detach_angle(0.0125);
    assert!(
        coarse < 2.0 * (0.05f64 / 0.5).to_degrees(),
        "coarse {coarse}°"
    );
    assert!(fine < 2.0 * (0.0125f64 / 0.5).to_degrees(), "fine {fine}°");
    assert!(fine < coarse, "{fine}° vs {coarse}°");
}

#[test]
fn energy_rises_at_dt_3_and_not_at_dt_0_5_on_circle_case2() {
    // The paper's Figure 6 (top right): Δt = 3 shows energy peaks, Δt = 0.5 does not.
    struct Rises(Vec<u64>);
    impl Observer for Rises {
        fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
            if frame.energy_rose {
                self.0.push(frame.step);
            }
            Ok(())
        }
    }
    let mut counts = Vec::new();
    for dt in [3.0, 0.5] {
        let scene = catalog::load("circle-case2")
            .unwrap()
            .into_scene(&Overrides {
                dt: Some(dt),
                t_end: Some(60.0),
                log_every: Some(1000),
                ..Default::default()
            })
            .unwrap();
        let mut rises = Rises(Vec::new());
        simulation::run(&scene.setup, &mut rises).unwrap();
        counts.push(rises.0.len());
    }
    assert!(counts[0] > 0, "no energy rise at Δt = 3");
    assert_eq!(counts[1], 0, "energy rose at Δt = 0.5");
}
