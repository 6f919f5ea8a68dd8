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
        assert_eq!(acc.len(), if stats { 4 * n } else { 2 * n });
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

#[cfg(test)]
mod tests {
    use super::super::pairwise::all_pairs;
    use super::*;

    fn cloud(n: usize, spread: f64) -> (Vec<f64>, Vec<f64>) {
        (0..n)
            .map(|k| {
                let r = spread * ((k as f64 + 0.5) / n as f64).sqrt();
                let a = k as f64 * 2.399_963_229_728_653;
                (r * a.cos(), r * a.sin())
            })
            .unzip()
    }

    #[test]
    fn fast_kernels_agree_with_the_exact_one_to_1e_13() {
        // Sizes that exercise full blocks and every remainder length; scales from clustered to wide.
        for (n, spread) in [
            (1, 1.0),
            (7, 1.0),
            (16, 1e-3),
            (23, 1.0),
            (1000, 1.0),
            (1001, 50.0),
        ] {
            let (x, y) = cloud(n, spread);
            for kernel in Kernel::available() {
                for i in [0, n / 2, n - 1] {
                    let exact = Kernel::Exact.sums(x[i], y[i], &x, &y);
                    let fast = kernel.sums(x[i], y[i], &x, &y);
                    // Relative to the sum of magnitudes, the scale the round-off lives on.
                    let scale: f64 = x
                        .iter()
                        .zip(&y)
                        .map(|(xj, yj)| {
                            let r2 = (x[i] - xj).powi(2) + (y[i] - yj).powi(2);
                            if r2 > 0.0 {
                                1.0 / r2
                            } else {
                                0.0
                            }
                        })
                        .sum::<f64>()
                        .max(f64::MIN_POSITIVE);
                    let phi_scale = exact.potential.max(f64::MIN_POSITIVE);
                    assert!(
                        (fast.fx - exact.fx).abs() <= 1e-13 * scale,
                        "{kernel:?} n={n}"
                    );
                    assert!(
                        (fast.fy - exact.fy).abs() <= 1e-13 * scale,
                        "{kernel:?} n={n}"
                    );
                    assert!(
                        (fast.potential - exact.potential).abs() <= 1e-13 * phi_scale,
                        "{kernel:?} n={n}"
                    );
                }
            }
        }
    }

    #[test]
    fn each_pair_once_agrees_with_the_exact_per_target_sums_to_1e_13() {
        if !Kernel::available().contains(&Kernel::Avx512) {
            assert!(all_pairs(Kernel::Avx512, &[0.0, 1.0], &[0.0, 0.0], true).is_none());
            return;
        }
        // Sizes around the tile edges and the 8- and 16-lane blocks.
        for n in [2, 9, 17, 255, 256, 257, 513, 1000] {
            let (x, y) = cloud(n, 1.0);
            for stats in [false, true] {
                let sums = all_pairs(Kernel::Avx512, &x, &y, stats).unwrap();
                for i in 0..n {
                    let exact = Kernel::Exact.sums(x[i], y[i], &x, &y);
                    let scale: f64 = (0..n)
                        .filter(|&j| j != i)
                        .map(|j| 1.0 / ((x[i] - x[j]).powi(2) + (y[i] - y[j]).powi(2)))
                        .sum();
                    assert!((sums.x[i] - exact.fx).abs() <= 1e-13 * scale, "n={n} i={i}");
                    assert!((sums.y[i] - exact.fy).abs() <= 1e-13 * scale, "n={n} i={i}");
                    if stats {
                        assert!(
                            (sums.potential[i] - exact.potential).abs() <= 1e-13 * exact.potential
                        );
                        assert!(
                            (sums.nearest_inverse[i] - exact.nearest_inverse).abs()
                                <= 1e-13 * exact.nearest_inverse
                        );
                    } else {
                        assert_eq!((sums.potential[i], sums.nearest_inverse[i]), (0.0, 0.0));
                    }
                }
            }
        }
    }

    #[test]
    fn the_near_field_tile_adds_each_pair_to_both_particles_as_the_near_field_sums_do() {
        let kernel = Kernel::Avx512;
        if !kernel.has_near_field_pairs() {
            assert!(!Kernel::Exact.has_near_field_pairs());
            return;
        }
        // Two leaves of sizes around the 8- and 16-lane blocks and the tile's rows, each with
        // itself and with the other.
        for (m, k) in [(1, 1), (5, 9), (17, 33), (128, 100)] {
            let (x, y) = cloud(m + k, 1.0);
            let n = m + k;
            for stats in [false, true] {
                let mut acc = vec![0.0; if stats { 4 * n } else { 2 * n }];
                kernel.near_field_pairs(&x, &y, 0..m, 0..m, true, stats, &mut acc);
                kernel.near_field_pairs(&x, &y, m..n, m..n, true, stats, &mut acc);
                kernel.near_field_pairs(&x, &y, 0..m, m..n, false, stats, &mut acc);
                let (force_scale, inverse_scale) = Kernel::NEAR_FIELD_SCALES;
                for i in 0..n {
                    let want = kernel.near_field_sums(x[i], y[i], &x, &y, stats);
                    let exact = Kernel::Exact.sums(x[i], y[i], &x, &y);
                    let scale: f64 = (0..n)
                        .filter(|&j| j != i)
                        .map(|j| 1.0 / ((x[i] - x[j]).powi(2) + (y[i] - y[j]).powi(2)))
                        .sum::<f64>()
                        .max(f64::MIN_POSITIVE);
                    let (fx, fy) = (acc[i] / force_scale, acc[n + i] / force_scale);
                    assert!((fx - want.fx).abs() <= 1e-13 * scale, "m={m} k={k} i={i}");
                    assert!((fy - want.fy).abs() <= 1e-13 * scale, "m={m} k={k} i={i}");
                    // One Newton step: 4e-9 per pair against the exact sums.
                    assert!((fx - exact.fx).abs() <= 1e-8 * scale, "m={m} k={k} i={i}");
                    if stats {
                        let (phi, nearest) = (acc[2 * n + i], acc[3 * n + i]);
                        let (phi, nearest) = (phi / inverse_scale, nearest / inverse_scale);
                        assert!((phi - want.potential).abs() <= 1e-13 * want.potential.max(1.0));
                        assert_eq!(nearest, want.nearest_inverse, "m={m} k={k} i={i}");
                    }
                }
            }
        }
    }

    /// n points filling a ball of radius `spread`, on a spiral.
    fn ball_cloud(n: usize, spread: f64) -> Vec<[f64; 3]> {
        (0..n)
            .map(|k| {
                let u = (k as f64 + 0.5) / n as f64;
                let (z, a) = (1.0 - 2.0 * u, k as f64 * 2.399_963_229_728_653);
                let r = spread * u.cbrt();
                let rho = (1.0 - z * z).sqrt();
                [r * rho * a.cos(), r * rho * a.sin(), r * z]
            })
            .collect()
    }

    #[test]
    fn each_pair_once_in_space_agrees_with_the_per_target_coulomb_sums_to_1e_13() {
        use super::super::pairwise::all_pairs_in_space;
        use crate::physics::interaction::COULOMB;
        use crate::physics::vectors::{Positions, Vec3};
        if !Kernel::available().contains(&Kernel::Avx512) {
            let pos = Positions::new(&[Vec3::zeros(), Vec3::new(1.0, 0.0, 0.0)]);
            assert!(all_pairs_in_space(Kernel::Avx512, &pos, true).is_none());
            return;
        }
        let terms = LawTerms::new(COULOMB);
        // Sizes around the tile edges, the 8- and 16-lane blocks and the rows.
        for n in [2, 3, 9, 17, 255, 256, 257, 513, 700] {
            let points = ball_cloud(n, 1.0);
            let pos = Positions::new(&points.iter().map(|p| Vec3::from(*p)).collect::<Vec<_>>());
            let sources = [&pos.x[..], &pos.y[..], &pos.z[..]];
            for stats in [false, true] {
                let sums = all_pairs_in_space(Kernel::Avx512, &pos, stats).unwrap();
                for (i, target) in points.iter().enumerate() {
                    let (force, potential, nearest) =
                        Kernel::Exact.law_sums_in::<3>(&terms, *target, sources, None, true);
                    let scale: f64 = points
                        .iter()
                        .map(|p| (0..3).map(|k| (target[k] - p[k]).powi(2)).sum::<f64>())
                        .filter(|&r2| r2 > 0.0)
                        .map(|r2| 1.0 / r2)
                        .sum();
                    let got = [sums.x[i], sums.y[i], sums.z[i]];
                    for k in 0..3 {
                        assert!((got[k] - force[k]).abs() <= 1e-13 * scale, "n={n} i={i}");
                    }
                    if stats {
                        assert!((sums.potential[i] - potential).abs() <= 1e-13 * potential);
                        assert!((sums.nearest_inverse[i] - nearest).abs() <= 1e-13 * nearest);
                    } else {
                        assert_eq!((sums.potential[i], sums.nearest_inverse[i]), (0.0, 0.0));
                    }
                }
            }
        }
    }

    #[test]
    fn the_coulomb_kernel_in_space_agrees_with_the_portable_law_loop_to_1e_13() {
        use crate::physics::interaction::COULOMB;
        let terms = LawTerms::new(COULOMB);
        assert!(terms.is_coulomb());
        // Sizes that exercise full blocks and every remainder length, from clustered to wide:
        // points filling a ball, the target among them.
        for (n, spread) in [(1, 1.0), (7, 1.0), (16, 1e-3), (23, 1.0), (1001, 50.0)] {
            let points = ball_cloud(n, spread);
            let column = |axis: usize| points.iter().map(|p| p[axis]).collect::<Vec<_>>();
            let (x, y, z) = (column(0), column(1), column(2));
            let weights: Vec<f64> = (0..n).map(|k| 0.5 + (k % 3) as f64).collect();
            for i in [0, n / 2, n - 1] {
                let target = points[i];
                let scale: f64 = points
                    .iter()
                    .map(|p| (0..3).map(|k| (target[k] - p[k]).powi(2)).sum::<f64>())
                    .filter(|&r2| r2 > 0.0)
                    .map(|r2| 3.5 / r2)
                    .sum::<f64>()
                    .max(f64::MIN_POSITIVE);
                for (w, stats) in [(None, true), (None, false), (Some(&weights[..]), true)] {
                    let sources = [&x[..], &y[..], &z[..]];
                    let want = Kernel::Exact.law_sums_in::<3>(&terms, target, sources, w, stats);
                    for kernel in Kernel::available() {
                        let got = kernel.law_sums_in::<3>(&terms, target, sources, w, stats);
                        for k in 0..3 {
                            assert!(
                                (got.0[k] - want.0[k]).abs() <= 1e-13 * scale,
                                "{kernel:?} n={n} i={i} {w:?}: {got:?} against {want:?}"
                            );
                        }
                        if stats {
                            let phi_scale = want.1.abs().max(f64::MIN_POSITIVE);
                            assert!((got.1 - want.1).abs() <= 1e-13 * phi_scale, "n={n}");
                            assert!((got.2 - want.2).abs() <= 1e-13 * want.2.max(1.0), "n={n}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_target_itself_contributes_nothing() {
        for kernel in Kernel::available() {
            assert_eq!(kernel.sums(0.3, 0.4, &[0.3], &[0.4]), TargetSums::default());
            let s = kernel.sums(0.0, 0.0, &[0.0, 2.0, 5.0], &[0.0, 0.0, 0.0]);
            assert!((s.fx + 0.25 + 0.04).abs() < 1e-15 && s.fy == 0.0);
            assert!((s.potential - 0.7).abs() < 1e-15 && (s.nearest_inverse - 0.5).abs() < 1e-15);
        }
    }
}
