//! A tree code for the pair sums at large n: the same (Σ dx/r³, Σ dy/r³, Σ 1/r, max 1/r) per
//! target as the direct kernel, in O(n log n) instead of O(n²).
//!
//! Particles are sorted along a Morton (Z-order) curve, so every node of the quadtree is a
//! contiguous range of the sorted arrays. Each node carries the Cartesian multipole moments
//! M_α = Σ_s (s − c)^α of its particles about their centroid c, up to total degree [`ORDER`]
//! (leaves from their particles, parents by shifting their children's moments). For every target
//! leaf T the tree is walked once: a node C whose radius r_C and T's radius r_T satisfy
//! r_C + r_T < θ |c_C − c_T| is far, and its moments are converted into a local Taylor expansion
//! of the potential about T's centroid; any other leaf is near, and its particles interact with
//! T's through the direct SIMD kernel. The potential at each target is then its local expansion
//! plus the near sums, and the force is minus the expansion's gradient plus the near sums.
//!
//! The kernel 1/|x| in the plane is not the planar harmonic one (log |x|), so the complex-variable
//! expansions of 2D FMM do not apply; the Taylor coefficients of 1/|x| come from the recurrence
//! k |x|² a_α + (2k − 1) Σ_i x_i a_{α−e_i} + (k − 1) Σ_i a_{α−2e_i} = 0, k = |α|
//! (Lindsay and Krasny, J. Comput. Phys. 172, 2001), which holds in any dimension.
//!
//! Every target leaf is evaluated independently in a fixed order, so the result does not depend
//! on the number of threads. θ → 0 opens every node and gives the direct sum, to the 4e-9 per
//! pair of the near-field kernel (one Newton step: far below the expansions' error).

use super::build::Tree;
use super::expansion::{apply, local_shift_terms, monomials, TERMS};
use super::far::add_far_field;
use super::far::{local_field, LeafExpansion};
use super::kept::KeptTree;
use super::params::TreeParams;
use crate::physics::pairs::kernel::Kernel;
use crate::physics::pairs::sums::{PairSums, TargetSums};
use crate::physics::vectors::Positions;
use rayon::prelude::*;

/// One independent piece of the evaluation: a subtree of target nodes with their local
/// expansions, and the near-field pairs of its leaves.
struct Subtree<'a> {
    root: u32,
    /// Local expansions of nodes[root..subtree_end].
    locals: &'a mut [[f64; TERMS]],
}

/// The pairs of nodes a walk found: (target, source) to convert from multipoles to locals, and
/// (target leaf, source leaf) to sum directly.
#[derive(Default)]
struct Pairs {
    far: Vec<(u32, u32)>,
    near: Vec<(u32, u32)>,
}

/// Walks target node `a` against source node `b` (dual tree traversal): a far pair is listed for
/// a multipole-to-local conversion, two near leaves for a direct sum, and otherwise the larger
/// node is opened.
fn interact(tree: &Tree, pairs: &mut Pairs, theta2: f64, a: u32, b: u32) {
    let (target, source) = (tree.node(a), tree.node(b));
    let (dx, dy) = (
        target.centre.0 - source.centre.0,
        target.centre.1 - source.centre.1,
    );
    let reach = target.radius + source.radius;
    if reach * reach < theta2 * (dx * dx + dy * dy) {
        pairs.far.push((a, b));
        return;
    }
    match (target.is_leaf(), source.is_leaf()) {
        (true, true) => pairs.near.push((a, b)),
        (false, true) => {
            for &child in &target.children {
                interact(tree, pairs, theta2, child, b);
            }
        }
        (true, false) => {
            for &child in &source.children {
                interact(tree, pairs, theta2, a, child);
            }
        }
        (false, false) => {
            if target.radius >= source.radius {
                for &child in &target.children {
                    interact(tree, pairs, theta2, child, b);
                }
            } else {
                for &child in &source.children {
                    interact(tree, pairs, theta2, a, child);
                }
            }
        }
    }
}

/// The per-target sums by the tree code, with the pair kernel `kernel` for the near field;
/// without `with_potential` the potential and the nearest neighbour are left at zero, which
/// saves a tenth of the near-field work.
pub fn sums(pos: &Positions, params: TreeParams, kernel: Kernel, with_potential: bool) -> PairSums {
    sums_keeping(
        &mut KeptTree::default(),
        pos,
        params,
        kernel,
        with_potential,
    )
}

/// [`sums`] on the tree `kept` holds, refitted to `pos` where it still fits them (and built
/// there otherwise), which it then keeps for the next evaluation.
pub fn sums_keeping(
    kept: &mut KeptTree,
    pos: &Positions,
    params: TreeParams,
    kernel: Kernel,
    with_potential: bool,
) -> PairSums {
    let n = pos.len();
    if n == 0 {
        return PairSums::default();
    }
    let tree = kept.at(pos, params.leaf_size);
    let mut sorted = vec![TargetSums::default(); n];
    let roots = tree.work_roots();
    // Split the locals and the sorted output into one disjoint piece per work root (each
    // subtree is a contiguous range of nodes and of particles).
    let mut locals = vec![[0.0; TERMS]; tree.nodes.len()];
    let mut pieces = Vec::with_capacity(roots.len());
    let (mut locals_rest, mut out_rest) = (&mut locals[..], &mut sorted[..]);
    let (mut node_offset, mut particle_offset) = (0u32, 0usize);
    for &root in &roots {
        let node = tree.node(root);
        // Work roots are in pre-order, so only ancestors (which hold no locals) lie between.
        let (_, tail) = locals_rest.split_at_mut((root - node_offset) as usize);
        let (mine, tail) = tail.split_at_mut((node.subtree_end - root) as usize);
        locals_rest = tail;
        node_offset = node.subtree_end;
        debug_assert_eq!(node.start, particle_offset);
        let (out, tail) = out_rest.split_at_mut(node.end - node.start);
        out_rest = tail;
        particle_offset = node.end;
        pieces.push((Subtree { root, locals: mine }, out));
    }
    let theta2 = params.theta * params.theta;
    pieces.par_iter_mut().for_each(|(piece, out)| {
        evaluate_subtree(tree, piece, theta2, kernel, with_potential, out);
    });
    // Back to the particles' order: each particle reads its sums where the tree put it, so
    // that every thread writes its own stretch of each array.
    let mut result = PairSums::zeros(n);
    let forces = result.x.par_iter_mut().zip(&mut result.y).zip(&tree.ranks);
    if with_potential {
        forces
            .zip(&mut result.potential)
            .zip(&mut result.nearest_inverse)
            .for_each(|((((x, y), &k), potential), nearest_inverse)| {
                let s = &sorted[k];
                (*x, *y, *potential, *nearest_inverse) =
                    (s.fx, s.fy, s.potential, s.nearest_inverse);
            });
    } else {
        forces.for_each(|((x, y), &k)| (*x, *y) = (sorted[k].fx, sorted[k].fy));
    }
    result
}

fn evaluate_subtree(
    tree: &Tree,
    piece: &mut Subtree,
    theta2: f64,
    kernel: Kernel,
    with_potential: bool,
    out: &mut [TargetSums],
) {
    let mut pairs = Pairs::default();
    interact(tree, &mut pairs, theta2, piece.root, 0);
    let Pairs { mut far, mut near } = pairs;
    let root = piece.root;
    // The far field of every target node, its sources in the walk's order (a stable sort).
    far.sort_by_key(|&(a, _)| a);
    for group in far.chunk_by(|p, q| p.0 == q.0) {
        let local = &mut piece.locals[(group[0].0 - root) as usize];
        add_far_field(tree, group, local, kernel);
    }
    // Downward pass: pre-order visits parents before children.
    let end = tree.node(root).subtree_end;
    for id in root..end {
        let node = tree.node(id);
        for &child in &node.children {
            let c = tree.node(child);
            let shift = monomials(c.centre.0 - node.centre.0, c.centre.1 - node.centre.1);
            let (parent_local, child_local) = {
                let (head, tail) = piece.locals.split_at_mut((child - root) as usize);
                (head[(id - root) as usize], &mut tail[0])
            };
            apply(local_shift_terms(), &parent_local, &shift, child_local);
        }
    }
    // Near field. The pairs of leaves within this piece that the walk listed both ways (most
    // of them) are computed once by the kernel's near-field tile where it has one, and added to
    // both leaves; every other source leaf is gathered into one contiguous buffer per target
    // leaf and summed target by target.
    near.sort_by_key(|&(a, _)| a);
    let (first_particle, last_particle) = (tree.node(root).start, tree.node(root).end);
    let (piece_x, piece_y) = (
        &tree.x[first_particle..last_particle],
        &tree.y[first_particle..last_particle],
    );
    let local_range = |id: u32| {
        let node = tree.node(id);
        node.start - first_particle..node.end - first_particle
    };
    let both_ways = {
        let mut listed = near.clone();
        listed.sort_unstable();
        move |a: u32, b: u32| listed.binary_search(&(b, a)).is_ok()
    };
    let tiled = kernel.has_near_field_pairs();
    let once = |a: u32, b: u32| tiled && (root..end).contains(&b) && both_ways(a, b);
    let width = Kernel::near_field_sums_per_particle(with_potential);
    let mut once_sums = vec![0.0; if tiled { width * piece_x.len() } else { 0 }];
    for &(a, b) in near.iter().filter(|&&(a, b)| a <= b && once(a, b)) {
        kernel.near_field_pairs(
            piece_x,
            piece_y,
            local_range(a),
            local_range(b),
            a == b,
            with_potential,
            &mut once_sums,
        );
    }
    let (force_scale, inverse_scale) = Kernel::NEAR_FIELD_SCALES;
    let m = piece_x.len();
    let once_sum = |k: usize, q: usize, scale: f64| {
        if tiled && q < width {
            once_sums[q * m + k] / scale
        } else {
            0.0
        }
    };
    let (mut near_x, mut near_y) = (Vec::new(), Vec::new());
    let mut far_field = Vec::new();
    for group in near.chunk_by(|p, q| p.0 == q.0) {
        let leaf = group[0].0;
        let target = tree.node(leaf);
        near_x.clear();
        near_y.clear();
        for &(_, b) in group.iter().filter(|&&(a, b)| !once(a, b)) {
            let source = tree.node(b);
            near_x.extend_from_slice(&tree.x[source.start..source.end]);
            near_y.extend_from_slice(&tree.y[source.start..source.end]);
        }
        let expansion = LeafExpansion {
            local: &piece.locals[(leaf - root) as usize],
            centre: target.centre,
            x: &tree.x[target.start..target.end],
            y: &tree.y[target.start..target.end],
        };
        local_field(expansion, with_potential, kernel, &mut far_field);
        for (k, &(far_phi, far_gx, far_gy)) in (target.start..target.end).zip(&far_field) {
            let (xi, yi) = (tree.x[k], tree.y[k]);
            let gathered = if near_x.is_empty() {
                TargetSums::default()
            } else {
                kernel.near_field_sums(xi, yi, &near_x, &near_y, with_potential)
            };
            let local_k = k - first_particle;
            // Σ (x_i − x_j)/r³ = −∇_i Σ 1/r.
            out[local_k] = TargetSums {
                fx: gathered.fx + once_sum(local_k, 0, force_scale) - far_gx,
                fy: gathered.fy + once_sum(local_k, 1, force_scale) - far_gy,
                potential: gathered.potential + once_sum(local_k, 2, inverse_scale) + far_phi,
                nearest_inverse: gathered
                    .nearest_inverse
                    .max(once_sum(local_k, 3, inverse_scale)),
            };
        }
    }
}
