//! The domain Ω: its boundary curves with their roles, the checks that make it a valid domain
//! (no crossings, no touching, holes inside), its nearest-point query, and what the recording
//! needs to draw it.

use super::contour::Contour;
use super::error::GeometryError;
use super::piece::{Closest, Piece};
use super::polyline::{clip_to_x_range, proper_crossing};
use super::query::{BoundaryPoint, BoundaryQuery, Walls};
use super::separation;
use crate::physics::vectors::Vec2;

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

    /// The boundary curves, each oriented with Ω on its left.
    pub fn contours(&self) -> &[Contour] {
        &self.contours
    }

    /// Whether Ω is bounded (no walls that run off to infinity).
    pub fn is_bounded(&self) -> bool {
        self.bounded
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

    /// The direction in which an unbounded Ω runs off to infinity: that of its first wall's ray
    /// (`None` for a bounded Ω).
    pub fn far_direction(&self) -> Option<Vec2> {
        self.contours
            .iter()
            .flat_map(|c| c.pieces.iter())
            .find_map(|piece| match piece {
                Piece::Ray { direction, .. } => Some(*direction),
                _ => None,
            })
    }

    /// How wide Ω is: twice the largest distance from a point of Ω to ∂Ω, to within 1/200 of the
    /// walls' bounding box, found on a grid over that box widened by its diagonal on every side.
    /// `None` where Ω holds disks as large as the widened box (a half-plane): no width to speak
    /// of.
    pub fn width(&self) -> Option<f64> {
        let (lo, hi) = self.finite_bounding_box();
        let margin = (hi - lo).norm().max(1.0);
        let (lo, hi) = (lo - Vec2::repeat(margin), hi + Vec2::repeat(margin));
        let cells = 200;
        let mut deepest: f64 = 0.0;
        for i in 0..=cells {
            for j in 0..=cells {
                let p = Vec2::new(
                    lo.x + (hi.x - lo.x) * i as f64 / cells as f64,
                    lo.y + (hi.y - lo.y) * j as f64 / cells as f64,
                );
                deepest = deepest.max(-self.signed_distance(p));
            }
        }
        // A bounded Ω's inscribed disk fits in its box, of half-width at most half the diagonal.
        (deepest < 0.5 * margin).then_some(2.0 * deepest)
    }

    /// Area of Ω for bounded domains (outer areas minus holes).
    pub fn area(&self) -> Option<f64> {
        self.bounded
            .then(|| self.contours.iter().map(Contour::signed_area).sum())
    }
}

impl Walls for Domain {
    fn min_curvature_radius(&self) -> Option<f64> {
        Domain::min_curvature_radius(self)
    }

    fn finite_bounding_box(&self) -> (Vec2, Vec2) {
        Domain::finite_bounding_box(self)
    }
}

impl BoundaryQuery for Domain {
    /// The sign comes from the side of the nearest piece the point lies on. That is exact for a
    /// tangent-continuous boundary: the segment from the point to its nearest boundary point
    /// crosses no wall, and at that boundary point the offset is along the normal.
    fn nearest(&self, p: Vec2) -> BoundaryPoint {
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
}

#[cfg(test)]
mod tests {
    use super::super::contour::{build_path, Closure, Edge, PathSpec};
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
