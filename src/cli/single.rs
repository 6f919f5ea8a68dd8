//! A single run of a scene: read, then run in the plane or in space as its file says.

use super::request::RunRequest;
use super::run::{plane_run, scene_context};
use super::space::space_run;
use anyhow::{Context, Result};
use confine::scene::{catalog, AnySceneFile};

/// A single run of the scene the request names, recorded to its sinks; whether it was
/// interrupted.
pub fn single_run(request: &RunRequest) -> Result<bool> {
    let context = scene_context(&request.scene);
    match catalog::load_any(&request.scene).with_context(|| context.clone())? {
        AnySceneFile::Plane(file) => plane_run(request, file, &context),
        AnySceneFile::Space(file) => space_run(request, file, &context),
    }
}
