//! What the reproduction needs of the plane and of space: a dimension's scenes from the
//! catalogue, the layout its recordings open with, and the recorder that writes them.

use super::error::ReproduceError;
use crate::output::{
    blueprint, space_blueprint, Layout, Output, RecorderOptions, RerunRecorder, Slab, SpaceRecorder,
};
use crate::physics::geometry::{Domain, Domain3, Walls};
use crate::physics::observer::Observer;
use crate::scene::{catalog, Overrides, Scene};

/// The walls of one dimension, with how its experiments are read and recorded.
pub(super) trait Dimension<const D: usize>: Walls<D> + Clone + Sized {
    /// The observer that records a run.
    type Recorder: Observer<D>;

    /// The catalogue's scene `name` with `overrides`, for `experiment`.
    fn scene(
        name: &str,
        overrides: &Overrides,
        experiment: &str,
    ) -> Result<Scene<Self, D>, ReproduceError>;

    /// The layout a recording of `scene` opens with: playing from the start.
    fn layout(scene: &Scene<Self, D>) -> Layout;

    /// A recorder of `scene` into `output`, with no arrows or tracks.
    fn recorder(output: &Output, scene: &Scene<Self, D>) -> Self::Recorder;
}

fn catalog_error(experiment: &str) -> impl Fn(catalog::CatalogError) -> ReproduceError + '_ {
    move |source| ReproduceError::Catalog {
        experiment: experiment.to_string(),
        source,
    }
}

fn scene_error(experiment: &str) -> impl Fn(crate::scene::SceneError) -> ReproduceError + '_ {
    move |source| ReproduceError::Scene {
        experiment: experiment.to_string(),
        source,
    }
}

impl Dimension<2> for Domain {
    type Recorder = RerunRecorder;

    fn scene(name: &str, overrides: &Overrides, experiment: &str) -> Result<Scene, ReproduceError> {
        catalog::load(name)
            .map_err(catalog_error(experiment))?
            .into_scene(overrides)
            .map_err(scene_error(experiment))
    }

    fn layout(scene: &Scene) -> Layout {
        blueprint(scene, false, &RecorderOptions::default())
    }

    fn recorder(output: &Output, scene: &Scene) -> RerunRecorder {
        RerunRecorder::new(output.rec.clone(), scene, RecorderOptions::default())
            .watching(output.watch.clone(), Box::new(|_| {}))
    }
}

impl Dimension<3> for Domain3 {
    type Recorder = SpaceRecorder;

    fn scene(
        name: &str,
        overrides: &Overrides,
        experiment: &str,
    ) -> Result<Scene<Domain3, 3>, ReproduceError> {
        catalog::load_space(name)
            .map_err(catalog_error(experiment))?
            .into_space_scene(overrides)
            .map_err(scene_error(experiment))
    }

    fn layout(scene: &Scene<Domain3, 3>) -> Layout {
        space_blueprint(
            scene,
            &Slab::for_scene(scene),
            false,
            &RecorderOptions::default(),
        )
    }

    fn recorder(output: &Output, scene: &Scene<Domain3, 3>) -> SpaceRecorder {
        SpaceRecorder::new(output.rec.clone(), scene, RecorderOptions::default())
            .watching(output.watch.clone(), Box::new(|_| {}))
    }
}
