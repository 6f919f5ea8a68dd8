//! Running a setup: the loop, its clock, the start check and why a run stops early.

mod clock;
mod closest;
mod ensemble;
mod error;
mod profile;
mod run;
mod start;

pub use clock::{Clock, Stalled};
pub use ensemble::{run_ensemble, EnsembleFrame, EnsembleStatistics, Estimate};
pub use error::{Advice, SimError};
pub use profile::{Profile, Profiled, PROFILE_BINS};
pub use run::{run, run_until, COLLAPSE_FRACTION};
pub use start::{check_start, START_MOTION_LIMIT};
