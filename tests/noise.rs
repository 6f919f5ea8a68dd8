//! The dynamics with noise against exact statistics: reflected Brownian motion on a flat wall
//! (method of images, and Harrison's law with a drift), the barometric law, uniform stationary
//! densities, the Gibbs law of two interacting particles; seeds, threads and T → 0.

/// The noise through the binary: `--temperature`, `--ensemble`, the stochastic integrators.
mod cli;
/// `run_ensemble`: its realisations, its statistics, its failures.
mod ensemble;
/// Closed forms of reflected Brownian motion and the weak orders of the schemes on them.
mod half_plane;
/// Seeds, threads, the count of particles and T → 0.
mod reproducible;
/// Reflected Brownian motion in space: uniform in the ball and the torus.
mod space;
/// Stationary laws: barometric, uniform in the disk and the dumbbell, Gibbs for two particles.
mod stationary;

use confine::physics::energy::Energy;
use confine::physics::geometry::{BoundaryQuery, Contour, Domain, Role};
use confine::physics::integrator::{Integrator, Method};
use confine::physics::interaction::{Field, Interaction};
use confine::physics::{Positions, Vec2};
use confine::scene::{catalog, Overrides, SceneFile};

/// The three stochastic methods by name.
fn stochastic(name: &str) -> Method {
    Method::from_name(name, 0.0, 0.0).unwrap()
}

/// E with no interaction (strength 0, so that the pair sums are skipped) and these fields: the
/// n particles of a run are n independent realisations of one particle.
fn independent(fields: Vec<Field>) -> Energy {
    Energy {
        interaction: Interaction::without_pairs(),
        fields,
        ..Default::default()
    }
}

/// The domain of a scene file's boundary sections.
fn domain_of(boundary: &str) -> Domain {
    let text = format!(
        r#"
description = "a test domain"
[run]
n = 2
dt = 0.1
t_end = 1.0
{boundary}
[initial]
kind = "points"
positions = [[0.0, 0.5], [0.0, 0.6]]
[colour]
rule = "above"
height = 0.0
"#
    );
    SceneFile::parse(&text, "test")
        .unwrap()
        .into_scene(&Overrides::default())
        .unwrap()
        .setup
        .domain
}

/// The unit disk.
fn unit_disk() -> Domain {
    Domain::new(vec![(Contour::circle(Vec2::zeros(), 1.0), Role::Outer)]).unwrap()
}

/// The domain of a scene of the catalogue.
fn catalogue_domain(name: &str) -> Domain {
    catalog::load(name)
        .unwrap()
        .into_scene(&Overrides::default())
        .unwrap()
        .setup
        .domain
}

/// The half-plane x₂ > 0 (the channel's floor).
fn half_plane() -> Domain {
    domain_of(
        r#"
[[boundary]]
shape = "path"
role = "wall"
interior = "left"
ends = "infinite"
start = [-5.0, 0.0]
edges = [{ line_to = [10.0, 0.0] }]
"#,
    )
}

/// Where `start`'s particles are after `steps` steps of `dt` at temperature `temperature`,
/// checking after every step that all of them are in Ω̄ (to 1e-12, round-off on the wall).
fn after(
    method: Method,
    domain: &Domain,
    energy: &Energy,
    start: &Positions,
    (temperature, seed): (f64, u64),
    dt: f64,
    steps: usize,
) -> Positions {
    let n = start.len();
    let mut pos = start.clone();
    let mut stepper = Integrator::new(method, n, dt).with_noise(&vec![temperature; n], seed, 0);
    for k in 0..steps {
        stepper.advance(energy, domain, k as f64 * dt, &mut pos, dt);
        let outside = pos.iter().position(|p| domain.signed_distance(p) > 1e-12);
        assert!(
            outside.is_none(),
            "{}: step {k} left particle {outside:?} outside Ω̄",
            method.name()
        );
    }
    pos
}

/// `n` copies of point `p`.
fn copies(p: Vec2, n: usize) -> Positions {
    Positions::new(&vec![p; n])
}

/// Φ, the standard normal distribution function, by Simpson's rule on the density (error below
/// 1e-13 for |x| ≤ 12).
fn normal_cdf(x: f64) -> f64 {
    let steps = 4000;
    let h = x.abs().min(12.0) / steps as f64;
    let density = |t: f64| (-0.5 * t * t).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let integral: f64 = (0..steps)
        .map(|k| {
            let a = k as f64 * h;
            h / 6.0 * (density(a) + 4.0 * density(a + 0.5 * h) + density(a + h))
        })
        .sum();
    0.5 + integral.copysign(x)
}

/// Mean and standard error of `values`.
fn mean_and_error(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let values: Vec<f64> = values.collect();
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (variance / n).sqrt())
}

/// The least-squares slope of log |bias| against log Δt.
fn fitted_order(dts: &[f64], biases: &[f64]) -> f64 {
    let xs: Vec<f64> = dts.iter().map(|d| d.ln()).collect();
    let ys: Vec<f64> = biases.iter().map(|b| b.abs().ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}
