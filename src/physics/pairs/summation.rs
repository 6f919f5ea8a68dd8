//! How the pair sums are computed: every pair, or the tree code, and the user's choice between
//! them.

use super::tree::TreeParams;

/// How the pair sums are computed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Summation {
    /// Every pair, exact to round-off: O(n²) work.
    #[default]
    Direct,
    /// The tree code: O(n log n) work, with a force error set by the opening angle.
    Tree(TreeParams),
}

impl Summation {
    /// "direct" or "tree".
    pub fn name(&self) -> &'static str {
        match self {
            Summation::Direct => "direct",
            Summation::Tree(_) => "tree",
        }
    }
}

/// What the user asks for: `auto` picks by n.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ForcesChoice {
    /// The direct sum below [`AUTO_TREE_FROM`] particles, the tree from there on.
    #[default]
    Auto,
    /// Every pair.
    Direct,
    /// The tree code.
    Tree,
}

/// `auto` uses the tree from this many particles on. The tree overtakes the direct sum near
/// n = 2000 (`confine bench`), but below this n the direct sum still costs well under 0.1 s
/// per evaluation and is exact to round-off, which keeps the energy's decay visible to 1e-12.
pub const AUTO_TREE_FROM: usize = 20_000;

impl ForcesChoice {
    /// Every choice, in the order of [`ForcesChoice::NAMES`].
    pub const ALL: [ForcesChoice; 3] =
        [ForcesChoice::Auto, ForcesChoice::Direct, ForcesChoice::Tree];

    /// The names the command line and scene files use, the one place they are spelled.
    pub const NAMES: &'static [&'static str] = &["auto", "direct", "tree"];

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

    /// The summation for n particles, the tree with opening angle `theta`.
    pub fn resolve(self, n: usize, theta: f64) -> Summation {
        let tree = Summation::Tree(TreeParams {
            theta,
            ..Default::default()
        });
        match self {
            ForcesChoice::Direct => Summation::Direct,
            ForcesChoice::Tree => tree,
            ForcesChoice::Auto if n >= AUTO_TREE_FROM => tree,
            ForcesChoice::Auto => Summation::Direct,
        }
    }
}
