use crate::common::points_scene;
use confine::physics::geometry::{Contour, Domain, Role};
use confine::physics::integrator::Method;
use confine::physics::observer::{Frame, Observer, ObserverError, Summary};
use confine::physics::simulation;
use confine::physics::Vec2;
use confine::scene::Scene;

fn scene(
    domain: Domain,
    start: Vec<Vec2>,
    drive: Option<Vec2>,
    method: Method,
    dt: f64,
    t_end: f64,
) -> Scene {
    points_scene("convergence", domain, start, drive, method, dt, t_end)
}

/// Final positions and the number of steps taken.
struct End(Vec<Vec2>, u64);

impl Observer for End {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        if let Some(pos) = frame.positions {
            self.0 = pos.iter().collect();
        }
        Ok(())
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.1 = summary.steps;
        Ok(())
    }
}

fn run(scene: &Scene) -> (Vec<Vec2>, u64) {
    let mut end = End(Vec::new(), 0);
    simulation::run(&scene.setup, &mut end).unwrap();
    (end.0, end.1)
}

fn max_error(a: &[Vec2], b: &[Vec2]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max)
}

/// Observed order from errors at step counts: the slope of log(error) against log(steps).
fn order(steps: &[f64], errors: &[f64]) -> f64 {
    let k = steps.len() - 1;
    (errors[0] / errors[k]).ln() / (steps[k] / steps[0]).ln()
}

// ---- A smooth interior problem: three particles far from the wall of a large disk. ----------

fn interior(method: Method, steps: usize) -> (Vec<Vec2>, u64) {
    let domain = Domain::new(vec![(Contour::circle(Vec2::zeros(), 10.0), Role::Outer)]).unwrap();
    let start = vec![
        Vec2::new(-0.3, 0.0),
        Vec2::new(0.3, 0.1),
        Vec2::new(0.0, 0.4),
    ];
    run(&scene(domain, start, None, method, 2.0 / steps as f64, 2.0))
}

fn interior_order(method: Method, step_counts: [usize; 3]) -> f64 {
    let reference = interior(Method::Rk4Projection, 8192).0;
    let errors: Vec<f64> = step_counts
        .iter()
        .map(|&s| max_error(&interior(method, s).0, &reference))
        .collect();
    order(&step_counts.map(|s| s as f64), &errors)
}

#[test]
fn interior_orders_rk4_4_euler_1_penalty_4() {
    let rk4 = interior_order(Method::Rk4Projection, [32, 64, 128]);
    let euler = interior_order(Method::ProjectedEuler, [256, 512, 1024]);
    let penalty = interior_order(Method::Penalty { k: 100.0 }, [32, 64, 128]);
    eprintln!("interior orders: rk4 {rk4:.3}, euler {euler:.3}, penalty {penalty:.3}");
    assert!((3.7..4.3).contains(&rk4), "rk4 {rk4}");
    assert!((0.9..1.1).contains(&euler), "euler {euler}");
    assert!((3.7..4.3).contains(&penalty), "penalty {penalty}");
}

#[test]
fn adaptive_error_falls_like_steps_to_the_third_in_the_interior() {
    let reference = interior(Method::Rk4Projection, 8192).0;
    let (mut steps, mut errors) = (Vec::new(), Vec::new());
    for tolerance in [1e-6, 1e-8] {
        let (end, taken) = interior(Method::Adaptive { tolerance }, 4);
        steps.push(taken as f64);
        errors.push(max_error(&end, &reference));
    }
    let observed = order(&steps, &errors);
    eprintln!("adaptive interior: steps {steps:?}, errors {errors:?}, order {observed:.3}");
    assert!((2.5..3.6).contains(&observed), "order {observed}");
}

// ---- Sliding: one particle on the unit circle pushed by a constant force F = (1, 0). --------
// On ∂Ω its angle solves θ' = −|F| sin(θ − θ_F), so tan(θ/2) = tan(θ₀/2) e^{−t}.

const THETA0: f64 = 1.5;

fn sliding_exact(t: f64) -> Vec2 {
    let theta = 2.0 * ((THETA0 / 2.0).tan() * (-t).exp()).atan();
    Vec2::new(theta.cos(), theta.sin())
}

fn sliding(method: Method, dt: f64) -> (Vec<Vec2>, u64) {
    let domain = Domain::new(vec![(Contour::circle(Vec2::zeros(), 1.0), Role::Outer)]).unwrap();
    // Inside by round-off: the first step puts it on the circle.
    let start = vec![(1.0 - 1e-13) * Vec2::new(THETA0.cos(), THETA0.sin())];
    run(&scene(
        domain,
        start,
        Some(Vec2::new(1.0, 0.0)),
        method,
        dt,
        1.0,
    ))
}

fn sliding_order(method: Method) -> f64 {
    let dts = [1.0 / 64.0, 1.0 / 128.0, 1.0 / 256.0];
    let errors: Vec<f64> = dts
        .iter()
        .map(|&dt| (sliding(method, dt).0[0] - sliding_exact(1.0)).norm())
        .collect();
    order(&dts.map(|dt| 1.0 / dt), &errors)
}

#[test]
fn sliding_orders_of_the_projection_schemes_are_one() {
    let rk4 = sliding_order(Method::Rk4Projection);
    let euler = sliding_order(Method::ProjectedEuler);
    eprintln!("sliding orders: rk4 {rk4:.3}, euler {euler:.3}");
    assert!((0.9..1.15).contains(&rk4), "rk4 {rk4}");
    assert!((0.9..1.15).contains(&euler), "euler {euler}");
}

#[test]
fn penalty_is_second_order_for_fixed_k_and_approaches_the_projected_flow_as_k_grows() {
    // Order against its own fine-step solution at k = 20 (k Δt ≤ 0.3: the stiff regime is
    // resolved, so the splitting's order shows).
    let k = 20.0;
    let reference = sliding(Method::Penalty { k }, 1.0 / 8192.0).0[0];
    let dts = [1.0 / 64.0, 1.0 / 128.0, 1.0 / 256.0];
    let errors: Vec<f64> = dts
        .iter()
        .map(|&dt| (sliding(Method::Penalty { k }, dt).0[0] - reference).norm())
        .collect();
    let observed = order(&dts.map(|dt| 1.0 / dt), &errors);
    eprintln!("penalty order at k = {k}: {observed:.3} ({errors:?})");
    assert!((1.8..2.3).contains(&observed), "order {observed}");
    // The approximation theorem: X^k → X as k → ∞ (here at the end time, Δt small).
    let distances: Vec<f64> = [10.0, 100.0, 1000.0]
        .iter()
        .map(|&k| (sliding(Method::Penalty { k }, 1.0 / 4096.0).0[0] - sliding_exact(1.0)).norm())
        .collect();
    eprintln!("penalty distance to the projected solution for k = 10, 100, 1000: {distances:?}");
    assert!(
        distances[0] > distances[1] && distances[1] > distances[2],
        "{distances:?}"
    );
    assert!(distances[2] < 1e-3, "{distances:?}");
}

#[test]
fn adaptive_sliding_error_falls_with_its_tolerance() {
    let (mut steps, mut errors) = (Vec::new(), Vec::new());
    for tolerance in [1e-5, 1e-7] {
        let (end, taken) = sliding(Method::Adaptive { tolerance }, 0.1);
        steps.push(taken as f64);
        errors.push((end[0] - sliding_exact(1.0)).norm());
    }
    let observed = order(&steps, &errors);
    eprintln!("adaptive sliding: steps {steps:?}, errors {errors:?}, order {observed:.3}");
    assert!((0.8..1.3).contains(&observed), "order {observed}");
}
