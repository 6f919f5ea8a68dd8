//! Rerun output: the observer that turns a run into a recording, the blueprint it opens with,
//! and the sinks (file, live viewer, spawned viewer, served stream). This is the only module that
//! knows about Rerun; the physics reports to it through [`Observer`].

use crate::contact::{ContactState, EventKind, DETACH_ANGLE_WARNING_DEGREES};
use crate::geometry::Domain;
use crate::observer::{Frame, Observer, ObserverError, RunInfo, Summary};
use crate::scene::Scene;
use crate::scene::{BLUE, RED};
use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial2DView,
    TextLogView, TimePanel, TimeSeriesView, Vertical,
};
use rerun::sink::{FileSink, GrpcSink, LogSink};
use rerun::{RecordingStream, RecordingStreamBuilder};
use std::net::{SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::path::PathBuf;
use std::time::Duration;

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
    Save(PathBuf),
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
    #[error("cannot write the recording to {path}: {reason}")]
    File { path: String, reason: String },
    #[error("cannot serve on {addr}: {reason}")]
    Serve { addr: String, reason: String },
    #[error("invalid --serve-memory-limit {limit:?}: {reason}")]
    MemoryLimit { limit: String, reason: String },
    #[error("cannot start a Rerun viewer: {0} (is `rerun` on PATH? It comes with `pip install rerun-sdk==0.36.3`)")]
    Spawn(String),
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

fn file_sink(path: &PathBuf) -> Result<FileSink, RecordingError> {
    let fail = |reason: String| RecordingError::File {
        path: path.display().to_string(),
        reason,
    };
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        if !parent.is_dir() {
            return Err(fail(format!(
                "the folder {} does not exist",
                parent.display()
            )));
        }
    }
    // Opening the file here turns permission problems into an error now, not a lost recording.
    std::fs::File::create(path).map_err(|e| fail(e.to_string()))?;
    FileSink::new(path).map_err(|e| fail(e.to_string()))
}

fn grpc_sink(url: &str) -> Result<GrpcSink, RecordingError> {
    check_listener(url, Duration::from_secs(3))?;
    let uri = url
        .parse::<rerun::external::re_uri::ProxyUri>()
        .map_err(|e| RecordingError::BadUrl {
            url: url.to_string(),
            reason: e.to_string(),
        })?;
    Ok(GrpcSink::new(uri))
}

/// Opens a recording stream writing to every sink in `sinks`, with the given blueprint.
pub fn open_stream(
    recording_name: &str,
    sinks: &[SinkSpec],
    blueprint: Blueprint,
) -> Result<RecordingStream, RecordingError> {
    let mut boxed: Vec<Box<dyn LogSink>> = Vec::with_capacity(sinks.len());
    for sink in sinks {
        match sink {
            SinkSpec::Save(path) => boxed.push(Box::new(file_sink(path)?)),
            SinkSpec::Connect(url) => boxed.push(Box::new(grpc_sink(url)?)),
            SinkSpec::Spawn => {
                let spawned = rerun::spawn(&rerun::SpawnOptions::default())
                    .map_err(|e| RecordingError::Spawn(e.to_string()))?;
                boxed.push(Box::new(grpc_sink(&format!(
                    "rerun+http://127.0.0.1:{}/proxy",
                    spawned.port
                ))?));
            }
            SinkSpec::Serve {
                bind,
                port,
                memory_limit,
            } => {
                let addr = format!("{bind}:{port}");
                let serve_error = |reason: String| RecordingError::Serve {
                    addr: addr.clone(),
                    reason,
                };
                // The server binds on its own thread and would only log a failure; binding once
                // here reports a taken port or a bad address to the user instead.
                TcpListener::bind(&addr).map_err(|e| serve_error(e.to_string()))?;
                let memory_limit = rerun::MemoryLimit::parse(memory_limit).map_err(|reason| {
                    RecordingError::MemoryLimit {
                        limit: memory_limit.clone(),
                        reason,
                    }
                })?;
                let options = rerun::ServerOptions {
                    memory_limit,
                    ..Default::default()
                };
                let server = rerun::grpc_server::GrpcServerSink::new(bind, *port, options)
                    .map_err(|e| serve_error(e.to_string()))?;
                boxed.push(Box::new(server));
            }
        }
    }
    let rec = RecordingStreamBuilder::new(APP_ID)
        .recording_name(recording_name)
        .with_blueprint(blueprint)
        .set_sinks(boxed)?;
    // Wall-clock time would make two runs of the same scene and seed differ.
    rec.set_log_time_enabled(false);
    Ok(rec)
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
        }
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

/// Tracks are drawn from at most this many points (the whole history, thinned evenly).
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
    /// Every position of every tracked particle, one per step.
    tracks: Vec<Vec<[f32; 2]>>,
    flush_timeout: Duration,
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
        let tracks = vec![Vec::new(); options.track.len()];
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
        }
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
                let history = &self.tracks[k];
                let stride = history.len().div_ceil(TRACK_POINTS).max(1);
                let mut strip: Vec<[f32; 2]> = history.iter().step_by(stride).copied().collect();
                if strip.last() != history.last() {
                    strip.push(*history.last().expect("just pushed"));
                }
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

    fn finish(&mut self, _summary: &Summary) -> Result<(), ObserverError> {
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
        self.rec.flush_with_timeout(self.flush_timeout)?;
        Ok(())
    }
}
