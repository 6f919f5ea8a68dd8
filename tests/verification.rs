//! Verification against the theory: a closed-form solution with a contact event, the penalty
//! approximation theorem in the sup norm, energy decay and tangential detachment along every
//! scene at the paper's Δt, and reproducibility across runs and thread counts; the closed form in
//! space (`space`).

mod space;

use crate::common::flight::{closed_form, drive, start, unit_disk, END};
use crate::common::points_scene;
use confine::physics::contact::EventKind;
use confine::physics::geometry::{BoundaryQuery, Domain};
use confine::physics::integrator::Method;
use confine::physics::observer::{Frame, Observer, ObserverError, Summary};
use confine::physics::simulation;
use confine::physics::Vec2;
use confine::scene::catalog;
use confine::scene::{Overrides, Scene};

fn scene(
    domain: Domain,
    start: Vec<Vec2>,
    drive: Vec2,
    method: Method,
    dt: f64,
    t_end: f64,
) -> Scene {
    points_scene(
        "verification",
        domain,
        start,
        Some(drive),
        method,
        dt,
        t_end,
    )
}

/// Positions at every step, and the steps taken.
#[derive(Default)]
struct Trajectory {
    states: Vec<Vec<Vec2>>,
    steps: u64,
}

impl Observer for Trajectory {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        self.states.push(frame.current.iter().collect());
        Ok(())
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.steps = summary.steps;
        Ok(())
    }
}

fn trajectory(scene: &Scene) -> Trajectory {
    let mut t = Trajectory::default();
    simulation::run(&scene.setup, &mut t).unwrap();
    t
}

fn sci(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format!("{v:.3e}")).collect();
    format!("[{}]", parts.join(", "))
}

/// Slope of log(error) against log(steps) between the first and the last measurement.
fn order(steps: &[f64], errors: &[f64]) -> f64 {
    let k = steps.len() - 1;
    (errors[0] / errors[k]).ln() / (steps[k] / steps[0]).ln()
}

/// Errors at the halving steps `dts` that fall with order one, and at least nearly halve with
/// every halving of Δt: no stall at the contact.
fn assert_order_one_through_the_contact(label: &str, dts: &[f64], errors: &[f64]) {
    let steps: Vec<f64> = dts.iter().map(|dt| 1.0 / dt).collect();
    let observed = order(&steps, errors);
    eprintln!("{label}; errors {}; order {observed:.3}", sci(errors));
    assert!((0.9..1.15).contains(&observed), "{label}: {observed}");
    for w in errors.windows(2) {
        assert!(w[1] < 0.6 * w[0], "{label}: {errors:?}");
    }
}

// ---- Analytic sliding with a contact event inside a step (`common::flight`). ---------------

/// Error at t = END against the closed form, and the steps taken.
fn analytic_error(method: Method, dt: f64) -> (f64, u64) {
    let scene = scene(unit_disk(), vec![start()], drive(), method, dt, END);
    let run = trajectory(&scene);
    let end = run.states.last().unwrap()[0];
    ((end - closed_form(END).1).norm(), run.steps)
}

#[test]
fn every_integrator_converges_with_order_one_to_the_closed_form_through_a_contact() {
    let (contact, _) = closed_form(0.0);
    let dts = [1.0 / 20.0, 1.0 / 40.0, 1.0 / 80.0, 1.0 / 160.0, 1.0 / 320.0];
    // The contact falls inside a step for every Δt of the sequence, not on a step boundary.
    for dt in dts {
        let phase = (contact / dt).fract();
        assert!((0.05..0.95).contains(&phase), "Δt {dt}: phase {phase}");
    }
    // Penalty with k Δt ≫ 1: its exact relaxation lands on ∂Ω, the k → ∞ limit.
    let methods = [
        Method::Rk4Projection,
        Method::ProjectedEuler,
        Method::Penalty { k: 1e9 },
    ];
    for method in methods {
        let errors: Vec<f64> = dts.iter().map(|&dt| analytic_error(method, dt).0).collect();
        let label = format!("{}: contact at t* = {contact:.4}", method.name());
        assert_order_one_through_the_contact(&label, &dts, &errors);
    }
    // The adaptive method chooses its own steps: its error against the number of steps taken.
    let (mut steps, mut errors) = (Vec::new(), Vec::new());
    for tolerance in [1e-4, 1e-5, 1e-6] {
        let (error, taken) = analytic_error(Method::Adaptive { tolerance }, 0.1);
        steps.push(taken as f64);
        errors.push(error);
    }
    let observed = order(&steps, &errors);
    eprintln!(
        "adaptive: steps {steps:?}; errors {}; order {observed:.3}",
        sci(&errors)
    );
    assert!((0.85..1.3).contains(&observed), "adaptive {observed}");
}

// ---- The approximation theorem (end of Section 2): X^k → X uniformly on [0, T]. ------------

#[test]
fn penalty_solutions_converge_uniformly_to_the_projected_one_like_one_over_k() {
    // Four interacting particles in the dumbbell, driven into the wall of its right lobe and
    // along it towards the neck: they attach, slide along the curved wall and some leave it.
    let domain = catalog::load("dumbbell")
        .unwrap()
        .into_scene(&Overrides::default())
        .unwrap()
        .setup
        .domain;
    let start = vec![
        Vec2::new(0.5, 0.1),
        Vec2::new(0.6, -0.1),
        Vec2::new(0.4, -0.2),
        Vec2::new(0.7, 0.2),
    ];
    let drive = Vec2::new(0.4, 1.0);
    let (dt, t_end) = (1e-4, 1.5);
    let projected = trajectory(&scene(
        domain.clone(),
        start.clone(),
        drive,
        Method::Rk4Projection,
        dt,
        t_end,
    ));
    let contacts = projected
        .states
        .iter()
        .filter(|s| s.iter().any(|p| domain.signed_distance(*p) > -1e-10))
        .count();
    assert!(
        contacts > projected.states.len() / 2,
        "particles on ∂Ω in only {contacts} of {} steps",
        projected.states.len()
    );
    let ks = [10.0, 100.0, 1000.0];
    let distances: Vec<f64> = ks
        .iter()
        .map(|&k| {
            let penalty = trajectory(&scene(
                domain.clone(),
                start.clone(),
                drive,
                Method::Penalty { k },
                dt,
                t_end,
            ));
            assert_eq!(penalty.states.len(), projected.states.len());
            penalty
                .states
                .iter()
                .zip(&projected.states)
                .flat_map(|(a, b)| a.iter().zip(b).map(|(p, q)| (p - q).norm()))
                .fold(0.0, f64::max)
        })
        .collect();
    let rates: Vec<f64> = distances
        .windows(2)
        .map(|w| (w[0] / w[1]).log10())
        .collect();
    eprintln!(
        "sup-norm distance to the projected solution for k = {ks:?}: {}; rates {rates:.3?}",
        sci(&distances)
    );
    for rate in &rates {
        assert!((0.8..1.2).contains(rate), "rate {rate} ({distances:?})");
    }
}

// ---- Energy decay (Prop. 3.2) and tangential detachment (Prop. 2.5) along every scene. ------

#[derive(Default)]
struct EnergyAndEvents {
    rises: Vec<(u64, f64)>,
    attaches: usize,
    detach_angles: Vec<f64>,
    first_detach: Option<f64>,
    energy: Vec<f64>,
}

impl Observer for EnergyAndEvents {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        if let Some(change) = frame.energy_change.filter(|_| frame.energy_rose) {
            self.rises.push((frame.step, change / frame.energy.abs()));
        }
        self.energy.push(frame.energy);
        for event in frame.contacts.events() {
            match event.kind {
                EventKind::Attach => self.attaches += 1,
                EventKind::Detach { angle_degrees, .. } => {
                    self.first_detach.get_or_insert(frame.time);
                    self.detach_angles.push(angle_degrees);
                }
            }
        }
        Ok(())
    }
}

fn scene_run(name: &str, overrides: Overrides) -> EnergyAndEvents {
    let scene = catalog::load(name)
        .unwrap()
        .into_scene(&Overrides {
            log_every: Some(u64::MAX),
            ..overrides
        })
        .unwrap();
    let mut observed = EnergyAndEvents::default();
    simulation::run(&scene.setup, &mut observed).unwrap();
    observed
}

fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted[sorted.len() / 2]
}

#[test]
fn energy_never_rises_in_any_scene_at_the_papers_time_step_through_attach_and_detach_events() {
    // (scene, n, t_end, detach events expected): the paper's Δt of each scene; horizons that
    // contain the first attach events, and for the non-convex domains the first detaches.
    let cases: [(&str, usize, f64, bool); 6] = [
        ("circle-case1", 3000, 20.0, false),
        ("circle-case2", 3000, 20.0, false),
        ("dumbbell", 3000, 100.0, true),
        ("channel", 900, 300.0, false),
        ("channel-bump", 900, 1000.0, true),
        ("channel-horseshoe", 900, 1400.0, true),
    ];
    for (name, n, t_end, detaches) in cases {
        let run = scene_run(
            name,
            Overrides {
                n: Some(n),
                t_end: Some(t_end),
                ..Default::default()
            },
        );
        let e = &run.energy;
        eprintln!(
            "{name}: n = {n}, t ≤ {t_end}: E {:.6} → {:.6}, {} attaches, {} detaches (first at t = {:?}, median angle {:.3}°), energy rises {:?}",
            e[0],
            e[e.len() - 1],
            run.attaches,
            run.detach_angles.len(),
            run.first_detach,
            if run.detach_angles.is_empty() { f64::NAN } else { median(&run.detach_angles) },
            run.rises
        );
        assert!(run.rises.is_empty(), "{name}: E rose: {:?}", run.rises);
        assert!(e[e.len() - 1] < e[0], "{name}: no decay");
        assert!(run.attaches > 0, "{name}: nothing reached the wall");
        if detaches {
            assert!(
                !run.detach_angles.is_empty(),
                "{name}: nothing left the wall"
            );
        } else if name.starts_with("circle") {
            // Strictly convex: nothing leaves the wall (the footnote of Section 4.1).
            assert!(
                run.detach_angles.is_empty(),
                "{name}: {:?}",
                run.detach_angles
            );
        }
    }
}

#[test]
fn detachment_in_the_bump_channel_is_tangential_within_a_tolerance_that_shrinks_with_dt() {
    // Prop. 2.5: a particle leaves ∂Ω with F·ν = 0, i.e. tangentially. The explicit step leaves
    // at an angle of about one step's turn of the wall; halving Δt should halve it.
    let (mut medians, mut largest) = (Vec::new(), Vec::new());
    for dt in [0.5, 0.25] {
        let run = scene_run(
            "channel-bump",
            Overrides {
                dt: Some(dt),
                t_end: Some(1000.0),
                ..Default::default()
            },
        );
        assert!(
            run.detach_angles.len() >= 5,
            "Δt {dt}: {:?}",
            run.detach_angles
        );
        medians.push(median(&run.detach_angles));
        largest.push(run.detach_angles.iter().cloned().fold(0.0, f64::max));
        eprintln!(
            "channel-bump Δt = {dt}: {} detaches, median angle {:.3}°, largest {:.3}°",
            run.detach_angles.len(),
            medians.last().unwrap(),
            largest.last().unwrap()
        );
    }
    assert!(largest[0] < 1.0, "{largest:?}");
    assert!(medians[1] < 0.8 * medians[0], "{medians:?}");
    assert!(largest[1] < 0.8 * largest[0], "{largest:?}");
}

// ---- Uniqueness in practice. --------------------------------------------------------------

fn final_state(name: &str, threads: usize) -> (Vec<Vec2>, Vec<f64>) {
    let scene = catalog::load(name)
        .unwrap()
        .into_scene(&Overrides {
            n: Some(400),
            t_end: Some(40.0),
            log_every: Some(u64::MAX),
            ..Default::default()
        })
        .unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut energy = EnergyAndEvents::default();
        let mut trajectory = Trajectory::default();
        simulation::run(&scene.setup, (&mut energy, &mut trajectory)).unwrap();
        (trajectory.states.pop().unwrap(), energy.energy)
    })
}

#[test]
fn runs_of_one_seed_are_bit_identical_and_one_and_two_threads_agree() {
    for name in ["circle-case2", "channel-horseshoe"] {
        let (a, ea) = final_state(name, 2);
        let (b, eb) = final_state(name, 2);
        let bits = |v: &[Vec2]| -> Vec<(u64, u64)> {
            v.iter().map(|p| (p.x.to_bits(), p.y.to_bits())).collect()
        };
        assert_eq!(bits(&a), bits(&b), "{name}: two runs differ");
        assert_eq!(
            ea.iter().map(|e| e.to_bits()).collect::<Vec<_>>(),
            eb.iter().map(|e| e.to_bits()).collect::<Vec<_>>()
        );
        let (c, ec) = final_state(name, 1);
        let position_gap = a
            .iter()
            .zip(&c)
            .map(|(p, q)| (p - q).norm())
            .fold(0.0, f64::max);
        let energy_gap = ea
            .iter()
            .zip(&ec)
            .map(|(x, y)| (x - y).abs() / x.abs())
            .fold(0.0, f64::max);
        eprintln!("{name}: 1 vs 2 threads: positions {position_gap:.1e}, energy {energy_gap:.1e}");
        assert!(position_gap <= 1e-12, "{name}: {position_gap}");
        assert!(energy_gap <= 1e-13, "{name}: {energy_gap}");
    }
}
