//! The direct sum written once for any dimension, target by target with the laws' scalar
//! formulas: the pair sums in space. The plane keeps its specialised kernels (AVX-512 tiles,
//! per-target lanes), which this loop matches to round-off.

use super::plan::PairPlan;
use super::sums::PairSums;
use crate::physics::vectors::{Positions, Vector};
use rayon::prelude::*;

/// Targets per parallel work item.
const BLOCK: usize = 64;

/// The per-target sums of `plan` over the particles at `pos`, strengths included; `stats` adds
/// the potential and the nearest neighbour. Each target sums its sources in their order, so the
/// result does not depend on the thread count.
pub fn direct_sums<const D: usize>(
    plan: &PairPlan,
    pos: &Positions<D>,
    stats: bool,
) -> PairSums<D> {
    let n = pos.len();
    let points: Vec<Vector<D>> = pos.iter().collect();
    let per_target: Vec<(Vector<D>, f64, f64)> = (0..n)
        .into_par_iter()
        .with_min_len(BLOCK)
        .map(|i| target(plan, &points, i, stats))
        .collect();
    let mut sums = PairSums::zeros(n);
    for (i, (force, potential, nearest)) in per_target.into_iter().enumerate() {
        sums.x[i] = force[0];
        sums.y[i] = force[1];
        if D == 3 {
            sums.z[i] = force[2];
        }
        sums.potential[i] = potential;
        sums.nearest_inverse[i] = nearest;
    }
    sums
}

/// Target i's Σ_j c g(r)(x_i − x_j), Σ_j c V(r) and max_j 1/r over every j ≠ i.
fn target<const D: usize>(
    plan: &PairPlan,
    points: &[Vector<D>],
    i: usize,
    stats: bool,
) -> (Vector<D>, f64, f64) {
    let xi = points[i];
    let a = plan.species_of(i);
    let (mut force, mut potential, mut nearest) = (Vector::<D>::zeros(), 0.0, 0.0f64);
    for (b, range) in plan.ranges.iter().enumerate() {
        let term = plan.term(a, b);
        if term.strength == 0.0 {
            continue;
        }
        let (mut f, mut v) = (Vector::<D>::zeros(), 0.0);
        for j in range.clone().filter(|&j| j != i) {
            let d = xi - points[j];
            let r = d.norm();
            if term.is_paper() {
                let inverse = 1.0 / r;
                f += (inverse * inverse * inverse) * d;
                v += inverse;
            } else {
                if r > 0.0 {
                    f += term.law.force_factor(r) * d;
                }
                if stats {
                    v += term.law.potential(r);
                }
            }
            if stats {
                nearest = nearest.max(1.0 / r);
            }
        }
        force += term.strength * f;
        potential += term.strength * v;
    }
    (force, potential, nearest)
}
