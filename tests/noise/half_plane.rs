//! Reflected Brownian motion on the flat wall x₂ = 0, started at height y₀ = 0.5, to t = 1 at
//! T = 0.5 (σ = √(2T) = 1): E[x₂(t)] in closed form without force and under the force (0, −1)
//! towards the wall, and each scheme's weak order on them from 200 000 realisations (the
//! particles of one run, which do not interact).

use super::{
    after, copies, fitted_order, half_plane, independent, mean_and_error, normal_cdf, stochastic,
};
use confine::physics::interaction::{Drive, Field};
use confine::physics::Vec2;

const Y0: f64 = 0.5;
const TEMPERATURE: f64 = 0.5;
const REALISATIONS: usize = 200_000;

/// E|y₀ + σ√t Z| with `spread` = σ√t: without force reflected Brownian motion is |B| in law
/// (the method of images).
fn images_mean(y0: f64, spread: f64) -> f64 {
    let u = y0 / spread;
    spread * (2.0 / std::f64::consts::PI).sqrt() * (-0.5 * u * u).exp()
        + y0 * (1.0 - 2.0 * normal_cdf(-u))
}

/// E[Y_t] of reflected Brownian motion with drift μ and variance σ² from y₀, by Simpson's rule
/// on Harrison's law P(Y_t ≤ z) = Φ((z − y₀ − μt)/(σ√t)) − e^{2μz/σ²} Φ((−z − y₀ − μt)/(σ√t)).
fn drifted_mean(y0: f64, mu: f64, sigma: f64, t: f64) -> f64 {
    let s = sigma * t.sqrt();
    let above = |z: f64| {
        1.0 - normal_cdf((z - y0 - mu * t) / s)
            + (2.0 * mu * z / (sigma * sigma)).exp() * normal_cdf((-z - y0 - mu * t) / s)
    };
    let (top, steps) = (y0 + 12.0 * s, 6000);
    let h = top / steps as f64;
    (0..steps)
        .map(|k| {
            let a = k as f64 * h;
            h / 6.0 * (above(a) + 4.0 * above(a + 0.5 * h) + above(a + h))
        })
        .sum()
}

/// The two experiments: no force, and the force (0, −g) with g = 1 towards the wall.
fn experiments() -> [(&'static str, Vec2, f64); 2] {
    let sigma = (2.0 * TEMPERATURE).sqrt();
    [
        ("no force", Vec2::zeros(), images_mean(Y0, sigma)),
        (
            "force towards the wall",
            Vec2::new(0.0, -1.0),
            drifted_mean(Y0, -1.0, sigma, 1.0),
        ),
    ]
}

/// The bias of E[x₂(1)] and its standard error at each Δt.
fn biases(name: &str, force: Vec2, exact: f64, dts: &[f64]) -> Vec<(f64, f64)> {
    let domain = half_plane();
    let energy = independent(vec![Field::Drive(Drive::constant(force, 1.0))]);
    let start = copies(Vec2::new(0.0, Y0), REALISATIONS);
    dts.iter()
        .map(|&dt| {
            let steps = (1.0 / dt).round() as usize;
            let end = after(
                stochastic(name),
                &domain,
                &energy,
                &start,
                (TEMPERATURE, 11),
                dt,
                steps,
            );
            assert!(
                end.y.iter().all(|&y| y >= 0.0),
                "{name}: a particle left the half-plane"
            );
            let (mean, error) = mean_and_error(end.y.iter().copied());
            eprintln!(
                "{name}, Δt = {dt}: E[x₂(1)] bias {:+.5} ± {:.5} (95 %)",
                mean - exact,
                1.96 * error
            );
            (mean - exact, error)
        })
        .collect()
}

/// The fitted weak order, after checking that every bias is at least 4 standard errors.
fn order(name: &str, what: &str, dts: &[f64], measured: &[(f64, f64)]) -> f64 {
    for (dt, (bias, error)) in dts.iter().zip(measured) {
        assert!(
            bias.abs() > 4.0 * error,
            "{name}, {what}: at Δt = {dt} the bias {bias:.2e} is not resolved by the standard error {error:.2e}"
        );
    }
    let biases: Vec<f64> = measured.iter().map(|m| m.0).collect();
    let order = fitted_order(dts, &biases);
    eprintln!("{name}, {what}: weak order {order:.3}");
    order
}

#[test]
fn the_closed_forms_agree_with_each_other_and_with_free_motion() {
    // Harrison's law without drift is the method of images.
    let sigma = (2.0 * TEMPERATURE).sqrt();
    assert!((drifted_mean(Y0, 0.0, sigma, 1.0) - images_mean(Y0, sigma)).abs() < 1e-10);
    // Far from the wall the wall does not matter: E = y₀ + μt.
    assert!((drifted_mean(20.0, -1.0, sigma, 1.0) - 19.0).abs() < 1e-9);
    assert!((images_mean(20.0, sigma) - 20.0).abs() < 1e-12);
}

#[test]
fn projected_euler_maruyama_is_of_weak_order_one_half_at_the_wall() {
    let dts = [1.0 / 4.0, 1.0 / 16.0, 1.0 / 64.0, 1.0 / 256.0];
    for (what, force, exact) in experiments() {
        let measured = biases("em-projected", force, exact, &dts);
        // Projection loses the local time's overshoot: the particle sits too low.
        assert!(measured.iter().all(|(bias, _)| *bias < 0.0));
        let order = order("em-projected", what, &dts, &measured);
        assert!((0.35..0.65).contains(&order), "{what}: order {order}");
    }
}

#[test]
fn the_symmetrized_scheme_is_of_weak_order_one_and_exact_without_force() {
    let dts = [1.0 / 4.0, 1.0 / 16.0, 1.0 / 64.0];
    let [free, drifted] = experiments();
    // Without force the mirror is the image of the method of images: exact in law.
    for (dt, (bias, error)) in dts
        .iter()
        .zip(biases("em-symmetrized", free.1, free.2, &dts))
    {
        assert!(
            bias.abs() < 3.5 * error,
            "Δt = {dt}: bias {bias:.2e} ± {error:.1e}"
        );
    }
    let measured = biases("em-symmetrized", drifted.1, drifted.2, &dts);
    let order = order("em-symmetrized", drifted.0, &dts, &measured);
    assert!((0.8..1.25).contains(&order), "order {order}");
}

#[test]
fn the_half_space_step_is_exact_on_the_flat_wall_with_and_without_force() {
    let dts = [1.0 / 4.0, 1.0 / 16.0];
    for (what, force, exact) in experiments() {
        for (dt, (bias, error)) in dts.iter().zip(biases("em-half-space", force, exact, &dts)) {
            assert!(
                bias.abs() < 3.5 * error,
                "{what}, Δt = {dt}: bias {bias:.2e} ± {error:.1e}"
            );
        }
    }
}
