//! The portable kernel of every interaction law: the law's terms on one f64 at a time, with the
//! standard library's exp and log, in [`LANES`] independent accumulators. It is the reference
//! the AVX-512 law kernels are checked against and their fallback on other CPUs.

use super::exact::LANES;
use crate::physics::pairs::lanes::Lanes;
use crate::physics::pairs::sums::TargetSums;
use crate::physics::pairs::terms::Terms;

/// Σ_j w_j g(r) (x_i − x_j), Σ_j w_j V(r) and max_j 1/r over the sources (w_j = 1 without
/// `weights`). Sources at r = 0 are skipped unless the law is smooth there, in which case they
/// contribute V(0) to the potential (the caller removes the target's own term).
pub fn law_sums<T: Terms, const STATS: bool>(
    terms: &T,
    xi: f64,
    yi: f64,
    x: &[f64],
    y: &[f64],
    weights: Option<&[f64]>,
) -> TargetSums {
    TargetSums::in_plane(law_sums_in::<T, 2, STATS>(
        terms,
        [xi, yi, 0.0],
        [x, y, x],
        weights,
    ))
}

/// [`law_sums`] in the plane (D = 2) or in space (D = 3): the target's coordinates and the
/// sources' coordinate arrays, of which the first D are read. Returns the force sum by
/// component, the potential and max 1/r. In the plane it is the planar loop operation for
/// operation.
pub fn law_sums_in<T: Terms, const D: usize, const STATS: bool>(
    terms: &T,
    target: [f64; 3],
    sources: [&[f64]; 3],
    weights: Option<&[f64]>,
) -> ([f64; 3], f64, f64) {
    let [x, y, z] = sources;
    let mut force = [[0.0; LANES]; 3];
    let mut phi = [0.0; LANES];
    let mut nearest = [0.0f64; LANES];
    let mut body = |j: usize, lane: usize| {
        let dx = target[0] - x[j];
        let dy = target[1] - y[j];
        let (dz, r2) = if D == 3 {
            let dz = target[2] - z[j];
            (dz, dx * dx + dy * dy + dz * dz)
        } else {
            (0.0, dx * dx + dy * dy)
        };
        if !(T::SMOOTH_AT_ORIGIN || r2 > 0.0) {
            return;
        }
        let (g, v) = terms.terms::<f64, STATS>(r2);
        let w = weights.map_or(1.0, |w| w[j]);
        force[0][lane] += w * g * dx;
        force[1][lane] += w * g * dy;
        if D == 3 {
            force[2][lane] += w * g * dz;
        }
        if STATS {
            phi[lane] += w * v;
            if r2 > 0.0 {
                nearest[lane] = nearest[lane].max(r2.rsqrt());
            }
        }
    };
    let full = x.len() / LANES * LANES;
    for base in (0..full).step_by(LANES) {
        for lane in 0..LANES {
            body(base + lane, lane);
        }
    }
    for j in full..x.len() {
        body(j, 0);
    }
    (
        force.map(|lanes| lanes.iter().sum()),
        phi.iter().sum(),
        nearest.iter().fold(0.0, |a, &b| a.max(b)),
    )
}
