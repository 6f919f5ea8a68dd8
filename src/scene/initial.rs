//! `[initial]`: random points with a separation, a grid, or explicit points.

use super::error::{invalid, SceneError};
use super::file::{InitialSpec, RegionSpec};
use super::values::{finite_point, length, positive};
use crate::physics::geometry::Domain;
use crate::physics::initial::{self, Region};
use crate::physics::Initial;

/// How X° is made, checked against Ω and n.
pub(super) fn initial(spec: InitialSpec, domain: &Domain, n: usize) -> Result<Initial, SceneError> {
    Ok(match spec {
        InitialSpec::Uniform {
            region,
            separation,
            separation_per_spacing,
            max_attempts,
        } => {
            let region = match region {
                RegionSpec::Disk { center, radius } => Region::Disk {
                    center: finite_point("initial.region.center", center)?,
                    radius: length("initial.region.radius", radius)?,
                },
                RegionSpec::Rectangle { min, max } => {
                    let (min, max) = (
                        finite_point("initial.region.min", min)?,
                        finite_point("initial.region.max", max)?,
                    );
                    if min.x >= max.x || min.y >= max.y {
                        return Err(invalid(
                            "initial.region",
                            "min must lie below and left of max",
                        ));
                    }
                    Region::Rectangle { min, max }
                }
            };
            let separation = match (separation, separation_per_spacing) {
                (Some(separation), None) => length("initial.separation", separation)?,
                (None, Some(fraction)) => {
                    positive("initial.separation_per_spacing", fraction)?
                        * (region.area() / n as f64).sqrt()
                }
                _ => {
                    return Err(invalid(
                        "initial",
                        "give exactly one of separation (a distance) and separation_per_spacing (a multiple of the mean spacing)",
                    ))
                }
            };
            Initial::Uniform {
                region,
                separation,
                max_attempts: max_attempts.unwrap_or(2000 * n as u64),
            }
        }
        InitialSpec::Grid { min, max } => {
            let (min, max) = (
                finite_point("initial.min", min)?,
                finite_point("initial.max", max)?,
            );
            if min.x >= max.x || min.y >= max.y {
                return Err(invalid("initial", "min must lie below and left of max"));
            }
            // The grid has about extent/spacing cells per side; degenerate or astronomically
            // stretched rectangles give no sensible count.
            let (width, height) = (max.x - min.x, max.y - min.y);
            let spacing = (width * height / n as f64).sqrt();
            let cells = (width / spacing).max(height / spacing);
            if !(spacing > 0.0 && spacing.is_finite() && cells < 1e9) {
                return Err(invalid(
                    "initial",
                    format!(
                        "a {width} × {height} rectangle gives no usable grid for {} particles",
                        n
                    ),
                ));
            }
            Initial::Grid { min, max }
        }
        InitialSpec::Points { positions } => {
            if positions.len() != n {
                return Err(invalid(
                    "initial.positions",
                    format!("lists {} points but n = {}", positions.len(), n),
                ));
            }
            let points = positions
                .iter()
                .map(|&p| finite_point("initial.positions", p))
                .collect::<Result<Vec<_>, _>>()?;
            Initial::Points(initial::check_points(domain, &points)?)
        }
    })
}
