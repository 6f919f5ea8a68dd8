//! The kernel-independent treecode: barycentric Lagrange interpolation on Chebyshev proxies, the
//! fast summation of every long-range law.

mod clusters;
mod proxies;
mod walk;

pub use walk::sums;
