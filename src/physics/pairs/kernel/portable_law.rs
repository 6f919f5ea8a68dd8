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
    let mut ax = [0.0; LANES];
    let mut ay = [0.0; LANES];
    let mut phi = [0.0; LANES];
    let mut nearest = [0.0f64; LANES];
    let body = |j: usize, ax: &mut f64, ay: &mut f64, phi: &mut f64, nearest: &mut f64| {
        let dx = xi - x[j];
        let dy = yi - y[j];
        let r2 = dx * dx + dy * dy;
        if !(T::SMOOTH_AT_ORIGIN || r2 > 0.0) {
            return;
        }
        let (g, v) = terms.terms::<f64, STATS>(r2);
        let w = weights.map_or(1.0, |w| w[j]);
        *ax += w * g * dx;
        *ay += w * g * dy;
        if STATS {
            *phi += w * v;
            if r2 > 0.0 {
                *nearest = nearest.max(r2.rsqrt());
            }
        }
    };
    let full = x.len() / LANES * LANES;
    for base in (0..full).step_by(LANES) {
        for l in 0..LANES {
            body(
                base + l,
                &mut ax[l],
                &mut ay[l],
                &mut phi[l],
                &mut nearest[l],
            );
        }
    }
    for j in full..x.len() {
        body(j, &mut ax[0], &mut ay[0], &mut phi[0], &mut nearest[0]);
    }
    TargetSums {
        fx: ax.iter().sum(),
        fy: ay.iter().sum(),
        potential: phi.iter().sum(),
        nearest_inverse: nearest.iter().fold(0.0, |a, &b| a.max(b)),
    }
}
