//! Arithmetic on one value or on a vector of them, so that each interaction law is written once
//! ([`super::terms`]) and runs in the portable kernel (`f64`, with the standard library's exp
//! and log) and in the AVX-512 kernels ([`F64x8`], eight pairs at a time, with exp and log
//! evaluated in the vector registers).
//!
//! AVX-512 has no exp or log instruction; the vector versions reduce the argument exactly with
//! the instructions that split a double into exponent and mantissa (`getexp`, `getmant`) or
//! scale it by a power of two (`scalef`), and evaluate a short series on the reduced range:
//!
//! - exp x = 2^(k/16) e^r with k = round(16x/ln 2), r = x − k ln 2/16 (ln 2 in two parts, so r
//!   is exact to round-off), |r| ≤ ln 2/32, 2^(k/16) = 2^⌊k/16⌋ 2^(j/16) from a table of
//!   sixteen values held in registers, and e^r by its Taylor series to degree 7 (remainder below
//!   1.3e-18);
//! - log x = e ln 2 + log m with x = m 2^e, m in [1, 2): a table of sixteen centres c_j
//!   (looked up in registers by the top bits of m) gives log m = log c_j + log(1 + r),
//!   r = m/c_j − 1, |r| < 1/32, and log(1 + r) by its series to degree 10 (remainder below
//!   2⁻⁵⁵ r).
//!
//! Both series are summed by Estrin's scheme, whose short dependency chains keep the pipeline
//! busy. Reciprocals and reciprocal square roots start from the 14-bit estimates (2⁻¹⁴), and
//! two Newton steps, each squaring the error, reach f64 round-off.

/// What the laws compute with: one f64 or a vector of them.
pub trait Lanes: Copy {
    /// Every lane `v`.
    fn splat(v: f64) -> Self;
    /// self + other.
    fn add(self, other: Self) -> Self;
    /// self − other.
    fn sub(self, other: Self) -> Self;
    /// self × other.
    fn mul(self, other: Self) -> Self;
    /// self × b + c, fused where the hardware fuses it.
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// 1/self.
    fn recip(self) -> Self;
    /// 1/√self.
    fn rsqrt(self) -> Self;
    /// e^self.
    fn exp(self) -> Self;
    /// The natural logarithm of self.
    fn ln(self) -> Self;
}

impl Lanes for f64 {
    #[inline(always)]
    fn splat(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn add(self, other: f64) -> f64 {
        self + other
    }
    #[inline(always)]
    fn sub(self, other: f64) -> f64 {
        self - other
    }
    #[inline(always)]
    fn mul(self, other: f64) -> f64 {
        self * other
    }
    #[inline(always)]
    fn mul_add(self, b: f64, c: f64) -> f64 {
        self * b + c
    }
    #[inline(always)]
    fn recip(self) -> f64 {
        1.0 / self
    }
    #[inline(always)]
    fn rsqrt(self) -> f64 {
        1.0 / self.sqrt()
    }
    #[inline(always)]
    fn exp(self) -> f64 {
        f64::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> f64 {
        f64::ln(self)
    }
}

#[cfg(target_arch = "x86_64")]
pub use avx512::F64x8;

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::Lanes;
    use std::arch::x86_64::*;

    /// Eight f64 in an AVX-512 register. Only kernels compiled with `avx512f` create one, after
    /// the CPU's features were checked, so every intrinsic below runs on a CPU that has it.
    #[derive(Clone, Copy)]
    pub struct F64x8(pub __m512d);

    /// 1/k! for k = 0..=7, the Taylor coefficients of e^r: for |r| ≤ ln 2/32 the remainder is
    /// below 1.3e-18.
    const EXP_SERIES: [f64; 8] = [
        1.0,
        1.0,
        0.5,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
    ];

    /// 2^(j/16), j = 0..16, rounded once from 200 bits.
    pub(super) const EXP2_SIXTEENTHS: [f64; 16] = [
        f64::from_bits(0x3ff0000000000000),
        f64::from_bits(0x3ff0b5586cf9890f),
        f64::from_bits(0x3ff172b83c7d517b),
        f64::from_bits(0x3ff2387a6e756238),
        f64::from_bits(0x3ff306fe0a31b715),
        f64::from_bits(0x3ff3dea64c123422),
        f64::from_bits(0x3ff4bfdad5362a27),
        f64::from_bits(0x3ff5ab07dd485429),
        f64::from_bits(0x3ff6a09e667f3bcd),
        f64::from_bits(0x3ff7a11473eb0187),
        f64::from_bits(0x3ff8ace5422aa0db),
        f64::from_bits(0x3ff9c49182a3f090),
        f64::from_bits(0x3ffae89f995ad3ad),
        f64::from_bits(0x3ffc199bdd85529c),
        f64::from_bits(0x3ffd5818dcfba487),
        f64::from_bits(0x3ffea4afa2a490da),
    ];

    /// ln 2 split so that k × LN2_HIGH (and k × LN2_HIGH/16) is exact for every |k| < 2²¹ (its
    /// low 21 bits are zero): fdlibm's ln2_hi and ln2_lo.
    const LN2_HIGH: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LOW: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);

    impl Lanes for F64x8 {
        #[inline(always)]
        fn splat(v: f64) -> F64x8 {
            // SAFETY (every method): see the type's documentation.
            unsafe { F64x8(_mm512_set1_pd(v)) }
        }
        #[inline(always)]
        fn add(self, other: F64x8) -> F64x8 {
            unsafe { F64x8(_mm512_add_pd(self.0, other.0)) }
        }
        #[inline(always)]
        fn sub(self, other: F64x8) -> F64x8 {
            unsafe { F64x8(_mm512_sub_pd(self.0, other.0)) }
        }
        #[inline(always)]
        fn mul(self, other: F64x8) -> F64x8 {
            unsafe { F64x8(_mm512_mul_pd(self.0, other.0)) }
        }
        #[inline(always)]
        fn mul_add(self, b: F64x8, c: F64x8) -> F64x8 {
            unsafe { F64x8(_mm512_fmadd_pd(self.0, b.0, c.0)) }
        }
        #[inline(always)]
        fn recip(self) -> F64x8 {
            unsafe {
                let one = _mm512_set1_pd(1.0);
                let mut y = _mm512_rcp14_pd(self.0);
                for _ in 0..2 {
                    let e = _mm512_fnmadd_pd(self.0, y, one);
                    y = _mm512_fmadd_pd(y, e, y);
                }
                F64x8(y)
            }
        }
        #[inline(always)]
        fn rsqrt(self) -> F64x8 {
            unsafe {
                let h = _mm512_mul_pd(_mm512_set1_pd(0.5), self.0);
                let three_halves = _mm512_set1_pd(1.5);
                let mut y = _mm512_rsqrt14_pd(self.0);
                for _ in 0..2 {
                    y = _mm512_mul_pd(y, _mm512_fnmadd_pd(h, _mm512_mul_pd(y, y), three_halves));
                }
                F64x8(y)
            }
        }
        #[inline(always)]
        fn exp(self) -> F64x8 {
            unsafe {
                // x = (k/16) ln 2 + r with k = round(16 x/ln 2) found by the rounding of adding
                // 1.5·2⁵², whose low bits then hold k mod 16, the index of 2^(j/16).
                let x = self.0;
                let magic = _mm512_set1_pd(6_755_399_441_055_744.0);
                let shifted =
                    _mm512_fmadd_pd(x, _mm512_set1_pd(16.0 * std::f64::consts::LOG2_E), magic);
                let k = _mm512_sub_pd(shifted, magic);
                let r = _mm512_fnmadd_pd(k, _mm512_set1_pd(LN2_HIGH / 16.0), x);
                let r = _mm512_fnmadd_pd(k, _mm512_set1_pd(LN2_LOW / 16.0), r);
                let power = _mm512_permutex2var_pd(
                    _mm512_loadu_pd(EXP2_SIXTEENTHS.as_ptr()),
                    _mm512_castpd_si512(shifted),
                    _mm512_loadu_pd(EXP2_SIXTEENTHS.as_ptr().add(8)),
                );
                let e = _mm512_scalef_pd(
                    _mm512_mul_pd(power, estrin(r, &EXP_SERIES)),
                    _mm512_mul_pd(k, _mm512_set1_pd(1.0 / 16.0)),
                );
                // Beyond these e^x is 0 or +∞ in f64 (and k too large for the reduction to be
                // exact): set afterwards, off the dependency chain, rather than by clamping x.
                let under = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(x, _mm512_set1_pd(-745.2));
                let over = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(x, _mm512_set1_pd(709.8));
                let e = _mm512_mask_mov_pd(e, over, _mm512_set1_pd(f64::INFINITY));
                F64x8(_mm512_mask_mov_pd(e, under, _mm512_setzero_pd()))
            }
        }
        #[inline(always)]
        fn ln(self) -> F64x8 {
            unsafe {
                // x = m 2^e with m in [1, 2); the top four bits of m's fraction pick the centre
                // c_j = 1 + (j + 1/2)/16 of its sixteenth of [1, 2), and
                // log m = log(1 + r) − log(1/c_j), r = m (1/c_j) − 1, |r| < 1/32.
                let m = _mm512_getmant_pd::<_MM_MANT_NORM_1_2, _MM_MANT_SIGN_NAN>(self.0);
                let e = _mm512_getexp_pd(self.0);
                let j = _mm512_srli_epi64::<48>(_mm512_castpd_si512(m));
                let lookup = |values: &[f64; 16]| {
                    _mm512_permutex2var_pd(
                        _mm512_loadu_pd(values.as_ptr()),
                        j,
                        _mm512_loadu_pd(values.as_ptr().add(8)),
                    )
                };
                let inverse_centre = lookup(&INVERSE_CENTRE);
                let log_centre = lookup(&LOG_CENTRE);
                let r = _mm512_fmsub_pd(m, inverse_centre, _mm512_set1_pd(1.0));
                // log(1 + r) = r Σ_k (−r)^k/(k + 1), k = 0..=9: the remainder is below 2⁻⁵⁵ r.
                let log_m = _mm512_fmadd_pd(r, estrin(r, &LOG_SERIES), log_centre);
                let low = _mm512_fmadd_pd(e, _mm512_set1_pd(LN2_LOW), log_m);
                F64x8(_mm512_fmadd_pd(e, _mm512_set1_pd(LN2_HIGH), low))
            }
        }
    }

    /// (−1)^k/(k + 1), k = 0..=9: log(1 + r)/r.
    const LOG_SERIES: [f64; 10] = [
        1.0,
        -1.0 / 2.0,
        1.0 / 3.0,
        -1.0 / 4.0,
        1.0 / 5.0,
        -1.0 / 6.0,
        1.0 / 7.0,
        -1.0 / 8.0,
        1.0 / 9.0,
        -1.0 / 10.0,
    ];

    /// The centres' reciprocals 1/c_j, c_j = 1 + (j + 1/2)/16, as the nearest doubles, and
    /// −log of exactly those doubles, so that the lookup's rounding cancels (computed to 200
    /// bits and rounded once; the tests check them against the standard library).
    pub(super) const INVERSE_CENTRE: [f64; 16] = [
        f64::from_bits(0x3fef07c1f07c1f08),
        f64::from_bits(0x3fed41d41d41d41d),
        f64::from_bits(0x3febacf914c1bad0),
        f64::from_bits(0x3fea41a41a41a41a),
        f64::from_bits(0x3fe8f9c18f9c18fa),
        f64::from_bits(0x3fe7d05f417d05f4),
        f64::from_bits(0x3fe6c16c16c16c17),
        f64::from_bits(0x3fe5c9882b931057),
        f64::from_bits(0x3fe4e5e0a72f0539),
        f64::from_bits(0x3fe4141414141414),
        f64::from_bits(0x3fe3521cfb2b78c1),
        f64::from_bits(0x3fe29e4129e4129e),
        f64::from_bits(0x3fe1f7047dc11f70),
        f64::from_bits(0x3fe15b1e5f75270d),
        f64::from_bits(0x3fe0c9714fbcda3b),
        f64::from_bits(0x3fe0410410410410),
    ];
    pub(super) const LOG_CENTRE: [f64; 16] = [
        f64::from_bits(0x3f9f829b0e7832f8),
        f64::from_bits(0x3fb6f0d28ae56b4e),
        f64::from_bits(0x3fc29552f81ff521),
        f64::from_bits(0x3fc9525a9cf456b6),
        f64::from_bits(0x3fcfb9186d5e3e29),
        f64::from_bits(0x3fd2e8e2bae11d31),
        f64::from_bits(0x3fd5d1bdbf5809ca),
        f64::from_bits(0x3fd89a3386c1425b),
        f64::from_bits(0x3fdb44f77bcc8f64),
        f64::from_bits(0x3fddd46a04c1c4a1),
        f64::from_bits(0x3fe02552a5a5d0ff),
        f64::from_bits(0x3fe154c3d2f4d5ea),
        f64::from_bits(0x3fe2795e1289b11b),
        f64::from_bits(0x3fe393e0d3562a1a),
        f64::from_bits(0x3fe4a4f85db03ebb),
        f64::from_bits(0x3fe5ad404c359f2d),
    ];

    /// Σ_k c_k x^k by Estrin's scheme: pairs c_{2i} + c_{2i+1} x, then pairs of those with x²,
    /// x⁴, …, so that the dependent chain is log₂(degree) multiply-adds long instead of the
    /// degree (Horner's), which keeps the long polynomials of exp and log from stalling the
    /// pipeline.
    ///
    /// # Safety
    /// Only called from AVX-512 code (see [`F64x8`]).
    #[inline(always)]
    unsafe fn estrin<const N: usize>(x: __m512d, coefficients: &[f64; N]) -> __m512d {
        let mut terms: [__m512d; N] = std::array::from_fn(|k| _mm512_set1_pd(coefficients[k]));
        let mut count = N;
        let mut power = x;
        while count > 1 {
            let half = count.div_ceil(2);
            for i in 0..half {
                terms[i] = if 2 * i + 1 < count {
                    _mm512_fmadd_pd(terms[2 * i + 1], power, terms[2 * i])
                } else {
                    terms[2 * i]
                };
            }
            count = half;
            power = _mm512_mul_pd(power, power);
        }
        terms[0]
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use std::arch::x86_64::*;

    /// Applies `f` to eight values in the vector registers.
    fn on_lanes(values: [f64; 8], f: impl Fn(F64x8) -> F64x8) -> [f64; 8] {
        let mut out = [0.0; 8];
        // SAFETY: only called after checking the CPU has AVX-512F.
        unsafe {
            let v = F64x8(_mm512_loadu_pd(values.as_ptr()));
            _mm512_storeu_pd(out.as_mut_ptr(), f(v).0);
        }
        out
    }

    fn relative_error(got: f64, want: f64) -> f64 {
        if want == 0.0 {
            got.abs()
        } else {
            ((got - want) / want).abs()
        }
    }

    #[test]
    fn the_tables_hold_the_centres_their_logarithms_and_the_powers_of_two() {
        use super::avx512::{EXP2_SIXTEENTHS, INVERSE_CENTRE, LOG_CENTRE};
        for (j, &p) in EXP2_SIXTEENTHS.iter().enumerate() {
            assert!(
                (p - (j as f64 / 16.0).exp2()).abs() <= f64::EPSILON * p,
                "{j}"
            );
        }
        for j in 0..16 {
            assert_eq!(INVERSE_CENTRE[j], 1.0 / (1.0 + (j as f64 + 0.5) / 16.0));
            let log = -INVERSE_CENTRE[j].ln();
            assert!((LOG_CENTRE[j] - log).abs() <= f64::EPSILON * log, "{j}");
        }
    }

    #[test]
    fn vector_exp_log_recip_and_rsqrt_agree_with_the_standard_library() {
        if !std::arch::is_x86_feature_detected!("avx512f") {
            return;
        }
        let mut worst = [0.0f64; 4];
        // Arguments across the ranges the laws use: r² from 1e-12 to 1e8, exponents to ±700.
        for k in 0..4000 {
            let t = k as f64 / 3999.0;
            let values: [f64; 8] = std::array::from_fn(|l| {
                let u = t + l as f64 * 1.3e-4;
                10f64.powf(-12.0 + 20.0 * u)
            });
            let exponents: [f64; 8] =
                std::array::from_fn(|l| -700.0 + 1400.0 * t + l as f64 * 0.01);
            for (l, got) in on_lanes(values, |v| v.ln()).iter().enumerate() {
                let want = values[l].ln();
                // log is ill-conditioned near 1: measure against the argument's scale there.
                let error = (got - want).abs() / want.abs().max(1.0);
                worst[0] = worst[0].max(error);
            }
            for (l, got) in on_lanes(exponents, |v| v.exp()).iter().enumerate() {
                worst[1] = worst[1].max(relative_error(*got, exponents[l].exp()));
            }
            for (l, got) in on_lanes(values, |v| v.recip()).iter().enumerate() {
                worst[2] = worst[2].max(relative_error(*got, 1.0 / values[l]));
            }
            for (l, got) in on_lanes(values, |v| v.rsqrt()).iter().enumerate() {
                worst[3] = worst[3].max(relative_error(*got, 1.0 / values[l].sqrt()));
            }
        }
        for (name, error) in ["ln", "exp", "recip", "rsqrt"].iter().zip(worst) {
            assert!(error < 1e-15, "{name}: worst relative error {error:e}");
        }
        // The edges: exp underflows to 0 and overflows to ∞ as f64 does.
        let edges = on_lanes(
            [-800.0, -745.5, 0.0, 1e-300, 709.0, 720.0, 1.0, -1.0],
            |v| v.exp(),
        );
        assert_eq!(edges[0], 0.0);
        assert_eq!(edges[2], 1.0);
        assert_eq!(edges[3], 1.0);
        assert!(edges[5].is_infinite());
        assert!(relative_error(edges[4], 709f64.exp()) < 1e-15);
    }
}
