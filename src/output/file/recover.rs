//! Completing the partial file of a run that was killed: every whole message it holds, then a
//! footer.

use super::partial::{clear_stale_recovery, lock, recovering_path, shown, FileError};
use super::writer::{Placed, Progress, ProgressEntities, RecordingFile};
use rerun::external::re_log_encoding::DecoderApp;
use std::fs::File;
use std::path::{Path, PathBuf};

/// What [`recover`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct Recovered {
    /// Whole messages written.
    pub messages: usize,
    /// How far the recording goes.
    pub progress: Progress,
    /// Bytes at the end of the partial file that did not form a whole message.
    pub dropped_bytes: u64,
    /// The complete recording.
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
    let scratch = recovering_path(target);
    clear_stale_recovery(&scratch);
    let output = RecordingFile::create_with_partial(target, &scratch, replace, entities)?;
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
