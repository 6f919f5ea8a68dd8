//! The pair sums of the 1/|x| law: per target, Σ (x_i − x_j)/r³, Σ 1/r and max 1/r, by the
//! direct kernels or the tree code.

pub mod kernel;
mod summation;
mod sums;
pub mod tree;

pub use kernel::{all_pairs, Kernel, KernelChoice};
pub use summation::{ForcesChoice, Summation, AUTO_TREE_FROM};
pub use sums::{PairSums, TargetSums};
