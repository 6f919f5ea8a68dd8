//! `confine reproduce`: every experiment of the paper's Section 4 in one command. Each run is a
//! scene of the catalog simulated by [`simulation::run_until`]; it is recorded by the same
//! observers as a single run ([`RerunRecorder`], [`CompareRecorder`]), and a collector keeps
//! what the figures and the table of observations need. Writes one `.rrd` per experiment, SVG
//! figures (snapshots at the paper's times, the energy plots and the convergence study's
//! `convergence.svg`), `table.md` and `observations.csv`.

use super::collect::{Collected, Fanout, Finished};
use super::convergence::{convergence_figure, convergence_observations, convergence_studies};
use super::dimension::Dimension;
use super::error::ReproduceError;
use super::figures::{difference_figure, energy_figure, snapshot_figure};
use super::observations::observations;
use super::plan::{plans, ComparisonPlan, Options, Plan};
use super::report::Report;
use super::space::run_space;
use crate::output::file::{Placed, ProgressEntities};
use crate::output::palette::{COMPARE_COLOURS, SERIES_COLOURS};
use crate::output::svg::{self, Series};
use crate::output::{self as recording, CompareRecorder, Output, SinkSpec};
use crate::physics::geometry::Domain;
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

/// Runs every experiment, writing recordings and figures into `options.out` (created if
/// missing; files there are replaced). `progress` gets one line per finished run.
pub fn run(
    options: &Options,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(&str),
) -> Result<Report, ReproduceError> {
    let out = &options.out;
    std::fs::create_dir_all(out).map_err(|source| ReproduceError::CreateDir {
        path: out.display().to_string(),
        source,
    })?;
    if options.space {
        return run_space(options, stop, progress);
    }
    let (comparisons, plans) = plans(options.quick);
    let mut report = Report::default();
    let finished = run_plans::<Domain, 2>(out, &comparisons, plans, stop, progress, &mut report)?;
    if report.interrupted.is_some() {
        return Ok(report);
    }
    for f in &finished {
        if f.plan.record {
            let path = out.join(format!("{}.svg", f.plan.key));
            write_file(&path, &snapshot_figure(f))?;
            report.figures.push(path);
        }
    }
    for (k, c) in comparisons.iter().enumerate() {
        let path = out.join(format!("{}.svg", c.key));
        write_file(&path, &energy_figure(&finished, k, c))?;
        report.figures.push(path);
    }
    // The drive's term dominates the channels' energies (they fall almost linearly and lie on
    // top of each other): the difference to the plain channel shows what an obstacle costs.
    if let Some(figure) = difference_figure(
        &finished,
        "channel",
        &["channel-bump", "channel-horseshoe"],
        "Channels with an obstacle: E minus E of the plain channel",
    ) {
        let path = out.join("energy-channels-difference.svg");
        write_file(&path, &figure)?;
        report.figures.push(path);
    }
    if let Some(case2) = finished.iter().find(|f| f.plan.key == "circle-case2") {
        let path = out.join("energy-case2.svg");
        let series = vec![Series {
            label: "case 2".into(),
            colour: SERIES_COLOURS[0],
            points: case2.data.energy.clone(),
        }];
        write_file(
            &path,
            &svg::line_plot(
                &format!("Circle case 2 (n = {}, Δt = 0.5)", case2.scene.setup.run.n),
                "t",
                "E(X(t))",
                &series,
            ),
        )?;
        report.figures.push(path);
    }
    // The convergence study runs its own scenes; none of the runs above is one of them.
    let Some(studies) = convergence_studies(stop, progress)? else {
        report.interrupted = Some("the convergence study".to_string());
        return Ok(report);
    };
    let path = out.join("convergence.svg");
    write_file(&path, &convergence_figure(&studies))?;
    report.figures.push(path);
    observations(&finished, options.quick, &mut report);
    convergence_observations(&studies, &mut report);
    write_file(&out.join("table.md"), &report.markdown())?;
    write_file(&out.join("observations.csv"), &report.csv())?;
    Ok(report)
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
            let recorder = W::recorder(output.rec.clone(), &scene, output.watch.clone());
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
