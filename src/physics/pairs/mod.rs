//! The pair sums of the interaction: per target, Σ c g(r)(x_i − x_j), Σ c V(r) and max 1/r, by
//! the direct kernels, the tree codes or the cell list.

pub mod cells;
mod direct;
mod evaluate;
pub mod interpolation;
pub mod kernel;
mod lanes;
mod morton;
mod plan;
mod summation;
mod sums;
pub mod terms;
pub mod tree;

pub use direct::direct_sums;
pub use evaluate::{pair_sums, target_sums};
pub use kernel::{
    all_pairs, all_pairs_in_space, all_pairs_of, release_accumulators, Kernel, KernelChoice,
};
pub use morton::{morton_sorted, sort_by_code};
pub use plan::{PairPlan, PlannedTerm};
pub use summation::{ForcesChoice, Summation, AUTO_TREE_FROM};
pub use sums::{PairSums, TargetSums};
