//! `[view]`: how a scene is drawn, which is no part of its physics: the particles' radius and
//! where unbounded walls are drawn.

use super::error::{invalid, SceneError};
use super::file::ViewSpec;
use super::values::{finite, length};
use crate::physics::geometry::Domain;
use crate::physics::vectors::Vec2;
use crate::physics::Initial;

/// How the recording and the figures draw a scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewSettings {
    /// Drawn radius of a particle.
    pub point_radius: f64,
    /// x range over which unbounded walls are drawn while the run is live.
    pub wall_x_range: (f64, f64),
}

/// The view settings: the file's, or from the initial data's density and Ω's extent.
pub(super) fn settings(
    spec: &ViewSpec,
    domain: &Domain,
    initial: &Initial,
    n: usize,
) -> Result<ViewSettings, SceneError> {
    let initial_area = match initial {
        Initial::Uniform { region, .. } => region.area(),
        Initial::Grid { min, max } => (max.x - min.x) * (max.y - min.y),
        Initial::Points(points) => {
            let (lo, hi) = points.iter().fold(
                (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY)),
                |(lo, hi), p| (lo.inf(p), hi.sup(p)),
            );
            ((hi.x - lo.x) * (hi.y - lo.y)).max(f64::MIN_POSITIVE)
        }
    };
    // Area per particle where they are densest: initially, or spread over all of Ω.
    let area_per_particle = domain
        .area()
        .map_or(initial_area, |a| a.min(initial_area))
        .max(0.0)
        / n as f64;
    let point_radius = match spec.point_radius {
        Some(r) => length("view.point_radius", r)?,
        None => 0.3 * area_per_particle.sqrt(),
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
        None => (lo.x, hi.x),
    };
    Ok(ViewSettings {
        point_radius,
        wall_x_range,
    })
}
