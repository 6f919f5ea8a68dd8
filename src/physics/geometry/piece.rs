//! The smooth pieces a boundary is made of. Each piece answers its own closest-point query in
//! closed form, which is what keeps the domain's signed distance and projection accurate to
//! round-off instead of to a polyline tolerance.

use crate::physics::vectors::Vec2;
use std::f64::consts::TAU;

/// Which way an unbounded wall piece runs off to infinity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RayEnd {
    /// The piece comes in from infinity and ends at its anchor.
    Incoming,
    /// The piece starts at its anchor and runs off to infinity.
    Outgoing,
}

/// One smooth piece of an oriented boundary curve. The domain lies to the *left* of the direction
/// of travel, so the outward normal is the tangent turned clockwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Piece {
    /// A straight segment.
    Segment {
        /// First point.
        start: Vec2,
        /// Last point.
        end: Vec2,
    },
    /// Circular arc from `start_angle` sweeping `sweep` radians (positive: counter-clockwise).
    Arc {
        /// Centre of the circle.
        center: Vec2,
        /// Radius.
        radius: f64,
        /// Angle of the first point.
        start_angle: f64,
        /// Angle swept, positive counter-clockwise.
        sweep: f64,
    },
    /// Half-line through `anchor` along the unit vector `direction` (the direction of travel).
    Ray {
        /// The finite end.
        anchor: Vec2,
        /// Unit direction of travel.
        direction: Vec2,
        /// Whether the ray comes in from infinity or goes out to it.
        end: RayEnd,
    },
}

/// The closest point of a piece to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closest {
    /// The closest point.
    pub point: Vec2,
    /// Unit tangent in the direction of travel at `point`.
    pub tangent: Vec2,
    /// Its distance.
    pub distance: f64,
}

/// Angle of `v` reduced into `[0, 2π)`.
fn wrap_angle(angle: f64) -> f64 {
    let wrapped = angle.rem_euclid(TAU);
    if wrapped >= TAU {
        0.0
    } else {
        wrapped
    }
}

fn unit_from_angle(angle: f64) -> Vec2 {
    Vec2::new(angle.cos(), angle.sin())
}

impl Piece {
    /// Arc from `start` to `end` around `center`, counter-clockwise when `ccw`. A full circle is
    /// not expressible this way (start and end coincide); use [`Piece::circle`].
    pub fn arc_between(center: Vec2, start: Vec2, end: Vec2, ccw: bool) -> Piece {
        let a0 = (start - center).y.atan2((start - center).x);
        let a1 = (end - center).y.atan2((end - center).x);
        let ccw_sweep = wrap_angle(a1 - a0);
        let sweep = if ccw {
            ccw_sweep
        } else if ccw_sweep == 0.0 {
            0.0
        } else {
            ccw_sweep - TAU
        };
        Piece::Arc {
            center,
            radius: (start - center).norm(),
            start_angle: a0,
            sweep,
        }
    }

    /// A full counter-clockwise circle starting at angle 0.
    pub fn circle(center: Vec2, radius: f64) -> Piece {
        Piece::Arc {
            center,
            radius,
            start_angle: 0.0,
            sweep: TAU,
        }
    }

    /// First point of the piece (for an incoming ray there is none; its anchor is returned).
    pub fn start_point(&self) -> Vec2 {
        match *self {
            Piece::Segment { start, .. } => start,
            Piece::Arc {
                center,
                radius,
                start_angle,
                ..
            } => center + radius * unit_from_angle(start_angle),
            Piece::Ray { anchor, .. } => anchor,
        }
    }

    /// Last point of the piece (for an outgoing ray, its anchor).
    pub fn end_point(&self) -> Vec2 {
        match *self {
            Piece::Segment { end, .. } => end,
            Piece::Arc {
                center,
                radius,
                start_angle,
                sweep,
            } => center + radius * unit_from_angle(start_angle + sweep),
            Piece::Ray { anchor, .. } => anchor,
        }
    }

    /// Unit tangent at the first point.
    pub fn start_tangent(&self) -> Vec2 {
        match *self {
            Piece::Segment { start, end } => (end - start).normalize(),
            Piece::Arc {
                start_angle, sweep, ..
            } => arc_tangent(start_angle, sweep),
            Piece::Ray { direction, .. } => direction,
        }
    }

    /// Unit tangent at the last point.
    pub fn end_tangent(&self) -> Vec2 {
        match *self {
            Piece::Segment { start, end } => (end - start).normalize(),
            Piece::Arc {
                start_angle, sweep, ..
            } => arc_tangent(start_angle + sweep, sweep),
            Piece::Ray { direction, .. } => direction,
        }
    }

    /// The same set of points travelled the other way.
    pub fn reversed(&self) -> Piece {
        match *self {
            Piece::Segment { start, end } => Piece::Segment {
                start: end,
                end: start,
            },
            Piece::Arc {
                center,
                radius,
                start_angle,
                sweep,
            } => Piece::Arc {
                center,
                radius,
                start_angle: start_angle + sweep,
                sweep: -sweep,
            },
            Piece::Ray {
                anchor,
                direction,
                end,
            } => Piece::Ray {
                anchor,
                direction: -direction,
                end: match end {
                    RayEnd::Incoming => RayEnd::Outgoing,
                    RayEnd::Outgoing => RayEnd::Incoming,
                },
            },
        }
    }

    /// Radius of curvature where the piece bends; `None` for straight pieces.
    pub fn curvature_radius(&self) -> Option<f64> {
        match *self {
            Piece::Arc { radius, .. } => Some(radius),
            _ => None,
        }
    }

    /// The point of the piece closest to `p`, in closed form.
    pub fn closest(&self, p: Vec2) -> Closest {
        match *self {
            Piece::Segment { start, end } => {
                let along = end - start;
                let length_sq = along.norm_squared();
                let s = ((p - start).dot(&along) / length_sq).clamp(0.0, 1.0);
                let point = start + s * along;
                Closest {
                    point,
                    tangent: along / length_sq.sqrt(),
                    distance: (p - point).norm(),
                }
            }
            Piece::Ray {
                anchor,
                direction,
                end,
            } => {
                let s = (p - anchor).dot(&direction);
                let s = match end {
                    RayEnd::Incoming => s.min(0.0),
                    RayEnd::Outgoing => s.max(0.0),
                };
                let point = anchor + s * direction;
                Closest {
                    point,
                    tangent: direction,
                    distance: (p - point).norm(),
                }
            }
            Piece::Arc {
                center,
                radius,
                start_angle,
                sweep,
            } => {
                let offset = p - center;
                let angle = offset.y.atan2(offset.x);
                let inside_sweep = if sweep.abs() >= TAU {
                    true
                } else if sweep >= 0.0 {
                    wrap_angle(angle - start_angle) <= sweep
                } else {
                    wrap_angle(start_angle - angle) <= -sweep
                };
                if inside_sweep && offset.norm() > 0.0 {
                    // Scaling the offset keeps full relative precision; going through the angle
                    // would lose a few digits near the axes.
                    let point = center + offset * (radius / offset.norm());
                    Closest {
                        point,
                        tangent: arc_tangent(angle, sweep),
                        distance: (offset.norm() - radius).abs(),
                    }
                } else {
                    let first = self.start_point();
                    let last = self.end_point();
                    let (point, tangent) = if (p - first).norm() <= (p - last).norm() {
                        (first, self.start_tangent())
                    } else {
                        (last, self.end_tangent())
                    };
                    Closest {
                        point,
                        tangent,
                        distance: (p - point).norm(),
                    }
                }
            }
        }
    }

    /// Points along the piece for drawing, at most `max_chord_error` away from the true curve.
    /// Rays are drawn over `ray_length`.
    pub fn sample(&self, max_chord_error: f64, ray_length: f64, out: &mut Vec<Vec2>) {
        match *self {
            Piece::Segment { start, end } => {
                out.push(start);
                out.push(end);
            }
            Piece::Ray {
                anchor,
                direction,
                end,
            } => match end {
                RayEnd::Incoming => {
                    out.push(anchor - ray_length * direction);
                    out.push(anchor);
                }
                RayEnd::Outgoing => {
                    out.push(anchor);
                    out.push(anchor + ray_length * direction);
                }
            },
            Piece::Arc {
                center,
                radius,
                start_angle,
                sweep,
            } => {
                // Chord error of an arc step h is r(1 - cos(h/2)).
                let max_step = 2.0 * (1.0 - (max_chord_error / radius).min(1.0)).acos();
                let steps = ((sweep.abs() / max_step.max(1e-3)).ceil() as usize).clamp(2, 4096);
                for k in 0..=steps {
                    let angle = start_angle + sweep * k as f64 / steps as f64;
                    out.push(center + radius * unit_from_angle(angle));
                }
            }
        }
    }
}

fn arc_tangent(angle: f64, sweep: f64) -> Vec2 {
    let ccw = Vec2::new(-angle.sin(), angle.cos());
    if sweep >= 0.0 {
        ccw
    } else {
        -ccw
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_closest_point_is_radial_inside_the_sweep() {
        let arc = Piece::arc_between(
            Vec2::zeros(),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
            true,
        );
        let c = arc.closest(Vec2::new(2.0, 2.0));
        let expected = Vec2::new(1.0, 1.0) / 2f64.sqrt();
        assert!((c.point - expected).norm() < 1e-15);
        assert!((c.distance - (8f64.sqrt() - 1.0)).abs() < 1e-15);
        // Outside the quarter sweep the nearest point is an end point.
        let c = arc.closest(Vec2::new(1.0, -1.0));
        assert!((c.point - Vec2::new(1.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn clockwise_arc_has_the_opposite_tangent_and_complementary_sweep() {
        let ccw = Piece::arc_between(
            Vec2::zeros(),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
            true,
        );
        let cw = Piece::arc_between(
            Vec2::zeros(),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
            false,
        );
        let (Piece::Arc { sweep: a, .. }, Piece::Arc { sweep: b, .. }) = (ccw, cw) else {
            unreachable!()
        };
        assert!((a - TAU / 4.0).abs() < 1e-15);
        assert!((b + 3.0 * TAU / 4.0).abs() < 1e-15);
        assert!((ccw.start_tangent() + cw.start_tangent()).norm() < 1e-15);
        // The clockwise three-quarter arc passes through (-1, 0); the ccw quarter does not.
        assert!(cw.closest(Vec2::new(-2.0, 0.0)).distance < 1.0 + 1e-15);
        assert!(ccw.closest(Vec2::new(-2.0, 0.0)).distance > 2.0);
    }

    #[test]
    fn reversing_keeps_the_point_set_and_flips_the_tangent() {
        let arc = Piece::arc_between(
            Vec2::new(0.5, 0.0),
            Vec2::new(0.1, 0.3),
            Vec2::new(0.1, -0.3),
            false,
        );
        let back = arc.reversed();
        assert!((arc.start_point() - back.end_point()).norm() < 1e-15);
        let q = Vec2::new(1.3, 0.2);
        let (a, b) = (arc.closest(q), back.closest(q));
        assert!((a.point - b.point).norm() < 1e-15);
        assert!((a.tangent + b.tangent).norm() < 1e-15);
    }

    #[test]
    fn rays_clamp_at_their_anchor() {
        let ray = Piece::Ray {
            anchor: Vec2::new(1.0, 0.0),
            direction: Vec2::new(1.0, 0.0),
            end: RayEnd::Incoming,
        };
        assert_eq!(ray.closest(Vec2::new(5.0, 1.0)).point, Vec2::new(1.0, 0.0));
        assert_eq!(
            ray.closest(Vec2::new(-5.0, 1.0)).point,
            Vec2::new(-5.0, 0.0)
        );
    }
}
