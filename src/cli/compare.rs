//! `--compare`: the scene once per value, every energy curve in one recording.

use super::files::{failure_message, finish_files, written_note};
use super::outputs::{self, keep_serving};
use super::request::{CompareRequest, RunRequest};
use super::run::{ready_scene, scene_context};
use super::signals::STOP;
use super::space::ready_space_scene;
use super::terminal::{say, Progress};
use anyhow::{bail, Context, Result};
use confine::output::file::ProgressEntities;
use confine::output::palette::COMPARE_COLOURS;
use confine::output::{self, compare_blueprint, rises_in_words, CompareRecorder};
use confine::physics::geometry::Walls;
use confine::physics::num::{counted, Energy9, Num};
use confine::physics::simulation;
use confine::scene::{self, catalog, AnySceneFile, Overrides, Scene};
use std::io::IsTerminal;
use std::time::Instant;

/// `--compare`: the scene once per value, every energy curve in one recording, in the plane or
/// in space.
pub fn compare_runs(request: &RunRequest, compare: &CompareRequest) -> Result<bool> {
    let context = scene_context(&request.scene);
    match catalog::load_any(&request.scene).with_context(|| context.clone())? {
        AnySceneFile::Plane(file) => {
            compare_scenes(request, compare, &context, |overrides, about| {
                ready_scene(file.clone(), overrides, about)
            })
        }
        AnySceneFile::Space(file) => {
            compare_scenes(request, compare, &context, |overrides, about| {
                ready_space_scene(file.clone(), overrides, about)
            })
        }
    }
}

/// The comparison of the scene `ready` validates for given overrides (`about` names it in
/// errors).
fn compare_scenes<W: Walls<D>, const D: usize>(
    request: &RunRequest,
    compare: &CompareRequest,
    context: &str,
    ready: impl Fn(&Overrides, &str) -> Result<Scene<W, D>>,
) -> Result<bool> {
    let overrides = request.overrides;
    let scene = ready(&overrides, context)?;
    let comparison = scene::compare::parse(
        &compare.spec,
        &overrides,
        scene.setup.run.n,
        scene.setup.run.t_end,
        compare.penalty_k,
        compare.tolerance,
    )?;
    let title = format!("Energy E(X) by {}", comparison.parameter);
    // Every variant is checked before the recording is opened, as a single run is.
    let variant_scenes = comparison
        .variants
        .iter()
        .map(|variant| {
            ready(
                &variant.overrides,
                &format!("{context} with {}", variant.label),
            )
        })
        .collect::<Result<Vec<_>>>()?;
    let default_name = format!("{}-compare", scene.name);
    let sinks = outputs::sinks(&request.outputs, &default_name)?;
    let output = output::open(
        &default_name,
        &sinks,
        &compare_blueprint(&title, comparison.timeline),
        ProgressEntities::default(),
    )
    .context("opening the recording")?;
    outputs::announce_serving(&output);
    let mut interrupted = false;
    let mut failure = None;
    // A closed standard output must not keep the recording from being finished: the first
    // error is kept and reported after it.
    let mut unprinted = None;
    let mut emit = |line: String| {
        if unprinted.is_none() {
            unprinted = say(&line).err();
        }
    };
    for (k, (variant, variant_scene)) in comparison.variants.iter().zip(&variant_scenes).enumerate()
    {
        let progress_visible = !request.quiet && std::io::stderr().is_terminal();
        let mut progress = Progress::new(progress_visible);
        let mut recorder = CompareRecorder::new(
            output.rec.clone(),
            &variant.label,
            comparison.timeline,
            variant.time_scale,
            COMPARE_COLOURS[k % COMPARE_COLOURS.len()],
        )
        .watching(output.watch.clone(), progress.warnings());
        let started = Instant::now();
        match simulation::run_until(&variant_scene.setup, (&mut recorder, &mut progress), &STOP) {
            Ok(summary) => {
                emit(format!(
                    "{} {}: {} to t = {} in {:.1} s wall; energy E = {} (from {} at t = 0), {}.",
                    scene.name,
                    variant.label,
                    counted(summary.steps, "step"),
                    Num(summary.time),
                    started.elapsed().as_secs_f64(),
                    Energy9(summary.final_energy),
                    Energy9(summary.initial_energy),
                    rises_in_words(&summary)
                ));
                if summary.interrupted {
                    emit(format!(
                        "interrupted at t = {}; the remaining runs were skipped",
                        Num(summary.time)
                    ));
                    interrupted = true;
                    break;
                }
            }
            Err(error) => {
                failure = Some(format!(
                    "simulating {} with {}: {:#}",
                    scene.name,
                    variant.label,
                    anyhow::Error::new(error)
                ));
                break;
            }
        }
    }
    let (written, problems) = finish_files(&output);
    if let Some(message) = failure_message(failure, &problems) {
        bail!(message);
    }
    if let Some(error) = unprinted {
        return Err(error);
    }
    let note = written_note(&written);
    if !note.is_empty() {
        say(note.trim_start())?;
    }
    keep_serving(&output, interrupted);
    Ok(interrupted)
}
