//! The pair kernels: for one target, the sums over all sources, by the fastest route the CPU has.

mod dispatch;
mod exact;
mod pairwise;
mod portable_law;
#[cfg(target_arch = "x86_64")]
mod simd;
#[cfg(test)]
mod tests;
#[cfg(target_arch = "x86_64")]
mod tile;

pub use dispatch::{Kernel, KernelChoice};
pub use exact::LANES;
pub use pairwise::{all_pairs, all_pairs_in_space, all_pairs_of, release_accumulators};
