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
mod interaction;
mod noise;
mod reading;
mod run;
mod species;
mod text;
mod validated;
mod values;
mod view;
mod walls;

pub use colour::{ColourRule, Colouring, Group, SpeciesLook};
pub use error::SceneError;
pub use file::{
    BoundarySpec, ColourSpec, DriveSpec, EdgeSpec, EndsSpec, InitialSpec, InteractionSpec, LawName,
    LawSpec, NoiseSpec, Normalisation, PairLawSpec, RegionSpec, RoleSpec, RunSpec, SceneFile,
    SideSpec, SpeciesSpec, SurfaceSpec, SweepSpec, ViewSpec, WellSpec,
};
pub use reading::{AnySceneFile, MAX_SCENE_FILE_BYTES};
pub use run::{ModelParameter, Overrides, MAX_PARTICLES};
pub use species::SPECIES_PALETTE;
pub use text::{clipped, is_safe_name};
pub use validated::{Scene, SpaceScene};
pub use values::{MAX_COORDINATE, MIN_WALL_LENGTH};
pub use view::ViewSettings;
pub use walls::SceneWalls;
