//! Stationary laws of the reflected dynamics, tested on independent samples (the particles of a
//! run without interaction, or independent chains): the barometric law in the channel, uniform
//! densities in the disk and the dumbbell, and the Gibbs law of two interacting particles.

use super::{after, catalogue_domain, copies, independent, stochastic, unit_disk};
use crate::common::statistics::{kolmogorov_smirnov, ks_critical};
use confine::physics::energy::Energy;
use confine::physics::geometry::{BoundaryQuery, Domain};
use confine::physics::interaction::{Drive, Field};
use confine::physics::{Positions, Vec2};
use rayon::prelude::*;

/// Pearson's χ² of `counts` against `expected`, and the critical value of χ² at significance
/// 1 % for its degrees of freedom (Wilson–Hilferty).
fn chi_square(counts: &[f64], expected: &[f64]) -> (f64, f64) {
    let statistic = counts
        .iter()
        .zip(expected)
        .map(|(c, e)| (c - e).powi(2) / e)
        .sum();
    let dof = (counts.len() - 1) as f64;
    let z = 2.326;
    let critical = dof * (1.0 - 2.0 / (9.0 * dof) + z * (2.0 / (9.0 * dof)).sqrt()).powi(3);
    (statistic, critical)
}

/// The channel 0 < x₂ < 1.2 of the paper's Section 4.3.
fn channel() -> Domain {
    catalogue_domain("channel")
}

const G: f64 = 1.0;
const BAROMETRIC_T: f64 = 0.25;

/// Heights after t = 5 under the force (0, −g) from x₂ = 0.6: 5 relaxation times of the
/// drift across the channel, and 80 of diffusion over the scale T/g.
fn barometric_heights(name: &str, dt: f64, n: usize) -> Vec<f64> {
    let energy = independent(vec![Field::Drive(Drive::constant(Vec2::new(0.0, -G), 1.0))]);
    let end = after(
        stochastic(name),
        &channel(),
        &energy,
        &copies(Vec2::new(0.0, 0.6), n),
        (BAROMETRIC_T, 5),
        dt,
        (5.0 / dt).round() as usize,
    );
    end.y
}

#[test]
fn a_constant_force_towards_the_floor_gives_the_barometric_law() {
    // exp(−g y/T) on [0, 1.2], normalised.
    let cdf = |y: f64| {
        let rate = G / BAROMETRIC_T;
        (1.0 - (-rate * y.clamp(0.0, 1.2)).exp()) / (1.0 - (-rate * 1.2).exp())
    };
    let n = 20_000;
    let critical = ks_critical(n);
    for (name, dt) in [("em-half-space", 0.01), ("em-symmetrized", 0.001)] {
        let d = kolmogorov_smirnov(barometric_heights(name, dt, n), cdf);
        eprintln!("{name}, Δt = {dt}: KS distance {d:.4} (critical at 1 %: {critical:.4})");
        assert!(d < critical, "{name}: KS distance {d} ≥ {critical}");
    }
    // Projection puts an atom on the floor, of the mass the KS distance then measures.
    let heights = barometric_heights("em-projected", 0.0025, n);
    let atom = heights.iter().filter(|&&y| y <= 1e-12).count() as f64 / n as f64;
    let d = kolmogorov_smirnov(heights, cdf);
    eprintln!("em-projected, Δt = 0.0025: KS distance {d:.4}, atom on the floor {atom:.4}");
    assert!(d > 4.0 * critical && (d - atom).abs() < critical);
}

#[test]
fn the_time_on_the_wall_vanishes_as_the_step_shrinks() {
    let n = 20_000;
    let on_floor =
        |heights: &[f64]| heights.iter().filter(|&&y| y <= 1e-12).count() as f64 / n as f64;
    // Projection: a fraction ~√Δt of the particles near the wall sits on it, halving as Δt
    // falls by 4.
    let fractions: Vec<f64> = [0.04, 0.01, 0.0025]
        .iter()
        .map(|&dt| on_floor(&barometric_heights("em-projected", dt, n)))
        .collect();
    eprintln!("fraction on the floor with em-projected at Δt = 0.04, 0.01, 0.0025: {fractions:?}");
    for pair in fractions.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((1.6..2.4).contains(&ratio), "{fractions:?}");
    }
    // The mirror never leaves a particle on the wall: a reflecting wall, not a sticky one.
    for name in ["em-symmetrized", "em-half-space"] {
        assert_eq!(on_floor(&barometric_heights(name, 0.01, n)), 0.0, "{name}");
    }
}

/// `n` points uniform in Ω by rejection from its bounding box (a fixed seed).
fn uniform_in(domain: &Domain, n: usize) -> Positions {
    let (lo, hi) = domain.finite_bounding_box();
    let mut points = Vec::with_capacity(n);
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    while points.len() < n {
        let p = Vec2::new(lo.x + (hi.x - lo.x) * next(), lo.y + (hi.y - lo.y) * next());
        if domain.signed_distance(p) < 0.0 {
            points.push(p);
        }
    }
    Positions::new(&points)
}

/// χ² of the particles' cells of a `columns` × `rows` grid over Ω's box against the cells'
/// areas in Ω (from `uniform` reference points), cells with too little area pooled.
fn uniformity(domain: &Domain, particles: &Positions, columns: usize, rows: usize) -> (f64, f64) {
    let (lo, hi) = domain.finite_bounding_box();
    let cell = |p: Vec2| {
        let c = (((p.x - lo.x) / (hi.x - lo.x)) * columns as f64)
            .floor()
            .clamp(0.0, columns as f64 - 1.0);
        let r = (((p.y - lo.y) / (hi.y - lo.y)) * rows as f64)
            .floor()
            .clamp(0.0, rows as f64 - 1.0);
        r as usize * columns + c as usize
    };
    let reference = uniform_in(domain, 2_000_000);
    let mut area = vec![0.0; columns * rows];
    for p in reference.iter() {
        area[cell(p)] += 1.0 / reference.len() as f64;
    }
    let mut counts = vec![0.0; columns * rows];
    for p in particles.iter() {
        counts[cell(p)] += 1.0;
    }
    let n = particles.len() as f64;
    // Cells expecting fewer than 20 particles are pooled into one.
    let (mut observed, mut expected, mut pooled) = (Vec::new(), Vec::new(), (0.0, 0.0));
    for (c, a) in counts.iter().zip(&area) {
        if a * n < 20.0 {
            pooled = (pooled.0 + c, pooled.1 + a * n);
        } else {
            observed.push(*c);
            expected.push(a * n);
        }
    }
    if pooled.1 > 0.0 {
        observed.push(pooled.0);
        expected.push(pooled.1);
    }
    chi_square(&observed, &expected)
}

#[test]
fn free_diffusion_fills_the_disk_and_the_dumbbell_uniformly() {
    let disk = unit_disk();
    let dumbbell = catalogue_domain("dumbbell");
    let n = 10_000;
    // From one point: in the disk 8 relaxation times 1/(T j'²₁₁); in the dumbbell the right
    // lobe's mass crosses the neck and fills the left one. The steps keep σ√Δt below the
    // dumbbell's fillet radius 0.05.
    for (what, domain, name, t_end, dt) in [
        ("disk", &disk, "em-half-space", 5.0, 0.005),
        ("dumbbell", &dumbbell, "em-symmetrized", 10.0, 0.002),
    ] {
        let end = after(
            stochastic(name),
            domain,
            &independent(Vec::new()),
            &copies(Vec2::new(0.5, 0.0), n),
            (0.5, 9),
            dt,
            (t_end / dt).round() as usize,
        );
        let (statistic, critical) = uniformity(domain, &end, 8, 8);
        eprintln!("{what}, {name}: χ² {statistic:.1} (critical at 1 %: {critical:.1})");
        assert!(statistic < critical, "{what}: χ² {statistic} ≥ {critical}");
    }
}

/// The energy of two particles at distance r.
fn pair_energy(energy: &Energy, r: f64) -> f64 {
    energy.energy(0.0, &Positions::new(&[Vec2::zeros(), Vec2::new(r, 0.0)]))
}

#[test]
fn two_particles_in_the_disk_follow_the_gibbs_law_of_their_distance() {
    let disk = unit_disk();
    let energy = Energy::default();
    let temperature = 0.25;
    // Under exp(−E/T) on the disk², the distance r has density ∝ 2πr A(r) exp(−E(r)/T), A(r)
    // the area of the lens of two unit disks r apart.
    let lens = |r: f64| 2.0 * (r / 2.0).acos() - 0.5 * r * (4.0 - r * r).sqrt();
    let gibbs = distribution_on(2.0, |r| {
        r * lens(r) * (-pair_energy(&energy, r) / temperature).exp()
    });
    // Independent chains, each sampled every 2.5 time units (about twice the distance's
    // correlation time) after a burn-in of 5.
    let (chains, samples_per_chain, dt) = (16, 250, 0.0025);
    let every = (2.5 / dt) as usize;
    let distances: Vec<f64> = (0..chains)
        .into_par_iter()
        .flat_map_iter(|chain| {
            let mut pos = Positions::new(&[Vec2::new(-0.3, 0.0), Vec2::new(0.3, 0.0)]);
            let method = stochastic("em-symmetrized");
            let mut stepper = confine::physics::integrator::Integrator::new(method, 2, dt)
                .with_noise(&[temperature; 2], 100 + chain, 0);
            let mut out = Vec::new();
            let burn_in = (5.0 / dt) as usize;
            for k in 0..burn_in + every * samples_per_chain {
                stepper.advance(&energy, &disk, k as f64 * dt, &mut pos, dt);
                if k >= burn_in && (k - burn_in).is_multiple_of(every) {
                    out.push((pos.get(0) - pos.get(1)).norm());
                }
            }
            out
        })
        .collect();
    let n = distances.len();
    let critical = ks_critical(n);
    let d = kolmogorov_smirnov(distances.clone(), &gibbs);
    eprintln!("Gibbs distance: KS {d:.4} (critical at 1 %: {critical:.4}) from {n} samples");
    assert!(d < critical, "KS {d} ≥ {critical}");
    // The interaction shows: against the law of two independent uniform points the same
    // samples are far off.
    let independent_points = distribution_on(2.0, |r| r * lens(r));
    let d = kolmogorov_smirnov(distances, &independent_points);
    assert!(d > 5.0 * critical, "KS against no interaction {d}");
}

/// The distribution function on [0, top] of the density ∝ `weight`, by Simpson's rule on a
/// grid of 20 000 intervals, interpolated linearly.
fn distribution_on(top: f64, weight: impl Fn(f64) -> f64) -> impl Fn(f64) -> f64 {
    let grid = 20_000;
    let h = top / grid as f64;
    let mut cumulative = vec![0.0; grid + 1];
    for k in 0..grid {
        let a = k as f64 * h;
        cumulative[k + 1] = cumulative[k]
            + h / 6.0
                * (weight(a.max(1e-12)) + 4.0 * weight(a + 0.5 * h) + weight((a + h).min(top)));
    }
    let total = cumulative[grid];
    move |r: f64| {
        let x = (r / h).clamp(0.0, grid as f64);
        let k = (x.floor() as usize).min(grid - 1);
        (cumulative[k] + (x - k as f64) * (cumulative[k + 1] - cumulative[k])) / total
    }
}
