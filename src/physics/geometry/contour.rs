//! Boundary curves built from straight and circular edges, with every corner replaced by a
//! tangent fillet arc. The paper assumes a C² boundary so that the nearest boundary point is
//! unique near the wall; a tangent-continuous chain of lines and arcs gives exactly that within a
//! distance of the smallest radius of curvature, which is all the projection step needs.
//!
//! One cohesive algorithm, kept in one file: placing the fillets (each one's circle tangent to
//! both neighbouring edges, lines or arcs), trimming the edges to them, and checking the joints.

use super::error::GeometryError;
use super::piece::{Piece, RayEnd};
use crate::physics::vectors::Vec2;

/// Turning angles below this are treated as a smooth joint (no fillet needed).
const SMOOTH_TURN: f64 = 1e-9;
/// Relative tolerance for an arc's end point to lie on the circle through its start point.
const ARC_RADIUS_TOLERANCE: f64 = 1e-9;

/// One edge of a path, leading from the current point to `to`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Edge {
    /// A straight edge.
    Line {
        /// End point.
        to: Vec2,
    },
    /// A circular edge.
    Arc {
        /// End point.
        to: Vec2,
        /// Centre.
        center: Vec2,
        /// Counter-clockwise.
        ccw: bool,
    },
}

impl Edge {
    /// Where the edge ends.
    pub fn to(&self) -> Vec2 {
        match *self {
            Edge::Line { to } | Edge::Arc { to, .. } => to,
        }
    }
}

/// How a path ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Closure {
    /// The path returns to its start (a straight closing edge is added when it does not).
    Closed,
    /// The first and last edges are straight and continue to infinity (channel walls).
    InfiniteEnds,
}

/// A path of edges with fillet radii at its corners, as a scene file describes it.
#[derive(Debug, Clone, PartialEq)]
pub struct PathSpec {
    /// Where the path starts.
    pub start: Vec2,
    /// Each edge with the fillet radius for the corner at its end (overrides `fillet`).
    pub edges: Vec<(Edge, Option<f64>)>,
    /// Fillet radius for corners that do not name one.
    pub fillet: Option<f64>,
    /// Closed, or infinite at both ends.
    pub closure: Closure,
}

/// An oriented boundary curve: tangent-continuous pieces with the domain on their left.
#[derive(Debug, Clone, PartialEq)]
pub struct Contour {
    /// The pieces, in order.
    pub pieces: Vec<Piece>,
    /// Whether the last piece joins the first.
    pub closed: bool,
}

/// The infinite line or full circle an edge lies on, used to place fillets and to find where
/// two pieces come closest.
#[derive(Debug, Clone, Copy)]
pub(super) enum Carrier {
    Line {
        point: Vec2,
        direction: Vec2,
    },
    Circle {
        center: Vec2,
        radius: f64,
        ccw: bool,
    },
}

fn left_normal(v: Vec2) -> Vec2 {
    Vec2::new(-v.y, v.x)
}

pub(super) fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

impl Carrier {
    pub(super) fn of(piece: &Piece) -> Carrier {
        match *piece {
            Piece::Segment { start, end } => Carrier::Line {
                point: start,
                direction: (end - start).normalize(),
            },
            Piece::Ray {
                anchor, direction, ..
            } => Carrier::Line {
                point: anchor,
                direction,
            },
            Piece::Arc {
                center,
                radius,
                sweep,
                ..
            } => Carrier::Circle {
                center,
                radius,
                ccw: sweep > 0.0,
            },
        }
    }

    /// The curve at signed distance `offset` to the left of this one; `None` when a circle would
    /// shrink to nothing.
    fn offset(&self, offset: f64) -> Option<Carrier> {
        match *self {
            Carrier::Line { point, direction } => Some(Carrier::Line {
                point: point + offset * left_normal(direction),
                direction,
            }),
            Carrier::Circle {
                center,
                radius,
                ccw,
            } => {
                // The left side of a counter-clockwise circle is its inside.
                let new_radius = if ccw {
                    radius - offset
                } else {
                    radius + offset
                };
                (new_radius > 0.0).then_some(Carrier::Circle {
                    center,
                    radius: new_radius,
                    ccw,
                })
            }
        }
    }

    fn foot(&self, p: Vec2) -> Vec2 {
        match *self {
            Carrier::Line { point, direction } => point + (p - point).dot(&direction) * direction,
            Carrier::Circle { center, radius, .. } => {
                center + (p - center) * (radius / (p - center).norm())
            }
        }
    }
}

fn intersect(a: &Carrier, b: &Carrier) -> Vec<Vec2> {
    match (*a, *b) {
        (
            Carrier::Line {
                point: p,
                direction: d,
            },
            Carrier::Line {
                point: q,
                direction: e,
            },
        ) => {
            let denom = cross(d, e);
            if denom.abs() < 1e-15 {
                return Vec::new();
            }
            let s = cross(q - p, e) / denom;
            vec![p + s * d]
        }
        (Carrier::Line { point, direction }, Carrier::Circle { center, radius, .. })
        | (Carrier::Circle { center, radius, .. }, Carrier::Line { point, direction }) => {
            let foot = point + (center - point).dot(&direction) * direction;
            let h2 = radius * radius - (foot - center).norm_squared();
            if h2 < 0.0 {
                return Vec::new();
            }
            let h = h2.sqrt();
            vec![foot - h * direction, foot + h * direction]
        }
        (
            Carrier::Circle {
                center: c0,
                radius: r0,
                ..
            },
            Carrier::Circle {
                center: c1,
                radius: r1,
                ..
            },
        ) => {
            let d = (c1 - c0).norm();
            if d == 0.0 || d > r0 + r1 || d < (r0 - r1).abs() {
                return Vec::new();
            }
            let along = (d * d + r0 * r0 - r1 * r1) / (2.0 * d);
            let h = (r0 * r0 - along * along).max(0.0).sqrt();
            let axis = (c1 - c0) / d;
            let base = c0 + along * axis;
            vec![base + h * left_normal(axis), base - h * left_normal(axis)]
        }
    }
}

/// Where `p` (a point on the piece's carrier) sits along the piece: 0 at its start, 1 at its end.
fn parameter_on(piece: &Piece, p: Vec2) -> f64 {
    match *piece {
        Piece::Segment { start, end } => {
            (p - start).dot(&(end - start)) / (end - start).norm_squared()
        }
        Piece::Arc {
            center,
            start_angle,
            sweep,
            ..
        } => {
            let angle = (p - center).y.atan2((p - center).x);
            let turned = if sweep >= 0.0 {
                (angle - start_angle).rem_euclid(std::f64::consts::TAU)
            } else {
                (start_angle - angle).rem_euclid(std::f64::consts::TAU)
            };
            // Points just before the start wrap to nearly 2π; map them to small negatives.
            let turned = if turned > sweep.abs() + 0.5 * (std::f64::consts::TAU - sweep.abs()) {
                turned - std::f64::consts::TAU
            } else {
                turned
            };
            turned / sweep.abs()
        }
        Piece::Ray { .. } => 0.5,
    }
}

/// The part of `piece` between parameters `from` and `to` (see [`parameter_on`]).
fn trimmed(piece: &Piece, from: f64, to: f64) -> Piece {
    match *piece {
        Piece::Segment { start, end } => Piece::Segment {
            start: start + from * (end - start),
            end: start + to * (end - start),
        },
        Piece::Arc {
            center,
            radius,
            start_angle,
            sweep,
        } => Piece::Arc {
            center,
            radius,
            start_angle: start_angle + from * sweep,
            sweep: (to - from) * sweep,
        },
        ray @ Piece::Ray { .. } => ray,
    }
}

/// Signed turning angle from direction `a` to direction `b`, in (-π, π].
fn turn_angle(a: Vec2, b: Vec2) -> f64 {
    cross(a, b).atan2(a.dot(&b))
}

fn raw_pieces(index: usize, spec: &PathSpec) -> Result<Vec<Piece>, GeometryError> {
    let mut edges: Vec<Edge> = spec.edges.iter().map(|(edge, _)| *edge).collect();
    let scale = edges
        .iter()
        .map(|e| (e.to() - spec.start).norm())
        .fold(1.0f64, f64::max);
    if spec.closure == Closure::Closed {
        let last = edges.last().map(Edge::to).unwrap_or(spec.start);
        if (last - spec.start).norm() > 1e-12 * scale {
            edges.push(Edge::Line { to: spec.start });
        }
    }
    let mut pieces = Vec::with_capacity(edges.len());
    let mut at = spec.start;
    for (edge_index, edge) in edges.iter().enumerate() {
        let to = edge.to();
        if (to - at).norm() <= 1e-12 * scale {
            return Err(GeometryError::DegenerateEdge {
                contour: index,
                edge: edge_index + 1,
            });
        }
        let piece = match *edge {
            Edge::Line { to } => Piece::Segment { start: at, end: to },
            Edge::Arc { to, center, ccw } => {
                let (r_from, r_to) = ((at - center).norm(), (to - center).norm());
                if (r_from - r_to).abs() > ARC_RADIUS_TOLERANCE * r_from.max(r_to) {
                    return Err(GeometryError::ArcRadiusMismatch {
                        contour: index,
                        edge: edge_index + 1,
                        from_radius: r_from,
                        to_radius: r_to,
                    });
                }
                Piece::arc_between(center, at, to, ccw)
            }
        };
        pieces.push(piece);
        at = to;
    }
    Ok(pieces)
}

/// Builds the tangent-continuous contour a path describes.
pub fn build_path(index: usize, spec: &PathSpec) -> Result<Contour, GeometryError> {
    if spec.edges.is_empty() {
        return Err(GeometryError::TooFewEdges { contour: index });
    }
    let mut pieces = raw_pieces(index, spec)?;
    let closed = spec.closure == Closure::Closed;
    if closed && pieces.len() < 2 {
        return Err(GeometryError::TooFewEdges { contour: index });
    }
    if !closed {
        let first_and_last_straight = matches!(pieces.first(), Some(Piece::Segment { .. }))
            && matches!(pieces.last(), Some(Piece::Segment { .. }));
        if !first_and_last_straight {
            return Err(GeometryError::InfiniteEndsNeedLines { contour: index });
        }
    }
    let count = pieces.len();
    // Fillet radius at the corner after piece k (the corner between k and k+1).
    let fillet_after = |k: usize| -> Option<f64> {
        spec.edges
            .get(k)
            .and_then(|(_, r)| *r)
            .or(spec.fillet)
            .filter(|r| *r > 0.0)
    };
    let corners = if closed { count } else { count - 1 };
    let mut start_param = vec![0.0; count];
    let mut end_param = vec![1.0; count];
    let mut fillets: Vec<Option<Piece>> = vec![None; count];
    for k in 0..corners {
        let next = (k + 1) % count;
        let (a, b) = (&pieces[k], &pieces[next]);
        let vertex = a.end_point();
        let turn = turn_angle(a.end_tangent(), b.start_tangent());
        if turn.abs() < SMOOTH_TURN {
            continue;
        }
        let at = [vertex.x, vertex.y];
        if turn.abs() > std::f64::consts::PI - SMOOTH_TURN {
            return Err(GeometryError::Cusp { contour: index, at });
        }
        let Some(radius) = fillet_after(k) else {
            return Err(GeometryError::SharpCorner {
                contour: index,
                at,
                turn_degrees: turn.to_degrees(),
            });
        };
        let side = turn.signum();
        let too_large = GeometryError::FilletDoesNotFit {
            contour: index,
            at,
            radius,
        };
        let (carrier_a, carrier_b) = (Carrier::of(a), Carrier::of(b));
        let (Some(off_a), Some(off_b)) = (
            carrier_a.offset(side * radius),
            carrier_b.offset(side * radius),
        ) else {
            return Err(too_large);
        };
        let center = intersect(&off_a, &off_b)
            .into_iter()
            .min_by(|p, q| (p - vertex).norm().total_cmp(&(q - vertex).norm()))
            .ok_or(too_large.clone())?;
        let (touch_a, touch_b) = (carrier_a.foot(center), carrier_b.foot(center));
        let (u_a, u_b) = (parameter_on(a, touch_a), parameter_on(b, touch_b));
        if !(0.0..=1.0).contains(&u_a) || !(0.0..=1.0).contains(&u_b) {
            return Err(too_large);
        }
        end_param[k] = u_a;
        start_param[next] = u_b;
        fillets[k] = Some(Piece::arc_between(center, touch_a, touch_b, side > 0.0));
    }
    let mut out = Vec::with_capacity(2 * count);
    for k in 0..count {
        let open_end = !closed && (k == 0 || k == count - 1);
        if start_param[k] >= end_param[k] - 1e-12 && !open_end {
            let p = pieces[k].start_point();
            return Err(GeometryError::FilletDoesNotFit {
                contour: index,
                at: [p.x, p.y],
                radius: fillet_after(k).unwrap_or(0.0),
            });
        }
        let mut piece = trimmed(&pieces[k], start_param[k], end_param[k]);
        if !closed && k == 0 {
            piece = Piece::Ray {
                anchor: piece.end_point(),
                direction: pieces[0].end_tangent(),
                end: RayEnd::Incoming,
            };
        }
        if !closed && k == count - 1 {
            if count == 1 {
                // A single straight wall: one incoming and one outgoing ray meeting in the middle.
                out.push(piece);
                piece = Piece::Ray {
                    anchor: pieces[k].end_point(),
                    direction: pieces[k].end_tangent(),
                    end: RayEnd::Outgoing,
                };
            } else {
                piece = Piece::Ray {
                    anchor: piece.start_point(),
                    direction: pieces[k].start_tangent(),
                    end: RayEnd::Outgoing,
                };
            }
        }
        out.push(piece);
        if let Some(fillet) = fillets[k].take() {
            out.push(fillet);
        }
    }
    pieces = out;
    let contour = Contour { pieces, closed };
    contour.check_tangent_continuity(index)?;
    Ok(contour)
}

impl Contour {
    /// A full circle, counter-clockwise.
    pub fn circle(center: Vec2, radius: f64) -> Contour {
        Contour {
            pieces: vec![Piece::circle(center, radius)],
            closed: true,
        }
    }

    /// The same curve travelled the other way.
    pub fn reversed(&self) -> Contour {
        Contour {
            pieces: self.pieces.iter().rev().map(Piece::reversed).collect(),
            closed: self.closed,
        }
    }

    /// Signed enclosed area (positive when counter-clockwise); meaningful for closed contours.
    pub fn signed_area(&self) -> f64 {
        let points = self.polyline(1e-6, 0.0);
        let n = points.len();
        (0..n)
            .map(|k| cross(points[k], points[(k + 1) % n]))
            .sum::<f64>()
            / 2.0
    }

    /// The contour as one polyline, closed contours repeating their first point at the end.
    pub fn polyline(&self, max_chord_error: f64, ray_length: f64) -> Vec<Vec2> {
        let mut points = Vec::new();
        for piece in &self.pieces {
            let mut piece_points = Vec::new();
            piece.sample(max_chord_error, ray_length, &mut piece_points);
            let skip = usize::from(!points.is_empty());
            points.extend(piece_points.into_iter().skip(skip));
        }
        points
    }

    /// Consecutive pieces must meet with equal position and tangent; any failure here is a
    /// construction bug or a hand-written arc that does not join its neighbour smoothly.
    fn check_tangent_continuity(&self, index: usize) -> Result<(), GeometryError> {
        let count = self.pieces.len();
        let joints = if self.closed { count } else { count - 1 };
        for k in 0..joints {
            let (a, b) = (&self.pieces[k], &self.pieces[(k + 1) % count]);
            let gap = (a.end_point() - b.start_point()).norm();
            let turn = turn_angle(a.end_tangent(), b.start_tangent());
            let p = a.end_point();
            if gap > 1e-9 {
                return Err(GeometryError::NotClosed {
                    contour: index,
                    at: [p.x, p.y],
                    gap,
                });
            }
            if turn.abs() > 1e-7 {
                return Err(GeometryError::SharpCorner {
                    contour: index,
                    at: [p.x, p.y],
                    turn_degrees: turn.to_degrees(),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
