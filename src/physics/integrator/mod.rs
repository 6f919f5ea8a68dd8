//! Time stepping: the paper's RK4 + projection and the methods that tell a real effect from an
//! artefact of it.

mod active_set;
mod dopri;
mod event;
mod method;
mod roots;
mod stepper;
mod stochastic;

pub use event::{EventDriven, EventStep};
pub use method::Method;
pub use stepper::{Integrator, Located, StepReport};
pub use stochastic::WallRule;
