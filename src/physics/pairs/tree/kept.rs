//! The quadtree's structure kept from one evaluation to the next: the four stages of an RK4
//! step, and the steps after it, evaluate nearby positions of the same particles, and while
//! every particle stays in its leaf's region the Morton sort and the split into nodes would
//! find what they found before.

use super::build::Tree;
use crate::physics::vectors::Positions;

/// The tree one run's evaluations share: built when there is none (or the particles, or the
/// leaf size, changed) and when a particle has left its leaf's region
/// ([`KEPT_MARGIN`](super::KEPT_MARGIN) of a cell's side beyond its cell), and otherwise
/// refitted: its nodes' centroids, radii and moments recomputed at the new positions, so that
/// the far field is as exact as with a tree built there. A tree refitted at the positions it
/// was built at gives the built tree's sums to the bit; elsewhere the two differ within the
/// expansions' error. The decision depends on the positions alone, so a run gives the same
/// bits on any number of threads.
#[derive(Clone, Default)]
pub struct KeptTree {
    tree: Option<(Tree, usize)>,
    builds: u64,
    refits: u64,
}

impl KeptTree {
    /// The tree at `pos` with leaves of up to `leaf_size` particles: the kept one refitted
    /// where it still holds the particles, otherwise a new one.
    pub(super) fn at(&mut self, pos: &Positions, leaf_size: usize) -> &Tree {
        let refitted = self
            .tree
            .take()
            .filter(|(_, size)| *size == leaf_size)
            .and_then(|(mut tree, _)| tree.refit(pos).then_some(tree));
        let tree = match refitted {
            Some(tree) => {
                self.refits += 1;
                tree
            }
            None => {
                self.builds += 1;
                Tree::build(pos, leaf_size)
            }
        };
        &self.tree.insert((tree, leaf_size)).0
    }

    /// How many evaluations built the tree anew.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// How many evaluations refitted the kept tree.
    pub fn refits(&self) -> u64 {
        self.refits
    }
}

impl std::fmt::Debug for KeptTree {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("KeptTree")
            .field("kept", &self.tree.is_some())
            .field("builds", &self.builds)
            .field("refits", &self.refits)
            .finish()
    }
}
