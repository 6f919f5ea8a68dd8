//! The walls of a scene: `[[boundary]]` curves in the plane, `[[surface]]`s in space (a planar
//! section turned about an axis or extruded along x₃), and what the other sections ask of them.

use super::boundary;
use super::error::{invalid, SceneError};
use super::file::{BoundarySpec, RoleSpec, SurfaceSpec, SweepSpec};
use super::values::finite_vector;
use crate::physics::geometry::{Domain, Domain3, Solid, Sweep, Walls};

/// What a scene needs of its walls beyond the integrators' [`Walls`]: how they are read from the
/// file, and their width and measure for the checks and the view.
pub trait SceneWalls<const D: usize>: Walls<D> + Clone + std::fmt::Debug + PartialEq {
    /// Ω from the file's `[[boundary]]` curves or `[[surface]]`s.
    fn from_file(boundary: &[BoundarySpec], surface: &[SurfaceSpec]) -> Result<Self, SceneError>;

    /// The widest gap between the walls, where Ω has one.
    fn width(&self) -> Option<f64>;

    /// The area (in space, the volume) of a bounded Ω where it is known.
    fn measure(&self) -> Option<f64>;
}

impl SceneWalls<2> for Domain {
    fn from_file(boundary: &[BoundarySpec], surface: &[SurfaceSpec]) -> Result<Domain, SceneError> {
        if !surface.is_empty() {
            return Err(invalid(
                "surface",
                "[[surface]]s bound Ω in space: say dimension = 3, or bound a planar Ω with [[boundary]] curves",
            ));
        }
        boundary::domain(boundary)
    }

    fn width(&self) -> Option<f64> {
        Domain::width(self)
    }

    fn measure(&self) -> Option<f64> {
        self.area()
    }
}

impl SceneWalls<3> for Domain3 {
    fn from_file(
        boundary: &[BoundarySpec],
        surface: &[SurfaceSpec],
    ) -> Result<Domain3, SceneError> {
        if !boundary.is_empty() {
            return Err(invalid(
                "boundary",
                "[[boundary]] curves bound Ω in the plane; in space (dimension = 3) give [[surface]]s, each a section of such curves turned about an axis or extruded",
            ));
        }
        let Some((first, rest)) = surface.split_first() else {
            return Err(invalid(
                "surface",
                "missing: a scene in space needs at least one [[surface]]",
            ));
        };
        if first.role != RoleSpec::Outer {
            return Err(invalid(
                "surface #1.role",
                "the first surface bounds Ω from outside: role = \"outer\"; the obstacles (role = \"hole\") follow it",
            ));
        }
        let outer = solid(1, first)?;
        let obstacles = rest
            .iter()
            .enumerate()
            .map(|(k, spec)| {
                if spec.role != RoleSpec::Hole {
                    return Err(invalid(
                        format!("surface #{}.role", k + 2),
                        "only the first surface is the outer one; the others are obstacles: role = \"hole\"",
                    ));
                }
                solid(k + 2, spec)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Domain3::new(outer, obstacles)?)
    }

    fn width(&self) -> Option<f64> {
        // The outer section's width is the outer solid's (a revolution's section is symmetric
        // about the axis); obstacles only narrow it, so the check it serves stays conservative
        // about refusing.
        self.outer().section().width()
    }

    fn measure(&self) -> Option<f64> {
        None
    }
}

/// Surface number `surface` (from 1) as a solid.
fn solid(surface: usize, spec: &SurfaceSpec) -> Result<Solid, SceneError> {
    let field = |key: &str| format!("surface #{surface}.{key}");
    let section = boundary::domain(&spec.section).map_err(|problem| SceneError::InSurface {
        surface,
        problem: Box::new(problem),
    })?;
    let sweep = match spec.sweep {
        SweepSpec::Revolution => {
            let axis = finite_vector(&field("axis"), spec.axis.unwrap_or([1.0, 0.0, 0.0]))?;
            let length = axis.norm();
            if !(length > 0.0 && length.is_finite()) {
                return Err(invalid(field("axis"), "must be a non-zero direction"));
            }
            Sweep::Revolution {
                origin: finite_vector(&field("origin"), spec.origin.unwrap_or([0.0; 3]))?,
                axis: axis / length,
            }
        }
        SweepSpec::Extrusion => {
            if spec.axis.is_some() || spec.origin.is_some() {
                return Err(invalid(
                    field("axis"),
                    "an extrusion runs along x₃ and takes no axis or origin",
                ));
            }
            Sweep::Extrusion
        }
    };
    Ok(Solid::new(surface, section, sweep)?)
}
