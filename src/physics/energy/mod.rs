//! The energy E(t, X) and its forces F = −∇E: the interaction of the species under their laws,
//! the external fields, and how the alarm tells a rise of E that the field's work explains from
//! one the integrator made.

mod alarm;
mod functional;
mod reference;

pub use alarm::{energy_rose, energy_rose_beyond, ENERGY_RISE_TOLERANCE};
pub use functional::{Energy, Evaluation};
pub use reference::{naive_energy_and_forces, reference_energy_and_forces, reference_sums};
