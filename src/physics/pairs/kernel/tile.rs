//! The AVX-512 tiles of the each-pair-once sum: every pair (i, j) of a target tile and a source
//! tile, its force added to the target's sums and subtracted from the source's. One cohesive set
//! of intrinsics; only [`super::pairwise`] calls it, after checking the CPU's features.
//!
//! The energy's sums (Σ V and the nearest) go to the target alone in the direct sum, which needs
//! only their totals over the particles: the energy and the closest pair. That saves the
//! sources' two loads, two operations and two stores per block. The tree's near field keeps
//! them for both particles, whose potentials it adds to far-field ones particle by particle.
//!
//! The accumulators hold the sums scaled by powers of two, Σ dx/r³ by [`FORCE_SCALE`] and
//! Σ 1/r and max 1/r by [`INVERSE_SCALE`]: the Newton steps then need no r²/2 (see
//! [`scaled_inverse_distance`]). Scaling by a power of two commutes with rounding, so once
//! [`super::pairwise`] divides the scales out the sums are the unscaled sums bit for bit.

use crate::physics::pairs::lanes::F64x8;
use crate::physics::pairs::terms::Terms;
use std::arch::x86_64::*;

/// The scale of the force sums in the accumulators: 16³, the cube of [`INVERSE_SCALE`].
pub(super) const FORCE_SCALE: f64 = 4096.0;

/// The scale of Σ 1/r and max 1/r in the accumulators.
pub(super) const INVERSE_SCALE: f64 = 16.0;

/// Targets whose rows share one pass over the sources off the diagonal: each block of sources
/// is loaded, and its sums read and written, once for all of them. Without the energy's sums
/// four targets' positions and chains fit the 32 registers; with them, two.
const ROWS: usize = 4;
const ROWS_WITH_STATS: usize = 2;

/// The largest `rsqrt14` estimate the forces-only kernels keep. At r² = 0 (a lane past the
/// sources' end or a coincident pair, both with dx = 0) the estimate is +∞; 2⁶⁰ keeps the
/// Newton steps finite there, so the force dx/r³ is zero without a compare. On Zen 4 a compare
/// takes a multiply's pipe, the busier one in these kernels, and the min an add's. Only pairs
/// closer than 2⁻⁶⁰ (10⁻¹⁸) have an estimate that large.
const LARGEST_ESTIMATE: f64 = (1u64 << 60) as f64;

/// The scale of [`scaled_inverse_distance`]: 16 after two Newton steps, 2 after one.
pub(super) const fn inverse_scale(precise: bool) -> f64 {
    if precise {
        INVERSE_SCALE
    } else {
        2.0
    }
}

/// 1/√r² times [`inverse_scale`] in the lanes of `lanes`, zero in the others: the `rsqrt14`
/// estimate y₀ (2⁻¹⁴) refined, with `PRECISE`, by the Newton steps z₁ = y₀(3 − r² y₀²) and
/// z₂ = z₁(12 − r² z₁²) to f64 round-off, without it by the first alone, z₁ = 2y₁, to 4e-9 (the
/// tree's near field). These are the steps y ← y(3/2 − (r²/2) y²) on 2y₁ and 16y₂, so z₂ is 16
/// times the twice refined estimate bit for bit, at one multiply less per pair, and the sums
/// divided by the scale at the end are those of the unscaled steps bit for bit.
///
/// With `ZERO_AT_ORIGIN` the lanes where r² = 0 are zero too, as Σ 1/r and max 1/r need (the
/// target itself, whose estimate is infinite); without it they hold a finite value from
/// [`LARGEST_ESTIMATE`], which the forces multiply by dx = 0.
#[target_feature(enable = "avx512f")]
#[inline]
pub(super) fn scaled_inverse_distance<const PRECISE: bool, const ZERO_AT_ORIGIN: bool>(
    r2: __m512d,
    lanes: __mmask8,
) -> __m512d {
    let estimate = _mm512_rsqrt14_pd(r2);
    let (y0, lanes) = if ZERO_AT_ORIGIN {
        let apart = _mm512_mask_cmp_pd_mask::<_CMP_GT_OQ>(lanes, r2, _mm512_setzero_pd());
        (estimate, apart)
    } else {
        let largest = _mm512_set1_pd(LARGEST_ESTIMATE);
        (_mm512_min_pd(estimate, largest), lanes)
    };
    let first = _mm512_fnmadd_pd(r2, _mm512_mul_pd(y0, y0), _mm512_set1_pd(3.0));
    if !PRECISE {
        return _mm512_maskz_mul_pd(lanes, y0, first);
    }
    let z1 = _mm512_mul_pd(y0, first);
    _mm512_maskz_mul_pd(
        lanes,
        z1,
        _mm512_fnmadd_pd(r2, _mm512_mul_pd(z1, z1), _mm512_set1_pd(12.0)),
    )
}

/// The accumulators' length for n particles in D dimensions, in multiples of n: the D force
/// sums, and with STATS Σ 1/r and max 1/r.
pub(super) const fn sums_per_particle(d: usize, stats: bool) -> usize {
    d + if stats { 2 } else { 0 }
}

/// Where the sums of n particles start in `acc`: Σ dx/r³, Σ dy/r³, in space Σ dz/r³, and with
/// STATS Σ 1/r and max 1/r, one after the other (the ones not kept point at the first, unused).
fn accumulators<const D: usize, const STATS: bool>(acc: &mut [f64], n: usize) -> [*mut f64; 5] {
    assert!(acc.len() >= sums_per_particle(D, STATS) * n);
    let base = acc.as_mut_ptr();
    // SAFETY: every offset lies within `acc`, as just checked.
    unsafe {
        let z = if D == 3 { base.add(2 * n) } else { base };
        if STATS {
            [base, base.add(n), z, base.add(D * n), base.add((D + 1) * n)]
        } else {
            [base, base.add(n), z, base, base]
        }
    }
}

/// Targets whose rows share one pass over the sources off the diagonal, in D dimensions: as
/// many as the 32 registers hold with their positions and chains.
const fn rows(d: usize, stats: bool) -> usize {
    match (d, stats) {
        (2, false) => ROWS,
        (2, true) => ROWS_WITH_STATS,
        _ => 2,
    }
}

/// Chains each target's sums are split into, by block: two hide the adds' latency, but in
/// space with the energy's sums two rows of two chains would not fit the registers, and two
/// rows of one chain keep the ports busier than one row of two.
const fn chains(d: usize, stats: bool) -> usize {
    if d == 3 && stats {
        1
    } else {
        2
    }
}

/// Adds the pairs (i, j), i in `targets`, j in `sources` (j > i when `same`: one tile with
/// itself), to both particles' scaled Σ dx/r³ in acc[..n] and Σ dy/r³ in acc[n..2n], and with
/// STATS to the target's Σ 1/r and max 1/r in acc[2n..3n] and acc[3n..4n].
///
/// # Safety
/// The CPU must support AVX-512F; `acc` must hold 2n values, 4n with STATS, and the ranges lie
/// within 0..n.
#[target_feature(enable = "avx512f")]
pub unsafe fn avx512_tile<const STATS: bool>(
    x: &[f64],
    y: &[f64],
    targets: std::ops::Range<usize>,
    sources: std::ops::Range<usize>,
    same: bool,
    acc: &mut [f64],
) {
    // SAFETY: as required of the caller.
    unsafe { tile::<2, STATS, true, false>([x, y, x], targets, sources, same, acc) }
}

/// [`avx512_tile`] in space, for the Coulomb law 1/|x|: the pairs (i, j), i in `targets`, j in
/// `sources` (j > i when `same`), added to both particles' scaled Σ dx/r³, Σ dy/r³ and Σ dz/r³
/// in acc[..n], acc[n..2n], acc[2n..3n], and with STATS to the target's Σ 1/r and max 1/r in
/// acc[3n..4n] and acc[4n..5n].
///
/// # Safety
/// The CPU must support AVX-512F; `x`, `y`, `z` have one length n, `acc` holds 3n values, 5n
/// with STATS, and the ranges lie within 0..n.
#[target_feature(enable = "avx512f")]
pub unsafe fn avx512_space_tile<const STATS: bool>(
    coordinates: [&[f64]; 3],
    targets: std::ops::Range<usize>,
    sources: std::ops::Range<usize>,
    same: bool,
    acc: &mut [f64],
) {
    // SAFETY: as required of the caller.
    unsafe { tile::<3, STATS, true, false>(coordinates, targets, sources, same, acc) }
}

/// [`avx512_tile`] for the tree's near field: one Newton step (4e-9 per pair), so the sums
/// are scaled by [`inverse_scale`]`(false)` = 2 and its cube instead, and with STATS Σ 1/r and
/// max 1/r added to both particles.
///
/// # Safety
/// As [`avx512_tile`].
#[target_feature(enable = "avx512f")]
pub unsafe fn avx512_near_tile<const STATS: bool>(
    x: &[f64],
    y: &[f64],
    targets: std::ops::Range<usize>,
    sources: std::ops::Range<usize>,
    same: bool,
    acc: &mut [f64],
) {
    // SAFETY: as required of the caller.
    unsafe { tile::<2, STATS, false, true>([x, y, x], targets, sources, same, acc) }
}

/// [`avx512_tile`] in the plane (D = 2, the third coordinate never read) or in space, with two
/// Newton steps (PRECISE) or one, with STATS the energy's sums to the target alone or, with
/// SOURCE_STATS, to the source too.
///
/// # Safety
/// As [`avx512_tile`], with the first D coordinate arrays of one length.
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn tile<const D: usize, const STATS: bool, const PRECISE: bool, const SOURCE_STATS: bool>(
    coordinates: [&[f64]; 3],
    targets: std::ops::Range<usize>,
    sources: std::ops::Range<usize>,
    same: bool,
    acc: &mut [f64],
) {
    let n = coordinates[0].len();
    debug_assert_eq!(acc.len(), sums_per_particle(D, STATS) * n);
    let mut i = targets.start;
    // SAFETY (all calls): as required of the caller.
    if same {
        // Each target's row starts past itself, so rows cannot share their blocks.
        for i in targets {
            unsafe {
                avx512_rows::<1, D, STATS, PRECISE, SOURCE_STATS>(
                    coordinates,
                    i,
                    i + 1..sources.end,
                    acc,
                )
            };
        }
        return;
    }
    if rows(D, STATS) == 4 {
        while i + 4 <= targets.end {
            unsafe {
                avx512_rows::<4, D, STATS, PRECISE, SOURCE_STATS>(
                    coordinates,
                    i,
                    sources.clone(),
                    acc,
                )
            };
            i += 4;
        }
    } else if rows(D, STATS) == 2 {
        while i + 2 <= targets.end {
            unsafe {
                avx512_rows::<2, D, STATS, PRECISE, SOURCE_STATS>(
                    coordinates,
                    i,
                    sources.clone(),
                    acc,
                )
            };
            i += 2;
        }
    }
    for i in i..targets.end {
        unsafe {
            avx512_rows::<1, D, STATS, PRECISE, SOURCE_STATS>(coordinates, i, sources.clone(), acc)
        };
    }
}

/// The pairs of the R targets from `first` on with every source in `sources`, in the order a
/// target at a time would add them: each source's sums take the targets' terms in increasing
/// target order, and each target's terms go to [`chains`] by block (with two, even blocks of
/// the main loop and the tail to the first, odd blocks to the second).
///
/// # Safety
/// As [`avx512_tile`]; `first + R <= n` and no target lies in `sources`.
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn avx512_rows<
    const R: usize,
    const D: usize,
    const STATS: bool,
    const PRECISE: bool,
    const SOURCE_STATS: bool,
>(
    [x, y, z]: [&[f64]; 3],
    first: usize,
    sources: std::ops::Range<usize>,
    acc: &mut [f64],
) {
    let n = x.len();
    let zero = _mm512_setzero_pd();
    let [ax_ptr, ay_ptr, az_ptr, phi_ptr, near_ptr] = accumulators::<D, STATS>(acc, n);
    let vxi: [__m512d; R] = std::array::from_fn(|r| _mm512_set1_pd(x[first + r]));
    let vyi: [__m512d; R] = std::array::from_fn(|r| _mm512_set1_pd(y[first + r]));
    let vzi: [__m512d; R] = std::array::from_fn(|r| {
        if D == 3 {
            _mm512_set1_pd(z[first + r])
        } else {
            zero
        }
    });
    // Per target and chain: Σ dx/r³, Σ dy/r³, Σ dz/r³, Σ 1/r, max 1/r.
    let mut sums = [[[zero; 5]; 2]; R];
    // One block of up to 8 sources at j; lanes outside the mask load nothing and add zero.
    let mut block = |j: usize, mask: __mmask8, chain: usize| {
        // SAFETY: the mask keeps every access within [j, j + 8) ∩ [0, n).
        unsafe {
            let xj = _mm512_maskz_loadu_pd(mask, x.as_ptr().add(j));
            let yj = _mm512_maskz_loadu_pd(mask, y.as_ptr().add(j));
            let mut jx = _mm512_maskz_loadu_pd(mask, ax_ptr.add(j));
            let mut jy = _mm512_maskz_loadu_pd(mask, ay_ptr.add(j));
            let (zj, mut jz) = if D == 3 {
                (
                    _mm512_maskz_loadu_pd(mask, z.as_ptr().add(j)),
                    _mm512_maskz_loadu_pd(mask, az_ptr.add(j)),
                )
            } else {
                (zero, zero)
            };
            let (mut jphi, mut jnear) = if STATS && SOURCE_STATS {
                (
                    _mm512_maskz_loadu_pd(mask, phi_ptr.add(j)),
                    _mm512_maskz_loadu_pd(mask, near_ptr.add(j)),
                )
            } else {
                (zero, zero)
            };
            for r in 0..R {
                let dx = _mm512_sub_pd(vxi[r], xj);
                let dy = _mm512_sub_pd(vyi[r], yj);
                let (dz, r2) = if D == 3 {
                    let dz = _mm512_sub_pd(vzi[r], zj);
                    let r2 =
                        _mm512_fmadd_pd(dx, dx, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dz, dz)));
                    (dz, r2)
                } else {
                    (zero, _mm512_fmadd_pd(dx, dx, _mm512_mul_pd(dy, dy)))
                };
                let inv = scaled_inverse_distance::<PRECISE, STATS>(r2, mask);
                let inv3 = _mm512_mul_pd(_mm512_mul_pd(inv, inv), inv);
                let fx = _mm512_mul_pd(dx, inv3);
                let fy = _mm512_mul_pd(dy, inv3);
                let s = &mut sums[r][chain];
                s[0] = _mm512_add_pd(s[0], fx);
                s[1] = _mm512_add_pd(s[1], fy);
                jx = _mm512_sub_pd(jx, fx);
                jy = _mm512_sub_pd(jy, fy);
                if D == 3 {
                    let fz = _mm512_mul_pd(dz, inv3);
                    s[2] = _mm512_add_pd(s[2], fz);
                    jz = _mm512_sub_pd(jz, fz);
                }
                if STATS {
                    s[3] = _mm512_add_pd(s[3], inv);
                    s[4] = _mm512_max_pd(s[4], inv);
                }
                if STATS && SOURCE_STATS {
                    jphi = _mm512_add_pd(jphi, inv);
                    jnear = _mm512_max_pd(jnear, inv);
                }
            }
            _mm512_mask_storeu_pd(ax_ptr.add(j), mask, jx);
            _mm512_mask_storeu_pd(ay_ptr.add(j), mask, jy);
            if D == 3 {
                _mm512_mask_storeu_pd(az_ptr.add(j), mask, jz);
            }
            if STATS && SOURCE_STATS {
                _mm512_mask_storeu_pd(phi_ptr.add(j), mask, jphi);
                _mm512_mask_storeu_pd(near_ptr.add(j), mask, jnear);
            }
        }
    };
    let (mut j, j1) = (sources.start, sources.end);
    // Two blocks per iteration give the out-of-order core two independent chains.
    while j + 16 <= j1 {
        block(j, 0xFF, 0);
        block(j + 8, 0xFF, chains(D, STATS) - 1);
        j += 16;
    }
    while j < j1 {
        let count = (j1 - j).min(8);
        block(j, ((1u16 << count) - 1) as __mmask8, 0);
        j += 8;
    }
    for (r, chains) in sums.iter().enumerate() {
        let i = first + r;
        // SAFETY: i < n; every access to the accumulators goes through these pointers.
        unsafe {
            let total = |q: usize| _mm512_reduce_add_pd(_mm512_add_pd(chains[0][q], chains[1][q]));
            *ax_ptr.add(i) += total(0);
            *ay_ptr.add(i) += total(1);
            if D == 3 {
                *az_ptr.add(i) += total(2);
            }
            if STATS {
                *phi_ptr.add(i) += total(3);
                let near = near_ptr.add(i);
                *near = (*near).max(_mm512_reduce_max_pd(_mm512_max_pd(
                    chains[0][4],
                    chains[1][4],
                )));
            }
        }
    }
}

/// [`avx512_tile`] for any law, with every pair's terms multiplied by `strength`: the pairs
/// (i, j) with i in `targets`, j in `sources` (j > i when `same`), the forces added to both
/// particles' accumulators and with STATS Σ V and max 1/r to the target's, scaled as
/// [`FORCE_SCALE`] and [`INVERSE_SCALE`] say.
///
/// # Safety
/// The CPU must support AVX-512F; `acc` must hold 2n values, 4n with STATS, and the ranges lie
/// within 0..n.
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
pub unsafe fn avx512_law_tile<T: Terms, const STATS: bool>(
    terms: &T,
    strength: f64,
    x: &[f64],
    y: &[f64],
    targets: std::ops::Range<usize>,
    sources: std::ops::Range<usize>,
    same: bool,
    acc: &mut [f64],
) {
    let n = x.len();
    debug_assert_eq!(acc.len(), if STATS { 4 * n } else { 2 * n });
    let zero = _mm512_setzero_pd();
    let infinity = _mm512_set1_pd(f64::INFINITY);
    // The scales are powers of two, so the scaled terms round exactly as the plain ones.
    let scale = _mm512_set1_pd(strength * FORCE_SCALE);
    let potential_scale = _mm512_set1_pd(strength * INVERSE_SCALE);
    let [ax_ptr, ay_ptr, _, phi_ptr, near_ptr] = accumulators::<2, STATS>(acc, n);
    let j1 = sources.end;
    for i in targets {
        let (vxi, vyi) = (_mm512_set1_pd(x[i]), _mm512_set1_pd(y[i]));
        // The pairs (i, j..j + 8) within the mask: subtracted from the sources' sums here,
        // returned for the target's (a macro, so that the law is inlined; see
        // [`avx512_law_sums`]).
        macro_rules! block {
            ($j:expr, $mask:expr) => {{
                let (j, mask): (usize, __mmask8) = ($j, $mask);
                // SAFETY: the mask keeps every access within [j, j + 8) ∩ [0, n).
                unsafe {
                    let xj = _mm512_mask_loadu_pd(vxi, mask, x.as_ptr().add(j));
                    let yj = _mm512_mask_loadu_pd(vyi, mask, y.as_ptr().add(j));
                    let dx = _mm512_sub_pd(vxi, xj);
                    let dy = _mm512_sub_pd(vyi, yj);
                    let r2 = _mm512_fmadd_pd(dx, dx, _mm512_mul_pd(dy, dy));
                    let valid = if T::SMOOTH_AT_ORIGIN {
                        mask
                    } else {
                        mask & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(r2, zero)
                    };
                    let (g, v) = terms.terms::<F64x8, STATS>(F64x8(r2));
                    let g = _mm512_maskz_mov_pd(valid, _mm512_mul_pd(g.0, scale));
                    let fx = _mm512_mul_pd(dx, g);
                    let fy = _mm512_mul_pd(dy, g);
                    let jx = _mm512_mask_loadu_pd(zero, mask, ax_ptr.add(j));
                    _mm512_mask_storeu_pd(ax_ptr.add(j), mask, _mm512_sub_pd(jx, fx));
                    let jy = _mm512_mask_loadu_pd(zero, mask, ay_ptr.add(j));
                    _mm512_mask_storeu_pd(ay_ptr.add(j), mask, _mm512_sub_pd(jy, fy));
                    if STATS {
                        // The pair's V and r² go to the target's sums alone; r² where the
                        // source is apart from the target (+∞ elsewhere), so the nearest
                        // costs no square root per pair.
                        let v = _mm512_maskz_mov_pd(valid, _mm512_mul_pd(v.0, potential_scale));
                        let apart = mask & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(r2, zero);
                        (fx, fy, v, _mm512_mask_mov_pd(infinity, apart, r2))
                    } else {
                        (fx, fy, zero, infinity)
                    }
                }
            }};
        }
        // Two chains of named accumulators, kept in registers: Σ g dx, Σ g dy, Σ V, min r².
        let (mut fx0, mut fy0, mut phi0, mut near0) = (zero, zero, zero, infinity);
        let (mut fx1, mut fy1, mut phi1, mut near1) = (zero, zero, zero, infinity);
        let mut j = if same { i + 1 } else { sources.start };
        while j + 16 <= j1 {
            let (a, b, c, d) = block!(j, 0xFF);
            let (e, f, g, h) = block!(j + 8, 0xFF);
            fx0 = _mm512_add_pd(fx0, a);
            fy0 = _mm512_add_pd(fy0, b);
            fx1 = _mm512_add_pd(fx1, e);
            fy1 = _mm512_add_pd(fy1, f);
            if STATS {
                phi0 = _mm512_add_pd(phi0, c);
                near0 = _mm512_min_pd(near0, d);
                phi1 = _mm512_add_pd(phi1, g);
                near1 = _mm512_min_pd(near1, h);
            }
            j += 16;
        }
        while j < j1 {
            let count = (j1 - j).min(8);
            let (a, b, c, d) = block!(j, ((1u16 << count) - 1) as __mmask8);
            fx0 = _mm512_add_pd(fx0, a);
            fy0 = _mm512_add_pd(fy0, b);
            if STATS {
                phi0 = _mm512_add_pd(phi0, c);
                near0 = _mm512_min_pd(near0, d);
            }
            j += 8;
        }
        // SAFETY: i < n; every access to the accumulators goes through these pointers.
        unsafe {
            let total = |p: __m512d, q: __m512d| _mm512_reduce_add_pd(_mm512_add_pd(p, q));
            *ax_ptr.add(i) += total(fx0, fx1);
            *ay_ptr.add(i) += total(fy0, fy1);
            if STATS {
                *phi_ptr.add(i) += total(phi0, phi1);
                // 16/√r² rounds as 16 × (1/√r²), the scale being a power of two; +∞ gives 0.
                let nearest_r2 = _mm512_reduce_min_pd(_mm512_min_pd(near0, near1));
                let near = near_ptr.add(i);
                *near = (*near).max(INVERSE_SCALE / nearest_r2.sqrt());
            }
        }
    }
}
