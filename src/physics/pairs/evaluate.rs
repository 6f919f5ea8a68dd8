//! The pair sums of a whole interaction table, by the summation asked for: per target
//! Σ_β c_αβ Σ_{j∈β} g_αβ(r)(x_i − x_j), the potential Σ c V and the nearest neighbour.
//!
//! The paper's interaction (one species, 1/|x|, c = 1) keeps its specialised kernels and its
//! Cartesian tree code; every other table goes species pair by species pair through the law
//! kernels, the interpolation treecode or the cell list.

use super::cells;
use super::direct::direct_sums;
use super::interpolation;
use super::kernel::{all_pairs_in_space, all_pairs_of, Kernel, KernelChoice};
use super::plan::PairPlan;
use super::summation::Summation;
use super::sums::{PairSums, TargetSums};
use super::tree::{self, KeptTree};
use crate::physics::vectors::{same_type, Positions};
use rayon::prelude::*;

/// Targets per parallel work item: large enough to amortise scheduling, small enough to balance.
const BLOCK: usize = 64;

/// The per-target sums of `plan` over the particles at `pos`, strengths included; `stats` adds
/// the potential and the nearest neighbour. The plane has its specialised kernels, trees and
/// cell list; space has the direct sum written for any dimension ([`direct_sums`]), the paper's
/// law each pair once where the CPU has AVX-512, and the interpolation treecode over an octree
/// for every law (the cell list is planar, and the scene refuses it in space; here it falls
/// back to the direct sum). The paper's tree code in the plane works on the tree `kept` holds
/// and leaves it there for the next evaluation.
pub fn pair_sums<const D: usize>(
    kept: &mut KeptTree,
    plan: &PairPlan,
    summation: Summation,
    choice: KernelChoice,
    pos: &Positions<D>,
    stats: bool,
) -> PairSums<D> {
    if plan.has_no_pairs() {
        // Every sum is zero, and the nearest neighbour does not matter to particles that do not
        // interact: a pass over the pairs (or a tree) would find nothing else.
        return PairSums::zeros(pos.len());
    }
    match pos.planar() {
        Some(plane) => same_type(planar_sums(kept, plan, summation, choice, plane, stats))
            .expect("with D = 2 the plane's sums are the caller's"),
        None => match summation {
            Summation::Tree(params) => {
                interpolation::sums(plan, pos, params, choice.kernel(), stats)
            }
            Summation::Direct | Summation::Cells => {
                let pairwise = || {
                    let space: &Positions<3> = (pos as &dyn std::any::Any).downcast_ref()?;
                    let sums = all_pairs_in_space(choice.kernel(), space, stats)?;
                    same_type(sums)
                };
                (choice.pairwise_allowed() && plan.is_paper())
                    .then(pairwise)
                    .flatten()
                    .unwrap_or_else(|| direct_sums(plan, choice.kernel(), pos, stats))
            }
        },
    }
}

/// [`pair_sums`] in the plane, by the summation asked for.
fn planar_sums(
    kept: &mut KeptTree,
    plan: &PairPlan,
    summation: Summation,
    choice: KernelChoice,
    pos: &Positions,
    stats: bool,
) -> PairSums {
    let kernel = choice.kernel();
    match summation {
        Summation::Tree(params) if plan.is_paper() => {
            tree::sums_keeping(kept, pos, params, kernel, stats)
        }
        Summation::Tree(params) => interpolation::sums(plan, pos, params, kernel, stats),
        Summation::Cells => cells::sums(plan, pos, kernel, stats),
        Summation::Direct => choice
            .pairwise_allowed()
            .then(|| all_pairs_of(kernel, plan, &pos.x, &pos.y, stats))
            .flatten()
            .unwrap_or_else(|| per_target(plan, kernel, pos, stats)),
    }
}

/// The direct sum target by target, in parallel over blocks of targets.
fn per_target(plan: &PairPlan, kernel: Kernel, pos: &Positions, stats: bool) -> PairSums {
    let n = pos.len();
    let mut sums = PairSums::zeros(n);
    let (x, y) = (&pos.x[..], &pos.y[..]);
    sums.x
        .par_chunks_mut(BLOCK)
        .zip(sums.y.par_chunks_mut(BLOCK))
        .zip(sums.potential.par_chunks_mut(BLOCK))
        .zip(sums.nearest_inverse.par_chunks_mut(BLOCK))
        .enumerate()
        .for_each(|(block, (((fx, fy), phi), near))| {
            for k in 0..fx.len() {
                let s = target_sums(plan, kernel, block * BLOCK + k, x, y, stats);
                fx[k] = s.fx;
                fy[k] = s.fy;
                phi[k] = s.potential;
                near[k] = s.nearest_inverse;
            }
        });
    sums
}

/// The direct sums of target i over every other particle.
pub fn target_sums(
    plan: &PairPlan,
    kernel: Kernel,
    i: usize,
    x: &[f64],
    y: &[f64],
    stats: bool,
) -> TargetSums {
    let (xi, yi) = (x[i], y[i]);
    if plan.is_paper() {
        return kernel.sums(xi, yi, x, y);
    }
    let a = plan.species_of(i);
    let mut total = TargetSums::default();
    for (b, range) in plan.ranges.iter().enumerate() {
        let term = plan.term(a, b);
        if term.strength == 0.0 {
            continue;
        }
        let (xs, ys) = (&x[range.clone()], &y[range.clone()]);
        let s = if term.is_paper() {
            kernel.sums(xi, yi, xs, ys)
        } else {
            kernel.law_sums(&term.terms, xi, yi, xs, ys, None, stats)
        };
        let mut potential = s.potential;
        if stats && range.contains(&i) && term.law.is_smooth_at_origin() {
            // The target met itself at r = 0.
            potential -= term.law.potential(0.0);
        }
        total.fx += term.strength * s.fx;
        total.fy += term.strength * s.fy;
        total.potential += term.strength * potential;
        total.nearest_inverse = total.nearest_inverse.max(s.nearest_inverse);
    }
    total
}
