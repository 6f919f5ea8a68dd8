//! Why a reproduction stopped: the one error of every part of `confine reproduce`.

use crate::output::file::FileError;
use crate::output::RecordingError;
use crate::physics::simulation::SimError;
use crate::scene::catalog::CatalogError;
use crate::scene::SceneError;

/// Why the reproduction stopped.
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    /// The output folder cannot be made.
    #[error("cannot create the output folder {path}")]
    CreateDir {
        /// The file or folder.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// A file cannot be written.
    #[error("cannot write {path}")]
    Write {
        /// The file or folder.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// An experiment's scene is missing.
    #[error("experiment {experiment}")]
    Catalog {
        /// The experiment.
        experiment: String,
        /// Why.
        source: CatalogError,
    },
    /// An experiment's scene is invalid.
    #[error("experiment {experiment}")]
    Scene {
        /// The experiment.
        experiment: String,
        /// Why.
        source: SceneError,
    },
    /// A recording cannot be opened.
    #[error("opening the recording {path}")]
    Recording {
        /// The file or folder.
        path: String,
        /// Why.
        source: RecordingError,
    },
    /// A recording cannot be completed.
    #[error("cannot finish the recording {path}: {reason}")]
    Flush {
        /// The file or folder.
        path: String,
        /// Why.
        reason: String,
    },
    /// A recording file failed.
    #[error(transparent)]
    File(#[from] FileError),
    /// A run failed.
    #[error("simulating {experiment}")]
    Simulation {
        /// The experiment.
        experiment: String,
        /// Why.
        source: SimError,
    },
}
