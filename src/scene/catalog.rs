//! The scenes that ship with the simulator (the six experiments of the paper's Section 4, the
//! disk and the dumbbell at 10⁵ to 10⁶ particles, and four of the paper's class of models: a
//! confined log gas, a Riesz gas, two species and an aggregation model), and
//! how a `--scene` argument is resolved: a path to a TOML file, or a name of a file in `scenes/`.

use super::error::SceneError;
use super::file::SceneFile;
use super::reading::AnySceneFile;
use super::text::clipped;
use std::path::{Path, PathBuf};

/// Built into the binary so that names resolve from any working directory.
pub const BUILTIN: &[(&str, &str)] = &[
    (
        "circle-case1",
        include_str!("../../scenes/circle-case1.toml"),
    ),
    (
        "circle-case2",
        include_str!("../../scenes/circle-case2.toml"),
    ),
    ("dumbbell", include_str!("../../scenes/dumbbell.toml")),
    ("channel", include_str!("../../scenes/channel.toml")),
    (
        "channel-bump",
        include_str!("../../scenes/channel-bump.toml"),
    ),
    (
        "channel-horseshoe",
        include_str!("../../scenes/channel-horseshoe.toml"),
    ),
    ("disk-large", include_str!("../../scenes/disk-large.toml")),
    (
        "dumbbell-large",
        include_str!("../../scenes/dumbbell-large.toml"),
    ),
    (
        "log-gas-well",
        include_str!("../../scenes/log-gas-well.toml"),
    ),
    (
        "riesz-dumbbell",
        include_str!("../../scenes/riesz-dumbbell.toml"),
    ),
    (
        "species-horseshoe",
        include_str!("../../scenes/species-horseshoe.toml"),
    ),
    (
        "aggregation-dumbbell",
        include_str!("../../scenes/aggregation-dumbbell.toml"),
    ),
];

/// The six experiments of the paper's Section 4 in space, built in like [`BUILTIN`].
pub const BUILTIN_IN_SPACE: &[(&str, &str)] = &[
    ("ball-case1", include_str!("../../scenes/ball-case1.toml")),
    ("ball-case2", include_str!("../../scenes/ball-case2.toml")),
    (
        "dumbbell-revolution",
        include_str!("../../scenes/dumbbell-revolution.toml"),
    ),
    ("pipe", include_str!("../../scenes/pipe.toml")),
    ("pipe-bump", include_str!("../../scenes/pipe-bump.toml")),
    ("pipe-cup", include_str!("../../scenes/pipe-cup.toml")),
];

/// Short names users already type.
pub const ALIASES: &[(&str, &str)] =
    &[("horseshoe", "channel-horseshoe"), ("bump", "channel-bump")];

/// The folder searched for scene files by name, before the built-in scenes.
pub const SCENE_DIR: &str = "scenes";

/// Why `--scene` found no scene.
#[derive(Debug, thiserror::Error)]
pub enum CatalogError {
    /// A path that names no file.
    #[error("no scene file at {0}")]
    NoSuchFile(String),
    /// A path that names a folder or a device.
    #[error("{path} is {what}, not a scene file")]
    NotAFile {
        /// The path.
        path: String,
        /// "a folder", "a device", "a socket".
        what: &'static str,
    },
    /// A name no scene has.
    #[error("no scene named {name:?}; available: {available}")]
    UnknownName {
        /// The name asked for.
        name: String,
        /// The names there are.
        available: String,
    },
    /// The scene file itself is wrong.
    #[error(transparent)]
    Scene(#[from] SceneError),
}

/// One entry of `--list-scenes`.
#[derive(Debug, Clone, PartialEq)]
pub struct Listing {
    /// The name to pass to `--scene`.
    pub name: String,
    /// Its one line.
    pub description: String,
    /// "built in", or the file it comes from.
    pub source: String,
}

fn canonical_name(name: &str) -> &str {
    ALIASES
        .iter()
        .find(|(alias, _)| *alias == name)
        .map_or(name, |(_, target)| target)
}

fn looks_like_path(arg: &str) -> bool {
    arg.contains('/') || arg.contains(std::path::MAIN_SEPARATOR) || arg.ends_with(".toml")
}

/// Where a `--scene` argument leads: a file to read, or a built-in scene's text.
enum Source {
    File(PathBuf),
    Builtin(&'static str, &'static str),
}

/// Resolves `--scene`: an existing file, else `scenes/<name>.toml`, else a built-in scene.
fn resolve(arg: &str) -> Result<Source, CatalogError> {
    let as_path = Path::new(arg);
    if let Ok(metadata) = std::fs::metadata(as_path) {
        use std::os::unix::fs::FileTypeExt;
        let kind = metadata.file_type();
        // Pipes are read like files (`--scene <(generate-scene)`); folders and devices are not
        // scene files, whatever their name.
        if kind.is_file() || kind.is_fifo() {
            return Ok(Source::File(as_path.to_path_buf()));
        }
        let what = if kind.is_dir() {
            "a folder"
        } else if kind.is_char_device() || kind.is_block_device() {
            "a device"
        } else {
            "a socket"
        };
        return Err(CatalogError::NotAFile {
            path: clipped(arg, 200),
            what,
        });
    }
    if looks_like_path(arg) {
        return Err(CatalogError::NoSuchFile(clipped(arg, 200)));
    }
    let name = canonical_name(arg);
    let local: PathBuf = Path::new(SCENE_DIR).join(format!("{name}.toml"));
    if local.is_file() {
        return Ok(Source::File(local));
    }
    match BUILTIN
        .iter()
        .chain(BUILTIN_IN_SPACE)
        .find(|(builtin, _)| *builtin == name)
    {
        Some(&(builtin, text)) => Ok(Source::Builtin(builtin, text)),
        None => Err(CatalogError::UnknownName {
            name: clipped(arg, 200),
            available: list()
                .iter()
                .map(|l| l.name.clone())
                .collect::<Vec<_>>()
                .join(", "),
        }),
    }
}

/// The scene `--scene` names, which must be one in the plane (the modes other than a single run
/// are planar so far; a scene in space is refused by name).
pub fn load(arg: &str) -> Result<SceneFile, CatalogError> {
    match resolve(arg)? {
        Source::File(path) => Ok(SceneFile::read(&path)?),
        Source::Builtin(builtin, text) => {
            let mut file = SceneFile::parse(text, &format!("built-in scene {builtin}"))?;
            file.name.get_or_insert_with(|| builtin.to_string());
            Ok(file)
        }
    }
}

/// A scene in space by name or path, as [`load`] reads one in the plane.
pub fn load_space(arg: &str) -> Result<SceneFile<3>, CatalogError> {
    match resolve(arg)? {
        Source::File(path) => Ok(SceneFile::read_space(&path)?),
        Source::Builtin(builtin, text) => {
            let mut file = SceneFile::parse_space(text, &format!("built-in scene {builtin}"))?;
            file.name.get_or_insert_with(|| builtin.to_string());
            Ok(file)
        }
    }
}

/// The scene `--scene` names, in the plane or in space.
pub fn load_any(arg: &str) -> Result<AnySceneFile, CatalogError> {
    match resolve(arg)? {
        Source::File(path) => Ok(AnySceneFile::read(&path)?),
        Source::Builtin(builtin, text) => {
            let mut file = AnySceneFile::parse(text, &format!("built-in scene {builtin}"))?;
            if file.name().is_none() {
                file.set_name(Some(builtin.to_string()));
            }
            Ok(file)
        }
    }
}

/// Built-in scenes, plus any other `scenes/*.toml` in the working directory.
pub fn list() -> Vec<Listing> {
    let mut listings: Vec<Listing> = BUILTIN
        .iter()
        .chain(BUILTIN_IN_SPACE)
        .map(|(name, text)| Listing {
            name: name.to_string(),
            description: AnySceneFile::parse(text, name)
                .map(|f| f.description().to_string())
                .unwrap_or_else(|e| format!("(invalid: {e})")),
            source: "built in".to_string(),
        })
        .collect();
    if let Ok(entries) = std::fs::read_dir(SCENE_DIR) {
        let mut extra: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        extra.sort();
        for path in extra {
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            if listings.iter().any(|l| l.name == name) {
                continue;
            }
            let description = AnySceneFile::read(&path)
                .map(|f| f.description().to_string())
                .unwrap_or_else(|e| format!("(invalid: {e})"));
            listings.push(Listing {
                name,
                description,
                source: path.display().to_string(),
            });
        }
    }
    listings
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::geometry::BoundaryQuery;
    use crate::scene::{Overrides, Scene};

    #[test]
    fn every_builtin_scene_validates_and_places_its_particles() {
        for (name, _) in BUILTIN {
            let file = load(name).unwrap();
            let scene = file
                .into_scene(&Overrides::default())
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            let points = scene.setup.initial_positions().unwrap();
            assert_eq!(points.len(), scene.setup.run.n, "{name}");
            for p in &points {
                assert!(scene.setup.domain.signed_distance(*p) < 0.0, "{name}: {p}");
            }
        }
    }

    #[test]
    fn every_builtin_scene_in_space_validates_and_places_its_particles_inside() {
        for (name, _) in BUILTIN_IN_SPACE {
            let AnySceneFile::Space(file) = load_any(name).unwrap() else {
                panic!("{name} is not in space");
            };
            let scene = file
                .into_space_scene(&Overrides::default())
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            let points = scene.setup.initial_positions().unwrap();
            assert_eq!(points.len(), scene.setup.run.n, "{name}");
            for p in &points {
                assert!(scene.setup.domain.signed_distance(*p) < 0.0, "{name}: {p}");
            }
            // The planar modes refuse it by its dimension.
            let refused = load(name).unwrap_err().to_string();
            assert!(refused.contains("dimension = 3"), "{name}: {refused}");
        }
    }

    #[test]
    fn the_readme_scene_examples_are_valid_scenes() {
        let readme = include_str!("../../README.md");
        let scenes: Vec<Scene> = readme
            .split("```toml\n")
            .skip(1)
            .map(|block| {
                let text = &block[..block.find("```").unwrap()];
                SceneFile::parse(text, "README")
                    .unwrap()
                    .into_scene(&Overrides::default())
                    .unwrap()
            })
            .collect();
        assert_eq!(scenes.len(), 2);
        let (geometry, model) = (&scenes[0], &scenes[1]);
        assert_eq!(geometry.setup.domain.contours().len(), 2);
        assert!(!geometry.setup.energy.fields.is_empty());
        assert_eq!(geometry.setup.initial_positions().unwrap().len(), 500);
        // Two species with a soft core between them, a well and an oscillating drive.
        let interaction = &model.setup.energy.interaction;
        assert_eq!(interaction.counts(), Some(&[200, 400][..]));
        assert_eq!(interaction.term(0, 1).strength, 2.0);
        assert!(
            !interaction.term(0, 1).law.is_singular() && interaction.term(0, 0).law.is_singular()
        );
        assert_eq!(model.setup.energy.fields.len(), 2);
        assert!(model.setup.energy.is_time_dependent());
        let points = model.setup.initial_positions().unwrap();
        assert_eq!(points.len(), 600);
        assert!(points[..200].iter().all(|p| p.norm() <= 0.4));
    }

    #[test]
    fn alias_and_unknown_names() {
        assert_eq!(
            load("horseshoe").unwrap().name.as_deref(),
            Some("channel-horseshoe")
        );
        let err = load("horsehoe").unwrap_err().to_string();
        assert!(
            err.contains("channel-horseshoe") && err.contains("horsehoe"),
            "{err}"
        );
        assert!(matches!(
            load("nowhere/x.toml"),
            Err(CatalogError::NoSuchFile(_))
        ));
    }
}
