//! How the pair sums are computed: every pair, a tree code, or a cell list, and the user's choice
//! between them.

use super::tree::TreeParams;

/// How the pair sums are computed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Summation {
    /// Every pair, exact to round-off: O(n²) work.
    #[default]
    Direct,
    /// A tree code: O(n log n) work, with a force error set by the opening angle (and, for laws
    /// other than the paper's, the interpolation degree).
    Tree(TreeParams),
    /// Cell lists for short-range laws: O(n) work for a fixed density, exact but for the pairs
    /// beyond the cut-off ([`super::cells`]).
    Cells,
}

impl Summation {
    /// "direct" or "tree".
    pub fn name(&self) -> &'static str {
        match self {
            Summation::Direct => "direct",
            Summation::Tree(_) => "tree",
            Summation::Cells => "cells",
        }
    }
}

/// What the user asks for: `auto` picks by n.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ForcesChoice {
    /// The direct sum below [`AUTO_TREE_FROM`] particles, from there on the tree for long-range
    /// laws and the cell list for short-range ones.
    #[default]
    Auto,
    /// Every pair.
    Direct,
    /// The tree code.
    Tree,
    /// The cell list.
    Cells,
}

/// `auto` uses the tree from this many particles on. The tree overtakes the direct sum near
/// n = 2000 (`confine bench`), but below this n the direct sum still costs well under 0.1 s
/// per evaluation and is exact to round-off, which keeps the energy's decay visible to 1e-12.
pub const AUTO_TREE_FROM: usize = 20_000;

impl ForcesChoice {
    /// Every choice, in the order of [`ForcesChoice::NAMES`].
    pub const ALL: [ForcesChoice; 4] = [
        ForcesChoice::Auto,
        ForcesChoice::Direct,
        ForcesChoice::Tree,
        ForcesChoice::Cells,
    ];

    /// The names the command line and scene files use, the one place they are spelled.
    pub const NAMES: &'static [&'static str] = &["auto", "direct", "tree", "cells"];

    /// The choice's name.
    pub fn name(&self) -> &'static str {
        let k = ForcesChoice::ALL
            .iter()
            .position(|c| c == self)
            .expect("every choice is listed");
        ForcesChoice::NAMES[k]
    }

    /// The choice of that name.
    pub fn from_name(name: &str) -> Option<ForcesChoice> {
        let k = ForcesChoice::NAMES.iter().position(|n| *n == name)?;
        Some(ForcesChoice::ALL[k])
    }

    /// The summation for n particles with the tree's `params`; `short_range` says whether every
    /// law of the table is short-range (then `auto` picks the cell list, not the tree).
    pub fn resolve(self, n: usize, params: TreeParams, short_range: bool) -> Summation {
        let fast = if short_range {
            Summation::Cells
        } else {
            Summation::Tree(params)
        };
        match self {
            ForcesChoice::Direct => Summation::Direct,
            ForcesChoice::Tree => Summation::Tree(params),
            ForcesChoice::Cells => Summation::Cells,
            ForcesChoice::Auto if n >= AUTO_TREE_FROM => fast,
            ForcesChoice::Auto => Summation::Direct,
        }
    }
}
