//! Throughput of the force evaluation, for `confine bench`: every pair kernel against the naive
//! double loop, every interaction law against the paper's, and the fast summations against the
//! direct sum, measured in the same run so that the ratios are meaningful on a noisy machine.

use crate::physics::energy::{naive_energy_and_forces, Energy};
use crate::physics::pairs::{tree, Kernel, KernelChoice, PairSums};
use crate::physics::vectors::{Positions, Vec2, Vector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use roofline::{Costs, Count, Machine};
use std::time::{Duration, Instant};

pub mod laws;
pub mod memory;
pub mod roofline;
pub mod scaling;
pub mod space;

pub use laws::{
    benchmark_laws, energy_error, fast_summation, fast_summation_of, fast_table, law_kernels,
    law_rooflines, law_table, rms_pair_force_error, FastRow, LawRow, ENERGY_MEASURED_UP_TO,
};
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
    /// The ordered pairs per second the vector ports allow this kernel, where it is counted.
    pub roofline: Option<Roofline>,
}

/// A kernel's roofline: its count, and the machine measured right after its timing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Roofline {
    /// The kernel's vector operations per block of 8 pairs.
    pub count: Count,
    /// The clock measured right after the kernel's timing, and what each class of operation
    /// costs (the median measured over the run, once [`median_costs`] has run).
    pub machine: Machine,
}

impl Roofline {
    /// Ordered pairs per second.
    pub fn pairs_per_second(&self) -> f64 {
        self.machine.roofline(self.count)
    }
}

/// Gives every roofline the median cost of each class of operation measured over them and in
/// `before` (a measurement taken before them), each keeping the clock measured right after its
/// kernel's timing; returns `before` with those costs, for [`machine_line`]. What an operation
/// costs on the pipes does not change within a run, but a timing that another process disturbed
/// moves it (see [`Costs::median`]): one disturbed measurement once doubled a row's cost and put
/// that kernel at 162 % of its roofline. The clock does drift, so it stays each row's own.
pub fn median_costs<'a>(
    rooflines: impl IntoIterator<Item = &'a mut Roofline>,
    before: Option<Machine>,
) -> Option<Machine> {
    let mut rooflines: Vec<&mut Roofline> = rooflines.into_iter().collect();
    let measured: Vec<Costs> = rooflines
        .iter()
        .map(|r| r.machine.costs)
        .chain(before.map(|m| m.costs))
        .collect();
    let median = Costs::median(&measured)?;
    for roofline in &mut rooflines {
        roofline.machine.costs = median;
    }
    before.map(|m| Machine { costs: median, ..m })
}

/// The rooflines of the kernel rows.
pub fn row_rooflines(rows: &mut [Row]) -> impl Iterator<Item = &mut Roofline> {
    rows.iter_mut().filter_map(|row| row.roofline.as_mut())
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

/// Measures every kernel this CPU has, and the naive loop, at each n; the AVX-512 kernels with
/// their rooflines, the machine measured right after each kernel's timing, since this machine's
/// clock drifts over a run (see [`median_costs`] for the costs).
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
            roofline: None,
        });
        // (name, kernel, with the energy, its count)
        let mut choices: Vec<(String, KernelChoice, bool, Option<Count>)> = Kernel::available()
            .into_iter()
            .map(|k| {
                let counted = (k == Kernel::Avx512).then_some(roofline::PER_TARGET);
                (
                    k.name().to_string(),
                    KernelChoice::PerTarget(k),
                    true,
                    counted,
                )
            })
            .collect();
        if Kernel::available().contains(&Kernel::Avx512) {
            let name = format!("{}, each pair once", Kernel::Avx512.name());
            choices.push((
                name.clone(),
                KernelChoice::Use(Kernel::Avx512),
                true,
                Some(roofline::EACH_PAIR_ONCE),
            ));
            choices.push((
                format!("{name}, forces only"),
                KernelChoice::Use(Kernel::Avx512),
                false,
                Some(roofline::EACH_PAIR_ONCE_FORCES),
            ));
        }
        for (name, choice, with_energy, count) in choices {
            let mut force = Positions::zeros(n);
            let seconds = best_time(budget, || {
                energy.evaluate_with(choice, 0.0, &pos, &mut force, with_energy);
            });
            let error = relative_error(&reference.1, &force);
            let roofline = count
                .and_then(|count| Machine::measure().map(|machine| Roofline { count, machine }));
            rows.push(Row {
                method: name,
                n,
                seconds,
                pairs_per_second: pairs / seconds,
                max_relative_error: error,
                roofline,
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

/// The rows as a Markdown table, with the speed-up over the naive loop at the same n and the
/// fraction of the roofline where there is one.
pub fn table(rows: &[Row]) -> String {
    let mut out = String::from(
        "| method | n | time per evaluation | pair interactions/s | vs naive | roofline | of roofline | max rel. force error |\n|---|---|---|---|---|---|---|---|\n",
    );
    for row in rows {
        let naive = rows
            .iter()
            .find(|r| r.n == row.n && r.method.starts_with("naive"))
            .map_or(f64::NAN, |r| r.seconds);
        let (roofline, fraction) =
            row.roofline
                .map_or(("–".to_string(), "–".to_string()), |r| {
                    (
                        format!(
                            "{:.2} G at {:.2} GHz",
                            r.pairs_per_second() / 1e9,
                            r.machine.clock_hz / 1e9
                        ),
                        format!(
                            "{:.0} %",
                            100.0 * row.pairs_per_second / r.pairs_per_second()
                        ),
                    )
                });
        out.push_str(&format!(
            "| {} | {} | {:.2} ms | {:.2} G | {:.1}× | {roofline} | {fraction} | {:.1e} |\n",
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

/// How the rooflines are reckoned, in words, for the line above the table.
pub fn machine_line(machine: Option<Machine>) -> String {
    match machine {
        Some(m) => {
            let classes: Vec<String> = roofline::CLASS_NAMES
                .iter()
                .zip(m.costs.per_class)
                .map(|(name, cost)| {
                    format!("{name} {:.2} and {:.2}", cost.on_multiplies, cost.on_adds)
                })
                .collect();
            format!(
                "rooflines: {} threads; cycles per operation on the multiplies' and the adds' \
                 pipes, measured: {}; the clock timed on a chain of dependent FMAs with every \
                 thread loaded",
                m.threads,
                classes.join(", ")
            )
        }
        None => "rooflines: only for the AVX-512 kernels, which this CPU lacks".to_string(),
    }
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
    /// Seconds per evaluation on the tree kept from the evaluation before (refitted at the same
    /// positions, so to the same sums), for the tree codes that keep theirs.
    pub kept_seconds: Option<f64>,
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
            // An RK4 stage's evaluation: the tree the one before built, refitted.
            let mut kept = tree::KeptTree::default();
            tree::sums_keeping(&mut kept, &pos, params, kernel, false);
            let kept_seconds = best_time(budget, || {
                tree::sums_keeping(&mut kept, &pos, params, kernel, false);
            });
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
                kept_seconds: Some(kept_seconds),
            });
        }
    }
    rows
}

/// The tree rows as a Markdown table.
pub fn tree_table(rows: &[TreeRow]) -> String {
    let mut out = String::from(
        "| n | θ | tree time per evaluation | particles/s | direct sum time | speed-up | rms force error | max rel. error | on the kept tree |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for row in rows {
        let kept = row.kept_seconds.map_or("–".to_string(), |kept| {
            format!("{:.2} ms ({:.2}×)", kept * 1e3, row.seconds / kept)
        });
        out.push_str(&format!(
            "| {} | {} | {:.2} ms | {:.2} M | {:.2} ms | {:.1}× | {:.1e} | {:.1e} | {kept} |\n",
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

#[cfg(test)]
mod tests {
    use super::*;
    use roofline::{Cost, EACH_PAIR_ONCE_FORCES};

    fn machine(clock_hz: f64, multiply: f64) -> Machine {
        let on = |on_multiplies, on_adds| Cost {
            on_multiplies,
            on_adds,
        };
        Machine {
            clock_hz,
            costs: Costs {
                per_class: std::array::from_fn(|k| match k {
                    0 => on(multiply, 0.0),
                    1 | 2 => on(0.0, 1.0),
                    _ => on(1.0, 0.0),
                }),
            },
            threads: 2,
        }
    }

    fn row(machine: Machine) -> Row {
        Row {
            method: "AVX-512".to_string(),
            n: 3000,
            seconds: 1e-3,
            pairs_per_second: 5e9,
            max_relative_error: 0.0,
            roofline: Some(Roofline {
                count: EACH_PAIR_ONCE_FORCES,
                machine,
            }),
        }
    }

    #[test]
    fn every_row_takes_the_median_costs_of_the_run_and_keeps_its_own_clock() {
        // Two rows' measurements were disturbed: the second's class loop (its multiplies read
        // two cycles) and the third's stream alone (half a cycle).
        let mut rows = vec![
            row(machine(3.0e9, 1.0)),
            row(machine(3.3e9, 2.0)),
            row(machine(3.2e9, 0.5)),
        ];
        let disturbed = rows[1].roofline.unwrap().pairs_per_second();
        let before = machine(3.1e9, 1.0);
        let settled = median_costs(row_rooflines(&mut rows), Some(before)).unwrap();
        assert_eq!(settled.clock_hz, 3.1e9);
        assert_eq!(settled.costs, machine(0.0, 1.0).costs);
        for (row, clock) in rows.iter().zip([3.0e9, 3.3e9, 3.2e9]) {
            let roofline = row.roofline.unwrap();
            assert_eq!(roofline.machine.clock_hz, clock);
            // 12 multiplies and the root at one cycle each: 13 cycles per block of 8 pairs,
            // each added to both particles.
            let expected = 2.0 * clock / 13.0 * 16.0;
            assert!((roofline.pairs_per_second() - expected).abs() < 1.0);
        }
        assert!(rows[1].roofline.unwrap().pairs_per_second() > 1.5 * disturbed);
        // Rows without a roofline leave nothing to settle.
        assert_eq!(median_costs(row_rooflines(&mut []), None), None);
    }
}
