//! The pair sums in space for `confine bench`: its naive double loop and its direct sum, in the
//! rows of the planar kernels' table, and the octree against the direct sum.

use super::roofline::{self, Machine};
use super::{
    best_time, relative_error, sample_targets, Roofline, Row, TreeRow, DIRECT_MEASURED_UP_TO,
};
use crate::physics::energy::{naive_energy_and_forces, Energy};
use crate::physics::interaction::{Interaction, COULOMB};
use crate::physics::pairs::tree::{KeptTree, TreeParams};
use crate::physics::pairs::{pair_sums, Kernel, KernelChoice, PairPlan, PairSums, Summation};
use crate::physics::vectors::{Positions, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::time::Duration;

/// n points uniform in the unit ball.
pub fn uniform_ball(n: usize, seed: u64) -> Positions<3> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let points: Vec<Vec3> = (0..n)
        .map(|_| loop {
            let p = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if p.norm() < 1.0 {
                break p;
            }
        })
        .collect();
    Positions::new(&points)
}

/// The name of the direct sum in space target by target with `kernel`: without AVX-512 every
/// law, Coulomb's too, runs on the portable kernel there.
pub(super) fn per_target_method(kernel: Kernel) -> String {
    if kernel == Kernel::Avx512 {
        format!("space: {}, per target", kernel.name())
    } else {
        "space: the laws' terms in lanes, per target".to_string()
    }
}

/// The pair sums in space at n points of the unit ball: the naive loop, and the direct sum
/// target by target and, on AVX-512, each pair once, with the energy's sums (the logged stage)
/// and forces only (the other three RK4 stages), each with its error against the naive loop
/// and, on AVX-512, its roofline at the clock measured right after its timing.
pub(super) fn rows(n: usize, budget: Duration) -> Vec<Row> {
    let energy = Energy::<3>::default();
    let pos = uniform_ball(n, 1);
    let pairs = n as f64 * (n as f64 - 1.0);
    let mut reference = (0.0, Vec::new());
    let naive = best_time(budget, || {
        reference = naive_energy_and_forces(&energy, &pos)
    });
    let mut rows = vec![Row {
        method: "space: naive double loop (1 thread)".to_string(),
        n,
        seconds: naive,
        pairs_per_second: pairs / naive,
        max_relative_error: 0.0,
        roofline: None,
    }];
    let kernel = Kernel::best();
    let avx512 = kernel == Kernel::Avx512;
    // (name, kernel choice, counts with and without the energy)
    let mut methods = vec![(
        per_target_method(kernel),
        KernelChoice::PerTarget(kernel),
        [
            roofline::SPACE_PER_TARGET,
            roofline::SPACE_PER_TARGET_FORCES,
        ],
    )];
    if avx512 {
        methods.push((
            format!("space: {}, each pair once", kernel.name()),
            KernelChoice::Use(kernel),
            [
                roofline::SPACE_EACH_PAIR_ONCE,
                roofline::SPACE_EACH_PAIR_ONCE_FORCES,
            ],
        ));
    }
    for (name, choice, [with_energy_count, forces_count]) in methods {
        for (method, with_energy, count) in [
            (name.clone(), true, with_energy_count),
            (format!("{name}, forces only"), false, forces_count),
        ] {
            let mut force = Positions::<3>::zeros(n);
            let seconds = best_time(budget, || {
                energy.evaluate_with(choice, 0.0, &pos, &mut force, with_energy);
            });
            let roofline = avx512
                .then(Machine::measure)
                .flatten()
                .map(|machine| Roofline { count, machine });
            rows.push(Row {
                method,
                n,
                seconds,
                pairs_per_second: pairs / seconds,
                max_relative_error: relative_error(&reference.1, &force),
                roofline,
            });
        }
    }
    rows
}

/// The octree at each n and θ on a uniform ball, for the paper's law 1/|x| (in space the Coulomb
/// law): forces alone, as in three of the four RK4 stages, against the direct sum on 2000
/// sampled targets (timed in full up to [`DIRECT_MEASURED_UP_TO`] particles, above that on the
/// targets and scaled to all n).
pub fn octree(sizes: &[usize], thetas: &[f64], budget: Duration) -> Vec<TreeRow> {
    let kernel = Kernel::best();
    let plan = PairPlan::new(&Interaction::single(COULOMB), 2);
    let terms = plan.term(0, 0).terms;
    let mut rows = Vec::new();
    for &n in sizes {
        let pos = uniform_ball(n, 2);
        let targets = sample_targets(n, 2000);
        let sources: [&[f64]; 3] = [&pos.x, &pos.y, &pos.z];
        let reference_of = || -> Vec<[f64; 3]> {
            targets
                .par_iter()
                .map(|&i| {
                    let target = [pos.x[i], pos.y[i], pos.z[i]];
                    kernel
                        .law_sums_in::<3>(&terms, target, sources, None, false)
                        .0
                })
                .collect()
        };
        let mut reference = reference_of();
        let plan = PairPlan::new(&Interaction::single(COULOMB), n);
        let direct_seconds = if n <= DIRECT_MEASURED_UP_TO {
            best_time(budget, || {
                pair_sums(
                    &mut KeptTree::default(),
                    &plan,
                    Summation::Direct,
                    KernelChoice::Best,
                    &pos,
                    false,
                );
            })
        } else {
            let sampled = best_time(budget / 4, || reference = reference_of());
            sampled * n as f64 / targets.len() as f64
        };
        for &theta in thetas {
            let params = TreeParams {
                theta,
                ..TreeParams::interpolation()
            };
            let mut sums = PairSums::<3>::zeros(0);
            let seconds = best_time(budget, || {
                sums = pair_sums(
                    &mut KeptTree::default(),
                    &plan,
                    Summation::Tree(params),
                    KernelChoice::Best,
                    &pos,
                    false,
                )
            });
            let (mut error, mut norm, mut max_error) = (0.0, 0.0, 0.0f64);
            for (&i, r) in targets.iter().zip(&reference) {
                let exact = Vec3::from(*r);
                let difference = (sums.force(i) - exact).norm();
                error += difference * difference;
                norm += exact.norm_squared();
                max_error = max_error.max(difference / exact.norm());
            }
            rows.push(TreeRow {
                n,
                theta,
                seconds,
                particles_per_second: n as f64 / seconds,
                direct_seconds,
                rms_error: (error / norm).sqrt(),
                max_error,
                kept_seconds: None,
            });
        }
    }
    rows
}
