//! The domain Ω: signed distance, outward normal and nearest boundary point, all exact to
//! round-off because every boundary piece is a line, a ray or a circular arc.

mod contour;
mod domain;
mod error;
mod piece;
mod polyline;
mod query;
mod separation;
mod solid;
mod space;
mod tolerances;

pub use contour::{build_path, Closure, Contour, Edge, PathSpec};
pub use domain::{Domain, Role};
pub use error::GeometryError;
pub use piece::{Closest, Piece, RayEnd};
pub use query::{BoundaryPoint, BoundaryQuery, Walls};
pub use solid::{Solid, Sweep};
pub use space::Domain3;
pub use tolerances::{MIN_WALL_GAP, ON_WALL_TOLERANCE};
