//! The pair sums in space for `confine bench`: its naive double loop and its direct sum, in the
//! rows of the planar kernels' table.

use super::{best_time, relative_error, Row};
use crate::physics::energy::{naive_energy_and_forces, Energy};
use crate::physics::pairs::Kernel;
use crate::physics::vectors::{Positions, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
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

/// The pair sums in space at n points of the unit ball: the naive loop and the direct sum over
/// the laws' terms, the latter's error against the former.
pub(super) fn rows(n: usize, budget: Duration) -> Vec<Row> {
    let energy = Energy::<3>::default();
    let pos = uniform_ball(n, 1);
    let pairs = n as f64 * (n as f64 - 1.0);
    let mut reference = (0.0, Vec::new());
    let naive = best_time(budget, || {
        reference = naive_energy_and_forces(&energy, &pos)
    });
    let mut force = Positions::<3>::zeros(n);
    let seconds = best_time(budget, || {
        energy.evaluate(0.0, &pos, &mut force, true);
    });
    let error = relative_error(&reference.1, &force);
    vec![
        Row {
            method: "space: naive double loop (1 thread)".to_string(),
            n,
            seconds: naive,
            pairs_per_second: pairs / naive,
            max_relative_error: 0.0,
        },
        Row {
            method: if Kernel::best() == Kernel::Avx512 {
                "space: AVX-512 law kernel, per target".to_string()
            } else {
                "space: the laws' terms in lanes, per target".to_string()
            },
            n,
            seconds,
            pairs_per_second: pairs / seconds,
            max_relative_error: error,
        },
    ]
}
