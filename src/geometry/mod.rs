//! The domain Ω: signed distance, outward normal and nearest boundary point, all exact to
//! round-off because every boundary piece is a line, a ray or a circular arc.

mod contour;
mod piece;
mod separation;

pub use contour::{build_path, Closure, Contour, Edge, PathSpec};
pub use piece::{Closest, Piece, RayEnd};
pub use separation::MIN_WALL_GAP;

use crate::num::Num;
use crate::Vec2;

/// A particle counts as on ∂Ω within this distance of it. Projected particles sit on the wall to
/// round-off (about 1e-16 for unit-sized domains); anything further in has left it.
pub const ON_WALL_TOLERANCE: f64 = 1e-10;

/// What a boundary curve is to the domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A closed curve with the domain inside.
    Outer,
    /// A closed curve with the domain outside: an obstacle cut out of the region.
    Hole,
    /// An unbounded wall with the domain on its left (walking from the first vertex on).
    WallLeft,
    /// An unbounded wall with the domain on its right.
    WallRight,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    #[error("boundary #{contour}: sharp corner at ({:.6}, {:.6}) turning {turn_degrees:.3}°; the walls must be smooth (the nearest wall point must be unique), so give the corner a fillet radius", at[0], at[1])]
    SharpCorner {
        contour: usize,
        at: [f64; 2],
        turn_degrees: f64,
    },
    #[error("boundary #{contour}: the path turns back on itself at ({:.6}, {:.6})", at[0], at[1])]
    Cusp { contour: usize, at: [f64; 2] },
    #[error("boundary #{contour}: a fillet of radius {} does not fit at the corner at ({:.6}, {:.6}); the neighbouring edges are too short for it", Num(*radius), at[0], at[1])]
    FilletDoesNotFit {
        contour: usize,
        at: [f64; 2],
        radius: f64,
    },
    #[error("boundary #{contour}: edge {edge} has zero length")]
    DegenerateEdge { contour: usize, edge: usize },
    #[error("boundary #{contour}: arc edge {edge} starts at radius {} from its centre but ends at radius {}", Num(*from_radius), Num(*to_radius))]
    ArcRadiusMismatch {
        contour: usize,
        edge: usize,
        from_radius: f64,
        to_radius: f64,
    },
    #[error("boundary #{contour}: a wall that runs off to infinity must start and end with straight edges")]
    InfiniteEndsNeedLines { contour: usize },
    #[error("boundary #{contour}: the path is not a closed curve: a closed path needs at least two edges (one edge and the closing edge back to its start enclose nothing), a wall at least one")]
    TooFewEdges { contour: usize },
    #[error("boundary #{contour}: pieces do not meet at ({:.6}, {:.6}) (gap {gap:e})", at[0], at[1])]
    NotClosed {
        contour: usize,
        at: [f64; 2],
        gap: f64,
    },
    #[error("boundary #{contour}: radius must be a positive finite number, got {}", Num(*radius))]
    BadRadius { contour: usize, radius: f64 },
    #[error("boundary #{contour} crosses {} at ({:.6}, {:.6}); walls may touch nothing but themselves at their own joints", crossed(*contour, *other), at[0], at[1])]
    Crossing {
        contour: usize,
        other: usize,
        at: [f64; 2],
    },
    #[error("boundary #{contour} touches {} at ({:.6}, {:.6}) ({}); walls may meet nothing but themselves at their own joints, and must stay at least {MIN_WALL_GAP:e} apart elsewhere, or particles slip through where they touch", crossed(*contour, *other), at[0], at[1], gap_words(*gap))]
    Touching {
        contour: usize,
        other: usize,
        at: [f64; 2],
        gap: f64,
    },
    #[error("boundary #{contour} is a hole but lies outside the domain the other boundaries bound (it passes through ({:.6}, {:.6}))", at[0], at[1])]
    HoleOutside { contour: usize, at: [f64; 2] },
    #[error("the domain has no boundary")]
    NoBoundary,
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

/// The nearest boundary point to a query point, with everything the dynamics needs from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryPoint {
    pub point: Vec2,
    /// Outward unit normal at `point`.
    pub normal: Vec2,
    /// Negative inside Ω, positive outside, |·| the Euclidean distance to ∂Ω.
    pub signed_distance: f64,
    /// |curvature| of ∂Ω at `point` (1/radius on arcs, 0 on straight pieces).
    pub curvature: f64,
}

/// A region of the plane bounded by smooth oriented contours (the domain on the left of each).
#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    contours: Vec<Contour>,
    bounded: bool,
}

impl Domain {
    /// Orients each contour by its role and assembles the domain.
    pub fn new(curves: Vec<(Contour, Role)>) -> Result<Domain, GeometryError> {
        if curves.is_empty() {
            return Err(GeometryError::NoBoundary);
        }
        let has_outer = curves.iter().any(|(_, r)| *r == Role::Outer);
        let has_walls = curves
            .iter()
            .any(|(_, r)| matches!(r, Role::WallLeft | Role::WallRight));
        if !has_outer && !has_walls {
            return Err(GeometryError::NoOuterBoundary);
        }
        let roles: Vec<Role> = curves.iter().map(|(_, r)| *r).collect();
        let contours: Vec<Contour> = curves
            .into_iter()
            .map(|(contour, role)| {
                let flip = match role {
                    Role::Outer => contour.signed_area() < 0.0,
                    Role::Hole => contour.signed_area() > 0.0,
                    Role::WallLeft => false,
                    Role::WallRight => true,
                };
                if flip {
                    contour.reversed()
                } else {
                    contour
                }
            })
            .collect();
        let domain = Domain {
            contours,
            bounded: has_outer && !has_walls,
        };
        domain.check_crossings()?;
        separation::check_rays(&domain.contours)?;
        separation::check_touching(&domain.contours)?;
        domain.check_holes_inside(&roles)?;
        Ok(domain)
    }

    /// No boundary curve may cross itself or another: the side a point is on would depend on
    /// which wall is nearest. Checked on fine polylines (chord error 1e-5) of the curves, the
    /// unbounded walls over their finite part and a margin.
    fn check_crossings(&self) -> Result<(), GeometryError> {
        let (lo, hi) = self.finite_bounding_box();
        let margin = 1.0 + (hi - lo).norm();
        let range = (lo.x - margin, hi.x + margin);
        let lines: Vec<(usize, Vec<Vec2>)> = self
            .contours
            .iter()
            .enumerate()
            .flat_map(|(k, c)| {
                let line = if c.closed {
                    vec![c.polyline(1e-5, 0.0)]
                } else {
                    clip_to_x_range(&c.polyline(1e-5, self.ray_length_to_cover(range)), range)
                };
                line.into_iter().map(move |l| (k, l))
            })
            .collect();
        // (contour, line, index in the line, start, end) of every segment.
        let segments: Vec<(usize, usize, usize, Vec2, Vec2)> = lines
            .iter()
            .enumerate()
            .flat_map(|(line, (contour, points))| {
                points
                    .windows(2)
                    .enumerate()
                    .map(move |(j, w)| (*contour, line, j, w[0], w[1]))
            })
            .collect();
        for (a, &(ka, la, ja, p, q)) in segments.iter().enumerate() {
            for &(kb, lb, jb, r, t) in &segments[a + 1..] {
                // Consecutive segments of one polyline share an end point by construction.
                if la == lb {
                    let last = lines[la].1.len() - 2;
                    let wraps = self.contours[ka].closed && ja == 0 && jb == last;
                    if jb == ja + 1 || wraps {
                        continue;
                    }
                }
                if let Some(at) = proper_crossing(p, q, r, t) {
                    return Err(GeometryError::Crossing {
                        contour: ka + 1,
                        other: kb + 1,
                        at: [at.x, at.y],
                    });
                }
            }
        }
        Ok(())
    }

    /// Every hole must lie inside the region the other curves bound: an obstacle outside Ω
    /// would turn the outside of the domain into a second interior.
    fn check_holes_inside(&self, roles: &[Role]) -> Result<(), GeometryError> {
        for (k, role) in roles.iter().enumerate() {
            if *role != Role::Hole {
                continue;
            }
            let others: Vec<Contour> = self
                .contours
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != k)
                .map(|(_, c)| c.clone())
                .collect();
            if others.is_empty() {
                continue;
            }
            let rest = Domain {
                contours: others,
                bounded: self.bounded,
            };
            let probe = self.contours[k].pieces[0].start_point();
            if rest.signed_distance(probe) >= 0.0 {
                return Err(GeometryError::HoleOutside {
                    contour: k + 1,
                    at: [probe.x, probe.y],
                });
            }
        }
        Ok(())
    }

    pub fn contours(&self) -> &[Contour] {
        &self.contours
    }

    pub fn is_bounded(&self) -> bool {
        self.bounded
    }

    /// Nearest boundary point, outward normal there and signed distance.
    ///
    /// The sign comes from the side of the nearest piece the point lies on. That is exact for a
    /// tangent-continuous boundary: the segment from the point to its nearest boundary point
    /// crosses no wall, and at that boundary point the offset is along the normal.
    pub fn nearest(&self, p: Vec2) -> BoundaryPoint {
        let mut best: Option<(Closest, &Piece)> = None;
        for piece in self.contours.iter().flat_map(|c| c.pieces.iter()) {
            let candidate = piece.closest(p);
            if best.is_none_or(|(b, _)| candidate.distance < b.distance) {
                best = Some((candidate, piece));
            }
        }
        let (best, piece) = best.expect("a domain always has at least one boundary piece");
        let normal = Vec2::new(best.tangent.y, -best.tangent.x);
        let side = (p - best.point).dot(&normal);
        BoundaryPoint {
            point: best.point,
            normal,
            signed_distance: if side < 0.0 {
                -best.distance
            } else {
                best.distance
            },
            curvature: piece.curvature_radius().map_or(0.0, |r| 1.0 / r),
        }
    }

    pub fn signed_distance(&self, p: Vec2) -> f64 {
        self.nearest(p).signed_distance
    }

    /// Whether `p` lies in the closure of Ω.
    pub fn contains(&self, p: Vec2) -> bool {
        self.signed_distance(p) <= 0.0
    }

    /// `p` itself when it lies in Ω̄, otherwise its nearest boundary point (the projection
    /// along the normal of the paper's scheme).
    pub fn project(&self, p: Vec2) -> Vec2 {
        let nearest = self.nearest(p);
        if nearest.signed_distance > 0.0 {
            nearest.point
        } else {
            p
        }
    }

    /// Smallest radius of curvature of the boundary: within this distance of the wall the nearest
    /// boundary point is unique (up to narrow gaps between walls), so a step that carries a
    /// particle further out than this can be projected somewhere unexpected.
    pub fn min_curvature_radius(&self) -> Option<f64> {
        self.contours
            .iter()
            .flat_map(|c| c.pieces.iter())
            .filter_map(Piece::curvature_radius)
            .reduce(f64::min)
    }

    /// The boundary as polylines for drawing. Unbounded walls are drawn over `x_range` only
    /// (useful for channels, where the visited range grows during a run).
    pub fn polylines(&self, max_chord_error: f64, x_range: (f64, f64)) -> Vec<Vec<Vec2>> {
        let mut lines = Vec::new();
        for contour in &self.contours {
            if contour.closed {
                lines.push(contour.polyline(max_chord_error, 0.0));
                continue;
            }
            let reach = self.ray_length_to_cover(x_range);
            let points = contour.polyline(max_chord_error, reach.max(1.0));
            lines.extend(clip_to_x_range(&points, x_range));
        }
        lines
    }

    /// A length for drawing rays that reaches across `x_range` from any anchor.
    fn ray_length_to_cover(&self, x_range: (f64, f64)) -> f64 {
        let (lo, hi) = self.finite_bounding_box();
        let span = x_range.1.max(hi.x) - x_range.0.min(lo.x);
        span.max(1.0) + (hi - lo).norm()
    }

    /// Bounding box of the finite pieces (rays contribute their anchor only).
    pub fn finite_bounding_box(&self) -> (Vec2, Vec2) {
        let mut lo = Vec2::repeat(f64::INFINITY);
        let mut hi = Vec2::repeat(f64::NEG_INFINITY);
        for contour in &self.contours {
            for p in contour.polyline(1e-4, 0.0) {
                lo = lo.inf(&p);
                hi = hi.sup(&p);
            }
        }
        (lo, hi)
    }

    /// x extent of the curved parts of the boundary (arcs and fillets): where an unbounded wall
    /// has features worth drawing. `None` for straight walls only.
    pub fn curved_x_range(&self) -> Option<(f64, f64)> {
        let mut range: Option<(f64, f64)> = None;
        for piece in self.contours.iter().flat_map(|c| c.pieces.iter()) {
            if piece.curvature_radius().is_none() {
                continue;
            }
            let mut points = Vec::new();
            piece.sample(1e-4, 0.0, &mut points);
            for p in points {
                let (lo, hi) = range.unwrap_or((p.x, p.x));
                range = Some((lo.min(p.x), hi.max(p.x)));
            }
        }
        range
    }

    /// Area of Ω for bounded domains (outer areas minus holes).
    pub fn area(&self) -> Option<f64> {
        self.bounded
            .then(|| self.contours.iter().map(Contour::signed_area).sum())
    }
}

/// Where segments pq and rt cross at a single interior point of both (touching end points and
/// collinear overlaps of consecutive pieces are not crossings).
fn proper_crossing(p: Vec2, q: Vec2, r: Vec2, t: Vec2) -> Option<Vec2> {
    let cross = |a: Vec2, b: Vec2| a.x * b.y - a.y * b.x;
    let (d, e) = (q - p, t - r);
    let denom = cross(d, e);
    if denom.abs() <= 1e-15 * d.norm() * e.norm() {
        return None;
    }
    let s = cross(r - p, e) / denom;
    let u = cross(r - p, d) / denom;
    let inside = |v: f64| v > 1e-9 && v < 1.0 - 1e-9;
    (inside(s) && inside(u)).then(|| p + s * d)
}

/// The parts of a polyline with x inside `range`, cut exactly at its ends.
fn clip_to_x_range(points: &[Vec2], range: (f64, f64)) -> Vec<Vec<Vec2>> {
    let mut pieces: Vec<Vec<Vec2>> = Vec::new();
    let mut current: Vec<Vec2> = Vec::new();
    for pair in points.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let d = b - a;
        // Parameter interval of the segment a + s d, s ∈ [0, 1], that lies within the range.
        let (mut s0, mut s1) = (0.0f64, 1.0f64);
        if d.x == 0.0 {
            if a.x < range.0 || a.x > range.1 {
                s1 = -1.0;
            }
        } else {
            let (t0, t1) = ((range.0 - a.x) / d.x, (range.1 - a.x) / d.x);
            s0 = s0.max(t0.min(t1));
            s1 = s1.min(t0.max(t1));
        }
        if s0 > s1 {
            if current.len() > 1 {
                pieces.push(std::mem::take(&mut current));
            }
            current.clear();
            continue;
        }
        let (p, q) = (a + s0 * d, a + s1 * d);
        // A segment that enters the range part-way starts a new strip; one that starts inside
        // continues the strip its predecessor ended.
        if s0 > 0.0 || current.is_empty() {
            if current.len() > 1 {
                pieces.push(std::mem::take(&mut current));
            }
            current.clear();
            current.push(p);
        }
        current.push(q);
        if s1 < 1.0 {
            pieces.push(std::mem::take(&mut current));
        }
    }
    if current.len() > 1 {
        pieces.push(current);
    }
    pieces
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_disk() -> Domain {
        Domain::new(vec![(Contour::circle(Vec2::zeros(), 1.0), Role::Outer)]).unwrap()
    }

    #[test]
    fn disk_signed_distance_and_normal() {
        let d = unit_disk();
        let b = d.nearest(Vec2::new(0.3, 0.4));
        assert!((b.signed_distance + 0.5).abs() < 1e-15);
        assert!((b.normal - Vec2::new(0.6, 0.8)).norm() < 1e-15);
        let outside = Vec2::new(3.0, -4.0);
        assert!((d.signed_distance(outside) - 4.0).abs() < 1e-15);
        let q = d.project(outside);
        assert!((q - Vec2::new(0.6, -0.8)).norm() < 1e-15);
        assert_eq!(d.project(q), q);
    }

    #[test]
    fn hole_is_outside_the_domain() {
        let d = Domain::new(vec![
            (Contour::circle(Vec2::zeros(), 1.0), Role::Outer),
            (Contour::circle(Vec2::zeros(), 0.25), Role::Hole),
        ])
        .unwrap();
        assert!(!d.contains(Vec2::new(0.1, 0.0)));
        assert!(d.contains(Vec2::new(0.5, 0.0)));
        let b = d.nearest(Vec2::new(0.2, 0.0));
        assert!((b.normal - Vec2::new(-1.0, 0.0)).norm() < 1e-15);
        assert!((d.area().unwrap() - std::f64::consts::PI * (1.0 - 0.0625)).abs() < 1e-5);
    }

    #[test]
    fn crossing_walls_and_holes_outside_are_rejected() {
        let bow_tie = PathSpec {
            start: Vec2::new(0.0, 0.0),
            edges: vec![
                (
                    Edge::Line {
                        to: Vec2::new(1.0, 1.0),
                    },
                    None,
                ),
                (
                    Edge::Line {
                        to: Vec2::new(1.0, 0.0),
                    },
                    None,
                ),
                (
                    Edge::Line {
                        to: Vec2::new(0.0, 1.0),
                    },
                    None,
                ),
            ],
            fillet: Some(0.05),
            closure: Closure::Closed,
        };
        let err = Domain::new(vec![(build_path(1, &bow_tie).unwrap(), Role::Outer)]).unwrap_err();
        assert!(
            matches!(
                err,
                GeometryError::Crossing {
                    contour: 1,
                    other: 1,
                    ..
                }
            ),
            "{err}"
        );
        let overlapping = Domain::new(vec![
            (Contour::circle(Vec2::zeros(), 1.0), Role::Outer),
            (Contour::circle(Vec2::new(1.0, 0.0), 0.25), Role::Hole),
        ])
        .unwrap_err();
        assert!(
            matches!(
                overlapping,
                GeometryError::Crossing {
                    contour: 1,
                    other: 2,
                    ..
                }
            ),
            "{overlapping}"
        );
        let outside = Domain::new(vec![
            (Contour::circle(Vec2::zeros(), 1.0), Role::Outer),
            (Contour::circle(Vec2::new(3.0, 0.0), 0.25), Role::Hole),
        ])
        .unwrap_err();
        assert!(
            matches!(outside, GeometryError::HoleOutside { contour: 2, .. }),
            "{outside}"
        );
    }

    #[test]
    fn straight_channel_walls() {
        let wall = |y: f64, left: bool| {
            let spec = PathSpec {
                start: Vec2::new(-1.0, y),
                edges: vec![(
                    Edge::Line {
                        to: Vec2::new(1.0, y),
                    },
                    None,
                )],
                fillet: None,
                closure: Closure::InfiniteEnds,
            };
            let role = if left {
                Role::WallLeft
            } else {
                Role::WallRight
            };
            (build_path(1, &spec).unwrap(), role)
        };
        let d = Domain::new(vec![wall(0.0, true), wall(1.2, false)]).unwrap();
        assert!(!d.is_bounded());
        let b = d.nearest(Vec2::new(1e6, 0.2));
        assert!((b.signed_distance + 0.2).abs() < 1e-9);
        assert!((b.normal - Vec2::new(0.0, -1.0)).norm() < 1e-15);
        let b = d.nearest(Vec2::new(-7.0, 1.5));
        assert!((b.signed_distance - 0.3).abs() < 1e-12);
        assert!((b.normal - Vec2::new(0.0, 1.0)).norm() < 1e-15);
        // Both walls are drawn over exactly the requested range.
        for line in d.polylines(1e-4, (-2.5, 9.0)) {
            let xs: Vec<f64> = line.iter().map(|p| p.x).collect();
            let (lo, hi) = xs
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            assert!(
                (lo + 2.5).abs() < 1e-12 && (hi - 9.0).abs() < 1e-12,
                "{lo} {hi}"
            );
        }
    }
}
