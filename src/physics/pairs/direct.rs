//! The direct sum written once for any dimension, target by target through the law kernels that
//! read one, two or three coordinate arrays (AVX-512, or the portable loop). These are the pair
//! sums in space; the plane keeps its specialised kernels (the paper's kernels, AVX-512 tiles),
//! which this sum matches to round-off.

use super::kernel::Kernel;
use super::plan::PairPlan;
use super::sums::PairSums;
use super::terms::LawTerms;
use crate::physics::vectors::{Positions, Vector};
use rayon::prelude::*;

/// Targets per parallel work item.
const BLOCK: usize = 64;

/// The per-target sums of `plan` over the particles at `pos`, strengths included; `stats` adds
/// the potential and the nearest neighbour. Each target sums its sources in a fixed order, so
/// the result does not depend on the thread count. `kernel` is the AVX-512 kernel where the CPU
/// has it, any other for the portable loop.
pub fn direct_sums<const D: usize>(
    plan: &PairPlan,
    kernel: Kernel,
    pos: &Positions<D>,
    stats: bool,
) -> PairSums<D> {
    let n = pos.len();
    let per_target: Vec<Sums<D>> = (0..n)
        .into_par_iter()
        .with_min_len(BLOCK)
        .map(|i| target(plan, kernel, pos, i, stats))
        .collect();
    let mut sums = PairSums::zeros(n);
    for (i, s) in per_target.into_iter().enumerate() {
        sums.x[i] = s.force[0];
        sums.y[i] = s.force[1];
        if D == 3 {
            sums.z[i] = s.force[2];
        }
        sums.potential[i] = s.potential;
        sums.nearest_inverse[i] = s.nearest_inverse;
    }
    sums
}

/// One target's Σ_j c g(r)(x_i − x_j), Σ_j c V(r) and max_j 1/r.
#[derive(Debug, Clone, Copy)]
struct Sums<const D: usize> {
    force: Vector<D>,
    potential: f64,
    nearest_inverse: f64,
}

/// Target i's sums over every other particle, species block by species block.
fn target<const D: usize>(
    plan: &PairPlan,
    kernel: Kernel,
    pos: &Positions<D>,
    i: usize,
    stats: bool,
) -> Sums<D> {
    let a = plan.species_of(i);
    let mut total = Sums {
        force: Vector::<D>::zeros(),
        potential: 0.0,
        nearest_inverse: 0.0,
    };
    for (b, range) in plan.ranges.iter().enumerate() {
        let term = plan.term(a, b);
        if term.strength == 0.0 {
            continue;
        }
        let block = sources(kernel, &term.terms, pos, i, range.clone(), stats);
        let mut potential = block.potential;
        if stats && range.contains(&i) && term.law.is_smooth_at_origin() {
            // The target met itself at r = 0.
            potential -= term.law.potential(0.0);
        }
        total.force += term.strength * block.force;
        total.potential += term.strength * potential;
        total.nearest_inverse = total.nearest_inverse.max(block.nearest_inverse);
    }
    total
}

/// Target i's sums over the sources in `range` under one law, by `kernel`. Sources at r = 0
/// (the target itself among them) are skipped unless the law is smooth there; then they add V(0).
fn sources<const D: usize>(
    kernel: Kernel,
    terms: &LawTerms,
    pos: &Positions<D>,
    i: usize,
    range: std::ops::Range<usize>,
    stats: bool,
) -> Sums<D> {
    let xi = pos.get(i);
    let target = std::array::from_fn(|k| if k < D { xi[k] } else { 0.0 });
    let (x, y) = (&pos.x[range.clone()], &pos.y[range.clone()]);
    // In the plane the third components are not read; any slice of the right length stands in.
    let z = if D == 3 { &pos.z[range] } else { x };
    let (force, potential, nearest_inverse) =
        kernel.law_sums_in::<D>(terms, target, [x, y, z], None, stats);
    Sums {
        force: Vector::<D>::from_fn(|k, _| force[k]),
        potential,
        nearest_inverse,
    }
}
