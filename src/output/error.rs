//! What can go wrong with a recording's sinks.

use super::defaults::DEFAULT_CONNECT_URL;
use super::file::FileError;

/// Why a recording cannot be made, or stopped being made.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// `--connect` got something that is no proxy URL.
    #[error("{url} is not a Rerun proxy URL ({reason}); expected e.g. {DEFAULT_CONNECT_URL}")]
    BadUrl {
        /// The URL.
        url: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Nothing accepts connections at the `--connect` URL.
    #[error("no Rerun viewer or server is listening at {url} ({reason}); start one with `rerun --port {port}`, or use --save FILE.rrd")]
    NoListener {
        /// The URL.
        url: String,
        /// Its port.
        port: u16,
        /// The connection's error.
        reason: String,
    },
    /// A recording file cannot be written.
    #[error(transparent)]
    File(#[from] FileError),
    /// Writing a recording file failed during the run.
    #[error("writing the recording to {path} failed: {reason}")]
    FileFailed {
        /// The file being written.
        path: String,
        /// The cause (a full disk).
        reason: String,
    },
    /// The only sink, a live viewer, went away.
    #[error("the Rerun viewer at {url} went away mid-run ({reason}), and nothing else records this run, so it stops here; add --save FILE.rrd to keep a copy while streaming")]
    ViewerLost {
        /// The viewer's URL.
        url: String,
        /// How it went.
        reason: String,
    },
    /// `--serve` cannot bind.
    #[error("cannot serve on {addr}: {reason}")]
    Serve {
        /// The address.
        addr: String,
        /// Why.
        reason: String,
    },
    /// `--serve-memory-limit` is not a limit.
    #[error("invalid --serve-memory-limit {limit:?}: {reason}")]
    MemoryLimit {
        /// The limit as given.
        limit: String,
        /// Why it is not one.
        reason: String,
    },
    /// `--spawn` cannot start the viewer at all.
    #[error("cannot start a Rerun viewer: {0} (is `rerun` on PATH? It comes with `pip install rerun-sdk==0.36.3`)")]
    Spawn(String),
    /// The viewer `--spawn` started failed before it listened.
    #[error("the Rerun viewer started by --spawn {0}")]
    SpawnedViewerFailed(String),
    /// Rerun's own error.
    #[error("Rerun: {0}")]
    Rerun(#[from] rerun::RecordingStreamError),
}
