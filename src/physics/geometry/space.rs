//! A domain of space: one solid, with bounded solids (obstacles) cut out of it. Obstacles of the
//! same kind as the outer solid can also be holes of its section; separate obstacles let a ball
//! sit in a square duct or a ring in a pipe off its axis.

use super::error::GeometryError;
use super::query::{BoundaryPoint, BoundaryQuery, Walls};
use super::solid::Solid;
use super::tolerances::MIN_WALL_GAP;
use crate::physics::vectors::Vec3;

/// Ω ⊂ R³: the outer solid less its obstacles.
#[derive(Debug, Clone, PartialEq)]
pub struct Domain3 {
    outer: Solid,
    obstacles: Vec<Solid>,
}

/// How many sample spacings make up an obstacle's size in the separation check: the check is
/// exact for walls further apart than one spacing, and refuses the rest.
const SAMPLES_ACROSS: f64 = 200.0;

impl Domain3 {
    /// Cuts the obstacles out of `outer`. Each obstacle must be bounded and lie inside the outer
    /// solid and outside every other obstacle with room to spare: its surface is sampled with
    /// neighbours at most h apart (h = its size / 200), and each sample must lie at least
    /// h + [`MIN_WALL_GAP`] from the other walls. The signed distances are 1-Lipschitz, so this
    /// proves that no wall crosses or touches another between the samples. Surfaces are numbered
    /// from 1, the outer solid first.
    pub fn new(outer: Solid, obstacles: Vec<Solid>) -> Result<Domain3, GeometryError> {
        for (k, obstacle) in obstacles.iter().enumerate() {
            let surface = k + 2;
            if !obstacle.is_bounded() {
                return Err(GeometryError::ObstacleUnbounded { surface });
            }
            let (lo, hi) = bounding_box(&obstacle.surface_points(size_probe(obstacle), 0.0));
            let spacing = (hi - lo).norm() / SAMPLES_ACROSS;
            let clearance = spacing + MIN_WALL_GAP;
            for p in obstacle.surface_points(spacing, 0.0) {
                let outer_depth = -outer.signed_distance(p);
                if outer_depth < clearance {
                    return Err(GeometryError::SurfacesMeet {
                        surface,
                        other: 1,
                        at: [p.x, p.y, p.z],
                        clearance,
                    });
                }
                for (j, other) in obstacles.iter().enumerate() {
                    if j != k && other.signed_distance(p) < clearance {
                        return Err(GeometryError::SurfacesMeet {
                            surface,
                            other: j + 2,
                            at: [p.x, p.y, p.z],
                            clearance,
                        });
                    }
                }
            }
        }
        Ok(Domain3 { outer, obstacles })
    }

    /// The outer solid.
    pub fn outer(&self) -> &Solid {
        &self.outer
    }

    /// The obstacles, in order (surfaces 2, 3, …).
    pub fn obstacles(&self) -> &[Solid] {
        &self.obstacles
    }

    /// Every solid with whether it is an obstacle, surface 1 first.
    pub fn solids(&self) -> impl Iterator<Item = (&Solid, bool)> {
        std::iter::once((&self.outer, false)).chain(self.obstacles.iter().map(|s| (s, true)))
    }

    /// Whether Ω is bounded.
    pub fn is_bounded(&self) -> bool {
        self.outer.is_bounded()
    }

    /// Smallest radius of curvature of any wall.
    pub fn min_curvature_radius(&self) -> Option<f64> {
        self.solids()
            .filter_map(|(solid, _)| solid.min_curvature_radius())
            .reduce(f64::min)
    }

    /// Bounding box of the walls' finite part (an extrusion counts over |x₃| ≤ its section's
    /// size), from points of the walls about 1/100 of its size apart.
    pub fn finite_bounding_box(&self) -> (Vec3, Vec3) {
        let spacing = size_probe(&self.outer);
        let (lo, hi) = self.outer.section().finite_bounding_box();
        let half_length = (hi - lo).norm();
        bounding_box(&self.outer.surface_points(spacing, half_length))
    }
}

/// A coarse spacing for a first look at a solid: 1/100 of its section's size.
fn size_probe(solid: &Solid) -> f64 {
    let (lo, hi) = solid.section().finite_bounding_box();
    ((hi - lo).norm() / 100.0).max(1e-6)
}

fn bounding_box(points: &[Vec3]) -> (Vec3, Vec3) {
    points.iter().fold(
        (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    )
}

impl Walls<3> for Domain3 {
    fn min_curvature_radius(&self) -> Option<f64> {
        Domain3::min_curvature_radius(self)
    }

    fn finite_bounding_box(&self) -> (Vec3, Vec3) {
        Domain3::finite_bounding_box(self)
    }
}

impl BoundaryQuery<3> for Domain3 {
    /// The nearest of the solids' nearest points. Walls do not meet, so the segment from a point
    /// to the nearest wall crosses no other wall, and that wall's side is the point's side; an
    /// obstacle's inside is Ω's outside, so its sign and normal are turned round.
    fn nearest(&self, p: Vec3) -> BoundaryPoint<3> {
        let mut best = self.outer.nearest(p);
        for obstacle in &self.obstacles {
            let mut candidate = obstacle.nearest(p);
            if candidate.signed_distance.abs() < best.signed_distance.abs() {
                candidate.signed_distance = -candidate.signed_distance;
                candidate.normal = -candidate.normal;
                best = candidate;
            }
        }
        best
    }
}
