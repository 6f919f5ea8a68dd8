//! The barycentric Lagrange treecode (Wang, Krasny and Tlupova, "A kernel-independent treecode
//! based on barycentric Lagrange interpolation", Commun. Comput. Phys. 28, 2020): the fast
//! summation of every interaction law other than the paper's, which has its own Cartesian tree
//! code.
//!
//! The kernel is only ever evaluated, never expanded, so one code serves every law: a source
//! cluster C acts on a batch of targets B (a leaf of the targets' tree) through its proxies when
//! r_B + r_C < θ |c_B − c_C| and C has more particles than proxies; a leaf that is not far
//! acts through its particles; any other node is opened. For every batch the far proxies and the
//! near particles are gathered into two contiguous buffers, and each target sums over them with
//! the law's SIMD kernel. The interpolation error falls geometrically with the degree p and with
//! θ (for 1/|x|, about θ^p); θ = 0 is the direct sum. Every target's sum is taken in a fixed
//! order, so the result does not depend on the number of threads.

use super::clusters::ClusterTree;
use super::proxies::Chebyshev;
use crate::physics::pairs::kernel::Kernel;
use crate::physics::pairs::plan::{PairPlan, PlannedTerm};
use crate::physics::pairs::sums::{PairSums, TargetSums};
use crate::physics::pairs::tree::TreeParams;
use crate::physics::vectors::Positions;
use rayon::prelude::*;

/// The far clusters and near leaves of target batch `batch` in the source tree.
fn interaction_lists(
    batch: (f64, f64, f64),
    sources: &ClusterTree,
    theta2: f64,
    proxy_count: usize,
) -> (Vec<u32>, Vec<u32>) {
    let (cx, cy, radius) = batch;
    let (mut far, mut near) = (Vec::new(), Vec::new());
    if sources.nodes.is_empty() {
        return (far, near);
    }
    let mut stack = vec![0u32];
    while let Some(id) = stack.pop() {
        let node = sources.node(id);
        let (dx, dy) = (cx - node.centre.0, cy - node.centre.1);
        let reach = radius + node.radius;
        if reach * reach < theta2 * (dx * dx + dy * dy) && node.len() > proxy_count {
            far.push(id);
        } else if node.is_leaf() {
            near.push(id);
        } else {
            stack.extend(node.children.iter().rev());
        }
    }
    (far, near)
}

/// What one source species adds to the targets of one batch.
#[allow(clippy::too_many_arguments)]
fn add_species(
    targets: &ClusterTree,
    leaf: u32,
    sources: &ClusterTree,
    term: &PlannedTerm,
    theta2: f64,
    proxy_count: usize,
    kernel: Kernel,
    stats: bool,
    out: &mut [TargetSums],
) {
    let batch = targets.node(leaf);
    // Within one species every target is among its own near sources; a law finite at r = 0
    // (the kernels then keep the pair at r = 0) adds V(0) for it, which is no pair.
    let self_potential =
        if stats && std::ptr::eq(targets, sources) && term.law.is_smooth_at_origin() {
            term.law.potential(0.0)
        } else {
            0.0
        };
    let (far, near) = interaction_lists(
        (batch.centre.0, batch.centre.1, batch.radius),
        sources,
        theta2,
        proxy_count,
    );
    let (mut far_x, mut far_y, mut far_w) = (Vec::new(), Vec::new(), Vec::new());
    for &id in &far {
        let proxies = sources.proxies[id as usize]
            .as_ref()
            .expect("far clusters have proxies");
        far_x.extend_from_slice(&proxies.x);
        far_y.extend_from_slice(&proxies.y);
        far_w.extend_from_slice(&proxies.weight);
    }
    let (mut near_x, mut near_y) = (Vec::new(), Vec::new());
    for &id in &near {
        let node = sources.node(id);
        near_x.extend_from_slice(&sources.x[node.start..node.end]);
        near_y.extend_from_slice(&sources.y[node.start..node.end]);
    }
    let c = term.strength;
    for (k, o) in (batch.start..batch.end).zip(out.iter_mut()) {
        let (xi, yi) = (targets.x[k], targets.y[k]);
        let near_sums = kernel.law_sums(&term.terms, xi, yi, &near_x, &near_y, None, stats);
        let far_sums = if far_x.is_empty() {
            TargetSums::default()
        } else {
            kernel.law_sums(&term.terms, xi, yi, &far_x, &far_y, Some(&far_w), stats)
        };
        o.fx += c * (near_sums.fx + far_sums.fx);
        o.fy += c * (near_sums.fy + far_sums.fy);
        o.potential += c * (near_sums.potential - self_potential + far_sums.potential);
        o.nearest_inverse = o.nearest_inverse.max(near_sums.nearest_inverse);
    }
}

/// The per-target sums of every species pair of `plan` by the interpolation treecode, with θ,
/// the degree and the leaf size of `params`; the nearest neighbour comes from the near field.
pub fn sums(
    plan: &PairPlan,
    pos: &Positions,
    params: TreeParams,
    kernel: Kernel,
    stats: bool,
) -> PairSums {
    let n = pos.len();
    let chebyshev = Chebyshev::new(params.degree);
    let proxy_count = chebyshev.points();
    let theta2 = params.theta * params.theta;
    let trees: Vec<ClusterTree> = plan
        .ranges
        .iter()
        .map(|r| {
            ClusterTree::build(
                &pos.x[r.clone()],
                &pos.y[r.clone()],
                params.leaf_size,
                &chebyshev,
            )
        })
        .collect();
    let mut result = PairSums::zeros(n);
    for (a, range) in plan.ranges.iter().enumerate() {
        let targets = &trees[a];
        let batches: Vec<Vec<TargetSums>> = targets
            .leaves
            .par_iter()
            .map(|&leaf| {
                let mut out = vec![TargetSums::default(); targets.node(leaf).len()];
                for (b, sources) in trees.iter().enumerate() {
                    let term = plan.term(a, b);
                    if term.strength != 0.0 {
                        add_species(
                            targets,
                            leaf,
                            sources,
                            term,
                            theta2,
                            proxy_count,
                            kernel,
                            stats,
                            &mut out,
                        );
                    }
                }
                out
            })
            .collect();
        for (&leaf, out) in targets.leaves.iter().zip(batches) {
            let batch = targets.node(leaf);
            for (k, s) in (batch.start..batch.end).zip(out) {
                let i = range.start + targets.order[k];
                result.x[i] = s.fx;
                result.y[i] = s.fy;
                if stats {
                    result.potential[i] = s.potential;
                    result.nearest_inverse[i] = s.nearest_inverse;
                }
            }
        }
    }
    result
}
