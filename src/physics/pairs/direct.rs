//! The direct sum written once for any dimension, target by target: each law's terms
//! ([`crate::physics::pairs::terms`], the same ones the planar kernels use) on one pair at a
//! time, in [`LANES`] independent accumulators that the compiler can keep in vector registers.
//! These are the pair sums in space; the plane keeps its specialised kernels (AVX-512 tiles,
//! per-target lanes), which this loop matches to round-off.

use super::kernel::LANES;
use super::lanes::Lanes;
use super::plan::PairPlan;
use super::sums::PairSums;
use super::terms::{with_terms, Terms};
use crate::physics::vectors::{Positions, Vector};
use rayon::prelude::*;

/// Targets per parallel work item.
const BLOCK: usize = 64;

/// The per-target sums of `plan` over the particles at `pos`, strengths included; `stats` adds
/// the potential and the nearest neighbour. Each target sums its sources in a fixed order, so
/// the result does not depend on the thread count.
pub fn direct_sums<const D: usize>(
    plan: &PairPlan,
    pos: &Positions<D>,
    stats: bool,
) -> PairSums<D> {
    let n = pos.len();
    let per_target: Vec<Sums<D>> = (0..n)
        .into_par_iter()
        .with_min_len(BLOCK)
        .map(|i| target(plan, pos, i, stats))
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
fn target<const D: usize>(plan: &PairPlan, pos: &Positions<D>, i: usize, stats: bool) -> Sums<D> {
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
        let block = with_terms!(term.terms, t => if stats {
            sources::<_, D, true>(&t, pos, i, range.clone())
        } else {
            sources::<_, D, false>(&t, pos, i, range.clone())
        });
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

/// Target i's sums over the sources in `range` under one law. Sources at r = 0 (the target
/// itself among them) are skipped unless the law is smooth there; then they add V(0).
fn sources<T: Terms, const D: usize, const STATS: bool>(
    terms: &T,
    pos: &Positions<D>,
    i: usize,
    range: std::ops::Range<usize>,
) -> Sums<D> {
    let xi = pos.get(i);
    let components: [&[f64]; D] = std::array::from_fn(|k| &pos.component(k)[range.clone()]);
    let mut force = [[0.0; LANES]; D];
    let mut phi = [0.0; LANES];
    let mut nearest = [0.0f64; LANES];
    let len = range.len();
    let mut body = |j: usize, lane: usize| {
        let d: [f64; D] = std::array::from_fn(|k| xi[k] - components[k][j]);
        let r2 = d.iter().fold(0.0, |sum, c| sum + c * c);
        if !(T::SMOOTH_AT_ORIGIN || r2 > 0.0) {
            return;
        }
        let (g, v) = terms.terms::<f64, STATS>(r2);
        for k in 0..D {
            force[k][lane] += g * d[k];
        }
        if STATS {
            phi[lane] += v;
            if r2 > 0.0 {
                nearest[lane] = nearest[lane].max(r2.rsqrt());
            }
        }
    };
    let full = len / LANES * LANES;
    for base in (0..full).step_by(LANES) {
        for lane in 0..LANES {
            body(base + lane, lane);
        }
    }
    for j in full..len {
        body(j, 0);
    }
    Sums {
        force: Vector::<D>::from_fn(|k, _| force[k].iter().sum()),
        potential: phi.iter().sum(),
        nearest_inverse: nearest.iter().fold(0.0, |a, &b| a.max(b)),
    }
}
