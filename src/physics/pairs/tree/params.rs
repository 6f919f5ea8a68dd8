//! The tree code's parameters and the accuracy they give.

/// Total degree of the multipole and local expansions; the error falls like θ^(ORDER+1). Degree
/// 8 reaches the accuracy of degree 6 at θ = 0.45 with a wider θ, which leaves the near field,
/// most of the work, two thirds of the pairs; the conversions it makes dearer cost less than that.
pub const ORDER: usize = 8;

/// How the tree is built and how far it reaches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeParams {
    /// Opening angle θ: a node acts through its expansion on a leaf when the sum of their radii
    /// is below θ times the distance of their centroids. Smaller is more accurate and slower; 0
    /// is the direct sum.
    pub theta: f64,
    /// Most particles in a leaf (more only where particles coincide to 31 bits).
    pub leaf_size: usize,
    /// Degree p of the Chebyshev interpolation of the treecode for laws other than the paper's
    /// ((p+1)² proxies per cluster); the paper's tree code has its fixed [`ORDER`].
    pub degree: usize,
}

/// θ = 0.58 keeps the rms force error below 1e-4 on every distribution tested, the hardest being
/// a regular grid, whose forces nearly cancel (7.9e-5; a uniform disk of 2 × 10⁴: 6.3e-7, of 10⁶:
/// 7.0e-7), at about 2.4 × 10⁶ particles/s for n = 10⁶ on 2 cores. Error and speed for other θ:
/// `confine bench`.
pub const DEFAULT_THETA: f64 = 0.58;

/// A bound on the relative energy error at [`DEFAULT_THETA`] (measured: at most 1.9e-6 on the
/// distributions of tests/scale.rs, which checks it).
pub const ENERGY_ERROR_AT_DEFAULT_THETA: f64 = 5e-6;

/// The interpolation degree of the treecode for laws other than the paper's. With
/// [`DEFAULT_INTERPOLATION_THETA`] it keeps the rms force error on a uniform disk of 10⁵
/// particles at 2.4e-7 (Riesz s = 0.5), 3.8e-7 (log), 3.6e-9 (Yukawa λ = 0.2) and 7.8e-11
/// (Riesz s = 1.5), next to the paper's tree code's 7e-8; degree 8 at θ = 0.45 is 100 times
/// more accurate at twice the time (`confine bench`, tests/laws.rs).
pub const DEFAULT_DEGREE: usize = 6;

/// The opening angle of the interpolation treecode when the scene sets none: its proxies
/// converge faster with the degree than the paper's fixed-order expansions, so it opens fewer
/// clusters for a like error.
pub const DEFAULT_INTERPOLATION_THETA: f64 = 0.6;

/// Leaves of up to 128 particles balance the direct near-field work against the expansions.
pub const DEFAULT_LEAF_SIZE: usize = 128;

impl TreeParams {
    /// The interpolation treecode's defaults: θ = [`DEFAULT_INTERPOLATION_THETA`], degree
    /// [`DEFAULT_DEGREE`].
    pub fn interpolation() -> TreeParams {
        TreeParams {
            theta: DEFAULT_INTERPOLATION_THETA,
            ..Default::default()
        }
    }
}

impl Default for TreeParams {
    fn default() -> TreeParams {
        TreeParams {
            theta: DEFAULT_THETA,
            leaf_size: DEFAULT_LEAF_SIZE,
            degree: DEFAULT_DEGREE,
        }
    }
}
