//! The geometry's absolute tolerances: when a particle is on the wall, and how close two walls
//! may come.

/// A particle counts as on ∂Ω within this distance of it. Projected particles sit on the wall to
/// round-off (about 1e-16 for unit-sized domains); anything further in has left it.
pub const ON_WALL_TOLERANCE: f64 = 1e-10;

/// Walls closer than this to each other count as touching, except where they join: the smallest
/// wall radius and fillet are as large (see the scene's limits), so that a fillet's own two ends
/// never count.
pub const MIN_WALL_GAP: f64 = 1e-6;
