//! Arithmetic on one value or on a vector of them, so that each interaction law is written once
//! ([`super::terms`]) and runs in the portable kernel (`f64`, with the standard library's exp
//! and log) and in the AVX-512 kernels ([`F64x8`], eight pairs at a time, with exp and log
//! evaluated in the vector registers).
//!
//! AVX-512 has no exp or log instruction; the vector versions reduce the argument exactly with
//! the instructions that split a double into exponent and mantissa (`getexp`, `getmant`) or
//! scale it by a power of two (`scalef`), and evaluate a short series on the reduced range:
//!
//! - exp x = 2^k e^r with k = round(x/ln 2), r = x − k ln 2 (ln 2 in two parts, so r is exact
//!   to round-off), |r| ≤ ln 2 / 2, and e^r by its Taylor series to degree 12, whose remainder
//!   is below 1.7e-16 relative;
//! - log x = e ln 2 + log m with x = m 2^e, m in [1/√2, √2), and log m = 2 atanh z,
//!   z = (m − 1)/(m + 1), |z| ≤ 0.172, by the series 2 Σ z^(2k+1)/(2k + 1) to k = 10
//!   (remainder below 3e-17); 1/(m + 1) comes from the 14-bit reciprocal estimate refined by two
//!   Newton steps, which square its error twice (2⁻⁵⁶).
//!
//! Reciprocals and reciprocal square roots are refined the same way: the estimates are 2⁻¹⁴
//! and two Newton steps reach f64 round-off.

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

    /// 1/k! for k = 0..=12, the Taylor coefficients of e^r.
    const EXP_SERIES: [f64; 13] = [
        1.0,
        1.0,
        0.5,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362880.0,
        1.0 / 3628800.0,
        1.0 / 39916800.0,
        1.0 / 479001600.0,
    ];

    /// ln 2 split so that k × LN2_HIGH is exact for every |k| < 2¹¹ (its low 32 bits are
    /// zero): fdlibm's ln2_hi and ln2_lo.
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
                // Beyond these e^x is 0 or +∞ in f64; clamping keeps k in range for scalef.
                let x = _mm512_min_pd(
                    _mm512_max_pd(self.0, _mm512_set1_pd(-746.0)),
                    _mm512_set1_pd(710.0),
                );
                let k = _mm512_roundscale_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(
                    _mm512_mul_pd(x, _mm512_set1_pd(std::f64::consts::LOG2_E)),
                );
                let r = _mm512_fnmadd_pd(k, _mm512_set1_pd(LN2_HIGH), x);
                let r = _mm512_fnmadd_pd(k, _mm512_set1_pd(LN2_LOW), r);
                let mut p = _mm512_set1_pd(EXP_SERIES[12]);
                for c in EXP_SERIES[..12].iter().rev() {
                    p = _mm512_fmadd_pd(p, r, _mm512_set1_pd(*c));
                }
                F64x8(_mm512_scalef_pd(p, k))
            }
        }
        #[inline(always)]
        fn ln(self) -> F64x8 {
            unsafe {
                let one = _mm512_set1_pd(1.0);
                // x = m 2^e with m in [1, 2); then m in [1/√2, √2) by moving one factor 2.
                let mut m = _mm512_getmant_pd::<_MM_MANT_NORM_1_2, _MM_MANT_SIGN_NAN>(self.0);
                let mut e = _mm512_getexp_pd(self.0);
                let high =
                    _mm512_cmp_pd_mask::<_CMP_GT_OQ>(m, _mm512_set1_pd(std::f64::consts::SQRT_2));
                m = _mm512_mask_mul_pd(m, high, m, _mm512_set1_pd(0.5));
                e = _mm512_mask_add_pd(e, high, e, one);
                let numerator = _mm512_sub_pd(m, one);
                let denominator = _mm512_add_pd(m, one);
                let inverse = F64x8(denominator).recip().0;
                let z = _mm512_mul_pd(numerator, inverse);
                let z2 = _mm512_mul_pd(z, z);
                // 2 atanh z = z Σ_k 2 z^(2k)/(2k + 1), k = 0..=10, by Horner in z².
                let mut p = _mm512_set1_pd(2.0 / 21.0);
                for k in (0..10).rev() {
                    p = _mm512_fmadd_pd(p, z2, _mm512_set1_pd(2.0 / (2 * k + 1) as f64));
                }
                let log_m = _mm512_mul_pd(z, p);
                let low = _mm512_fmadd_pd(e, _mm512_set1_pd(LN2_LOW), log_m);
                F64x8(_mm512_fmadd_pd(e, _mm512_set1_pd(LN2_HIGH), low))
            }
        }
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
