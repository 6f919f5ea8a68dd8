//! Throughput of the force evaluation, for `confine bench`: every pair kernel against the naive
//! double loop, every interaction law against the paper's, and the fast summations against the
//! direct sum, measured in the same run so that the ratios are meaningful on a noisy machine.

use crate::physics::energy::{naive_energy_and_forces, Energy};
use crate::physics::interaction::{Interaction, Law, COULOMB};
use crate::physics::pairs::{
    all_pairs, target_sums, tree, Kernel, KernelChoice, PairPlan, PairSums, Summation, TargetSums,
};
use crate::physics::vectors::{Positions, Vec2, Vector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::time::{Duration, Instant};

pub mod space;

pub use space::uniform_ball;

/// One row of the table: a kernel at one n.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The kernel, in words.
    pub method: String,
    /// Particles.
    pub n: usize,
    /// Seconds per evaluation of all forces and the energy.
    pub seconds: f64,
    /// Ordered pair interactions per second, n(n−1)/seconds.
    pub pairs_per_second: f64,
    /// Largest force error relative to the largest force, against the naive loop.
    pub max_relative_error: f64,
}

/// n points uniform in the unit disk.
pub fn uniform_disk(n: usize, seed: u64) -> Positions {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let points: Vec<Vec2> = (0..n)
        .map(|_| loop {
            let p = Vec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            if p.norm() < 1.0 {
                break p;
            }
        })
        .collect();
    Positions::new(&points)
}

/// Repeats `f` until `budget` has passed (at least twice) and returns the best time per call.
fn best_time(budget: Duration, mut f: impl FnMut()) -> f64 {
    let started = Instant::now();
    let mut best = f64::INFINITY;
    let mut calls = 0;
    while calls < 2 || started.elapsed() < budget {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed().as_secs_f64());
        calls += 1;
    }
    best
}

/// Measures every kernel this CPU has, and the naive loop, at each n.
pub fn direct_kernels(sizes: &[usize], budget: Duration) -> Vec<Row> {
    let energy = Energy::default();
    let mut rows = Vec::new();
    for &n in sizes {
        let pos = uniform_disk(n, 1);
        let pairs = n as f64 * (n as f64 - 1.0);
        let mut reference = (0.0, Vec::new());
        let naive = best_time(budget, || {
            reference = naive_energy_and_forces(&energy, &pos)
        });
        rows.push(Row {
            method: "naive double loop (1 thread)".to_string(),
            n,
            seconds: naive,
            pairs_per_second: pairs / naive,
            max_relative_error: 0.0,
        });
        let mut choices: Vec<(String, KernelChoice)> = Kernel::available()
            .into_iter()
            .map(|k| (k.name().to_string(), KernelChoice::PerTarget(k)))
            .collect();
        if Kernel::available().contains(&Kernel::Avx512) {
            choices.push((
                format!("{}, each pair once", Kernel::Avx512.name()),
                KernelChoice::Use(Kernel::Avx512),
            ));
        }
        for (name, choice) in choices {
            let mut force = Positions::zeros(n);
            let seconds = best_time(budget, || {
                energy.evaluate_with(choice, 0.0, &pos, &mut force, true);
            });
            let error = relative_error(&reference.1, &force);
            rows.push(Row {
                method: name,
                n,
                seconds,
                pairs_per_second: pairs / seconds,
                max_relative_error: error,
            });
        }
        rows.extend(space::rows(n, budget));
    }
    rows
}

/// The largest distance of `forces` from `reference`, relative to the largest reference force.
fn relative_error<const D: usize>(reference: &[Vector<D>], forces: &Positions<D>) -> f64 {
    let largest = reference.iter().map(|f| f.norm()).fold(0.0, f64::max);
    reference
        .iter()
        .enumerate()
        .map(|(i, f)| (forces.get(i) - f).norm())
        .fold(0.0, f64::max)
        / largest
}

/// The rows as a Markdown table, with the speed-up over the naive loop at the same n.
pub fn table(rows: &[Row]) -> String {
    let mut out = String::from(
        "| method | n | time per evaluation | pair interactions/s | vs naive | max rel. force error |\n|---|---|---|---|---|---|\n",
    );
    for row in rows {
        let naive = rows
            .iter()
            .find(|r| r.n == row.n && r.method.starts_with("naive"))
            .map_or(f64::NAN, |r| r.seconds);
        out.push_str(&format!(
            "| {} | {} | {:.2} ms | {:.2} G | {:.1}× | {:.1e} |\n",
            row.method,
            row.n,
            row.seconds * 1e3,
            row.pairs_per_second / 1e9,
            naive / row.seconds,
            row.max_relative_error
        ));
    }
    out
}

/// One row of the tree table: the tree code at one n and opening angle, against the direct
/// kernel measured in the same run.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeRow {
    /// Particles.
    pub n: usize,
    /// The opening angle.
    pub theta: f64,
    /// Seconds per evaluation of all forces by the tree.
    pub seconds: f64,
    /// Targets evaluated per second.
    pub particles_per_second: f64,
    /// Seconds per evaluation of the forces by the fastest direct summation: measured in full up to
    /// [`DIRECT_MEASURED_UP_TO`] particles, above that on 2000 targets and scaled to all n (the
    /// direct sum costs the same for every target).
    pub direct_seconds: f64,
    /// rms-normalised force error on the sampled targets.
    pub rms_error: f64,
    /// Largest relative force error on a sampled target.
    pub max_error: f64,
}

/// Largest n at which the tree table times the whole direct evaluation.
pub const DIRECT_MEASURED_UP_TO: usize = 50_000;

/// Targets the tree's error is measured on: evenly spaced through the particle list, which is
/// in random order.
pub fn sample_targets(n: usize, count: usize) -> Vec<usize> {
    let count = count.min(n).max(1);
    (0..count).map(|k| k * n / count).collect()
}

/// Measures the tree code at each n and θ on a uniform disk.
pub fn tree_code(
    sizes: &[usize],
    thetas: &[f64],
    leaf_size: usize,
    budget: Duration,
) -> Vec<TreeRow> {
    let kernel = Kernel::best();
    let mut rows = Vec::new();
    for &n in sizes {
        let pos = uniform_disk(n, 2);
        let targets = sample_targets(n, 2000);
        let mut reference = tree::direct_sums_for(&pos, &targets, kernel);
        let direct_seconds = if n <= DIRECT_MEASURED_UP_TO {
            let mut force = Positions::zeros(n);
            best_time(budget, || {
                Energy::default().evaluate_with(KernelChoice::Best, 0.0, &pos, &mut force, false);
            })
        } else {
            let sampled = best_time(budget / 4, || {
                reference = tree::direct_sums_for(&pos, &targets, kernel)
            });
            sampled * n as f64 / targets.len() as f64
        };
        for &theta in thetas {
            let params = tree::TreeParams {
                theta,
                leaf_size,
                ..Default::default()
            };
            let mut sums = PairSums::default();
            // Forces alone, as in three of the four RK4 stages; the error is that of the forces.
            let seconds = best_time(budget, || sums = tree::sums(&pos, params, kernel, false));
            let max_error = targets
                .iter()
                .zip(&reference)
                .map(|(&i, r)| (sums.x[i] - r.fx).hypot(sums.y[i] - r.fy) / r.fx.hypot(r.fy))
                .fold(0.0, f64::max);
            rows.push(TreeRow {
                n,
                theta,
                seconds,
                particles_per_second: n as f64 / seconds,
                direct_seconds,
                rms_error: tree::rms_force_error(&sums, &targets, &reference),
                max_error,
            });
        }
    }
    rows
}

/// The tree rows as a Markdown table.
pub fn tree_table(rows: &[TreeRow]) -> String {
    let mut out = String::from(
        "| n | θ | tree time per evaluation | particles/s | direct sum time | speed-up | rms force error | max rel. error |\n|---|---|---|---|---|---|---|---|\n",
    );
    for row in rows {
        out.push_str(&format!(
            "| {} | {} | {:.2} ms | {:.2} M | {:.2} ms | {:.1}× | {:.1e} | {:.1e} |\n",
            row.n,
            row.theta,
            row.seconds * 1e3,
            row.particles_per_second / 1e6,
            row.direct_seconds * 1e3,
            row.direct_seconds / row.seconds,
            row.rms_error,
            row.max_error
        ));
    }
    out
}

/// The laws the law table measures: the paper's, Riesz exponents with a cheap power (s = 2, 3:
/// integer and half-integer powers of r²) and a general one, and every other law.
pub fn benchmark_laws() -> Vec<Law> {
    vec![
        COULOMB,
        Law::Riesz { s: 2.0 },
        Law::Riesz { s: 3.0 },
        Law::Riesz { s: 0.5 },
        Law::Riesz { s: 1.37 },
        Law::Log,
        Law::Yukawa { length: 0.2 },
        Law::Gaussian {
            strength: 1.0,
            width: 0.05,
        },
        Law::AttractRepel { a: 2.0, b: 0.0 },
        Law::AttractRepel { a: 1.5, b: 0.5 },
    ]
}

/// One row of the law table: one law, one method, one n.
#[derive(Debug, Clone, PartialEq)]
pub struct LawRow {
    /// The law's formula.
    pub law: String,
    /// The method, in words.
    pub method: String,
    /// Particles.
    pub n: usize,
    /// Ordered pair interactions per second for the forces alone (three of the four RK4
    /// stages), and for forces and energy together (the stage that is logged).
    pub pairs_per_second: (f64, f64),
    /// These rates over the paper's law's by the same method at the same n.
    pub of_paper_rate: (f64, f64),
    /// Largest force error relative to the largest force, against the naive loop.
    pub max_relative_error: f64,
}

/// Measures the direct sum of every benchmark law at each n: the naive loop, the law kernel
/// target by target, and each pair once where the CPU has it; forces alone and with the
/// energy; each against the paper's law by the same method in the same run.
pub fn law_kernels(sizes: &[usize], budget: Duration) -> Vec<LawRow> {
    let mut rows: Vec<LawRow> = Vec::new();
    let kernel = Kernel::best();
    let mut methods = vec![(
        format!("{}, per target", kernel.name()),
        KernelChoice::PerTarget(kernel),
    )];
    if all_pairs(kernel, &[0.0, 1.0], &[0.0, 0.0], false).is_some() {
        methods.push((
            format!("{}, each pair once", kernel.name()),
            KernelChoice::Use(kernel),
        ));
    }
    for &n in sizes {
        let pos = uniform_disk(n, 1);
        let pairs = n as f64 * (n as f64 - 1.0);
        for law in benchmark_laws() {
            let energy = Energy {
                interaction: Interaction::single(law),
                ..Default::default()
            };
            let mut reference = (0.0, Vec::new());
            let naive = best_time(budget, || {
                reference = naive_energy_and_forces(&energy, &pos)
            });
            let mut add = |method: &str, rates: (f64, f64), error: f64| {
                let paper = rows
                    .iter()
                    .find(|r| r.n == n && r.method == method && r.law == COULOMB.formula())
                    .map_or(rates, |r| r.pairs_per_second);
                rows.push(LawRow {
                    law: law.formula(),
                    method: method.to_string(),
                    n,
                    pairs_per_second: rates,
                    of_paper_rate: (rates.0 / paper.0, rates.1 / paper.1),
                    max_relative_error: error,
                });
            };
            add(
                "naive double loop (1 thread)",
                (pairs / naive, pairs / naive),
                0.0,
            );
            for (name, choice) in &methods {
                let mut force = Positions::zeros(n);
                let forces_only = best_time(budget / 2, || {
                    energy.evaluate_with(*choice, 0.0, &pos, &mut force, false);
                });
                let with_energy = best_time(budget / 2, || {
                    energy.evaluate_with(*choice, 0.0, &pos, &mut force, true);
                });
                let error = relative_error(&reference.1, &force);
                add(name, (pairs / forces_only, pairs / with_energy), error);
            }
        }
    }
    rows
}

/// The law rows as a Markdown table.
pub fn law_table(rows: &[LawRow]) -> String {
    let mut out = String::from(
        "| law | method | n | forces: pair interactions/s | of 1/\\|x\\| rate | forces + energy | of 1/\\|x\\| rate | max rel. force error |\n|---|---|---|---|---|---|---|---|\n",
    );
    for row in rows {
        out.push_str(&format!(
            "| {} | {} | {} | {:.2} G | {:.2} | {:.2} G | {:.2} | {:.1e} |\n",
            row.law.replace('|', "\\|"),
            row.method,
            row.n,
            row.pairs_per_second.0 / 1e9,
            row.of_paper_rate.0,
            row.pairs_per_second.1 / 1e9,
            row.of_paper_rate.1,
            row.max_relative_error
        ));
    }
    out
}

/// One row of the fast-summation table: one long-range law at one n.
#[derive(Debug, Clone, PartialEq)]
pub struct FastRow {
    /// The law's formula.
    pub law: String,
    /// The summation, in words.
    pub method: String,
    /// Particles.
    pub n: usize,
    /// Seconds per evaluation of the forces.
    pub seconds: f64,
    /// Particles per second.
    pub particles_per_second: f64,
    /// rms-normalised force error on sampled targets, against the direct sum.
    pub rms_error: f64,
    /// Error of the energy against the direct sum, relative to |E| or the floor the energy
    /// alarm takes |E| as, if larger (measured up to [`ENERGY_MEASURED_UP_TO`] particles; NaN
    /// above).
    pub energy_error: f64,
}

/// The rms-normalised error of the pair forces `force` (all n, as `energy` computed them) on
/// `targets`, against the direct sums of `energy`'s interaction for those targets. The pair
/// forces alone: `energy` must have no fields.
pub fn rms_pair_force_error(
    energy: &Energy,
    pos: &Positions,
    targets: &[usize],
    force: &Positions,
) -> f64 {
    let plan = PairPlan::new(&energy.interaction, pos.len());
    let reference: Vec<TargetSums> = targets
        .par_iter()
        .map(|&i| target_sums(&plan, Kernel::best(), i, &pos.x, &pos.y, false))
        .collect();
    let scale = Energy::pair_prefactor(pos.len());
    let (mut error, mut norm) = (0.0, 0.0);
    for (&i, r) in targets.iter().zip(&reference) {
        let f = force.get(i) / scale;
        error += (f.x - r.fx).powi(2) + (f.y - r.fy).powi(2);
        norm += r.fx * r.fx + r.fy * r.fy;
    }
    (error / norm).sqrt()
}

/// The error of `value`, the energy at `pos` as `energy`'s summation gives it, against the
/// direct sum, relative to |E| or the floor the energy alarm takes |E| as, if larger.
pub fn energy_error(energy: &Energy, value: f64, pos: &Positions) -> f64 {
    let exact = Energy {
        summation: Summation::Direct,
        ..energy.clone()
    }
    .energy(0.0, pos);
    (value - exact).abs() / exact.abs().max(energy.rise_magnitude_floor())
}

/// Largest n at which the fast table computes the direct energy to measure the error against
/// (about 5·10⁹ pairs at 10⁵: seconds per law).
pub const ENERGY_MEASURED_UP_TO: usize = 100_000;

/// The summation the fast table measures for `law` at its defaults, and its name.
pub fn fast_summation_of(law: &Law) -> (Summation, &'static str) {
    if law.is_short_range() {
        (Summation::Cells, "cell list")
    } else if law.is_coulomb() {
        (
            Summation::Tree(tree::TreeParams::default()),
            "Cartesian tree code",
        )
    } else {
        (
            Summation::Tree(tree::TreeParams::interpolation()),
            "interpolation treecode",
        )
    }
}

/// Measures the fast summation of every benchmark law on a uniform disk at each n, with the
/// default parameters: the tree codes for the long-range laws, the cell list for the short.
pub fn fast_summation(sizes: &[usize], budget: Duration) -> Vec<FastRow> {
    let mut rows = Vec::new();
    for &n in sizes {
        let pos = uniform_disk(n, 2);
        let targets = sample_targets(n, 1000);
        for law in benchmark_laws() {
            let (summation, method) = fast_summation_of(&law);
            let energy = Energy {
                interaction: Interaction::single(law),
                summation,
                ..Default::default()
            };
            let mut force = Positions::zeros(n);
            let seconds = best_time(budget, || {
                energy.evaluate(0.0, &pos, &mut force, false);
            });
            let rms_error = rms_pair_force_error(&energy, &pos, &targets, &force);
            let energy_error = if n <= ENERGY_MEASURED_UP_TO {
                energy_error(&energy, energy.energy(0.0, &pos), &pos)
            } else {
                f64::NAN
            };
            rows.push(FastRow {
                law: law.formula(),
                method: method.to_string(),
                n,
                seconds,
                particles_per_second: n as f64 / seconds,
                rms_error,
                energy_error,
            });
        }
    }
    rows
}

/// The fast-summation rows as a Markdown table.
pub fn fast_table(rows: &[FastRow]) -> String {
    let mut out = String::from(
        "| law | summation | n | time per evaluation | particles/s | rms force error | energy error |\n|---|---|---|---|---|---|---|\n",
    );
    for row in rows {
        out.push_str(&format!(
            "| {} | {} | {} | {:.1} ms | {:.2} M | {:.1e} | {} |\n",
            row.law.replace('|', "\\|"),
            row.method,
            row.n,
            row.seconds * 1e3,
            row.particles_per_second / 1e6,
            row.rms_error,
            if row.energy_error.is_nan() {
                "—".to_string()
            } else {
                format!("{:.1e}", row.energy_error)
            }
        ));
    }
    out
}
