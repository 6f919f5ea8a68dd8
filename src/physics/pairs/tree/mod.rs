//! The tree code for the pair sums at large n.

mod accuracy;
mod build;
mod expansion;
mod far;
mod kept;
mod params;
mod walk;

pub use accuracy::{direct_sums_for, rms_force_error};
pub use build::KEPT_MARGIN;
pub use kept::KeptTree;
pub use params::{
    TreeParams, DEFAULT_DEGREE, DEFAULT_INTERPOLATION_THETA, DEFAULT_LEAF_SIZE, DEFAULT_THETA,
    ENERGY_ERROR_AT_DEFAULT_THETA, ORDER,
};
pub use walk::{sums, sums_keeping};
