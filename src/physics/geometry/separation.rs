//! Walls that keep apart. Two parts of the boundary that touch (without crossing) make the side a
//! point is on flip at the touching point, so particles slip through it; unbounded walls that
//! converge cross somewhere far out, beyond any range a polyline check can cover. Both are found
//! here exactly, from the pieces' closed forms.

use super::contour::{cross, Carrier, Contour};
use super::error::GeometryError;
use super::piece::{Piece, RayEnd};
use super::tolerances::MIN_WALL_GAP;
use crate::physics::vectors::Vec2;
use std::f64::consts::TAU;

/// Pieces of one curve joined by less wall than this are neighbours, not parts that could touch.
const NEIGHBOUR_LENGTH: f64 = 4.0 * MIN_WALL_GAP;

fn length(piece: &Piece) -> f64 {
    match *piece {
        Piece::Segment { start, end } => (end - start).norm(),
        Piece::Arc { radius, sweep, .. } => radius * sweep.abs(),
        Piece::Ray { .. } => f64::INFINITY,
    }
}

/// Whether `p` lies on the piece, to the geometry's joint tolerance.
fn on_piece(piece: &Piece, p: Vec2) -> bool {
    piece.closest(p).distance <= 1e-9 * p.norm().max(1.0)
}

fn end_points(piece: &Piece) -> Vec<Vec2> {
    match *piece {
        Piece::Segment { start, end } => vec![start, end],
        Piece::Arc { sweep, .. } if sweep.abs() >= TAU => Vec::new(),
        Piece::Arc { .. } => vec![piece.start_point(), piece.end_point()],
        Piece::Ray { anchor, .. } => vec![anchor],
    }
}

fn line_circle_intersections(point: Vec2, direction: Vec2, center: Vec2, radius: f64) -> Vec<Vec2> {
    let foot = point + (center - point).dot(&direction) * direction;
    let off = (center - foot).norm();
    if off > radius {
        return Vec::new();
    }
    let half = (radius * radius - off * off).max(0.0).sqrt();
    vec![foot - half * direction, foot + half * direction]
}

fn circle_circle_intersections(c1: Vec2, r1: f64, c2: Vec2, r2: f64) -> Vec<Vec2> {
    let d = (c2 - c1).norm();
    if d == 0.0 || d > r1 + r2 || d < (r1 - r2).abs() {
        return Vec::new();
    }
    let u = (c2 - c1) / d;
    let along = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
    let half = (r1 * r1 - along * along).max(0.0).sqrt();
    let base = c1 + along * u;
    let normal = Vec2::new(-u.y, u.x);
    vec![base - half * normal, base + half * normal]
}

/// Pairs of points, one on each carrier, among which the closest pair of the two pieces lies
/// whenever it is interior to both: intersections, and the points where both normals are along
/// the line joining them.
fn interior_candidates(a: &Piece, b: &Piece) -> Vec<(Vec2, Vec2)> {
    let line_circle = |point: Vec2, direction: Vec2, center: Vec2, radius: f64| {
        let normal = Vec2::new(-direction.y, direction.x);
        let mut pairs: Vec<(Vec2, Vec2)> =
            line_circle_intersections(point, direction, center, radius)
                .into_iter()
                .map(|p| (p, p))
                .collect();
        for side in [1.0, -1.0] {
            let on_circle = center + side * radius * normal;
            let foot = point + (on_circle - point).dot(&direction) * direction;
            pairs.push((foot, on_circle));
        }
        pairs
    };
    match (Carrier::of(a), Carrier::of(b)) {
        (
            Carrier::Line {
                point: p,
                direction: u,
            },
            Carrier::Line {
                point: q,
                direction: v,
            },
        ) => {
            let denominator = cross(u, v);
            if denominator.abs() <= 1e-15 {
                return Vec::new();
            }
            let s = cross(q - p, v) / denominator;
            let meet = p + s * u;
            vec![(meet, meet)]
        }
        (Carrier::Line { point, direction }, Carrier::Circle { center, radius, .. }) => {
            line_circle(point, direction, center, radius)
        }
        (Carrier::Circle { center, radius, .. }, Carrier::Line { point, direction }) => {
            line_circle(point, direction, center, radius)
                .into_iter()
                .map(|(on_line, on_circle)| (on_circle, on_line))
                .collect()
        }
        (
            Carrier::Circle {
                center: c1,
                radius: r1,
                ..
            },
            Carrier::Circle {
                center: c2,
                radius: r2,
                ..
            },
        ) => {
            let mut pairs: Vec<(Vec2, Vec2)> = circle_circle_intersections(c1, r1, c2, r2)
                .into_iter()
                .map(|p| (p, p))
                .collect();
            let apart = c2 - c1;
            // Concentric circles: every radial pair is critical; full circles have no end
            // points to find one, so take the radial pair through angle 0.
            let u = if apart.norm() > 0.0 {
                apart.normalize()
            } else {
                Vec2::new(1.0, 0.0)
            };
            for s in [1.0, -1.0] {
                for t in [1.0, -1.0] {
                    pairs.push((c1 + s * r1 * u, c2 + t * r2 * u));
                }
            }
            pairs
        }
    }
}

/// The shortest distance between two pieces, and the point of `a` where it is attained.
pub(super) fn closest_approach(a: &Piece, b: &Piece) -> (f64, Vec2) {
    let mut best = (f64::INFINITY, Vec2::zeros());
    let mut consider = |p: Vec2, q: Vec2| {
        let d = (p - q).norm();
        if d < best.0 {
            best = (d, p);
        }
    };
    for e in end_points(a) {
        consider(e, b.closest(e).point);
    }
    for e in end_points(b) {
        consider(a.closest(e).point, e);
    }
    for (p, q) in interior_candidates(a, b) {
        if on_piece(a, p) && on_piece(b, q) {
            consider(p, q);
        }
    }
    best
}

/// The length of wall between pieces `i < j` of one contour, the shorter way round for a closed
/// one.
fn wall_between(contour: &Contour, i: usize, j: usize) -> f64 {
    let lengths: Vec<f64> = contour.pieces.iter().map(length).collect();
    let inside: f64 = lengths[i + 1..j].iter().sum();
    if contour.closed {
        let outside: f64 = lengths[j + 1..].iter().chain(&lengths[..i]).sum();
        inside.min(outside)
    } else {
        inside
    }
}

/// No two parts of the boundary may come closer than [`MIN_WALL_GAP`] but where they join.
pub(super) fn check_touching(contours: &[Contour]) -> Result<(), GeometryError> {
    let pieces: Vec<(usize, usize, &Piece)> = contours
        .iter()
        .enumerate()
        .flat_map(|(k, c)| c.pieces.iter().enumerate().map(move |(i, p)| (k, i, p)))
        .collect();
    for (n, &(ka, ia, a)) in pieces.iter().enumerate() {
        for &(kb, ib, b) in &pieces[n + 1..] {
            if ka == kb && wall_between(&contours[ka], ia, ib) < NEIGHBOUR_LENGTH {
                continue;
            }
            let (gap, at) = closest_approach(a, b);
            if gap < MIN_WALL_GAP {
                return Err(GeometryError::Touching {
                    contour: ka + 1,
                    other: kb + 1,
                    at: [at.x, at.y],
                    gap,
                });
            }
        }
    }
    Ok(())
}

/// Unbounded walls may not meet anywhere, however far out: every pair of rays is checked.
pub(super) fn check_rays(contours: &[Contour]) -> Result<(), GeometryError> {
    // (contour, anchor, direction towards infinity) of every ray.
    let rays: Vec<(usize, Vec2, Vec2)> = contours
        .iter()
        .enumerate()
        .flat_map(|(k, c)| {
            c.pieces.iter().filter_map(move |piece| match *piece {
                Piece::Ray {
                    anchor,
                    direction,
                    end,
                } => Some((
                    k,
                    anchor,
                    match end {
                        RayEnd::Outgoing => direction,
                        RayEnd::Incoming => -direction,
                    },
                )),
                _ => None,
            })
        })
        .collect();
    for (n, &(ka, p, u)) in rays.iter().enumerate() {
        for &(kb, q, v) in &rays[n + 1..] {
            let denominator = cross(u, v);
            if denominator.abs() <= 1e-12 {
                continue;
            }
            let s = cross(q - p, v) / denominator;
            let t = cross(q - p, u) / denominator;
            if s > 0.0 && t > 0.0 {
                let at = p + s * u;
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

#[cfg(test)]
mod tests {
    use super::*;

    fn segment(a: [f64; 2], b: [f64; 2]) -> Piece {
        Piece::Segment {
            start: Vec2::new(a[0], a[1]),
            end: Vec2::new(b[0], b[1]),
        }
    }

    /// `count` points evenly along the piece (rays over their first 20 units).
    fn points_along(piece: &Piece, count: usize) -> Vec<Vec2> {
        (0..=count)
            .map(|k| {
                let s = k as f64 / count as f64;
                match *piece {
                    Piece::Segment { start, end } => start + s * (end - start),
                    Piece::Arc {
                        center,
                        radius,
                        start_angle,
                        sweep,
                    } => {
                        let angle = start_angle + s * sweep;
                        center + radius * Vec2::new(angle.cos(), angle.sin())
                    }
                    Piece::Ray {
                        anchor,
                        direction,
                        end,
                    } => match end {
                        RayEnd::Outgoing => anchor + 20.0 * s * direction,
                        RayEnd::Incoming => anchor - 20.0 * s * direction,
                    },
                }
            })
            .collect()
    }

    #[test]
    fn closest_approach_of_every_kind_of_pair_matches_a_fine_sampling() {
        let arc = Piece::arc_between(
            Vec2::new(0.0, 2.0),
            Vec2::new(1.0, 2.0),
            Vec2::new(-1.0, 2.0),
            false,
        );
        let circle = Piece::circle(Vec2::new(3.0, 0.5), 0.5);
        let ray = Piece::Ray {
            anchor: Vec2::new(-2.0, 0.3),
            direction: Vec2::new(1.0, 0.0),
            end: RayEnd::Outgoing,
        };
        let line = segment([-1.0, -0.5], [2.0, 0.1]);
        let pieces = [arc, circle, ray, line];
        for a in &pieces {
            for b in &pieces {
                if a == b {
                    continue;
                }
                let (exact, at) = closest_approach(a, b);
                let sampled = points_along(a, 20_000)
                    .into_iter()
                    .map(|p| b.closest(p).distance)
                    .fold(f64::INFINITY, f64::min);
                assert!(exact <= sampled + 1e-12, "{a:?} {b:?}: {exact} > {sampled}");
                assert!(sampled - exact < 1e-3, "{a:?} {b:?}: {exact} vs {sampled}");
                assert!((b.closest(at).distance - exact).abs() < 1e-12);
            }
        }
    }
}
