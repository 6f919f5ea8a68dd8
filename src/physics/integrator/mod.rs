//! Time stepping: the paper's RK4 + projection and the methods that tell a real effect from an
//! artefact of it.

mod dopri;
mod event;
mod method;
mod stepper;

pub use event::{EventDriven, EventStep};
pub use method::Method;
pub use stepper::{Integrator, Located, StepReport};
