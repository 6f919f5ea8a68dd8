//! `[view]`: how a scene is drawn, which is no part of its physics: the particles' radius and
//! where unbounded walls are drawn.

use super::error::{invalid, SceneError};
use super::file::ViewSpec;
use super::values::{finite, length};
use super::walls::SceneWalls;
use crate::physics::initial::side_of;
use crate::physics::vectors::Vector;
use crate::physics::Initial;

/// How the recording and the figures draw a scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewSettings {
    /// Drawn radius of a particle.
    pub point_radius: f64,
    /// x range over which unbounded walls are drawn while the run is live.
    pub wall_x_range: (f64, f64),
}

/// The area (in space, the volume) of the region `rule` places `n` particles in.
fn initial_measure<const D: usize>(rule: &Initial<D>) -> f64 {
    match rule {
        Initial::Uniform { region, .. } => region.measure(),
        Initial::Grid { min, max } => (max - min).product(),
        Initial::Points(points) => {
            let (lo, hi) = points.iter().fold(
                (
                    Vector::<D>::repeat(f64::INFINITY),
                    Vector::<D>::repeat(f64::NEG_INFINITY),
                ),
                |(lo, hi), p| (lo.inf(p), hi.sup(p)),
            );
            (hi - lo).product().max(f64::MIN_POSITIVE)
        }
        Initial::Species(species) => species.iter().map(|(_, r)| initial_measure(r)).sum(),
    }
}

/// Area (volume) per particle where `n` particles placed by `rule` are densest: initially, or
/// spread over all of Ω.
fn densest_measure<const D: usize>(
    domain: &impl SceneWalls<D>,
    rule: &Initial<D>,
    n: usize,
) -> f64 {
    let measure = initial_measure(rule);
    domain
        .measure()
        .map_or(measure, |a| a.min(measure))
        .max(0.0)
        / n as f64
}

/// The view settings: the file's, or from the initial data's density and Ω's extent.
pub(super) fn settings<const D: usize>(
    spec: &ViewSpec,
    domain: &impl SceneWalls<D>,
    initial: &Initial<D>,
    n: usize,
) -> Result<ViewSettings, SceneError> {
    // Area (volume) per particle where they are densest: initially, or spread over all of Ω.
    let measure_per_particle = match initial {
        Initial::Species(species) => species
            .iter()
            .map(|(count, rule)| densest_measure(domain, rule, *count))
            .fold(f64::INFINITY, f64::min),
        rule => densest_measure(domain, rule, n),
    };
    let point_radius = match spec.point_radius {
        Some(r) => length("view.point_radius", r)?,
        None => 0.3 * side_of::<D>(measure_per_particle),
    };
    // A region so small that its area underflows has no room for particles.
    if !(point_radius.is_finite() && point_radius > 0.0) {
        return Err(invalid(
            "initial",
            format!(
                "the particles' region has no area to place {} particles in",
                n
            ),
        ));
    }
    let (lo, hi) = domain.finite_bounding_box();
    let wall_x_range = match spec.x_range {
        Some([a, b]) if finite("view.x_range", a)? < finite("view.x_range", b)? => (a, b),
        Some(_) => {
            return Err(invalid(
                "view.x_range",
                "must be [low, high] with low < high",
            ))
        }
        None => (lo[0], hi[0]),
    };
    Ok(ViewSettings {
        point_radius,
        wall_x_range,
    })
}
