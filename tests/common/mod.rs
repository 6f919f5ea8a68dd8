//! Helpers shared by the integration tests: running the binary, finding the Rerun 0.36.3 command
//! line tool (installed into `.venv` by `scripts/test`) and reading recordings back with Rerun's
//! own reader.

#![allow(dead_code)]

pub mod flight;
pub mod statistics;

use confine::physics::energy::Energy;
use confine::physics::geometry::Domain;
use confine::physics::integrator::Method;
use confine::physics::interaction::{Drive, Field};
use confine::physics::Vec2;
use confine::physics::{Initial, RunParams, Setup};
use confine::scene::{ColourRule, Colouring, Scene, ViewSettings};
use proptest::test_runner::{FailurePersistence, FileFailurePersistence};
use std::io::BufRead;
use std::net::{TcpListener, TcpStream};
use std::ops::{Deref, DerefMut};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A scene of explicit starting points in `domain`, with `drive` (weight 1) on every particle
/// and positions logged only at the end.
pub fn points_scene(
    name: &str,
    domain: Domain,
    start: Vec<Vec2>,
    drive: Option<Vec2>,
    method: Method,
    dt: f64,
    t_end: f64,
) -> Scene {
    Scene {
        name: name.into(),
        description: String::new(),
        setup: Setup {
            domain,
            energy: Energy::with_fields(
                drive
                    .map(|force| Field::Drive(Drive::constant(force, 1.0)))
                    .into_iter()
                    .collect(),
            ),
            run: RunParams {
                n: start.len(),
                dt,
                t_end,
                seed: 0,
                log_every: u64::MAX,
                method,
                max_steps: confine::physics::DEFAULT_MAX_STEPS,
            },
            initial: Initial::Points(start),
            noise: confine::physics::noise::Noise::off(),
        },
        colours: Colouring::Rule(ColourRule::Above { height: 0.0 }),
        view: ViewSettings {
            point_radius: 0.01,
            wall_x_range: (-1.0, 1.0),
        },
    }
}

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn venv_bin(tool: &str) -> PathBuf {
    let venv = std::env::var_os("CONFINE_RERUN_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join(".venv"));
    let path = venv.join("bin").join(tool);
    assert!(
        path.is_file(),
        "{} is missing: run `scripts/test`, which installs rerun-sdk==0.36.3 into .venv \
         (or point CONFINE_RERUN_VENV at a virtualenv that has it)",
        path.display()
    );
    path
}

/// The `rerun` command line tool of rerun-sdk 0.36.3.
pub fn rerun_cli() -> PathBuf {
    venv_bin("rerun")
}

pub fn python() -> PathBuf {
    venv_bin("python")
}

/// A fresh, empty folder for one test, removed when the guard is dropped: when the test ends,
/// passed or failed.
pub fn scratch(name: &str) -> Scratch {
    let dir = std::env::temp_dir()
        .join("confine-tests")
        .join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

/// A test's folder (see [`scratch`]): a `Path`, removed with everything in it on drop.
#[derive(Debug)]
pub struct Scratch(PathBuf);

impl Deref for Scratch {
    type Target = Path;

    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<std::ffi::OsStr> for Scratch {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.as_os_str()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        // Whatever is still mounted or open inside goes with the rest once it is released.
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A child process that ends with its guard: on drop it is killed, with the process group it
/// leads where the test started it in one, and waited for, so that a failed assertion leaves no
/// process behind.
#[derive(Debug)]
pub struct Running {
    child: Option<Child>,
    group: bool,
}

impl Running {
    /// Guards `child`.
    pub fn new(child: Child) -> Running {
        Running {
            child: Some(child),
            group: false,
        }
    }

    /// Guards `child`, started with `process_group(0)`: its whole group is killed on drop.
    pub fn group_leader(child: Child) -> Running {
        Running {
            child: Some(child),
            group: true,
        }
    }

    /// [`Child::wait_with_output`]: waits for the exit, collecting the piped output.
    pub fn wait_with_output(mut self) -> std::io::Result<Output> {
        self.child
            .take()
            .expect("a guarded child")
            .wait_with_output()
    }
}

impl Deref for Running {
    type Target = Child;

    fn deref(&self) -> &Child {
        self.child.as_ref().expect("a guarded child")
    }
}

impl DerefMut for Running {
    fn deref_mut(&mut self) -> &mut Child {
        self.child.as_mut().expect("a guarded child")
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        let Some(mut child) = self.child.take() else {
            return;
        };
        if self.group {
            // The group may be gone already; then there is nothing to end.
            let _ = Command::new("kill")
                .args(["-KILL", "--", &format!("-{}", child.id())])
                .stderr(Stdio::null())
                .status();
        }
        if matches!(child.try_wait(), Ok(None)) {
            let _ = child.kill();
        }
        let _ = child.wait();
    }
}

/// Where a property test keeps the failing cases it finds: `tests/proptest-regressions/NAME`,
/// committed, so that a case that failed once is tried first on every later run.
pub fn persisted_failures(name: &str) -> Option<Box<dyn FailurePersistence>> {
    let path = repo().join("tests/proptest-regressions").join(name);
    let path: &'static str = Box::leak(path.to_str().unwrap().to_owned().into_boxed_str());
    Some(Box::new(FileFailurePersistence::Direct(path)))
}

pub fn confine(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_confine"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the confine binary runs")
}

pub fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

/// Runs the binary and insists that it succeeded.
pub fn confine_ok(args: &[&str], cwd: &Path) -> String {
    let output = confine(args, cwd);
    assert!(
        output.status.success(),
        "confine {args:?} failed:\n{}",
        text(&output)
    );
    text(&output)
}

/// `rerun rrd verify FILE`: the file loads and is well formed.
pub fn assert_verifies(path: &Path) {
    let output = Command::new(rerun_cli())
        .args(["rrd", "verify"])
        .arg(path)
        .output()
        .expect("rerun runs");
    assert!(
        output.status.success(),
        "rerun rrd verify {} failed:\n{}",
        path.display(),
        text(&output)
    );
}

/// What `tests/support/read_rrd.py` found in a recording.
pub fn read_recording(path: &Path) -> serde_json::Value {
    let output = Command::new(python())
        .arg(repo().join("tests/support/read_rrd.py"))
        .arg(path)
        .output()
        .expect("python runs");
    assert!(
        output.status.success(),
        "reading {} failed:\n{}",
        path.display(),
        text(&output)
    );
    serde_json::from_slice(&output.stdout).expect("the reader prints JSON")
}

/// Positions of every logged frame, as (step, points).
pub fn frames(recording: &serde_json::Value) -> Vec<(u64, Vec<[f64; 2]>)> {
    logged_points(recording, "frames", 2)
        .into_iter()
        .map(|(step, points)| (step, points.into_iter().map(|p| [p[0], p[1]]).collect()))
        .collect()
}

/// The points the reader lists under `key` ("frames", "frames3d", "slab"), `dimension`
/// coordinates each, as (step, points).
pub fn logged_points(
    recording: &serde_json::Value,
    key: &str,
    dimension: usize,
) -> Vec<(u64, Vec<Vec<f64>>)> {
    recording[key]
        .as_array()
        .unwrap()
        .iter()
        .map(|frame| {
            let points = frame["positions"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| (0..dimension).map(|k| p[k].as_f64().unwrap()).collect())
                .collect();
            (frame["step"].as_u64().unwrap(), points)
        })
        .collect()
}

/// A scalar series as (step, value).
pub fn series(recording: &serde_json::Value, entity: &str) -> Vec<(u64, f64)> {
    timed_series(recording, entity)
        .into_iter()
        .map(|(step, value)| {
            assert_eq!(step.fract(), 0.0, "{entity} is not keyed by step");
            (step as u64, value)
        })
        .collect()
}

/// A scalar series keyed by time, as (time, value): comparisons, whose runs step differently.
pub fn timed_series(recording: &serde_json::Value, entity: &str) -> Vec<(f64, f64)> {
    recording["series"][entity]
        .as_array()
        .unwrap_or_else(|| panic!("no series {entity}"))
        .iter()
        .map(|row| (row[0].as_f64().unwrap(), row[1].as_f64().unwrap()))
        .collect()
}

pub fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A `rerun` process that accepts SDK connections and saves what arrives.
pub struct Listener {
    pub child: Running,
}

impl Listener {
    /// A `rerun` with `args` in front of `--save FILE`, in its own process group: `.venv/bin/rerun`
    /// is a wrapper that runs the real viewer as a child, and a viewer that goes away must take
    /// both with it.
    fn spawn(args: &[&str], save: &std::path::Path) -> Listener {
        let child = Command::new(rerun_cli())
            .args(args)
            .arg("--save")
            .arg(save)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .process_group(0)
            .spawn()
            .expect("rerun starts");
        Listener {
            child: Running::group_leader(child),
        }
    }

    pub fn start(port: u16, save: &std::path::Path) -> Listener {
        let listener = Listener::spawn(&["--bind", "127.0.0.1", "--port", &port.to_string()], save);
        // Wait for the condition "the port accepts connections", with a deadline.
        let deadline = Instant::now() + Duration::from_secs(60);
        while TcpStream::connect(("127.0.0.1", port)).is_err() {
            assert!(Instant::now() < deadline, "rerun never listened on {port}");
            std::thread::sleep(Duration::from_millis(50));
        }
        listener
    }

    /// A `rerun` that connects to the server at `url` and saves what it receives (the gRPC
    /// server it also hosts gets a free port, not the shared default).
    pub fn client(url: &str, save: &std::path::Path) -> Listener {
        let port = free_port().to_string();
        Listener::spawn(&[url, "--bind", "127.0.0.1", "--port", &port], save)
    }

    /// Stops the listener with SIGINT so it closes its file, and waits for it to exit.
    pub fn stop(mut self) {
        let _ = Command::new("kill")
            .args(["-INT", &self.child.id().to_string()])
            .status();
        let _ = self.child.wait();
    }

    /// Sends `signal` to the viewer and its wrapper: KILL for a viewer that dies, STOP for one
    /// that stops responding.
    pub fn signal(&self, signal: &str) {
        let status = Command::new("kill")
            .args([
                &format!("-{signal}"),
                "--",
                &format!("-{}", self.child.id()),
            ])
            .status()
            .unwrap();
        assert!(status.success(), "kill -{signal} failed");
    }
}

/// Starts the binary with piped output; its stderr lines arrive with the time they were read.
pub fn spawn_confine(
    args: &[String],
    cwd: &std::path::Path,
) -> (Running, mpsc::Receiver<(Instant, String)>) {
    let mut command = Command::new(env!("CARGO_BIN_EXE_confine"));
    command.args(args).current_dir(cwd);
    spawn_command(command)
}

/// Starts `command` with piped output; its stderr lines arrive with the time they were read. The
/// process ends when the guard is dropped.
pub fn spawn_command(mut command: Command) -> (Running, mpsc::Receiver<(Instant, String)>) {
    let mut child = Running::new(
        command
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let stderr = child.stderr.take().unwrap();
    let (lines, received) = mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(stderr)
            .lines()
            .map_while(Result::ok)
        {
            let _ = lines.send((Instant::now(), line));
        }
    });
    (child, received)
}

/// Waits for the condition "the child exited", polling, with a deadline.
pub fn wait_for_exit(child: &mut Child, limit: Duration) -> ExitStatus {
    let deadline = Instant::now() + limit;
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("confine did not exit within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Waits for the condition "the file has grown to `bytes`" (a run under way, a viewer that has
/// received data), with a deadline.
pub fn wait_for_growth(path: &Path, bytes: u64) {
    let deadline = Instant::now() + Duration::from_secs(120);
    while std::fs::metadata(path).map_or(0, |m| m.len()) < bytes {
        assert!(
            Instant::now() < deadline,
            "{} never reached {bytes} bytes",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A small valid scene; the bad-input cases break one thing in it at a time. Line numbers
/// matter: `dt` is on line 4, `n` on line 3.
pub const DISK: &str = r#"description = "unit disk"
[run]
n = 20
dt = 0.5
t_end = 2.0
[[boundary]]
shape = "circle"
center = [0.0, 0.0]
radius = 1.0
[initial]
kind = "uniform"
region = { shape = "disk", center = [0.0, 0.0], radius = 1.0 }
separation = 0.05
[colour]
rule = "disk"
center = [0.0, 0.0]
radius = 0.5
"#;

/// `DISK` with `n` particles, its boundary and initial data replaced.
pub fn disk_with(boundary: &str, initial: &str, n: usize) -> String {
    let head = DISK
        .split("[[boundary]]")
        .next()
        .unwrap()
        .replace("n = 20", &format!("n = {n}"));
    let colour = &DISK[DISK.find("[colour]").unwrap()..];
    format!("{head}{boundary}\n{initial}\n{colour}")
}

/// A run that takes about half a minute: long enough to be interrupted or killed mid-way.
pub fn long_run(extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = [
        "--scene",
        "circle-case1",
        "--n",
        "600",
        "--t-end",
        "3000",
        "--log-every",
        "5",
        "--quiet",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

/// One `error:` line naming what is wrong, exit status 1, no panic and no recording.
pub fn refused(dir: &Path, args: &[&str], expected: &[&str]) {
    let file = dir.join("refused.rrd");
    let mut all = args.to_vec();
    all.extend(["--quiet", "--save", file.to_str().unwrap()]);
    let output = confine(&all, dir);
    let message = text(&output);
    assert_eq!(output.status.code(), Some(1), "{args:?}: {message}");
    assert!(message.starts_with("error: "), "{args:?}: {message}");
    assert_eq!(message.matches("error:").count(), 1, "{args:?}: {message}");
    assert!(!message.contains("panicked"), "{args:?}: {message}");
    for words in expected {
        assert!(
            message.contains(words),
            "{args:?}: no {words:?} in {message}"
        );
    }
    assert!(!file.exists(), "{args:?} wrote a recording");
}
