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
//! [`all_pairs`] visits each pair once and adds its contribution to both particles (Newton's
//! third law), which halves the square roots of the all-pairs sum; it is the AVX-512 path of the
//! direct summation.

use rayon::prelude::*;
use std::sync::OnceLock;

/// Independent accumulators per target so the loop vectorises without reassociating sums.
const LANES: usize = 8;

/// (Σ dx/r³, Σ dy/r³, Σ 1/r, max 1/r) for one target; the last gives its nearest neighbour's
/// distance at the cost of one max per pair.
pub type Sums = (f64, f64, f64, f64);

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

    fn supported(&self) -> bool {
        static AVAILABLE: OnceLock<Vec<Kernel>> = OnceLock::new();
        AVAILABLE.get_or_init(Kernel::available).contains(self)
    }

    pub fn name(&self) -> &'static str {
        match self {
            Kernel::Exact => "exact sqrt+div",
            Kernel::Avx2 => "AVX2 rsqrt + 2 Newton",
            Kernel::Avx512 => "AVX-512 rsqrt14 + 2 Newton",
        }
    }

    /// The sums for target (xi, yi) over all sources. A kernel the CPU lacks falls back to the
    /// exact one.
    pub fn sums(&self, xi: f64, yi: f64, x: &[f64], y: &[f64]) -> Sums {
        assert_eq!(x.len(), y.len());
        if !self.supported() {
            return exact(xi, yi, x, y);
        }
        match self {
            Kernel::Exact => exact(xi, yi, x, y),
            // SAFETY (both): `supported` checked that the CPU has the features.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => unsafe { simd::avx2_sums(xi, yi, x, y) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => unsafe { simd::avx512_sums::<true, true>(xi, yi, x, y) },
            #[cfg(not(target_arch = "x86_64"))]
            Kernel::Avx2 | Kernel::Avx512 => exact(xi, yi, x, y),
        }
    }
}

impl Kernel {
    /// The tree code's near field: [`Kernel::sums`] to a relative error of 4e-9 per pair, far
    /// below the tree's own truncation error; the AVX-512 kernel then takes one Newton step
    /// instead of two (2⁻¹⁴ squared once), and skips Σ 1/r and max 1/r without `stats`.
    pub fn near_field_sums(&self, xi: f64, yi: f64, x: &[f64], y: &[f64], stats: bool) -> Sums {
        #[cfg(target_arch = "x86_64")]
        if *self == Kernel::Avx512 && self.supported() {
            assert_eq!(x.len(), y.len());
            // SAFETY: `supported` checked that the CPU has AVX-512F.
            return unsafe {
                if stats {
                    simd::avx512_sums::<true, false>(xi, yi, x, y)
                } else {
                    simd::avx512_sums::<false, false>(xi, yi, x, y)
                }
            };
        }
        self.sums(xi, yi, x, y)
    }
}

fn exact(xi: f64, yi: f64, x: &[f64], y: &[f64]) -> Sums {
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
    (
        ax.iter().sum(),
        ay.iter().sum(),
        phi.iter().sum(),
        nearest.iter().fold(0.0, |a, &b| a.max(b)),
    )
}

/// Sums of every target over all others (by the pairwise kernel or the tree code), in the
/// particles' order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PairSums {
    /// Σ_j (x_i − x_j)/r³.
    pub x: Vec<f64>,
    /// Σ_j (y_i − y_j)/r³.
    pub y: Vec<f64>,
    /// Σ_j 1/r (zero unless asked for).
    pub potential: Vec<f64>,
    /// max_j 1/r (zero unless asked for); from the tree, over the neighbouring leaves, where the
    /// nearest neighbour lies unless a particle is far from every other one.
    pub nearest_inverse: Vec<f64>,
}

impl PairSums {
    pub(crate) fn zeros(n: usize) -> PairSums {
        PairSums {
            x: vec![0.0; n],
            y: vec![0.0; n],
            potential: vec![0.0; n],
            nearest_inverse: vec![0.0; n],
        }
    }
}

/// Particles per tile: a tile's accumulators (4 × 256 f64) stay in L1 while a row of the other
/// tile streams past.
const TILE: usize = 256;

/// Tile pairs are dealt round-robin to this many accumulators, fixed whatever the thread count,
/// and the accumulators are added in order: the result is the same on any number of threads.
const CHUNKS: usize = 8;

/// The accumulators' memory, kept between evaluations: freshly allocated pages would be faulted
/// in and zeroed by the kernel on every call, which cost 8 % of a run at n = 3000.
static ACCUMULATORS: std::sync::Mutex<Vec<f64>> = std::sync::Mutex::new(Vec::new());

/// The sums for every particle, each pair computed once, when `kernel` has a pairwise version
/// (AVX-512); `None` otherwise. `stats` adds Σ 1/r and max 1/r.
pub fn all_pairs(kernel: Kernel, x: &[f64], y: &[f64], stats: bool) -> Option<PairSums> {
    assert_eq!(x.len(), y.len());
    if kernel != Kernel::Avx512 || !kernel.supported() {
        return None;
    }
    #[cfg(target_arch = "x86_64")]
    {
        let n = x.len();
        let tiles = n.div_ceil(TILE);
        let pairs: Vec<(usize, usize)> = (0..tiles)
            .flat_map(|i| (i..tiles).map(move |j| (i, j)))
            .collect();
        // Per chunk: x and y sums, then with `stats` potential and nearest, n each.
        let width = if stats { 4 * n } else { 2 * n };
        let chunks = CHUNKS.min(pairs.len());
        // A concurrent evaluation (parallel comparison runs) gets memory of its own.
        let mut pooled = ACCUMULATORS.try_lock().ok();
        let mut own = Vec::new();
        let buffer = pooled.as_deref_mut().unwrap_or(&mut own);
        buffer.clear();
        buffer.resize(chunks * width, 0.0);
        buffer
            .par_chunks_mut(width)
            .enumerate()
            .for_each(|(chunk, acc)| {
                for &(ti, tj) in pairs.iter().skip(chunk).step_by(CHUNKS) {
                    // SAFETY: `supported` checked that the CPU has AVX-512F, and `acc` holds
                    // the arrays the kernel writes.
                    unsafe {
                        if stats {
                            simd::avx512_tile::<true>(x, y, ti, tj, acc);
                        } else {
                            simd::avx512_tile::<false>(x, y, ti, tj, acc);
                        }
                    }
                }
            });
        let mut total = PairSums::zeros(n);
        for acc in buffer.chunks_exact(width) {
            for i in 0..n {
                total.x[i] += acc[i];
                total.y[i] += acc[n + i];
            }
            if stats {
                for i in 0..n {
                    total.potential[i] += acc[2 * n + i];
                    total.nearest_inverse[i] = total.nearest_inverse[i].max(acc[3 * n + i]);
                }
            }
        }
        Some(total)
    }
    #[cfg(not(target_arch = "x86_64"))]
    None
}

#[cfg(target_arch = "x86_64")]
mod simd {
    use super::Sums;
    use std::arch::x86_64::*;

    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn avx2_sums(xi: f64, yi: f64, x: &[f64], y: &[f64]) -> Sums {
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
        let tail = super::exact(xi, yi, &x[done..], &y[done..]);
        (
            sum(0) + tail.0,
            sum(1) + tail.1,
            sum(2) + tail.2,
            nearest.max(tail.3),
        )
    }

    /// 1/√r² by the `rsqrt14` estimate (2⁻¹⁴) refined by Newton steps y ← y (3 − r² y²)/2: two
    /// reach f64 round-off, one (`PRECISE = false`) 4e-9. Zero where r² = 0 (the target itself),
    /// whose estimate is infinite.
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn avx512_inverse_distance<const PRECISE: bool>(r2: __m512d) -> __m512d {
        let h = _mm512_mul_pd(_mm512_set1_pd(0.5), r2);
        let three_halves = _mm512_set1_pd(1.5);
        let newton =
            |y: __m512d| _mm512_mul_pd(y, _mm512_fnmadd_pd(h, _mm512_mul_pd(y, y), three_halves));
        let mut inv = newton(_mm512_rsqrt14_pd(r2));
        if PRECISE {
            inv = newton(inv);
        }
        _mm512_maskz_mov_pd(
            _mm512_cmp_pd_mask::<_CMP_GT_OQ>(r2, _mm512_setzero_pd()),
            inv,
        )
    }

    /// Adds the pairs (i, j), i in tile `ti`, j in tile `tj` (j > i when they are the same tile),
    /// to both particles' sums in `acc`: Σ dx/r³ in acc[..n], Σ dy/r³ in acc[n..2n], and with
    /// STATS Σ 1/r and max 1/r in acc[2n..3n] and acc[3n..4n].
    ///
    /// # Safety
    /// The CPU must support AVX-512F; `acc` must hold 2n values, 4n with STATS.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn avx512_tile<const STATS: bool>(
        x: &[f64],
        y: &[f64],
        ti: usize,
        tj: usize,
        acc: &mut [f64],
    ) {
        let n = x.len();
        debug_assert_eq!(acc.len(), if STATS { 4 * n } else { 2 * n });
        let (i0, i1) = (ti * super::TILE, ((ti + 1) * super::TILE).min(n));
        let j1 = ((tj + 1) * super::TILE).min(n);
        let zero = _mm512_setzero_pd();
        let base = acc.as_mut_ptr();
        // SAFETY: `acc` holds 2n values, 4n with STATS.
        let (ax_ptr, ay_ptr) = unsafe { (base, base.add(n)) };
        let (phi_ptr, near_ptr) = if STATS {
            // SAFETY: as above.
            unsafe { (base.add(2 * n), base.add(3 * n)) }
        } else {
            (base, base)
        };
        for i in i0..i1 {
            let (vxi, vyi) = (_mm512_set1_pd(x[i]), _mm512_set1_pd(y[i]));
            // Per chain k: Σ dx/r³, Σ dy/r³, Σ 1/r, max 1/r.
            let mut sums = [[zero; 4]; 2];
            let mut j = if ti == tj { i + 1 } else { tj * super::TILE };
            // One block of up to 8 sources at j; masked lanes hold the target's own position
            // and contribute zero.
            let mut block = |j: usize, mask: __mmask8, k: usize| {
                // SAFETY: the mask keeps every access within [j, j + 8) ∩ [0, n).
                unsafe {
                    let xj = _mm512_mask_loadu_pd(vxi, mask, x.as_ptr().add(j));
                    let yj = _mm512_mask_loadu_pd(vyi, mask, y.as_ptr().add(j));
                    let dx = _mm512_sub_pd(vxi, xj);
                    let dy = _mm512_sub_pd(vyi, yj);
                    let r2 = _mm512_fmadd_pd(dx, dx, _mm512_mul_pd(dy, dy));
                    let inv = avx512_inverse_distance::<true>(r2);
                    let inv3 = _mm512_mul_pd(_mm512_mul_pd(inv, inv), inv);
                    let fx = _mm512_mul_pd(dx, inv3);
                    let fy = _mm512_mul_pd(dy, inv3);
                    let s = &mut sums[k];
                    s[0] = _mm512_add_pd(s[0], fx);
                    s[1] = _mm512_add_pd(s[1], fy);
                    let jx = _mm512_mask_loadu_pd(zero, mask, ax_ptr.add(j));
                    _mm512_mask_storeu_pd(ax_ptr.add(j), mask, _mm512_sub_pd(jx, fx));
                    let jy = _mm512_mask_loadu_pd(zero, mask, ay_ptr.add(j));
                    _mm512_mask_storeu_pd(ay_ptr.add(j), mask, _mm512_sub_pd(jy, fy));
                    if STATS {
                        s[2] = _mm512_add_pd(s[2], inv);
                        s[3] = _mm512_max_pd(s[3], inv);
                        let jphi = _mm512_mask_loadu_pd(zero, mask, phi_ptr.add(j));
                        _mm512_mask_storeu_pd(phi_ptr.add(j), mask, _mm512_add_pd(jphi, inv));
                        let jnear = _mm512_mask_loadu_pd(zero, mask, near_ptr.add(j));
                        _mm512_mask_storeu_pd(near_ptr.add(j), mask, _mm512_max_pd(jnear, inv));
                    }
                }
            };
            // Two blocks per iteration give the out-of-order core two independent chains.
            while j + 16 <= j1 {
                block(j, 0xFF, 0);
                block(j + 8, 0xFF, 1);
                j += 16;
            }
            while j < j1 {
                let count = (j1 - j).min(8);
                block(j, ((1u16 << count) - 1) as __mmask8, 0);
                j += 8;
            }
            // SAFETY: i < n; every access to the accumulators goes through these pointers.
            unsafe {
                let total = |q: usize| _mm512_reduce_add_pd(_mm512_add_pd(sums[0][q], sums[1][q]));
                *ax_ptr.add(i) += total(0);
                *ay_ptr.add(i) += total(1);
                if STATS {
                    *phi_ptr.add(i) += total(2);
                    let near = near_ptr.add(i);
                    *near =
                        (*near).max(_mm512_reduce_max_pd(_mm512_max_pd(sums[0][3], sums[1][3])));
                }
            }
        }
    }

    /// # Safety
    /// The CPU must support AVX-512F.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn avx512_sums<const STATS: bool, const PRECISE: bool>(
        xi: f64,
        yi: f64,
        x: &[f64],
        y: &[f64],
    ) -> Sums {
        let n = x.len();
        let (vxi, vyi) = (_mm512_set1_pd(xi), _mm512_set1_pd(yi));
        let zero = _mm512_setzero_pd();
        // Two sets of accumulators hide the latency of the dependent adds.
        let mut acc = [[zero; 4]; 2];
        let step = |acc: &mut [__m512d; 4], xj: __m512d, yj: __m512d| {
            let dx = _mm512_sub_pd(vxi, xj);
            let dy = _mm512_sub_pd(vyi, yj);
            let r2 = _mm512_fmadd_pd(dx, dx, _mm512_mul_pd(dy, dy));
            let inv = avx512_inverse_distance::<PRECISE>(r2);
            let inv3 = _mm512_mul_pd(_mm512_mul_pd(inv, inv), inv);
            acc[0] = _mm512_fmadd_pd(dx, inv3, acc[0]);
            acc[1] = _mm512_fmadd_pd(dy, inv3, acc[1]);
            if STATS {
                acc[2] = _mm512_add_pd(acc[2], inv);
                acc[3] = _mm512_max_pd(acc[3], inv);
            }
        };
        let pairs = n / 16;
        for c in 0..pairs {
            let base = 16 * c;
            // SAFETY: base + 16 <= n, and x, y have length n.
            let (x0, y0, x1, y1) = unsafe {
                (
                    _mm512_loadu_pd(x.as_ptr().add(base)),
                    _mm512_loadu_pd(y.as_ptr().add(base)),
                    _mm512_loadu_pd(x.as_ptr().add(base + 8)),
                    _mm512_loadu_pd(y.as_ptr().add(base + 8)),
                )
            };
            step(&mut acc[0], x0, y0);
            step(&mut acc[1], x1, y1);
        }
        let done = 16 * pairs;
        let rest = n - done;
        if rest > 0 {
            // The last partial blocks, with the missing lanes masked off (they load nothing and
            // are set to the target's own position, which contributes zero).
            for (k, block) in [0usize, 8].iter().enumerate() {
                if rest <= *block {
                    break;
                }
                let count = (rest - block).min(8);
                let mask: __mmask8 = ((1u16 << count) - 1) as __mmask8;
                // SAFETY: the mask keeps every load within x[done + block .. done + block + count].
                let (xj, yj) = unsafe {
                    (
                        _mm512_mask_loadu_pd(vxi, mask, x.as_ptr().add(done + block)),
                        _mm512_mask_loadu_pd(vyi, mask, y.as_ptr().add(done + block)),
                    )
                };
                step(&mut acc[k], xj, yj);
            }
        }
        let total = |i: usize| _mm512_reduce_add_pd(_mm512_add_pd(acc[0][i], acc[1][i]));
        let nearest = _mm512_reduce_max_pd(_mm512_max_pd(acc[0][3], acc[1][3]));
        (total(0), total(1), total(2), nearest)
    }
}

#[cfg(test)]
mod tests {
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
                    let phi_scale = exact.2.max(f64::MIN_POSITIVE);
                    assert!(
                        (fast.0 - exact.0).abs() <= 1e-13 * scale,
                        "{kernel:?} n={n}"
                    );
                    assert!(
                        (fast.1 - exact.1).abs() <= 1e-13 * scale,
                        "{kernel:?} n={n}"
                    );
                    assert!(
                        (fast.2 - exact.2).abs() <= 1e-13 * phi_scale,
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
                    assert!((sums.x[i] - exact.0).abs() <= 1e-13 * scale, "n={n} i={i}");
                    assert!((sums.y[i] - exact.1).abs() <= 1e-13 * scale, "n={n} i={i}");
                    if stats {
                        assert!((sums.potential[i] - exact.2).abs() <= 1e-13 * exact.2);
                        assert!((sums.nearest_inverse[i] - exact.3).abs() <= 1e-13 * exact.3);
                    } else {
                        assert_eq!((sums.potential[i], sums.nearest_inverse[i]), (0.0, 0.0));
                    }
                }
            }
        }
    }

    #[test]
    fn the_target_itself_contributes_nothing() {
        for kernel in Kernel::available() {
            assert_eq!(kernel.sums(0.3, 0.4, &[0.3], &[0.4]), (0.0, 0.0, 0.0, 0.0));
            let (ax, ay, phi, nearest) = kernel.sums(0.0, 0.0, &[0.0, 2.0, 5.0], &[0.0, 0.0, 0.0]);
            assert!((ax + 0.25 + 0.04).abs() < 1e-15 && ay == 0.0);
            assert!((phi - 0.7).abs() < 1e-15 && (nearest - 0.5).abs() < 1e-15);
        }
    }
}
