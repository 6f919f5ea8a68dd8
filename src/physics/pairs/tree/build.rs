//! The quadtree: particles sorted along a Morton curve, so that every node is a contiguous range
//! of the sorted arrays, with the multipole moments of every node (leaves from their particles,
//! parents by shifting their children's).

use super::expansion::{
    apply, monomial_lanes, monomials, multipole_shift_terms, Lanes, LANES, TERMS,
};
use crate::physics::pairs::morton::{
    self, child_ranges, compact_bits, morton_order, MortonOrder, MAX_LEVEL,
};
use crate::physics::vectors::Positions;
use rayon::prelude::*;

#[derive(Debug, Clone)]
pub(super) struct Node {
    /// The node's particles: sorted[start..end].
    pub(super) start: usize,
    pub(super) end: usize,
    /// Indices of the children in `Tree::nodes`; empty for a leaf.
    pub(super) children: Vec<u32>,
    pub(super) centre: (f64, f64),
    /// Largest distance of a particle from the centre (an upper bound for inner nodes).
    pub(super) radius: f64,
    /// Nodes are stored in depth-first pre-order: this node's subtree is nodes[id..subtree_end].
    pub(super) subtree_end: u32,
    pub(super) level: u32,
}

impl Node {
    pub(super) fn is_leaf(&self) -> bool {
        self.children.is_empty()
    }
}

/// The quadtree over one set of positions.
#[derive(Clone)]
pub(super) struct Tree {
    /// Sorted position k is original particle `order[k]`.
    pub(super) order: Vec<usize>,
    /// Original particle i is at sorted position `ranks[i]`.
    pub(super) ranks: Vec<usize>,
    pub(super) x: Vec<f64>,
    pub(super) y: Vec<f64>,
    pub(super) nodes: Vec<Node>,
    pub(super) moments: Vec<[f64; TERMS]>,
    /// Leaves in Morton order: their ranges tile 0..n.
    pub(super) leaves: Vec<u32>,
    /// Where each leaf's particles may move while the structure is kept (one per leaf, in the
    /// order of `leaves`).
    regions: Vec<Region>,
}

/// How far, in sides of its cell, a leaf's particles may leave the leaf's Morton cell before
/// the structure is rebuilt. The expansions stay exact to their degree wherever the particles
/// are, since every evaluation recomputes the nodes' centroids and radii; what drifting costs
/// is that the leaves' radii grow, and with them the near field. A quarter of a side bounds a
/// leaf's radius by 1.5 times its cell's diagonal, against one diagonal when it is built.
pub const KEPT_MARGIN: f64 = 0.25;

/// A leaf's Morton cell grown by [`KEPT_MARGIN`] of its side on every side.
#[derive(Debug, Clone, Copy)]
struct Region {
    low: (f64, f64),
    high: (f64, f64),
}

impl Region {
    /// The cell at `level` holding the point of Morton code `code`, in the square of side
    /// `side` from `corner`, grown by the margin.
    fn of_cell(code: u64, level: u32, corner: (f64, f64), side: f64) -> Region {
        let prefix = code >> (2 * (MAX_LEVEL - level));
        let (column, row) = (
            compact_bits(prefix) as f64,
            compact_bits(prefix >> 1) as f64,
        );
        let width = side / (1u64 << level) as f64;
        let edge = |corner: f64, index: f64, offset: f64| corner + (index + offset) * width;
        Region {
            low: (
                edge(corner.0, column, -KEPT_MARGIN),
                edge(corner.1, row, -KEPT_MARGIN),
            ),
            high: (
                edge(corner.0, column, 1.0 + KEPT_MARGIN),
                edge(corner.1, row, 1.0 + KEPT_MARGIN),
            ),
        }
    }

    /// Whether every point (x, y) lies in the region (a NaN never does).
    fn holds(&self, x: &[f64], y: &[f64]) -> bool {
        x.iter().zip(y).all(|(&a, &b)| {
            (self.low.0..=self.high.0).contains(&a) && (self.low.1..=self.high.1).contains(&b)
        })
    }
}

impl Tree {
    pub(super) fn build(pos: &Positions, leaf_size: usize) -> Tree {
        let n = pos.len();
        let MortonOrder {
            codes,
            order,
            x,
            y,
            corner,
            side,
            ..
        } = morton_order(&pos.x, &pos.y);
        let mut tree = Tree {
            ranks: morton::ranks(&order),
            order,
            x,
            y,
            nodes: Vec::new(),
            moments: Vec::new(),
            leaves: Vec::new(),
            regions: Vec::new(),
        };
        if n > 0 {
            tree.split(&codes, 0, n, 0, leaf_size.max(1));
            tree.regions = tree
                .leaves
                .iter()
                .map(|&id| {
                    let node = &tree.nodes[id as usize];
                    Region::of_cell(codes[node.start], node.level, (corner[0], corner[1]), side)
                })
                .collect();
            tree.compute_moments();
        }
        tree
    }

    /// The same structure at new positions of the same particles: their coordinates gathered
    /// in the tree's order, and every node's centroid, radius and moments recomputed from
    /// them, as [`Tree::build`] computes them. False, and the tree left to be rebuilt, when
    /// the number of particles changed or a particle has left its leaf's region.
    pub(super) fn refit(&mut self, pos: &Positions) -> bool {
        if pos.len() != self.order.len() {
            return false;
        }
        self.x
            .par_iter_mut()
            .zip(&mut self.y)
            .zip(&self.order)
            .for_each(|((x, y), &i)| (*x, *y) = (pos.x[i], pos.y[i]));
        let inside = self
            .leaves
            .par_iter()
            .zip(&self.regions)
            .all(|(&id, region)| {
                let node = &self.nodes[id as usize];
                region.holds(&self.x[node.start..node.end], &self.y[node.start..node.end])
            });
        if inside {
            self.compute_moments();
        }
        inside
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
        let children = child_ranges(codes, start, end, level)
            .into_iter()
            .map(|(from, to)| self.split(codes, from, to, level + 1, leaf_size))
            .collect();
        let subtree_end = self.nodes.len() as u32;
        let node = &mut self.nodes[id as usize];
        node.children = children;
        node.subtree_end = subtree_end;
        id
    }

    fn compute_moments(&mut self) {
        // Every node's moments are its own sums: the leaves' from their particles, an inner
        // node's from its children's, shifted. So the leaves are computed in parallel, then the
        // inner nodes level by level from the deepest, each level in parallel (the same sums
        // for any thread count).
        let mut moments = vec![[0.0; TERMS]; self.nodes.len()];
        let leaves = self
            .leaves
            .par_iter()
            .map(|&id| {
                let node = &self.nodes[id as usize];
                leaf_moments(&self.x[node.start..node.end], &self.y[node.start..node.end])
            })
            .collect::<Vec<_>>();
        for (&id, found) in self.leaves.iter().zip(leaves) {
            store(&mut self.nodes, id, found, &mut moments);
        }
        // The inner nodes of each level, found in one pass over the nodes.
        let deepest = self.nodes.iter().map(|node| node.level).max().unwrap_or(0);
        let mut inner_by_level = vec![Vec::new(); deepest as usize + 1];
        for (id, node) in self.nodes.iter().enumerate() {
            if !node.is_leaf() {
                inner_by_level[node.level as usize].push(id as u32);
            }
        }
        for inner in inner_by_level.iter().rev() {
            let found = inner
                .par_iter()
                .map(|&id| self.inner_moments(id, &moments))
                .collect::<Vec<_>>();
            for (&id, found) in inner.iter().zip(found) {
                store(&mut self.nodes, id, found, &mut moments);
            }
        }
        self.moments = moments;
    }

    /// An inner node's centroid, radius and moments, from its particles' centroid and its
    /// children's (already in `moments`).
    fn inner_moments(&self, id: u32, moments: &[[f64; TERMS]]) -> Moments {
        let node = &self.nodes[id as usize];
        let (cx, cy) = centroid(&self.x[node.start..node.end], &self.y[node.start..node.end]);
        let mut m = [0.0; TERMS];
        let mut radius: f64 = 0.0;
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
        ((cx, cy), radius, m)
    }
}

/// A node's centroid, the largest distance of its particles from it (for an inner node, a
/// bound) and its moments about it.
type Moments = ((f64, f64), f64, [f64; TERMS]);

/// Node `id`'s centroid and radius into `nodes`, and its moments into `moments`.
fn store(nodes: &mut [Node], id: u32, (centre, radius, m): Moments, moments: &mut [[f64; TERMS]]) {
    moments[id as usize] = m;
    let node = &mut nodes[id as usize];
    node.centre = centre;
    node.radius = radius;
}

/// The centroid of the particles at (x, y).
fn centroid(x: &[f64], y: &[f64]) -> (f64, f64) {
    let count = x.len() as f64;
    (x.iter().sum::<f64>() / count, y.iter().sum::<f64>() / count)
}

/// The centroid of a leaf's particles, their largest distance from it and their moments about
/// it.
fn leaf_moments(x: &[f64], y: &[f64]) -> Moments {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU has AVX-512F, checked above.
        return unsafe { leaf_moments_avx512(x, y) };
    }
    leaf_moments_lanes(x, y)
}

/// [`leaf_moments`] in AVX-512 registers.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn leaf_moments_avx512(x: &[f64], y: &[f64]) -> Moments {
    leaf_moments_lanes(x, y)
}

/// [`leaf_moments`], the monomials of eight particles at a time, one per lane; each particle's
/// are then added in the particles' order, the sums of one particle at a time to the bit.
#[inline(always)]
fn leaf_moments_lanes(x: &[f64], y: &[f64]) -> Moments {
    let (cx, cy) = centroid(x, y);
    let mut m = [0.0; TERMS];
    let mut farthest_squared: f64 = 0.0;
    for (xs, ys) in x.chunks(LANES).zip(y.chunks(LANES)) {
        let (mut ux, mut uy): (Lanes, Lanes) = ([0.0; LANES], [0.0; LANES]);
        for lane in 0..xs.len() {
            (ux[lane], uy[lane]) = (xs[lane] - cx, ys[lane] - cy);
        }
        let powers = monomial_lanes(&ux, &uy);
        for lane in 0..xs.len() {
            farthest_squared = farthest_squared.max(ux[lane] * ux[lane] + uy[lane] * uy[lane]);
            for (mi, p) in m.iter_mut().zip(&powers) {
                *mi += p[lane];
            }
        }
    }
    (
        (cx, cy),
        largest_distance(x, y, (cx, cy), farthest_squared),
        m,
    )
}

/// The largest `hypot` of the particles' offsets from `centre`, given the largest of their
/// squared distances. `hypot` costs ten times a squared distance, so it is taken only of the
/// particles whose squared distance could round to the largest hypot: each is within 2.3e-16
/// of the true value, so those within 1e-14 of the largest square hold it (all of them where
/// squares under- or overflow).
fn largest_distance(x: &[f64], y: &[f64], centre: (f64, f64), farthest_squared: f64) -> f64 {
    let reliable = (1e-290..1e300).contains(&farthest_squared);
    let threshold = if reliable {
        farthest_squared * (1.0 - 1e-14)
    } else {
        f64::NEG_INFINITY
    };
    x.iter()
        .zip(y)
        .map(|(&xk, &yk)| (xk - centre.0, yk - centre.1))
        .filter(|&(ux, uy)| ux * ux + uy * uy >= threshold)
        .fold(0.0, |radius: f64, (ux, uy)| radius.max(ux.hypot(uy)))
}

/// Depth at which the tree is cut into independent pieces of work: up to 4³ = 64 subtrees,
/// enough to balance the thread counts this runs on, and large enough that most near pairs of
/// leaves lie within one piece, where the near field computes them once for both leaves.
pub(super) const WORK_LEVEL: u32 = 3;

impl Tree {
    /// The roots of the pieces of work: nodes at WORK_LEVEL and leaves above it, in pre-order.
    pub(super) fn work_roots(&self) -> Vec<u32> {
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

    pub(super) fn node(&self, id: u32) -> &Node {
        &self.nodes[id as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points of the plane from a fixed sequence, scaled by `scale` about `origin`.
    fn scattered(count: usize, origin: f64, scale: f64) -> (Vec<f64>, Vec<f64>) {
        (0..count)
            .map(|k| {
                let t = k as f64;
                (
                    origin + scale * ((t * 0.618_034).fract() - 0.5),
                    origin + scale * ((t * 0.414_214).fract() - 0.5),
                )
            })
            .unzip()
    }

    #[test]
    fn the_largest_distance_is_the_largest_hypot_to_the_bit() {
        let largest_of = |x: &[f64], y: &[f64], centre: (f64, f64)| {
            let offsets = || x.iter().zip(y).map(|(&a, &b)| (a - centre.0, b - centre.1));
            let farthest_squared = offsets().map(|(u, v)| u * u + v * v).fold(0.0, f64::max);
            let largest = offsets().map(|(u, v)| u.hypot(v)).fold(0.0, f64::max);
            (largest_distance(x, y, centre, farthest_squared), largest)
        };
        // Pairs of points of the unit circle whose squared distances from the centre round
        // one way and whose hypots the other: the case the margin is for.
        let circle: Vec<(f64, f64)> = (0..20_000)
            .map(|k| (k as f64 * 0.754_877_666).fract() * std::f64::consts::TAU)
            .map(|t| (t.cos(), t.sin()))
            .collect();
        let mut disagreeing = 0;
        for pair in circle.windows(2) {
            let [(a, b), (c, d)] = [pair[0], pair[1]];
            if (a * a + b * b > c * c + d * d) == (a.hypot(b) > c.hypot(d)) {
                continue;
            }
            disagreeing += 1;
            let (found, largest) = largest_of(&[a, c], &[b, d], (0.0, 0.0));
            assert_eq!(
                found.to_bits(),
                largest.to_bits(),
                "{found} against {largest}"
            );
        }
        assert!(disagreeing > 0, "no pair tests the margin");
        // Leaves about their centroids, of offsets whose squares are normal, underflow and
        // overflow, and of one particle.
        for (x, y) in [
            scattered(128, 0.3, 1.0),
            scattered(5, -2.0, 1e-160),
            scattered(7, 0.0, 1e160),
            (vec![0.25], vec![-0.5]),
        ] {
            let (found, largest) = largest_of(&x, &y, centroid(&x, &y));
            assert_eq!(
                found.to_bits(),
                largest.to_bits(),
                "{found} against {largest}"
            );
        }
    }

    #[test]
    fn the_leaves_regions_are_their_disjoint_cells_grown_by_the_margin() {
        let (x, y) = scattered(3000, 0.4, 2.0);
        let mut pos = Positions::zeros(x.len());
        let range = |v: &[f64]| {
            v.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
                - v.iter().fold(f64::INFINITY, |a, &b| a.min(b))
        };
        let square = range(&x).max(range(&y));
        (pos.x, pos.y) = (x, y);
        let tree = Tree::build(&pos, 16);
        assert!(tree.leaves.len() > 100);
        // The cells, shrunk back from the regions by the margin.
        let cells: Vec<Region> = tree
            .regions
            .iter()
            .map(|region| {
                let width = (region.high.0 - region.low.0) / (1.0 + 2.0 * KEPT_MARGIN);
                let inset = KEPT_MARGIN * width;
                assert!(
                    ((region.high.1 - region.low.1) / (1.0 + 2.0 * KEPT_MARGIN) - width).abs()
                        < 1e-12,
                    "a cell that is not square"
                );
                Region {
                    low: (region.low.0 + inset, region.low.1 + inset),
                    high: (region.high.0 - inset, region.high.1 - inset),
                }
            })
            .collect();
        for ((&id, cell), region) in tree.leaves.iter().zip(&cells).zip(&tree.regions) {
            let node = tree.node(id);
            let (xs, ys) = (&tree.x[node.start..node.end], &tree.y[node.start..node.end]);
            assert!(cell.holds(xs, ys), "leaf {id} outside its cell");
            let side = square / (1u64 << node.level) as f64;
            assert!((cell.high.0 - cell.low.0 - side).abs() < 1e-12);
            // Moved by less than the margin the particles stay, by more they leave.
            let shifted = |by: f64| xs.iter().map(|v| v + by * side).collect::<Vec<_>>();
            let nearest_edge = xs.iter().map(|v| cell.high.0 - v).fold(f64::MAX, f64::min);
            assert!(region.holds(&shifted(0.9 * KEPT_MARGIN), ys));
            assert!(!region.holds(&shifted(KEPT_MARGIN + nearest_edge / side + 1e-3), ys));
        }
        for (k, a) in cells.iter().enumerate() {
            for b in &cells[k + 1..] {
                let apart = a.high.0 <= b.low.0 + 1e-12
                    || b.high.0 <= a.low.0 + 1e-12
                    || a.high.1 <= b.low.1 + 1e-12
                    || b.high.1 <= a.low.1 + 1e-12;
                assert!(apart, "two leaves' cells overlap");
            }
        }
    }

    #[test]
    fn leaf_moments_eight_at_a_time_are_one_particle_at_a_time_to_the_bit() {
        // Two full blocks of eight and a part.
        let (x, y) = scattered(21, 0.7, 0.05);
        let (cx, cy) = centroid(&x, &y);
        let mut one_at_a_time = [0.0; TERMS];
        for (&xk, &yk) in x.iter().zip(&y) {
            for (m, p) in one_at_a_time.iter_mut().zip(monomials(xk - cx, yk - cy)) {
                *m += p;
            }
        }
        for (_, _, m) in [leaf_moments(&x, &y), leaf_moments_lanes(&x, &y)] {
            assert_eq!(m.map(f64::to_bits), one_at_a_time.map(f64::to_bits));
        }
    }
}
