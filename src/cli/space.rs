//! A single run of a scene in space: the scene read and checked, its sinks opened, the run
//! recorded in 3D with its slab, and the files finished as for the plane.

use super::outputs;
use super::request::RunRequest;
use super::run::{
    check_ensemble, check_table_fits, check_track, conclude, open_table, ready, run_recorded,
    Concluded,
};
use super::terminal::Progress;
use anyhow::{Context, Result};
use confine::output::file::TableRecorder;
use confine::output::{self, estimated_bytes, run_progress, space_blueprint, Slab, SpaceRecorder};
use confine::scene::{Overrides, SceneFile, SpaceScene};
use std::io::IsTerminal;
use std::time::Instant;

/// A scene in space validated, its initial data placed and its first step checked, before any
/// sink is touched, as [`super::run::ready_scene`] does in the plane.
pub fn ready_space_scene(
    file: SceneFile<3>,
    overrides: &Overrides,
    context: &str,
) -> Result<SpaceScene> {
    ready(file.into_space_scene(overrides), context)
}

/// A single run of the scene in space `file`, recorded to the sinks the request names.
pub fn space_run(request: &RunRequest, file: SceneFile<3>, context: &str) -> Result<bool> {
    let scene = ready_space_scene(file, &request.overrides, context)?;
    check_ensemble(request, &scene)?;
    let run = scene.setup.run;
    check_track(request, run.n)?;
    let sinks = outputs::sinks(&request.outputs, &scene.name)?;
    if !run.method.chooses_its_steps() {
        // Three coordinates instead of two, and the slab's particles once more: about twice
        // the plane's bytes per particle and frame.
        let shown = request.recorder.shown_count(run.n);
        outputs::note_viewer_memory(run.steps(), run.log_every, shown);
        let estimate = estimated_bytes(run.steps(), run.log_every, 2 * shown, &request.recorder);
        outputs::check_recording_size(&request.outputs, &sinks, estimate)?;
    }
    check_table_fits(request, &run)?;
    let follow = request.follow || request.outputs.live();
    let slab = Slab::for_scene(&scene);
    let output = output::open(
        &scene.name,
        &sinks,
        &space_blueprint(&scene, &slab, follow, &request.recorder),
        run_progress(),
    )
    .context("opening the recording")?;
    outputs::announce_serving(&output);
    let visible = !request.quiet && std::io::stderr().is_terminal();
    let mut progress = Progress::new(visible);
    let mut table = open_table(request, &scene, &output)?;
    let mut recorder = SpaceRecorder::new(output.rec.clone(), &scene, request.recorder.clone())
        .watching(output.watch.clone(), progress.warnings());
    let started = Instant::now();
    let others = (&mut progress, table.as_mut().map(TableRecorder));
    let (result, ensemble) = run_recorded(request, &scene, &mut recorder, others, visible);
    let wall = started.elapsed().as_secs_f64();
    drop(recorder);
    conclude(
        &Concluded {
            name: &scene.name,
            run,
            wall,
            ensemble_asked: request.ensemble,
        },
        &output,
        table.as_mut(),
        result,
        ensemble,
    )
}
