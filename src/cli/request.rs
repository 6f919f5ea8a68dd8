//! The command line checked once into one typed request: every flag that can be checked before a
//! scene is read is checked here, and each mode gets only what it uses.

use super::args::{Args, Command};
use anyhow::{bail, Context, Result};
use confine::output::RecorderOptions;
use confine::physics::integrator::Method;
use confine::physics::pairs::ForcesChoice;
use confine::scene::{clipped, Overrides, MAX_PARTICLES};
use std::path::PathBuf;
use std::time::Duration;

/// What the user asked for.
pub enum Request {
    /// `--list-scenes`, `scenes`.
    Scenes,
    /// `bench`.
    Bench(BenchRequest),
    /// `recover`.
    Recover {
        partial: PathBuf,
        save: Option<PathBuf>,
        force: bool,
    },
    /// `reproduce`.
    Reproduce {
        out: PathBuf,
        quick: bool,
        space: bool,
    },
    /// A run of a scene (or, with `--compare`, several).
    Run(Box<RunRequest>),
}

/// `confine bench`, its numbers checked.
pub struct BenchRequest {
    pub sizes: Vec<usize>,
    pub budget: Duration,
    /// Empty: no tree table.
    pub tree_sizes: Vec<usize>,
    /// `--octree-sizes`: the octree in space.
    pub octree_sizes: Vec<usize>,
    pub thetas: Vec<f64>,
    pub leaf_size: usize,
    /// Empty: no law table.
    pub law_sizes: Vec<usize>,
    /// Empty: no fast-summation table.
    pub fast_sizes: Vec<usize>,
    /// Empty: no scaling table.
    pub scaling_sizes: Vec<usize>,
    /// `--scaling-figure`: where the scaling figure goes.
    pub scaling_figure: Option<PathBuf>,
}

/// A run: which scene, changed how, recorded where.
pub struct RunRequest {
    /// `--scene` as given: a name or a path.
    pub scene: String,
    pub overrides: Overrides,
    pub recorder: RecorderOptions,
    pub outputs: Outputs,
    /// Open the viewer at the newest step.
    pub follow: bool,
    pub quiet: bool,
    /// `--compare PARAM=V1,V2,...`, with what its integrator values need.
    pub compare: Option<CompareRequest>,
    /// `--ensemble K`: realisations of the noise.
    pub ensemble: Option<usize>,
}

/// The most realisations `--ensemble` runs: each one is a whole run, and a thousand already
/// put the 95 % band of a mean at ±6 % of one realisation's spread.
pub const MAX_ENSEMBLE: usize = 1000;

/// `--compare`.
pub struct CompareRequest {
    pub spec: String,
    pub penalty_k: f64,
    pub tolerance: f64,
}

/// Where the recording goes.
pub struct Outputs {
    /// `--save FILE.rrd` and whether `--force` lets it replace a file.
    pub save: Option<(PathBuf, bool)>,
    pub connect: Option<String>,
    pub spawn: bool,
    /// `--serve [ADDR:]PORT`.
    pub serve: Option<(String, u16)>,
    /// `--serve-web [ADDR:]PORT`.
    pub serve_web: Option<(String, u16)>,
    /// `--table FILE.arrow` and whether `--force` lets it replace a file.
    pub table: Option<(PathBuf, bool)>,
    pub serve_memory_limit: String,
    /// `--max-recording`, in bytes and as given.
    pub max_recording: (f64, String),
}

impl Outputs {
    /// Whether a live viewer watches (the recording then follows the newest step).
    pub fn live(&self) -> bool {
        self.connect.is_some() || self.spawn || self.serve.is_some() || self.serve_web.is_some()
    }
}

fn parse_serve(flag: &str, arg: &str) -> Result<(String, u16)> {
    let (bind, port) = match arg.rsplit_once(':') {
        Some(("", port)) => ("127.0.0.1".to_string(), port),
        Some((bind, port)) => (bind.trim_matches(['[', ']']).to_string(), port),
        None => ("127.0.0.1".to_string(), arg),
    };
    let port = port.parse::<u16>().with_context(|| {
        format!(
            "{flag} {}: {:?} is not a port number",
            clipped(arg, 100),
            clipped(port, 100)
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
            clipped(text, 100)
        ),
    };
    match number.parse::<f64>() {
        Ok(value) if value.is_finite() && value > 0.0 => Ok(value * scale),
        _ => bail!(
            "--max-recording {}: not a positive size; give e.g. 50GB, 800MB or 2TiB",
            clipped(text, 100)
        ),
    }
}

fn bench(
    sizes: Vec<usize>,
    seconds: f64,
    (tree_sizes, octree_sizes, thetas, leaf_size): (Vec<usize>, Vec<usize>, Vec<f64>, usize),
    (law_sizes, fast_sizes, scaling_sizes): (Vec<usize>, Vec<usize>, Vec<usize>),
    scaling_figure: Option<PathBuf>,
) -> Result<BenchRequest> {
    if scaling_figure.is_some() && scaling_sizes.is_empty() {
        bail!("--scaling-figure draws the scaling table: give its sizes with --scaling-sizes");
    }
    if sizes
        .iter()
        .chain(&law_sizes)
        .chain(&fast_sizes)
        .chain(&scaling_sizes)
        .any(|&n| n < 2)
        || !(seconds.is_finite() && seconds > 0.0)
    {
        bail!("bench needs sizes (--sizes, --law-sizes, --fast-sizes, --scaling-sizes) of at least 2 particles and a positive time budget (--seconds)");
    }
    if let Some(n) = sizes
        .iter()
        .chain(&law_sizes)
        .chain(&fast_sizes)
        .chain(&scaling_sizes)
        .chain(&tree_sizes)
        .chain(&octree_sizes)
        .find(|&&n| n > MAX_PARTICLES)
    {
        bail!("bench sizes (--sizes, --law-sizes, --fast-sizes, --scaling-sizes, --tree-sizes, --octree-sizes) are at most {MAX_PARTICLES} particles, got {n}");
    }
    if !(tree_sizes.is_empty() && octree_sizes.is_empty())
        && (tree_sizes.iter().chain(&octree_sizes).any(|&n| n < 2)
            || thetas.iter().any(|t| !(0.0..1.0).contains(t))
            || leaf_size == 0)
    {
        bail!("bench needs tree and octree sizes of at least 2 particles, opening angles θ in [0, 1) and a leaf size of at least 1");
    }
    Ok(BenchRequest {
        sizes,
        budget: Duration::from_secs_f64(seconds),
        tree_sizes,
        octree_sizes,
        thetas,
        leaf_size,
        law_sizes,
        fast_sizes,
        scaling_sizes,
        scaling_figure,
    })
}

impl Request {
    /// Checks the arguments into a request.
    pub fn from_args(args: Args) -> Result<Request> {
        match args.command {
            Some(Command::Scenes) => return Ok(Request::Scenes),
            _ if args.list_scenes => return Ok(Request::Scenes),
            Some(Command::Bench {
                sizes,
                seconds,
                tree_sizes,
                octree_sizes,
                thetas,
                leaf_size,
                law_sizes,
                fast_sizes,
                scaling_sizes,
                scaling_figure,
            }) => {
                return bench(
                    sizes,
                    seconds,
                    (tree_sizes, octree_sizes, thetas, leaf_size),
                    (law_sizes, fast_sizes, scaling_sizes),
                    scaling_figure,
                )
                .map(Request::Bench)
            }
            Some(Command::Recover { file, save, force }) => {
                return Ok(Request::Recover {
                    partial: file,
                    save,
                    force,
                })
            }
            Some(Command::Reproduce { out, quick, space }) => {
                let folder = if space {
                    "reproduction-space"
                } else {
                    "reproduction"
                };
                return Ok(Request::Reproduce {
                    out: out.unwrap_or_else(|| PathBuf::from(folder)),
                    quick,
                    space,
                });
            }
            None => {}
        }
        if let Some(path) = &args.save {
            if path.extension().is_none_or(|e| e != "rrd") {
                bail!("--save {}: recordings are .rrd files", path.display());
            }
        }
        if let Some(path) = &args.table {
            if path.extension().is_none_or(|e| e != "arrow") {
                bail!(
                    "--table {}: tables are Arrow IPC files, named FILE.arrow",
                    path.display()
                );
            }
            if args.compare.is_some() {
                bail!("--compare records the energy of every run side by side, not particles, so it takes no --table; run the variant you want to analyse on its own with it");
            }
            if args.save.as_ref().is_some_and(|save| save == path) {
                bail!("--save and --table name the same file {}", path.display());
            }
        }
        if args.force && args.save.is_none() && args.table.is_none() {
            bail!("--force replaces an existing --save or --table file, and neither is given");
        }
        if args.compare.is_some() && (args.arrows || !args.track.is_empty()) {
            bail!("--compare records the energy of every run side by side, not particles, so it takes no --track or --arrows; run the variant you want to inspect on its own with them (e.g. --dt 3 --track 17)");
        }
        if let Some(most) = args.display_points {
            if most == 0 {
                bail!("--display-points 0 would show no particle; give the most particles the viewer should show, e.g. --display-points 100000");
            }
            if args.compare.is_some() {
                bail!("--compare records the energy of every run side by side, not particles, so it takes no --display-points");
            }
        }
        let method = args.integrator.as_deref().map(|name| {
            Method::from_name(name, args.penalty_k, args.tolerance)
                .expect("clap admits the integrators' names only")
        });
        if let Some(k) = args.ensemble {
            if !(2..=MAX_ENSEMBLE).contains(&k) {
                bail!("--ensemble {k}: an ensemble has 2 to {MAX_ENSEMBLE} realisations");
            }
            if args.compare.is_some() {
                bail!("--ensemble and --compare both run a scene many times; run the ensemble of each variant on its own");
            }
        }
        let forces = args.forces.as_deref().map(|name| {
            ForcesChoice::from_name(name).expect("clap admits the summations' names only")
        });
        let serve = args
            .serve
            .as_deref()
            .map(|arg| parse_serve("--serve", arg))
            .transpose()?;
        let serve_web = args
            .serve_web
            .as_deref()
            .map(|arg| parse_serve("--serve-web", arg))
            .transpose()?;
        if let (Some((_, stream)), Some((_, page))) = (&serve, &serve_web) {
            if stream == page && *stream != 0 {
                bail!("--serve and --serve-web both ask for port {stream}: the stream and the web page need a port each");
            }
        }
        let outputs = Outputs {
            save: args.save.map(|path| (path, args.force)),
            connect: args.connect,
            spawn: args.spawn,
            serve,
            serve_web,
            table: args.table.map(|path| (path, args.force)),
            serve_memory_limit: args.serve_memory_limit,
            max_recording: (parse_size(&args.max_recording)?, args.max_recording),
        };
        Ok(Request::Run(Box::new(RunRequest {
            scene: args.scene,
            overrides: Overrides {
                n: args.n,
                dt: args.dt,
                t_end: args.t_end,
                seed: args.seed,
                log_every: args.log_every,
                method,
                forces,
                theta: args.theta,
                max_steps: Some(args.max_steps),
                model: None,
                temperature: args.temperature,
            },
            ensemble: args.ensemble,
            recorder: RecorderOptions {
                arrows: args.arrows,
                track: args.track,
                ensemble: args.ensemble.is_some(),
                display_points: args.display_points,
            },
            outputs,
            follow: args.follow,
            quiet: args.quiet,
            compare: args.compare.map(|spec| CompareRequest {
                spec,
                penalty_k: args.penalty_k,
                tolerance: args.tolerance,
            }),
        })))
    }
}
