//! Live connections to viewers (`--connect`, `--spawn`), watched: the gRPC client gives up on a
//! severed connection without telling anyone, and blocks for ever on a viewer that stopped
//! responding, so every message goes through a bounded queue with a deadline, and the recorder
//! asks at every step whether a viewer has gone and whether anything still records the run.

use super::error::RecordingError;
use super::file::RecordingFile;
use crate::physics::observer::ObserverError;
use rerun::log::{ChunkBatcherConfig, LogMsg};
use rerun::sink::{GrpcSink, GrpcSinkConnectionState, LogSink, SinkFlushError};
use rerun::RecordingStream;
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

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

pub(super) fn grpc_sink(url: &str) -> Result<Connection, RecordingError> {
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

    /// The viewer's URL.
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
pub(super) struct ConnectionSink(pub(super) Connection);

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
    pub(super) connections: Vec<Connection>,
    /// The sinks that cannot go away mid-run (files, a served stream), by name.
    pub(super) lasting: Vec<String>,
    /// Files, whose writing can fail (a full disk): then the run stops.
    pub(super) files: Vec<RecordingFile>,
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
pub(super) struct Watcher {
    pub(super) watch: ConnectionWatch,
    pub(super) warn: WarningSink,
}

impl Watcher {
    /// A watcher with nothing to watch.
    pub(super) fn none() -> Watcher {
        Watcher {
            watch: ConnectionWatch::default(),
            warn: Box::new(|_| {}),
        }
    }

    /// Warns about every newly lost viewer, in the terminal and in the recording's `log` entity;
    /// an error when nothing records the run any more.
    pub(super) fn check(
        &mut self,
        rec: &RecordingStream,
        log: &str,
        step: u64,
    ) -> Result<(), ObserverError> {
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
