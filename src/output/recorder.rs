//! The observer that turns a run into a recording: the walls, the particles and their contact
//! halos, energy and diagnostics every step, events, and with `--track` and `--arrows` the
//! followed particles and the wall forces.

use super::connection::{ConnectionWatch, WarningSink, Watcher};
use super::display::{shown_count, Shown};
use super::ensemble::{log_ensemble, EnsembleLog};
use super::palette::{
    class_id, rerun_colour, species_class, DETACHING_CLASS, FORCE_ARROW_RGB, SLIDING_CLASS,
    TRACK_RGB, VELOCITY_ARROW_RGB, WALL_RGB,
};
use super::paths;
use super::step_log::{
    legend, log_series_styles, log_step, log_track_series, log_track_styles, wall_arrows,
    WallArrows,
};
use super::trajectory::Trajectory;
use crate::physics::contact::ContactState;
use crate::physics::geometry::Domain;
use crate::physics::observer::{Frame, Observer, ObserverError, RunInfo, Summary};
use crate::physics::simulation::EnsembleStatistics;
use crate::physics::vectors::Positions;
use crate::scene::{Colouring, Scene};
use rerun::RecordingStream;
use std::time::Duration;

/// What to log besides the essentials.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecorderOptions {
    /// Arrows for the force F and the projected velocity P(x, F) of particles on or near ∂Ω.
    pub arrows: bool,
    /// Particles whose trajectories and own diagnostics are logged.
    pub track: Vec<usize>,
    /// Whether the run is the first of an ensemble, whose statistics are logged with it.
    pub ensemble: bool,
    /// Show the viewer at most this many particles, a fixed subset with their density
    /// ([`Shown`]); the full-precision table still holds every particle.
    pub display_points: Option<usize>,
}

/// About how many bytes a run's recording takes (measured on the shipped scenes: about 350 bytes
/// of series per step, and per logged frame 400 bytes and 12 per particle; arrows and tracks on
/// top). Compressed positions leave no room for doing much better than this in advance.
/// `n` is the particles drawn per frame (see [`RecorderOptions::shown_count`]).
pub fn estimated_bytes(steps: u64, log_every: u64, n: usize, options: &RecorderOptions) -> f64 {
    let steps = steps as f64;
    let frames = steps / log_every as f64 + 1.0;
    let per_frame_particle = 12.0 + if options.arrows { 16.0 } else { 0.0 };
    let per_step = 350.0 + 150.0 * options.track.len() as f64;
    50e3 + steps * per_step + frames * (400.0 + n as f64 * per_frame_particle)
}

impl RecorderOptions {
    /// How many of `n` particles a frame shows: all, or at most `display_points`.
    pub fn shown_count(&self, n: usize) -> usize {
        shown_count(n, self.display_points)
    }
}

/// Observer that logs a run to a Rerun recording.
pub struct RerunRecorder {
    rec: RecordingStream,
    options: RecorderOptions,
    domain: Domain,
    colours: Colouring,
    drawn_x_range: (f64, f64),
    visited_x_range: (f64, f64),
    line_radius: f32,
    /// The scene's particle radius.
    scene_point_radius: f64,
    /// The radius particles are drawn with: the scene's, scaled up when a subset is shown.
    point_radius: f64,
    /// Arrow length per unit force, fixed at the first frame so lengths compare across steps.
    arrow_scale: Option<f64>,
    /// The trajectory of every tracked particle, thinned to a bounded number of points.
    tracks: Vec<Trajectory>,
    /// The particles drawn, chosen at the start.
    shown: Shown,
    flush_timeout: Duration,
    watcher: Watcher,
    /// The scene's temperatures when it has noise: wall events are then counted, not listed,
    /// except for the tracked particles, and E is not expected to fall.
    noise: Option<Vec<f64>>,
}

impl RerunRecorder {
    /// A recorder of runs of `scene` into `rec`.
    pub fn new(rec: RecordingStream, scene: &Scene, options: RecorderOptions) -> RerunRecorder {
        let tracks = vec![Trajectory::default(); options.track.len()];
        RerunRecorder {
            rec,
            options,
            domain: scene.setup.domain.clone(),
            colours: scene.colours.clone(),
            drawn_x_range: scene.view.wall_x_range,
            visited_x_range: (f64::INFINITY, f64::NEG_INFINITY),
            // Walls are drawn thinner than particles so that a particle on the wall stays
            // visible.
            line_radius: (0.35 * scene.view.point_radius) as f32,
            scene_point_radius: scene.view.point_radius,
            point_radius: scene.view.point_radius,
            arrow_scale: None,
            tracks,
            shown: Shown::All,
            flush_timeout: Duration::from_secs(20),
            watcher: Watcher::none(),
            noise: scene
                .setup
                .noise
                .is_on()
                .then(|| scene.setup.noise.temperatures().to_vec()),
        }
    }

    /// Checks the live connections every step: a viewer that goes away is reported through
    /// `warn`, and ends the run when it was the only sink.
    pub fn watching(mut self, watch: ConnectionWatch, warn: WarningSink) -> RerunRecorder {
        self.watcher = Watcher { watch, warn };
        self
    }

    /// Force and projected-velocity arrows for the particles within a few radii of ∂Ω.
    fn log_arrows(&mut self, frame: &Frame<'_>, pos: &Positions) -> Result<(), ObserverError> {
        let WallArrows {
            origins,
            forces: force_vectors,
            velocities: velocity_vectors,
        } = wall_arrows(
            &self.domain,
            frame,
            pos,
            self.shown.ids(pos.len()),
            self.point_radius,
            &mut self.arrow_scale,
        );
        // Where the wall removes nothing the two arrows coincide: the force is drawn wider and
        // below, so that the velocity shows as a cyan core inside a white rim.
        let radius = (0.25 * self.point_radius) as f32;
        self.rec.log(
            paths::FORCE_ARROWS,
            &rerun::Arrows2D::from_vectors(force_vectors)
                .with_origins(origins.clone())
                .with_radii([1.8 * radius])
                .with_colors([rerun_colour(FORCE_ARROW_RGB)])
                .with_draw_order(32.0),
        )?;
        self.rec.log(
            paths::VELOCITY_ARROWS,
            &rerun::Arrows2D::from_vectors(velocity_vectors)
                .with_origins(origins)
                .with_radii([radius])
                .with_colors([rerun_colour(VELOCITY_ARROW_RGB)])
                .with_draw_order(33.0),
        )?;
        Ok(())
    }

    /// Per-step diagnostics of the tracked particles; their trajectories with the positions.
    fn log_tracks(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        let domain = &self.domain;
        let current = frame.current;
        for (k, &id) in self.options.track.iter().enumerate() {
            let p = current.get(id);
            self.tracks[k].push([p.x as f32, p.y as f32]);
            log_track_series(&self.rec, domain, frame, id)?;
            if frame.positions.is_some() {
                let strip = self.tracks[k].strip([p.x as f32, p.y as f32]);
                let path = format!("{}/{id}", paths::TRACKS);
                self.rec.log(
                    path.as_str(),
                    &rerun::LineStrips2D::new([strip])
                        .with_radii([(0.3 * self.point_radius) as f32])
                        .with_colors([rerun_colour(TRACK_RGB)]),
                )?;
                self.rec.log(
                    format!("{path}/now"),
                    &rerun::Points2D::new([[p.x as f32, p.y as f32]])
                        .with_radii([(1.4 * self.point_radius) as f32])
                        .with_colors([rerun_colour(TRACK_RGB)])
                        .with_labels([format!("{id}")])
                        .with_show_labels(true),
                )?;
            }
        }
        Ok(())
    }

    /// The stream it logs to.
    pub fn stream(&self) -> &RecordingStream {
        &self.rec
    }

    fn log_boundary(&self, x_range: (f64, f64)) -> Result<(), ObserverError> {
        let strips: Vec<Vec<[f32; 2]>> = self
            .domain
            .polylines(1e-4, x_range)
            .into_iter()
            .map(|line| line.iter().map(|p| [p.x as f32, p.y as f32]).collect())
            .collect();
        self.rec.log_static(
            paths::BOUNDARY,
            &rerun::LineStrips2D::new(strips)
                .with_colors([rerun_colour(WALL_RGB)])
                .with_radii([self.line_radius]),
        )?;
        Ok(())
    }
}

impl EnsembleLog<2> for RerunRecorder {
    fn log_ensemble(&mut self, statistics: &EnsembleStatistics) -> Result<(), ObserverError> {
        log_ensemble(&self.rec, statistics)?;
        self.rec.flush_with_timeout(self.flush_timeout)?;
        Ok(())
    }
}

impl Observer for RerunRecorder {
    fn start(&mut self, run: &RunInfo<'_>) -> Result<(), ObserverError> {
        self.rec.log_static(
            paths::DOMAIN,
            &rerun::Transform3D::from_scale((1.0, -1.0, 1.0)),
        )?;
        self.rec.log_static(paths::WORLD, &legend(&self.colours))?;
        self.log_boundary(self.drawn_x_range)?;
        log_track_styles(&self.rec, &self.options.track)?;
        self.shown = Shown::choose(run.initial, self.options.display_points);
        self.point_radius =
            self.scene_point_radius * self.shown.radius_scale::<2>(run.initial.len());
        self.shown.log_ids(&self.rec, paths::PARTICLES)?;
        // Colour classes and radius never change: logged once, the per-step data is positions.
        self.rec.log_static(
            paths::PARTICLES,
            &rerun::Points2D::update_fields()
                .with_class_ids(self.shown.ids(run.initial.len()).map(|i| {
                    let p = run.initial.get(i);
                    rerun::components::ClassId::from(match &self.colours {
                        Colouring::Rule(rule) => class_id(rule.group_of(p)),
                        Colouring::Species(_) => species_class(self.colours.group_index(i, p)),
                    })
                }))
                .with_radii([self.point_radius as f32])
                .with_draw_order(31.0),
        )?;
        // Halos behind the particles on the wall, drawn wider than the particles themselves.
        self.rec.log_static(
            paths::CONTACTS,
            &rerun::Points2D::update_fields()
                .with_radii([1.9 * self.point_radius as f32])
                .with_show_labels(false)
                .with_draw_order(30.0),
        )?;
        log_series_styles(&self.rec)?;
        Ok(())
    }

    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        self.rec.set_time_sequence("step", frame.step as i64);
        self.watcher.check(&self.rec, paths::EVENTS, frame.step)?;
        self.rec.set_duration_secs("sim_time", frame.time);
        log_step(
            &self.rec,
            frame,
            self.noise.as_deref(),
            &self.options.track,
            self.options.ensemble,
        )?;
        let contacts = frame.contacts;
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
                    self.shown
                        .ids(pos.len())
                        .map(|i| [pos.x[i] as f32, pos.y[i] as f32]),
                ),
            )?;
            // Halos for the shown particles on the wall (an empty batch clears the previous
            // ones).
            let on_wall = self.shown.on_wall(contacts.states());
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
                            SLIDING_CLASS
                        } else {
                            DETACHING_CLASS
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
        if !self.domain.is_bounded() {
            let (mut lo, mut hi) = self.visited_x_range;
            if let Some((a, b)) = self.domain.curved_x_range() {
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
