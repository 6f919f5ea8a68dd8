//! Initial particle positions: the paper's random configurations with a minimum separation
//! (its sets G₁ and G₂) and the regular square grid of the channel experiments.

use crate::physics::geometry::{BoundaryQuery, Domain, ON_WALL_TOLERANCE};
use crate::physics::num::Num;
use crate::physics::vectors::Vec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;

/// A region to place particles in (intersected with Ω).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Region {
    /// A disk.
    Disk {
        /// Centre.
        center: Vec2,
        /// Radius.
        radius: f64,
    },
    /// An axis-aligned rectangle.
    Rectangle {
        /// Lower left corner.
        min: Vec2,
        /// Upper right corner.
        max: Vec2,
    },
}

impl Region {
    /// Whether `p` lies in the open region.
    pub fn contains(&self, p: Vec2) -> bool {
        match *self {
            Region::Disk { center, radius } => (p - center).norm() < radius,
            Region::Rectangle { min, max } => {
                p.x > min.x && p.x < max.x && p.y > min.y && p.y < max.y
            }
        }
    }

    /// The smallest box around the region.
    pub fn bounding_box(&self) -> (Vec2, Vec2) {
        match *self {
            Region::Disk { center, radius } => {
                (center - Vec2::repeat(radius), center + Vec2::repeat(radius))
            }
            Region::Rectangle { min, max } => (min, max),
        }
    }

    /// The area.
    pub fn area(&self) -> f64 {
        match *self {
            Region::Disk { radius, .. } => std::f64::consts::PI * radius * radius,
            Region::Rectangle { min, max } => (max.x - min.x) * (max.y - min.y),
        }
    }
}

/// Why initial data cannot be placed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlacementError {
    /// Random addition ran out of attempts.
    #[error("could place only {placed} of {requested} particles with separation {} in {attempts} random attempts; lower n or the separation, or enlarge the region", Num(*separation))]
    TooCrowded {
        /// Particles placed.
        placed: usize,
        /// Particles asked for.
        requested: usize,
        /// The separation.
        separation: f64,
        /// Candidates drawn.
        attempts: u64,
    },
    /// A given point lies outside Ω̄.
    #[error("initial particle {index} at ({:.6}, {:.6}) lies outside the domain (more than {ON_WALL_TOLERANCE:e} beyond its wall)", at[0], at[1])]
    OutsideDomain {
        /// The particle.
        index: usize,
        /// Where.
        at: [f64; 2],
    },
    /// Two given points coincide under a singular law.
    #[error("initial particles {first} and {second} are both at ({}, {}): their interaction energy {law} is infinite there; move one of them", Num(at[0]), Num(at[1]))]
    Coincident {
        /// One particle.
        first: usize,
        /// The other.
        second: usize,
        /// Where.
        at: [f64; 2],
        /// The law between them, e.g. `V = 1/|x|`.
        law: String,
    },
    /// A species' particles could not be placed.
    #[error("species #{}: {problem}", species + 1)]
    InSpecies {
        /// The species, from 0.
        species: usize,
        /// Why (a field, not the error's source, so that it is printed once).
        problem: Box<PlacementError>,
    },
    /// The region has no extent.
    #[error("the region to place particles in has no usable extent (bounding box {lo:?} to {hi:?}); give it a positive, finite size")]
    DegenerateRegion {
        /// Lower corner.
        lo: [f64; 2],
        /// Upper corner.
        hi: [f64; 2],
    },
}

/// Uniform random points in `region ∩ Ω`, pairwise at least `separation` apart, by random
/// sequential addition: candidates are drawn uniformly and kept when they respect the separation
/// to every point kept so far (a hash grid of cell size `separation` makes each check O(1)).
/// Reproducible from `seed`; gives up after `max_attempts` candidates.
pub fn uniform_separated(
    domain: &Domain,
    region: Region,
    n: usize,
    separation: f64,
    seed: u64,
    max_attempts: u64,
) -> Result<Vec<Vec2>, PlacementError> {
    uniform_separated_among(domain, region, n, separation, seed, max_attempts, &[])
}

/// [`uniform_separated`], also keeping the separation to the points `placed` before (another
/// species'); returns only the new points.
pub fn uniform_separated_among(
    domain: &Domain,
    region: Region,
    n: usize,
    separation: f64,
    seed: u64,
    max_attempts: u64,
    placed: &[Vec2],
) -> Result<Vec<Vec2>, PlacementError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (lo, hi) = region.bounding_box();
    // Drawing from an empty or infinite range has no meaning (and the sampler would panic).
    let width = hi - lo;
    if !(width.x > 0.0 && width.y > 0.0 && width.x.is_finite() && width.y.is_finite()) {
        return Err(PlacementError::DegenerateRegion {
            lo: [lo.x, lo.y],
            hi: [hi.x, hi.y],
        });
    }
    let cell = |p: Vec2| -> (i64, i64) {
        (
            ((p.x - lo.x) / separation).floor() as i64,
            ((p.y - lo.y) / separation).floor() as i64,
        )
    };
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    let mut points: Vec<Vec2> = Vec::with_capacity(placed.len() + n);
    for &p in placed {
        grid.entry(cell(p)).or_default().push(points.len());
        points.push(p);
    }
    let mut attempts = 0u64;
    while points.len() < placed.len() + n {
        if attempts >= max_attempts {
            return Err(PlacementError::TooCrowded {
                placed: points.len() - placed.len(),
                requested: n,
                separation,
                attempts,
            });
        }
        attempts += 1;
        let p = Vec2::new(rng.random_range(lo.x..hi.x), rng.random_range(lo.y..hi.y));
        if !region.contains(p) || domain.signed_distance(p) >= 0.0 {
            continue;
        }
        let (cx, cy) = cell(p);
        let crowded = (cx - 1..=cx + 1)
            .flat_map(|gx| (cy - 1..=cy + 1).map(move |gy| (gx, gy)))
            .filter_map(|key| grid.get(&key))
            .flatten()
            .any(|&j| (points[j] - p).norm() < separation);
        if crowded {
            continue;
        }
        grid.entry((cx, cy)).or_default().push(points.len());
        points.push(p);
    }
    Ok(points.split_off(placed.len()))
}

/// `n` points on a square grid filling the rectangle `[min, max]`, cell-centred. The grid has as
/// close to square cells as `n` allows; when `n` is not a full grid the last column (the one at
/// the smallest x) is partly filled.
pub fn square_grid(
    domain: &Domain,
    min: Vec2,
    max: Vec2,
    n: usize,
) -> Result<Vec<Vec2>, PlacementError> {
    let (width, height) = (max.x - min.x, max.y - min.y);
    let spacing = (width * height / n as f64).sqrt();
    let mut columns = ((width / spacing).round() as usize).max(1);
    let mut rows = ((height / spacing).round() as usize).max(1);
    while columns * rows < n {
        // Grow the direction whose cells are currently the longer.
        if width / columns as f64 >= height / rows as f64 {
            columns += 1;
        } else {
            rows += 1;
        }
    }
    let (dx, dy) = (width / columns as f64, height / rows as f64);
    let points: Vec<Vec2> = (0..columns)
        .rev()
        .flat_map(|c| {
            (0..rows).map(move |r| {
                Vec2::new(min.x + (c as f64 + 0.5) * dx, min.y + (r as f64 + 0.5) * dy)
            })
        })
        .take(n)
        .collect();
    let mut points = points;
    admit(domain, &mut points)?;
    Ok(points)
}

/// Explicit initial positions must be admissible: in Ω̄ (see [`admit`]). Returns them as
/// admitted. Whether two may share a point depends on the law between them (see
/// [`coincident_pairs`]).
pub fn check_points(domain: &Domain, points: &[Vec2]) -> Result<Vec<Vec2>, PlacementError> {
    let mut points = points.to_vec();
    admit(domain, &mut points)?;
    Ok(points)
}

/// Every pair (first, later) of points at the same place, in the order of the later one. Two
/// particles on one point have infinite energy under a singular law (the pair kernels would
/// silently skip the pair, as they skip a particle's interaction with itself); a bounded law
/// lets them start there.
pub fn coincident_pairs(points: &[Vec2]) -> Vec<(usize, usize)> {
    let mut seen = HashMap::with_capacity(points.len());
    let mut pairs = Vec::new();
    for (i, p) in points.iter().enumerate() {
        // Adding 0.0 turns −0.0 into 0.0, so that the bit patterns of equal points agree.
        let key = ((p.x + 0.0).to_bits(), (p.y + 0.0).to_bits());
        match seen.get(&key) {
            Some(&first) => pairs.push((first, i)),
            None => {
                seen.insert(key, i);
            }
        }
    }
    pairs
}

/// Every point must lie in Ω̄, the paper's admissible set G = Ω̄ⁿ: inside Ω, or on ∂Ω to within
/// [`ON_WALL_TOLERANCE`]; a point that far outside the wall is put exactly on it, where the
/// contact tracking counts it anyway.
pub fn admit(domain: &Domain, points: &mut [Vec2]) -> Result<(), PlacementError> {
    for (index, p) in points.iter_mut().enumerate() {
        let nearest = domain.nearest(*p);
        if nearest.signed_distance > ON_WALL_TOLERANCE {
            return Err(PlacementError::OutsideDomain {
                index,
                at: [p.x, p.y],
            });
        }
        if nearest.signed_distance > 0.0 {
            *p = nearest.point;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::geometry::{Contour, Role};

    fn unit_disk() -> Domain {
        Domain::new(vec![(Contour::circle(Vec2::zeros(), 1.0), Role::Outer)]).unwrap()
    }

    #[test]
    fn separated_points_respect_region_domain_and_separation() {
        let region = Region::Disk {
            center: Vec2::new(0.5, 0.0),
            radius: 0.5,
        };
        let pts = uniform_separated(&unit_disk(), region, 500, 0.03, 7, 1_000_000).unwrap();
        assert_eq!(pts.len(), 500);
        for (i, p) in pts.iter().enumerate() {
            assert!(region.contains(*p));
            for q in &pts[..i] {
                assert!((p - q).norm() >= 0.03);
            }
        }
        let again = uniform_separated(&unit_disk(), region, 500, 0.03, 7, 1_000_000).unwrap();
        assert_eq!(pts, again);
        let other = uniform_separated(&unit_disk(), region, 500, 0.03, 8, 1_000_000).unwrap();
        assert_ne!(pts, other);
    }

    #[test]
    fn impossible_packing_reports_how_many_fit() {
        let region = Region::Disk {
            center: Vec2::zeros(),
            radius: 0.1,
        };
        let err = uniform_separated(&unit_disk(), region, 100, 0.05, 1, 20_000).unwrap_err();
        let PlacementError::TooCrowded { placed, .. } = err else {
            panic!("{err}")
        };
        // Disks of diameter 0.05 in a disk of radius 0.1: a handful fit, never 100.
        assert!((3..30).contains(&placed), "placed {placed}");
    }

    #[test]
    fn channel_grid_is_sixty_by_fifteen_with_spacing_0_08() {
        // A disk large enough to contain the channel's initial block.
        let strip = Domain::new(vec![(
            Contour::circle(Vec2::new(0.7, 0.6), 10.0),
            Role::Outer,
        )])
        .unwrap();
        let pts = square_grid(&strip, Vec2::new(-1.7, 0.0), Vec2::new(3.1, 1.2), 900).unwrap();
        assert_eq!(pts.len(), 900);
        let xs: std::collections::BTreeSet<i64> =
            pts.iter().map(|p| (p.x * 1e6).round() as i64).collect();
        let ys: std::collections::BTreeSet<i64> =
            pts.iter().map(|p| (p.y * 1e6).round() as i64).collect();
        assert_eq!((xs.len(), ys.len()), (60, 15));
        assert!((pts[0].y - 0.04).abs() < 1e-12);
        assert!((pts[0].x - (3.1 - 0.04)).abs() < 1e-12);
    }

    #[test]
    fn coincident_points_are_named_with_their_indices() {
        let points = [
            Vec2::new(0.1, 0.0),
            Vec2::new(-0.0, 0.2),
            Vec2::new(0.3, 0.3),
            Vec2::new(0.0, 0.2),
        ];
        assert_eq!(coincident_pairs(&points), [(1, 3)]);
        assert!(coincident_pairs(&points[..3]).is_empty());
        assert!(check_points(&unit_disk(), &points).is_ok());
    }

    #[test]
    fn a_region_without_extent_is_an_error_not_a_panic() {
        for radius in [1e-300, 1e308] {
            let region = Region::Disk {
                center: Vec2::new(0.5, 0.0),
                radius,
            };
            let err = uniform_separated(&unit_disk(), region, 5, 0.01, 1, 100).unwrap_err();
            assert!(
                matches!(err, PlacementError::DegenerateRegion { .. }),
                "{err}"
            );
        }
    }

    #[test]
    fn grid_outside_the_domain_is_rejected() {
        let err =
            square_grid(&unit_disk(), Vec2::new(0.5, 0.5), Vec2::new(1.5, 1.5), 16).unwrap_err();
        assert!(matches!(err, PlacementError::OutsideDomain { .. }));
    }
}
