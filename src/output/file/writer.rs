//! Recording files that no failure can spoil.
//!
//! A run never writes its `.rrd` file in place. It writes `<file>.partial` next to it, holding an
//! exclusive lock on it for as long as it writes, and renames it into place once the footer is
//! written, so that:
//! - an existing file is untouched until the recording that replaces it is complete (and a file
//!   named with `--save` is never replaced unless asked for, even when one appears mid-run);
//! - a second run writing the same file at the same time is refused at its start;
//! - every message is written whole, in the calling thread, so that a write failure (a full disk,
//!   the `ulimit -f` limit) is known at once: the file is cut back to the last whole message, the
//!   footer is written if there is room for it, and the run stops naming the cause;
//! - a run that is killed leaves `<file>.partial`, readable up to its last whole message, which
//!   [`recover()`] turns into a complete recording.

use super::partial::{
    check_partial, check_target, describe_io, open_locked, partial_path, place, shown, FileError,
};
use rerun::external::re_log_encoding::Encoder;
use rerun::external::re_log_encoding::{CrateVersion, EncodeError, EncodingOptions};
use rerun::log::{ChunkBatcherConfig, LogMsg};
use rerun::sink::{LogSink, SinkFlushError};
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock, Weak};
use std::time::Duration;

/// How far a recording got: the largest `step` written for the entity logged every step, and
/// for the positions.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Progress {
    /// The last step of the entity logged every step.
    pub every_step: Option<i64>,
    /// The last step with positions.
    pub positions: Option<i64>,
}

impl Progress {
    /// "steps 0 to 332 (positions to step 330)", or `None` when no step was written.
    pub fn describe(&self) -> Option<String> {
        let steps = self.every_step?;
        Some(match self.positions {
            Some(p) => format!("steps 0 to {steps} (positions to step {p})"),
            None => format!("steps 0 to {steps}"),
        })
    }
}

/// Which entities tell how far a recording got (see [`Progress`]).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ProgressEntities {
    /// Logged at every step on the `step` timeline.
    pub every_step: Option<String>,
    /// The particles' positions.
    pub positions: Option<String>,
}

/// Why writing stopped, and what the file holds.
#[derive(Debug, Clone, PartialEq)]
pub struct WriteFailure {
    /// The cause in words: "the disk is full (No space left on device (os error 28))".
    pub reason: String,
    /// How far the file got.
    pub progress: Progress,
    /// Whether the footer could still be written after the file was cut back to its last whole
    /// message: then it is a complete recording of everything before the failure.
    pub complete: bool,
}

/// Where a finished recording ended up.
#[derive(Debug, Clone, PartialEq)]
pub enum Placed {
    /// Complete, at its own name.
    Complete(PathBuf),
    /// Writing failed: complete up to the failure at its own name, or readable in the partial
    /// file that [`recover`] completes.
    Failed {
        /// What happened.
        failure: WriteFailure,
        /// Where the file is.
        at: PathBuf,
    },
}

/// A recording file being written; clones are handles to the same file.
#[derive(Clone)]
pub struct RecordingFile(pub(super) Arc<Shared>);

pub(super) struct Shared {
    target: PathBuf,
    partial: PathBuf,
    replace: bool,
    entities: ProgressEntities,
    state: Mutex<State>,
}

enum State {
    Writing(Writer),
    Failed(WriteFailure),
    Placed(Placed),
}

struct Writer {
    encoder: Encoder<SharedFile>,
    file: Arc<File>,
    /// Bytes of whole messages in the file.
    good_len: u64,
    progress: Progress,
}

/// The encoder writes through this handle; the writer keeps another one to cut the file back.
struct SharedFile(Arc<File>);

impl Write for SharedFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        (&*self.0).write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        (&*self.0).flush()
    }
}

/// The files still being written, for [`finish_all_now`].
fn open_files() -> &'static Mutex<Vec<Weak<Shared>>> {
    static OPEN: OnceLock<Mutex<Vec<Weak<Shared>>>> = OnceLock::new();
    OPEN.get_or_init(|| Mutex::new(Vec::new()))
}

impl RecordingFile {
    /// Starts writing a recording that will end up at `target` (replacing a file there only when
    /// `replace`); it is written to `target.partial` until [`RecordingFile::finish`].
    pub fn create(
        target: &Path,
        replace: bool,
        entities: ProgressEntities,
    ) -> Result<RecordingFile, FileError> {
        Self::create_with_partial(target, &partial_path(target), replace, entities)
    }

    pub(super) fn create_with_partial(
        target: &Path,
        partial: &Path,
        replace: bool,
        entities: ProgressEntities,
    ) -> Result<RecordingFile, FileError> {
        check_target(target, replace)?;
        check_partial(target, partial)?;
        let partial = partial.to_path_buf();
        let file = Arc::new(open_locked(target, &partial)?);
        let failed = |e: EncodeError| FileError::Unwritable {
            path: shown(target),
            reason: e.to_string(),
        };
        let encoder = Encoder::new_eager(
            CrateVersion::LOCAL,
            EncodingOptions::PROTOBUF_COMPRESSED,
            SharedFile(Arc::clone(&file)),
        )
        .map_err(failed)?;
        let good_len = (&*file)
            .stream_position()
            .map_err(|e| failed(EncodeError::Write(e)))?;
        let shared = Arc::new(Shared {
            target: target.to_path_buf(),
            partial,
            replace,
            entities,
            state: Mutex::new(State::Writing(Writer {
                encoder,
                file,
                good_len,
                progress: Progress::default(),
            })),
        });
        open_files()
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .push(Arc::downgrade(&shared));
        Ok(RecordingFile(shared))
    }

    /// Where the recording goes when complete.
    pub fn target(&self) -> &Path {
        &self.0.target
    }

    /// Where it is written until then.
    pub fn partial(&self) -> &Path {
        &self.0.partial
    }

    fn state(&self) -> MutexGuard<'_, State> {
        self.0.state()
    }

    /// Why writing stopped, if it has.
    pub fn failure(&self) -> Option<WriteFailure> {
        match &*self.state() {
            State::Failed(failure) => Some(failure.clone()),
            State::Placed(Placed::Failed { failure, .. }) => Some(failure.clone()),
            _ => None,
        }
    }

    /// How far the recording has got on disk.
    pub fn progress(&self) -> Progress {
        match &*self.state() {
            State::Writing(writer) => writer.progress,
            State::Failed(failure) | State::Placed(Placed::Failed { failure, .. }) => {
                failure.progress
            }
            State::Placed(Placed::Complete(_)) => Progress::default(),
        }
    }

    /// Writes the footer and renames the file into place; what is logged afterwards is dropped.
    /// Call it after flushing the recording stream. A file whose writing failed is placed too
    /// when its footer could be written, and otherwise stays at its partial name.
    pub fn finish(&self) -> Result<Placed, FileError> {
        self.0.finish()
    }

    /// A sink for a recording stream that writes into this file.
    pub fn sink(&self) -> Box<dyn LogSink> {
        Box::new(FileSink(self.clone()))
    }

    /// Removes the file before anything was recorded in it (a run that could not start).
    pub fn discard(self) {
        let mut state = self.state();
        if let State::Writing(writer) = &*state {
            let _ = std::fs::remove_file(&self.0.partial);
            let _ = writer.file.set_len(0);
            *state = State::Placed(Placed::Complete(PathBuf::new()));
        }
    }
}

impl Shared {
    fn state(&self) -> MutexGuard<'_, State> {
        // A panic while writing leaves a state that still describes the file.
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    pub(super) fn write(&self, msg: &LogMsg) {
        let mut state = self.state();
        let State::Writing(writer) = &mut *state else {
            return;
        };
        match writer.encoder.append(msg) {
            Ok(written) => {
                writer.good_len += written;
                writer.note(msg, &self.entities);
            }
            Err(error) => {
                let State::Writing(writer) =
                    std::mem::replace(&mut *state, State::Placed(Placed::Complete(PathBuf::new())))
                else {
                    unreachable!("matched above")
                };
                *state = State::Failed(writer.fail(&error));
            }
        }
    }

    fn finish(&self) -> Result<Placed, FileError> {
        let mut state = self.state();
        let failure =
            match std::mem::replace(&mut *state, State::Placed(Placed::Complete(PathBuf::new()))) {
                State::Placed(placed) => {
                    *state = State::Placed(placed.clone());
                    return Ok(placed);
                }
                State::Failed(failure) => failure,
                State::Writing(mut writer) => match writer.encoder.finish() {
                    Ok(()) => match writer.file.sync_all() {
                        Ok(()) => {
                            // The footer is written: nothing may write into the file after it.
                            let _ = writer.encoder.into_inner();
                            let placed = self.place()?;
                            *state = State::Placed(Placed::Complete(placed.clone()));
                            return Ok(Placed::Complete(placed));
                        }
                        Err(e) => writer.fail(&EncodeError::Write(e)),
                    },
                    Err(e) => writer.fail(&e),
                },
            };
        let placed = if failure.complete {
            match self.place() {
                Ok(at) => Placed::Failed { failure, at },
                Err(e) => {
                    *state = State::Failed(failure);
                    return Err(e);
                }
            }
        } else {
            Placed::Failed {
                failure,
                at: self.partial.clone(),
            }
        };
        *state = State::Placed(placed.clone());
        Ok(placed)
    }

    /// Renames the partial file to the target (never over an existing file unless `replace`).
    fn place(&self) -> Result<PathBuf, FileError> {
        place(&self.partial, &self.target, self.replace)?;
        Ok(self.target.clone())
    }
}

impl Drop for Shared {
    fn drop(&mut self) {
        // A recording dropped without `finish` (an error path, a panic) keeps what it holds.
        if matches!(&*self.state(), State::Writing(_)) {
            let _ = self.finish();
        }
    }
}

/// The cause of a write error in a user's words.
fn describe(error: &EncodeError) -> String {
    match error {
        EncodeError::Write(io) => describe_io(io),
        other => other.to_string(),
    }
}

impl Writer {
    /// Cuts the file back to its last whole message and tries to write the footer there.
    fn fail(mut self, error: &EncodeError) -> WriteFailure {
        let cut = |writer: &mut Writer| {
            writer.file.set_len(writer.good_len).is_ok()
                && (&*writer.file)
                    .seek(SeekFrom::Start(writer.good_len))
                    .is_ok()
        };
        let complete =
            cut(&mut self) && self.encoder.finish().is_ok() && self.file.sync_all().is_ok();
        if !complete {
            cut(&mut self);
        }
        // The encoder may not write again (its drop would try the footer once more).
        let _ = self.encoder.into_inner();
        WriteFailure {
            reason: describe(error),
            progress: self.progress,
            complete,
        }
    }

    /// Updates the progress from a message that is now on disk.
    fn note(&mut self, msg: &LogMsg, entities: &ProgressEntities) {
        let LogMsg::ArrowMsg(_, arrow) = msg else {
            return;
        };
        if entities.every_step.is_none() && entities.positions.is_none() {
            return;
        }
        let Ok(chunk) = rerun::log::Chunk::from_arrow_msg(arrow) else {
            return;
        };
        let Some(steps) = chunk.timelines().get(&"step".into()) else {
            return;
        };
        let last = steps.time_range().max().as_i64();
        let path = chunk.entity_path().to_string();
        let path = path.trim_start_matches('/');
        for (entity, slot) in [
            (&entities.every_step, &mut self.progress.every_step),
            (&entities.positions, &mut self.progress.positions),
        ] {
            if entity.as_deref() == Some(path) {
                *slot = Some(slot.map_or(last, |s| s.max(last)));
            }
        }
    }
}

/// The [`LogSink`] of a [`RecordingFile`].
struct FileSink(RecordingFile);

impl LogSink for FileSink {
    fn send(&self, msg: LogMsg) {
        self.0 .0.write(&msg);
    }

    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        // Every message is written when it is sent; a failure is reported by the run, which
        // polls [`RecordingFile::failure`], with what the file holds.
        Ok(())
    }

    fn default_batcher_config(&self) -> ChunkBatcherConfig {
        ChunkBatcherConfig::DEFAULT
    }
}

/// Finishes every recording still being written, at once (a second Ctrl-C): each gets its footer
/// after its last whole message and is renamed into place.
pub fn finish_all_now() -> Vec<Result<Placed, FileError>> {
    let files: Vec<Arc<Shared>> = open_files()
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
        .iter()
        .filter_map(Weak::upgrade)
        .collect();
    files
        .iter()
        .filter(|f| matches!(&*f.state(), State::Writing(_)))
        .map(|f| f.finish())
        .collect()
}
