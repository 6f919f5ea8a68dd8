//! The direct sum written once for any dimension, target by target: each law's terms
//! ([`crate::physics::pairs::terms`], the same ones the planar kernels use) on one pair at a
//! time, in [`LANES`] independent accumulators that the compiler can keep in vector registers.
//! These are the pair sums in space; the plane keeps its specialised kernels (AVX-512 tiles,
//! per-target lanes), which this loop matches to round-off.

use super::kernel::Kernel;
use super::kernel::LANES;
use super::lanes::Lanes;
use super::plan::PairPlan;
use super::sums::PairSums;
use super::terms::{with_terms, LawTerms, Terms};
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
        let block =
            simd_sources(kernel, &term.terms, pos, i, range.clone(), stats).unwrap_or_else(|| {
                with_terms!(term.terms, t => if stats {
                    sources::<_, D, true>(&t, pos, i, range.clone())
                } else {
                    sources::<_, D, false>(&t, pos, i, range.clone())
                })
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

/// [`sources`] by the AVX-512 kernel where `kernel` is that and the CPU has it.
fn simd_sources<const D: usize>(
    kernel: Kernel,
    terms: &LawTerms,
    pos: &Positions<D>,
    i: usize,
    range: std::ops::Range<usize>,
    stats: bool,
) -> Option<Sums<D>> {
    let xi = pos.get(i);
    let target = std::array::from_fn(|k| if k < D { xi[k] } else { 0.0 });
    let (x, y) = (&pos.x[range.clone()], &pos.y[range.clone()]);
    let z = if D == 3 { &pos.z[range] } else { x };
    let (force, potential, nearest_inverse) =
        kernel.law_sums_in::<D>(terms, target, [x, y, z], stats)?;
    Some(Sums {
        force: Vector::<D>::from_fn(|k, _| force[k]),
        potential,
        nearest_inverse,
    })
}

/// Target i's sums over the sources in `range` under one law. Sources at r = 0 (the target
/// itself among them) are masked out unless the law is smooth there; then they add V(0). The
/// loop has no branch, so that the compiler vectorises it across the lanes.
fn sources<T: Terms, const D: usize, const STATS: bool>(
    terms: &T,
    pos: &Positions<D>,
    i: usize,
    range: std::ops::Range<usize>,
) -> Sums<D> {
    let xi = pos.get(i);
    let (x, y) = (&pos.x[range.clone()], &pos.y[range.clone()]);
    // In the plane the third components are not read; any slice of the right length stands in.
    let z = if D == 3 { &pos.z[range] } else { x };
    let mut force = [[0.0; LANES]; 3];
    let mut phi = [0.0; LANES];
    let mut nearest = [0.0f64; LANES];
    let mut body = |xj: f64, yj: f64, zj: f64, lane: usize| {
        let dx = xi[0] - xj;
        let dy = xi[1] - yj;
        let dz = if D == 3 { xi[D - 1] - zj } else { 0.0 };
        let r2 = dx * dx + dy * dy + dz * dz;
        let keep = T::SMOOTH_AT_ORIGIN || r2 > 0.0;
        let (g, v) = terms.terms::<f64, STATS>(r2);
        let g = if keep { g } else { 0.0 };
        force[0][lane] += g * dx;
        force[1][lane] += g * dy;
        force[2][lane] += g * dz;
        if STATS {
            phi[lane] += if keep { v } else { 0.0 };
            let inverse = if r2 > 0.0 { r2.rsqrt() } else { 0.0 };
            nearest[lane] = nearest[lane].max(inverse);
        }
    };
    let mut chunks = x
        .chunks_exact(LANES)
        .zip(y.chunks_exact(LANES))
        .zip(z.chunks_exact(LANES));
    for ((xc, yc), zc) in &mut chunks {
        for lane in 0..LANES {
            body(xc[lane], yc[lane], zc[lane], lane);
        }
    }
    let full = x.len() / LANES * LANES;
    for j in full..x.len() {
        body(x[j], y[j], z[j], 0);
    }
    Sums {
        force: Vector::<D>::from_fn(|k, _| force[k].iter().sum()),
        potential: phi.iter().sum(),
        nearest_inverse: nearest.iter().fold(0.0, |a, &b| a.max(b)),
    }
}
