//! The clusters of the interpolation treecode: a quadtree over one species' particles, sorted
//! along the Morton curve, each node with the tight bounding box of its particles, and the
//! Chebyshev proxy points and weights of every node large enough to act through them.

use super::proxies::{Chebyshev, Proxies};
use crate::physics::pairs::morton::{child_ranges, morton_order, MAX_LEVEL};
use rayon::prelude::*;

/// One node.
#[derive(Debug, Clone)]
pub(super) struct Cluster {
    /// Its particles: sorted[start..end].
    pub(super) start: usize,
    pub(super) end: usize,
    /// Children's indices; empty for a leaf.
    pub(super) children: Vec<u32>,
    /// Centre of the interpolation box.
    pub(super) centre: (f64, f64),
    /// Half-widths of the interpolation box (positive).
    pub(super) half: (f64, f64),
    /// Half the box's diagonal: every particle lies within it of the centre.
    pub(super) radius: f64,
    level: u32,
}

impl Cluster {
    pub(super) fn is_leaf(&self) -> bool {
        self.children.is_empty()
    }

    pub(super) fn len(&self) -> usize {
        self.end - self.start
    }
}

/// The tree over one set of particles.
pub(super) struct ClusterTree {
    /// Sorted position k is particle `order[k]` of the set.
    pub(super) order: Vec<usize>,
    pub(super) x: Vec<f64>,
    pub(super) y: Vec<f64>,
    /// Nodes in depth-first pre-order; the root is node 0.
    pub(super) nodes: Vec<Cluster>,
    /// Leaves in Morton order.
    pub(super) leaves: Vec<u32>,
    /// Proxies of every node with more particles than proxy points (None for the others,
    /// which act through their particles).
    pub(super) proxies: Vec<Option<Proxies>>,
}

impl ClusterTree {
    /// The tree over the points (x, y) with leaves of at most `leaf_size`, and proxies of degree
    /// `chebyshev.degree()`.
    pub(super) fn build(
        x: &[f64],
        y: &[f64],
        leaf_size: usize,
        chebyshev: &Chebyshev,
    ) -> ClusterTree {
        let sorted = morton_order(x, y);
        let codes = sorted.codes;
        let mut tree = ClusterTree {
            order: sorted.order,
            x: sorted.x,
            y: sorted.y,
            nodes: Vec::new(),
            leaves: Vec::new(),
            proxies: Vec::new(),
        };
        if !x.is_empty() {
            tree.split(&codes, 0, x.len(), 0, leaf_size.max(1));
            tree.compute_proxies(chebyshev);
        }
        tree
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
        let (xs, ys) = (&self.x[start..end], &self.y[start..end]);
        let bounds = |v: &[f64]| {
            v.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &a| {
                    (lo.min(a), hi.max(a))
                })
        };
        let ((x0, x1), (y0, y1)) = (bounds(xs), bounds(ys));
        // A box flat in one direction (particles on a line) is given a sliver of width, so that
        // its Chebyshev points are distinct; any positive width interpolates exactly there.
        let widest = (x1 - x0).max(y1 - y0);
        let floor = if widest > 0.0 { 1e-6 * widest } else { 1e-12 };
        let half = ((0.5 * (x1 - x0)).max(floor), (0.5 * (y1 - y0)).max(floor));
        self.nodes.push(Cluster {
            start,
            end,
            children: Vec::new(),
            centre: (0.5 * (x0 + x1), 0.5 * (y0 + y1)),
            half,
            radius: half.0.hypot(half.1),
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
        self.nodes[id as usize].children = children;
        id
    }

    /// Proxy weights bottom-up: a node's from its children's proxies (or particles, for a child
    /// with fewer particles than proxies), which is exact, since interpolating a child's
    /// proxies reproduces the degree-p polynomials the parent's weights integrate.
    fn compute_proxies(&mut self, chebyshev: &Chebyshev) {
        let count = chebyshev.points();
        let mut proxies: Vec<Option<Proxies>> = vec![None; self.nodes.len()];
        // Levels from the deepest up; nodes of one level are independent.
        let deepest = self.nodes.iter().map(|c| c.level).max().unwrap_or(0);
        for level in (0..=deepest).rev() {
            let ids: Vec<usize> = (0..self.nodes.len())
                .filter(|&id| self.nodes[id].level == level && self.nodes[id].len() > count)
                .collect();
            let made: Vec<(usize, Proxies)> = ids
                .par_iter()
                .map(|&id| {
                    let node = &self.nodes[id];
                    let mut weights = chebyshev.empty_weights();
                    let mut add = |xs: &[f64], ys: &[f64], ws: Option<&[f64]>| {
                        chebyshev.accumulate(node.centre, node.half, xs, ys, ws, &mut weights)
                    };
                    if node.is_leaf() {
                        add(
                            &self.x[node.start..node.end],
                            &self.y[node.start..node.end],
                            None,
                        );
                    } else {
                        for &child in &node.children {
                            let c = &self.nodes[child as usize];
                            match &proxies[child as usize] {
                                Some(p) => add(&p.x, &p.y, Some(&p.weight)),
                                None => add(&self.x[c.start..c.end], &self.y[c.start..c.end], None),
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

    pub(super) fn node(&self, id: u32) -> &Cluster {
        &self.nodes[id as usize]
    }
}
