//! The clusters of the interpolation treecode: a quadtree (in space, an octree) over one
//! species' particles, sorted along the Morton curve, each node with the tight bounding box of its particles, and the
//! Chebyshev proxy points and weights of every node large enough to act through them.

use super::proxies::{Chebyshev, Proxies};
use crate::physics::pairs::morton::{child_ranges_in, max_level, morton_sorted};
use rayon::prelude::*;

/// One node.
#[derive(Debug, Clone)]
pub(super) struct Cluster<const D: usize> {
    /// Its particles: sorted[start..end].
    pub(super) start: usize,
    pub(super) end: usize,
    /// Children's indices; empty for a leaf.
    pub(super) children: Vec<u32>,
    /// Centre of the interpolation box.
    pub(super) centre: [f64; D],
    /// Half-widths of the interpolation box (positive).
    pub(super) half: [f64; D],
    /// Half the box's diagonal: every particle lies within it of the centre.
    pub(super) radius: f64,
    level: u32,
}

impl<const D: usize> Cluster<D> {
    pub(super) fn is_leaf(&self) -> bool {
        self.children.is_empty()
    }

    pub(super) fn len(&self) -> usize {
        self.end - self.start
    }
}

/// The tree over one set of particles.
pub(super) struct ClusterTree<const D: usize> {
    /// Sorted position k is particle `order[k]` of the set.
    pub(super) order: Vec<usize>,
    /// The coordinates in sorted order.
    pub(super) coordinates: [Vec<f64>; D],
    /// Nodes in depth-first pre-order; the root is node 0.
    pub(super) nodes: Vec<Cluster<D>>,
    /// Leaves in Morton order.
    pub(super) leaves: Vec<u32>,
    /// Proxies of every node with more particles than proxy points (None for the others,
    /// which act through their particles).
    pub(super) proxies: Vec<Option<Proxies<D>>>,
}

impl<const D: usize> ClusterTree<D> {
    /// The tree over the points with leaves of at most `leaf_size`, and proxies of degree
    /// `chebyshev.degree()`.
    pub(super) fn build(
        coordinates: [&[f64]; D],
        leaf_size: usize,
        chebyshev: &Chebyshev,
    ) -> ClusterTree<D> {
        let sorted = morton_sorted(coordinates);
        let codes = sorted.codes;
        let mut columns = [sorted.x, sorted.y, sorted.z].into_iter();
        let mut tree = ClusterTree {
            order: sorted.order,
            coordinates: std::array::from_fn(|_| columns.next().unwrap_or_default()),
            nodes: Vec::new(),
            leaves: Vec::new(),
            proxies: Vec::new(),
        };
        let n = coordinates[0].len();
        if n > 0 {
            tree.split(&codes, 0, n, 0, leaf_size.max(1));
            tree.compute_proxies(chebyshev);
        }
        tree
    }

    /// The coordinates of the sorted particles start..end.
    pub(super) fn points(&self, start: usize, end: usize) -> [&[f64]; D] {
        std::array::from_fn(|k| &self.coordinates[k][start..end])
    }

    fn split(
        &mut self,
        codes: &[u64],
        start: usize,
        end: usize,
        level: u32,
        leaf_size: usize,
    ) -> u32 {
        let id = self.nodes.len() as u32;
        let bounds = self.points(start, end).map(|v| {
            v.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &a| {
                    (lo.min(a), hi.max(a))
                })
        });
        // A box flat in one direction (particles on a line or a plane) is given a sliver of
        // width, so that its Chebyshev points are distinct; any positive width interpolates
        // exactly there.
        let widest = bounds
            .iter()
            .map(|(lo, hi)| hi - lo)
            .reduce(f64::max)
            .unwrap_or(0.0);
        let floor = if widest > 0.0 { 1e-6 * widest } else { 1e-12 };
        let half = bounds.map(|(lo, hi)| (0.5 * (hi - lo)).max(floor));
        self.nodes.push(Cluster {
            start,
            end,
            children: Vec::new(),
            centre: bounds.map(|(lo, hi)| 0.5 * (lo + hi)),
            half,
            radius: half[1..].iter().fold(half[0], |r, h| r.hypot(*h)),
            level,
        });
        if end - start <= leaf_size || level >= max_level::<D>() {
            self.leaves.push(id);
            return id;
        }
        let children = child_ranges_in::<D>(codes, start, end, level)
            .into_iter()
            .map(|(from, to)| self.split(codes, from, to, level + 1, leaf_size))
            .collect();
        self.nodes[id as usize].children = children;
        id
    }

    /// Proxy weights bottom-up: a node's from its children's proxies (or particles, for a child
    /// with fewer particles than proxies), which is exact, since interpolating a child's
    /// proxies reproduces the degree-p polynomials the parent's weights integrate.
    fn compute_proxies(&mut self, chebyshev: &Chebyshev) {
        let count = chebyshev.points::<D>();
        let mut proxies: Vec<Option<Proxies<D>>> = vec![None; self.nodes.len()];
        // Levels from the deepest up; nodes of one level are independent.
        let deepest = self.nodes.iter().map(|c| c.level).max().unwrap_or(0);
        for level in (0..=deepest).rev() {
            let ids: Vec<usize> = (0..self.nodes.len())
                .filter(|&id| self.nodes[id].level == level && self.nodes[id].len() > count)
                .collect();
            let made: Vec<(usize, Proxies<D>)> = ids
                .par_iter()
                .map(|&id| {
                    let node = &self.nodes[id];
                    let mut weights = chebyshev.empty_weights::<D>();
                    let mut add = |points: [&[f64]; D], ws: Option<&[f64]>| {
                        chebyshev.accumulate(node.centre, node.half, points, ws, &mut weights)
                    };
                    if node.is_leaf() {
                        add(self.points(node.start, node.end), None);
                    } else {
                        for &child in &node.children {
                            let c = &self.nodes[child as usize];
                            match &proxies[child as usize] {
                                Some(p) => add(p.points(), Some(&p.weight)),
                                None => add(self.points(c.start, c.end), None),
                            }
                        }
                    }
                    (id, chebyshev.proxies(node.centre, node.half, weights))
                })
                .collect();
            for (id, p) in made {
                proxies[id] = Some(p);
            }
        }
        self.proxies = proxies;
    }

    pub(super) fn node(&self, id: u32) -> &Cluster<D> {
        &self.nodes[id as usize]
    }
}
