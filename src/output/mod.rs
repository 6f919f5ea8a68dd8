//! The output layer, the only code that knows Rerun: the recorders that turn a run into a
//! recording, the sinks it goes to (files that survive faults, live viewers, a served stream),
//! the layouts the viewer opens with, and the SVG figures, all in one palette.

mod blueprint;
mod compare_recorder;
mod connection;
mod defaults;
mod display;
mod ensemble;
mod error;
pub mod file;
pub mod palette;
pub mod paths;
mod recorder;
mod sinks;
mod space;
mod step_log;
pub mod svg;
mod trajectory;

pub use blueprint::{blueprint, compare_blueprint, space_blueprint, Layout};
pub use compare_recorder::{rises_in_words, CompareRecorder};
pub use connection::{check_listener, Connection, ConnectionWatch, WarningSink};
pub use defaults::{APP_ID, DEFAULT_CONNECT_URL};
pub use display::Shown;
pub use ensemble::EnsembleLog;
pub use error::RecordingError;
pub use recorder::{estimated_bytes, RecorderOptions, RerunRecorder};
pub use sinks::{open, run_progress, Output, SinkSpec};
pub use space::{wireframe, Slab, SpaceRecorder};
pub use trajectory::{Trajectory, TRACK_POINTS};
