//! Time stepping: the paper's RK4 + projection and the methods that tell a real effect from an
//! artefact of it.

mod method;
mod stepper;

pub use method::Method;
pub use stepper::{Integrator, StepReport};
