//! Recording files that no failure can spoil: written under a locked partial name, renamed into
//! place when complete, cut back to their last whole message when the disk fails, and
//! recoverable when the run was killed.

mod partial;
mod recover;
mod table;
mod writer;

pub use partial::{check, free_bytes, partial_path, FileError, PARTIAL_SUFFIX};
pub use recover::{recover, Recovered};
pub use table::{
    check_table, estimated_table_bytes, is_table, recover_table, RecoveredTable, TableFile,
    TableRecorder,
};
pub use writer::{finish_all_now, Placed, Progress, ProgressEntities, RecordingFile, WriteFailure};
