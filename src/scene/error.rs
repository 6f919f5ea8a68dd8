//! What can be wrong with a scene, and where.

use crate::physics::geometry::GeometryError;
use crate::physics::initial::PlacementError;

/// What is wrong with a scene.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("cannot read scene file {path}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a scene file: TOML syntax, types, unknown or missing keys.
    #[error("scene file {path} is not valid: {message}")]
    Parse {
        /// The file.
        path: String,
        /// The parser's account, with the place.
        message: String,
    },
    /// The file is too large to be a scene file.
    #[error("scene file {path} is larger than {limit_mib} MiB; scene files are small text files")]
    TooLarge {
        /// The file.
        path: String,
        /// The limit in MiB.
        limit_mib: u64,
    },
    /// The boundary is not a valid domain.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// The initial data cannot be placed.
    #[error(transparent)]
    Placement(#[from] PlacementError),
    /// A `[[surface]]`'s section is not a valid planar domain.
    #[error("surface #{surface}'s section: {problem}")]
    InSurface {
        /// The surface, from 1.
        surface: usize,
        /// Why (a field, not the error's source, so that it is printed once).
        problem: Box<SceneError>,
    },
    /// A value is impossible.
    #[error("invalid value for {field}: {reason}")]
    Invalid {
        /// Where in the scene (`dt`, `boundary #1.radius`).
        field: String,
        /// What is wrong with it.
        reason: String,
    },
}

/// An [`SceneError::Invalid`] for `field`.
pub(super) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        field: field.into(),
        reason: reason.into(),
    }
}
