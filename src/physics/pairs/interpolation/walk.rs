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
//! order, so the result does not depend on the number of threads. The same code sums in space
//! over an octree, with (p+1)³ proxies per cluster.

use super::clusters::ClusterTree;
use super::proxies::Chebyshev;
use crate::physics::pairs::kernel::Kernel;
use crate::physics::pairs::morton;
use crate::physics::pairs::plan::{PairPlan, PlannedTerm};
use crate::physics::pairs::sums::PairSums;
use crate::physics::pairs::tree::TreeParams;
use crate::physics::vectors::Positions;
use rayon::prelude::*;

/// One target's sums: the force's components, the potential and the inverse distance of its
/// nearest source.
#[derive(Debug, Clone, Copy)]
struct Sums<const D: usize> {
    force: [f64; D],
    potential: f64,
    nearest_inverse: f64,
}

impl<const D: usize> Default for Sums<D> {
    fn default() -> Self {
        Sums {
            force: [0.0; D],
            potential: 0.0,
            nearest_inverse: 0.0,
        }
    }
}

/// The far clusters and near leaves of the target batch with centre `centre` and radius
/// `radius` in the source tree.
fn interaction_lists<const D: usize>(
    (centre, radius): ([f64; D], f64),
    sources: &ClusterTree<D>,
    theta2: f64,
    proxy_count: usize,
) -> (Vec<u32>, Vec<u32>) {
    let (mut far, mut near) = (Vec::new(), Vec::new());
    if sources.nodes.is_empty() {
        return (far, near);
    }
    let mut stack = vec![0u32];
    while let Some(id) = stack.pop() {
        let node = sources.node(id);
        let distance2 = (1..D).fold(
            (centre[0] - node.centre[0]) * (centre[0] - node.centre[0]),
            |sum, k| sum + (centre[k] - node.centre[k]) * (centre[k] - node.centre[k]),
        );
        let reach = radius + node.radius;
        if reach * reach < theta2 * distance2 && node.len() > proxy_count {
            far.push(id);
        } else if node.is_leaf() {
            near.push(id);
        } else {
            stack.extend(node.children.iter().rev());
        }
    }
    (far, near)
}

/// The far proxies and near particles one batch gathers, kept from batch to batch so that their
/// buffers are allocated once per piece of work and sized before they are filled, instead of
/// grown from empty for every batch: in space the copying was a seventh of an evaluation, a
/// third of it in growing the buffers.
#[derive(Default)]
struct Gathered {
    far_points: [Vec<f64>; 3],
    far_w: Vec<f64>,
    near_points: [Vec<f64>; 3],
}

/// What one source species adds to the targets of one batch.
#[allow(clippy::too_many_arguments)]
fn add_species<const D: usize>(
    targets: &ClusterTree<D>,
    leaf: u32,
    sources: &ClusterTree<D>,
    term: &PlannedTerm,
    theta2: f64,
    proxy_count: usize,
    kernel: Kernel,
    stats: bool,
    gathered: &mut Gathered,
    out: &mut [Sums<D>],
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
    let (far, near) = interaction_lists((batch.centre, batch.radius), sources, theta2, proxy_count);
    let Gathered {
        far_points,
        far_w,
        near_points,
    } = gathered;
    let near_count: usize = near.iter().map(|&id| sources.node(id).len()).sum();
    for (columns, count) in [
        (&mut *far_points, far.len() * proxy_count),
        (&mut *near_points, near_count),
    ] {
        for column in columns.iter_mut() {
            column.clear();
            column.reserve(count);
        }
    }
    far_w.clear();
    far_w.reserve(far.len() * proxy_count);
    for &id in &far {
        let proxies = sources.proxies[id as usize]
            .as_ref()
            .expect("far clusters have proxies");
        for (column, points) in far_points.iter_mut().zip(proxies.points()) {
            column.extend_from_slice(points);
        }
        far_w.extend_from_slice(&proxies.weight);
    }
    for &id in &near {
        let node = sources.node(id);
        for (column, points) in near_points
            .iter_mut()
            .zip(sources.points(node.start, node.end))
        {
            column.extend_from_slice(points);
        }
    }
    // The kernels read the first D columns; in the plane the third is given as the first, as
    // the planar kernels do.
    fn columns<const D: usize>(points: &[Vec<f64>; 3]) -> [&[f64]; 3] {
        std::array::from_fn(|k| {
            if k < D {
                &points[k][..]
            } else {
                &points[0][..]
            }
        })
    }
    let (near_columns, far_columns) = (columns::<D>(near_points), columns::<D>(far_points));
    let c = term.strength;
    for (k, o) in (batch.start..batch.end).zip(out.iter_mut()) {
        let target: [f64; 3] = std::array::from_fn(|axis| {
            if axis < D {
                targets.coordinates[axis][k]
            } else {
                0.0
            }
        });
        let (near_force, near_potential, near_inverse) =
            kernel.law_sums_in::<D>(&term.terms, target, near_columns, None, stats);
        let (far_force, far_potential) = if far_w.is_empty() {
            ([0.0; 3], 0.0)
        } else {
            let (force, potential, _) =
                kernel.law_sums_in::<D>(&term.terms, target, far_columns, Some(far_w), stats);
            (force, potential)
        };
        for axis in 0..D {
            o.force[axis] += c * (near_force[axis] + far_force[axis]);
        }
        o.potential += c * (near_potential - self_potential + far_potential);
        o.nearest_inverse = o.nearest_inverse.max(near_inverse);
    }
}

/// The per-target sums of every species pair of `plan` by the interpolation treecode, with θ,
/// the degree and the leaf size of `params`; the nearest neighbour comes from the near field.
pub fn sums<const D: usize>(
    plan: &PairPlan,
    pos: &Positions<D>,
    params: TreeParams,
    kernel: Kernel,
    stats: bool,
) -> PairSums<D> {
    let n = pos.len();
    let chebyshev = Chebyshev::new(params.degree);
    let proxy_count = chebyshev.points::<D>();
    let theta2 = params.theta * params.theta;
    let trees: Vec<ClusterTree<D>> = plan
        .ranges
        .iter()
        .map(|r| {
            ClusterTree::build(
                std::array::from_fn(|k| &pos.component(k)[r.clone()]),
                params.leaf_size,
                &chebyshev,
            )
        })
        .collect();
    let mut result = PairSums::zeros(n);
    for (a, range) in plan.ranges.iter().enumerate() {
        let targets = &trees[a];
        // Every target's sums in the tree's order, each leaf's batch a stretch of its own: the
        // leaves are split off depth first, so they follow one another through that order.
        let mut sorted = vec![Sums::default(); range.len()];
        let mut batches = Vec::with_capacity(targets.leaves.len());
        let mut rest = &mut sorted[..];
        for &leaf in &targets.leaves {
            let (out, tail) = rest.split_at_mut(targets.node(leaf).len());
            batches.push((leaf, out));
            rest = tail;
        }
        debug_assert!(rest.is_empty());
        batches
            .par_iter_mut()
            .for_each_init(Gathered::default, |gathered, (leaf, out)| {
                for (b, sources) in trees.iter().enumerate() {
                    let term = plan.term(a, b);
                    if term.strength != 0.0 {
                        add_species(
                            targets,
                            *leaf,
                            sources,
                            term,
                            theta2,
                            proxy_count,
                            kernel,
                            stats,
                            gathered,
                            out,
                        );
                    }
                }
            });
        write_back(
            &sorted,
            &morton::ranks(&targets.order),
            range,
            stats,
            &mut result,
        );
    }
    result
}

/// The species' sums in `sorted` (the tree's order) back to the particles of `range` in
/// `result`: each particle reads its sums at its rank in the tree, so that every thread writes
/// its own stretch of each array.
fn write_back<const D: usize>(
    sorted: &[Sums<D>],
    ranks: &[usize],
    range: &std::ops::Range<usize>,
    stats: bool,
    result: &mut PairSums<D>,
) {
    let component = |axis: usize, out: &mut [f64]| {
        out.par_iter_mut()
            .zip(ranks)
            .for_each(|(o, &k)| *o = sorted[k].force[axis]);
    };
    component(0, &mut result.x[range.clone()]);
    component(1, &mut result.y[range.clone()]);
    if D == 3 {
        component(2, &mut result.z[range.clone()]);
    }
    if stats {
        result.potential[range.clone()]
            .par_iter_mut()
            .zip(&mut result.nearest_inverse[range.clone()])
            .zip(ranks)
            .for_each(|((potential, nearest_inverse), &k)| {
                (*potential, *nearest_inverse) = (sorted[k].potential, sorted[k].nearest_inverse);
            });
    }
}
