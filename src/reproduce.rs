//! `confine reproduce`: every experiment of the paper's Section 4 in one command. Each run is a
//! scene of the catalog simulated by [`simulation::run_until`]; it is recorded by the same
//! observers as a single run ([`RerunRecorder`], [`CompareRecorder`]), and a collector keeps
//! what the figures and the table of observations need. Writes one `.rrd` per experiment, SVG
//! figures (snapshots at the paper's times and the energy plots), `table.md` and
//! `observations.csv`.

use crate::catalog::{self, CatalogError};
use crate::contact::{EventKind, ON_WALL_TOLERANCE};
use crate::observer::{Frame, Observer, ObserverError, RunInfo, Summary};
use crate::recording::{
    self, CompareRecorder, Output, RecorderOptions, RecordingError, RerunRecorder, SinkSpec,
    COMPARE_COLOURS,
};
use crate::recording_file::{FileError, Placed, ProgressEntities};
use crate::scene::{Overrides, Scene, SceneError, RED};
use crate::simulation::{self, SimError};
use crate::svg::{self, Panel, Series, View, SERIES_COLOURS};
use crate::Vec2;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    #[error("cannot create the output folder {path}")]
    CreateDir {
        path: String,
        source: std::io::Error,
    },
    #[error("cannot write {path}")]
    Write {
        path: String,
        source: std::io::Error,
    },
    #[error("experiment {experiment}")]
    Catalog {
        experiment: String,
        source: CatalogError,
    },
    #[error("experiment {experiment}")]
    Scene {
        experiment: String,
        source: SceneError,
    },
    #[error("opening the recording {path}")]
    Recording {
        path: String,
        source: RecordingError,
    },
    #[error("cannot finish the recording {path}: {reason}")]
    Flush { path: String, reason: String },
    #[error(transparent)]
    File(#[from] FileError),
    #[error("simulating {experiment}")]
    Simulation {
        experiment: String,
        source: SimError,
    },
}

/// What to reproduce and where.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    pub out: PathBuf,
    /// The reduced version: the disk experiments with n = 300 and time scaled by n/3000 (the
    /// time of the same rescaled flow), the Δt comparison over t ≤ 60, smaller values of n.
    pub quick: bool,
}

/// The paper's n for the disk experiments, and the reduced one of `--quick`.
const PAPER_N: usize = 3000;
const QUICK_N: usize = 300;

/// Particles past this line have passed every obstacle of the channels (the horseshoe ends at
/// x₁ = 6.0, the bump at 5.4).
pub const FLUX_LINE: f64 = 6.5;

/// Drawn width of one snapshot panel of the unit disk, in pixels.
const DISK_PANEL_PX: f64 = 250.0;

/// A run's membership in one of the energy comparisons.
#[derive(Debug, Clone)]
struct Membership {
    comparison: usize,
    label: String,
    time_scale: f64,
}

#[derive(Debug, Clone)]
struct Plan {
    /// Name of the experiment (its recording is `<key>.rrd`, its figure `<key>.svg`).
    key: String,
    scene: &'static str,
    overrides: Overrides,
    /// Whether the run gets its own full recording and snapshot figure.
    record: bool,
    snapshots: Vec<f64>,
    compare: Vec<Membership>,
}

#[derive(Debug, Clone)]
struct ComparisonPlan {
    key: &'static str,
    title: String,
    timeline: &'static str,
    x_label: &'static str,
}

/// The n of the five-n comparison (the largest is the scene's own run, reused).
fn n_series(quick: bool) -> [usize; 5] {
    if quick {
        [75, 150, 300, 600, 1200]
    } else {
        [188, 375, 750, 1500, 3000]
    }
}

fn plans(quick: bool) -> (Vec<ComparisonPlan>, Vec<Plan>) {
    let n = if quick { QUICK_N } else { PAPER_N };
    // Interactions scale like 1/n, so time t at n particles is time t·3000/n of the paper's flow.
    let time = |t: f64| t * n as f64 / PAPER_N as f64;
    let comparisons = vec![
        ComparisonPlan {
            key: "energy-case1-case2",
            title: format!("Circle: case 1 and case 2 (n = {n}, Δt = 0.5)"),
            timeline: "sim_time",
            x_label: "t",
        },
        ComparisonPlan {
            key: "energy-dt",
            title: "Circle case 2: Δt = 0.5 and Δt = 3 (n = 3000)".to_string(),
            timeline: "sim_time",
            x_label: "t",
        },
        ComparisonPlan {
            key: "energy-n",
            title: "Circle case 1: five values of n, time rescaled by n".to_string(),
            timeline: "rescaled_time",
            x_label: "t / n",
        },
        ComparisonPlan {
            key: "energy-dumbbell-case2",
            title: format!("Dumbbell (Δt = 0.25) and circle case 2 (Δt = 0.5), n = {n}"),
            timeline: "sim_time",
            x_label: "t",
        },
        ComparisonPlan {
            key: "energy-channels",
            title: "The three channels (n = 900, Δt = 0.5)".to_string(),
            timeline: "sim_time",
            x_label: "t",
        },
    ];
    let member = |comparison: usize, label: &str, time_scale: f64| Membership {
        comparison,
        label: label.to_string(),
        time_scale,
    };
    let disk = |t_end: f64| Overrides {
        n: Some(n),
        t_end: Some(time(t_end)),
        ..Default::default()
    };
    let mut case2_compare = vec![member(0, "case 2", 1.0), member(3, "circle case 2", 1.0)];
    if !quick {
        // At the paper's n the case-2 run itself is the Δt = 0.5 curve.
        case2_compare.push(member(1, "dt=0.5", 1.0));
    }
    let mut plans = vec![
        Plan {
            key: "circle-case1".into(),
            scene: "circle-case1",
            overrides: disk(3000.0),
            record: true,
            snapshots: vec![0.0, time(3000.0)],
            compare: vec![
                member(0, "case 1", 1.0),
                member(2, &format!("n={n}"), 1.0 / n as f64),
            ],
        },
        Plan {
            key: "circle-case2".into(),
            scene: "circle-case2",
            overrides: disk(3000.0),
            record: true,
            snapshots: vec![0.0, time(200.0), time(500.0), time(3000.0)],
            compare: case2_compare,
        },
    ];
    // The Δt comparison at the paper's n; the quick version over the first 60 time units,
    // where Δt = 3 already raises the energy.
    let dt_t_end = if quick { 60.0 } else { 3000.0 };
    let dt_values: &[f64] = if quick { &[0.5, 3.0] } else { &[3.0] };
    for &dt in dt_values {
        plans.push(Plan {
            key: format!("circle-case2-dt{dt}"),
            scene: "circle-case2",
            overrides: Overrides {
                dt: Some(dt),
                t_end: Some(dt_t_end),
                ..Default::default()
            },
            record: false,
            snapshots: Vec::new(),
            compare: vec![member(1, &format!("dt={dt}"), 1.0)],
        });
    }
    for m in n_series(quick) {
        if m == n {
            continue;
        }
        plans.push(Plan {
            key: format!("circle-case1-n{m}"),
            scene: "circle-case1",
            overrides: Overrides {
                n: Some(m),
                t_end: Some(m as f64),
                ..Default::default()
            },
            record: false,
            snapshots: Vec::new(),
            compare: vec![member(2, &format!("n={m}"), 1.0 / m as f64)],
        });
    }
    plans.push(Plan {
        key: "dumbbell".into(),
        scene: "dumbbell",
        overrides: disk(2000.0),
        record: true,
        snapshots: vec![0.0, time(100.0), time(250.0), time(2000.0)],
        compare: vec![member(3, "dumbbell", 1.0)],
    });
    for channel in ["channel", "channel-bump", "channel-horseshoe"] {
        plans.push(Plan {
            key: channel.into(),
            scene: channel,
            overrides: Overrides::default(),
            record: true,
            snapshots: vec![0.0, 600.0, 1800.0, 2400.0],
            compare: vec![member(4, channel, 1.0)],
        });
    }
    (comparisons, plans)
}

/// Everything one run leaves for the figures and the table.
#[derive(Debug, Clone, Default)]
struct Collected {
    snapshot_times: Vec<f64>,
    snapshots: Vec<(f64, Vec<Vec2>)>,
    energy: Vec<(f64, f64)>,
    rises: usize,
    classes: Vec<u16>,
    last: Vec<Vec2>,
    /// Particles with x₁ ≥ [`FLUX_LINE`], per step.
    passed: Vec<(f64, usize)>,
    detach_angles: Vec<f64>,
}

impl Observer for Collected {
    fn start(&mut self, run: &RunInfo<'_>) -> Result<(), ObserverError> {
        self.classes = run.classes.to_vec();
        Ok(())
    }

    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        self.energy.push((frame.time, frame.energy));
        if frame.energy_rose {
            self.rises += 1;
        }
        let next = self.snapshots.len();
        if next < self.snapshot_times.len() && frame.time >= self.snapshot_times[next] - 1e-9 {
            self.snapshots
                .push((frame.time, frame.current.iter().collect()));
        }
        if frame.positions.is_some() {
            self.last = frame.current.iter().collect();
        }
        self.passed.push((
            frame.time,
            frame.current.x.iter().filter(|&&x| x >= FLUX_LINE).count(),
        ));
        for event in frame.contacts.events() {
            if let EventKind::Detach { angle_degrees } = event.kind {
                self.detach_angles.push(angle_degrees);
            }
        }
        Ok(())
    }
}

/// Sends every report to each of several observers.
struct Fanout<'a>(Vec<&'a mut dyn Observer>);

impl Observer for Fanout<'_> {
    fn start(&mut self, run: &RunInfo<'_>) -> Result<(), ObserverError> {
        self.0.iter_mut().try_for_each(|o| o.start(run))
    }

    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        self.0.iter_mut().try_for_each(|o| o.frame(frame))
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.0.iter_mut().try_for_each(|o| o.finish(summary))
    }
}

struct Finished {
    plan: Plan,
    scene: Scene,
    data: Collected,
    summary: Summary,
}

/// One line of the table of observations.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub experiment: String,
    /// What the paper observes.
    pub observation: String,
    /// What was measured, and the result.
    pub measure: String,
    pub value: String,
}

/// What a reproduction produced.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    pub rows: Vec<Row>,
    /// Named numbers behind the table (also written to `observations.csv`).
    pub values: Vec<(String, f64)>,
    pub recordings: Vec<PathBuf>,
    pub figures: Vec<PathBuf>,
    /// The experiment a signal interrupted; the files of the earlier ones are complete.
    pub interrupted: Option<String>,
}

impl Report {
    /// The table of observations as Markdown.
    pub fn markdown(&self) -> String {
        let mut text = String::from(
            "| experiment | the paper observes | measured | value |\n|---|---|---|---|\n",
        );
        for row in &self.rows {
            let _ = writeln!(
                text,
                "| {} | {} | {} | {} |",
                row.experiment, row.observation, row.measure, row.value
            );
        }
        text
    }

    fn csv(&self) -> String {
        let mut text = String::from("name,value\n");
        for (name, value) in &self.values {
            let _ = writeln!(text, "{name},{value}");
        }
        text
    }

    fn push(&mut self, experiment: &str, observation: &str, measure: &str, value: String) {
        self.rows.push(Row {
            experiment: experiment.to_string(),
            observation: observation.to_string(),
            measure: measure.to_string(),
            value,
        });
    }

    fn value(&mut self, name: impl Into<String>, value: f64) -> f64 {
        self.values.push((name.into(), value));
        value
    }
}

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

fn write_file(path: &Path, text: &str) -> Result<(), ReproduceError> {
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
    let (comparisons, plans) = plans(options.quick);
    let mut report = Report::default();
    let mut streams = Vec::with_capacity(comparisons.len());
    for c in &comparisons {
        let path = out.join(format!("{}.rrd", c.key));
        let output = recording::open(
            c.key,
            &[SinkSpec::Save {
                path: path.clone(),
                // Rerunning the reproduction replaces its own earlier results.
                replace: true,
            }],
            recording::compare_blueprint(&c.title, c.timeline),
            ProgressEntities::default(),
        )
        .map_err(|source| ReproduceError::Recording {
            path: path.display().to_string(),
            source,
        })?;
        streams.push(output);
        report.recordings.push(path);
    }
    let mut finished: Vec<Finished> = Vec::with_capacity(plans.len());
    let mut members_so_far = vec![0usize; comparisons.len()];
    for plan in plans {
        let scene = catalog::load(plan.scene)
            .map_err(|source| ReproduceError::Catalog {
                experiment: plan.key.clone(),
                source,
            })?
            .into_scene(&plan.overrides)
            .map_err(|source| ReproduceError::Scene {
                experiment: plan.key.clone(),
                source,
            })?;
        let mut collected = Collected {
            snapshot_times: plan.snapshots.clone(),
            ..Default::default()
        };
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
                recording::blueprint(&scene, false),
                recording::run_progress(),
            )
            .map_err(|source| ReproduceError::Recording {
                path: path.display().to_string(),
                source,
            })?;
            report.recordings.push(path);
            let recorder = RerunRecorder::new(output.rec.clone(), RecorderOptions::default())
                .watching(output.watch.clone(), Box::new(|_| {}));
            Some((recorder, output))
        } else {
            None
        };
        let started = Instant::now();
        let summary = {
            let mut observers: Vec<&mut dyn Observer> = vec![&mut collected];
            if let Some((recorder, _)) = own.as_mut() {
                observers.push(recorder);
            }
            for c in compare.iter_mut() {
                observers.push(c);
            }
            simulation::run_until(&scene, Fanout(observers), stop).map_err(|source| {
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
            scene.run.n,
            summary.steps,
            scene.run.dt,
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
    if let Some(plain) = finished.iter().find(|f| f.plan.key == "channel") {
        // The drive's term dominates the channels' energies (they fall almost linearly and lie
        // on top of each other): the difference to the plain channel shows what an obstacle
        // costs.
        let series: Vec<Series> = ["channel-bump", "channel-horseshoe"]
            .iter()
            .filter_map(|key| finished.iter().find(|f| f.plan.key == *key))
            .enumerate()
            .map(|(k, f)| Series {
                label: format!("{} − channel", f.plan.key),
                colour: SERIES_COLOURS[k + 1],
                points: f
                    .data
                    .energy
                    .iter()
                    .zip(&plain.data.energy)
                    .map(|(&(t, e), &(_, e_plain))| (t, e - e_plain))
                    .collect(),
            })
            .collect();
        let path = out.join("energy-channels-difference.svg");
        write_file(
            &path,
            &svg::line_plot(
                "Channels with an obstacle: E minus E of the plain channel",
                "t",
                "E − E(channel)",
                &series,
            ),
        )?;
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
                &format!("Circle case 2 (n = {}, Δt = 0.5)", case2.scene.run.n),
                "t",
                "E(X(t))",
                &series,
            ),
        )?;
        report.figures.push(path);
    }
    observations(&finished, options.quick, &mut report);
    write_file(&out.join("table.md"), &report.markdown())?;
    write_file(&out.join("observations.csv"), &report.csv())?;
    Ok(report)
}

fn snapshot_figure(f: &Finished) -> String {
    let domain = &f.scene.domain;
    let (mut lo, mut hi) = domain.finite_bounding_box();
    if !domain.is_bounded() {
        // Channels: the walls' drawn range widened to wherever the particles went.
        lo.x = f.scene.wall_x_range.0;
        hi.x = f.scene.wall_x_range.1;
        for p in f.data.snapshots.iter().flat_map(|s| s.1.iter()) {
            lo.x = lo.x.min(p.x);
            hi.x = hi.x.max(p.x);
        }
    }
    let pad = 0.04 * (hi.y - lo.y);
    let (lo, hi) = (lo - Vec2::repeat(pad), hi + Vec2::repeat(pad));
    let aspect = (hi.x - lo.x) / (hi.y - lo.y);
    let (width_px, columns) = if !domain.is_bounded() {
        (1000.0, 1)
    } else if aspect > 1.5 {
        (DISK_PANEL_PX * aspect * 0.8, 2)
    } else {
        (DISK_PANEL_PX, f.data.snapshots.len())
    };
    let titles: Vec<String> = f
        .data
        .snapshots
        .iter()
        .map(|(t, _)| format!("{}: t = {}", f.plan.key, round_time(*t)))
        .collect();
    let panels: Vec<Panel<'_>> = f
        .data
        .snapshots
        .iter()
        .zip(&titles)
        .map(|((_, points), title)| Panel {
            title,
            points,
            classes: &f.data.classes,
        })
        .collect();
    svg::snapshots(
        domain,
        View { lo, hi, width_px },
        &panels,
        f.scene.point_radius,
        columns,
    )
}

fn round_time(t: f64) -> String {
    let rounded = (t * 1000.0).round() / 1000.0;
    format!("{rounded}")
}

fn energy_figure(finished: &[Finished], index: usize, plan: &ComparisonPlan) -> String {
    let mut curves: Vec<(&Membership, &Collected)> = finished
        .iter()
        .flat_map(|f| {
            f.plan
                .compare
                .iter()
                .filter(|m| m.comparison == index)
                .map(move |m| (m, &f.data))
        })
        .collect();
    if plan.timeline == "rescaled_time" {
        // In the order of n (time scale 1/n), which is the order of the curves from the bottom.
        curves.sort_by(|a, b| b.0.time_scale.total_cmp(&a.0.time_scale));
    }
    let series: Vec<Series> = curves
        .iter()
        .enumerate()
        .map(|(k, (m, data))| Series {
            label: m.label.replace('=', " = "),
            colour: SERIES_COLOURS[k % SERIES_COLOURS.len()],
            points: data
                .energy
                .iter()
                .map(|&(t, e)| (t * m.time_scale, e))
                .collect(),
        })
        .collect();
    svg::line_plot(&plan.title, plan.x_label, "E(X(t))", &series)
}

// ---- Measures of the paper's qualitative observations. -------------------------------------

/// Fraction of particles whose nearest neighbour has the other colour: a measure of mixing
/// (it stays small when the two groups stay apart, and reaches about 1/2 for a random mix).
pub fn other_colour_neighbours(points: &[Vec2], classes: &[u16]) -> f64 {
    if points.len() < 2 {
        return 0.0;
    }
    let other = (0..points.len())
        .filter(|&i| {
            let nearest = (0..points.len())
                .filter(|&j| j != i)
                .min_by(|&a, &b| {
                    (points[a] - points[i])
                        .norm_squared()
                        .total_cmp(&(points[b] - points[i]).norm_squared())
                })
                .unwrap_or(i);
            (classes[nearest] == RED) != (classes[i] == RED)
        })
        .count();
    other as f64 / points.len() as f64
}

/// Particles per unit area in the annulus r_inner ≤ |x − center| ≤ r_outer.
pub fn annulus_density(points: &[Vec2], center: Vec2, r_inner: f64, r_outer: f64) -> f64 {
    let count = points
        .iter()
        .filter(|p| (0.0..=1.0).contains(&(((*p - center).norm() - r_inner) / (r_outer - r_inner))))
        .count();
    count as f64 / (std::f64::consts::PI * (r_outer * r_outer - r_inner * r_inner))
}

/// Particles on ∂Ω of the obstacle's upstream half: on the wall, within the x range of the
/// curved walls up to its middle, and off the straight channel walls x₂ = 0 and x₂ = 1.2.
fn on_upstream_face(scene: &Scene, points: &[Vec2]) -> Option<usize> {
    let (x_lo, x_hi) = scene.domain.curved_x_range()?;
    let middle = 0.5 * (x_lo + x_hi);
    let (lo, hi) = scene.domain.finite_bounding_box();
    Some(
        points
            .iter()
            .filter(|p| {
                p.x >= x_lo
                    && p.x <= middle
                    && p.y > lo.y + 1e-3
                    && p.y < hi.y - 1e-3
                    && scene.domain.signed_distance(**p) >= -ON_WALL_TOLERANCE
            })
            .count(),
    )
}

fn percent(v: f64) -> String {
    format!("{:.1} %", 100.0 * v)
}

fn energy_at(data: &Collected, t: f64) -> f64 {
    data.energy
        .iter()
        .find(|(time, _)| *time >= t - 1e-9)
        .or(data.energy.last())
        .map_or(f64::NAN, |e| e.1)
}

fn observations(finished: &[Finished], quick: bool, report: &mut Report) {
    let find = |key: &str| finished.iter().find(|f| f.plan.key == key);
    // No mixing: every experiment with a figure, at its start and its end.
    for f in finished.iter().filter(|f| f.plan.record) {
        let start = f
            .data
            .snapshots
            .first()
            .map(|s| s.1.as_slice())
            .unwrap_or(&[]);
        let before = report.value(
            format!("{}.other_colour_neighbours.start", f.plan.key),
            other_colour_neighbours(start, &f.data.classes),
        );
        let after = report.value(
            format!("{}.other_colour_neighbours.end", f.plan.key),
            other_colour_neighbours(&f.data.last, &f.data.classes),
        );
        // With the colours shuffled at random, a particle's nearest neighbour has the other
        // colour with probability 2p(1 − p) for a red fraction p.
        let red = f.data.classes.iter().filter(|&&c| c == RED).count() as f64
            / f.data.classes.len().max(1) as f64;
        let random = report.value(
            format!("{}.other_colour_neighbours.random", f.plan.key),
            2.0 * red * (1.0 - red),
        );
        report.push(
            &f.plan.key,
            if f.plan.key == "channel-horseshoe" {
                "a small mixing effect after the obstacle"
            } else {
                "no mixing of red and blue"
            },
            &format!(
                "particles whose nearest neighbour has the other colour, t = 0 → {} (a random mix: {})",
                round_time(f.summary.time),
                percent(random)
            ),
            format!("{} → {}", percent(before), percent(after)),
        );
    }
    for key in ["circle-case1", "circle-case2"] {
        let Some(f) = find(key) else { continue };
        let inner = annulus_density(&f.data.last, Vec2::zeros(), 0.0, 0.5);
        let outer = annulus_density(&f.data.last, Vec2::zeros(), 0.9, 1.0);
        let on_wall = f
            .data
            .last
            .iter()
            .filter(|p| f.scene.domain.signed_distance(**p) >= -ON_WALL_TOLERANCE)
            .count();
        report.value(format!("{key}.density.inner"), inner);
        report.value(format!("{key}.density.outer"), outer);
        let ratio = report.value(format!("{key}.density.ratio"), outer / inner);
        report.value(format!("{key}.on_boundary"), on_wall as f64);
        report.push(
            key,
            "density higher near the boundary",
            &format!(
                "particles per unit area at t = {}: 0.9 ≤ r ≤ 1 / r < 0.5 (on ∂Ω)",
                round_time(f.summary.time)
            ),
            format!(
                "{outer:.0} / {inner:.0} = {ratio:.2} ({on_wall} of {} on ∂Ω)",
                f.scene.run.n
            ),
        );
    }
    if let (Some(c1), Some(c2)) = (find("circle-case1"), find("circle-case2")) {
        let (e1, e2) = (
            report.value("circle-case1.final_energy", c1.summary.final_energy),
            report.value("circle-case2.final_energy", c2.summary.final_energy),
        );
        report.push(
            "circle case 1 vs case 2",
            "the positions at t = 3000 are comparable",
            &format!("E at t = {} (case 1, case 2)", round_time(c1.summary.time)),
            format!(
                "{e1:.5}, {e2:.5} (differ by {})",
                percent((e2 - e1).abs() / e1)
            ),
        );
    }
    let dt_runs: Vec<&Finished> = finished
        .iter()
        .filter(|f| f.plan.compare.iter().any(|m| m.comparison == 1))
        .collect();
    if !dt_runs.is_empty() {
        let mut parts = Vec::new();
        for f in &dt_runs {
            let rises = report.value(
                format!("dt{}.energy_rises", f.scene.run.dt),
                f.data.rises as f64,
            );
            report.value(
                format!("dt{}.steps", f.scene.run.dt),
                f.summary.steps as f64,
            );
            parts.push(format!(
                "Δt = {}: {} of {}",
                f.scene.run.dt, rises, f.summary.steps
            ));
        }
        report.push(
            "circle case 2, Δt = 0.5 vs 3",
            "Δt = 3 shows energy peaks throughout",
            &format!(
                "steps in which E rose, n = 3000, t ≤ {}",
                dt_runs[0].summary.time
            ),
            parts.join("; "),
        );
    }
    let n_values = n_series(quick);
    let n_runs: Vec<(usize, f64)> = n_values
        .iter()
        .filter_map(|&n| {
            finished
                .iter()
                .find(|f| f.scene.run.n == n && f.plan.compare.iter().any(|m| m.comparison == 2))
                .map(|f| (n, f.summary.final_energy))
        })
        .collect();
    if n_runs.len() == n_values.len() {
        for &(n, e) in &n_runs {
            report.value(format!("energy_n.{n}"), e);
        }
        let gaps: Vec<f64> = n_runs.windows(2).map(|w| w[1].1 - w[0].1).collect();
        for (k, gap) in gaps.iter().enumerate() {
            report.value(format!("energy_n.gap{k}"), *gap);
        }
        let ratios: Vec<f64> = gaps.windows(2).map(|w| w[1] / w[0]).collect();
        let mean_ratio = ratios.iter().sum::<f64>() / ratios.len() as f64;
        report.value("energy_n.mean_gap_ratio", mean_ratio);
        // Gaps that shrink by a factor ρ per doubling of n fall like n^{−log2(1/ρ)}.
        let rate = report.value("energy_n.gap_exponent", -mean_ratio.log2());
        report.push(
            "circle case 1, five n",
            "E increases with n at fixed t/n; the gaps shrink",
            &format!(
                "E at t/n = 1 for n = {}; the gaps between successive n; their ratio",
                n_runs
                    .iter()
                    .map(|r| r.0.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            format!(
                "{}; gaps {}; ratio {:.2} per doubling of n (gaps ∝ n^−{rate:.2})",
                n_runs
                    .iter()
                    .map(|r| format!("{:.5}", r.1))
                    .collect::<Vec<_>>()
                    .join(", "),
                gaps.iter()
                    .map(|g| format!("{g:.5}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                mean_ratio
            ),
        );
    }
    if let Some(d) = find("dumbbell") {
        let left = d.data.last.iter().filter(|p| p.x < 0.0).count();
        let right = d.scene.run.n - left;
        report.value("dumbbell.left", left as f64);
        report.value("dumbbell.right", right as f64);
        let ratio = report.value("dumbbell.left_over_right", left as f64 / right as f64);
        report.push(
            "dumbbell",
            "comparable numbers in the two lobes at t = 2000",
            &format!(
                "particles with x₁ < 0 / x₁ > 0 at t = {}",
                round_time(d.summary.time)
            ),
            format!("{left} / {right} = {ratio:.2}"),
        );
        if let Some(c2) = find("circle-case2") {
            let times = [0.125, 1.0].map(|s| s * d.summary.time);
            let mut parts = Vec::new();
            for (k, t) in times.iter().enumerate() {
                let (ed, ec) = (energy_at(&d.data, *t), energy_at(&c2.data, *t));
                report.value(format!("dumbbell.energy.{k}"), ed);
                report.value(format!("circle-case2.energy.{k}"), ec);
                parts.push(format!("t = {}: {ed:.5} vs {ec:.5}", round_time(*t)));
            }
            report.push(
                "dumbbell vs circle case 2",
                "the dumbbell's energy decreases more slowly",
                "E (dumbbell vs case 2)",
                parts.join("; "),
            );
        }
    }
    let channels: Vec<&Finished> = ["channel", "channel-bump", "channel-horseshoe"]
        .iter()
        .filter_map(|k| find(k))
        .collect();
    for f in &channels {
        let key = &f.plan.key;
        let end = f.summary.time;
        let passed_end = f.data.passed.last().map_or(0, |p| p.1);
        let passed_half = f
            .data
            .passed
            .iter()
            .find(|p| p.0 >= 0.5 * end - 1e-9)
            .map_or(0, |p| p.1);
        report.value(format!("{key}.passed"), passed_end as f64);
        let flux = report.value(
            format!("{key}.flux"),
            (passed_end - passed_half) as f64 / (0.5 * end),
        );
        report.push(
            key,
            "flow through the channel per unit time",
            &format!(
                "particles past x₁ = {FLUX_LINE} at t = {}; flux over t ∈ [{}, {}]",
                round_time(end),
                round_time(0.5 * end),
                round_time(end)
            ),
            format!("{passed_end} of {}; {flux:.3} per unit time", f.scene.run.n),
        );
        if let Some(stuck) = on_upstream_face(&f.scene, &f.data.last) {
            let at_1800 = f
                .data
                .snapshots
                .iter()
                .find(|s| s.0 >= 0.75 * end - 1e-9)
                .and_then(|s| on_upstream_face(&f.scene, &s.1))
                .unwrap_or(0);
            report.value(format!("{key}.stuck"), stuck as f64);
            report.value(format!("{key}.stuck_three_quarters"), at_1800 as f64);
            report.push(
                key,
                if key == "channel-horseshoe" {
                    "particles stuck in front of the obstacle"
                } else {
                    "(for comparison with the horseshoe)"
                },
                &format!(
                    "particles on the obstacle's upstream half at t = {} and {}",
                    round_time(0.75 * end),
                    round_time(end)
                ),
                format!("{at_1800}, {stuck}"),
            );
        }
    }
    if channels.len() == 3 {
        let t = 0.5 * channels[0].summary.time;
        let energies: Vec<f64> = channels
            .iter()
            .map(|f| report.value(format!("{}.energy_mid", f.plan.key), energy_at(&f.data, t)))
            .collect();
        report.push(
            "the three channels",
            "the bump hardly changes the energy decay; the horseshoe slows it",
            &format!("E at t = {} (channel, bump, horseshoe)", round_time(t)),
            energies
                .iter()
                .map(|e| format!("{e:.4}"))
                .collect::<Vec<_>>()
                .join(", "),
        );
    }
    // Prop. 3.2 and 2.5 along every run at the paper's Δt: E never rises, and particles leave
    // the wall tangentially (in the disk not at all: the footnote of Section 4.1).
    for f in finished.iter().filter(|f| f.plan.record) {
        let key = &f.plan.key;
        let rises = report.value(format!("{key}.energy_rises"), f.data.rises as f64);
        let mut angles = f.data.detach_angles.clone();
        angles.sort_by(f64::total_cmp);
        report.value(format!("{key}.detach_events"), angles.len() as f64);
        let detaches = match (angles.get(angles.len() / 2), angles.last()) {
            (Some(&median), Some(&largest)) => {
                report.value(format!("{key}.detach_angle_median"), median);
                report.value(format!("{key}.detach_angle_largest"), largest);
                format!(
                    "{} detaches at {median:.2}° (median), {largest:.2}° (largest)",
                    angles.len()
                )
            }
            _ => "no detach".to_string(),
        };
        report.push(
            key,
            if key.starts_with("circle") {
                "E never increases; nothing leaves the wall of the disk"
            } else {
                "E never increases; particles leave the wall tangentially"
            },
            &format!(
                "steps in which E rose; detach events and their angle to the wall, Δt = {}",
                f.scene.run.dt
            ),
            format!("{rises} of {}; {detaches}", f.summary.steps),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::BLUE;

    #[test]
    fn separated_colours_have_few_mixed_neighbours_and_a_checkerboard_has_all() {
        // Columns 1 apart, rows 1.01 apart: nearest neighbours lie along x. The blue half
        // (x ≥ 5) is shifted by −0.1, so the columns either side of the interface are each
        // other's nearest: those 20 of the 100 particles have the other colour next to them.
        let grid: Vec<Vec2> = (0..10)
            .flat_map(|i| {
                let x = if i < 5 { i as f64 } else { i as f64 - 0.1 };
                (0..10).map(move |j| Vec2::new(x, j as f64 * 1.01))
            })
            .collect();
        let halves: Vec<u16> = grid
            .iter()
            .map(|p| if p.x < 4.5 { RED } else { BLUE })
            .collect();
        assert_eq!(other_colour_neighbours(&grid, &halves), 0.2);
        let checker: Vec<u16> = (0..100)
            .map(|k| if (k / 10) % 2 == 0 { RED } else { BLUE })
            .collect();
        assert_eq!(other_colour_neighbours(&grid, &checker), 1.0);
    }

    #[test]
    fn annulus_density_of_uniform_rings() {
        let ring: Vec<Vec2> = (0..100)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 100.0;
                0.95 * Vec2::new(a.cos(), a.sin())
            })
            .collect();
        let area = std::f64::consts::PI * (1.0 - 0.81);
        assert!((annulus_density(&ring, Vec2::zeros(), 0.9, 1.0) - 100.0 / area).abs() < 1e-9);
        assert_eq!(annulus_density(&ring, Vec2::zeros(), 0.0, 0.5), 0.0);
    }

    #[test]
    fn the_quick_plan_reuses_runs_and_scales_time_by_n() {
        let (comparisons, plans) = plans(true);
        assert_eq!(comparisons.len(), 5);
        let case2 = plans.iter().find(|p| p.key == "circle-case2").unwrap();
        assert_eq!(case2.overrides.n, Some(QUICK_N));
        assert_eq!(case2.snapshots, vec![0.0, 20.0, 50.0, 300.0]);
        // Five values of n, one of them the case-1 run itself.
        let in_n = plans
            .iter()
            .filter(|p| p.compare.iter().any(|m| m.comparison == 2))
            .count();
        assert_eq!(in_n, 5);
        for (comparison, plan) in comparisons.iter().enumerate() {
            let members = plans
                .iter()
                .filter(|p| p.compare.iter().any(|m| m.comparison == comparison))
                .count();
            assert!(members >= 2, "{}", plan.key);
        }
    }
}
