//! Reading scene files: the text from a file or a pipe, its dimension, and the file parsed as a
//! scene of the plane or of space.

use super::error::{invalid, SceneError};
use super::file::SceneFile;
use super::text::{parse_error_message, safe_name_from};
use serde::de::DeserializeOwned;
use serde::Deserialize;
use std::path::Path;

/// Scene files larger than this are refused: even 10⁶ explicit positions take about 40 MB, and a
/// device such as /dev/zero would otherwise be read until memory runs out.
pub const MAX_SCENE_FILE_BYTES: u64 = 64 << 20;

/// A scene file of either dimension, as its `dimension` key says.
#[derive(Debug, Clone)]
pub enum AnySceneFile {
    /// A scene in the plane (no `dimension`, or `dimension = 2`).
    Plane(SceneFile),
    /// A scene in space (`dimension = 3`).
    Space(SceneFile<3>),
}

/// The one key read before the rest: which dimension the file's coordinates have.
#[derive(Deserialize)]
struct DimensionProbe {
    dimension: Option<toml::Value>,
}

/// The dimension `text` declares: 2 without the key. Text that is not TOML at all reports as
/// planar, so that the full parse names the syntax error.
fn dimension_of(text: &str) -> Result<usize, SceneError> {
    let Ok(probe) = toml::from_str::<DimensionProbe>(text) else {
        return Ok(2);
    };
    match probe.dimension {
        None => Ok(2),
        Some(toml::Value::Integer(2)) => Ok(2),
        Some(toml::Value::Integer(3)) => Ok(3),
        Some(other) => Err(invalid(
            "dimension",
            format!("must be 2 (the plane) or 3 (space), got {other}"),
        )),
    }
}

/// The text of a scene file: a regular file or a pipe, at most [`MAX_SCENE_FILE_BYTES`] long.
fn read_text(path: &Path) -> Result<String, SceneError> {
    use std::io::Read;
    let shown = path.display().to_string();
    let read_error = |source: std::io::Error| SceneError::Read {
        path: shown.clone(),
        source,
    };
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(read_error)?
        .take(MAX_SCENE_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(read_error)?;
    if bytes.len() as u64 > MAX_SCENE_FILE_BYTES {
        return Err(SceneError::TooLarge {
            path: shown,
            limit_mib: MAX_SCENE_FILE_BYTES >> 20,
        });
    }
    String::from_utf8(bytes).map_err(|e| SceneError::Parse {
        path: shown.clone(),
        message: format!(
            "it is not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ),
    })
}

/// The file's stem as a scene name, for files that give none.
fn default_name(path: &Path) -> Option<String> {
    path.file_stem()
        .map(|s| safe_name_from(&s.to_string_lossy()))
}

/// `text` as a scene file of dimension D; `origin` names it in messages. A file of the other
/// dimension is refused by name, before its coordinates are read with the wrong length.
fn parse_as<const D: usize>(text: &str, origin: &str) -> Result<SceneFile<D>, SceneError>
where
    SceneFile<D>: DeserializeOwned,
{
    let dimension = dimension_of(text)?;
    if dimension != D {
        return Err(invalid(
            "dimension",
            if dimension == 3 {
                "this scene is in space (dimension = 3), and what reads it here takes scenes in the plane only"
            } else {
                "this scene is in the plane, not in space"
            },
        ));
    }
    toml::from_str(text).map_err(|e| SceneError::Parse {
        path: origin.to_string(),
        message: parse_error_message(text, &e),
    })
}

/// The scene file at `path` as one of dimension D, named after the file if it names itself not.
fn read_as<const D: usize>(path: &Path) -> Result<SceneFile<D>, SceneError>
where
    SceneFile<D>: DeserializeOwned,
{
    let text = read_text(path)?;
    let mut file = parse_as::<D>(&text, &path.display().to_string())?;
    if file.name.is_none() {
        file.name = default_name(path);
    }
    Ok(file)
}

impl SceneFile {
    /// Parses the text of a scene in the plane; `origin` names it in messages.
    pub fn parse(text: &str, origin: &str) -> Result<SceneFile, SceneError> {
        parse_as(text, origin)
    }

    /// Reads a scene file in the plane: a regular file or a pipe, at most
    /// [`MAX_SCENE_FILE_BYTES`] long.
    pub fn read(path: &Path) -> Result<SceneFile, SceneError> {
        read_as(path)
    }
}

impl SceneFile<3> {
    /// Parses the text of a scene in space; `origin` names it in messages.
    pub fn parse_space(text: &str, origin: &str) -> Result<SceneFile<3>, SceneError> {
        parse_as(text, origin)
    }

    /// Reads a scene file in space, as [`SceneFile::read`] does in the plane.
    pub fn read_space(path: &Path) -> Result<SceneFile<3>, SceneError> {
        read_as(path)
    }
}

impl AnySceneFile {
    /// Parses scene text of either dimension; `origin` names it in messages.
    pub fn parse(text: &str, origin: &str) -> Result<AnySceneFile, SceneError> {
        Ok(match dimension_of(text)? {
            3 => AnySceneFile::Space(parse_as(text, origin)?),
            _ => AnySceneFile::Plane(parse_as(text, origin)?),
        })
    }

    /// Reads a scene file of either dimension.
    pub fn read(path: &Path) -> Result<AnySceneFile, SceneError> {
        let text = read_text(path)?;
        let mut file = AnySceneFile::parse(&text, &path.display().to_string())?;
        if file.name().is_none() {
            file.set_name(default_name(path));
        }
        Ok(file)
    }

    /// The name the file gives itself.
    pub fn name(&self) -> Option<&str> {
        match self {
            AnySceneFile::Plane(file) => file.name.as_deref(),
            AnySceneFile::Space(file) => file.name.as_deref(),
        }
    }

    pub(super) fn set_name(&mut self, name: Option<String>) {
        match self {
            AnySceneFile::Plane(file) => file.name = name,
            AnySceneFile::Space(file) => file.name = name,
        }
    }

    /// Its one line for `--list-scenes`.
    pub fn description(&self) -> &str {
        match self {
            AnySceneFile::Plane(file) => &file.description,
            AnySceneFile::Space(file) => &file.description,
        }
    }
}
