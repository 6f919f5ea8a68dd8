//! `[initial]`: random points with a separation, a grid, or explicit points, in the plane or in
//! space.

use super::error::{invalid, SceneError};
use super::file::{InitialSpec, RegionSpec};
use super::values::{finite_point, length, positive};
use crate::physics::geometry::BoundaryQuery;
use crate::physics::initial::{self, side_of, Region};
use crate::physics::vectors::Vector;
use crate::physics::Initial;

/// "below and left of" in the plane; in space the box has a third side.
fn below<const D: usize>() -> &'static str {
    if D == 3 {
        "min must lie below max in every coordinate"
    } else {
        "min must lie below and left of max"
    }
}

/// Whether `min` lies below `max` in every coordinate.
fn ordered<const D: usize>(min: Vector<D>, max: Vector<D>) -> bool {
    (0..D).all(|k| min[k] < max[k])
}

/// How X° is made, checked against Ω and n.
pub(super) fn initial<const D: usize>(
    spec: InitialSpec<D>,
    domain: &impl BoundaryQuery<D>,
    n: usize,
) -> Result<Initial<D>, SceneError> {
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
                    if !ordered(min, max) {
                        return Err(invalid("initial.region", below::<D>()));
                    }
                    Region::Rectangle { min, max }
                }
            };
            let separation = match (separation, separation_per_spacing) {
                (Some(separation), None) => length("initial.separation", separation)?,
                (None, Some(fraction)) => {
                    positive("initial.separation_per_spacing", fraction)?
                        * side_of::<D>(region.measure() / n as f64)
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
            if !ordered(min, max) {
                return Err(invalid("initial", below::<D>()));
            }
            // The grid has about extent/spacing cells per side; degenerate or astronomically
            // stretched boxes give no sensible count.
            let extent = max - min;
            let spacing = side_of::<D>(extent.product() / n as f64);
            let cells = extent.max() / spacing;
            if !(spacing > 0.0 && spacing.is_finite() && cells < 1e9) {
                let sides: Vec<String> = extent.iter().map(|e| e.to_string()).collect();
                return Err(invalid(
                    "initial",
                    format!(
                        "a {} {} gives no usable grid for {} particles",
                        sides.join(" × "),
                        if D == 3 { "box" } else { "rectangle" },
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
