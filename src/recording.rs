//! Rerun output: the observer that turns a run into a recording, the blueprint it opens with,
//! and the sinks (file, live viewer, spawned viewer, served stream). This is the only module that
//! knows about Rerun; the physics reports to it through [`Observer`].

use crate::contact::{ContactState, EventKind, DETACH_ANGLE_WARNING_DEGREES};
use crate::geometry::Domain;
use crate::observer::{Frame, Observer, ObserverError, RunInfo, Summary};
use crate::recording_file::{self, FileError, Placed, ProgressEntities, RecordingFile};
use crate::scene::Scene;
use crate::scene::{BLUE, RED};
use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial2DView,
    TextLogView, TimePanel, TimeSeriesView, Vertical,
};
use rerun::log::{ChunkBatcherConfig, LogMsg};
use rerun::sink::{GrpcSink, GrpcSinkConnectionState, LogSink, SinkFlushError};
use rerun::{RecordingStream, RecordingStreamBuilder};
use std::net::{SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

pub const APP_ID: &str = "confine";
pub const DEFAULT_CONNECT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// Entity paths, shared with the tests that read recordings back.
pub mod paths {
    /// Origin of the 2D view.
    pub const WORLD: &str = "world";
    /// The plane of Ω with x₂ pointing up (the 2D view itself draws y downwards, like images).
    pub const DOMAIN: &str = "world/domain";
    pub const BOUNDARY: &str = "world/domain/boundary";
    pub const PARTICLES: &str = "world/domain/particles";
    /// Halos behind the particles on ∂Ω, coloured by contact state.
    pub const CONTACTS: &str = "world/domain/contacts";
    pub const ENERGY: &str = "energy";
    pub const ON_BOUNDARY: &str = "contacts/on_boundary";
    pub const ATTACHED: &str = "contacts/attached";
    pub const DETACHED: &str = "contacts/detached";
    /// Largest F·ν among sliding particles: how hard the walls push back.
    pub const MAX_PUSH: &str = "diagnostics/max_push";
    /// Distance of the closest pair.
    pub const CLOSEST: &str = "diagnostics/closest_distance";
    /// Largest displacement in the last step over the closest distance: near 1, the explicit
    /// step no longer resolves the closest pair and a blow-up is near.
    pub const STEP_OVER_CLOSEST: &str = "diagnostics/step_over_closest_distance";
    /// The step size that led to this step (the adaptive integrator's accepted Δt).
    pub const DT: &str = "diagnostics/dt";
    /// Attempts the adaptive integrator rejected before the step.
    pub const REJECTED: &str = "diagnostics/rejected_steps";
    /// E(step) − E(step − 1).
    pub const ENERGY_CHANGE: &str = "diagnostics/energy_change";
    /// Attach and detach events, energy rises: one line each.
    pub const EVENTS: &str = "events";
    /// `--compare`: one energy series per run, and one summary line per run.
    pub const COMPARE: &str = "compare";
    pub const COMPARE_LOG: &str = "compare_runs";
    /// `--arrows`: the force F and the projected velocity P(x, F) near the wall.
    pub const FORCE_ARROWS: &str = "world/domain/arrows/force";
    pub const VELOCITY_ARROWS: &str = "world/domain/arrows/velocity";
    /// `--track`: trajectories (`world/domain/tracks/<id>`) and per-step scalars
    /// (`tracks/<id>/distance_to_wall`, `tracks/<id>/f_dot_nu`).
    pub const TRACKS: &str = "world/domain/tracks";
    pub const TRACKS_SERIES: &str = "tracks";
}

/// Where a recording goes.
#[derive(Debug, Clone, PartialEq)]
pub enum SinkSpec {
    /// Write an .rrd file; an existing file is an error unless `replace` is set.
    Save { path: PathBuf, replace: bool },
    /// Stream to a viewer or server at this `rerun+http://HOST:PORT/proxy` URL.
    Connect(String),
    /// Start a local viewer and stream to it.
    Spawn,
    /// Let viewers connect to this process; `memory_limit` bounds what is kept for late joiners.
    Serve {
        bind: String,
        port: u16,
        memory_limit: String,
    },
}

#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    #[error("{url} is not a Rerun proxy URL ({reason}); expected e.g. {DEFAULT_CONNECT_URL}")]
    BadUrl { url: String, reason: String },
    #[error("no Rerun viewer or server is listening at {url} ({reason}); start one with `rerun --port {port}`, or use --save FILE.rrd")]
    NoListener {
        url: String,
        port: u16,
        reason: String,
    },
    #[error(transparent)]
    File(#[from] FileError),
    #[error("writing the recording to {path} failed: {reason}")]
    FileFailed { path: String, reason: String },
    #[error("the Rerun viewer at {url} went away mid-run ({reason}), and nothing else records this run, so it stops here; add --save FILE.rrd to keep a copy while streaming")]
    ViewerLost { url: String, reason: String },
    #[error("cannot serve on {addr}: {reason}")]
    Serve { addr: String, reason: String },
    #[error("invalid --serve-memory-limit {limit:?}: {reason}")]
    MemoryLimit { limit: String, reason: String },
    #[error("cannot start a Rerun viewer: {0} (is `rerun` on PATH? It comes with `pip install rerun-sdk==0.36.3`)")]
    Spawn(String),
    #[error("the Rerun viewer started by --spawn {0}")]
    SpawnedViewerFailed(String),
    #[error("Rerun: {0}")]
    Rerun(#[from] rerun::RecordingStreamError),
}

/// Splits `rerun+http://HOST:PORT/proxy` into its socket address.
fn proxy_address(url: &str) -> Result<(String, u16), RecordingError> {
    let bad = |reason: &str| RecordingError::BadUrl {
        url: url.to_string(),
        reason: reason.to_string(),
    };
    let rest = ["rerun+http://", "rerun+https://", "rerun://", "http://"]
        .iter()
        .find_map(|scheme| url.strip_prefix(scheme))
        .ok_or_else(|| bad("it must start with rerun+http://"))?;
    let (authority, path) = rest.split_once('/').unwrap_or((rest, ""));
    if path.trim_end_matches('/') != "proxy" {
        return Err(bad("it must end in /proxy"));
    }
    let (host, port) = authority
        .rsplit_once(':')
        .ok_or_else(|| bad("it must name a port"))?;
    let port = port
        .parse::<u16>()
        .map_err(|_| bad("the port is not a number"))?;
    Ok((host.trim_matches(['[', ']']).to_string(), port))
}

/// Fails fast, with a clear message, when nothing accepts connections at the URL: the gRPC sink
/// itself would keep retrying in the background and silently drop the data.
pub fn check_listener(url: &str, timeout: Duration) -> Result<(), RecordingError> {
    let (host, port) = proxy_address(url)?;
    let no_listener = |reason: String| RecordingError::NoListener {
        url: url.to_string(),
        port,
        reason,
    };
    let addrs: Vec<SocketAddr> = (host.as_str(), port)
        .to_socket_addrs()
        .map_err(|e| no_listener(format!("cannot resolve {host}: {e}")))?
        .collect();
    let mut last_error = format!("{host} has no address");
    for addr in addrs {
        match TcpStream::connect_timeout(&addr, timeout) {
            Ok(_) => return Ok(()),
            Err(e) => last_error = e.to_string(),
        }
    }
    Err(no_listener(last_error))
}

fn grpc_sink(url: &str) -> Result<Connection, RecordingError> {
    check_listener(url, Duration::from_secs(3))?;
    let uri = url
        .parse::<rerun::external::re_uri::ProxyUri>()
        .map_err(|e| RecordingError::BadUrl {
            url: url.to_string(),
            reason: e.to_string(),
        })?;
    Ok(Connection::open(url, GrpcSink::new(uri)))
}

/// How long the end of a run waits for a live viewer to take the last data before giving up on it.
const EXIT_FLUSH_TIMEOUT: Duration = Duration::from_secs(10);

/// A viewer that takes none of the data for this long is treated as gone: it stopped responding
/// (a suspended or overloaded process, a network that drops packets silently) and the run would
/// otherwise wait for it for ever.
const STALL_TIMEOUT: Duration = Duration::from_secs(10);

/// Why a viewer that took nothing for `time` counts as gone.
fn stalled_for(time: Duration) -> String {
    format!("it took no data for {} s", time.as_secs())
}

/// Messages queued for a viewer beyond those the gRPC client itself buffers.
const QUEUE_LENGTH: usize = 256;

enum Forward {
    Message(LogMsg),
    /// The recording is closing: everything has been flushed.
    Close,
    Flush {
        timeout: Duration,
        done: crossbeam_channel::Sender<Result<(), SinkFlushError>>,
    },
}

/// A live stream to a viewer or server (`--connect`, `--spawn`). The gRPC client behind it gives
/// up on a severed connection without telling anyone and drops the data, and blocks the run for
/// ever on a viewer that stopped responding; this handle lets the run notice either at its next
/// step and say so.
#[derive(Clone)]
pub struct Connection(Arc<ConnectionState>);

struct ConnectionState {
    url: String,
    sink: Arc<GrpcSink>,
    /// To the thread that hands messages to the gRPC client, which may block.
    queue: crossbeam_channel::Sender<Forward>,
    forwarder: std::sync::Mutex<Option<std::thread::JoinHandle<()>>>,
    /// Why the stream ended, once it has.
    lost: OnceLock<String>,
    /// Whether the loss has been reported to the user (it is reported once).
    reported: AtomicBool,
}

impl Connection {
    fn open(url: &str, sink: GrpcSink) -> Connection {
        let sink = Arc::new(sink);
        let (queue, messages) = crossbeam_channel::bounded(QUEUE_LENGTH);
        let forwarded = Arc::clone(&sink);
        let forwarder = std::thread::Builder::new()
            .name("viewer-forwarder".to_string())
            .spawn(move || {
                for command in messages {
                    match command {
                        Forward::Message(msg) => forwarded.send(msg),
                        Forward::Flush { timeout, done } => {
                            let _ = done.send(forwarded.flush_blocking(timeout));
                        }
                        Forward::Close => break,
                    }
                }
            })
            .ok();
        Connection(Arc::new(ConnectionState {
            url: url.to_string(),
            sink,
            queue,
            forwarder: std::sync::Mutex::new(forwarder),
            lost: OnceLock::new(),
            reported: AtomicBool::new(false),
        }))
    }

    pub fn url(&self) -> &str {
        &self.0.url
    }

    /// Why the stream to the viewer ended, if it has: the gRPC client's own account, or how
    /// long the viewer has taken no data.
    pub fn lost(&self) -> Option<&str> {
        if self.0.lost.get().is_none() {
            if let GrpcSinkConnectionState::Disconnected(result) = self.0.sink.status() {
                self.mark_lost(match result {
                    Ok(()) => "it closed the connection".to_string(),
                    Err(failure) => format!("the connection broke: {failure}"),
                });
            }
        }
        self.0.lost.get().map(String::as_str)
    }

    fn mark_lost(&self, reason: String) {
        // Only the first reason counts: later ones are consequences of it.
        let _ = self.0.lost.set(reason);
    }

    /// Queues a command for the forwarder; a queue that stays full for `within` means the viewer
    /// stalled.
    fn forward(&self, command: Forward, within: Duration) -> bool {
        match self.0.queue.send_timeout(command, within) {
            Ok(()) => true,
            Err(crossbeam_channel::SendTimeoutError::Timeout(_)) => {
                self.mark_lost(stalled_for(within));
                false
            }
            Err(crossbeam_channel::SendTimeoutError::Disconnected(_)) => {
                self.mark_lost("the stream to it stopped".to_string());
                false
            }
        }
    }

    /// Waits until the viewer has taken everything sent so far, `timeout` at most in all: a
    /// viewer that has not by then is lost. The gRPC client buffers more than the queue holds, so
    /// a viewer that stalls near the end of a short run is only noticed here.
    fn flush(&self, timeout: Duration) {
        if self.lost().is_some() {
            return;
        }
        let deadline = Instant::now() + timeout;
        let (done, result) = crossbeam_channel::bounded(1);
        if !self.forward(Forward::Flush { timeout, done }, timeout) {
            return;
        }
        // The forwarder may be stuck in a send to a stalled viewer and never get to the flush.
        match result.recv_timeout(deadline.saturating_duration_since(Instant::now())) {
            Ok(Ok(())) => {}
            Ok(Err(SinkFlushError::Failed { message })) => self.mark_lost(message),
            Ok(Err(SinkFlushError::Timeout)) | Err(_) => self.mark_lost(stalled_for(timeout)),
        }
    }
}

/// The [`LogSink`] of a [`Connection`]: forwards while the viewer is there, and drops the data
/// once it has gone (the watch reports that at the next step).
struct ConnectionSink(Connection);

impl LogSink for ConnectionSink {
    fn send(&self, msg: LogMsg) {
        if self.0.lost().is_none() {
            self.0.forward(Forward::Message(msg), STALL_TIMEOUT);
        }
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        // A failed flush means the viewer is gone or stopped taking data; the watch decides
        // whether the run can go on without it, so the other sinks' flushes are not failed.
        // Bounded by the exit limit, so that it ends before the recording's own flush gives up.
        self.0.flush(timeout.min(EXIT_FLUSH_TIMEOUT));
        Ok(())
    }

    fn default_batcher_config(&self) -> ChunkBatcherConfig {
        self.0 .0.sink.default_batcher_config()
    }
}

impl Drop for ConnectionSink {
    fn drop(&mut self) {
        // The gRPC client's own drop waits without a time limit for the viewer to take what is
        // left: a viewer that stopped responding would keep the process from ever exiting. So
        // flush with a limit first; if the viewer is gone, leak the connection (its threads end
        // with the process) instead of dropping the client.
        self.0.flush(EXIT_FLUSH_TIMEOUT);
        if self.0.lost().is_some() {
            std::mem::forget(self.0.clone());
            return;
        }
        // Healthy: stop the forwarder, so that the last handle drops the client, which waits
        // until the viewer has confirmed everything.
        if self.0.forward(Forward::Close, STALL_TIMEOUT) {
            let forwarder = self.0 .0.forwarder.lock().ok().and_then(|mut f| f.take());
            if let Some(forwarder) = forwarder {
                let _ = forwarder.join();
            }
        }
    }
}

/// The live connections of a recording, and what else records it: a viewer that goes away is
/// reported once, and the run goes on as long as some sink still takes the data.
#[derive(Clone, Default)]
pub struct ConnectionWatch {
    connections: Vec<Connection>,
    /// The sinks that cannot go away mid-run (files, a served stream), by name.
    lasting: Vec<String>,
    /// Files, whose writing can fail (a full disk): then the run stops.
    files: Vec<RecordingFile>,
}

impl ConnectionWatch {
    /// A warning for every connection lost since the last check; an error when the lost one was
    /// the last sink that recorded the run, or when writing a file failed.
    pub fn check(&self) -> Result<Vec<String>, RecordingError> {
        for file in &self.files {
            if let Some(failure) = file.failure() {
                return Err(RecordingError::FileFailed {
                    path: file.partial().display().to_string(),
                    reason: failure.reason,
                });
            }
        }
        let mut warnings = Vec::new();
        for connection in &self.connections {
            let Some(reason) = connection.lost() else {
                continue;
            };
            if connection.0.reported.swap(true, Ordering::SeqCst) {
                continue;
            }
            let remaining: Vec<String> = self
                .lasting
                .iter()
                .cloned()
                .chain(
                    self.connections
                        .iter()
                        .filter(|c| c.lost().is_none())
                        .map(|c| c.url().to_string()),
                )
                .collect();
            if remaining.is_empty() {
                return Err(RecordingError::ViewerLost {
                    url: connection.url().to_string(),
                    reason: reason.to_string(),
                });
            }
            warnings.push(format!(
                "the Rerun viewer at {} went away mid-run ({reason}); the run goes on and keeps recording to {}",
                connection.url(),
                remaining.join(", ")
            ));
        }
        Ok(warnings)
    }
}

/// Receives the warnings of a recorder (the command line prints them).
pub type WarningSink = Box<dyn FnMut(&str)>;

/// What a recorder needs to notice a viewer that went away: the watch and where to warn.
struct Watcher {
    watch: ConnectionWatch,
    warn: WarningSink,
}

impl Watcher {
    fn none() -> Watcher {
        Watcher {
            watch: ConnectionWatch::default(),
            warn: Box::new(|_| {}),
        }
    }

    /// Warns about every newly lost viewer, in the terminal and in the recording's `log` entity;
    /// an error when nothing records the run any more.
    fn check(&mut self, rec: &RecordingStream, log: &str, step: u64) -> Result<(), ObserverError> {
        for warning in self.watch.check()? {
            (self.warn)(&warning);
            rec.log(
                log,
                &rerun::TextLog::new(format!("step {step}: {warning}"))
                    .with_level(rerun::TextLogLevel::WARN),
            )?;
        }
        Ok(())
    }
}

/// How long `--spawn` waits for the viewer it started to listen: a cold start of the viewer
/// (loading its libraries, a software renderer) takes seconds.
const SPAWN_DEADLINE: Duration = Duration::from_secs(60);

/// A viewer this process started, stopped again when the run cannot start after all.
struct SpawnedViewer {
    pid: Option<u32>,
}

impl SpawnedViewer {
    fn stop(&self) {
        if let Some(pid) = self.pid {
            // The viewer runs in a session of its own, so its process group is its pid; the
            // group takes the launcher and the viewer it started.
            // SAFETY: kill takes plain integers; a group that has exited already is harmless.
            unsafe {
                libc::kill(-(pid as libc::pid_t), libc::SIGTERM);
            }
        }
    }

    /// `Some(status)` once the launched process has exited.
    fn exit_status(&self) -> Option<i32> {
        let pid = self.pid? as libc::pid_t;
        let mut status = 0;
        // SAFETY: waitpid on our own child with a valid pointer to a local.
        let reaped = unsafe { libc::waitpid(pid, &mut status, libc::WNOHANG) };
        (reaped == pid).then(|| {
            if libc::WIFEXITED(status) {
                libc::WEXITSTATUS(status)
            } else {
                128 + libc::WTERMSIG(status)
            }
        })
    }
}

/// Starts a local viewer and waits, up to [`SPAWN_DEADLINE`], until it listens; a viewer that
/// fails on the way is stopped and reported.
fn spawn_viewer() -> Result<(String, SpawnedViewer), RecordingError> {
    let spawned = rerun::spawn(&rerun::SpawnOptions::default())
        .map_err(|e| RecordingError::Spawn(e.to_string()))?;
    let viewer = SpawnedViewer {
        pid: spawned.child_pid,
    };
    let url = format!("rerun+http://127.0.0.1:{}/proxy", spawned.port);
    let address = SocketAddr::from(([127, 0, 0, 1], spawned.port));
    let deadline = Instant::now() + SPAWN_DEADLINE;
    let mut exited_cleanly = false;
    loop {
        if TcpStream::connect_timeout(&address, Duration::from_secs(1)).is_ok() {
            return Ok((url, viewer));
        }
        match viewer.exit_status() {
            // A launcher may hand over to the viewer and exit; the port tells when it is up.
            Some(0) => exited_cleanly = true,
            Some(status) => {
                viewer.stop();
                return Err(RecordingError::SpawnedViewerFailed(format!(
                    "exited with status {status} before it listened on port {} (its own messages are above)",
                    spawned.port
                )));
            }
            None => {}
        }
        if Instant::now() >= deadline {
            viewer.stop();
            return Err(RecordingError::SpawnedViewerFailed(format!(
                "did not listen on port {} within {} s{}; it was stopped",
                spawned.port,
                SPAWN_DEADLINE.as_secs(),
                if exited_cleanly {
                    " (its launcher exited)"
                } else {
                    ""
                }
            )));
        }
        // Polling for the condition "the viewer accepts connections"; it has no other signal.
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// The address a `--serve` server binds, with port 0 replaced by a free port so that the URL
/// printed for viewers names the real one.
fn serve_address(bind: &str, port: u16) -> Result<(String, u16), RecordingError> {
    let addr = format!("{bind}:{port}");
    let serve_error = |reason: String| RecordingError::Serve {
        addr: addr.clone(),
        reason,
    };
    // The server binds on its own thread and would only log a failure; binding once here
    // reports a taken port or a bad address to the user instead.
    let probe = TcpListener::bind(&addr).map_err(|e| serve_error(e.to_string()))?;
    let bound = probe
        .local_addr()
        .map_err(|e| serve_error(e.to_string()))?
        .port();
    Ok((bind.to_string(), bound))
}

/// About how many bytes a run's recording takes (measured on the shipped scenes: about 350 bytes
/// of series per step, and per logged frame 400 bytes and 12 per particle; arrows and tracks on
/// top). Compressed positions leave no room for doing much better than this in advance.
pub fn estimated_bytes(steps: u64, log_every: u64, n: usize, options: &RecorderOptions) -> f64 {
    let steps = steps as f64;
    let frames = steps / log_every as f64 + 1.0;
    let per_frame_particle = 12.0 + if options.arrows { 16.0 } else { 0.0 };
    let per_step = 350.0 + 150.0 * options.track.len() as f64;
    50e3 + steps * per_step + frames * (400.0 + n as f64 * per_frame_particle)
}

/// What tells how far a single run's recording got: the energy (every step) and the positions.
pub fn run_progress() -> ProgressEntities {
    ProgressEntities {
        every_step: Some(paths::ENERGY.to_string()),
        positions: Some(paths::PARTICLES.to_string()),
    }
}

/// A recording stream and everything it writes to.
pub struct Output {
    pub rec: RecordingStream,
    /// The live connections and files, for the recorder to check every step.
    pub watch: ConnectionWatch,
    pub files: Vec<RecordingFile>,
    /// The URL viewers connect to, with `--serve`.
    pub serving: Option<String>,
}

impl Output {
    /// Flushes the stream and finishes every file (footer, rename into place). The stream stays
    /// open for live sinks (a served stream keeps serving).
    pub fn finish_files(&self) -> Vec<Result<Placed, FileError>> {
        // A flush that times out concerns a live viewer (files are written as messages arrive),
        // and the connection watch reports that viewer itself.
        let _ = self.rec.flush_with_timeout(Duration::from_secs(20));
        self.files.iter().map(RecordingFile::finish).collect()
    }
}

/// Opens a recording stream writing to every sink in `sinks`, with the given blueprint. Every
/// sink is checked before any file is created: nothing is touched when a viewer is not there, a
/// port is taken, or a file may not be written.
pub fn open(
    recording_name: &str,
    sinks: &[SinkSpec],
    blueprint: Blueprint,
    progress: ProgressEntities,
) -> Result<Output, RecordingError> {
    for sink in sinks {
        if let SinkSpec::Save { path, replace } = sink {
            recording_file::check(path, *replace)?;
        }
    }
    let mut boxed: Vec<Box<dyn LogSink>> = Vec::with_capacity(sinks.len());
    let mut watch = ConnectionWatch::default();
    let mut serving = None;
    let mut spawned: Option<SpawnedViewer> = None;
    let connect = |url: &str,
                   boxed: &mut Vec<Box<dyn LogSink>>,
                   watch: &mut ConnectionWatch|
     -> Result<(), RecordingError> {
        let connection = grpc_sink(url)?;
        watch.connections.push(connection.clone());
        boxed.push(Box::new(ConnectionSink(connection)));
        Ok(())
    };
    let live = (|| -> Result<(), RecordingError> {
        for sink in sinks {
            match sink {
                SinkSpec::Save { .. } => {}
                SinkSpec::Connect(url) => connect(url, &mut boxed, &mut watch)?,
                SinkSpec::Spawn => {
                    let (url, viewer) = spawn_viewer()?;
                    spawned = Some(viewer);
                    connect(&url, &mut boxed, &mut watch)?;
                }
                SinkSpec::Serve {
                    bind,
                    port,
                    memory_limit,
                } => {
                    let (bind, port) = serve_address(bind, *port)?;
                    let addr = format!("{bind}:{port}");
                    let memory_limit =
                        rerun::MemoryLimit::parse(memory_limit).map_err(|reason| {
                            RecordingError::MemoryLimit {
                                limit: memory_limit.clone(),
                                reason,
                            }
                        })?;
                    let options = rerun::ServerOptions {
                        memory_limit,
                        ..Default::default()
                    };
                    let server = rerun::grpc_server::GrpcServerSink::new(&bind, port, options)
                        .map_err(|e| RecordingError::Serve {
                            addr: addr.clone(),
                            reason: e.to_string(),
                        })?;
                    boxed.push(Box::new(server));
                    let url = format!("rerun+http://{addr}/proxy");
                    watch.lasting.push(format!("the served stream at {url}"));
                    serving = Some(url);
                }
            }
        }
        Ok(())
    })();
    let stop_viewer = |error: RecordingError| {
        if let Some(viewer) = &spawned {
            viewer.stop();
        }
        error
    };
    live.map_err(stop_viewer)?;
    let mut files = Vec::new();
    for sink in sinks {
        if let SinkSpec::Save { path, replace } = sink {
            match RecordingFile::create(path, *replace, progress.clone()) {
                Ok(file) => {
                    boxed.push(file.sink());
                    watch.lasting.push(path.display().to_string());
                    watch.files.push(file.clone());
                    files.push(file);
                }
                Err(error) => {
                    files.into_iter().for_each(RecordingFile::discard);
                    return Err(stop_viewer(error.into()));
                }
            }
        }
    }
    let rec = match RecordingStreamBuilder::new(APP_ID)
        .recording_name(recording_name)
        .with_blueprint(blueprint)
        .set_sinks(boxed)
    {
        Ok(rec) => rec,
        Err(error) => {
            // Nothing was recorded: the files go, and an existing one stays as it was.
            files.into_iter().for_each(RecordingFile::discard);
            return Err(stop_viewer(error.into()));
        }
    };
    // Wall-clock time would make two runs of the same scene and seed differ.
    rec.set_log_time_enabled(false);
    Ok(Output {
        rec,
        watch,
        files,
        serving,
    })
}

/// The layout the viewer opens with: the domain with particles and walls, next to (or, for wide
/// domains such as channels, above) the energy and the wall contacts over time, on the `step`
/// timeline. With `follow` the viewer jumps to the newest step and stays there (the natural
/// choice for a live stream); otherwise it plays the run from the start.
pub fn blueprint(scene: &Scene, follow: bool) -> Blueprint {
    let domain_view = Spatial2DView::new("Domain Ω").with_origin(paths::WORLD);
    let energy_view = TimeSeriesView::new("Energy E(X)").with_origin(paths::ENERGY);
    let contact_view = TimeSeriesView::new("Wall contacts").with_origin("contacts");
    let event_view = TextLogView::new("Contact events").with_origin(paths::EVENTS);
    let (lo, hi) = scene.domain.finite_bounding_box();
    let (width, height) = (
        scene.wall_x_range.1.max(hi.x) - scene.wall_x_range.0.min(lo.x),
        hi.y - lo.y,
    );
    let root: ContainerLike = if !scene.domain.is_bounded() || width > 2.5 * height {
        Vertical::new([
            domain_view.into(),
            Horizontal::new([energy_view.into(), contact_view.into(), event_view.into()]).into(),
        ])
        .with_row_shares([3.0, 2.0])
        .into()
    } else {
        Horizontal::new([
            domain_view.into(),
            Vertical::new([energy_view.into(), contact_view.into(), event_view.into()]).into(),
        ])
        .with_column_shares([3.0, 2.0])
        .into()
    };
    let play = if follow {
        PlayState::Following
    } else {
        PlayState::Playing
    };
    // The side panels start collapsed: the domain needs the width (a channel is ten times wider
    // than high); one click brings them back.
    Blueprint::new(root)
        .with_auto_views(false)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_timeline("step").with_play_state(play))
}

/// The layout of a `--compare` recording: the energy of every run in one time-series view, and
/// one summary line per run.
pub fn compare_blueprint(title: &str, timeline: &str) -> Blueprint {
    Blueprint::new(
        Vertical::new([
            TimeSeriesView::new(title)
                .with_origin(paths::COMPARE)
                .into(),
            TextLogView::new("Runs")
                .with_origin(paths::COMPARE_LOG)
                .into(),
        ])
        .with_row_shares([4.0, 1.0]),
    )
    .with_auto_views(false)
    .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
    .with_time_panel(
        TimePanel::new()
            .with_timeline(timeline)
            .with_play_state(PlayState::Following),
    )
}

/// Logs one run of a comparison: its energy under `compare/<label>` on the shared time axis.
pub struct CompareRecorder {
    rec: RecordingStream,
    label: String,
    timeline: &'static str,
    time_scale: f64,
    colour: [u8; 3],
    rises: usize,
    watcher: Watcher,
}

/// Distinct colours for the runs of a comparison.
pub const COMPARE_COLOURS: [[u8; 3]; 6] = [
    [255, 170, 40],
    [80, 160, 255],
    [60, 220, 120],
    [230, 80, 200],
    [240, 240, 240],
    [255, 90, 70],
];

impl CompareRecorder {
    pub fn new(
        rec: RecordingStream,
        label: &str,
        timeline: &'static str,
        time_scale: f64,
        colour: [u8; 3],
    ) -> CompareRecorder {
        CompareRecorder {
            rec,
            label: label.to_string(),
            timeline,
            time_scale,
            colour,
            rises: 0,
            watcher: Watcher::none(),
        }
    }

    /// Checks the live connections every step: a viewer that goes away is reported through
    /// `warn`, and ends the run when it was the only sink.
    pub fn watching(mut self, watch: ConnectionWatch, warn: WarningSink) -> CompareRecorder {
        self.watcher = Watcher { watch, warn };
        self
    }

    /// `compare/dt_0.5` for the run labelled `dt=0.5` ('=' would need escaping in a path).
    fn entity(&self) -> String {
        format!("{}/{}", paths::COMPARE, self.label.replace('=', "_"))
    }
}

impl Observer for CompareRecorder {
    fn start(&mut self, _run: &RunInfo<'_>) -> Result<(), ObserverError> {
        let c = self.colour;
        self.rec.log_static(
            self.entity(),
            &rerun::SeriesLines::new()
                .with_names([self.label.as_str()])
                .with_colors([rerun::Color::from_rgb(c[0], c[1], c[2])]),
        )?;
        Ok(())
    }

    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        self.watcher
            .check(&self.rec, paths::COMPARE_LOG, frame.step)?;
        self.rec
            .set_duration_secs(self.timeline, frame.time * self.time_scale);
        self.rec
            .log(self.entity(), &rerun::Scalars::single(frame.energy))?;
        if frame.energy_rose {
            self.rises += 1;
        }
        Ok(())
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.rec.log(
            paths::COMPARE_LOG,
            &rerun::TextLog::new(format!(
                "{}: {} steps to t = {}, E from {:.9} to {:.9}, {} steps in which E rose",
                self.label,
                summary.steps,
                summary.time,
                summary.initial_energy,
                summary.final_energy,
                self.rises
            ))
            .with_level(if self.rises > 0 {
                rerun::TextLogLevel::WARN
            } else {
                rerun::TextLogLevel::INFO
            }),
        )?;
        Ok(())
    }
}

/// What to log besides the essentials.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecorderOptions {
    /// Arrows for the force F and the projected velocity P(x, F) of particles on or near ∂Ω.
    pub arrows: bool,
    /// Particles whose trajectories and own diagnostics are logged.
    pub track: Vec<usize>,
}

/// Tracks are drawn from between this many and twice this many points (the whole history,
/// thinned evenly).
const TRACK_POINTS: usize = 512;

/// Observer that logs a run to a Rerun recording.
pub struct RerunRecorder {
    rec: RecordingStream,
    options: RecorderOptions,
    domain: Option<Domain>,
    drawn_x_range: (f64, f64),
    visited_x_range: (f64, f64),
    line_radius: f32,
    point_radius: f64,
    /// Arrow length per unit force, fixed at the first frame so lengths compare across steps.
    arrow_scale: Option<f64>,
    /// The trajectory of every tracked particle, thinned to a bounded number of points.
    tracks: Vec<Trajectory>,
    flush_timeout: Duration,
    watcher: Watcher,
}

/// A particle's path, kept evenly thinned so that a run of any length holds at most
/// `2 × TRACK_POINTS` points per track: once full, every other point goes and only every
/// second later step is kept.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    points: Vec<[f32; 2]>,
    /// Steps between kept points.
    stride: usize,
    /// Steps seen.
    seen: usize,
}

impl Trajectory {
    pub fn push(&mut self, p: [f32; 2]) {
        let stride = self.stride.max(1);
        if self.seen.is_multiple_of(stride) {
            self.points.push(p);
            if self.points.len() >= 2 * TRACK_POINTS {
                self.points = self.points.iter().step_by(2).copied().collect();
                self.stride = 2 * stride;
            }
        }
        self.seen += 1;
    }

    /// The kept points, ending at `current` (the particle's position now).
    pub fn strip(&self, current: [f32; 2]) -> Vec<[f32; 2]> {
        let mut strip = self.points.clone();
        if strip.last() != Some(&current) {
            strip.push(current);
        }
        strip
    }

    pub fn kept(&self) -> usize {
        self.points.len()
    }
}

const RED_RGB: [u8; 3] = [214, 39, 40];
const BLUE_RGB: [u8; 3] = [31, 119, 180];
const WALL_RGB: [u8; 3] = [150, 150, 150];
const SLIDING_RGB: [u8; 3] = [250, 200, 30];
const DETACHING_RGB: [u8; 3] = [60, 220, 120];
/// Class ids of the contact halos (the particles themselves use RED and BLUE).
const SLIDING: u16 = 3;
const DETACHING: u16 = 4;

impl RerunRecorder {
    pub fn new(rec: RecordingStream, options: RecorderOptions) -> RerunRecorder {
        let tracks = vec![Trajectory::default(); options.track.len()];
        RerunRecorder {
            rec,
            options,
            domain: None,
            drawn_x_range: (0.0, 0.0),
            visited_x_range: (f64::INFINITY, f64::NEG_INFINITY),
            line_radius: 0.002,
            point_radius: 0.01,
            arrow_scale: None,
            tracks,
            flush_timeout: Duration::from_secs(20),
            watcher: Watcher::none(),
        }
    }

    /// Checks the live connections every step: a viewer that goes away is reported through
    /// `warn`, and ends the run when it was the only sink.
    pub fn watching(mut self, watch: ConnectionWatch, warn: WarningSink) -> RerunRecorder {
        self.watcher = Watcher { watch, warn };
        self
    }

    /// Force and projected-velocity arrows for the particles within a few radii of ∂Ω.
    fn log_arrows(
        &mut self,
        frame: &Frame<'_>,
        pos: &crate::forces::Positions,
    ) -> Result<(), ObserverError> {
        let Some(domain) = &self.domain else {
            return Ok(());
        };
        let forces = frame.forces;
        let scale = *self.arrow_scale.get_or_insert_with(|| {
            let mut magnitudes: Vec<f64> = forces.iter().map(|f| f.norm()).collect();
            magnitudes.sort_by(f64::total_cmp);
            let median = magnitudes[magnitudes.len() / 2].max(f64::MIN_POSITIVE);
            6.0 * self.point_radius / median
        });
        let near = 4.0 * self.point_radius;
        let mut origins = Vec::new();
        let mut force_vectors = Vec::new();
        let mut velocity_vectors = Vec::new();
        for (i, p) in pos.iter().enumerate() {
            if domain.signed_distance(p) < -near {
                continue;
            }
            let f = forces.get(i);
            let velocity = if frame.contacts.states()[i].on_wall() {
                let normal = frame.contacts.normal(i);
                f - f.dot(&normal).max(0.0) * normal
            } else {
                f
            };
            let arrow = |v: crate::Vec2| [(scale * v.x) as f32, (scale * v.y) as f32];
            origins.push([p.x as f32, p.y as f32]);
            force_vectors.push(arrow(f));
            velocity_vectors.push(arrow(velocity));
        }
        let radius = (0.25 * self.point_radius) as f32;
        self.rec.log(
            paths::FORCE_ARROWS,
            &rerun::Arrows2D::from_vectors(force_vectors)
                .with_origins(origins.clone())
                .with_radii([radius])
                .with_colors([rerun::Color::from_rgb(235, 235, 235)]),
        )?;
        self.rec.log(
            paths::VELOCITY_ARROWS,
            &rerun::Arrows2D::from_vectors(velocity_vectors)
                .with_origins(origins)
                .with_radii([radius])
                .with_colors([rerun::Color::from_rgb(0, 210, 230)]),
        )?;
        Ok(())
    }

    /// Per-step diagnostics of the tracked particles; their trajectories with the positions.
    fn log_tracks(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        let Some(domain) = &self.domain else {
            return Ok(());
        };
        let current = frame.current;
        for (k, &id) in self.options.track.iter().enumerate() {
            let p = current.get(id);
            self.tracks[k].push([p.x as f32, p.y as f32]);
            let b = domain.nearest(p);
            let base = format!("{}/{id}", paths::TRACKS_SERIES);
            self.rec.log(
                format!("{base}/distance_to_wall"),
                &rerun::Scalars::single(-b.signed_distance),
            )?;
            self.rec.log(
                format!("{base}/f_dot_nu"),
                &rerun::Scalars::single(frame.forces.get(id).dot(&b.normal)),
            )?;
            if frame.positions.is_some() {
                let strip = self.tracks[k].strip([p.x as f32, p.y as f32]);
                let path = format!("{}/{id}", paths::TRACKS);
                self.rec.log(
                    path.as_str(),
                    &rerun::LineStrips2D::new([strip])
                        .with_radii([(0.3 * self.point_radius) as f32])
                        .with_colors([rerun::Color::from_rgb(255, 255, 255)]),
                )?;
                self.rec.log(
                    format!("{path}/now"),
                    &rerun::Points2D::new([[p.x as f32, p.y as f32]])
                        .with_radii([(1.4 * self.point_radius) as f32])
                        .with_colors([rerun::Color::from_rgb(255, 255, 255)])
                        .with_labels([format!("{id}")])
                        .with_show_labels(true),
                )?;
            }
        }
        Ok(())
    }

    pub fn stream(&self) -> &RecordingStream {
        &self.rec
    }

    fn log_boundary(&self, x_range: (f64, f64)) -> Result<(), ObserverError> {
        let Some(domain) = &self.domain else {
            return Ok(());
        };
        let strips: Vec<Vec<[f32; 2]>> = domain
            .polylines(1e-4, x_range)
            .into_iter()
            .map(|line| line.iter().map(|p| [p.x as f32, p.y as f32]).collect())
            .collect();
        self.rec.log_static(
            paths::BOUNDARY,
            &rerun::LineStrips2D::new(strips)
                .with_colors([rerun::Color::from_rgb(
                    WALL_RGB[0],
                    WALL_RGB[1],
                    WALL_RGB[2],
                )])
                .with_radii([self.line_radius]),
        )?;
        Ok(())
    }
}

impl Observer for RerunRecorder {
    fn start(&mut self, run: &RunInfo<'_>) -> Result<(), ObserverError> {
        let scene = run.scene;
        let (red, blue) = scene.colours.legend();
        let colour = |c: [u8; 3]| rerun::Rgba32::from_rgb(c[0], c[1], c[2]);
        self.rec.log_static(
            paths::DOMAIN,
            &rerun::Transform3D::from_scale((1.0, -1.0, 1.0)),
        )?;
        self.rec.log_static(
            paths::WORLD,
            &rerun::AnnotationContext::new([
                (RED, red.as_str(), colour(RED_RGB)),
                (BLUE, blue.as_str(), colour(BLUE_RGB)),
                (
                    SLIDING,
                    "on ∂Ω, pushed outward (F·ν > 0): sliding",
                    colour(SLIDING_RGB),
                ),
                (
                    DETACHING,
                    "on ∂Ω, not pushed (F·ν ≤ 0): free to leave",
                    colour(DETACHING_RGB),
                ),
            ]),
        )?;
        // Walls are drawn thinner than particles so that a particle on the wall stays visible.
        self.line_radius = (0.35 * scene.point_radius) as f32;
        self.point_radius = scene.point_radius;
        self.domain = Some(scene.domain.clone());
        self.drawn_x_range = scene.wall_x_range;
        self.log_boundary(self.drawn_x_range)?;
        // Colour classes and radius never change: logged once, the per-step data is positions.
        self.rec.log_static(
            paths::PARTICLES,
            &rerun::Points2D::update_fields()
                .with_class_ids(
                    run.classes
                        .iter()
                        .map(|&c| rerun::components::ClassId::from(c)),
                )
                .with_radii([scene.point_radius as f32])
                .with_draw_order(31.0),
        )?;
        // Halos behind the particles on the wall, drawn wider than the particles themselves.
        self.rec.log_static(
            paths::CONTACTS,
            &rerun::Points2D::update_fields()
                .with_radii([1.9 * scene.point_radius as f32])
                .with_show_labels(false)
                .with_draw_order(30.0),
        )?;
        self.rec.log_static(
            paths::ENERGY,
            &rerun::SeriesLines::new()
                .with_names(["E(X)"])
                .with_colors([rerun::Color::from_rgb(255, 170, 40)]),
        )?;
        for (path, name, rgb) in [
            (paths::ON_BOUNDARY, "on ∂Ω", SLIDING_RGB),
            (paths::ATTACHED, "attached in the step", [80, 160, 255]),
            (paths::DETACHED, "detached in the step", DETACHING_RGB),
            (
                paths::MAX_PUSH,
                "max F·ν of sliding particles",
                [230, 230, 230],
            ),
            (paths::ENERGY_CHANGE, "ΔE per step", [255, 120, 80]),
            (paths::CLOSEST, "closest pair distance", [200, 120, 255]),
            (paths::DT, "Δt", [120, 255, 120]),
            (paths::REJECTED, "rejected attempts", [255, 60, 60]),
            (
                paths::STEP_OVER_CLOSEST,
                "largest step / closest distance",
                [255, 80, 160],
            ),
        ] {
            self.rec.log_static(
                path,
                &rerun::SeriesLines::new()
                    .with_names([name])
                    .with_colors([rerun::Color::from_rgb(rgb[0], rgb[1], rgb[2])]),
            )?;
        }
        Ok(())
    }

    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        self.rec.set_time_sequence("step", frame.step as i64);
        self.watcher.check(&self.rec, paths::EVENTS, frame.step)?;
        self.rec.set_duration_secs("sim_time", frame.time);
        self.rec
            .log(paths::ENERGY, &rerun::Scalars::single(frame.energy))?;
        let contacts = frame.contacts;
        for (path, value) in [
            (paths::ON_BOUNDARY, frame.on_boundary as f64),
            (paths::ATTACHED, contacts.attached() as f64),
            (paths::DETACHED, contacts.detached() as f64),
            (paths::MAX_PUSH, contacts.max_push()),
            (paths::CLOSEST, frame.closest_distance),
            (
                paths::STEP_OVER_CLOSEST,
                frame.max_displacement / frame.closest_distance,
            ),
            (paths::DT, frame.dt),
            (paths::REJECTED, frame.rejected as f64),
        ] {
            self.rec.log(path, &rerun::Scalars::single(value))?;
        }
        if let Some(change) = frame.energy_change {
            self.rec
                .log(paths::ENERGY_CHANGE, &rerun::Scalars::single(change))?;
            if frame.energy_rose {
                self.rec.log(
                    paths::EVENTS,
                    &rerun::TextLog::new(format!(
                        "step {}: E rose by {:.3e} (relative {:.1e}) to {:.9}; the exact flow never increases E (Prop. 3.2), so the time step is too large here",
                        frame.step,
                        change,
                        change / frame.energy.abs(),
                        frame.energy
                    ))
                    .with_level(rerun::TextLogLevel::WARN),
                )?;
            }
        }
        if let Some(warning) = frame.warning {
            self.rec.log(
                paths::EVENTS,
                &rerun::TextLog::new(format!("step {}: {warning}", frame.step))
                    .with_level(rerun::TextLogLevel::WARN),
            )?;
        }
        for event in contacts.events() {
            let p = event.position;
            let (text, level) = match event.kind {
                EventKind::Attach => (
                    format!(
                        "particle {} attached to ∂Ω at ({:.5}, {:.5}), t = {}",
                        event.particle, p.x, p.y, frame.time
                    ),
                    rerun::TextLogLevel::INFO,
                ),
                EventKind::Detach { angle_degrees } => {
                    let warn = angle_degrees > DETACH_ANGLE_WARNING_DEGREES;
                    (
                        format!(
                            "particle {} left ∂Ω from ({:.5}, {:.5}) by t = {}, at {:.2}° to the wall{}",
                            event.particle,
                            p.x,
                            p.y,
                            frame.time,
                            angle_degrees,
                            if warn {
                                " — not tangential (Prop. 2.5): Δt is large for the forces here"
                            } else {
                                ""
                            }
                        ),
                        if warn {
                            rerun::TextLogLevel::WARN
                        } else {
                            rerun::TextLogLevel::INFO
                        },
                    )
                }
            };
            self.rec
                .log(paths::EVENTS, &rerun::TextLog::new(text).with_level(level))?;
        }
        if !self.options.track.is_empty() {
            self.log_tracks(frame)?;
        }
        if let (true, Some(pos)) = (self.options.arrows, frame.positions) {
            self.log_arrows(frame, pos)?;
        }
        if let Some(pos) = frame.positions {
            for &x in &pos.x {
                self.visited_x_range.0 = self.visited_x_range.0.min(x);
                self.visited_x_range.1 = self.visited_x_range.1.max(x);
            }
            self.rec.log(
                paths::PARTICLES,
                &rerun::Points2D::update_fields().with_positions(
                    pos.x
                        .iter()
                        .zip(&pos.y)
                        .map(|(&x, &y)| [x as f32, y as f32]),
                ),
            )?;
            // Halos for the particles on the wall (an empty batch clears the previous ones).
            let on_wall: Vec<(usize, ContactState)> = contacts
                .states()
                .iter()
                .enumerate()
                .filter(|(_, s)| s.on_wall())
                .map(|(i, s)| (i, *s))
                .collect();
            self.rec.log(
                paths::CONTACTS,
                &rerun::Points2D::update_fields()
                    .with_positions(
                        on_wall
                            .iter()
                            .map(|&(i, _)| [pos.x[i] as f32, pos.y[i] as f32]),
                    )
                    .with_class_ids(on_wall.iter().map(|&(_, s)| {
                        rerun::components::ClassId::from(if s == ContactState::Sliding {
                            SLIDING
                        } else {
                            DETACHING
                        })
                    }))
                    .with_labels(on_wall.iter().map(|&(i, _)| format!("particle {i}"))),
            )?;
        }
        Ok(())
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        // Unbounded walls were drawn over the scene's estimate of where the particles would go;
        // now that the run is over, draw them exactly over the visited range and the wall's
        // features (static data: the viewer shows the last version at every time).
        if let Some(domain) = self.domain.as_ref().filter(|d| !d.is_bounded()) {
            let (mut lo, mut hi) = self.visited_x_range;
            if let Some((a, b)) = domain.curved_x_range() {
                lo = lo.min(a);
                hi = hi.max(b);
            }
            let margin = 0.05 * (hi - lo).max(1.0);
            self.drawn_x_range = (lo - margin, hi + margin);
            self.log_boundary(self.drawn_x_range)?;
        }
        self.watcher
            .check(&self.rec, paths::EVENTS, summary.steps)?;
        self.rec.flush_with_timeout(self.flush_timeout)?;
        // A viewer that went away while the last data were sent is reported too.
        self.watcher
            .check(&self.rec, paths::EVENTS, summary.steps)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trajectory_stays_bounded_and_evenly_thinned_over_a_long_run() {
        let mut track = Trajectory::default();
        let steps = 1_000_000;
        for k in 0..steps {
            track.push([k as f32, 0.0]);
            assert!(track.kept() < 2 * TRACK_POINTS, "{k}: {}", track.kept());
        }
        assert!(track.kept() >= TRACK_POINTS / 2, "{}", track.kept());
        let strip = track.strip([steps as f32, 0.0]);
        // Starts at the first step, ends at the current position, equal gaps in between.
        assert_eq!(strip[0], [0.0, 0.0]);
        assert_eq!(*strip.last().unwrap(), [steps as f32, 0.0]);
        let gap = strip[1][0] - strip[0][0];
        assert!(strip[..strip.len() - 1]
            .windows(2)
            .all(|w| w[1][0] - w[0][0] == gap));
    }
}
