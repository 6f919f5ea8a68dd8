//! The queries a boundary answers: its nearest point to any point, and what follows from it
//! (signed distance, inside or not, projection). One required method, the rest provided, so
//! that every kind of domain answers them alike.

use crate::physics::vectors::Vec2;

/// The nearest boundary point to a query point, with everything the dynamics needs from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryPoint {
    /// The nearest point of ∂Ω.
    pub point: Vec2,
    /// Outward unit normal at `point`.
    pub normal: Vec2,
    /// Negative inside Ω, positive outside, |·| the Euclidean distance to ∂Ω.
    pub signed_distance: f64,
    /// |curvature| of ∂Ω at `point` (1/radius on arcs, 0 on straight pieces).
    pub curvature: f64,
}

/// A boundary that knows its nearest point to any point of the plane.
pub trait BoundaryQuery {
    /// Nearest boundary point, outward normal there and signed distance.
    fn nearest(&self, p: Vec2) -> BoundaryPoint;

    /// Negative inside Ω, positive outside, |·| the distance to ∂Ω.
    fn signed_distance(&self, p: Vec2) -> f64 {
        self.nearest(p).signed_distance
    }

    /// Whether `p` lies in the closure of Ω.
    fn contains(&self, p: Vec2) -> bool {
        self.signed_distance(p) <= 0.0
    }

    /// `p` itself when it lies in Ω̄, otherwise its nearest boundary point (the projection
    /// along the normal of the paper's scheme).
    fn project(&self, p: Vec2) -> Vec2 {
        let nearest = self.nearest(p);
        if nearest.signed_distance > 0.0 {
            nearest.point
        } else {
            p
        }
    }
}
