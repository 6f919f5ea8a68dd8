//! `confine`: simulate a scene of particles confined by impenetrable walls and record it for the
//! Rerun viewer.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use confine::catalog;
use confine::compare;
use confine::forces::ForcesChoice;
use confine::integrator::Method;
use confine::observer::{Frame, Observer, ObserverError, RunInfo, Summary};
use confine::recording::{
    self, CompareRecorder, RecorderOptions, RerunRecorder, SinkSpec, WarningSink,
    DEFAULT_CONNECT_URL,
};
use confine::scene::Overrides;
use confine::simulation;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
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

fn print_scenes() {
    let listings = catalog::list();
    let width = listings.iter().map(|l| l.name.len()).max().unwrap_or(0);
    for listing in listings {
        println!("{:width$}  {}", listing.name, listing.description);
    }
    let aliases: Vec<String> = catalog::ALIASES
        .iter()
        .map(|(alias, target)| format!("{alias} = {target}"))
        .collect();
    println!("\nshort names: {}", aliases.join(", "));
}

fn parse_serve(arg: &str) -> Result<(String, u16)> {
    let (bind, port) = match arg.rsplit_once(':') {
        Some((bind, port)) => (bind.trim_matches(['[', ']']).to_string(), port),
        None => ("127.0.0.1".to_string(), arg),
    };
    let port = port
        .parse::<u16>()
        .with_context(|| format!("--serve {arg}: {port:?} is not a port number"))?;
    Ok((bind, port))
}

/// Shows steps and simulated time on a terminal; draws nothing otherwise.
struct Progress {
    bar: ProgressBar,
}

impl Progress {
    /// Prints warnings above the bar instead of through it.
    fn warnings(&self) -> WarningSink {
        let bar = self.bar.clone();
        Box::new(move |warning| bar.suspend(|| eprintln!("warning: {warning}")))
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

/// Set by Ctrl-C and SIGTERM: the run stops after its current step and closes its recording.
static STOP: AtomicBool = AtomicBool::new(false);

/// Runs what the command line asks for; `Ok(true)` when a signal stopped the run early.
fn run(cli: Cli) -> Result<bool> {
    let stop = &STOP;
    if cli.list_scenes || matches!(cli.command, Some(Command::Scenes)) {
        print_scenes();
        return Ok(false);
    }
    if let Some(Command::Bench {
        sizes,
        seconds,
        tree_sizes,
        thetas,
        leaf_size,
    }) = &cli.command
    {
        if sizes.iter().any(|&n| n < 2) || !(seconds.is_finite() && *seconds > 0.0) {
            bail!("bench needs sizes of at least 2 particles and a positive time budget");
        }
        eprintln!(
            "timing each kernel for {seconds} s per size on {} threads...",
            rayon::current_num_threads()
        );
        let rows =
            confine::bench::direct_kernels(sizes, std::time::Duration::from_secs_f64(*seconds));
        print!("{}", confine::bench::table(&rows));
        if !tree_sizes.is_empty() {
            if tree_sizes.iter().any(|&n| n < 2)
                || thetas.iter().any(|t| !(0.0..1.0).contains(t))
                || *leaf_size == 0
            {
                bail!("bench needs tree sizes of at least 2 particles, opening angles θ in [0, 1) and a leaf size of at least 1");
            }
            let rows = confine::bench::tree_code(
                tree_sizes,
                thetas,
                *leaf_size,
                std::time::Duration::from_secs_f64(*seconds),
            );
            println!();
            print!("{}", confine::bench::tree_table(&rows));
        }
        return Ok(false);
    }
    if let Some(Command::Reproduce { out, quick }) = &cli.command {
        return reproduce(out, *quick, stop);
    }
    let overrides = Overrides {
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
    };
    let file = catalog::load(&cli.scene).with_context(|| format!("scene {:?}", cli.scene))?;
    let scene = file
        .clone()
        .into_scene(&overrides)
        .with_context(|| format!("scene {:?}", cli.scene))?;
    // Placing the initial data before any file is created: a scene whose particles cannot be
    // placed fails without leaving an empty recording behind (which a rerun would refuse to
    // replace).
    scene
        .initial_positions()
        .with_context(|| format!("scene {:?}", cli.scene))?;

    if let Some(&id) = cli.track.iter().find(|&&id| id >= scene.run.n) {
        bail!(
            "--track {id}: the scene has particles 0 to {} only",
            scene.run.n - 1
        );
    }
    let default_name = match &cli.compare {
        Some(_) => format!("{}-compare", scene.name),
        None => scene.name.clone(),
    };
    let Sinks {
        sinks,
        serving,
        saved,
    } = sinks_from(&cli, &default_name)?;
    let written = if saved.is_empty() {
        String::new()
    } else {
        let names: Vec<String> = saved.iter().map(|p| p.display().to_string()).collect();
        format!(
            " Recording written to {}; open it with `rerun {}`.",
            names.join(", "),
            names[0]
        )
    };
    if let Some(spec) = &cli.compare {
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
                let context = || format!("scene {:?} with {}", cli.scene, variant.label);
                let variant_scene = file
                    .clone()
                    .into_scene(&variant.overrides)
                    .with_context(context)?;
                variant_scene.initial_positions().with_context(context)?;
                Ok(variant_scene)
            })
            .collect::<Result<Vec<_>>>()?;
        let (rec, watch) = recording::open_stream(
            &default_name,
            &sinks,
            recording::compare_blueprint(&title, comparison.timeline),
        )
        .context("opening the recording")?;
        for (k, (variant, variant_scene)) in
            comparison.variants.iter().zip(&variant_scenes).enumerate()
        {
            let progress_visible = !cli.quiet && std::io::stderr().is_terminal();
            let mut progress = Progress::new(progress_visible);
            let mut recorder = CompareRecorder::new(
                rec.clone(),
                &variant.label,
                comparison.timeline,
                variant.time_scale,
                recording::COMPARE_COLOURS[k % recording::COMPARE_COLOURS.len()],
            )
            .watching(watch.clone(), progress.warnings());
            let started = Instant::now();
            let summary =
                simulation::run_until(variant_scene, (&mut recorder, &mut progress), stop)
                    .with_context(|| format!("simulating {} with {}", scene.name, variant.label))?;
            println!(
                "{} {}: {} steps to t = {} in {:.1} s wall; energy E = {:.9} (from {:.9} at t = 0).",
                scene.name,
                variant.label,
                summary.steps,
                summary.time,
                started.elapsed().as_secs_f64(),
                summary.final_energy,
                summary.initial_energy
            );
            if summary.interrupted {
                println!(
                    "interrupted at t = {}; the remaining runs were skipped",
                    summary.time
                );
                break;
            }
        }
        rec.flush_with_timeout(std::time::Duration::from_secs(20))
            .context("flushing the recording")?;
        if !written.is_empty() {
            println!("{}", written.trim_start());
        }
        drop(rec);
        return wait_while_serving(serving).map(|()| stop.load(Ordering::SeqCst));
    }

    let live = cli.connect.is_some() || cli.spawn || cli.serve.is_some();
    let follow = cli.follow || live;
    let (rec, watch) =
        recording::open_stream(&scene.name, &sinks, recording::blueprint(&scene, follow))
            .context("opening the recording")?;
    if let Some(url) = &serving {
        eprintln!("serving the recording at {url}; connect with `rerun --connect {url}`");
    }
    let visible = !cli.quiet && std::io::stderr().is_terminal();
    let mut progress = Progress::new(visible);
    let mut recorder = RerunRecorder::new(
        rec,
        RecorderOptions {
            arrows: cli.arrows,
            track: cli.track.clone(),
        },
    )
    .watching(watch, progress.warnings());
    let started = Instant::now();
    let summary = simulation::run_until(&scene, (&mut recorder, &mut progress), stop)
        .with_context(|| format!("simulating {}", scene.name))?;
    let wall = started.elapsed().as_secs_f64();

    if summary.interrupted {
        println!(
            "{}: interrupted at step {} (t = {}) of t_end = {}; the recording is complete up to there.",
            scene.name, summary.steps, summary.time, scene.run.t_end
        );
    }
    println!(
        "{}: {} {} steps of dt = {} to t = {} in {:.1} s wall ({:.1} steps/s); energy E = {:.9} (from {:.9} at t = 0); {} of {} particles on the boundary at the end.{}",
        scene.name,
        summary.steps,
        scene.run.method.name(),
        if scene.run.method.is_adaptive() {
            format!("(first {})", scene.run.dt)
        } else {
            scene.run.dt.to_string()
        },
        summary.time,
        wall,
        summary.steps as f64 / wall.max(1e-9),
        summary.final_energy,
        summary.initial_energy,
        summary.on_boundary,
        summary.n,
        written
    );
    // Dropping the stream writes the file footer.
    drop(recorder);
    wait_while_serving(serving)?;
    Ok(summary.interrupted)
}

/// `confine reproduce`: every experiment of Section 4, then the table of observations.
fn reproduce(out: &std::path::Path, quick: bool, stop: &AtomicBool) -> Result<bool> {
    let options = confine::reproduce::Options {
        out: out.to_path_buf(),
        quick,
    };
    let started = Instant::now();
    let report = confine::reproduce::run(&options, stop, &mut |line| eprintln!("{line}"))
        .context("reproducing Section 4")?;
    if let Some(experiment) = &report.interrupted {
        println!("interrupted during {experiment}; the recordings written so far are complete");
        return Ok(true);
    }
    print!("{}", report.markdown());
    println!(
        "{} recordings and {} figures in {} ({:.1} s wall); the table is also in table.md and observations.csv.",
        report.recordings.len(),
        report.figures.len(),
        out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(false)
}

/// A served recording stays available to late viewers until Ctrl-C.
fn wait_while_serving(serving: Option<String>) -> Result<()> {
    if let Some(url) = serving {
        eprintln!("still serving at {url} for late viewers; press Ctrl-C to stop");
        loop {
            std::thread::park();
        }
    }
    Ok(())
}

struct Sinks {
    sinks: Vec<SinkSpec>,
    /// The URL viewers connect to, with --serve.
    serving: Option<String>,
    saved: Vec<PathBuf>,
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
    let serving = match &cli.serve {
        Some(arg) => {
            let (bind, port) = parse_serve(arg)?;
            sinks.push(SinkSpec::Serve {
                bind: bind.clone(),
                port,
                memory_limit: cli.serve_memory_limit.clone(),
            });
            Some(format!("rerun+http://{bind}:{port}/proxy"))
        }
        None => None,
    };
    if sinks.is_empty() {
        // The default file is the simulator's own output, named after the scene: a rerun
        // replaces it. Files named with --save are the user's and are kept unless --force.
        sinks.push(SinkSpec::Save {
            path: PathBuf::from(format!("{default_name}.rrd")),
            replace: true,
        });
    }
    let saved = sinks
        .iter()
        .filter_map(|s| match s {
            SinkSpec::Save { path, .. } => Some(path.clone()),
            _ => None,
        })
        .collect();
    Ok(Sinks {
        sinks,
        serving,
        saved,
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // A second signal while stopping ends the process at once, as users expect of Ctrl-C.
    if let Err(err) = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    }) {
        eprintln!("warning: Ctrl-C will not stop the run cleanly: {err}");
    }
    match run(cli) {
        Ok(false) => ExitCode::SUCCESS,
        // The conventional status of a process stopped by SIGINT.
        Ok(true) => ExitCode::from(130),
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
