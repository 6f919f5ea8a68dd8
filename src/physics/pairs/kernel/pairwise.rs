//! The direct sum that visits each pair once and adds it to both particles (Newton's third law),
//! halving the square roots of the all-pairs sum: tiles of [`TILE`] particles, dealt to a fixed
//! number of accumulators so that the result does not depend on the thread count. The AVX-512
//! path of the direct summation.

use super::dispatch::Kernel;
#[cfg(target_arch = "x86_64")]
use super::tile::{sums_per_particle, FORCE_SCALE, INVERSE_SCALE};
use crate::physics::pairs::plan::PairPlan;
#[cfg(target_arch = "x86_64")]
use crate::physics::pairs::plan::PlannedTerm;
use crate::physics::pairs::sums::PairSums;
#[cfg(target_arch = "x86_64")]
use crate::physics::pairs::terms::with_terms;
use crate::physics::vectors::Positions;
use rayon::prelude::*;
#[cfg(target_arch = "x86_64")]
use std::ops::Range;

/// Particles per tile: a tile's accumulators (4 × 256 f64) stay in L1 while a row of the other
/// tile streams past.
pub(super) const TILE: usize = 256;

/// Tile pairs are dealt round-robin to this many accumulators, fixed whatever the thread count,
/// and the accumulators are added in order: the result is the same on any number of threads.
const CHUNKS: usize = 8;

/// The accumulators' memory, kept between evaluations: freshly allocated pages would be faulted
/// in and zeroed by the kernel on every call, which cost 8 % of a run at n = 3000.
static ACCUMULATORS: std::sync::Mutex<Vec<f64>> = std::sync::Mutex::new(Vec::new());

/// Frees the accumulators kept between evaluations, so that the next evaluation allocates its
/// whole working memory again (for measuring that memory).
pub fn release_accumulators() {
    if let Ok(mut pooled) = ACCUMULATORS.lock() {
        *pooled = Vec::new();
    }
}

/// The sums for every particle under the paper's law, each pair computed once, when `kernel` has
/// a pairwise version (AVX-512); `None` otherwise. `stats` adds Σ 1/r and max 1/r.
pub fn all_pairs(kernel: Kernel, x: &[f64], y: &[f64], stats: bool) -> Option<PairSums> {
    all_pairs_of(kernel, &PairPlan::paper(x.len()), x, y, stats)
}

/// [`all_pairs`] for any table of species, laws and strengths: tiles never straddle two species,
/// so every tile pair has one law and one strength.
pub fn all_pairs_of(
    kernel: Kernel,
    plan: &PairPlan,
    x: &[f64],
    y: &[f64],
    stats: bool,
) -> Option<PairSums> {
    assert_eq!(x.len(), y.len());
    if kernel != Kernel::Avx512 || !kernel.is_supported() {
        return None;
    }
    #[cfg(target_arch = "x86_64")]
    return Some(each_pair_once::<2>(
        plan,
        [x, y, x],
        stats,
        |term, targets, sources, same, acc| {
            // SAFETY: `supported` checked that the CPU has AVX-512F, and `acc` holds the
            // arrays the kernel writes.
            unsafe {
                if term.is_paper() {
                    if stats {
                        super::tile::avx512_tile::<true>(x, y, targets, sources, same, acc);
                    } else {
                        super::tile::avx512_tile::<false>(x, y, targets, sources, same, acc);
                    }
                } else {
                    with_terms!(term.terms, t => if stats {
                        super::tile::avx512_law_tile::<_, true>(
                            &t, term.strength, x, y, targets, sources, same, acc,
                        )
                    } else {
                        super::tile::avx512_law_tile::<_, false>(
                            &t, term.strength, x, y, targets, sources, same, acc,
                        )
                    });
                }
            }
        },
    ));
    #[cfg(not(target_arch = "x86_64"))]
    None
}

/// The paper's law in space (the Coulomb law 1/|x|, one species), each pair once, when `kernel`
/// has a pairwise version (AVX-512); `None` otherwise. `stats` adds Σ 1/r and max 1/r.
pub fn all_pairs_in_space(kernel: Kernel, pos: &Positions<3>, stats: bool) -> Option<PairSums<3>> {
    if kernel != Kernel::Avx512 || !kernel.is_supported() {
        return None;
    }
    let coordinates = [&pos.x[..], &pos.y[..], &pos.z[..]];
    #[cfg(target_arch = "x86_64")]
    return Some(each_pair_once::<3>(
        &PairPlan::paper(pos.len()),
        coordinates,
        stats,
        |_, targets, sources, same, acc| {
            // SAFETY: `supported` checked that the CPU has AVX-512F; the coordinates have one
            // length n, and `acc` holds the arrays the kernel writes.
            unsafe {
                if stats {
                    super::tile::avx512_space_tile::<true>(
                        coordinates,
                        targets,
                        sources,
                        same,
                        acc,
                    );
                } else {
                    super::tile::avx512_space_tile::<false>(
                        coordinates,
                        targets,
                        sources,
                        same,
                        acc,
                    );
                }
            }
        },
    ));
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (coordinates, stats);
        None
    }
}

/// The each-pair-once sum in D dimensions: the tile pairs of `plan` dealt to [`CHUNKS`]
/// accumulators, `tile` adding one pair of tiles (their term, target and source ranges,
/// whether they are one) to a chunk's accumulators, and the chunks summed particle by particle
/// in chunk order.
#[cfg(target_arch = "x86_64")]
fn each_pair_once<const D: usize>(
    plan: &PairPlan,
    coordinates: [&[f64]; 3],
    stats: bool,
    tile: impl Fn(&PlannedTerm, Range<usize>, Range<usize>, bool, &mut [f64]) + Sync,
) -> PairSums<D> {
    let n = coordinates[0].len();
    // Each tile with its species.
    let tiles: Vec<(Range<usize>, usize)> = plan
        .ranges
        .iter()
        .enumerate()
        .flat_map(|(species, range)| {
            range
                .clone()
                .step_by(TILE)
                .map(move |start| (start..(start + TILE).min(range.end), species))
        })
        .collect();
    let pairs: Vec<(usize, usize)> = (0..tiles.len())
        .flat_map(|i| (i..tiles.len()).map(move |j| (i, j)))
        .collect();
    // Per chunk: the D force sums, then with `stats` potential and nearest, n each.
    let width = sums_per_particle(D, stats) * n;
    let chunks = CHUNKS.min(pairs.len());
    // A concurrent evaluation (parallel comparison runs) gets memory of its own.
    let mut pooled = ACCUMULATORS.try_lock().ok();
    let mut own = Vec::new();
    let buffer = pooled.as_deref_mut().unwrap_or(&mut own);
    // Each chunk clears its own accumulators, in parallel: on the main thread the clearing
    // and the sums below kept one core idle for a few per cent of a run.
    buffer.resize(chunks * width, 0.0);
    buffer
        .par_chunks_mut(width)
        .enumerate()
        .for_each(|(chunk, acc)| {
            acc.fill(0.0);
            for &(a, b) in pairs.iter().skip(chunk).step_by(CHUNKS) {
                let ((targets, ta), (sources, tb)) = (tiles[a].clone(), tiles[b].clone());
                let term = plan.term(ta, tb);
                if term.strength != 0.0 {
                    tile(term, targets, sources, a == b, acc);
                }
            }
        });
    // Every particle's sums over the chunks in chunk order, particles in parallel: the same
    // additions in the same order on any number of threads. Dividing by the accumulators'
    // scales (powers of two) is exact.
    let buffer: &[f64] = buffer;
    let mut total = PairSums::zeros(n);
    let over_chunks = |sums: &mut [f64], offset: usize, add: fn(f64, f64) -> f64, scale: f64| {
        sums.par_iter_mut().enumerate().for_each(|(i, sum)| {
            for acc in buffer.chunks_exact(width) {
                *sum = add(*sum, acc[offset + i]);
            }
            *sum /= scale;
        });
    };
    over_chunks(&mut total.x, 0, |a, b| a + b, FORCE_SCALE);
    over_chunks(&mut total.y, n, |a, b| a + b, FORCE_SCALE);
    if D == 3 {
        over_chunks(&mut total.z, 2 * n, |a, b| a + b, FORCE_SCALE);
    }
    if stats {
        // The tiles add each pair's V to its target alone: twice those sums (half the scale,
        // exact) add up over the particles to Σ_i Σ_{j≠i} V, as the per-target sums do.
        over_chunks(
            &mut total.potential,
            D * n,
            |a, b| a + b,
            INVERSE_SCALE / 2.0,
        );
        over_chunks(
            &mut total.nearest_inverse,
            (D + 1) * n,
            f64::max,
            INVERSE_SCALE,
        );
    }
    total
}
