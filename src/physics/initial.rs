//! Initial particle positions: the paper's random configurations with a minimum separation
//! (its sets G₁ and G₂) and the regular grid of the channel experiments, written once for the
//! plane and for space.

use crate::physics::geometry::{BoundaryQuery, ON_WALL_TOLERANCE};
use crate::physics::num::Num;
use crate::physics::vectors::Vector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;

/// A region to place particles in (intersected with Ω).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Region<const D: usize = 2> {
    /// A disk (in space, a ball).
    Disk {
        /// Centre.
        center: Vector<D>,
        /// Radius.
        radius: f64,
    },
    /// An axis-aligned rectangle (in space, a box).
    Rectangle {
        /// Lowest corner.
        min: Vector<D>,
        /// Highest corner.
        max: Vector<D>,
    },
}

impl<const D: usize> Region<D> {
    /// Whether `p` lies in the open region.
    pub fn contains(&self, p: Vector<D>) -> bool {
        match *self {
            Region::Disk { center, radius } => (p - center).norm() < radius,
            Region::Rectangle { min, max } => (0..D).all(|k| p[k] > min[k] && p[k] < max[k]),
        }
    }

    /// The smallest box around the region.
    pub fn bounding_box(&self) -> (Vector<D>, Vector<D>) {
        match *self {
            Region::Disk { center, radius } => (
                center - Vector::<D>::repeat(radius),
                center + Vector::<D>::repeat(radius),
            ),
            Region::Rectangle { min, max } => (min, max),
        }
    }

    /// The area (in space, the volume).
    pub fn measure(&self) -> f64 {
        match *self {
            Region::Disk { radius, .. } => ball_measure::<D>(radius),
            Region::Rectangle { min, max } => (max - min).product(),
        }
    }
}

/// The area of a disk or the volume of a ball of radius `r`.
pub fn ball_measure<const D: usize>(r: f64) -> f64 {
    use std::f64::consts::PI;
    if D == 3 {
        4.0 / 3.0 * PI * r * r * r
    } else {
        PI * r * r
    }
}

/// The D-th root of a measure: the side of a square (or cube) of that area (or volume).
pub fn side_of<const D: usize>(measure: f64) -> f64 {
    if D == 3 {
        measure.cbrt()
    } else {
        measure.sqrt()
    }
}

/// A point's coordinates as the messages print them: "(x, y)" or "(x, y, z)", each as `shown`
/// writes it.
fn coordinates(at: &[f64], shown: impl Fn(f64) -> String) -> String {
    let parts: Vec<String> = at.iter().map(|&c| shown(c)).collect();
    format!("({})", parts.join(", "))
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
    #[error("initial particle {index} at {} lies outside the domain (more than {ON_WALL_TOLERANCE:e} beyond its wall)", coordinates(at, |c| format!("{c:.6}")))]
    OutsideDomain {
        /// The particle.
        index: usize,
        /// Where (two or three coordinates).
        at: Vec<f64>,
    },
    /// Two given points coincide under a singular law.
    #[error("initial particles {first} and {second} are both at {}: their interaction energy {law} is infinite there; move one of them", coordinates(at, |c| Num(c).to_string()))]
    Coincident {
        /// One particle.
        first: usize,
        /// The other.
        second: usize,
        /// Where (two or three coordinates).
        at: Vec<f64>,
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
        /// Lowest corner.
        lo: Vec<f64>,
        /// Highest corner.
        hi: Vec<f64>,
    },
}

/// Uniform random points in `region ∩ Ω`, pairwise at least `separation` apart, by random
/// sequential addition: candidates are drawn uniformly and kept when they respect the separation
/// to every point kept so far (a hash grid of cell size `separation` makes each check O(1)).
/// Reproducible from `seed`; gives up after `max_attempts` candidates.
pub fn uniform_separated<const D: usize>(
    domain: &impl BoundaryQuery<D>,
    region: Region<D>,
    n: usize,
    separation: f64,
    seed: u64,
    max_attempts: u64,
) -> Result<Vec<Vector<D>>, PlacementError> {
    uniform_separated_among(domain, region, n, separation, seed, max_attempts, &[])
}

/// The grid cells next to `cell` and itself: 3 × 3 in the plane, 3 × 3 × 3 in space.
fn neighbourhood<const D: usize>(cell: [i64; D]) -> impl Iterator<Item = [i64; D]> {
    (0..3usize.pow(D as u32)).map(move |code| {
        let mut key = cell;
        let mut rest = code;
        // The last coordinate varies fastest, as the nested loops over (x, y) always did.
        for k in (0..D).rev() {
            key[k] += (rest % 3) as i64 - 1;
            rest /= 3;
        }
        key
    })
}

/// [`uniform_separated`], also keeping the separation to the points `placed` before (another
/// species'); returns only the new points.
pub fn uniform_separated_among<const D: usize>(
    domain: &impl BoundaryQuery<D>,
    region: Region<D>,
    n: usize,
    separation: f64,
    seed: u64,
    max_attempts: u64,
    placed: &[Vector<D>],
) -> Result<Vec<Vector<D>>, PlacementError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (lo, hi) = region.bounding_box();
    // Drawing from an empty or infinite range has no meaning (and the sampler would panic).
    let width = hi - lo;
    if !width.iter().all(|w| *w > 0.0 && w.is_finite()) {
        return Err(PlacementError::DegenerateRegion {
            lo: lo.iter().copied().collect(),
            hi: hi.iter().copied().collect(),
        });
    }
    let cell = |p: Vector<D>| -> [i64; D] {
        std::array::from_fn(|k| ((p[k] - lo[k]) / separation).floor() as i64)
    };
    let mut grid: HashMap<[i64; D], Vec<usize>> = HashMap::new();
    let mut points: Vec<Vector<D>> = Vec::with_capacity(placed.len() + n);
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
        let p = Vector::<D>::from_fn(|k, _| rng.random_range(lo[k]..hi[k]));
        if !region.contains(p) || domain.signed_distance(p) >= 0.0 {
            continue;
        }
        let home = cell(p);
        let crowded = neighbourhood(home)
            .filter_map(|key| grid.get(&key))
            .flatten()
            .any(|&j| (points[j] - p).norm() < separation);
        if crowded {
            continue;
        }
        grid.entry(home).or_default().push(points.len());
        points.push(p);
    }
    Ok(points.split_off(placed.len()))
}

/// `n` points on a grid filling the box `[min, max]` (a rectangle in the plane), cell-centred.
/// The grid has as close to square (cubic) cells as `n` allows; when `n` is not a full grid the
/// last layer (the one at the smallest x₁) is partly filled.
pub fn square_grid<const D: usize>(
    domain: &impl BoundaryQuery<D>,
    min: Vector<D>,
    max: Vector<D>,
    n: usize,
) -> Result<Vec<Vector<D>>, PlacementError> {
    let extent = max - min;
    let spacing = side_of::<D>(extent.product() / n as f64);
    let mut counts: [usize; D] =
        std::array::from_fn(|k| ((extent[k] / spacing).round() as usize).max(1));
    while counts.iter().product::<usize>() < n {
        // Grow the direction whose cells are currently the longest (the first of equals).
        let longest = (0..D).fold(0, |best, k| {
            if extent[k] / counts[k] as f64 > extent[best] / counts[best] as f64 {
                k
            } else {
                best
            }
        });
        counts[longest] += 1;
    }
    let cell: Vector<D> = Vector::<D>::from_fn(|k, _| extent[k] / counts[k] as f64);
    let full: usize = counts.iter().product();
    let per_layer = full / counts[0];
    let mut points: Vec<Vector<D>> = (0..full)
        .map(|index| {
            // Layers of x₁ from the highest down; within one, the last coordinate fastest.
            let mut rest = index % per_layer;
            let mut at = [0usize; D];
            at[0] = counts[0] - 1 - index / per_layer;
            for k in (1..D).rev() {
                at[k] = rest % counts[k];
                rest /= counts[k];
            }
            Vector::<D>::from_fn(|k, _| min[k] + (at[k] as f64 + 0.5) * cell[k])
        })
        .take(n)
        .collect();
    admit(domain, &mut points)?;
    Ok(points)
}

/// Explicit initial positions must be admissible: in Ω̄ (see [`admit`]). Returns them as
/// admitted. Whether two may share a point depends on the law between them (see
/// [`coincident_pairs`]).
pub fn check_points<const D: usize>(
    domain: &impl BoundaryQuery<D>,
    points: &[Vector<D>],
) -> Result<Vec<Vector<D>>, PlacementError> {
    let mut points = points.to_vec();
    admit(domain, &mut points)?;
    Ok(points)
}

/// Every pair (first, later) of points at the same place, in the order of the later one. Two
/// particles on one point have infinite energy under a singular law (the pair kernels would
/// silently skip the pair, as they skip a particle's interaction with itself); a bounded law
/// lets them start there.
pub fn coincident_pairs<const D: usize>(points: &[Vector<D>]) -> Vec<(usize, usize)> {
    let mut seen = HashMap::with_capacity(points.len());
    let mut pairs = Vec::new();
    for (i, p) in points.iter().enumerate() {
        // Adding 0.0 turns −0.0 into 0.0, so that the bit patterns of equal points agree.
        let key: [u64; D] = std::array::from_fn(|k| (p[k] + 0.0).to_bits());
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
pub fn admit<const D: usize>(
    domain: &impl BoundaryQuery<D>,
    points: &mut [Vector<D>],
) -> Result<(), PlacementError> {
    for (index, p) in points.iter_mut().enumerate() {
        let nearest = domain.nearest(*p);
        if nearest.signed_distance > ON_WALL_TOLERANCE {
            return Err(PlacementError::OutsideDomain {
                index,
                at: p.iter().copied().collect(),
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
    use crate::physics::geometry::{Contour, Domain, Role};
    use crate::physics::vectors::Vec2;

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
