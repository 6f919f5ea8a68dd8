//! The queries a boundary answers: its nearest point to any point, and what follows from it
//! (signed distance, inside or not, projection). One required method, the rest provided, so
//! that every kind of domain answers them alike, in the plane (`D = 2`, the default) and in
//! space (`D = 3`).

use crate::physics::vectors::Vector;

/// The nearest boundary point to a query point, with everything the dynamics needs from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryPoint<const D: usize = 2> {
    /// The nearest point of ∂Ω.
    pub point: Vector<D>,
    /// Outward unit normal at `point`.
    pub normal: Vector<D>,
    /// Negative inside Ω, positive outside, |·| the Euclidean distance to ∂Ω.
    pub signed_distance: f64,
    /// |curvature| of ∂Ω at `point` (1/radius on arcs, 0 on straight pieces); on a surface the
    /// larger of its two principal curvatures.
    pub curvature: f64,
}

/// A boundary that knows its nearest point to any point of the plane (or of space).
pub trait BoundaryQuery<const D: usize = 2> {
    /// Nearest boundary point, outward normal there and signed distance.
    fn nearest(&self, p: Vector<D>) -> BoundaryPoint<D>;

    /// Negative inside Ω, positive outside, |·| the distance to ∂Ω.
    fn signed_distance(&self, p: Vector<D>) -> f64 {
        self.nearest(p).signed_distance
    }

    /// Whether `p` lies in the closure of Ω.
    fn contains(&self, p: Vector<D>) -> bool {
        self.signed_distance(p) <= 0.0
    }

    /// `p` itself when it lies in Ω̄, otherwise its nearest boundary point (the projection
    /// along the normal of the paper's scheme).
    fn project(&self, p: Vector<D>) -> Vector<D> {
        let nearest = self.nearest(p);
        if nearest.signed_distance > 0.0 {
            nearest.point
        } else {
            p
        }
    }
}

/// Walls that the integrators step against: the nearest-point query, and the scale of the
/// walls' curvature and extent (how far a step may carry a particle before its projection
/// becomes ambiguous, and what counts as round-off next to them).
pub trait Walls<const D: usize = 2>: BoundaryQuery<D> + Sync {
    /// Smallest radius of curvature of any wall (`None` where every wall is flat).
    fn min_curvature_radius(&self) -> Option<f64>;

    /// Bounding box of the walls' finite part.
    fn finite_bounding_box(&self) -> (Vector<D>, Vector<D>);
}
