//! Each interaction law as the kernels evaluate it: from r² alone (no square root unless the law
//! needs r itself), the force factor g = −V'(r)/r and, when the energy is wanted, V. Written once
//! over [`Lanes`], so the portable kernel and the AVX-512 kernels run the same formulas, and
//! monomorphised per law, so that each kernel's loop holds only its own law's arithmetic.
//!
//! Powers r^p are taken as (r²)^(p/2): an integer power of r² by multiplications, a half-integer
//! one with one reciprocal square root more, and any other by exp((p/2) log r²).

use super::lanes::Lanes;
use crate::physics::interaction::Law;

/// A law's arithmetic on r².
pub trait Terms: Copy + Send + Sync {
    /// Whether g stays finite at r = 0 (then coincident particles need not be excluded).
    const SMOOTH_AT_ORIGIN: bool;

    /// g(r²), and V(r²) when `ENERGY` (otherwise the second value is unspecified).
    fn terms<L: Lanes, const ENERGY: bool>(&self, r2: L) -> (L, L);
}

/// (r²)^q, planned once per law.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Power {
    /// (r²)^k for an integer k.
    Integer(i32),
    /// (r²)^(k + 1/2).
    HalfInteger(i32),
    /// (r²)^q by exp(q log r²).
    General(f64),
}

impl Power {
    fn new(q: f64) -> Power {
        if q == q.round() && q.abs() <= 8.0 {
            Power::Integer(q as i32)
        } else if (q - 0.5) == (q - 0.5).round() && q.abs() <= 8.0 {
            Power::HalfInteger((q - 0.5) as i32)
        } else {
            Power::General(q)
        }
    }

    fn needs_log(self) -> bool {
        matches!(self, Power::General(_))
    }

    #[inline(always)]
    fn integer<L: Lanes>(r2: L, k: i32) -> L {
        let base = if k < 0 { r2.recip() } else { r2 };
        let mut result = L::splat(1.0);
        for _ in 0..k.unsigned_abs() {
            result = result.mul(base);
        }
        result
    }

    /// (r²)^q, with `log_r2` = log r² where the plan needs it.
    #[inline(always)]
    fn of<L: Lanes>(self, r2: L, log_r2: L) -> L {
        match self {
            Power::Integer(k) => Power::integer(r2, k),
            Power::HalfInteger(k) => Power::integer(r2, k + 1).mul(r2.rsqrt()),
            Power::General(q) => log_r2.mul(L::splat(q)).exp(),
        }
    }
}

/// Riesz r^(−s): g = s (r²)^(−(s+2)/2), V = (r²)^(−s/2) = g r²/s; `power` is the plan of
/// (r²)^(−(s+2)/2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RieszTerms<P> {
    s: f64,
    inverse_s: f64,
    power: P,
}

impl<P: PowerOf> Terms for RieszTerms<P> {
    const SMOOTH_AT_ORIGIN: bool = false;
    #[inline(always)]
    fn terms<L: Lanes, const ENERGY: bool>(&self, r2: L) -> (L, L) {
        let g = self.power.of(r2).mul(L::splat(self.s));
        let v = if ENERGY {
            g.mul(r2).mul(L::splat(self.inverse_s))
        } else {
            g
        };
        (g, v)
    }
}

/// How a kernel raises r² to a fixed power: by multiplications, or through exp and log.
pub trait PowerOf: Copy + Send + Sync {
    /// (r²)^q.
    fn of<L: Lanes>(&self, r2: L) -> L;
}

/// (r²)^q for an integer or half-integer q: multiplications, a reciprocal and a reciprocal
/// square root, no exp or log (kept apart from [`GeneralPower`] so that their kernels do not
/// share registers).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactPower(Power);

impl PowerOf for ExactPower {
    #[inline(always)]
    fn of<L: Lanes>(&self, r2: L) -> L {
        self.0.of(r2, r2)
    }
}

/// (r²)^q = exp(q log r²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneralPower(f64);

impl PowerOf for GeneralPower {
    #[inline(always)]
    fn of<L: Lanes>(&self, r2: L) -> L {
        r2.ln().mul(L::splat(self.0)).exp()
    }
}

/// −log r: g = 1/r², V = −(log r²)/2 (the logarithm only for the energy).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogTerms;

impl Terms for LogTerms {
    const SMOOTH_AT_ORIGIN: bool = false;
    #[inline(always)]
    fn terms<L: Lanes, const ENERGY: bool>(&self, r2: L) -> (L, L) {
        let g = r2.recip();
        let v = if ENERGY {
            r2.ln().mul(L::splat(-0.5))
        } else {
            g
        };
        (g, v)
    }
}

/// exp(−r/λ)/r: V = e^(−r/λ)/r, g = V (1 + r/λ)/r².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YukawaTerms {
    inverse_length: f64,
}

impl Terms for YukawaTerms {
    const SMOOTH_AT_ORIGIN: bool = false;
    #[inline(always)]
    fn terms<L: Lanes, const ENERGY: bool>(&self, r2: L) -> (L, L) {
        let inverse_r = r2.rsqrt();
        let r = r2.mul(inverse_r);
        let e = r.mul(L::splat(-self.inverse_length)).exp();
        let v = e.mul(inverse_r);
        // (1 + r/λ)/r² alongside the exponential, off its chain.
        let factor = r
            .mul_add(L::splat(self.inverse_length), L::splat(1.0))
            .mul(inverse_r.mul(inverse_r));
        (v.mul(factor), v)
    }
}

/// ε exp(−r²/(2σ²)): V = ε e^(−r²/(2σ²)), g = (ε/σ²) e^(−r²/(2σ²)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianTerms {
    strength: f64,
    exponent_per_r2: f64,
    force_strength: f64,
}

impl Terms for GaussianTerms {
    const SMOOTH_AT_ORIGIN: bool = true;
    #[inline(always)]
    fn terms<L: Lanes, const ENERGY: bool>(&self, r2: L) -> (L, L) {
        let e = r2.mul(L::splat(self.exponent_per_r2)).exp();
        (
            e.mul(L::splat(self.force_strength)),
            e.mul(L::splat(self.strength)),
        )
    }
}

/// r^a/a − r^b/b: g = r^(b−2) − r^(a−2), V = r² (r^(a−2)/a − r^(b−2)/b), an exponent 0 giving
/// ±(log r²)/2 in V. `GENERAL` when a power needs exp and log (both then share one log), so
/// that exponents with exact powers get a kernel without them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttractRepelTerms<const GENERAL: bool> {
    attraction: Power,
    repulsion: Power,
    /// 1/a, or 0 for a = 0 (log r).
    inverse_a: f64,
    inverse_b: f64,
    log_in_energy: bool,
}

impl<const GENERAL: bool> Terms for AttractRepelTerms<GENERAL> {
    const SMOOTH_AT_ORIGIN: bool = false;
    #[inline(always)]
    fn terms<L: Lanes, const ENERGY: bool>(&self, r2: L) -> (L, L) {
        let log_r2 = if GENERAL || (ENERGY && self.log_in_energy) {
            r2.ln()
        } else {
            r2
        };
        let ra = self.attraction.of(r2, log_r2);
        let rb = self.repulsion.of(r2, log_r2);
        let g = rb.sub(ra);
        let v = if ENERGY {
            // The power terms; a zero exponent contributes its logarithm instead.
            let powers = r2.mul(
                ra.mul(L::splat(self.inverse_a))
                    .sub(rb.mul(L::splat(self.inverse_b))),
            );
            let logs = match (self.inverse_a == 0.0, self.inverse_b == 0.0) {
                (true, false) => log_r2.mul(L::splat(0.5)),
                (false, true) => log_r2.mul(L::splat(-0.5)),
                _ => L::splat(0.0),
            };
            powers.add(logs)
        } else {
            g
        };
        (g, v)
    }
}

/// A law ready for the kernels: one variant per law, each kernel monomorphised on its terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LawTerms {
    /// Riesz with an integer or half-integer (s + 2)/2.
    RieszExact(RieszTerms<ExactPower>),
    /// Riesz with any other s.
    Riesz(RieszTerms<GeneralPower>),
    /// Logarithmic.
    Log(LogTerms),
    /// Yukawa.
    Yukawa(YukawaTerms),
    /// Gaussian core.
    Gaussian(GaussianTerms),
    /// Attractive–repulsive with exact powers.
    AttractRepelExact(AttractRepelTerms<false>),
    /// Attractive–repulsive with a power through exp and log.
    AttractRepel(AttractRepelTerms<true>),
}

impl LawTerms {
    /// Whether these are the terms of 1/|x|, the paper's law (in space the Coulomb law).
    pub fn is_coulomb(&self) -> bool {
        matches!(self, LawTerms::RieszExact(t) if t.s == 1.0)
    }

    /// The terms of a (validated) law.
    pub fn new(law: Law) -> LawTerms {
        let inverse_or_zero = |p: f64| if p == 0.0 { 0.0 } else { 1.0 / p };
        match law {
            Law::Riesz { s } => match Power::new(-(s + 2.0) / 2.0) {
                Power::General(q) => LawTerms::Riesz(RieszTerms {
                    s,
                    inverse_s: 1.0 / s,
                    power: GeneralPower(q),
                }),
                exact => LawTerms::RieszExact(RieszTerms {
                    s,
                    inverse_s: 1.0 / s,
                    power: ExactPower(exact),
                }),
            },
            Law::Log => LawTerms::Log(LogTerms),
            Law::Yukawa { length } => LawTerms::Yukawa(YukawaTerms {
                inverse_length: 1.0 / length,
            }),
            Law::Gaussian { strength, width } => LawTerms::Gaussian(GaussianTerms {
                strength,
                exponent_per_r2: -0.5 / (width * width),
                force_strength: strength / (width * width),
            }),
            Law::AttractRepel { a, b } => {
                let (attraction, repulsion) =
                    (Power::new((a - 2.0) / 2.0), Power::new((b - 2.0) / 2.0));
                let general = attraction.needs_log() || repulsion.needs_log();
                let log_in_energy = a == 0.0 || b == 0.0;
                let (inverse_a, inverse_b) = (inverse_or_zero(a), inverse_or_zero(b));
                if general {
                    LawTerms::AttractRepel(AttractRepelTerms {
                        attraction,
                        repulsion,
                        inverse_a,
                        inverse_b,
                        log_in_energy,
                    })
                } else {
                    LawTerms::AttractRepelExact(AttractRepelTerms {
                        attraction,
                        repulsion,
                        inverse_a,
                        inverse_b,
                        log_in_energy,
                    })
                }
            }
        }
    }
}

/// Calls `$body` with `$t` bound to the concrete terms of `$terms`, so that generic kernels are
/// instantiated once per law.
macro_rules! with_terms {
    ($terms:expr, $t:ident => $body:expr) => {
        match $terms {
            $crate::physics::pairs::terms::LawTerms::RieszExact($t) => $body,
            $crate::physics::pairs::terms::LawTerms::Riesz($t) => $body,
            $crate::physics::pairs::terms::LawTerms::Log($t) => $body,
            $crate::physics::pairs::terms::LawTerms::Yukawa($t) => $body,
            $crate::physics::pairs::terms::LawTerms::Gaussian($t) => $body,
            $crate::physics::pairs::terms::LawTerms::AttractRepelExact($t) => $body,
            $crate::physics::pairs::terms::LawTerms::AttractRepel($t) => $body,
        }
    };
}
pub(crate) use with_terms;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terms_give_the_laws_force_factor_and_potential() {
        for law in [
            Law::Riesz { s: 1.0 },
            Law::Riesz { s: 0.5 },
            Law::Riesz { s: 2.0 },
            Law::Riesz { s: 3.0 },
            Law::Riesz { s: 1.37 },
            Law::Log,
            Law::Yukawa { length: 0.4 },
            Law::Gaussian {
                strength: 3.0,
                width: 0.25,
            },
            Law::AttractRepel { a: 2.0, b: 0.0 },
            Law::AttractRepel { a: 0.0, b: -1.0 },
            Law::AttractRepel { a: 1.3, b: 0.4 },
            Law::AttractRepel { a: 4.0, b: -2.5 },
        ] {
            for r in [1e-3, 0.07, 0.5, 1.0, 3.3] {
                let (g, v) = with_terms!(LawTerms::new(law), t => t.terms::<f64, true>(r * r));
                let (g_only, _) =
                    with_terms!(LawTerms::new(law), t => t.terms::<f64, false>(r * r));
                let (g_want, v_want) = (law.force_factor(r), law.potential(r));
                assert!(
                    (g - g_want).abs() <= 1e-13 * g_want.abs(),
                    "{law:?} r={r}: g"
                );
                assert_eq!(g, g_only, "{law:?}");
                assert!(
                    (v - v_want).abs() <= 1e-13 * v_want.abs().max(1.0),
                    "{law:?} r={r}: V {v} against {v_want}"
                );
            }
        }
    }
}
