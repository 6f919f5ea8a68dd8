//! The command line as clap reads it, before anything is checked that clap cannot check.

use clap::builder::PossibleValuesParser;
use clap::{Parser, Subcommand};
use confine::output::DEFAULT_CONNECT_URL;
use confine::physics::integrator::Method;
use confine::physics::pairs::{tree, ForcesChoice};
use confine::physics::DEFAULT_MAX_STEPS;
use std::path::PathBuf;

/// Particles confined by impenetrable walls (Kimura, van Meurs, Yang), recorded for Rerun.
///
/// Without a sink option the recording is saved to `<scene>.rrd` in the working directory.
#[derive(Debug, Parser)]
#[command(name = "confine", version, about, long_about = None)]
pub struct Args {
    #[command(subcommand)]
    pub command: Option<Command>,

    /// Scene: a name from `--list-scenes` (e.g. horseshoe, circle-case1) or a path to a TOML file.
    #[arg(long, default_value = "horseshoe")]
    pub scene: String,

    /// List the available scenes with a one-line description each, then exit.
    #[arg(long)]
    pub list_scenes: bool,

    /// Save the recording to this .rrd file (open it with `rerun FILE.rrd`). An existing file
    /// is kept unless --force is given.
    #[arg(long, value_name = "FILE.rrd")]
    pub save: Option<PathBuf>,

    /// Replace an existing --save or --table file.
    #[arg(long)]
    pub force: bool,

    /// Also write every logged step's particles in full precision (f64 positions, time, id,
    /// group, contact state, distance to ∂Ω, F·ν, F, E) to this Arrow IPC file, for pandas,
    /// polars or pyarrow. An existing file is kept unless --force is given.
    #[arg(long, value_name = "FILE.arrow")]
    pub table: Option<PathBuf>,

    /// Stream live to a Rerun viewer or server, possibly on another machine.
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = DEFAULT_CONNECT_URL)]
    pub connect: Option<String>,

    /// Start a local Rerun viewer and stream to it (needs `rerun` on PATH).
    #[arg(long)]
    pub spawn: bool,

    /// Let viewers connect to the simulator: `rerun --connect rerun+http://HOST:PORT/proxy`.
    /// Binds to 127.0.0.1 unless an address is given. Keeps serving after the run until Ctrl-C.
    #[arg(long, value_name = "[ADDR:]PORT", num_args = 0..=1, default_missing_value = "9876")]
    pub serve: Option<String>,

    /// Serve the Rerun web viewer with the run's stream on this port: open the printed URL in a
    /// browser. Binds to 127.0.0.1 unless an address is given. The stream is --serve's when
    /// given, otherwise on a free port. Keeps serving after the run until Ctrl-C.
    #[arg(long, value_name = "[ADDR:]PORT", num_args = 0..=1, default_missing_value = "9090")]
    pub serve_web: Option<String>,

    /// History kept for viewers that join a served stream late, e.g. "25%" of RAM or "2GB".
    #[arg(long, value_name = "LIMIT", default_value = "25%")]
    pub serve_memory_limit: String,

    /// Open the viewer at the newest step and follow the run (the default for --connect, --spawn
    /// and --serve); without it a saved recording plays from the start.
    #[arg(long)]
    pub follow: bool,

    /// Run the scene once per value and record their energy curves side by side:
    /// `dt=0.5,3`, `n=500,1000,2000` (time rescaled by n, each run to the same t/n) or
    /// `integrator=rk4,euler,penalty,adaptive`.
    #[arg(long, value_name = "PARAM=V1,V2,...")]
    pub compare: Option<String>,

    /// Number of particles (overrides the scene).
    #[arg(long)]
    pub n: Option<usize>,

    /// Time step Δt (overrides the scene).
    #[arg(long)]
    pub dt: Option<f64>,

    /// Final time (overrides the scene).
    #[arg(long)]
    pub t_end: Option<f64>,

    /// Seed of the random initial data (overrides the scene).
    #[arg(long)]
    pub seed: Option<u64>,

    /// Integrator: rk4 (the paper's RK4 + projection), euler (projected explicit Euler),
    /// penalty (the penalty ODE of the paper's Problem 2), adaptive (Bogacki–Shampine 3(2)
    /// with error control, rejecting steps that raise E), event (the event-driven reference:
    /// Dormand–Prince 5(4) with the sliding law on the wall, steps cut at every attach and
    /// detach, high order through contacts); with noise (--temperature, [noise]) em-projected
    /// (projected Euler–Maruyama), em-symmetrized (the mirror at the wall, weak order 1) or
    /// em-half-space (the exact reflected step in the tangent half-space). Default: rk4, or
    /// em-symmetrized for a run with noise.
    #[arg(long, value_parser = PossibleValuesParser::new(Method::NAMES))]
    pub integrator: Option<String>,

    /// Temperature T ≥ 0 of white noise √(2T) dB on every particle (overrides the scene's
    /// [noise] and its species' temperatures; 0 is the deterministic dynamics).
    #[arg(long, value_name = "T")]
    pub temperature: Option<f64>,

    /// Run K independent realisations of the noise (the first with the recording, then the
    /// others in parallel) and record, on top of the first one's particles, their statistics
    /// over time: the density profile, the fractions of particles on ∂Ω and in a thin layer
    /// along it, and the mean energy, with 95% confidence bands.
    #[arg(long, value_name = "K")]
    pub ensemble: Option<usize>,

    /// Stiffness k of the penalty method's wall force −k d∇d.
    #[arg(long, value_name = "K", default_value_t = 100.0)]
    pub penalty_k: f64,

    /// Largest displacement error per step for the adaptive and event integrators.
    #[arg(long, default_value_t = 1e-6)]
    pub tolerance: f64,

    /// How the pair forces are summed: direct (all pairs, exact), tree (O(n log n) tree code,
    /// force error set by --theta) or auto (direct below 20000 particles, tree from there on).
    /// Overrides the scene.
    #[arg(long, value_parser = PossibleValuesParser::new(ForcesChoice::NAMES))]
    pub forces: Option<String>,

    /// Opening angle θ of the tree code, in [0, 1): smaller is more accurate and slower
    /// (default 0.58: rms force error at most 7.9e-5 on the distributions tested).
    #[arg(long)]
    pub theta: Option<f64>,

    /// Log positions every K steps (energy is logged every step).
    #[arg(long, value_name = "K")]
    pub log_every: Option<u64>,

    /// Draw the force F and the projected velocity P(x, F) of particles on or near ∂Ω as arrows
    /// (with the positions, every K steps).
    #[arg(long)]
    pub arrows: bool,

    /// Follow these particles (ids, comma separated): their trajectories, distance to ∂Ω and
    /// F·ν, every step.
    #[arg(long, value_name = "ID,ID,...", value_delimiter = ',')]
    pub track: Vec<usize>,

    /// Show the viewer at most N particles: a fixed subset, chosen at the start with the
    /// particles' density everywhere, for runs of 10⁵–10⁶ particles whose every frame the viewer
    /// could not hold. --table still writes every particle; --track follows any particle.
    #[arg(long, value_name = "N")]
    pub display_points: Option<usize>,

    /// The most steps a run may take (t_end/Δt for the fixed-step integrators); runs beyond it
    /// are refused before they start, adaptive ones stop there.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_STEPS)]
    pub max_steps: u64,

    /// The largest recording a run may write, e.g. "50GB" or "800MB"; a run whose recording
    /// would be larger, or would not fit in the free space of its folder, is refused.
    #[arg(long, value_name = "SIZE", default_value = "50GB")]
    pub max_recording: String,

    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the available scenes (same as --list-scenes).
    Scenes,
    /// Measure the force kernels against the naive double loop and print a table.
    Bench {
        /// Particle counts for the table of every kernel against the naive loop, comma
        /// separated; empty skips it.
        #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "3000,16384")]
        sizes: Vec<usize>,
        /// Seconds spent timing each kernel at each n (the best time is reported).
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
        /// Particle counts for the tree code (uniform disk), comma separated; empty skips it.
        #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "10000,100000,1000000")]
        tree_sizes: Vec<usize>,
        /// Particle counts for the octree in space (uniform ball, the Coulomb law 1/|x|), comma
        /// separated; empty skips it.
        #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "100000,1000000")]
        octree_sizes: Vec<usize>,
        /// Opening angles θ of the tree code to measure.
        #[arg(long, value_delimiter = ',', default_value = "0.4,0.6,0.8")]
        thetas: Vec<f64>,
        /// Most particles in a leaf of the tree.
        #[arg(long, default_value_t = tree::DEFAULT_LEAF_SIZE)]
        leaf_size: usize,
        /// Particle counts for the table of every interaction law's direct sum against the
        /// paper's 1/|x|, in the plane (uniform disk) and in space (uniform ball); empty skips
        /// it.
        #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "3000")]
        law_sizes: Vec<usize>,
        /// Particle counts for the fast summation of every long-range law (uniform disk);
        /// empty skips it.
        #[arg(long, value_delimiter = ',', num_args = 0.., default_value = "100000,1000000")]
        fast_sizes: Vec<usize>,
        /// Particle counts for the scaling table: the direct sum's and the tree's time and heap
        /// per evaluation and a whole RK4 step of the disk-large scene against n, with the
        /// fitted slopes; empty (the default) skips it.
        #[arg(long, value_delimiter = ',', num_args = 0..)]
        scaling_sizes: Vec<usize>,
        /// Also draw the scaling table as a log–log figure into this new SVG file (an existing
        /// file is not replaced).
        #[arg(long, value_name = "FILE.svg")]
        scaling_figure: Option<PathBuf>,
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
        /// Folder for the recordings, figures and tables (created if missing; files replaced):
        /// `reproduction`, or `reproduction-space` with `--space`.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// A reduced version in a few minutes: n = 300 in the disks (time scaled by n/3000),
        /// the Δt comparison over t ≤ 60, smaller values of n; with `--space`, n = 300 in the
        /// balls and the dumbbell (time scaled by n/2000).
        #[arg(long)]
        quick: bool,
        /// The experiments carried into space: the six scenes in space (ball cases 1 and 2, the
        /// dumbbell of revolution, the pipe, with a ring bump, with a cup), with snapshots of
        /// the slab through the axis and the planar table's observations measured in 3D.
        #[arg(long)]
        space: bool,
    },
}
