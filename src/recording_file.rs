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
//!   [`recover`] turns into a complete recording.

use rerun::external::re_log_encoding::Encoder;
use rerun::external::re_log_encoding::{CrateVersion, DecoderApp, EncodeError, EncodingOptions};
use rerun::log::{ChunkBatcherConfig, LogMsg};
use rerun::sink::{LogSink, SinkFlushError};
use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::os::unix::fs::MetadataExt;
use std::os::unix::io::AsRawFd;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock, Weak};
use std::time::Duration;

/// The suffix of the file a run writes before it renames it into place.
pub const PARTIAL_SUFFIX: &str = ".partial";

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FileError {
    #[error("cannot write the recording to {path}: {reason}")]
    Unwritable { path: String, reason: String },
    #[error("{path} already exists; pass --force to replace it, or choose another --save file")]
    Exists { path: String },
    #[error("another run is writing {path} right now (it holds {partial}); wait for it to end, or choose another file")]
    Busy { path: String, partial: String },
    #[error("{partial} holds the recording of an earlier run that did not finish (it was killed, or its disk filled up); make it a complete recording with `confine recover {partial}`, or delete it, then run again")]
    Leftover { partial: String },
    #[error("{target} appeared while this run was recording, and --save never replaces a file unless --force is given; this run's complete recording is kept in {partial}")]
    AppearedMeanwhile { target: String, partial: String },
    #[error("writing the recording to {path} failed: {reason}")]
    Write { path: String, reason: String },
    #[error("cannot recover {path}: {reason}")]
    Recover { path: String, reason: String },
}

/// How far a recording got: the largest `step` written for the entity logged every step, and
/// for the positions.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Progress {
    pub every_step: Option<i64>,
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
    Failed { failure: WriteFailure, at: PathBuf },
}

/// A recording file being written; clones are handles to the same file.
#[derive(Clone)]
pub struct RecordingFile(Arc<Shared>);

struct Shared {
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

/// `out.rrd` → `out.rrd.partial`.
pub fn partial_path(target: &Path) -> PathBuf {
    let mut name = target.as_os_str().to_owned();
    name.push(PARTIAL_SUFFIX);
    PathBuf::from(name)
}

fn shown(path: &Path) -> String {
    path.display().to_string()
}

fn lock(file: &File, exclusive: bool) -> std::io::Result<bool> {
    let operation = if exclusive {
        libc::LOCK_EX
    } else {
        libc::LOCK_SH
    } | libc::LOCK_NB;
    // SAFETY: flock on a file descriptor this function borrows; no memory is involved.
    if unsafe { libc::flock(file.as_raw_fd(), operation) } == 0 {
        return Ok(true);
    }
    let error = std::io::Error::last_os_error();
    if error.kind() == std::io::ErrorKind::WouldBlock {
        Ok(false)
    } else {
        Err(error)
    }
}

/// Checks, without touching anything, that a recording can be written to `target`: its folder
/// exists, it is not a folder, it does not exist unless `replace`, and no other run is writing it
/// or left it unfinished.
pub fn check(target: &Path, replace: bool) -> Result<(), FileError> {
    check_target(target, replace)?;
    check_partial(target, &partial_path(target))
}

/// `target` can be written: its folder exists, it is not a folder, and it does not exist unless
/// `replace`.
fn check_target(target: &Path, replace: bool) -> Result<(), FileError> {
    let unwritable = |reason: String| FileError::Unwritable {
        path: shown(target),
        reason,
    };
    if target.is_dir() {
        return Err(unwritable("it is a folder; name a file in it".to_string()));
    }
    if let Some(parent) = target.parent().filter(|p| !p.as_os_str().is_empty()) {
        if parent.exists() && !parent.is_dir() {
            return Err(unwritable(format!("{} is not a folder", parent.display())));
        }
        if !parent.exists() {
            return Err(unwritable(format!(
                "the folder {} does not exist",
                parent.display()
            )));
        }
    }
    if !replace && target.symlink_metadata().is_ok() {
        return Err(FileError::Exists {
            path: shown(target),
        });
    }
    Ok(())
}

/// The partial file of `target` is free: not a folder, not locked by a run writing it, and not
/// the unfinished recording of an earlier run.
fn check_partial(target: &Path, partial: &Path) -> Result<(), FileError> {
    let unwritable = |reason: String| FileError::Unwritable {
        path: shown(target),
        reason,
    };
    if partial.is_dir() {
        return Err(unwritable(format!(
            "{} is a folder, and a run writes its recording there first",
            partial.display()
        )));
    }
    if let Ok(file) = File::open(partial) {
        match lock(&file, false) {
            Ok(false) => {
                return Err(FileError::Busy {
                    path: shown(target),
                    partial: shown(partial),
                })
            }
            Ok(true) if file.metadata().is_ok_and(|m| m.len() > 0) => {
                return Err(FileError::Leftover {
                    partial: shown(partial),
                })
            }
            _ => {}
        }
    }
    Ok(())
}

/// Opens `partial` for writing with an exclusive lock, insisting that the locked file is still the
/// one at that path (a run that just finished renames its own partial file away).
fn open_locked(target: &Path, partial: &Path) -> Result<File, FileError> {
    let unwritable = |reason: String| FileError::Unwritable {
        path: shown(target),
        reason,
    };
    for _ in 0..16 {
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(partial)
            .map_err(|e| unwritable(format!("{}: {e}", partial.display())))?;
        if !lock(&file, true).map_err(|e| unwritable(e.to_string()))? {
            return Err(FileError::Busy {
                path: shown(target),
                partial: shown(partial),
            });
        }
        let opened = file.metadata().map_err(|e| unwritable(e.to_string()))?;
        let same = std::fs::symlink_metadata(partial)
            .is_ok_and(|now| now.ino() == opened.ino() && now.dev() == opened.dev());
        if !same {
            continue;
        }
        if opened.len() > 0 {
            return Err(FileError::Leftover {
                partial: shown(partial),
            });
        }
        return Ok(file);
    }
    Err(unwritable(format!(
        "{} keeps being replaced by other runs",
        partial.display()
    )))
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

    fn create_with_partial(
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

    pub fn target(&self) -> &Path {
        &self.0.target
    }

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

    fn write(&self, msg: &LogMsg) {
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
        let failed = |reason: String| FileError::Write {
            path: shown(&self.target),
            reason,
        };
        if self.replace {
            std::fs::rename(&self.partial, &self.target).map_err(|e| {
                failed(format!("renaming {} into place: {e}", shown(&self.partial)))
            })?;
        } else {
            rename_no_replace(&self.partial, &self.target).map_err(|e| {
                if e.kind() == std::io::ErrorKind::AlreadyExists {
                    FileError::AppearedMeanwhile {
                        target: shown(&self.target),
                        partial: shown(&self.partial),
                    }
                } else {
                    failed(format!("renaming {} into place: {e}", shown(&self.partial)))
                }
            })?;
        }
        // The rename is durable only once the folder is written.
        let folder = match self.target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if let Ok(dir) = File::open(folder) {
            let _ = dir.sync_all();
        }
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

/// `rename` that fails with `AlreadyExists` instead of replacing `to`.
fn rename_no_replace(from: &Path, to: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        use std::ffi::CString;
        use std::os::unix::ffi::OsStrExt;
        let c = |p: &Path| {
            CString::new(p.as_os_str().as_bytes())
                .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e))
        };
        let (from_c, to_c) = (c(from)?, c(to)?);
        // SAFETY: both arguments are valid NUL-terminated paths that outlive the call.
        let result = unsafe {
            libc::renameat2(
                libc::AT_FDCWD,
                from_c.as_ptr(),
                libc::AT_FDCWD,
                to_c.as_ptr(),
                libc::RENAME_NOREPLACE,
            )
        };
        if result == 0 {
            return Ok(());
        }
        let error = std::io::Error::last_os_error();
        // Filesystems without RENAME_NOREPLACE: a hard link refuses an existing name too.
        if !matches!(
            error.raw_os_error(),
            Some(libc::EINVAL) | Some(libc::ENOSYS)
        ) {
            return Err(error);
        }
    }
    std::fs::hard_link(from, to)?;
    std::fs::remove_file(from)
}

/// The cause of a write error in a user's words.
fn describe(error: &EncodeError) -> String {
    match error {
        EncodeError::Write(io) => match io.raw_os_error() {
            Some(libc::ENOSPC) => format!("the disk is full ({io})"),
            Some(libc::EDQUOT) => format!("the disk quota is used up ({io})"),
            Some(libc::EFBIG) => {
                format!("the file reached the size limit of this process, `ulimit -f` ({io})")
            }
            _ => io.to_string(),
        },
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

/// Space left for an unprivileged writer on the filesystem that holds `path`'s folder.
pub fn free_bytes(path: &Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let c_path = std::ffi::CString::new(folder.as_os_str().as_bytes()).ok()?;
    let mut stats = std::mem::MaybeUninit::<libc::statvfs>::uninit();
    // SAFETY: a valid NUL-terminated path and a pointer to space for one statvfs.
    if unsafe { libc::statvfs(c_path.as_ptr(), stats.as_mut_ptr()) } != 0 {
        return None;
    }
    // SAFETY: statvfs returned 0, so it filled the struct.
    let stats = unsafe { stats.assume_init() };
    // Pseudo filesystems (/proc, /sys) have no size at all: their free space means nothing.
    if stats.f_blocks == 0 {
        return None;
    }
    Some(stats.f_bavail.saturating_mul(stats.f_frsize))
}

/// What [`recover`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct Recovered {
    pub messages: usize,
    pub progress: Progress,
    /// Bytes at the end of the partial file that did not form a whole message.
    pub dropped_bytes: u64,
    pub written: PathBuf,
}

/// Turns the partial file of a run that was killed (or whose disk filled up) into a complete
/// recording at `target`: every whole message it holds, then a footer. The partial file is
/// removed once the recording is in place.
pub fn recover(
    partial: &Path,
    target: &Path,
    replace: bool,
    entities: ProgressEntities,
) -> Result<Recovered, FileError> {
    let failed = |reason: String| FileError::Recover {
        path: shown(partial),
        reason,
    };
    if partial.is_dir() {
        return Err(failed("it is a folder".to_string()));
    }
    let input = File::open(partial).map_err(|e| failed(e.to_string()))?;
    if !lock(&input, false).map_err(|e| failed(e.to_string()))? {
        return Err(failed(
            "a run is still writing it; wait for that run to end".to_string(),
        ));
    }
    let size = input.metadata().map_err(|e| failed(e.to_string()))?.len();
    // The recovered recording is written beside the target under its own temporary name, which
    // is never the partial file being read.
    let mut scratch = target.as_os_str().to_owned();
    scratch.push(".recovering");
    let output =
        RecordingFile::create_with_partial(target, &PathBuf::from(scratch), replace, entities)?;
    let mut messages = 0;
    let mut decoder = DecoderApp::decode_lazy(std::io::BufReader::new(&input));
    for msg in decoder.by_ref() {
        let Ok(msg) = msg else {
            // The tail of a killed run: a message cut off in the middle.
            break;
        };
        output.0.write(&msg);
        messages += 1;
        if let Some(failure) = output.failure() {
            return Err(FileError::Write {
                path: shown(target),
                reason: failure.reason,
            });
        }
    }
    if messages == 0 {
        output.discard();
        return Err(failed("it holds no recorded data".to_string()));
    }
    let dropped_bytes = size.saturating_sub(decoder.num_bytes_processed());
    let progress = output.progress();
    match output.finish()? {
        Placed::Complete(written) => {
            std::fs::remove_file(partial).map_err(|e| failed(e.to_string()))?;
            Ok(Recovered {
                messages,
                progress,
                dropped_bytes,
                written,
            })
        }
        Placed::Failed { failure, .. } => Err(FileError::Write {
            path: shown(target),
            reason: failure.reason,
        }),
    }
}
