//! A single run: the scene read and checked, its sinks opened, the run recorded, the files
//! finished, and the summary.

use super::files::{failure_message, finish_files, written_note, FileProblem};
use super::outputs::{self, keep_serving};
use super::request::RunRequest;
use super::signals::STOP;
use super::terminal::{say, tell, Progress, Realisations};
use anyhow::{bail, Context, Result};
use confine::output::file::{TableFile, TableRecorder};
use confine::output::Output;
use confine::output::{
    self, blueprint, estimated_bytes, rises_in_words, run_progress, EnsembleLog, RerunRecorder,
};
use confine::physics::geometry::{BoundaryQuery, Walls};
use confine::physics::integrator::{Located, Method};
use confine::physics::num::{counted, Approx, Energy9, Num};
use confine::physics::observer::{Observer, Summary};
use confine::physics::simulation::{self, EnsembleStatistics, Profiled, SimError};
use confine::physics::RunParams;
use confine::scene::{clipped, Overrides, Scene, SceneError, SceneFile};
use std::io::IsTerminal;
use std::time::Instant;

/// "scene \"horseshoe\"", the context of every error about the scene.
pub fn scene_context(arg: &str) -> String {
    format!("scene {:?}", clipped(arg, 200))
}

/// A scene in the plane validated, its initial data placed and its first step checked, before
/// any sink is touched: a scene that cannot run leaves nothing behind.
pub fn ready_scene(file: SceneFile, overrides: &Overrides, context: &str) -> Result<Scene> {
    ready(file.into_scene(overrides), context)
}

/// The `validated` scene of either dimension with its initial data placed and its first step
/// checked.
pub fn ready<W: Walls<D>, const D: usize>(
    validated: Result<Scene<W, D>, SceneError>,
    context: &str,
) -> Result<Scene<W, D>> {
    let scene = validated.with_context(|| context.to_string())?;
    let initial = scene
        .setup
        .initial_positions()
        .with_context(|| context.to_string())?;
    // A poorly resolved start is only a warning, which the run itself reports.
    simulation::check_start(&scene.setup, &initial).with_context(|| context.to_string())?;
    Ok(scene)
}

/// A single run of the scene in the plane `file`, recorded to the sinks the request names.
pub fn plane_run(request: &RunRequest, file: SceneFile, context: &str) -> Result<bool> {
    let scene = ready_scene(file, &request.overrides, context)?;
    let run = scene.setup.run;
    check_track(request, run.n)?;
    check_ensemble(request, &scene)?;
    let options = request.recorder.clone();
    let sinks = outputs::sinks(&request.outputs, &scene.name)?;
    if !run.method.chooses_its_steps() {
        let shown = options.shown_count(run.n);
        outputs::note_viewer_memory(run.steps(), run.log_every, shown);
        let estimate = estimated_bytes(run.steps(), run.log_every, shown, &options);
        outputs::check_recording_size(&request.outputs, &sinks, estimate)?;
    }
    check_table_fits(request, &run)?;
    let output = output::open(
        &scene.name,
        &sinks,
        &blueprint(
            &scene,
            request.follow || request.outputs.live(),
            &request.recorder,
        ),
        run_progress(),
    )
    .context("opening the recording")?;
    outputs::announce_serving(&output);
    let visible = !request.quiet && std::io::stderr().is_terminal();
    let mut progress = Progress::new(visible);
    let mut table = open_table(request, &scene, &output)?;
    let mut recorder = RerunRecorder::new(output.rec.clone(), &scene, options)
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

/// Refuses an `--ensemble` of a scene without noise, whose realisations would all be one run.
pub fn check_ensemble<W, const D: usize>(request: &RunRequest, scene: &Scene<W, D>) -> Result<()> {
    if let (Some(k), false) = (request.ensemble, scene.setup.noise.is_on()) {
        bail!("--ensemble {k}: {} has no noise, so every realisation would be the same run; give it a temperature (--temperature T or [noise])", scene.name);
    }
    Ok(())
}

/// Runs `scene` once into `recorder` and `others`, or, with `--ensemble K`, its K realisations:
/// the first recorded, then the others in parallel, and their statistics logged after the
/// first. Returns the first run's outcome and the statistics, if every realisation ended.
pub fn run_recorded<W: Profiled<D>, R: Observer<D> + EnsembleLog<D>, const D: usize>(
    request: &RunRequest,
    scene: &Scene<W, D>,
    recorder: &mut R,
    others: impl Observer<D>,
    visible: bool,
) -> (Result<Summary, SimError>, Option<EnsembleStatistics<D>>) {
    let observers = (&mut *recorder, others);
    let Some(k) = request.ensemble else {
        return (simulation::run_until(&scene.setup, observers, &STOP), None);
    };
    if !request.quiet {
        tell(&format!("{}: realisation 0 is recorded, then the other {} run in parallel for the ensemble's statistics", scene.name, k - 1));
    }
    let counter = Realisations::new(visible, k as u64);
    let ended = |count: usize| counter.ended(count);
    let outcome = simulation::run_ensemble(&scene.setup, k, observers, &STOP, &ended);
    counter.clear();
    match outcome {
        Ok((summary, Some(statistics))) => {
            let logged = recorder
                .log_ensemble(&statistics)
                .map_err(|source| SimError::Observer {
                    step: summary.steps,
                    source,
                });
            (logged.map(|()| summary), Some(statistics))
        }
        Ok((summary, None)) => (Ok(summary), None),
        Err(error) => (Err(error), None),
    }
}

/// Refuses a `--track` of a particle the scene does not have.
pub fn check_track(request: &RunRequest, n: usize) -> Result<()> {
    if let Some(&id) = request.recorder.track.iter().find(|&&id| id >= n) {
        bail!("--track {id}: the scene has particles 0 to {} only", n - 1);
    }
    Ok(())
}

/// Refuses a `--table` that cannot be written or would not fit, before any sink is touched.
pub fn check_table_fits(request: &RunRequest, run: &RunParams) -> Result<()> {
    if let Some((path, replace)) = &request.outputs.table {
        let frames =
            (!run.method.chooses_its_steps()).then(|| (run.steps() / run.log_every + 2) as f64);
        outputs::check_table(&request.outputs, path, *replace, frames, run.n)?;
    }
    Ok(())
}

/// The table `--table` asks for, opened once the recording is; if it cannot be, the recording's
/// files are discarded, so that a failed start leaves nothing behind.
pub fn open_table<W: BoundaryQuery<D> + Clone + Sync, const D: usize>(
    request: &RunRequest,
    scene: &Scene<W, D>,
    output: &Output,
) -> Result<Option<TableFile<W, D>>> {
    match &request.outputs.table {
        Some((path, replace)) => match TableFile::create(path, *replace, scene) {
            Ok(table) => Ok(Some(table)),
            Err(error) => {
                output.discard_files();
                Err(error).context("opening the table")
            }
        },
        None => Ok(None),
    }
}

/// What [`conclude`] reports a run by.
pub struct Concluded<'a> {
    /// The scene's name.
    pub name: &'a str,
    /// Its run parameters.
    pub run: RunParams,
    /// Seconds of wall time the run took.
    pub wall: f64,
    /// `--ensemble K`, if given.
    pub ensemble_asked: Option<usize>,
}

/// The end of a recorded run, in the plane or in space: the files finished (or the problems with
/// them), the run's failure or its summary line, and the served stream kept up until Ctrl-C.
/// Returns whether the run was interrupted.
pub fn conclude<W, const D: usize>(
    about: &Concluded<'_>,
    output: &Output,
    table: Option<&mut TableFile<W, D>>,
    result: Result<Summary, SimError>,
    ensemble: Option<EnsembleStatistics<D>>,
) -> Result<bool> {
    let Concluded {
        name,
        run,
        wall,
        ensemble_asked,
    } = *about;
    let (mut written, mut problems) = finish_files(output);
    if let Some(table) = table {
        match table.finish() {
            Ok(path) => written.push(path),
            Err(error) => problems.push(FileProblem::of_table(&error, table)),
        }
    }
    let summary = match result {
        Ok(summary) => {
            if let Some(message) = failure_message(None, &problems) {
                bail!(message);
            }
            summary
        }
        Err(error) => {
            let failed = format!("simulating {}: {:#}", name, anyhow::Error::new(error));
            bail!(failure_message(Some(failed), &problems).unwrap_or_default());
        }
    };
    if summary.interrupted {
        say(&format!(
            "{}: interrupted at step {} (t = {}) of t_end = {}; the recording is complete up to there.",
            name,
            summary.steps,
            Num(summary.time),
            Num(run.t_end)
        ))?;
    }
    say(&format!(
        "{}: {} of dt = {} to t = {}{} in {:.1} s wall{} ({:.1} steps/s); energy E = {} (from {} at t = 0), {}; {} of {} particles on the boundary at the end.{}{}",
        name,
        counted(summary.steps, &format!("{} step", run.method.name())),
        if run.method.chooses_its_steps() {
            format!("(first {})", Num(run.dt))
        } else {
            Num(run.dt).to_string()
        },
        Num(summary.time),
        located_in_words(run.method, summary.located),
        wall,
        match &ensemble {
            Some(statistics) => format!(" for {} realisations", statistics.realisations),
            None => String::new(),
        },
        (summary.steps * ensemble.as_ref().map_or(1, |s| s.realisations) as u64) as f64
            / wall.max(1e-9),
        Energy9(summary.final_energy),
        Energy9(summary.initial_energy),
        rises_in_words(&summary),
        summary.on_boundary,
        summary.n,
        tree_in_words(&summary),
        written_note(&written)
    ))?;
    // An ensemble stopped after its first realisation is as interrupted as one stopped during it.
    let interrupted = summary.interrupted || (ensemble_asked.is_some() && ensemble.is_none());
    match (&ensemble, ensemble_asked) {
        (Some(statistics), _) => {
            if let Some(warning) = statistics.warning() {
                tell(&format!("warning: {warning}"));
            }
            say(&ensemble_in_words(statistics))?
        }
        (None, Some(k)) => say(&format!("interrupted before all {k} realisations reached t_end = {}: the ensemble's statistics are not recorded (those of a part would pass for all of them)", Num(run.t_end)))?,
        (None, None) => {}
    }
    keep_serving(output, interrupted);
    Ok(interrupted)
}

/// " The tree code built its tree at 2 evaluations and refitted it at 78." where the paper's
/// tree code evaluated the forces (nothing otherwise).
fn tree_in_words(summary: &Summary) -> String {
    if summary.tree_builds == 0 {
        return String::new();
    }
    format!(
        " The tree code built its tree at {} and refitted it at {}.",
        counted(summary.tree_builds, "evaluation"),
        summary.tree_refits
    )
}

/// The ensemble's last logged step in one line.
fn ensemble_in_words<const D: usize>(statistics: &EnsembleStatistics<D>) -> String {
    match statistics.frames.last() {
        Some(last) => format!(
            "ensemble of {} realisations at t = {}: fraction on ∂Ω {:.4} ± {:.4}, within {} of it {:.4} ± {:.4}, mean E {} ± {:.3e} (95 %); the density, wall fractions and mean E over time are in the recording under ensemble/.",
            last.realisations,
            Num(last.time),
            last.wall_fraction.mean,
            last.wall_fraction.half_width,
            Approx(statistics.layer),
            last.layer_fraction.mean,
            last.layer_fraction.half_width,
            Energy9(last.energy.mean),
            last.energy.half_width
        ),
        None => "the ensemble logged no step.".to_string(),
    }
}

/// ", locating 12 attach events and 3 detach events (10 steps cut at one)" for the event-driven
/// method; nothing for the others,
/// which locate no events.
fn located_in_words(method: Method, located: Located) -> String {
    if matches!(method, Method::EventDriven { .. }) {
        format!(
            ", locating {} and {} ({} cut at one)",
            counted(located.attached, "attach event"),
            counted(located.detached, "detach event"),
            counted(located.cut_steps, "step")
        )
    } else {
        String::new()
    }
}
