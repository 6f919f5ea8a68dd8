//! The loop over a reproduction's plans, for scenes of either dimension: each run simulated with
//! its collector, its own recording and its energy comparisons' recorders, and the files put in
//! place.

use super::collect::{Collected, Fanout, Finished};
use super::dimension::Dimension;
use super::error::ReproduceError;
use super::figures::{difference_figure, energy_figure};
use super::plan::{ComparisonPlan, Plan};
use super::report::Report;
use crate::output::file::{Placed, ProgressEntities};
use crate::output::palette::COMPARE_COLOURS;
use crate::output::{self as recording, CompareRecorder, Output, SinkSpec};
use crate::physics::observer::Observer;
use crate::physics::simulation;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Writes a recording's footer and puts it in place; a recording that could not be completed is
/// an error of the reproduction.
fn finish(output: &Output) -> Result<(), ReproduceError> {
    for placed in output.finish_files() {
        match placed {
            Ok(Placed::Complete(_)) => {}
            Ok(Placed::Failed { failure, at }) => {
                return Err(ReproduceError::Flush {
                    path: at.display().to_string(),
                    reason: failure.reason,
                })
            }
            Err(e) => return Err(e.into()),
        }
    }
    Ok(())
}

pub(super) fn write_file(path: &Path, text: &str) -> Result<(), ReproduceError> {
    std::fs::write(path, text).map_err(|source| ReproduceError::Write {
        path: path.display().to_string(),
        source,
    })
}

/// Runs `plans` of one dimension in order, each recorded by the observers its plan asks for,
/// with the energy comparisons `comparisons` written to their own recordings; every recording
/// goes into `out`. Returns the runs that finished; the report notes an interruption.
pub(super) fn run_plans<W: Dimension<D>, const D: usize>(
    out: &Path,
    comparisons: &[ComparisonPlan],
    plans: Vec<Plan>,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(&str),
    report: &mut Report,
) -> Result<Vec<Finished<W, D>>, ReproduceError> {
    let mut streams = Vec::with_capacity(comparisons.len());
    for c in comparisons {
        let path = out.join(format!("{}.rrd", c.key));
        let output = recording::open(
            c.key,
            &[SinkSpec::Save {
                path: path.clone(),
                // Rerunning the reproduction replaces its own earlier results.
                replace: true,
            }],
            &recording::compare_blueprint(&c.title, c.timeline),
            ProgressEntities::default(),
        )
        .map_err(|source| ReproduceError::Recording {
            path: path.display().to_string(),
            source,
        })?;
        streams.push(output);
        report.recordings.push(path);
    }
    let mut finished: Vec<Finished<W, D>> = Vec::with_capacity(plans.len());
    let mut members_so_far = vec![0usize; comparisons.len()];
    for plan in plans {
        let scene = W::scene(plan.scene, &plan.overrides, &plan.key)?;
        let mut collected = Collected::new(&scene, plan.snapshots.clone());
        let mut compare: Vec<CompareRecorder> = plan
            .compare
            .iter()
            .map(|m| {
                let k = members_so_far[m.comparison];
                members_so_far[m.comparison] += 1;
                CompareRecorder::new(
                    streams[m.comparison].rec.clone(),
                    &m.label,
                    comparisons[m.comparison].timeline,
                    m.time_scale,
                    COMPARE_COLOURS[k % COMPARE_COLOURS.len()],
                )
            })
            .collect();
        let mut own = if plan.record {
            let path = out.join(format!("{}.rrd", plan.key));
            let output = recording::open(
                &plan.key,
                &[SinkSpec::Save {
                    path: path.clone(),
                    // Rerunning the reproduction replaces its own earlier results.
                    replace: true,
                }],
                &W::layout(&scene),
                recording::run_progress(),
            )
            .map_err(|source| ReproduceError::Recording {
                path: path.display().to_string(),
                source,
            })?;
            report.recordings.push(path);
            let recorder = W::recorder(&output, &scene);
            Some((recorder, output))
        } else {
            None
        };
        let started = Instant::now();
        let summary = {
            let mut observers: Vec<&mut dyn Observer<D>> = vec![&mut collected];
            if let Some((recorder, _)) = own.as_mut() {
                observers.push(recorder);
            }
            for c in compare.iter_mut() {
                observers.push(c);
            }
            simulation::run_until(&scene.setup, Fanout(observers), stop).map_err(|source| {
                ReproduceError::Simulation {
                    experiment: plan.key.clone(),
                    source,
                }
            })?
        };
        if let Some((recorder, output)) = own {
            drop(recorder);
            finish(&output)?;
        }
        progress(&format!(
            "{}: n = {}, {} steps of dt = {} to t = {} in {:.1} s",
            plan.key,
            scene.setup.run.n,
            summary.steps,
            scene.setup.run.dt,
            summary.time,
            started.elapsed().as_secs_f64()
        ));
        if summary.interrupted {
            report.interrupted = Some(plan.key.clone());
            break;
        }
        finished.push(Finished {
            plan,
            scene,
            data: collected,
            summary,
        });
    }
    for output in &streams {
        finish(output)?;
    }
    drop(streams);
    Ok(finished)
}

/// What an obstacle costs: the energies of the conduits with one less that of the plain one,
/// drawn into `file`.
pub(super) struct Difference {
    pub(super) plain: &'static str,
    pub(super) others: [&'static str; 2],
    pub(super) title: &'static str,
    pub(super) file: &'static str,
}

/// The figures every reproduction writes into `out`: `snapshots` of each recorded run, one
/// energy plot per comparison, and the `difference` of the conduits' energies.
pub(super) fn write_figures<W, const D: usize>(
    out: &Path,
    finished: &[Finished<W, D>],
    comparisons: &[ComparisonPlan],
    snapshots: impl Fn(&Finished<W, D>) -> String,
    difference: &Difference,
    report: &mut Report,
) -> Result<(), ReproduceError> {
    for f in finished.iter().filter(|f| f.plan.record) {
        let path = out.join(format!("{}.svg", f.plan.key));
        write_file(&path, &snapshots(f))?;
        report.figures.push(path);
    }
    for (k, c) in comparisons.iter().enumerate() {
        let path = out.join(format!("{}.svg", c.key));
        write_file(&path, &energy_figure(finished, k, c))?;
        report.figures.push(path);
    }
    if let Some(figure) = difference_figure(
        finished,
        difference.plain,
        &difference.others,
        difference.title,
    ) {
        let path = out.join(difference.file);
        write_file(&path, &figure)?;
        report.figures.push(path);
    }
    Ok(())
}
