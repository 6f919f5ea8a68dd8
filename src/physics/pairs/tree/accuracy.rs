//! How far the tree code is from the direct sum: the exact sums for a few targets and the rms
//! force error against them (for `confine bench`, the benchmarks and the tests).

use crate::physics::pairs::kernel::Kernel;
use crate::physics::pairs::sums::{PairSums, TargetSums};
use crate::physics::vectors::Positions;
use rayon::prelude::*;

/// The exact sums for a few targets, by the direct kernel over all particles: the reference the
/// tree's error is measured against.
pub fn direct_sums_for(pos: &Positions, targets: &[usize], kernel: Kernel) -> Vec<TargetSums> {
    targets
        .par_iter()
        .map(|&i| kernel.sums(pos.x[i], pos.y[i], &pos.x, &pos.y))
        .collect()
}

/// rms-normalised force error sqrt(Σ|F − F_ref|² / Σ|F_ref|²) of `sums` on `targets`.
pub fn rms_force_error(sums: &PairSums, targets: &[usize], reference: &[TargetSums]) -> f64 {
    let (mut error, mut norm) = (0.0, 0.0);
    for (&i, r) in targets.iter().zip(reference) {
        error += (sums.x[i] - r.fx).powi(2) + (sums.y[i] - r.fy).powi(2);
        norm += r.fx * r.fx + r.fy * r.fy;
    }
    (error / norm).sqrt()
}
