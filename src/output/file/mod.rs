//! Recording files that no failure can spoil: written under a locked partial name, renamed into
//! place when complete, cut back to their last whole message when the disk fails, and
//! recoverable when the run was killed.

mod partial;
mod recover;
mod writer;

pub use partial::{check, free_bytes, partial_path, FileError, PARTIAL_SUFFIX};
pub use recover::{recover, Recovered};
pub use writer::{finish_all_now, Placed, Progress, ProgressEntities, RecordingFile, WriteFailure};
