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

use crate::forces::Positions;
use crate::kernel::{Kernel, PairSums, Sums};
use rayon::prelude::*;
use std::sync::OnceLock;

/// Total degree of the multipole and local expansions; the error falls like θ^(ORDER+1).
pub const ORDER: usize = 6;

/// Number of monomials x^a y^b with a + b ≤ ORDER.
const TERMS: usize = (ORDER + 1) * (ORDER + 2) / 2;

/// Deepest level of the quadtree: 31 bits per axis in the Morton code.
const MAX_LEVEL: u32 = 31;

/// How the tree is built and how far it reaches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeParams {
    /// Opening angle θ: a node acts through its expansion on a leaf when the sum of their radii
    /// is below θ times the distance of their centroids. Smaller is more accurate and slower; 0
    /// is the direct sum.
    pub theta: f64,
    /// Most particles in a leaf (more only where particles coincide to 31 bits).
    pub leaf_size: usize,
}

/// θ = 0.45 keeps the rms force error below 1e-4 on every distribution tested, the hardest being
/// a regular grid, whose forces nearly cancel (7.2e-5; a uniform disk: 6e-7), at about 1.2 × 10⁶
/// particles/s for n = 10⁶ on 2 cores. Error and speed for other θ: `confine bench`.
pub const DEFAULT_THETA: f64 = 0.45;

/// A bound on the relative energy error at [`DEFAULT_THETA`] (measured: at most 7.3e-7 on the
/// distributions of tests/scale.rs, which checks it).
pub const ENERGY_ERROR_AT_DEFAULT_THETA: f64 = 2e-6;

/// Leaves of up to 128 particles balance the direct near-field work against the expansions.
pub const DEFAULT_LEAF_SIZE: usize = 128;

impl Default for TreeParams {
    fn default() -> TreeParams {
        TreeParams {
            theta: DEFAULT_THETA,
            leaf_size: DEFAULT_LEAF_SIZE,
        }
    }
}

/// Index of the monomial x^a y^b in the graded order 1, x, y, x², xy, y², …
const fn index(a: usize, b: usize) -> usize {
    let k = a + b;
    k * (k + 1) / 2 + b
}

/// The exponents (a, b) of every index.
fn exponents() -> &'static [(usize, usize); TERMS] {
    static TABLE: OnceLock<[(usize, usize); TERMS]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut table = [(0, 0); TERMS];
        for k in 0..=ORDER {
            for b in 0..=k {
                table[index(k - b, b)] = (k - b, b);
            }
        }
        table
    })
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// x^a y^b for every monomial of degree ≤ ORDER.
fn monomials(x: f64, y: f64) -> [f64; TERMS] {
    let mut out = [0.0; TERMS];
    out[0] = 1.0;
    for k in 1..=ORDER {
        for b in 0..k {
            // x^(a) y^b = x · x^(a−1) y^b, and the last one of the degree y · y^(k−1).
            out[index(k - b, b)] = x * out[index(k - 1 - b, b)];
        }
        out[index(0, k)] = y * out[index(0, k - 1)];
    }
    out
}

/// Taylor coefficients a_α = ∂^α(1/|x|)/α! at (x, y), |α| ≤ ORDER, by the recurrence above.
fn taylor_coefficients(x: f64, y: f64) -> [f64; TERMS] {
    let mut a = [0.0; TERMS];
    let inv_r2 = 1.0 / (x * x + y * y);
    a[0] = inv_r2.sqrt();
    for k in 1..=ORDER {
        let (first, second) = ((2 * k - 1) as f64, (k - 1) as f64);
        let scale = -inv_r2 / k as f64;
        for b in 0..=k {
            let i = k - b;
            let mut s = 0.0;
            if i >= 1 {
                s += first * x * a[index(i - 1, b)];
            }
            if b >= 1 {
                s += first * y * a[index(i, b - 1)];
            }
            if i >= 2 {
                s += second * a[index(i - 2, b)];
            }
            if b >= 2 {
                s += second * a[index(i, b - 2)];
            }
            a[index(i, b)] = scale * s;
        }
    }
    a
}

/// One term of a translation: out[to] += coefficient · input[from] · other[with].
#[derive(Debug, Clone, Copy)]
struct Term {
    to: u8,
    from: u8,
    with: u8,
    coefficient: f64,
}

/// Multipole to local: the potential of moments M about c_C at c_T + v is
/// Σ_β L_β v^β with L_β = Σ_α (−1)^|α| C(α+β, α) a_{α+β}(c_T − c_C) M_α, truncated at
/// |α| + |β| ≤ ORDER so the neglected terms are all of one order.
fn multipole_to_local_terms() -> &'static [Term] {
    static TERMS_TABLE: OnceLock<Vec<Term>> = OnceLock::new();
    TERMS_TABLE.get_or_init(|| {
        let mut terms = Vec::new();
        for (beta, &(ba, bb)) in exponents().iter().enumerate() {
            for (alpha, &(aa, ab)) in exponents().iter().enumerate() {
                if aa + ab + ba + bb > ORDER {
                    continue;
                }
                let sign = if (aa + ab) % 2 == 0 { 1.0 } else { -1.0 };
                terms.push(Term {
                    to: beta as u8,
                    from: alpha as u8,
                    with: index(aa + ba, ab + bb) as u8,
                    coefficient: sign * binomial(aa + ba, aa) * binomial(ab + bb, ab),
                });
            }
        }
        terms
    })
}

/// Multipole to multipole: moments about a child's centroid shifted by d = c_child − c_parent,
/// M_α(parent) += Σ_{κ ≤ α} C(α, κ) M_κ(child) d^{α−κ}.
fn multipole_shift_terms() -> &'static [Term] {
    static TERMS_TABLE: OnceLock<Vec<Term>> = OnceLock::new();
    TERMS_TABLE.get_or_init(|| {
        let mut terms = Vec::new();
        for (alpha, &(aa, ab)) in exponents().iter().enumerate() {
            for (kappa, &(ka, kb)) in exponents().iter().enumerate() {
                if ka > aa || kb > ab {
                    continue;
                }
                terms.push(Term {
                    to: alpha as u8,
                    from: kappa as u8,
                    with: index(aa - ka, ab - kb) as u8,
                    coefficient: binomial(aa, ka) * binomial(ab, kb),
                });
            }
        }
        terms
    })
}

fn apply(terms: &[Term], input: &[f64; TERMS], other: &[f64; TERMS], out: &mut [f64; TERMS]) {
    for t in terms {
        out[t.to as usize] += t.coefficient * input[t.from as usize] * other[t.with as usize];
    }
}

#[derive(Debug, Clone)]
struct Node {
    /// The node's particles: sorted[start..end].
    start: usize,
    end: usize,
    /// Indices of the children in `Tree::nodes`; empty for a leaf.
    children: Vec<u32>,
    centre: (f64, f64),
    /// Largest distance of a particle from the centre (an upper bound for inner nodes).
    radius: f64,
    /// Nodes are stored in depth-first pre-order: this node's subtree is nodes[id..subtree_end].
    subtree_end: u32,
    level: u32,
}

impl Node {
    fn is_leaf(&self) -> bool {
        self.children.is_empty()
    }
}

/// The quadtree over one set of positions.
struct Tree {
    /// Sorted position k is original particle `order[k]`.
    order: Vec<usize>,
    x: Vec<f64>,
    y: Vec<f64>,
    nodes: Vec<Node>,
    moments: Vec<[f64; TERMS]>,
    /// Leaves in Morton order: their ranges tile 0..n.
    leaves: Vec<u32>,
}

/// Spreads the low 32 bits of v to the even bits of a u64.
fn spread_bits(v: u64) -> u64 {
    let mut v = v & 0xFFFF_FFFF;
    v = (v | (v << 16)) & 0x0000_FFFF_0000_FFFF;
    v = (v | (v << 8)) & 0x00FF_00FF_00FF_00FF;
    v = (v | (v << 4)) & 0x0F0F_0F0F_0F0F_0F0F;
    v = (v | (v << 2)) & 0x3333_3333_3333_3333;
    v = (v | (v << 1)) & 0x5555_5555_5555_5555;
    v
}

impl Tree {
    fn build(pos: &Positions, leaf_size: usize) -> Tree {
        let n = pos.len();
        let (mut xmin, mut xmax, mut ymin, mut ymax) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (&x, &y) in pos.x.iter().zip(&pos.y) {
            xmin = xmin.min(x);
            xmax = xmax.max(x);
            ymin = ymin.min(y);
            ymax = ymax.max(y);
        }
        let side = (xmax - xmin).max(ymax - ymin);
        let cells = (1u64 << MAX_LEVEL) as f64;
        let scale = if side > 0.0 { cells / side } else { 0.0 };
        let quantise = |v: f64, low: f64| ((v - low) * scale).clamp(0.0, cells - 1.0) as u64;
        let mut keyed: Vec<(u64, usize)> = (0..n)
            .into_par_iter()
            .map(|i| {
                let code = spread_bits(quantise(pos.x[i], xmin))
                    | (spread_bits(quantise(pos.y[i], ymin)) << 1);
                (code, i)
            })
            .collect();
        // Keys are unique (the index breaks ties), so the order is the same for any thread count.
        keyed.par_sort_unstable();
        let codes: Vec<u64> = keyed.iter().map(|k| k.0).collect();
        let order: Vec<usize> = keyed.iter().map(|k| k.1).collect();
        let x: Vec<f64> = order.iter().map(|&i| pos.x[i]).collect();
        let y: Vec<f64> = order.iter().map(|&i| pos.y[i]).collect();

        let mut tree = Tree {
            order,
            x,
            y,
            nodes: Vec::new(),
            moments: Vec::new(),
            leaves: Vec::new(),
        };
        if n > 0 {
            tree.split(&codes, 0, n, 0, leaf_size.max(1));
            tree.compute_moments();
        }
        tree
    }

    /// Adds the node for sorted[start..end] at `level` and, below it, its children; returns its
    /// index. Children are split by the Morton digit of `level`.
    fn split(
        &mut self,
        codes: &[u64],
        start: usize,
        end: usize,
        level: u32,
        leaf_size: usize,
    ) -> u32 {
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            start,
            end,
            children: Vec::new(),
            centre: (0.0, 0.0),
            radius: 0.0,
            subtree_end: id + 1,
            level,
        });
        if end - start <= leaf_size || level >= MAX_LEVEL {
            self.leaves.push(id);
            return id;
        }
        let shift = 2 * (MAX_LEVEL - 1 - level);
        let mut children = Vec::with_capacity(4);
        let mut from = start;
        for d in 0..4u64 {
            // Within the node every higher digit is equal, so the codes are sorted by this one.
            let to = from + codes[from..end].partition_point(|&c| (c >> shift) & 3 <= d);
            if to > from {
                children.push(self.split(codes, from, to, level + 1, leaf_size));
            }
            from = to;
        }
        let subtree_end = self.nodes.len() as u32;
        let node = &mut self.nodes[id as usize];
        node.children = children;
        node.subtree_end = subtree_end;
        id
    }

    fn compute_moments(&mut self) {
        let mut moments = vec![[0.0; TERMS]; self.nodes.len()];
        // Children always have larger indices than their parent: visit in reverse.
        for id in (0..self.nodes.len()).rev() {
            let node = &self.nodes[id];
            let (start, end) = (node.start, node.end);
            let count = (end - start) as f64;
            let cx = self.x[start..end].iter().sum::<f64>() / count;
            let cy = self.y[start..end].iter().sum::<f64>() / count;
            let mut m = [0.0; TERMS];
            let mut radius: f64 = 0.0;
            if node.is_leaf() {
                for k in start..end {
                    let (ux, uy) = (self.x[k] - cx, self.y[k] - cy);
                    radius = radius.max(ux.hypot(uy));
                    let powers = monomials(ux, uy);
                    for (mi, p) in m.iter_mut().zip(powers) {
                        *mi += p;
                    }
                }
            } else {
                for &child in &node.children {
                    let c = &self.nodes[child as usize];
                    let (dx, dy) = (c.centre.0 - cx, c.centre.1 - cy);
                    radius = radius.max(dx.hypot(dy) + c.radius);
                    apply(
                        multipole_shift_terms(),
                        &moments[child as usize],
                        &monomials(dx, dy),
                        &mut m,
                    );
                }
            }
            moments[id] = m;
            let node = &mut self.nodes[id];
            node.centre = (cx, cy);
            node.radius = radius;
        }
        self.moments = moments;
    }
}

/// Local to local: the expansion about a parent's centroid re-centred on a child's, s =
/// c_child − c_parent: L_κ(child) += Σ_{β ≥ κ} C(β, κ) L_β(parent) s^{β−κ}.
fn local_shift_terms() -> &'static [Term] {
    static TERMS_TABLE: OnceLock<Vec<Term>> = OnceLock::new();
    TERMS_TABLE.get_or_init(|| {
        let mut terms = Vec::new();
        for (kappa, &(ka, kb)) in exponents().iter().enumerate() {
            for (beta, &(ba, bb)) in exponents().iter().enumerate() {
                if ka > ba || kb > bb {
                    continue;
                }
                terms.push(Term {
                    to: kappa as u8,
                    from: beta as u8,
                    with: index(ba - ka, bb - kb) as u8,
                    coefficient: binomial(ba, ka) * binomial(bb, kb),
                });
            }
        }
        terms
    })
}

/// Depth at which the tree is cut into independent pieces of work: up to 4⁴ = 256 subtrees,
/// enough to balance any thread count this runs on.
const WORK_LEVEL: u32 = 4;

/// One independent piece of the evaluation: a subtree of target nodes with their local
/// expansions, and the near-field pairs of its leaves.
struct Subtree<'a> {
    root: u32,
    /// Local expansions of nodes[root..subtree_end].
    locals: &'a mut [[f64; TERMS]],
}

impl Tree {
    /// The roots of the pieces of work: nodes at WORK_LEVEL and leaves above it, in pre-order.
    fn work_roots(&self) -> Vec<u32> {
        let mut roots = Vec::new();
        let mut stack = vec![0u32];
        while let Some(id) = stack.pop() {
            let node = &self.nodes[id as usize];
            if node.level >= WORK_LEVEL || node.is_leaf() {
                roots.push(id);
            } else {
                stack.extend(node.children.iter().rev());
            }
        }
        roots
    }

    fn node(&self, id: u32) -> &Node {
        &self.nodes[id as usize]
    }
}

/// Walks target node `a` against source node `b` (dual tree traversal): a far pair becomes a
/// multipole-to-local conversion, two near leaves a direct pair, and otherwise the larger node
/// is opened.
fn interact(
    tree: &Tree,
    piece: &mut Subtree,
    near: &mut Vec<(u32, u32)>,
    theta2: f64,
    a: u32,
    b: u32,
) {
    let (target, source) = (tree.node(a), tree.node(b));
    let (dx, dy) = (
        target.centre.0 - source.centre.0,
        target.centre.1 - source.centre.1,
    );
    let reach = target.radius + source.radius;
    if reach * reach < theta2 * (dx * dx + dy * dy) {
        apply(
            multipole_to_local_terms(),
            &tree.moments[b as usize],
            &taylor_coefficients(dx, dy),
            &mut piece.locals[(a - piece.root) as usize],
        );
        return;
    }
    match (target.is_leaf(), source.is_leaf()) {
        (true, true) => near.push((a, b)),
        (false, true) => {
            for &child in &target.children {
                interact(tree, piece, near, theta2, child, b);
            }
        }
        (true, false) => {
            for &child in &source.children {
                interact(tree, piece, near, theta2, a, child);
            }
        }
        (false, false) => {
            if target.radius >= source.radius {
                for &child in &target.children {
                    interact(tree, piece, near, theta2, child, b);
                }
            } else {
                for &child in &source.children {
                    interact(tree, piece, near, theta2, a, child);
                }
            }
        }
    }
}

/// The per-target sums by the tree code, with the pair kernel `kernel` for the near field;
/// without `with_potential` the potential and the nearest neighbour are left at zero, which
/// saves a tenth of the near-field work.
pub fn sums(pos: &Positions, params: TreeParams, kernel: Kernel, with_potential: bool) -> PairSums {
    let n = pos.len();
    let tree = Tree::build(pos, params.leaf_size);
    let mut sorted = vec![(0.0, 0.0, 0.0, 0.0); n];
    if n == 0 {
        return PairSums::default();
    }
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
        evaluate_subtree(&tree, piece, theta2, kernel, with_potential, out);
    });
    let mut result = PairSums::zeros(n);
    for (k, s) in sorted.into_iter().enumerate() {
        let i = tree.order[k];
        result.x[i] = s.0;
        result.y[i] = s.1;
        result.potential[i] = s.2;
        result.nearest_inverse[i] = s.3;
    }
    result
}

fn evaluate_subtree(
    tree: &Tree,
    piece: &mut Subtree,
    theta2: f64,
    kernel: Kernel,
    with_potential: bool,
    out: &mut [Sums],
) {
    let mut near = Vec::new();
    interact(tree, piece, &mut near, theta2, piece.root, 0);
    // Downward pass: pre-order visits parents before children.
    let root = piece.root;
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
    // Near field per target leaf, sources gathered into one contiguous buffer.
    near.sort_by_key(|&(a, _)| a);
    let first_particle = tree.node(root).start;
    let (mut near_x, mut near_y) = (Vec::new(), Vec::new());
    let exps = exponents();
    for group in near.chunk_by(|p, q| p.0 == q.0) {
        let leaf = group[0].0;
        let target = tree.node(leaf);
        near_x.clear();
        near_y.clear();
        for &(_, b) in group {
            let source = tree.node(b);
            near_x.extend_from_slice(&tree.x[source.start..source.end]);
            near_y.extend_from_slice(&tree.y[source.start..source.end]);
        }
        let local = &piece.locals[(leaf - root) as usize];
        let (tx, ty) = target.centre;
        for k in target.start..target.end {
            let (xi, yi) = (tree.x[k], tree.y[k]);
            let (sx, sy, phi, nearest) =
                kernel.near_field_sums(xi, yi, &near_x, &near_y, with_potential);
            // The local expansion φ(v) = Σ L_β v^β and its gradient at v = x_i − c_T.
            let powers = monomials(xi - tx, yi - ty);
            let (mut far_phi, mut far_gx, mut far_gy) = (0.0, 0.0, 0.0);
            for (beta, &(a, b)) in exps.iter().enumerate() {
                let l = local[beta];
                if with_potential {
                    far_phi += l * powers[beta];
                }
                if a > 0 {
                    far_gx += l * a as f64 * powers[index(a - 1, b)];
                }
                if b > 0 {
                    far_gy += l * b as f64 * powers[index(a, b - 1)];
                }
            }
            // Σ (x_i − x_j)/r³ = −∇_i Σ 1/r.
            out[k - first_particle] = (sx - far_gx, sy - far_gy, phi + far_phi, nearest);
        }
    }
}

/// The exact sums for a few targets, by the direct kernel over all particles: the reference the
/// tree's error is measured against.
pub fn direct_sums_for(pos: &Positions, targets: &[usize], kernel: Kernel) -> Vec<Sums> {
    targets
        .par_iter()
        .map(|&i| kernel.sums(pos.x[i], pos.y[i], &pos.x, &pos.y))
        .collect()
}

/// rms-normalised force error sqrt(Σ|F − F_ref|² / Σ|F_ref|²) of `sums` on `targets`.
pub fn rms_force_error(sums: &PairSums, targets: &[usize], reference: &[Sums]) -> f64 {
    let (mut error, mut norm) = (0.0, 0.0);
    for (&i, r) in targets.iter().zip(reference) {
        error += (sums.x[i] - r.0).powi(2) + (sums.y[i] - r.1).powi(2);
        norm += r.0 * r.0 + r.1 * r.1;
    }
    (error / norm).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taylor_coefficients_match_finite_differences_of_lower_ones() {
        // a_{α+e_x} (α_x + 1) = ∂_x a_α: check every coefficient's x and y derivatives.
        let (x, y, h) = (0.7, -0.4, 1e-5);
        let a = taylor_coefficients(x, y);
        let (px, mx) = (taylor_coefficients(x + h, y), taylor_coefficients(x - h, y));
        let (py, my) = (taylor_coefficients(x, y + h), taylor_coefficients(x, y - h));
        for (i, &(ea, eb)) in exponents().iter().enumerate() {
            if ea + eb == ORDER {
                continue;
            }
            let dx = (px[i] - mx[i]) / (2.0 * h);
            let dy = (py[i] - my[i]) / (2.0 * h);
            let from_x = a[index(ea + 1, eb)] * (ea + 1) as f64;
            let from_y = a[index(ea, eb + 1)] * (eb + 1) as f64;
            assert!(
                (dx - from_x).abs() < 1e-6 * from_x.abs().max(1.0),
                "{ea},{eb}"
            );
            assert!(
                (dy - from_y).abs() < 1e-6 * from_y.abs().max(1.0),
                "{ea},{eb}"
            );
        }
        assert!((a[0] - 1.0 / x.hypot(y)).abs() < 1e-15);
    }

    #[test]
    fn spread_bits_interleaves() {
        assert_eq!(spread_bits(0b1011), 0b1000101);
        assert_eq!(spread_bits(u32::MAX as u64), 0x5555_5555_5555_5555);
    }
}
