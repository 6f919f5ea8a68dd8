//! The laws' tables of `confine bench`: every interaction law's direct sum against the paper's,
//! and the fast summation of every law against its direct sum.

use super::roofline::{law_counts, Machine};
use super::{
    best_time, relative_error, sample_targets, space, uniform_ball, uniform_disk, Roofline,
};
use crate::physics::energy::{naive_energy_and_forces, Energy};
use crate::physics::interaction::{Interaction, Law, COULOMB};
use crate::physics::pairs::{
    all_pairs, target_sums, tree, Kernel, KernelChoice, PairPlan, Summation, TargetSums,
};
use crate::physics::vectors::Positions;
use rayon::prelude::*;
use std::time::Duration;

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
    /// The rooflines of the forces alone and with the energy, where the law's kernel is
    /// counted ([`law_counts`]).
    pub rooflines: Option<[Roofline; 2]>,
}

/// The rooflines of the law rows.
pub fn law_rooflines(rows: &mut [LawRow]) -> impl Iterator<Item = &mut Roofline> {
    rows.iter_mut()
        .flat_map(|row| row.rooflines.iter_mut().flatten())
}

/// Measures the direct sum of every benchmark law at each n, in the plane (a uniform disk) and
/// in space (a uniform ball): the naive loop, the law kernel target by target, and in the plane
/// each pair once where the CPU has it; forces alone and with the energy; each against the
/// paper's law by the same method in the same run.
pub fn law_kernels(sizes: &[usize], budget: Duration) -> Vec<LawRow> {
    let kernel = Kernel::best();
    let mut plane = vec![(
        format!("{}, per target", kernel.name()),
        KernelChoice::PerTarget(kernel),
    )];
    if all_pairs(kernel, &[0.0, 1.0], &[0.0, 0.0], false).is_some() {
        plane.push((
            format!("{}, each pair once", kernel.name()),
            KernelChoice::Use(kernel),
        ));
    }
    let space = [(
        space::per_target_method(kernel),
        KernelChoice::PerTarget(kernel),
    )];
    let mut rows: Vec<LawRow> = Vec::new();
    for &n in sizes {
        law_rows(&mut rows, &uniform_disk(n, 1), "", &plane, budget);
        law_rows(&mut rows, &uniform_ball(n, 1), "space: ", &space, budget);
    }
    rows
}

/// Adds to `rows` every benchmark law's rows at the positions `pos`, in D dimensions: the naive
/// loop and each of `methods`, their names after `prefix`.
fn law_rows<const D: usize>(
    rows: &mut Vec<LawRow>,
    pos: &Positions<D>,
    prefix: &str,
    methods: &[(String, KernelChoice)],
    budget: Duration,
) {
    let n = pos.len();
    let pairs = n as f64 * (n as f64 - 1.0);
    let kernel = Kernel::best();
    for law in benchmark_laws() {
        let energy = Energy::<D> {
            interaction: Interaction::single(law),
            ..Default::default()
        };
        let mut reference = (0.0, Vec::new());
        let naive = best_time(budget, || reference = naive_energy_and_forces(&energy, pos));
        let mut add =
            |method: &str, rates: (f64, f64), error: f64, rooflines: Option<[Roofline; 2]>| {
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
                    rooflines,
                });
            };
        add(
            &format!("{prefix}naive double loop (1 thread)"),
            (pairs / naive, pairs / naive),
            0.0,
            None,
        );
        for (name, choice) in methods {
            let mut force = Positions::<D>::zeros(n);
            let forces_only = best_time(budget / 2, || {
                energy.evaluate_with(*choice, 0.0, pos, &mut force, false);
            });
            let with_energy = best_time(budget / 2, || {
                energy.evaluate_with(*choice, 0.0, pos, &mut force, true);
            });
            let error = relative_error(&reference.1, &force);
            // The clock right after the timing, as for the kernels' table, and only for a
            // counted law.
            let counts = law_counts(law).filter(|_| kernel == Kernel::Avx512);
            let measured = counts.and_then(|counts| Some((counts, Machine::measure()?)));
            let rooflines = measured.map(|(counts, machine)| {
                let [forces, energy] = match choice {
                    _ if D == 3 => counts.in_space,
                    KernelChoice::PerTarget(_) => counts.per_target,
                    _ => counts.each_pair_once,
                };
                [forces, energy].map(|count| Roofline { count, machine })
            });
            add(
                name,
                (pairs / forces_only, pairs / with_energy),
                error,
                rooflines,
            );
        }
    }
}

/// The law rows as a Markdown table.
pub fn law_table(rows: &[LawRow]) -> String {
    let mut out = String::from(
        "| law | method | n | forces: pair interactions/s | of 1/\\|x\\| rate | forces + energy | of 1/\\|x\\| rate | of roofline: forces, + energy | max rel. force error |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for row in rows {
        let fraction = row.rooflines.map_or("–".to_string(), |[forces, energy]| {
            format!(
                "{:.0} %, {:.0} %",
                100.0 * row.pairs_per_second.0 / forces.pairs_per_second(),
                100.0 * row.pairs_per_second.1 / energy.pairs_per_second()
            )
        });
        out.push_str(&format!(
            "| {} | {} | {} | {:.2} G | {:.2} | {:.2} G | {:.2} | {fraction} | {:.1e} |\n",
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
