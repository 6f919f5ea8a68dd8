//! Where a recording goes: files, a viewer to connect to, one to start, a stream to serve. Every
//! sink is checked before any file is created, so that a viewer that is not there, a port that
//! is taken or a viewer that cannot start leaves nothing behind.

use super::blueprint::Layout;
use super::connection::{grpc_sink, ConnectionSink, ConnectionWatch};
use super::defaults::APP_ID;
use super::error::RecordingError;
use super::file::{self, ProgressEntities, RecordingFile};
use super::paths;
use crate::output::file::{FileError, Placed};
use rerun::sink::LogSink;
use rerun::{RecordingStream, RecordingStreamBuilder};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Where a recording goes.
#[derive(Debug, Clone, PartialEq)]
pub enum SinkSpec {
    /// Write an .rrd file; an existing file is an error unless `replace` is set.
    Save {
        /// The file.
        path: PathBuf,
        /// Whether an existing file there may be replaced.
        replace: bool,
    },
    /// Stream to a viewer or server at this `rerun+http://HOST:PORT/proxy` URL.
    Connect(String),
    /// Start a local viewer and stream to it.
    Spawn,
    /// Let viewers connect to this process; `memory_limit` bounds what is kept for late joiners.
    Serve {
        /// The address to bind.
        bind: String,
        /// The port (0: a free one).
        port: u16,
        /// What is kept for viewers that join late.
        memory_limit: String,
    },
    /// Serve the web viewer to browsers, connected to the served stream (`Serve`'s when there is
    /// one, otherwise a stream of its own on a free port).
    ServeWeb {
        /// The address to bind.
        bind: String,
        /// The web page's port (0: a free one).
        port: u16,
        /// What the stream keeps for browsers that open the page late.
        memory_limit: String,
    },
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

/// What tells how far a single run's recording got: the energy (every step) and the positions.
pub fn run_progress() -> ProgressEntities {
    ProgressEntities {
        every_step: Some(paths::ENERGY.to_string()),
        positions: Some(paths::PARTICLES.to_string()),
    }
}

/// A recording stream and everything it writes to.
pub struct Output {
    /// The stream the recorders log to.
    pub rec: RecordingStream,
    /// The live connections and files, for the recorder to check every step.
    pub watch: ConnectionWatch,
    /// The files it writes.
    pub files: Vec<RecordingFile>,
    /// The URL viewers connect to, with `--serve`.
    pub serving: Option<String>,
    /// The page to open in a browser, with `--serve-web`.
    pub web_page: Option<String>,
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

    /// Removes the files before anything was recorded in them (a run that cannot start after
    /// all); an existing file at a target stays as it was.
    pub fn discard_files(&self) {
        self.files.iter().cloned().for_each(RecordingFile::discard);
    }
}

/// Opens a recording stream writing to every sink in `sinks`, with the given blueprint. Every
/// sink is checked before any file is created: nothing is touched when a viewer is not there, a
/// port is taken, or a file may not be written.
pub fn open(
    recording_name: &str,
    sinks: &[SinkSpec],
    layout: &Layout,
    progress: ProgressEntities,
) -> Result<Output, RecordingError> {
    for sink in sinks {
        if let SinkSpec::Save { path, replace } = sink {
            file::check(path, *replace)?;
        }
    }
    let mut boxed: Vec<Box<dyn LogSink>> = Vec::with_capacity(sinks.len());
    let mut watch = ConnectionWatch::default();
    let mut serving = None;
    let mut web = None;
    let mut served: Option<(String, u16)> = None;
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
                    let (server, addr) = serve_stream(bind, *port, memory_limit)?;
                    boxed.push(server);
                    let url = stream_url(&addr);
                    watch.lasting.push(format!("the served stream at {url}"));
                    serving = Some(url);
                    served = Some(addr);
                }
                SinkSpec::ServeWeb {
                    bind,
                    port,
                    memory_limit,
                } => {
                    let (stream_bind, stream_port) = match &served {
                        Some(addr) => addr.clone(),
                        None => {
                            let (server, addr) = serve_stream(bind, 0, memory_limit)?;
                            boxed.push(server);
                            addr
                        }
                    };
                    // A browser cannot connect to "any address": the page names this machine.
                    let stream_host = match stream_bind.parse::<std::net::IpAddr>() {
                        Ok(ip) if ip.is_unspecified() => "127.0.0.1".to_string(),
                        _ => stream_bind,
                    };
                    let stream = stream_url(&(stream_host, stream_port));
                    let page = serve_web_viewer(bind, *port, &stream)?;
                    watch.lasting.push(format!("the web viewer at {page}"));
                    web = Some(page);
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
    if let Err(error) = layout.send(&rec) {
        files.into_iter().for_each(RecordingFile::discard);
        return Err(stop_viewer(error.into()));
    }
    Ok(Output {
        rec,
        watch,
        files,
        serving,
        web_page: web,
    })
}

/// `rerun+http://HOST:PORT/proxy`, where viewers connect to a served stream.
fn stream_url((host, port): &(String, u16)) -> String {
    if host.contains(':') {
        format!("rerun+http://[{host}]:{port}/proxy")
    } else {
        format!("rerun+http://{host}:{port}/proxy")
    }
}

/// A sink and the address (host, port) where it listens.
type ServedSink = (Box<dyn LogSink>, (String, u16));

/// A gRPC server that viewers connect to, and the address it listens on.
fn serve_stream(bind: &str, port: u16, memory_limit: &str) -> Result<ServedSink, RecordingError> {
    let (bind, port) = serve_address(bind, port)?;
    let addr = format!("{bind}:{port}");
    let memory_limit =
        rerun::MemoryLimit::parse(memory_limit).map_err(|reason| RecordingError::MemoryLimit {
            limit: memory_limit.to_string(),
            reason,
        })?;
    let options = rerun::ServerOptions {
        memory_limit,
        ..Default::default()
    };
    let server = rerun::grpc_server::GrpcServerSink::new(&bind, port, options).map_err(|e| {
        RecordingError::Serve {
            addr: addr.clone(),
            reason: e.to_string(),
        }
    })?;
    Ok((Box::new(server), (bind, port)))
}

/// Serves the web viewer's page on `bind:port`, pointed at the stream `url`, until the process
/// ends; returns the page's URL, which opens the stream.
fn serve_web_viewer(bind: &str, port: u16, url: &str) -> Result<String, RecordingError> {
    let addr = format!("{bind}:{port} (the web viewer's page)");
    let (bind, port) = serve_address(bind, port).map_err(|error| match error {
        RecordingError::Serve { reason, .. } => RecordingError::Serve {
            addr: addr.clone(),
            reason,
        },
        other => other,
    })?;
    let config = rerun::web_viewer::WebViewerConfig {
        bind_ip: bind,
        web_port: port.into(),
        open_browser: false,
        ..Default::default()
    };
    let server = config
        .host_web_viewer()
        .map_err(|e| RecordingError::Serve {
            addr,
            reason: e.to_string(),
        })?;
    // The page reads the stream's address from its `url` parameter.
    let mut encoded = String::new();
    for byte in url.bytes() {
        if byte.is_ascii_alphanumeric() || b"-._~".contains(&byte) {
            encoded.push(byte as char);
        } else {
            encoded.push_str(&format!("%{byte:02X}"));
        }
    }
    let page = format!("{}/?url={encoded}", server.server_url());
    // It serves until the process ends: stopping it would wait for every download in flight
    // (a slow browser fetching the 41 MB viewer held a Ctrl-C for minutes).
    server.detach();
    Ok(page)
}
