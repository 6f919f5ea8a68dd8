//! The portable kernel: every pair with the IEEE square root and divide, which the compiler
//! vectorises for any target. It is the reference the fast kernels are checked against and their
//! fallback on CPUs without them.

use crate::physics::pairs::sums::TargetSums;

/// Independent accumulators per target so the loop vectorises without reassociating sums.
pub const LANES: usize = 8;

/// The sums for target (xi, yi) with the IEEE square root and divide per pair; `LANES`
/// independent accumulators let the compiler vectorise the loop without reassociating sums.
pub fn exact(xi: f64, yi: f64, x: &[f64], y: &[f64]) -> TargetSums {
    let mut ax = [0.0; LANES];
    let mut ay = [0.0; LANES];
    let mut phi = [0.0; LANES];
    let mut nearest = [0.0f64; LANES];
    let body = |xj: f64, yj: f64, ax: &mut f64, ay: &mut f64, phi: &mut f64, nearest: &mut f64| {
        let dx = xi - xj;
        let dy = yi - yj;
        let r2 = dx * dx + dy * dy;
        // r2 = 0 only for the target itself: distinct particles never coincide in a state of
        // finite energy.
        let inv_r = if r2 > 0.0 { 1.0 / r2.sqrt() } else { 0.0 };
        let inv_r3 = inv_r * inv_r * inv_r;
        *ax += dx * inv_r3;
        *ay += dy * inv_r3;
        *phi += inv_r;
        *nearest = nearest.max(inv_r);
    };
    let mut xs = x.chunks_exact(LANES);
    let mut ys = y.chunks_exact(LANES);
    for (xc, yc) in (&mut xs).zip(&mut ys) {
        for l in 0..LANES {
            body(
                xc[l],
                yc[l],
                &mut ax[l],
                &mut ay[l],
                &mut phi[l],
                &mut nearest[l],
            );
        }
    }
    for (&xj, &yj) in xs.remainder().iter().zip(ys.remainder()) {
        body(xj, yj, &mut ax[0], &mut ay[0], &mut phi[0], &mut nearest[0]);
    }
    TargetSums {
        fx: ax.iter().sum(),
        fy: ay.iter().sum(),
        potential: phi.iter().sum(),
        nearest_inverse: nearest.iter().fold(0.0, |a, &b| a.max(b)),
    }
}
