//! The observer that records a run in space: the walls as a wireframe, the particles as
//! `Points3D` with the plane's colour classes and contact halos, and a slab through Ω drawn flat
//! so that the inside can be seen; the series and the event log are the plane's.

use super::connection::{ConnectionWatch, WarningSink, Watcher};
use super::display::Shown;
use super::ensemble::{log_ensemble, EnsembleLog};
use super::palette::{
    class_id, rerun_colour, species_class, DETACHING_CLASS, FORCE_ARROW_RGB, SLIDING_CLASS,
    TRACK_RGB, VELOCITY_ARROW_RGB, WALL_RGB,
};
use super::paths;
use super::recorder::RecorderOptions;
use super::step_log::{
    legend, log_series_styles, log_step, log_track_series, log_track_styles, wall_arrows,
    WallArrows,
};
use super::trajectory::Trajectory;
use crate::physics::contact::ContactState;
use crate::physics::geometry::{Domain3, Solid, Sweep};
use crate::physics::observer::{Frame, Observer, ObserverError, RunInfo, Summary};
use crate::physics::simulation::EnsembleStatistics;
use crate::physics::vectors::{Positions, Vec2, Vec3};
use crate::scene::{Colouring, SpaceScene};
use rerun::RecordingStream;
use std::time::Duration;

/// Meridians drawn per surface of revolution.
const MERIDIANS: usize = 16;
/// Parallels (or, for an extrusion, cross-sections) drawn along each section curve, at most.
const PARALLELS: usize = 24;
/// Points of one drawn parallel.
const PARALLEL_POINTS: usize = 96;

/// A plane through Ω and the particles near it: for a surface of revolution the plane through
/// its axis (whose cut is the section itself), for an extrusion the plane x₃ = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slab {
    /// The plane's origin.
    pub origin: Vec3,
    /// Its first direction (the axis, or x₁).
    pub along: Vec3,
    /// Its second direction, drawn upwards.
    pub up: Vec3,
    /// Particles closer to the plane than this are drawn in it.
    pub half_thickness: f64,
}

impl Slab {
    /// The slab a scene's recording shows: two particle spacings thick (the drawn radius is
    /// 0.3 spacings unless the file says otherwise), so that about two layers of particles show.
    pub fn for_scene(scene: &SpaceScene) -> Slab {
        Slab::of(&scene.setup.domain, scene.view.point_radius / 0.3)
    }

    /// The slab through `domain`'s outer solid, `half_thickness` thick on either side.
    pub fn of(domain: &Domain3, half_thickness: f64) -> Slab {
        match domain.outer().sweep() {
            Sweep::Revolution { origin, axis } => {
                // Upwards as near to x₃ as the axis allows, so that "above" reads as in space.
                let helper = if axis.z.abs() < 0.9 {
                    Vec3::z()
                } else {
                    Vec3::x()
                };
                Slab {
                    origin,
                    along: axis,
                    up: (helper - helper.dot(&axis) * axis).normalize(),
                    half_thickness,
                }
            }
            Sweep::Extrusion => Slab {
                origin: Vec3::zeros(),
                along: Vec3::x(),
                up: Vec3::y(),
                half_thickness,
            },
        }
    }

    /// The plane's normal.
    pub fn normal(&self) -> Vec3 {
        self.along.cross(&self.up)
    }

    /// `p` in the plane's coordinates, if it lies within the slab.
    pub fn coordinates(&self, p: Vec3) -> Option<[f32; 2]> {
        let offset = p - self.origin;
        (offset.dot(&self.normal()).abs() < self.half_thickness)
            .then(|| [offset.dot(&self.along) as f32, offset.dot(&self.up) as f32])
    }
}

/// The runs of `line` on the side v ≥ 0 of a revolution's axis, each its own polyline (a section
/// curve that crosses the axis would otherwise be drawn with a chord through it).
fn upper_runs(line: &[Vec2]) -> Vec<Vec<Vec2>> {
    let mut runs = vec![Vec::new()];
    for p in line {
        if p.y >= 0.0 {
            if let Some(run) = runs.last_mut() {
                run.push(*p);
            }
        } else if !runs.last().is_some_and(Vec::is_empty) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|run| run.len() >= 2);
    runs
}

/// About `count` points spread evenly by arc length along `line`.
fn spread(line: &[Vec2], count: usize) -> Vec<Vec2> {
    let length: f64 = line.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    let spacing = length / count.max(1) as f64;
    let mut out = Vec::new();
    let mut next = 0.5 * spacing;
    let mut walked = 0.0;
    for w in line.windows(2) {
        let piece = (w[1] - w[0]).norm();
        while piece > 0.0 && next <= walked + piece {
            out.push(w[0] + (next - walked) / piece * (w[1] - w[0]));
            next += spacing;
        }
        walked += piece;
    }
    out
}

/// The wireframe of one solid, its section drawn over `x_range` where it is unbounded.
pub fn wireframe(solid: &Solid, x_range: (f64, f64)) -> Vec<Vec<Vec3>> {
    let lines = solid.section().polylines(1e-3, x_range);
    let mut strips = Vec::new();
    match solid.sweep() {
        Sweep::Revolution { .. } => {
            for run in lines.iter().flat_map(|line| upper_runs(line)) {
                for k in 0..MERIDIANS {
                    let angle = std::f64::consts::TAU * k as f64 / MERIDIANS as f64;
                    strips.push(solid.meridian(&run, angle));
                }
                for at in spread(&run, PARALLELS) {
                    if at.y > 0.0 {
                        strips.push(solid.parallel(at, PARALLEL_POINTS));
                    }
                }
            }
        }
        Sweep::Extrusion => {
            let (lo, hi) = solid.section().finite_bounding_box();
            let half_length = 0.5 * (hi - lo).norm();
            for line in &lines {
                for k in 0..=4 {
                    let z = -half_length + half_length * k as f64 / 2.0;
                    strips.push(solid.meridian(line, z));
                }
                for at in spread(line, PARALLELS) {
                    strips.push(vec![
                        Vec3::new(at.x, at.y, -half_length),
                        Vec3::new(at.x, at.y, half_length),
                    ]);
                }
            }
        }
    }
    strips
}

fn as_f32(p: Vec3) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

/// Observer that logs a run in space to a Rerun recording.
pub struct SpaceRecorder {
    rec: RecordingStream,
    domain: Domain3,
    colours: Colouring<3>,
    slab: Slab,
    x_range: (f64, f64),
    line_radius: f32,
    /// The scene's particle radius.
    scene_point_radius: f64,
    /// The radius particles are drawn with: the scene's, scaled up when a subset is shown.
    point_radius: f64,
    /// Every particle's legend class, fixed by where it starts.
    classes: Vec<u16>,
    /// The particles drawn, chosen at the start.
    shown: Shown,
    options: RecorderOptions,
    /// Arrow length per unit force, fixed at the first frame so lengths compare across steps.
    arrow_scale: Option<f64>,
    /// The trajectory of every tracked particle, thinned to a bounded number of points.
    tracks: Vec<Trajectory<[f32; 3]>>,
    flush_timeout: Duration,
    watcher: Watcher,
    noise: Option<Vec<f64>>,
}

impl SpaceRecorder {
    /// A recorder of runs of `scene` into `rec`, with the arrows and tracks `options` ask for.
    pub fn new(
        rec: RecordingStream,
        scene: &SpaceScene,
        options: RecorderOptions,
    ) -> SpaceRecorder {
        let point_radius = scene.view.point_radius;
        SpaceRecorder {
            tracks: vec![Trajectory::default(); options.track.len()],
            options,
            arrow_scale: None,
            rec,
            domain: scene.setup.domain.clone(),
            colours: scene.colours.clone(),
            slab: Slab::for_scene(scene),
            x_range: scene.view.wall_x_range,
            line_radius: (0.35 * point_radius) as f32,
            scene_point_radius: point_radius,
            point_radius,
            classes: Vec::new(),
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

    /// Checks the live connections every step, as the planar recorder does.
    pub fn watching(mut self, watch: ConnectionWatch, warn: WarningSink) -> SpaceRecorder {
        self.watcher = Watcher { watch, warn };
        self
    }

    fn log_walls(&self) -> Result<(), ObserverError> {
        let strips: Vec<Vec<[f32; 3]>> = self
            .domain
            .solids()
            .flat_map(|(solid, _)| wireframe(solid, self.x_range))
            .map(|strip| strip.into_iter().map(as_f32).collect())
            .collect();
        self.rec.log_static(
            paths::SPACE_WALLS,
            &rerun::LineStrips3D::new(strips)
                .with_colors([rerun_colour(WALL_RGB)])
                .with_radii([0.5 * self.line_radius]),
        )?;
        // The slab's plane cuts a solid swept like the outer one in its section: through the
        // axis of a revolution, across an extrusion. (An obstacle about another axis is drawn
        // only in 3D.)
        let outer_sweep = self.domain.outer().sweep();
        let cut: Vec<Vec<[f32; 2]>> = self
            .domain
            .solids()
            .filter(|(solid, _)| solid.sweep() == outer_sweep)
            .flat_map(|(solid, _)| solid.section().polylines(1e-4, self.x_range))
            .map(|line| line.iter().map(|p| [p.x as f32, p.y as f32]).collect())
            .collect();
        self.rec.log_static(
            paths::SLAB_WALLS,
            &rerun::LineStrips2D::new(cut)
                .with_colors([rerun_colour(WALL_RGB)])
                .with_radii([self.line_radius]),
        )?;
        Ok(())
    }

    /// Force and projected-velocity arrows for the particles within a few radii of ∂Ω, drawn as
    /// in the plane: the velocity inside the wider force arrow.
    fn log_arrows(
        &mut self,
        frame: &Frame<'_, 3>,
        pos: &Positions<3>,
    ) -> Result<(), ObserverError> {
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
        let point_radius = self.point_radius;
        let radius = (0.25 * point_radius) as f32;
        self.rec.log(
            paths::SPACE_FORCE_ARROWS,
            &rerun::Arrows3D::from_vectors(force_vectors)
                .with_origins(origins.clone())
                .with_radii([1.8 * radius])
                .with_colors([rerun_colour(FORCE_ARROW_RGB)]),
        )?;
        self.rec.log(
            paths::SPACE_VELOCITY_ARROWS,
            &rerun::Arrows3D::from_vectors(velocity_vectors)
                .with_origins(origins)
                .with_radii([radius])
                .with_colors([rerun_colour(VELOCITY_ARROW_RGB)]),
        )?;
        Ok(())
    }

    /// The tracked particles' series every step, and their trajectories with the positions.
    fn log_tracks(&mut self, frame: &Frame<'_, 3>) -> Result<(), ObserverError> {
        for (k, &id) in self.options.track.iter().enumerate() {
            let p = as_f32(frame.current.get(id));
            self.tracks[k].push(p);
            log_track_series(&self.rec, &self.domain, frame, id)?;
            if frame.positions.is_some() {
                let path = format!("{}/{id}", paths::SPACE_TRACKS);
                self.rec.log(
                    path.as_str(),
                    &rerun::LineStrips3D::new([self.tracks[k].strip(p)])
                        .with_radii([(0.3 * self.point_radius) as f32])
                        .with_colors([rerun_colour(TRACK_RGB)]),
                )?;
                self.rec.log(
                    format!("{path}/now"),
                    &rerun::Points3D::new([p])
                        .with_radii([(1.4 * self.point_radius) as f32])
                        .with_colors([rerun_colour(TRACK_RGB)])
                        .with_labels([format!("{id}")])
                        .with_show_labels(true),
                )?;
            }
        }
        Ok(())
    }

    fn log_positions(&self, frame: &Frame<'_, 3>, pos: &Positions<3>) -> Result<(), ObserverError> {
        self.rec.log(
            paths::SPACE_PARTICLES,
            &rerun::Points3D::update_fields()
                .with_positions(self.shown.ids(pos.len()).map(|i| as_f32(pos.get(i)))),
        )?;
        let on_wall = self.shown.on_wall(frame.contacts.states());
        // A sphere about the particle would hide it in 3D: the halo is a dot on its outer
        // side, just outside the wall, so that the particle's own colour shows around it.
        let outside = 1.1 * self.point_radius;
        self.rec.log(
            paths::SPACE_CONTACTS,
            &rerun::Points3D::update_fields()
                .with_positions(
                    on_wall
                        .iter()
                        .map(|&(i, _)| as_f32(pos.get(i) + outside * frame.contacts.normal(i))),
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
        let (mut points, mut classes) = (Vec::new(), Vec::new());
        for i in self.shown.ids(pos.len()) {
            if let Some(q) = self.slab.coordinates(pos.get(i)) {
                points.push(q);
                classes.push(rerun::components::ClassId::from(self.classes[i]));
            }
        }
        self.rec.log(
            paths::SLAB_PARTICLES,
            &rerun::Points2D::update_fields()
                .with_positions(points)
                .with_class_ids(classes),
        )?;
        Ok(())
    }
}

impl EnsembleLog<3> for SpaceRecorder {
    fn log_ensemble(&mut self, statistics: &EnsembleStatistics<3>) -> Result<(), ObserverError> {
        log_ensemble(&self.rec, statistics)?;
        self.rec.flush_with_timeout(self.flush_timeout)?;
        Ok(())
    }
}

impl Observer<3> for SpaceRecorder {
    fn start(&mut self, run: &RunInfo<'_, 3>) -> Result<(), ObserverError> {
        self.rec
            .log_static(paths::SPACE, &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        self.rec.log_static(
            paths::SLAB_PLANE,
            &rerun::Transform3D::from_scale((1.0, -1.0, 1.0)),
        )?;
        for root in [paths::SPACE, paths::SLAB] {
            self.rec.log_static(root, &legend(&self.colours))?;
        }
        self.log_walls()?;
        self.classes = run
            .initial
            .iter()
            .enumerate()
            .map(|(i, p)| match &self.colours {
                Colouring::Rule(rule) => class_id(rule.group_of(p)),
                Colouring::Species(_) => species_class(self.colours.group_index(i, p)),
            })
            .collect();
        self.shown = Shown::choose(run.initial, self.options.display_points);
        self.point_radius =
            self.scene_point_radius * self.shown.radius_scale::<3>(run.initial.len());
        self.shown.log_ids(&self.rec, paths::SPACE_PARTICLES)?;
        self.rec.log_static(
            paths::SPACE_PARTICLES,
            &rerun::Points3D::update_fields()
                .with_class_ids(
                    self.shown
                        .ids(run.initial.len())
                        .map(|i| rerun::components::ClassId::from(self.classes[i])),
                )
                .with_radii([self.point_radius as f32]),
        )?;
        self.rec.log_static(
            paths::SPACE_CONTACTS,
            &rerun::Points3D::update_fields()
                .with_radii([0.55 * self.point_radius as f32])
                .with_show_labels(false),
        )?;
        self.rec.log_static(
            paths::SLAB_PARTICLES,
            &rerun::Points2D::update_fields()
                .with_radii([self.point_radius as f32])
                .with_draw_order(31.0),
        )?;
        log_track_styles(&self.rec, &self.options.track)?;
        log_series_styles(&self.rec)
    }

    fn frame(&mut self, frame: &Frame<'_, 3>) -> Result<(), ObserverError> {
        self.rec.set_time_sequence("step", frame.step as i64);
        self.watcher.check(&self.rec, paths::EVENTS, frame.step)?;
        self.rec.set_duration_secs("sim_time", frame.time);
        log_step(
            &self.rec,
            frame,
            self.noise.as_deref(),
            &self.options.track,
            false,
        )?;
        if !self.options.track.is_empty() {
            self.log_tracks(frame)?;
        }
        if let (true, Some(pos)) = (self.options.arrows, frame.positions) {
            self.log_arrows(frame, pos)?;
        }
        if let Some(pos) = frame.positions {
            self.log_positions(frame, pos)?;
        }
        Ok(())
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.watcher
            .check(&self.rec, paths::EVENTS, summary.steps)?;
        self.rec.flush_with_timeout(self.flush_timeout)?;
        self.watcher
            .check(&self.rec, paths::EVENTS, summary.steps)?;
        Ok(())
    }
}
