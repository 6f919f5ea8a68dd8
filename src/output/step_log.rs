//! What every recording logs alike, in the plane and in space: the legend of the particle
//! classes, the per-step series of energy, contacts and step diagnostics, and the event log.

use super::palette::{
    rerun_colour, species_class, ATTACHED_RGB, BLUE_CLASS, BLUE_RGB, CLOSEST_RGB, DETACHING_CLASS,
    DETACHING_RGB, DT_RGB, ENERGY_CHANGE_RGB, ENERGY_RGB, MAX_PUSH_RGB, RED_CLASS, RED_RGB,
    REJECTED_RGB, SLIDING_CLASS, SLIDING_RGB, STEP_OVER_CLOSEST_RGB,
};
use super::paths;
use crate::physics::contact::{EventKind, DETACH_ANGLE_WARNING_DEGREES};
use crate::physics::geometry::BoundaryQuery;
use crate::physics::observer::{Frame, ObserverError};
use crate::physics::vectors::{Positions, Vector};
use crate::scene::Colouring;
use rerun::RecordingStream;

/// The legend: the colour groups (red and blue, or the species) and the contact halos.
pub(super) fn legend<const D: usize>(colours: &Colouring<D>) -> rerun::AnnotationContext {
    let colour = |c: [u8; 3]| rerun::Rgba32::from_rgb(c[0], c[1], c[2]);
    let halos = [
        (
            SLIDING_CLASS,
            "on ∂Ω, pushed outward (F·ν > 0): sliding".to_string(),
            colour(SLIDING_RGB),
        ),
        (
            DETACHING_CLASS,
            "on ∂Ω, not pushed (F·ν ≤ 0): free to leave".to_string(),
            colour(DETACHING_RGB),
        ),
    ];
    let classes: Vec<(u16, String, rerun::Rgba32)> = match colours {
        Colouring::Rule(rule) => {
            let (red, blue) = rule.legend();
            [
                (RED_CLASS, red, colour(RED_RGB)),
                (BLUE_CLASS, blue, colour(BLUE_RGB)),
            ]
            .into_iter()
            .chain(halos)
            .collect()
        }
        Colouring::Species(species) => species
            .iter()
            .enumerate()
            .map(|(k, s)| (species_class(k), s.name.clone(), colour(s.rgb)))
            .chain(halos)
            .collect(),
    };
    rerun::AnnotationContext::new(
        classes
            .iter()
            .map(|(id, label, rgb)| (*id, label.as_str(), *rgb)),
    )
}

/// The names and colours of the per-step series.
pub(super) fn log_series_styles(rec: &RecordingStream) -> Result<(), ObserverError> {
    rec.log_static(
        paths::ENERGY,
        &rerun::SeriesLines::new()
            .with_names(["E(X)"])
            .with_colors([rerun_colour(ENERGY_RGB)]),
    )?;
    for (path, name, rgb) in [
        (paths::ON_BOUNDARY, "on ∂Ω", SLIDING_RGB),
        (paths::ATTACHED, "attached in the step", ATTACHED_RGB),
        (paths::DETACHED, "detached in the step", DETACHING_RGB),
        (
            paths::MAX_PUSH,
            "max F·ν of sliding particles",
            MAX_PUSH_RGB,
        ),
        (paths::ENERGY_CHANGE, "ΔE per step", ENERGY_CHANGE_RGB),
        (paths::CLOSEST, "closest pair distance", CLOSEST_RGB),
        (paths::DT, "Δt", DT_RGB),
        (paths::REJECTED, "rejected attempts", REJECTED_RGB),
        (
            paths::STEP_OVER_CLOSEST,
            "largest step / closest distance",
            STEP_OVER_CLOSEST_RGB,
        ),
    ] {
        rec.log_static(
            path,
            &rerun::SeriesLines::new()
                .with_names([name])
                .with_colors([rerun_colour(rgb)]),
        )?;
    }
    Ok(())
}

/// "(0.12345, −0.50000)": a position in an event's line, five decimals per coordinate.
fn coordinates<const D: usize>(p: Vector<D>) -> String {
    let parts: Vec<String> = p.iter().map(|c| format!("{c:.5}")).collect();
    format!("({})", parts.join(", "))
}

/// One step's series and messages: E and the contact and step diagnostics, the energy alarm, the
/// note on noise, the run's warning and the wall events (with noise, only the `track`ed
/// particles'), the same in the plane and in space.
pub(super) fn log_step<const D: usize>(
    rec: &RecordingStream,
    frame: &Frame<'_, D>,
    noise: Option<&[f64]>,
    track: &[usize],
    ensemble: bool,
) -> Result<(), ObserverError> {
    rec.log(paths::ENERGY, &rerun::Scalars::single(frame.energy))?;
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
        (paths::DT, frame.step_taken),
        (paths::REJECTED, frame.rejected as f64),
    ] {
        rec.log(path, &rerun::Scalars::single(value))?;
    }
    if let Some(change) = frame.energy_change {
        rec.log(paths::ENERGY_CHANGE, &rerun::Scalars::single(change))?;
        if frame.energy_rose {
            rec.log(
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
    if let (0, Some(temperatures)) = (frame.step, noise) {
        let listed = temperatures
            .iter()
            .map(|t| format!("{t}"))
            .collect::<Vec<_>>()
            .join(", ");
        rec.log(
                paths::EVENTS,
                &rerun::TextLog::new(format!(
                    "noise at T = {listed}: particles meet the wall in most steps, so wall events are counted per step (contacts/attached, contacts/detached) and listed here only for --track'ed particles; E fluctuates, so there is no alarm for a rise{}",
                    if ensemble {
                        " (the ensemble's mean E and its 95 % band are under ensemble/energy)"
                    } else {
                        " (--ensemble K gives the mean E with its 95 % band)"
                    }
                ))
                .with_level(rerun::TextLogLevel::INFO),
            )?;
    }
    if let Some(warning) = frame.warning {
        rec.log(
            paths::EVENTS,
            &rerun::TextLog::new(format!("step {}: {warning}", frame.step))
                .with_level(rerun::TextLogLevel::WARN),
        )?;
    }
    let listed = |particle: &usize| noise.is_none() || track.contains(particle);
    for event in contacts.events().iter().filter(|e| listed(&e.particle)) {
        let p = event.position;
        let (text, level) = match event.kind {
            EventKind::Attach => (
                format!(
                    "step {}: particle {} attached to ∂Ω at {}, t = {}",
                    frame.step,
                    event.particle,
                    coordinates(p),
                    frame.time
                ),
                rerun::TextLogLevel::INFO,
            ),
            EventKind::Detach {
                angle_degrees,
                blames_the_step,
            } => {
                // With noise a particle leaves the wall at any angle: Prop. 2.5 is about
                // the deterministic flow.
                let warn = noise.is_none()
                    && blames_the_step
                    && angle_degrees > DETACH_ANGLE_WARNING_DEGREES;
                (
                    format!(
                        "step {}: particle {} left ∂Ω from {} by t = {}, at {:.2}° to the wall{}",
                        frame.step,
                        event.particle,
                        coordinates(p),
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
        rec.log(paths::EVENTS, &rerun::TextLog::new(text).with_level(level))?;
    }
    Ok(())
}

/// The names of the `track`ed particles' series.
pub(super) fn log_track_styles(
    rec: &RecordingStream,
    track: &[usize],
) -> Result<(), ObserverError> {
    for &id in track {
        let base = format!("{}/{id}", paths::TRACKS_SERIES);
        for (series, what) in [("distance_to_wall", "distance to ∂Ω"), ("f_dot_nu", "F·ν")] {
            rec.log_static(
                format!("{base}/{series}"),
                &rerun::SeriesLines::new().with_names([format!("particle {id}: {what}")]),
            )?;
        }
    }
    Ok(())
}

/// A tracked particle's distance to ∂Ω and the outward push F·ν at its nearest wall point, this
/// step.
pub(super) fn log_track_series<const D: usize>(
    rec: &RecordingStream,
    domain: &impl BoundaryQuery<D>,
    frame: &Frame<'_, D>,
    id: usize,
) -> Result<(), ObserverError> {
    let b = domain.nearest(frame.current.get(id));
    let base = format!("{}/{id}", paths::TRACKS_SERIES);
    rec.log(
        format!("{base}/distance_to_wall"),
        &rerun::Scalars::single(-b.signed_distance),
    )?;
    rec.log(
        format!("{base}/f_dot_nu"),
        &rerun::Scalars::single(frame.forces.get(id).dot(&b.normal)),
    )?;
    Ok(())
}

/// The force F and the projected velocity P(x, F) of the particles within four drawn radii of
/// ∂Ω, each as `[f32; D]` arrows from the particle, at `scale` × the force: the scale is fixed
/// at the first frame (six radii for the median force), so that lengths compare across steps.
pub(super) struct WallArrows<const D: usize> {
    pub(super) origins: Vec<[f32; D]>,
    pub(super) forces: Vec<[f32; D]>,
    pub(super) velocities: Vec<[f32; D]>,
}

/// The [`WallArrows`] of the `shown` particles of a frame whose positions are `pos`.
pub(super) fn wall_arrows<const D: usize>(
    domain: &impl BoundaryQuery<D>,
    frame: &Frame<'_, D>,
    pos: &Positions<D>,
    shown: impl Iterator<Item = usize>,
    point_radius: f64,
    scale: &mut Option<f64>,
) -> WallArrows<D> {
    let forces = frame.forces;
    let scale = *scale.get_or_insert_with(|| {
        let mut magnitudes: Vec<f64> = forces.iter().map(|f| f.norm()).collect();
        magnitudes.sort_by(f64::total_cmp);
        let median = magnitudes[magnitudes.len() / 2].max(f64::MIN_POSITIVE);
        6.0 * point_radius / median
    });
    let near = 4.0 * point_radius;
    let as_f32 = |v: Vector<D>| -> [f32; D] { std::array::from_fn(|k| v[k] as f32) };
    let mut arrows = WallArrows {
        origins: Vec::new(),
        forces: Vec::new(),
        velocities: Vec::new(),
    };
    for i in shown {
        let p = pos.get(i);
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
        arrows.origins.push(as_f32(p));
        arrows.forces.push(as_f32(scale * f));
        arrows.velocities.push(as_f32(scale * velocity));
    }
    arrows
}
