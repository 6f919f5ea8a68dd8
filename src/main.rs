//! `confine`: simulate a scene of particles confined by impenetrable walls and record it for the
//! Rerun viewer.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use confine::catalog;
use confine::compare;
use confine::forces::ForcesChoice;
use confine::integrator::Method;
use confine::num::Num;
use confine::observer::{Frame, Observer, ObserverError, RunInfo, Summary};
use confine::recording::{
    self, CompareRecorder, Output, RecorderOptions, RerunRecorder, SinkSpec, WarningSink,
    DEFAULT_CONNECT_URL,
};
use confine::recording_file::{self, Placed, ProgressEntities};
use confine::scene::{Overrides, Scene};
use confine::simulation;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::path::{Component, Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Instant;

/// Particles confined by impenetrable walls (Kimura, van Meurs, Yang), recorded for Rerun.
///
/// Without a sink option the recording is saved to `<scene>.rrd` in the working directory.
#[derive(Debug, Parser)]
#[command(name = "confine", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,

    /// Scene: a name from `--list-scenes` (e.g. horseshoe, circle-case1) or a path to a TOML file.
    #[arg(long, default_value = "horseshoe")]
    scene: String,

    /// List the available scenes with a one-line description each, then exit.
    #[arg(long)]
    list_scenes: bool,

    /// Save the recording to this .rrd file (open it with `rerun FILE.rrd`). An existing file
    /// is kept unless --force is given.
    #[arg(long, value_name = "FILE.rrd")]
    save: Option<PathBuf>,

    /// Replace an existing --save file.
    #[arg(long, requires = "save")]
    force: bool,

    /// Stream live to a Rerun viewer or server, possibly on another machine.
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = DEFAULT_CONNECT_URL)]
    connect: Option<String>,

    /// Start a local Rerun viewer and stream to it (needs `rerun` on PATH).
    #[arg(long)]
    spawn: bool,

    /// Let viewers connect to the simulator: `rerun --connect rerun+http://HOST:PORT/proxy`.
    /// Binds to 127.0.0.1 unless an address is given. Keeps serving after the run until Ctrl-C.
    #[arg(long, value_name = "[ADDR:]PORT", num_args = 0..=1, default_missing_value = "9876")]
    serve: Option<String>,

    /// History kept for viewers that join a served stream late, e.g. "25%" of RAM or "2GB".
    #[arg(long, value_name = "LIMIT", default_value = "25%")]
    serve_memory_limit: String,

    /// Open the viewer at the newest step and follow the run (the default for --connect, --spawn
    /// and --serve); without it a saved recording plays from the start.
    #[arg(long)]
    follow: bool,

    /// Run the scene once per value and record their energy curves side by side:
    /// `dt=0.5,3`, `n=500,1000,2000` (time rescaled by n, each run to the same t/n) or
    /// `integrator=rk4,euler,penalty,adaptive`.
    #[arg(long, value_name = "PARAM=V1,V2,...")]
    compare: Option<String>,

    /// Number of particles (overrides the scene).
    #[arg(long)]
    n: Option<usize>,

    /// Time step Δt (overrides the scene).
    #[arg(long)]
    dt: Option<f64>,

    /// Final time (overrides the scene).
    #[arg(long)]
    t_end: Option<f64>,

    /// Seed of the random initial data (overrides the scene).
    #[arg(long)]
    seed: Option<u64>,

    /// Integrator: rk4 (the paper's RK4 + projection), euler (projected explicit Euler),
    /// penalty (the penalty ODE of the paper's Problem 2), adaptive (Bogacki–Shampine 3(2)
    /// with error control, rejecting steps that raise E).
    #[arg(long, value_enum, default_value_t = IntegratorArg::Rk4)]
    integrator: IntegratorArg,

    /// Stiffness k of the penalty method's wall force −k d∇d.
    #[arg(long, value_name = "K", default_value_t = 100.0)]
    penalty_k: f64,

    /// Largest displacement error per step for the adaptive integrator.
    #[arg(long, default_value_t = 1e-6)]
    tolerance: f64,

    /// How the pair forces are summed: direct (all pairs, exact), tree (O(n log n) tree code,
    /// force error set by --theta) or auto (direct below 20000 particles, tree from there on).
    /// Overrides the scene.
    #[arg(long, value_enum)]
    forces: Option<ForcesArg>,

    /// Opening angle θ of the tree code, in [0, 1): smaller is more accurate and slower
    /// (default 0.45: rms force error at most 7.2e-5 on the distributions tested).
    #[arg(long)]
    theta: Option<f64>,

    /// Log positions every K steps (energy is logged every step).
    #[arg(long, value_name = "K")]
    log_every: Option<u64>,

    /// Draw the force F and the projected velocity P(x, F) of particles on or near ∂Ω as arrows
    /// (with the positions, every K steps).
    #[arg(long)]
    arrows: bool,

    /// Follow these particles (ids, comma separated): their trajectories, distance to ∂Ω and
    /// F·ν, every step.
    #[arg(long, value_name = "ID,ID,...", value_delimiter = ',')]
    track: Vec<usize>,

    /// The most steps a run may take (t_end/Δt for the fixed-step integrators); runs beyond it
    /// are refused before they start, adaptive ones stop there.
    #[arg(long, value_name = "N", default_value_t = confine::scene::DEFAULT_MAX_STEPS)]
    max_steps: u64,

    /// The largest recording a run may write, e.g. "50GB" or "800MB"; a run whose recording
    /// would be larger, or would not fit in the free space of its folder, is refused.
    #[arg(long, value_name = "SIZE", default_value = "50GB")]
    max_recording: String,

    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ForcesArg {
    Auto,
    Direct,
    Tree,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum IntegratorArg {
    Rk4,
    Euler,
    Penalty,
    Adaptive,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// List the available scenes (same as --list-scenes).
    Scenes,
    /// Measure the force kernels against the naive double loop and print a table.
    Bench {
        /// Particle counts to measure, comma separated.
        #[arg(long, value_delimiter = ',', default_value = "3000,16384")]
        sizes: Vec<usize>,
        /// Seconds spent timing each kernel at each n (the best time is reported).
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
        /// Particle counts for the tree code (uniform disk), comma separated; empty skips it.
        #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "10000,100000,1000000")]
        tree_sizes: Vec<usize>,
        /// Opening angles θ of the tree code to measure.
        #[arg(long, value_delimiter = ',', default_value = "0.4,0.6,0.8")]
        thetas: Vec<f64>,
        /// Most particles in a leaf of the tree.
        #[arg(long, default_value_t = confine::tree::DEFAULT_LEAF_SIZE)]
        leaf_size: usize,
    },
    /// Turn the partial recording of a run that was killed (or whose disk filled up) into a
    /// complete one: every whole message it holds, then a footer.
    Recover {
        /// The partial file, e.g. out.rrd.partial.
        #[arg(value_name = "FILE.partial")]
        file: PathBuf,
        /// Where the complete recording goes (default: the partial file's name without
        /// `.partial`).
        #[arg(long, value_name = "FILE.rrd")]
        save: Option<PathBuf>,
        /// Replace an existing file there.
        #[arg(long)]
        force: bool,
    },
    /// Run every experiment of the paper's Section 4: one recording per experiment, snapshot
    /// and energy figures (SVG), and a table of the paper's observations, measured.
    Reproduce {
        /// Folder for the recordings, figures and tables (created if missing; files replaced).
        #[arg(long, value_name = "DIR", default_value = "reproduction")]
        out: PathBuf,
        /// A reduced version in a few minutes: n = 300 in the disks (time scaled by n/3000),
        /// the Δt comparison over t ≤ 60, smaller values of n.
        #[arg(long)]
        quick: bool,
    },
}

/// Writes one line to standard output; a closed or full output is an error that names it, not a
/// panic.
fn say(line: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}")
        .and_then(|()| out.flush())
        .context("cannot write to standard output")
}

/// Writes one line to standard error; if even that is closed there is nobody left to tell.
fn tell(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
}

fn print_scenes() -> Result<()> {
    let listings = catalog::list();
    let width = listings.iter().map(|l| l.name.len()).max().unwrap_or(0);
    for listing in listings {
        say(&format!("{:width$}  {}", listing.name, listing.description))?;
    }
    let aliases: Vec<String> = catalog::ALIASES
        .iter()
        .map(|(alias, target)| format!("{alias} = {target}"))
        .collect();
    say(&format!("\nshort names: {}", aliases.join(", ")))
}

fn parse_serve(arg: &str) -> Result<(String, u16)> {
    let (bind, port) = match arg.rsplit_once(':') {
        Some((bind, port)) => (bind.trim_matches(['[', ']']).to_string(), port),
        None => ("127.0.0.1".to_string(), arg),
    };
    let port = port.parse::<u16>().with_context(|| {
        format!(
            "--serve {}: {:?} is not a port number",
            confine::scene::clipped(arg, 100),
            confine::scene::clipped(port, 100)
        )
    })?;
    Ok((bind, port))
}

/// "50GB", "800MB", "1.5TiB", "123456" (bytes).
fn parse_size(text: &str) -> Result<f64> {
    let trimmed = text.trim();
    let split = trimmed
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(trimmed.len());
    let (number, unit) = trimmed.split_at(split);
    let scale = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "kb" => 1e3,
        "mb" => 1e6,
        "gb" => 1e9,
        "tb" => 1e12,
        "kib" => 1024.0,
        "mib" => 1024.0 * 1024.0,
        "gib" => 1024.0 * 1024.0 * 1024.0,
        "tib" => 1024.0 * 1024.0 * 1024.0 * 1024.0,
        _ => bail!(
            "--max-recording {}: unknown unit; give e.g. 50GB, 800MB or 2TiB",
            confine::scene::clipped(text, 100)
        ),
    };
    match number.parse::<f64>() {
        Ok(value) if value.is_finite() && value > 0.0 => Ok(value * scale),
        _ => bail!(
            "--max-recording {}: not a positive size; give e.g. 50GB, 800MB or 2TiB",
            confine::scene::clipped(text, 100)
        ),
    }
}

/// "1.2 GB" for a message.
fn bytes(n: f64) -> String {
    match n {
        n if n >= 1e9 => format!("{:.1} GB", n / 1e9),
        n if n >= 1e6 => format!("{:.1} MB", n / 1e6),
        n => format!("{:.0} kB", n / 1e3),
    }
}

/// Shows steps and simulated time on a terminal; draws nothing otherwise.
struct Progress {
    bar: ProgressBar,
}

impl Progress {
    /// Prints warnings above the bar instead of through it.
    fn warnings(&self) -> WarningSink {
        let bar = self.bar.clone();
        Box::new(move |warning| bar.suspend(|| tell(&format!("warning: {warning}"))))
    }

    fn new(visible: bool) -> Progress {
        let bar = ProgressBar::with_draw_target(
            None,
            if visible {
                ProgressDrawTarget::stderr()
            } else {
                ProgressDrawTarget::hidden()
            },
        );
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} steps  {msg}  eta {eta}",
            )
            .expect("valid progress template"),
        );
        Progress { bar }
    }
}

impl Observer for Progress {
    fn start(&mut self, run: &RunInfo<'_>) -> Result<(), ObserverError> {
        self.bar.set_length(run.steps);
        Ok(())
    }

    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        if let Some(warning) = frame.warning {
            self.bar
                .suspend(|| tell(&format!("warning: step {}: {warning}", frame.step)));
        }
        self.bar.set_position(frame.step);
        if frame.step.is_multiple_of(10) {
            self.bar.set_message(format!(
                "t = {:.1}  E = {:.6}  on wall {}",
                frame.time, frame.energy, frame.on_boundary
            ));
        }
        Ok(())
    }

    fn finish(&mut self, _summary: &Summary) -> Result<(), ObserverError> {
        self.bar.finish_and_clear();
        Ok(())
    }
}

/// Set by the first Ctrl-C or SIGTERM: the run stops after its current step and closes its
/// recording, and a served stream stops serving.
static STOP: AtomicBool = AtomicBool::new(false);

/// Wakes whoever waits for [`STOP`] (a served stream waiting for late viewers).
static STOPPED: (Mutex<()>, Condvar) = (Mutex::new(()), Condvar::new());

fn on_signal() {
    if !STOP.swap(true, Ordering::SeqCst) {
        tell("stopping after the current step; press Ctrl-C again to stop at once");
        let _guard = STOPPED.0.lock();
        STOPPED.1.notify_all();
        return;
    }
    // The second signal: users expect the process to end now. Every recording still being
    // written gets its footer after its last whole message and goes into place first.
    for placed in recording_file::finish_all_now() {
        match placed {
            Ok(Placed::Complete(path)) => tell(&format!(
                "stopped at once; the recording {} is complete up to the last data written",
                path.display()
            )),
            Ok(Placed::Failed { failure, at }) => tell(&placed_failure(&failure, &at)),
            Err(error) => tell(&format!("error: {error}")),
        }
    }
    std::process::exit(130);
}

/// Blocks until the first Ctrl-C or SIGTERM.
fn wait_for_stop() {
    let mut guard = STOPPED.0.lock().unwrap_or_else(|p| p.into_inner());
    while !STOP.load(Ordering::SeqCst) {
        guard = STOPPED.1.wait(guard).unwrap_or_else(|p| p.into_inner());
    }
}

/// What a failed file holds and where, and how to complete it if it is not complete.
fn placed_failure(failure: &recording_file::WriteFailure, at: &Path) -> String {
    let holds = failure
        .progress
        .describe()
        .unwrap_or_else(|| "the data written before the failure".to_string());
    if failure.complete {
        format!(
            "the recording holds {holds} and is complete in {}",
            at.display()
        )
    } else {
        format!(
            "the recording, {holds}, is kept in {}; free space, then run `confine recover {}` to complete it",
            at.display(),
            at.display()
        )
    }
}

/// A recording file that did not end complete at its own name.
struct FileProblem {
    /// Why (a full disk, a file that appeared meanwhile).
    cause: String,
    /// What the file holds and where it is.
    note: String,
}

impl FileProblem {
    /// The problem in words, leaving out a cause that `said` already names.
    fn told_after(&self, said: &str) -> String {
        if self.note.is_empty() {
            self.cause.clone()
        } else if said.contains(&self.cause) {
            self.note.clone()
        } else {
            format!("{}; {}", self.cause, self.note)
        }
    }
}

/// Finishes every file of `output`: the files written complete, and the problems.
fn finish_files(output: &Output) -> (Vec<PathBuf>, Vec<FileProblem>) {
    let mut written = Vec::new();
    let mut problems = Vec::new();
    for placed in output.finish_files() {
        match placed {
            Ok(Placed::Complete(path)) => written.push(path),
            Ok(Placed::Failed { failure, at }) => problems.push(FileProblem {
                note: placed_failure(&failure, &at),
                cause: failure.reason,
            }),
            Err(error) => problems.push(FileProblem {
                cause: error.to_string(),
                note: String::new(),
            }),
        }
    }
    (written, problems)
}

/// One error for a run's failure (if any) and its files' problems.
fn failure_message(run_failure: Option<String>, problems: &[FileProblem]) -> Option<String> {
    let mut message = run_failure.unwrap_or_default();
    for problem in problems {
        let told = problem.told_after(&message);
        if message.is_empty() {
            message = told;
        } else {
            message.push_str(&format!("; {told}"));
        }
    }
    (!message.is_empty()).then_some(message)
}

/// The default recording of a scene: `<name>.rrd` in the working folder, one plain file name
/// (scene names are checked when the scene is read; this holds whatever the name).
fn default_recording(name: &str) -> Result<PathBuf> {
    let file = PathBuf::from(format!("{name}.rrd"));
    let mut components = file.components();
    match (components.next(), components.next()) {
        (Some(Component::Normal(_)), None) => Ok(file),
        _ => bail!(
            "the scene name {:?} does not make a plain file name; pass --save FILE.rrd",
            confine::scene::clipped(name, 100)
        ),
    }
}

struct Sinks {
    sinks: Vec<SinkSpec>,
    /// Whether a live viewer watches (the recording then follows the newest step).
    live: bool,
}

/// The sinks the flags ask for; with none, `<default_name>.rrd` in the working directory.
fn sinks_from(cli: &Cli, default_name: &str) -> Result<Sinks> {
    let mut sinks = Vec::new();
    if let Some(path) = &cli.save {
        if path.extension().is_none_or(|e| e != "rrd") {
            bail!("--save {}: recordings are .rrd files", path.display());
        }
        sinks.push(SinkSpec::Save {
            path: path.clone(),
            replace: cli.force,
        });
    }
    if let Some(url) = &cli.connect {
        sinks.push(SinkSpec::Connect(url.clone()));
    }
    if cli.spawn {
        sinks.push(SinkSpec::Spawn);
    }
    if let Some(arg) = &cli.serve {
        let (bind, port) = parse_serve(arg)?;
        sinks.push(SinkSpec::Serve {
            bind,
            port,
            memory_limit: cli.serve_memory_limit.clone(),
        });
    }
    let live = cli.connect.is_some() || cli.spawn || cli.serve.is_some();
    if sinks.is_empty() {
        // The default file is the simulator's own output, named after the scene: a rerun
        // replaces it. Files named with --save are the user's and are kept unless --force.
        sinks.push(SinkSpec::Save {
            path: default_recording(default_name)?,
            replace: true,
        });
    }
    Ok(Sinks { sinks, live })
}

/// The files among the sinks.
fn saved(sinks: &[SinkSpec]) -> impl Iterator<Item = &Path> {
    sinks.iter().filter_map(|s| match s {
        SinkSpec::Save { path, .. } => Some(path.as_path()),
        _ => None,
    })
}

/// Refuses a run whose recording would not fit: beyond `--max-recording`, or beyond the free
/// space of the folder it goes to.
fn check_recording_size(cli: &Cli, sinks: &[SinkSpec], estimate: f64) -> Result<()> {
    let limit = parse_size(&cli.max_recording)?;
    for sink in sinks {
        if let SinkSpec::Save { path, replace } = sink {
            // A file that cannot be written at all says so first.
            recording_file::check(path, *replace)?;
        }
    }
    for path in saved(sinks) {
        if estimate > limit {
            bail!(
                "the recording {} would take about {}, more than --max-recording {}; log positions less often (--log-every), shorten the run, or raise the limit",
                path.display(),
                bytes(estimate),
                cli.max_recording
            );
        }
        if let Some(free) = recording_file::free_bytes(path) {
            if estimate > free as f64 {
                bail!(
                    "the recording {} would take about {}, but its folder has {} free; log positions less often (--log-every), shorten the run, or free space",
                    path.display(),
                    bytes(estimate),
                    bytes(free as f64)
                );
            }
        }
    }
    Ok(())
}

fn overrides(cli: &Cli) -> Overrides {
    Overrides {
        n: cli.n,
        dt: cli.dt,
        t_end: cli.t_end,
        seed: cli.seed,
        log_every: cli.log_every,
        method: Some(match cli.integrator {
            IntegratorArg::Rk4 => Method::Rk4Projection,
            IntegratorArg::Euler => Method::ProjectedEuler,
            IntegratorArg::Penalty => Method::Penalty { k: cli.penalty_k },
            IntegratorArg::Adaptive => Method::Adaptive {
                tolerance: cli.tolerance,
            },
        }),
        forces: cli.forces.map(|f| match f {
            ForcesArg::Auto => ForcesChoice::Auto,
            ForcesArg::Direct => ForcesChoice::Direct,
            ForcesArg::Tree => ForcesChoice::Tree,
        }),
        theta: cli.theta,
        max_steps: Some(cli.max_steps),
    }
}

/// A scene validated, its initial data placed and its first step checked, before any sink is
/// touched: a scene that cannot run leaves nothing behind.
fn ready_scene(
    file: confine::scene::SceneFile,
    overrides: &Overrides,
    context: &str,
) -> Result<Scene> {
    let scene = file
        .into_scene(overrides)
        .with_context(|| context.to_string())?;
    let initial = scene
        .initial_positions()
        .with_context(|| context.to_string())?;
    // A poorly resolved start is only a warning, which the run itself reports.
    simulation::check_start(&scene, &initial).with_context(|| context.to_string())?;
    Ok(scene)
}

/// Runs what the command line asks for; `Ok(true)` when a signal stopped the run early.
fn run(cli: Cli) -> Result<bool> {
    match &cli.command {
        Some(Command::Scenes) => print_scenes().map(|()| false),
        _ if cli.list_scenes => print_scenes().map(|()| false),
        Some(Command::Bench {
            sizes,
            seconds,
            tree_sizes,
            thetas,
            leaf_size,
        }) => bench(sizes, *seconds, tree_sizes, thetas, *leaf_size).map(|()| false),
        Some(Command::Reproduce { out, quick }) => reproduce(out, *quick, &STOP),
        Some(Command::Recover { file, save, force }) => {
            recover(file, save.as_deref(), *force).map(|()| false)
        }
        None if cli.compare.is_some() => compare_runs(&cli),
        None => single_run(&cli),
    }
}

fn bench(
    sizes: &[usize],
    seconds: f64,
    tree_sizes: &[usize],
    thetas: &[f64],
    leaf_size: usize,
) -> Result<()> {
    if sizes.iter().any(|&n| n < 2) || !(seconds.is_finite() && seconds > 0.0) {
        bail!("bench needs sizes of at least 2 particles and a positive time budget");
    }
    if !tree_sizes.is_empty()
        && (tree_sizes.iter().any(|&n| n < 2)
            || thetas.iter().any(|t| !(0.0..1.0).contains(t))
            || leaf_size == 0)
    {
        bail!("bench needs tree sizes of at least 2 particles, opening angles θ in [0, 1) and a leaf size of at least 1");
    }
    tell(&format!(
        "timing each kernel for {seconds} s per size on {} threads...",
        rayon::current_num_threads()
    ));
    let budget = std::time::Duration::from_secs_f64(seconds);
    let rows = confine::bench::direct_kernels(sizes, budget);
    say(confine::bench::table(&rows).trim_end())?;
    if !tree_sizes.is_empty() {
        let rows = confine::bench::tree_code(tree_sizes, thetas, leaf_size, budget);
        say("")?;
        say(confine::bench::tree_table(&rows).trim_end())?;
    }
    Ok(())
}

/// `confine recover FILE.partial`: a killed run's recording made complete.
fn recover(partial: &Path, save: Option<&Path>, force: bool) -> Result<()> {
    let target = match save {
        Some(path) => path.to_path_buf(),
        None => {
            let name = partial.to_string_lossy();
            match name.strip_suffix(recording_file::PARTIAL_SUFFIX) {
                Some(stem) if !stem.is_empty() => PathBuf::from(stem),
                _ => bail!(
                    "{} does not end in {}; name the complete recording with --save FILE.rrd",
                    partial.display(),
                    recording_file::PARTIAL_SUFFIX
                ),
            }
        }
    };
    let recovered = recording_file::recover(partial, &target, force, recording::run_progress())?;
    let holds = recovered
        .progress
        .describe()
        .map_or(String::new(), |steps| format!("{steps}, "));
    say(&format!(
        "recovered {holds}{} messages, into {}{}; removed {}. Open it with `rerun {}`.",
        recovered.messages,
        recovered.written.display(),
        if recovered.dropped_bytes > 0 {
            format!(
                "; left out the last {} bytes, a message cut off when the run was killed",
                recovered.dropped_bytes
            )
        } else {
            String::new()
        },
        partial.display(),
        recovered.written.display()
    ))
}

/// A single run of a scene, recorded to the sinks the flags name.
fn single_run(cli: &Cli) -> Result<bool> {
    let overrides = overrides(cli);
    let context = format!("scene {:?}", confine::scene::clipped(&cli.scene, 200));
    let file = catalog::load(&cli.scene).with_context(|| context.clone())?;
    let scene = ready_scene(file, &overrides, &context)?;
    if let Some(&id) = cli.track.iter().find(|&&id| id >= scene.run.n) {
        bail!(
            "--track {id}: the scene has particles 0 to {} only",
            scene.run.n - 1
        );
    }
    let options = RecorderOptions {
        arrows: cli.arrows,
        track: cli.track.clone(),
    };
    let Sinks { sinks, live } = sinks_from(cli, &scene.name)?;
    if !scene.run.method.is_adaptive() {
        let estimate = recording::estimated_bytes(
            scene.run.steps(),
            scene.run.log_every,
            scene.run.n,
            &options,
        );
        check_recording_size(cli, &sinks, estimate)?;
    }
    let output = recording::open(
        &scene.name,
        &sinks,
        recording::blueprint(&scene, cli.follow || live),
        recording::run_progress(),
    )
    .context("opening the recording")?;
    if let Some(url) = &output.serving {
        tell(&format!(
            "serving the recording at {url}; connect with `rerun --connect {url}`"
        ));
    }
    let visible = !cli.quiet && std::io::stderr().is_terminal();
    let mut progress = Progress::new(visible);
    let mut recorder = RerunRecorder::new(output.rec.clone(), options)
        .watching(output.watch.clone(), progress.warnings());
    let started = Instant::now();
    let result = simulation::run_until(&scene, (&mut recorder, &mut progress), &STOP);
    let wall = started.elapsed().as_secs_f64();
    drop(recorder);
    let (written, problems) = finish_files(&output);
    let summary = match result {
        Ok(summary) => {
            if let Some(message) = failure_message(None, &problems) {
                bail!(message);
            }
            summary
        }
        Err(error) => {
            let failed = format!("simulating {}: {:#}", scene.name, anyhow::Error::new(error));
            bail!(failure_message(Some(failed), &problems).unwrap_or_default());
        }
    };
    if summary.interrupted {
        say(&format!(
            "{}: interrupted at step {} (t = {}) of t_end = {}; the recording is complete up to there.",
            scene.name,
            summary.steps,
            Num(summary.time),
            Num(scene.run.t_end)
        ))?;
    }
    say(&format!(
        "{}: {} {} steps of dt = {} to t = {} in {:.1} s wall ({:.1} steps/s); energy E = {:.9} (from {:.9} at t = 0); {} of {} particles on the boundary at the end.{}",
        scene.name,
        summary.steps,
        scene.run.method.name(),
        if scene.run.method.is_adaptive() {
            format!("(first {})", Num(scene.run.dt))
        } else {
            Num(scene.run.dt).to_string()
        },
        Num(summary.time),
        wall,
        summary.steps as f64 / wall.max(1e-9),
        summary.final_energy,
        summary.initial_energy,
        summary.on_boundary,
        summary.n,
        written_note(&written)
    ))?;
    keep_serving(&output);
    Ok(summary.interrupted)
}

/// " Recording written to a.rrd; open it with `rerun a.rrd`." (empty without files).
fn written_note(written: &[PathBuf]) -> String {
    if written.is_empty() {
        return String::new();
    }
    let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    format!(
        " Recording written to {}; open it with `rerun {}`.",
        names.join(", "),
        names[0]
    )
}

/// A served recording stays available to late viewers until the first Ctrl-C; the stream (and
/// with it the server) lives as long as `output`.
fn keep_serving(output: &Output) {
    if let Some(url) = &output.serving {
        tell(&format!(
            "still serving at {url} for late viewers; press Ctrl-C to stop"
        ));
        wait_for_stop();
    }
}

/// `--compare`: the scene once per value, every energy curve in one recording.
fn compare_runs(cli: &Cli) -> Result<bool> {
    let spec = cli.compare.as_deref().unwrap_or_default();
    if cli.arrows || !cli.track.is_empty() {
        bail!("--compare records the energy of every run side by side, not particles, so it takes no --track or --arrows; run the variant you want to inspect on its own with them (e.g. --dt 3 --track 17)");
    }
    let overrides = overrides(cli);
    let context = format!("scene {:?}", confine::scene::clipped(&cli.scene, 200));
    let file = catalog::load(&cli.scene).with_context(|| context.clone())?;
    let scene = ready_scene(file.clone(), &overrides, &context)?;
    let comparison = compare::parse(
        spec,
        &overrides,
        scene.run.n,
        scene.run.t_end,
        cli.penalty_k,
        cli.tolerance,
    )?;
    let title = format!("Energy E(X) by {}", comparison.parameter);
    // Every variant is checked before the recording is opened, as a single run is.
    let variant_scenes = comparison
        .variants
        .iter()
        .map(|variant| {
            ready_scene(
                file.clone(),
                &variant.overrides,
                &format!("{context} with {}", variant.label),
            )
        })
        .collect::<Result<Vec<_>>>()?;
    let default_name = format!("{}-compare", scene.name);
    let Sinks { sinks, .. } = sinks_from(cli, &default_name)?;
    let output = recording::open(
        &default_name,
        &sinks,
        recording::compare_blueprint(&title, comparison.timeline),
        ProgressEntities::default(),
    )
    .context("opening the recording")?;
    if let Some(url) = &output.serving {
        tell(&format!(
            "serving the recording at {url}; connect with `rerun --connect {url}`"
        ));
    }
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
        let progress_visible = !cli.quiet && std::io::stderr().is_terminal();
        let mut progress = Progress::new(progress_visible);
        let mut recorder = CompareRecorder::new(
            output.rec.clone(),
            &variant.label,
            comparison.timeline,
            variant.time_scale,
            recording::COMPARE_COLOURS[k % recording::COMPARE_COLOURS.len()],
        )
        .watching(output.watch.clone(), progress.warnings());
        let started = Instant::now();
        match simulation::run_until(variant_scene, (&mut recorder, &mut progress), &STOP) {
            Ok(summary) => {
                emit(format!(
                    "{} {}: {} steps to t = {} in {:.1} s wall; energy E = {:.9} (from {:.9} at t = 0).",
                    scene.name,
                    variant.label,
                    summary.steps,
                    Num(summary.time),
                    started.elapsed().as_secs_f64(),
                    summary.final_energy,
                    summary.initial_energy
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
    keep_serving(&output);
    Ok(interrupted)
}

/// `confine reproduce`: every experiment of Section 4, then the table of observations.
fn reproduce(out: &Path, quick: bool, stop: &AtomicBool) -> Result<bool> {
    let options = confine::reproduce::Options {
        out: out.to_path_buf(),
        quick,
    };
    let started = Instant::now();
    let report = confine::reproduce::run(&options, stop, &mut |line| tell(line))
        .context("reproducing Section 4")?;
    if let Some(experiment) = &report.interrupted {
        say(&format!(
            "interrupted during {experiment}; the recordings written so far are complete"
        ))?;
        return Ok(true);
    }
    say(report.markdown().trim_end())?;
    say(&format!(
        "{} recordings and {} figures in {} ({:.1} s wall); the table is also in table.md and observations.csv.",
        report.recordings.len(),
        report.figures.len(),
        out.display(),
        started.elapsed().as_secs_f64()
    ))?;
    Ok(false)
}

fn main() -> ExitCode {
    // A file size limit (`ulimit -f`) would otherwise kill the process by SIGXFSZ without a
    // word; ignored, the write fails with EFBIG and the run says so like for a full disk.
    // SAFETY: installing SIG_IGN for one signal before any thread starts.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
    let cli = Cli::parse();
    if let Err(err) = ctrlc::set_handler(on_signal) {
        tell(&format!(
            "warning: Ctrl-C will not stop the run cleanly: {err}"
        ));
    }
    match run(cli) {
        Ok(false) => ExitCode::SUCCESS,
        // The conventional status of a process stopped by SIGINT.
        Ok(true) => ExitCode::from(130),
        Err(err) => {
            tell(&format!("error: {err:#}"));
            ExitCode::FAILURE
        }
    }
}
