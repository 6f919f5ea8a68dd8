//! What can be wrong with a boundary, with the place it is wrong.

use super::tolerances::MIN_WALL_GAP;
use crate::physics::num::Num;

/// What is wrong with a boundary, and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// Two edges meet at an angle without a fillet.
    #[error("boundary #{contour}: sharp corner at ({:.6}, {:.6}) turning {turn_degrees:.3}°; the walls must be smooth (the nearest wall point must be unique), so give the corner a fillet radius", at[0], at[1])]
    SharpCorner {
        /// The boundary curve, counted from 1.
        contour: usize,
        /// Where.
        at: [f64; 2],
        /// How sharply it turns.
        turn_degrees: f64,
    },
    /// The path reverses its direction.
    #[error("boundary #{contour}: the path turns back on itself at ({:.6}, {:.6})", at[0], at[1])]
    Cusp {
        /// The boundary curve, counted from 1.
        contour: usize,
        /// Where.
        at: [f64; 2],
    },
    /// A fillet too large for the edges at its corner.
    #[error("boundary #{contour}: a fillet of radius {} does not fit at the corner at ({:.6}, {:.6}); the neighbouring edges are too short for it", Num(*radius), at[0], at[1])]
    FilletDoesNotFit {
        /// The boundary curve, counted from 1.
        contour: usize,
        /// Where.
        at: [f64; 2],
        /// The radius.
        radius: f64,
    },
    /// An edge of zero length.
    #[error("boundary #{contour}: edge {edge} has zero length")]
    DegenerateEdge {
        /// The boundary curve, counted from 1.
        contour: usize,
        /// The edge, counted from 1.
        edge: usize,
    },
    /// An arc whose end is not on its circle.
    #[error("boundary #{contour}: arc edge {edge} starts at radius {} from its centre but ends at radius {}", Num(*from_radius), Num(*to_radius))]
    ArcRadiusMismatch {
        /// The boundary curve, counted from 1.
        contour: usize,
        /// The edge, counted from 1.
        edge: usize,
        /// Its start's distance from the centre.
        from_radius: f64,
        /// Its end's distance from the centre.
        to_radius: f64,
    },
    /// A wall whose ends are not straight.
    #[error("boundary #{contour}: a wall that runs off to infinity must start and end with straight edges")]
    InfiniteEndsNeedLines {
        /// The boundary curve, counted from 1.
        contour: usize,
    },
    /// A path too short to enclose anything.
    #[error("boundary #{contour}: the path is not a closed curve: a closed path needs at least two edges (one edge and the closing edge back to its start enclose nothing), a wall at least one")]
    TooFewEdges {
        /// The boundary curve, counted from 1.
        contour: usize,
    },
    /// Consecutive pieces that do not meet.
    #[error("boundary #{contour}: pieces do not meet at ({:.6}, {:.6}) (gap {gap:e})", at[0], at[1])]
    NotClosed {
        /// The boundary curve, counted from 1.
        contour: usize,
        /// Where.
        at: [f64; 2],
        /// How far apart.
        gap: f64,
    },
    /// A radius that is not a positive finite number.
    #[error("boundary #{contour}: radius must be a positive finite number, got {}", Num(*radius))]
    BadRadius {
        /// The boundary curve, counted from 1.
        contour: usize,
        /// The radius.
        radius: f64,
    },
    /// Curves that cross.
    #[error("boundary #{contour} crosses {} at ({:.6}, {:.6}); walls may touch nothing but themselves at their own joints", crossed(*contour, *other), at[0], at[1])]
    Crossing {
        /// The boundary curve, counted from 1.
        contour: usize,
        /// The other curve (the same for a curve that crosses itself).
        other: usize,
        /// Where.
        at: [f64; 2],
    },
    /// Curves that touch without crossing.
    #[error("boundary #{contour} touches {} at ({:.6}, {:.6}) ({}); walls may meet nothing but themselves at their own joints, and must stay at least {MIN_WALL_GAP:e} apart elsewhere, or particles slip through where they touch", crossed(*contour, *other), at[0], at[1], gap_words(*gap))]
    Touching {
        /// The boundary curve, counted from 1.
        contour: usize,
        /// The other curve (the same for a curve that crosses itself).
        other: usize,
        /// Where.
        at: [f64; 2],
        /// How far apart.
        gap: f64,
    },
    /// A hole outside the region the other curves bound.
    #[error("boundary #{contour} is a hole but lies outside the domain the other boundaries bound (it passes through ({:.6}, {:.6}))", at[0], at[1])]
    HoleOutside {
        /// The boundary curve, counted from 1.
        contour: usize,
        /// Where.
        at: [f64; 2],
    },
    /// A revolution about something that is not a direction.
    #[error("surface #{surface}: the axis of revolution ({}, {}, {}) is not a unit vector", Num(axis[0]), Num(axis[1]), Num(axis[2]))]
    BadAxis {
        /// The surface, counted from 1.
        surface: usize,
        /// The axis given.
        axis: [f64; 3],
    },
    /// A section that reaches the axis of revolution without being its own mirror image there.
    #[error("surface #{surface}: the section reaches the axis of revolution but is not symmetric about it: its mirror image misses the point ({:.6}, {:.6}) of the wall; turned about the axis, the two halves would be different walls", at[0], at[1])]
    SectionNotSymmetric {
        /// The surface, counted from 1.
        surface: usize,
        /// A wall point of the section (u along the axis, v from it) whose mirror is not one.
        at: [f64; 2],
    },
    /// A section that meets the axis of revolution at an angle.
    #[error("surface #{surface}: the section meets the axis of revolution at ({:.6}, {:.6}) at {angle_degrees:.3}° to it; it must cross it at right angles, or its surface of revolution has a cone point there (a wall along the axis, at 0°, has no thickness at all)", at[0], at[1])]
    AxisNotCrossedSquarely {
        /// The surface, counted from 1.
        surface: usize,
        /// Where, in section coordinates.
        at: [f64; 2],
        /// The angle between the wall and the axis there.
        angle_degrees: f64,
    },
    /// An obstacle that runs off to infinity.
    #[error("surface #{surface} is an obstacle but is not bounded: obstacles are surfaces of revolution of closed sections (a wall along the whole duct belongs in its section)")]
    ObstacleUnbounded {
        /// The surface, counted from 1.
        surface: usize,
    },
    /// An obstacle that crosses, touches or comes too near another wall, or lies outside Ω.
    #[error("surface #{surface} comes within {} of surface #{other} at ({:.6}, {:.6}, {:.6}) (or crosses it, or lies outside it); an obstacle must lie inside the outer wall and outside the other obstacles, at least that far from each", Num(*clearance), at[0], at[1], at[2])]
    SurfacesMeet {
        /// The obstacle, counted from 1 (the outer surface is 1).
        surface: usize,
        /// The other surface.
        other: usize,
        /// A point of the obstacle's surface where it happens.
        at: [f64; 3],
        /// The clearance required there.
        clearance: f64,
    },
    /// No curves at all.
    #[error("the domain has no boundary")]
    NoBoundary,
    /// Only holes.
    #[error("the domain has no outer boundary and no walls, so it is not bounded by anything")]
    NoOuterBoundary,
}

/// How close two touching walls come, for the message.
fn gap_words(gap: f64) -> String {
    if gap == 0.0 {
        "they meet there".to_string()
    } else {
        format!("they come within {gap:.1e}")
    }
}

/// "itself" or "boundary #k", for the crossing message.
fn crossed(contour: usize, other: usize) -> String {
    if contour == other {
        "itself".to_string()
    } else {
        format!("boundary #{other}")
    }
}
