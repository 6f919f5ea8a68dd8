//! The density profile an ensemble measures, in the plane or in space: about the centre of a
//! bounded Ω, about the axis of a pipe, or across the walls of a channel, always per unit
//! measure of its bins, so that a uniform density is flat.

use crate::physics::geometry::{Domain, Domain3, Sweep, Walls};
use crate::physics::vectors::{Vec2, Vec3, Vector};
use std::f64::consts::PI;

/// Bins of the density profile.
pub const PROFILE_BINS: usize = 40;

/// How an ensemble bins its particles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Profile<const D: usize = 2> {
    /// |x − centre| in [0, radius), per unit area (plane) or volume (space) of each ring or
    /// shell.
    Radial {
        /// The centre of Ω's bounding box.
        centre: Vector<D>,
        /// The largest distance from it to ∂Ω.
        radius: f64,
    },
    /// The distance from the line through `origin` along `axis` in [0, radius), per unit area
    /// of each ring of the cross-section: a pipe, or a duct of a bounded section, whose walls
    /// run off along the axis.
    AboutAxis {
        /// A point of the axis.
        origin: Vector<D>,
        /// Its unit direction.
        axis: Vector<D>,
        /// The largest distance from the axis to ∂Ω.
        radius: f64,
    },
    /// x·normal in [low, high), per unit length across the walls.
    Across {
        /// The unit normal of the walls' direction at infinity, pointing up (or right).
        normal: Vector<D>,
        /// The lowest wall point along it.
        low: f64,
        /// The highest.
        high: f64,
    },
}

/// Walls whose Ω an ensemble can profile.
pub trait Profiled<const D: usize>: Walls<D> + Clone {
    /// The profile that suits Ω.
    fn profile(&self) -> Profile<D>;
}

impl<const D: usize> Profile<D> {
    /// The profile that suits `walls`.
    pub fn of<W: Profiled<D>>(walls: &W) -> Profile<D> {
        walls.profile()
    }

    /// The bin of point `p` (`None` outside the profile's range).
    pub fn bin(&self, p: Vector<D>) -> Option<usize> {
        let (value, low, high) = match *self {
            Profile::Radial { centre, radius } => ((p - centre).norm(), 0.0, radius),
            Profile::AboutAxis {
                origin,
                axis,
                radius,
            } => {
                let offset = p - origin;
                ((offset - offset.dot(&axis) * axis).norm(), 0.0, radius)
            }
            Profile::Across { normal, low, high } => (p.dot(&normal), low, high),
        };
        let k = ((value - low) / (high - low) * PROFILE_BINS as f64).floor();
        (k >= 0.0 && k < PROFILE_BINS as f64).then_some(k as usize)
    }

    /// The bins' edges, `PROFILE_BINS + 1` of them.
    pub fn edges(&self) -> Vec<f64> {
        let (low, high) = match *self {
            Profile::Radial { radius, .. } | Profile::AboutAxis { radius, .. } => (0.0, radius),
            Profile::Across { low, high, .. } => (low, high),
        };
        (0..=PROFILE_BINS)
            .map(|k| low + (high - low) * k as f64 / PROFILE_BINS as f64)
            .collect()
    }

    /// The measure of bin k: the area of a ring (plane) or the volume of a shell (space), the
    /// area of a ring of the cross-section about an axis, or the width of a band across.
    pub fn bin_measure(&self, k: usize) -> f64 {
        let edges = self.edges();
        let (inner, outer) = (edges[k], edges[k + 1]);
        match (self, D) {
            (Profile::Radial { .. }, 3) => 4.0 / 3.0 * PI * (outer.powi(3) - inner.powi(3)),
            // A ring of the plane, or of a pipe's cross-section in space.
            (Profile::Radial { .. }, _) | (Profile::AboutAxis { .. }, 3) => {
                PI * (outer.powi(2) - inner.powi(2))
            }
            // About a line in the plane: two bands.
            (Profile::AboutAxis { .. }, _) => 2.0 * (outer - inner),
            (Profile::Across { .. }, _) => outer - inner,
        }
    }

    /// The width of a bin: also the width of the wall layer whose fraction an ensemble reports.
    pub fn bin_width(&self) -> f64 {
        let edges = self.edges();
        edges[1] - edges[0]
    }

    /// What the profile measures, for labels.
    pub fn describe(&self) -> String {
        let per = if D == 3 {
            "per unit volume"
        } else {
            "per unit area"
        };
        match *self {
            Profile::Radial { centre, .. } => format!(
                "density {per} against the distance r from {}",
                coordinates(&centre)
            ),
            Profile::AboutAxis { origin, axis, .. } => format!(
                "density per unit area of the cross-section against the distance ρ from the axis through {} along {}",
                coordinates(&origin),
                coordinates(&axis)
            ),
            Profile::Across { normal, .. } if normal == up::<D>() => {
                "density per unit height against x₂".to_string()
            }
            Profile::Across { normal, .. } => format!(
                "density per unit length against x·{}, across the walls",
                coordinates(&normal)
            ),
        }
    }
}

/// The unit vector along x₂.
fn up<const D: usize>() -> Vector<D> {
    let mut e = Vector::<D>::zeros();
    e[1] = 1.0;
    e
}

/// A point or direction as "(x₁, x₂, …)" to three decimals.
fn coordinates<const D: usize>(v: &Vector<D>) -> String {
    let parts: Vec<String> = v.iter().map(|c| format!("{c:.3}")).collect();
    format!("({})", parts.join(", "))
}

/// The walls of `domain` drawn a diagonal of their box beyond it, as points: parallel walls give
/// the same range at any length.
fn far_wall_points(domain: &Domain) -> impl Iterator<Item = Vec2> {
    let (lo, hi) = domain.finite_bounding_box();
    let reach = (hi - lo).norm().max(1.0);
    domain
        .polylines(1e-4, (lo.x - reach, hi.x + reach))
        .into_iter()
        .flatten()
}

impl Profiled<2> for Domain {
    fn profile(&self) -> Profile<2> {
        let (lo, hi) = self.finite_bounding_box();
        if self.is_bounded() {
            let centre = 0.5 * (lo + hi);
            let radius = self
                .polylines(1e-4, (lo.x, hi.x))
                .iter()
                .flatten()
                .map(|p| (p - centre).norm())
                .fold(0.0, f64::max);
            Profile::Radial { centre, radius }
        } else {
            let along = self.far_direction().unwrap_or(Vec2::new(1.0, 0.0));
            let mut normal = Vec2::new(-along.y, along.x);
            if normal.y < 0.0 || (normal.y == 0.0 && normal.x < 0.0) {
                normal = -normal;
            }
            let (low, high) = far_wall_points(self)
                .map(|p| p.dot(&normal))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            Profile::Across { normal, low, high }
        }
    }
}

impl Profiled<3> for Domain3 {
    fn profile(&self) -> Profile<3> {
        let section = self.outer().section();
        match self.outer().sweep() {
            // The section's v is the distance from the axis, so that both profiles are the
            // section's wall points measured in its own plane, to the plane's precision.
            Sweep::Revolution { origin, axis } if self.is_bounded() => {
                let (lo, hi) = section.finite_bounding_box();
                let middle = 0.5 * (lo.x + hi.x);
                Profile::Radial {
                    centre: origin + middle * axis,
                    radius: far_wall_points(section)
                        .map(|p| Vec2::new(p.x - middle, p.y).norm())
                        .fold(0.0, f64::max),
                }
            }
            Sweep::Revolution { origin, axis } => Profile::AboutAxis {
                origin,
                axis,
                radius: far_wall_points(section)
                    .map(|p| p.y.abs())
                    .fold(0.0, f64::max),
            },
            // Every cut x₃ = c is the section: its own profile, in the section's coordinates.
            Sweep::Extrusion => match section.profile() {
                Profile::Radial { centre, radius } => Profile::AboutAxis {
                    origin: Vec3::new(centre.x, centre.y, 0.0),
                    axis: Vec3::z(),
                    radius,
                },
                Profile::AboutAxis {
                    origin,
                    axis,
                    radius,
                } => Profile::AboutAxis {
                    origin: Vec3::new(origin.x, origin.y, 0.0),
                    axis: Vec3::new(axis.x, axis.y, 0.0),
                    radius,
                },
                Profile::Across { normal, low, high } => Profile::Across {
                    normal: Vec3::new(normal.x, normal.y, 0.0),
                    low,
                    high,
                },
            },
        }
    }
}
