//! `confine bench`: the kernels against the naive loop, the tree against the direct sum, every
//! law against the paper's, and the fast summation of every long-range law.

use super::request::BenchRequest;
use super::terminal::{say, tell};
use anyhow::{bail, Context, Result};
use confine::bench;
use confine::output::file::{self, FileError};
use confine::output::palette::SERIES_COLOURS;
use confine::output::svg::{self, Series};
use confine::physics::observer::{Frame, Observer, ObserverError};
use confine::physics::simulation;
use confine::scene::{catalog, Overrides};
use std::path::Path;
use std::time::Instant;

/// Times and prints the tables.
pub fn run(request: &BenchRequest) -> Result<()> {
    // The figure's place is checked before minutes of timing, not after.
    if let Some(path) = &request.scaling_figure {
        check_new_file(path)?;
    }
    if !request.sizes.is_empty() {
        tell(&format!(
            "timing each kernel for {} s per size on {} threads...",
            request.budget.as_secs_f64(),
            rayon::current_num_threads()
        ));
        let before = bench::roofline::Machine::measure();
        let mut rows = bench::direct_kernels(&request.sizes, request.budget);
        let machine = bench::median_costs(bench::row_rooflines(&mut rows), before);
        say(&bench::machine_line(machine))?;
        say(bench::table(&rows).trim_end())?;
    }
    if !request.tree_sizes.is_empty() {
        let rows = bench::tree_code(
            &request.tree_sizes,
            &request.thetas,
            request.leaf_size,
            request.budget,
        );
        say("")?;
        say(bench::tree_table(&rows).trim_end())?;
    }
    if !request.octree_sizes.is_empty() {
        let rows = bench::space::octree(&request.octree_sizes, &request.thetas, request.budget);
        say("")?;
        say("space: the octree (interpolation treecode, degree 6) for 1/|x| on a uniform ball")?;
        say(bench::tree_table(&rows).trim_end())?;
    }
    if !request.law_sizes.is_empty() {
        let before = bench::roofline::Machine::measure();
        let mut rows = bench::law_kernels(&request.law_sizes, request.budget);
        let machine = bench::median_costs(bench::law_rooflines(&mut rows), before);
        say("")?;
        say(&bench::machine_line(machine))?;
        say(bench::law_table(&rows).trim_end())?;
    }
    if !request.fast_sizes.is_empty() {
        let rows = bench::fast_summation(&request.fast_sizes, request.budget);
        say("")?;
        say(bench::fast_table(&rows).trim_end())?;
    }
    if !request.scaling_sizes.is_empty() {
        let mut failure = None;
        let rows = bench::scaling::scaling(&request.scaling_sizes, request.budget, |n| {
            step_seconds(n).map_err(|e| failure.get_or_insert(e)).ok()
        });
        if let Some(err) = failure {
            return Err(err);
        }
        say("")?;
        say(&format!(
            "scaling on a uniform disk (forces alone; an RK4 step of {SCALING_SCENE} at the summation auto picks)"
        ))?;
        say(bench::scaling::scaling_table(&rows).trim_end())?;
        if let Some(path) = &request.scaling_figure {
            write_new_file(path, &scaling_figure(&rows))?;
            say(&format!("scaling figure written to {}", path.display()))?;
        }
    }
    Ok(())
}

/// The scaling rows on log–log axes: the direct sum, the tree and the RK4 step against n, each
/// labelled with its fitted slope.
fn scaling_figure(rows: &[bench::scaling::ScalingRow]) -> String {
    let [direct, tree, step] = bench::scaling::slopes(rows);
    let curve =
        |k: usize, label: String, f: &dyn Fn(&bench::scaling::ScalingRow) -> Option<f64>| Series {
            label,
            colour: SERIES_COLOURS[k],
            points: rows
                .iter()
                .filter_map(|r| f(r).map(|y| (r.n as f64, y)))
                .collect(),
        };
    let series = [
        curve(
            0,
            format!("direct sum per evaluation: slope {direct:.2}"),
            &|r| Some(r.direct_seconds),
        ),
        curve(1, format!("tree per evaluation: slope {tree:.2}"), &|r| {
            Some(r.tree_seconds)
        }),
        curve(
            2,
            format!("RK4 step of {SCALING_SCENE}: slope {step:.2}"),
            &|r| r.step_seconds,
        ),
    ];
    svg::log_log_plot(
        &[("time against n (forces alone; uniform disk)", &series)],
        "n",
        "seconds",
    )
}

/// Refuses a place the figure cannot go, by the checks every recording and table passes (a
/// folder that exists, a name that is not a folder, no unfinished partial file there), and any
/// existing file, which the figure never replaces.
fn check_new_file(path: &Path) -> Result<()> {
    match file::check(path, false) {
        Err(FileError::Exists { path }) => bail!(
            "{path} exists; the scaling figure does not replace a file: remove it or name another"
        ),
        checked => Ok(checked?),
    }
}

/// Writes `text` to the partial file beside `path` and renames it into place, so that `path`
/// holds either nothing or the whole figure.
fn write_new_file(path: &Path, text: &str) -> Result<()> {
    check_new_file(path)?;
    let partial = file::partial_path(path);
    let written = std::fs::write(&partial, text).and_then(|()| std::fs::rename(&partial, path));
    if let Err(err) = written {
        let _ = std::fs::remove_file(&partial);
        return Err(err)
            .with_context(|| format!("cannot write the scaling figure to {}", path.display()));
    }
    Ok(())
}

/// The scene whose RK4 steps the scaling table times: the paper's case 1 at any n.
const SCALING_SCENE: &str = "disk-large";

/// Steps the scaling table runs; the first, which waits for the pool's threads and pages in
/// the run's memory, is not counted.
const TIMED_STEPS: u32 = 2;

/// The seconds per RK4 step of the scaling scene at n particles, from the frames' times.
fn step_seconds(n: usize) -> Result<f64> {
    let file = catalog::load(SCALING_SCENE)?;
    let dt = file.clone().into_scene(&Overrides::default())?.setup.run.dt;
    let scene = file.into_scene(&Overrides {
        n: Some(n),
        t_end: Some(f64::from(TIMED_STEPS + 1) * dt),
        ..Default::default()
    })?;
    let mut times = FrameTimes(Vec::new());
    simulation::run(&scene.setup, &mut times)
        .with_context(|| format!("{SCALING_SCENE} at n = {n}"))?;
    let frames = &times.0;
    let timed = TIMED_STEPS as usize;
    if frames.len() <= timed {
        bail!(
            "{SCALING_SCENE} at n = {n} reported {} frames, fewer than the {} timed steps need",
            frames.len(),
            timed + 1
        );
    }
    let last = frames.len() - 1;
    Ok((frames[last] - frames[last - timed]).as_secs_f64() / f64::from(TIMED_STEPS))
}

/// When each frame was reported.
struct FrameTimes(Vec<Instant>);

impl Observer for &mut FrameTimes {
    fn frame(&mut self, _frame: &Frame<'_>) -> Result<(), ObserverError> {
        self.0.push(Instant::now());
        Ok(())
    }
}
