//! The x86-64 kernels: a reciprocal square root estimate refined by Newton steps in f64 instead
//! of the square root and divide, with AVX2 (four pairs at a time) and AVX-512 (eight), and the
//! AVX-512 tile of the each-pair-once sum. One cohesive set of intrinsics; only
//! [`super::dispatch`] calls it, after checking the CPU's features.

use super::exact::exact;
use super::tile::{inverse_scale, scaled_inverse_distance};
use crate::physics::pairs::lanes::F64x8;
use crate::physics::pairs::sums::TargetSums;
use crate::physics::pairs::terms::Terms;
use std::arch::x86_64::*;

/// # Safety
/// The CPU must support AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub unsafe fn avx2_sums(xi: f64, yi: f64, x: &[f64], y: &[f64]) -> TargetSums {
    let n = x.len();
    let (vxi, vyi) = (_mm256_set1_pd(xi), _mm256_set1_pd(yi));
    let (half, three_halves, zero) = (
        _mm256_set1_pd(0.5),
        _mm256_set1_pd(1.5),
        _mm256_setzero_pd(),
    );
    let mut acc = [[zero; 4]; 2];
    let step = |acc: &mut [__m256d; 4], xj: __m256d, yj: __m256d| {
        let dx = _mm256_sub_pd(vxi, xj);
        let dy = _mm256_sub_pd(vyi, yj);
        let r2 = _mm256_fmadd_pd(dx, dx, _mm256_mul_pd(dy, dy));
        let h = _mm256_mul_pd(half, r2);
        let mut inv = _mm256_cvtps_pd(_mm_rsqrt_ps(_mm256_cvtpd_ps(r2)));
        inv = _mm256_mul_pd(
            inv,
            _mm256_fnmadd_pd(h, _mm256_mul_pd(inv, inv), three_halves),
        );
        inv = _mm256_mul_pd(
            inv,
            _mm256_fnmadd_pd(h, _mm256_mul_pd(inv, inv), three_halves),
        );
        // r2 = 0 (the target itself) gives an infinite estimate: zero it.
        let inv = _mm256_and_pd(inv, _mm256_cmp_pd::<_CMP_GT_OQ>(r2, zero));
        let inv3 = _mm256_mul_pd(_mm256_mul_pd(inv, inv), inv);
        acc[0] = _mm256_fmadd_pd(dx, inv3, acc[0]);
        acc[1] = _mm256_fmadd_pd(dy, inv3, acc[1]);
        acc[2] = _mm256_add_pd(acc[2], inv);
        acc[3] = _mm256_max_pd(acc[3], inv);
    };
    let blocks = n / 8;
    for c in 0..blocks {
        let base = 8 * c;
        // SAFETY: base + 8 <= n, and x, y have length n.
        let (x0, y0, x1, y1) = unsafe {
            (
                _mm256_loadu_pd(x.as_ptr().add(base)),
                _mm256_loadu_pd(y.as_ptr().add(base)),
                _mm256_loadu_pd(x.as_ptr().add(base + 4)),
                _mm256_loadu_pd(y.as_ptr().add(base + 4)),
            )
        };
        step(&mut acc[0], x0, y0);
        step(&mut acc[1], x1, y1);
    }
    let lanes = |v: __m256d| {
        let mut lanes = [0.0; 4];
        // SAFETY: `lanes` has room for four f64.
        unsafe { _mm256_storeu_pd(lanes.as_mut_ptr(), v) };
        lanes
    };
    let sum = |i: usize| {
        lanes(_mm256_add_pd(acc[0][i], acc[1][i]))
            .iter()
            .sum::<f64>()
    };
    let nearest = lanes(_mm256_max_pd(acc[0][3], acc[1][3]))
        .iter()
        .fold(0.0f64, |a, &b| a.max(b));
    let done = 8 * blocks;
    let tail = exact(xi, yi, &x[done..], &y[done..]);
    TargetSums {
        fx: sum(0) + tail.fx,
        fy: sum(1) + tail.fy,
        potential: sum(2) + tail.potential,
        nearest_inverse: nearest.max(tail.nearest_inverse),
    }
}

/// The paper's sums of target (xi, yi) in the plane: Σ dx/r³, Σ dy/r³ and with STATS Σ 1/r
/// and max 1/r, to f64 round-off with PRECISE and to 4e-9 without (the tree's near field).
///
/// # Safety
/// The CPU must support AVX-512F.
#[target_feature(enable = "avx512f")]
pub unsafe fn avx512_sums<const STATS: bool, const PRECISE: bool>(
    xi: f64,
    yi: f64,
    x: &[f64],
    y: &[f64],
) -> TargetSums {
    assert_eq!(x.len(), y.len());
    // SAFETY: as required of the caller; the third components are not read in the plane.
    TargetSums::in_plane(unsafe {
        avx512_sums_in::<2, STATS, PRECISE, false>([xi, yi, 0.0], [x, y, x], &[])
    })
}

/// The paper's law in space, 1/|x| (the Coulomb law): Σ w (x_i − x_j)/r³ by component and with
/// STATS Σ w/r and max 1/r of `target` over the sources, to f64 round-off, w the `weights`
/// with WEIGHTED (the interpolation treecode's proxies) and 1 without. The law kernel reaches
/// 1/r³ through a reciprocal and a reciprocal square root, each refined twice; this takes the
/// one square root estimate and the tile's 16-fold Newton steps.
///
/// # Safety
/// The CPU must support AVX-512F.
#[target_feature(enable = "avx512f")]
pub unsafe fn avx512_space_sums<const STATS: bool, const WEIGHTED: bool>(
    target: [f64; 3],
    sources: [&[f64]; 3],
    weights: &[f64],
) -> ([f64; 3], f64, f64) {
    let n = sources[0].len();
    assert!(sources.iter().all(|s| s.len() == n) && (!WEIGHTED || weights.len() == n));
    // SAFETY: as required of the caller; the lengths were just checked.
    unsafe { avx512_sums_in::<3, STATS, true, WEIGHTED>(target, sources, weights) }
}

/// [`avx512_sums`] in the plane (D = 2, the third coordinate never read) or in space (D = 3),
/// each source counted `weights[j]` times with WEIGHTED: sixteen sources per iteration in two
/// independent chains, the last partial blocks masked.
///
/// # Safety
/// The CPU must support AVX-512F; the first D source arrays (and with WEIGHTED `weights`) have
/// one length.
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn avx512_sums_in<
    const D: usize,
    const STATS: bool,
    const PRECISE: bool,
    const WEIGHTED: bool,
>(
    target: [f64; 3],
    sources: [&[f64]; 3],
    weights: &[f64],
) -> ([f64; 3], f64, f64) {
    let [x, y, z] = sources;
    let n = x.len();
    let vi = target.map(|c| _mm512_set1_pd(c));
    let zero = _mm512_setzero_pd();
    // Two sets of accumulators hide the latency of the dependent adds: Σ dx/r³, Σ dy/r³,
    // Σ dz/r³, Σ 1/r, max 1/r.
    let mut acc = [[zero; 5]; 2];
    let step = |acc: &mut [__m512d; 5], (xj, yj, zj, w): (__m512d, __m512d, __m512d, __m512d)| {
        let dx = _mm512_sub_pd(vi[0], xj);
        let dy = _mm512_sub_pd(vi[1], yj);
        let (dz, r2) = if D == 3 {
            let dz = _mm512_sub_pd(vi[2], zj);
            let r2 = _mm512_fmadd_pd(dx, dx, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dz, dz)));
            (dz, r2)
        } else {
            (zero, _mm512_fmadd_pd(dx, dx, _mm512_mul_pd(dy, dy)))
        };
        let inv = scaled_inverse_distance::<PRECISE, STATS>(r2, 0xFF);
        let mut inv3 = _mm512_mul_pd(_mm512_mul_pd(inv, inv), inv);
        if WEIGHTED {
            inv3 = _mm512_mul_pd(inv3, w);
        }
        acc[0] = _mm512_fmadd_pd(dx, inv3, acc[0]);
        acc[1] = _mm512_fmadd_pd(dy, inv3, acc[1]);
        if D == 3 {
            acc[2] = _mm512_fmadd_pd(dz, inv3, acc[2]);
        }
        if STATS {
            acc[3] = if WEIGHTED {
                _mm512_fmadd_pd(inv, w, acc[3])
            } else {
                _mm512_add_pd(acc[3], inv)
            };
            acc[4] = _mm512_max_pd(acc[4], inv);
        }
    };
    // The sources' block at j as far as the mask reaches; the missing lanes load nothing and
    // are set to the target's own position, which contributes zero.
    let load = |j: usize, mask: __mmask8| {
        // SAFETY: the mask keeps every load within [j, j + 8) ∩ [0, n), and the first D
        // arrays (and with WEIGHTED the weights) have length n.
        unsafe {
            (
                _mm512_mask_loadu_pd(vi[0], mask, x.as_ptr().add(j)),
                _mm512_mask_loadu_pd(vi[1], mask, y.as_ptr().add(j)),
                if D == 3 {
                    _mm512_mask_loadu_pd(vi[2], mask, z.as_ptr().add(j))
                } else {
                    zero
                },
                if WEIGHTED {
                    _mm512_maskz_loadu_pd(mask, weights.as_ptr().add(j))
                } else {
                    zero
                },
            )
        }
    };
    let pairs = n / 16;
    for c in 0..pairs {
        let base = 16 * c;
        let (first, second) = (load(base, 0xFF), load(base + 8, 0xFF));
        step(&mut acc[0], first);
        step(&mut acc[1], second);
    }
    let done = 16 * pairs;
    let rest = n - done;
    for (k, block) in [0usize, 8].into_iter().enumerate() {
        if rest <= block {
            break;
        }
        let count = (rest - block).min(8);
        step(
            &mut acc[k],
            load(done + block, ((1u16 << count) - 1) as __mmask8),
        );
    }
    // The sums of the scaled inverses, divided by their powers of two: exact.
    let scale = inverse_scale(PRECISE);
    let total = |i: usize| _mm512_reduce_add_pd(_mm512_add_pd(acc[0][i], acc[1][i]));
    let nearest = _mm512_reduce_max_pd(_mm512_max_pd(acc[0][4], acc[1][4]));
    let force_scale = scale * scale * scale;
    let force = std::array::from_fn(|k| if k < D { total(k) / force_scale } else { 0.0 });
    (force, total(3) / scale, nearest / scale)
}

/// The sums of one target over its sources for any law (`T`), eight sources at a time:
/// Σ w g(r) dx, Σ w g(r) dy and with STATS Σ w V(r) and max 1/r, w = 1 unless WEIGHTED. Sources
/// at r = 0 are skipped unless the law is smooth there.
///
/// # Safety
/// The CPU must support AVX-512F; with WEIGHTED, `weights` has the sources' length.
#[target_feature(enable = "avx512f")]
pub unsafe fn avx512_law_sums<T: Terms, const STATS: bool, const WEIGHTED: bool>(
    terms: &T,
    xi: f64,
    yi: f64,
    x: &[f64],
    y: &[f64],
    weights: &[f64],
) -> TargetSums {
    // SAFETY: as required of the caller; the third components are not read in the plane.
    TargetSums::in_plane(unsafe {
        avx512_law_sums_in::<T, 2, STATS, WEIGHTED>(terms, [xi, yi, 0.0], [x, y, x], weights)
    })
}

/// [`avx512_law_sums`] in the plane (D = 2) or in space (D = 3): the target's coordinates and
/// the sources' coordinate arrays, of which the first D are read. Returns Σ w g(r)(x_i − x_j) by
/// component, Σ w V(r) and max 1/r. In the plane it is the planar kernel operation for operation.
///
/// # Safety
/// The CPU must support AVX-512F; the first D source arrays (and with WEIGHTED `weights`) have
/// one length.
#[target_feature(enable = "avx512f")]
pub unsafe fn avx512_law_sums_in<
    T: Terms,
    const D: usize,
    const STATS: bool,
    const WEIGHTED: bool,
>(
    terms: &T,
    target: [f64; 3],
    sources: [&[f64]; 3],
    weights: &[f64],
) -> ([f64; 3], f64, f64) {
    let [x, y, z] = sources;
    let n = x.len();
    let (vxi, vyi, vzi) = (
        _mm512_set1_pd(target[0]),
        _mm512_set1_pd(target[1]),
        _mm512_set1_pd(target[2]),
    );
    let zero = _mm512_setzero_pd();
    let infinity = _mm512_set1_pd(f64::INFINITY);
    // The terms of the sources at j (as far as the mask reaches): dx, dy, dz, w g, w V, and r²
    // where the source is apart from the target (+∞ elsewhere). A macro, so that the law's
    // arithmetic is inlined whatever its size.
    macro_rules! block {
        ($j:expr, $mask:expr) => {{
            let (j, mask): (usize, __mmask8) = ($j, $mask);
            // SAFETY: the mask keeps every load within [j, j + 8) ∩ [0, n).
            let (xj, yj) = unsafe {
                (
                    _mm512_mask_loadu_pd(vxi, mask, x.as_ptr().add(j)),
                    _mm512_mask_loadu_pd(vyi, mask, y.as_ptr().add(j)),
                )
            };
            let dx = _mm512_sub_pd(vxi, xj);
            let dy = _mm512_sub_pd(vyi, yj);
            let (dz, r2) = if D == 3 {
                // SAFETY: as above.
                let zj = unsafe { _mm512_mask_loadu_pd(vzi, mask, z.as_ptr().add(j)) };
                let dz = _mm512_sub_pd(vzi, zj);
                let r2 = _mm512_fmadd_pd(dx, dx, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dz, dz)));
                (dz, r2)
            } else {
                (zero, _mm512_fmadd_pd(dx, dx, _mm512_mul_pd(dy, dy)))
            };
            let apart = mask & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(r2, zero);
            let valid = if T::SMOOTH_AT_ORIGIN { mask } else { apart };
            let (g, v) = terms.terms::<F64x8, STATS>(F64x8(r2));
            let (mut g, mut v) = (
                _mm512_maskz_mov_pd(valid, g.0),
                _mm512_maskz_mov_pd(valid, v.0),
            );
            if WEIGHTED {
                // SAFETY: as above; `weights` has the sources' length.
                let w = unsafe { _mm512_mask_loadu_pd(zero, mask, weights.as_ptr().add(j)) };
                g = _mm512_mul_pd(g, w);
                v = _mm512_mul_pd(v, w);
            }
            (dx, dy, dz, g, v, _mm512_mask_mov_pd(infinity, apart, r2))
        }};
    }
    // Two chains of named accumulators (kept in registers): Σ w g dx, Σ w g dy, Σ w g dz, Σ w V
    // and min r² (the nearest neighbour, at no square root). Two blocks per iteration give the
    // scheduler two independent evaluations to interleave, which hides the long latency of the
    // laws' exp and log.
    let (mut fx0, mut fy0, mut fz0, mut phi0, mut near0) = (zero, zero, zero, zero, infinity);
    let (mut fx1, mut fy1, mut fz1, mut phi1, mut near1) = (zero, zero, zero, zero, infinity);
    let mut j = 0;
    while j + 16 <= n {
        let (dx0, dy0, dz0, g0, v0, r0) = block!(j, 0xFF);
        let (dx1, dy1, dz1, g1, v1, r1) = block!(j + 8, 0xFF);
        fx0 = _mm512_fmadd_pd(dx0, g0, fx0);
        fy0 = _mm512_fmadd_pd(dy0, g0, fy0);
        fx1 = _mm512_fmadd_pd(dx1, g1, fx1);
        fy1 = _mm512_fmadd_pd(dy1, g1, fy1);
        if D == 3 {
            fz0 = _mm512_fmadd_pd(dz0, g0, fz0);
            fz1 = _mm512_fmadd_pd(dz1, g1, fz1);
        }
        if STATS {
            phi0 = _mm512_add_pd(phi0, v0);
            near0 = _mm512_min_pd(near0, r0);
            phi1 = _mm512_add_pd(phi1, v1);
            near1 = _mm512_min_pd(near1, r1);
        }
        j += 16;
    }
    while j < n {
        let count = (n - j).min(8);
        let (dx0, dy0, dz0, g0, v0, r0) = block!(j, ((1u16 << count) - 1) as __mmask8);
        fx0 = _mm512_fmadd_pd(dx0, g0, fx0);
        fy0 = _mm512_fmadd_pd(dy0, g0, fy0);
        if D == 3 {
            fz0 = _mm512_fmadd_pd(dz0, g0, fz0);
        }
        if STATS {
            phi0 = _mm512_add_pd(phi0, v0);
            near0 = _mm512_min_pd(near0, r0);
        }
        j += 8;
    }
    let total = |p: __m512d, q: __m512d| _mm512_reduce_add_pd(_mm512_add_pd(p, q));
    let nearest_r2 = _mm512_reduce_min_pd(_mm512_min_pd(near0, near1));
    (
        [total(fx0, fx1), total(fy0, fy1), total(fz0, fz1)],
        if STATS { total(phi0, phi1) } else { 0.0 },
        if STATS && nearest_r2.is_finite() {
            1.0 / nearest_r2.sqrt()
        } else {
            0.0
        },
    )
}
