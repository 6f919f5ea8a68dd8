//! The all-pairs inner loop: for one target x_i, the sums over sources j of
//! (x_i − x_j)/|x_i − x_j|³ and of 1/|x_i − x_j|, skipping r = 0 (the target itself).
//!
//! The exact loop spends its time in the f64 square root and divide. The fast kernels replace
//! both by a reciprocal square root estimate refined with Newton steps in f64,
//! y ← y (3 − r² y²)/2, each of which squares the relative error: AVX2's f32 `rsqrt` (2⁻¹²) and
//! AVX-512's `rsqrt14` (2⁻¹⁴) both reach f64 round-off (about 1e-15) in two steps. The kernel
//! is chosen at run time from the CPU's features, and the exact loop, which the compiler
//! vectorises for any target, is the portable fallback. Every kernel sums each target in a fixed
//! order, so results do not depend on the thread count.
//!
//! [`super::pairwise::all_pairs`] visits each pair once and adds its contribution to both particles (Newton's
//! third law), which halves the square roots of the all-pairs sum; it is the AVX-512 path of the
//! direct summation.

use super::exact::exact;
use super::portable_law::{law_sums, law_sums_in};
use crate::physics::pairs::sums::TargetSums;
use crate::physics::pairs::terms::{with_terms, LawTerms};
use std::sync::OnceLock;

/// A pair kernel: how the inner loop computes 1/r.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// IEEE square root and divide per pair, vectorised by the compiler: the portable kernel.
    Exact,
    /// AVX2 `rsqrt_ps` estimate and two Newton steps in f64, four pairs at a time.
    Avx2,
    /// AVX-512 `rsqrt14` estimate and two Newton steps, eight pairs at a time.
    Avx512,
}

impl Kernel {
    /// The fastest kernel this CPU supports (detected once).
    pub fn best() -> Kernel {
        static BEST: OnceLock<Kernel> = OnceLock::new();
        *BEST.get_or_init(|| {
            let available = Kernel::available();
            available[available.len() - 1]
        })
    }

    /// Every kernel this CPU can run, slowest first.
    pub fn available() -> Vec<Kernel> {
        let mut kernels = vec![Kernel::Exact];
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                kernels.push(Kernel::Avx2);
            }
            if std::arch::is_x86_feature_detected!("avx512f") {
                kernels.push(Kernel::Avx512);
            }
        }
        kernels
    }

    /// Whether this CPU can run the kernel.
    pub fn is_supported(&self) -> bool {
        static AVAILABLE: OnceLock<Vec<Kernel>> = OnceLock::new();
        AVAILABLE.get_or_init(Kernel::available).contains(self)
    }

    /// The kernel in words, for tables.
    pub fn name(&self) -> &'static str {
        match self {
            Kernel::Exact => "exact sqrt+div",
            Kernel::Avx2 => "AVX2 rsqrt + 2 Newton",
            Kernel::Avx512 => "AVX-512 rsqrt14 + 2 Newton",
        }
    }

    /// The sums for target (xi, yi) over all sources. A kernel the CPU lacks falls back to the
    /// exact one.
    pub fn sums(&self, xi: f64, yi: f64, x: &[f64], y: &[f64]) -> TargetSums {
        assert_eq!(x.len(), y.len());
        if !self.is_supported() {
            return exact(xi, yi, x, y);
        }
        match self {
            Kernel::Exact => exact(xi, yi, x, y),
            // SAFETY (both): `supported` checked that the CPU has the features.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => unsafe { super::simd::avx2_sums(xi, yi, x, y) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => unsafe { super::simd::avx512_sums::<true, true>(xi, yi, x, y) },
            #[cfg(not(target_arch = "x86_64"))]
            Kernel::Avx2 | Kernel::Avx512 => exact(xi, yi, x, y),
        }
    }
}

impl Kernel {
    /// The tree code's near field: [`Kernel::sums`] to a relative error of 4e-9 per pair, far
    /// below the tree's own truncation error; the AVX-512 kernel then takes one Newton step
    /// instead of two (2⁻¹⁴ squared once), and skips Σ 1/r and max 1/r without `stats`.
    pub fn near_field_sums(
        &self,
        xi: f64,
        yi: f64,
        x: &[f64],
        y: &[f64],
        stats: bool,
    ) -> TargetSums {
        #[cfg(target_arch = "x86_64")]
        if *self == Kernel::Avx512 && self.is_supported() {
            assert_eq!(x.len(), y.len());
            // SAFETY: `supported` checked that the CPU has AVX-512F.
            return unsafe {
                if stats {
                    super::simd::avx512_sums::<true, false>(xi, yi, x, y)
                } else {
                    super::simd::avx512_sums::<false, false>(xi, yi, x, y)
                }
            };
        }
        self.sums(xi, yi, x, y)
    }
}

impl Kernel {
    /// The sums of target (xi, yi) over the sources for any law: Σ w g(r)(x_i − x_j), and with
    /// `stats` Σ w V(r) and max 1/r, w the `weights` or 1. AVX-512 evaluates the law in the
    /// vector registers; every other kernel runs the portable loop. Sources at r = 0 are skipped
    /// unless the law is smooth there (the Gaussian core), where they add V(0): a caller whose
    /// target is among the sources removes that term.
    #[allow(clippy::too_many_arguments)]
    pub fn law_sums(
        &self,
        terms: &LawTerms,
        xi: f64,
        yi: f64,
        x: &[f64],
        y: &[f64],
        weights: Option<&[f64]>,
        stats: bool,
    ) -> TargetSums {
        assert_eq!(x.len(), y.len());
        if let Some(w) = weights {
            assert_eq!(w.len(), x.len());
        }
        #[cfg(target_arch = "x86_64")]
        if *self == Kernel::Avx512 && self.is_supported() {
            let w = weights.unwrap_or(&[]);
            // SAFETY: `supported` checked that the CPU has AVX-512F; `w` has the sources'
            // length when weighted.
            return with_terms!(*terms, t => unsafe {
                match (stats, weights.is_some()) {
                    (true, true) => super::simd::avx512_law_sums::<_, true, true>(&t, xi, yi, x, y, w),
                    (true, false) => super::simd::avx512_law_sums::<_, true, false>(&t, xi, yi, x, y, w),
                    (false, true) => super::simd::avx512_law_sums::<_, false, true>(&t, xi, yi, x, y, w),
                    (false, false) => super::simd::avx512_law_sums::<_, false, false>(&t, xi, yi, x, y, w),
                }
            });
        }
        with_terms!(*terms, t => if stats {
            law_sums::<_, true>(&t, xi, yi, x, y, weights)
        } else {
            law_sums::<_, false>(&t, xi, yi, x, y, weights)
        })
    }
}

impl Kernel {
    /// Whether the kernel has [`Kernel::near_field_pairs`] (AVX-512 on a CPU that has it).
    pub fn has_near_field_pairs(&self) -> bool {
        cfg!(target_arch = "x86_64") && *self == Kernel::Avx512 && self.is_supported()
    }

    /// The powers of two by which [`Kernel::near_field_pairs`] scales the force sums and
    /// Σ 1/r, max 1/r in its accumulators: 8 and 2.
    pub const NEAR_FIELD_SCALES: (f64, f64) = (8.0, 2.0);

    /// The sums per particle that [`Kernel::near_field_pairs`] keeps: the two force sums, and
    /// with `stats` Σ 1/r and max 1/r.
    pub const fn near_field_sums_per_particle(stats: bool) -> usize {
        if stats {
            4
        } else {
            2
        }
    }

    /// The tree code's near field between the particles `targets` and `sources` of (x, y),
    /// each pair once, to [`Kernel::near_field_sums`]' 4e-9 per pair: every pair (i, j), i in
    /// `targets` and j in `sources` (j > i when `same`, one range with itself), added to i's sums
    /// and subtracted from j's. The sums are kept scaled by [`Kernel::NEAR_FIELD_SCALES`]:
    /// Σ dx/r³ in acc[..n], Σ dy/r³ in acc[n..2n] and with `stats` Σ 1/r in acc[2n..3n] and
    /// max 1/r in acc[3n..4n], n = x.len().
    ///
    /// # Panics
    /// Without [`Kernel::has_near_field_pairs`], or when the ranges or `acc` do not fit.
    #[allow(clippy::too_many_arguments)]
    pub fn near_field_pairs(
        &self,
        x: &[f64],
        y: &[f64],
        targets: std::ops::Range<usize>,
        sources: std::ops::Range<usize>,
        same: bool,
        stats: bool,
        acc: &mut [f64],
    ) {
        let n = x.len();
        assert!(
            self.has_near_field_pairs(),
            "{self:?} has no near-field tile"
        );
        assert!(y.len() == n && targets.end <= n && sources.end <= n);
        assert_eq!(acc.len(), Kernel::near_field_sums_per_particle(stats) * n);
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the CPU has AVX-512F, and the ranges and `acc` fit, as just checked.
        unsafe {
            if stats {
                super::tile::avx512_near_tile::<true>(x, y, targets, sources, same, acc);
            } else {
                super::tile::avx512_near_tile::<false>(x, y, targets, sources, same, acc);
            }
        }
    }

    /// [`Kernel::law_sums`] in the plane or in space: the first D of `target` and `sources` are
    /// read, and every source counts `weights[j]` times (once without). Returns
    /// Σ g(r)(x_i − x_j) by component, Σ V(r) and max 1/r, by the AVX-512 kernel where the CPU
    /// has it and the portable loop otherwise. In space the Coulomb law 1/|x| takes its own
    /// AVX-512 kernel, which needs one reciprocal square root per pair and no reciprocal.
    pub fn law_sums_in<const D: usize>(
        &self,
        terms: &LawTerms,
        target: [f64; 3],
        sources: [&[f64]; 3],
        weights: Option<&[f64]>,
        stats: bool,
    ) -> ([f64; 3], f64, f64) {
        assert!(sources[..D].iter().all(|s| s.len() == sources[0].len()));
        if let Some(w) = weights {
            assert_eq!(w.len(), sources[0].len());
        }
        #[cfg(target_arch = "x86_64")]
        if *self == Kernel::Avx512 && self.is_supported() {
            let w = weights.unwrap_or(&[]);
            if D == 3 && terms.is_coulomb() {
                use super::simd::avx512_space_sums;
                // SAFETY: `supported` checked that the CPU has AVX-512F.
                return unsafe {
                    match (stats, weights.is_some()) {
                        (true, true) => avx512_space_sums::<true, true>(target, sources, w),
                        (true, false) => avx512_space_sums::<true, false>(target, sources, w),
                        (false, true) => avx512_space_sums::<false, true>(target, sources, w),
                        (false, false) => avx512_space_sums::<false, false>(target, sources, w),
                    }
                };
            }
            // SAFETY: `supported` checked that the CPU has AVX-512F; the sources have one
            // length, and `w` theirs when weighted.
            return with_terms!(*terms, t => unsafe {
                match (stats, weights.is_some()) {
                    (true, true) => super::simd::avx512_law_sums_in::<_, D, true, true>(&t, target, sources, w),
                    (true, false) => super::simd::avx512_law_sums_in::<_, D, true, false>(&t, target, sources, w),
                    (false, true) => super::simd::avx512_law_sums_in::<_, D, false, true>(&t, target, sources, w),
                    (false, false) => super::simd::avx512_law_sums_in::<_, D, false, false>(&t, target, sources, w),
                }
            });
        }
        with_terms!(*terms, t => if stats {
            law_sums_in::<_, D, true>(&t, target, sources, weights)
        } else {
            law_sums_in::<_, D, false>(&t, target, sources, weights)
        })
    }
}

/// Which pair kernel to use: the fastest the CPU has unless a particular one is asked for
/// (benchmarks and tests compare them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KernelChoice {
    /// The fastest kernel this CPU has, each pair once where it can.
    #[default]
    Best,
    /// This kernel (each pair once where it has that version).
    Use(Kernel),
    /// The kernel target by target even where it has a version that visits each pair once.
    PerTarget(Kernel),
}

impl KernelChoice {
    /// The kernel this choice stands for on this CPU.
    pub fn kernel(self) -> Kernel {
        match self {
            KernelChoice::Best => Kernel::best(),
            KernelChoice::Use(kernel) | KernelChoice::PerTarget(kernel) => kernel,
        }
    }

    /// Whether the each-pair-once sum may stand in for the per-target kernel.
    pub fn pairwise_allowed(self) -> bool {
        !matches!(self, KernelChoice::PerTarget(_))
    }
}
