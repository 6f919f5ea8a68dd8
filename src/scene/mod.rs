//! The scene layer: scene files (TOML), their validation section by section into a [`Scene`]
//! whose physics is a [`crate::physics::Setup`], the built-in catalogue, and `--compare`'s
//! variants of a scene.

mod boundary;
pub mod catalog;
mod colour;
pub mod compare;
mod energy;
mod error;
mod file;
mod initial;
mod run;
mod text;
mod validated;
mod values;
mod view;

pub use colour::{ColourRule, Group};
pub use error::SceneError;
pub use file::{
    BoundarySpec, ColourSpec, DriveSpec, EdgeSpec, EndsSpec, InitialSpec, Normalisation,
    RegionSpec, RoleSpec, RunSpec, SceneFile, SideSpec, ViewSpec, MAX_SCENE_FILE_BYTES,
};
pub use run::{Overrides, MAX_PARTICLES};
pub use text::{clipped, is_safe_name};
pub use validated::Scene;
pub use values::{MAX_COORDINATE, MIN_WALL_LENGTH};
pub use view::ViewSettings;
