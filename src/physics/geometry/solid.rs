//! Walls in space made from walls in the plane. A solid is a planar section swept through space:
//! turned about an axis (a surface of revolution) or moved along the third axis (an extrusion).
//! A point of space has coordinates in the section, and its nearest wall point is the section's
//! nearest point carried back into space, so the 3D query inherits the 2D query's exactness.
//!
//! Why that holds for a revolution: a wall point at angle ψ about the axis, (u′, r′), lies at
//! squared distance (u − u′)² + ρ² + r′² − 2ρr′ cos(ψ − φ) from the point (u, ρ) at angle φ,
//! smallest at ψ = φ, where it is the planar distance in the point's own half-plane.

use super::domain::Domain;
use super::error::GeometryError;
use super::query::{BoundaryPoint, BoundaryQuery};
use super::tolerances::MIN_WALL_GAP;
use crate::physics::vectors::{Vec2, Vec3};

/// How a planar section fills space. The section is drawn in its own (u, v) plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sweep {
    /// The half-plane v ≥ 0 of the section turned about the line through `origin` along the unit
    /// vector `axis`: a point's section coordinates are its distance along the axis and its
    /// distance from it. The section must be mirror-symmetric about the axis wherever it reaches
    /// it, and meet it at right angles.
    Revolution {
        /// A point of the axis: u = 0 there.
        origin: Vec3,
        /// Unit direction of the axis: the section's u direction.
        axis: Vec3,
    },
    /// The section in the (x₁, x₂) plane moved along x₃ without end: (u, v) = (x₁, x₂).
    Extrusion,
}

/// Where a point of space sits relative to a sweep: its section coordinates and the directions
/// that carry section vectors back into space.
#[derive(Debug, Clone, Copy)]
struct Frame {
    /// Section coordinates of the point.
    section: Vec2,
    /// The point the section's origin stands for (the axis point or the point's own height).
    base: Vec3,
    /// Space direction of the section's u axis.
    along: Vec3,
    /// Space direction of the section's v axis.
    across: Vec3,
}

impl Frame {
    fn point(&self, q: Vec2) -> Vec3 {
        self.base + q.x * self.along + q.y * self.across
    }

    fn direction(&self, d: Vec2) -> Vec3 {
        d.x * self.along + d.y * self.across
    }
}

/// A unit vector at right angles to the unit vector `axis`: the radial direction used for points
/// on the axis itself, where every direction about it is equally near the wall.
fn perpendicular(axis: Vec3) -> Vec3 {
    let helper = if axis.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    (helper - helper.dot(&axis) * axis).normalize()
}

impl Sweep {
    /// The standard revolution: about the x₁ axis through the origin, so that the section is the
    /// solid's cut by the plane x₃ = 0 (as an extrusion's is too).
    pub fn about_x_axis() -> Sweep {
        Sweep::Revolution {
            origin: Vec3::zeros(),
            axis: Vec3::x(),
        }
    }

    fn frame(&self, p: Vec3) -> Frame {
        match *self {
            Sweep::Revolution { origin, axis } => {
                let offset = p - origin;
                let u = offset.dot(&axis);
                let radial = offset - u * axis;
                // Scaled before the norm so that distances from the axis near the bottom of the
                // floating-point range keep their precision instead of squaring to nothing.
                let scale = radial.amax();
                let (rho, across) = if scale > 0.0 {
                    let shape = radial / scale;
                    let length = shape.norm();
                    (scale * length, shape / length)
                } else {
                    (0.0, perpendicular(axis))
                };
                Frame {
                    section: Vec2::new(u, rho),
                    base: origin,
                    along: axis,
                    across,
                }
            }
            Sweep::Extrusion => Frame {
                section: Vec2::new(p.x, p.y),
                base: Vec3::new(0.0, 0.0, p.z),
                along: Vec3::x(),
                across: Vec3::y(),
            },
        }
    }
}

/// A planar domain swept through space: the points whose section coordinates lie in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Solid {
    section: Domain,
    sweep: Sweep,
}

impl Solid {
    /// Sweeps `section`, refusing revolutions whose surface would not be smooth: a section that
    /// reaches the axis must be its own mirror image there and cross it at right angles
    /// (anything else turns into a cone point or a wall of no thickness). `surface` numbers the
    /// solid in messages, from 1.
    pub fn new(surface: usize, section: Domain, sweep: Sweep) -> Result<Solid, GeometryError> {
        let axis = match sweep {
            Sweep::Revolution { axis, .. } => axis,
            Sweep::Extrusion => return Ok(Solid { section, sweep }),
        };
        if !(axis.iter().all(|c| c.is_finite()) && (axis.norm() - 1.0).abs() < 1e-12) {
            return Err(GeometryError::BadAxis {
                surface,
                axis: [axis.x, axis.y, axis.z],
            });
        }
        let solid = Solid { section, sweep };
        solid.check_axis(surface)?;
        Ok(solid)
    }

    /// The planar section.
    pub fn section(&self) -> &Domain {
        &self.section
    }

    /// How the section fills space.
    pub fn sweep(&self) -> Sweep {
        self.sweep
    }

    /// Whether the solid is bounded: a revolution of a bounded section.
    pub fn is_bounded(&self) -> bool {
        matches!(self.sweep, Sweep::Revolution { .. }) && self.section.is_bounded()
    }

    /// The section's wall as fine polylines, unbounded walls over their finite part widened by
    /// its size, as the planar crossing check covers them.
    fn section_lines(&self, max_chord_error: f64) -> Vec<Vec<Vec2>> {
        let (lo, hi) = self.section.finite_bounding_box();
        let margin = 1.0 + (hi - lo).norm();
        self.section
            .polylines(max_chord_error, (lo.x - margin, hi.x + margin))
    }

    /// Each section curve that comes within [`MIN_WALL_GAP`] of the axis must have its mirror
    /// image on the section's wall, and every crossing of the axis must be at right angles.
    fn check_axis(&self, surface: usize) -> Result<(), GeometryError> {
        for line in self.section_lines(1e-6) {
            if line.iter().all(|p| p.y >= MIN_WALL_GAP) {
                continue;
            }
            for p in &line {
                let mirror = Vec2::new(p.x, -p.y);
                if self.section.signed_distance(mirror).abs() > 1e-9 {
                    return Err(GeometryError::SectionNotSymmetric {
                        surface,
                        at: [p.x, p.y],
                    });
                }
            }
            for pair in line.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                if a.y * b.y > 0.0 {
                    continue;
                }
                let crossing = if a.y == b.y {
                    a
                } else {
                    a + (a.y / (a.y - b.y)) * (b - a)
                };
                let normal = self.section.nearest(crossing).normal;
                if normal.y.abs() > 1e-6 {
                    return Err(GeometryError::AxisNotCrossedSquarely {
                        surface,
                        at: [crossing.x, crossing.y],
                        angle_degrees: normal.y.abs().min(1.0).acos().to_degrees(),
                    });
                }
            }
        }
        Ok(())
    }

    /// Smallest radius of curvature of the surface: the section's own, and for a revolution the
    /// radii of its parallels, v / |n_v| (a circle of radius v about the axis curves the surface
    /// by n_v / v across the meridian), taken at the points of a polyline of the section with
    /// chords of 1e-5, so slightly above the true least value between them.
    pub fn min_curvature_radius(&self) -> Option<f64> {
        let meridian = self.section.min_curvature_radius();
        if matches!(self.sweep, Sweep::Extrusion) {
            return meridian;
        }
        let parallels = self
            .section_lines(1e-5)
            .into_iter()
            .flatten()
            .filter(|p| p.y > MIN_WALL_GAP)
            .filter_map(|p| {
                let normal = self.section.nearest(p).normal;
                (normal.y.abs() > 1e-12).then(|| p.y / normal.y.abs())
            })
            .reduce(f64::min);
        match (meridian, parallels) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// Points of the surface spread over it with neighbours at most about `spacing` apart: the
    /// section's wall (over its finite part) turned through the parallels, or moved over
    /// |x₃| ≤ `half_length` for an extrusion. Used to check solids against each other and to draw.
    pub fn surface_points(&self, spacing: f64, half_length: f64) -> Vec<Vec3> {
        let chord = (spacing * spacing / 8.0).min(1e-3);
        let lines = self.section_lines(chord);
        let mut out = Vec::new();
        for line in &lines {
            for p in refine(line, spacing) {
                match self.sweep {
                    Sweep::Revolution { origin, axis } => {
                        if p.y < 0.0 {
                            continue;
                        }
                        let e1 = perpendicular(axis);
                        let e2 = axis.cross(&e1);
                        let count =
                            ((std::f64::consts::TAU * p.y / spacing).ceil() as usize).max(1);
                        for k in 0..count {
                            let angle = std::f64::consts::TAU * k as f64 / count as f64;
                            let radial = angle.cos() * e1 + angle.sin() * e2;
                            out.push(origin + p.x * axis + p.y * radial);
                        }
                    }
                    Sweep::Extrusion => {
                        let count = (2.0 * half_length / spacing).ceil() as usize;
                        for k in 0..=count {
                            let z = -half_length + 2.0 * half_length * k as f64 / count as f64;
                            out.push(Vec3::new(p.x, p.y, z));
                        }
                    }
                }
            }
        }
        out
    }

    /// A parallel (for a revolution) or a cross-section outline at height `z` (for an extrusion)
    /// through the section point `at`, as a closed polyline of `count` points; the meridians are
    /// the section's own lines placed by [`Solid::meridian`].
    pub fn parallel(&self, at: Vec2, count: usize) -> Vec<Vec3> {
        match self.sweep {
            Sweep::Revolution { origin, axis } => {
                let e1 = perpendicular(axis);
                let e2 = axis.cross(&e1);
                (0..=count)
                    .map(|k| {
                        let angle = std::f64::consts::TAU * k as f64 / count as f64;
                        origin + at.x * axis + at.y * (angle.cos() * e1 + angle.sin() * e2)
                    })
                    .collect()
            }
            Sweep::Extrusion => vec![Vec3::new(at.x, at.y, 0.0)],
        }
    }

    /// The section polyline `line` placed in space at `angle` about the axis (revolutions,
    /// v ≥ 0 part only) or at height `angle` (extrusions).
    pub fn meridian(&self, line: &[Vec2], angle: f64) -> Vec<Vec3> {
        match self.sweep {
            Sweep::Revolution { origin, axis } => {
                let e1 = perpendicular(axis);
                let radial = angle.cos() * e1 + angle.sin() * axis.cross(&e1);
                line.iter()
                    .filter(|p| p.y >= 0.0)
                    .map(|p| origin + p.x * axis + p.y * radial)
                    .collect()
            }
            Sweep::Extrusion => line.iter().map(|p| Vec3::new(p.x, p.y, angle)).collect(),
        }
    }
}

/// `line` with points added so that neighbours are at most `spacing` apart.
fn refine(line: &[Vec2], spacing: f64) -> Vec<Vec2> {
    let mut out = Vec::with_capacity(line.len());
    for pair in line.windows(2) {
        let steps = (((pair[1] - pair[0]).norm() / spacing).ceil() as usize).max(1);
        for k in 0..steps {
            out.push(pair[0] + (k as f64 / steps as f64) * (pair[1] - pair[0]));
        }
    }
    out.extend(line.last());
    out
}

impl BoundaryQuery<3> for Solid {
    /// The section's nearest point to the point's section coordinates, carried back into space.
    /// A foot in the mirror half v < 0 (possible only for points on the axis, where the two are
    /// equally near) is replaced by its mirror image.
    fn nearest(&self, p: Vec3) -> BoundaryPoint<3> {
        let frame = self.sweep.frame(p);
        let mut foot = self.section.nearest(frame.section);
        if matches!(self.sweep, Sweep::Revolution { .. }) && foot.point.y < 0.0 {
            foot.point.y = -foot.point.y;
            foot.normal.y = -foot.normal.y;
        }
        let curvature = match self.sweep {
            Sweep::Revolution { .. } if foot.point.y > MIN_WALL_GAP => {
                foot.curvature.max(foot.normal.y.abs() / foot.point.y)
            }
            _ => foot.curvature,
        };
        BoundaryPoint {
            point: frame.point(foot.point),
            normal: frame.direction(foot.normal),
            signed_distance: foot.signed_distance,
            curvature,
        }
    }
}
