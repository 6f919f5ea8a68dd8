//! Polylines of the boundary: where two segments cross, and the part of a polyline inside a
//! range of x₁ (for drawing unbounded walls and checking their finite part).

use crate::physics::vectors::Vec2;

/// Where segments pq and rt cross at a single interior point of both (touching end points and
/// collinear overlaps of consecutive pieces are not crossings).
pub(super) fn proper_crossing(p: Vec2, q: Vec2, r: Vec2, t: Vec2) -> Option<Vec2> {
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
pub(super) fn clip_to_x_range(points: &[Vec2], range: (f64, f64)) -> Vec<Vec<Vec2>> {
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
