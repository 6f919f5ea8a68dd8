//! The Morton (Z-order) curve: particles sorted by interleaving the bits of their quantised
//! coordinates, so that every node of a quadtree (in space, an octree) is a contiguous range of
//! the sorted order.

use rayon::prelude::*;

/// Deepest level of a quadtree: 31 bits per axis in the Morton code.
pub const MAX_LEVEL: u32 = 31;

/// Deepest level of a tree in dimension D: 31 bits per axis in the plane, 21 in space (63 bits
/// of the code either way).
pub const fn max_level<const D: usize>() -> u32 {
    63 / D as u32
}

/// Spreads the low 32 bits of v to the even bits of a u64.
fn spread_bits(v: u64) -> u64 {
    let mut v = v & 0xFFFF_FFFF;
    v = (v | (v << 16)) & 0x0000_FFFF_0000_FFFF;
    v = (v | (v << 8)) & 0x00FF_00FF_00FF_00FF;
    v = (v | (v << 4)) & 0x0F0F_0F0F_0F0F_0F0F;
    v = (v | (v << 2)) & 0x3333_3333_3333_3333;
    v = (v | (v << 1)) & 0x5555_5555_5555_5555;
    v
}

/// The even bits of v gathered into the low 32 bits: the inverse of [`spread_bits`], which
/// gives a quadtree cell's column from its Morton code (and its row from the code shifted by
/// one).
pub fn compact_bits(v: u64) -> u64 {
    let mut v = v & 0x5555_5555_5555_5555;
    v = (v | (v >> 1)) & 0x3333_3333_3333_3333;
    v = (v | (v >> 2)) & 0x0F0F_0F0F_0F0F_0F0F;
    v = (v | (v >> 4)) & 0x00FF_00FF_00FF_00FF;
    v = (v | (v >> 8)) & 0x0000_FFFF_0000_FFFF;
    (v | (v >> 16)) & 0xFFFF_FFFF
}

/// Spreads the low 21 bits of v to every third bit of a u64.
fn spread_bits_by_three(v: u64) -> u64 {
    let mut v = v & 0x1F_FFFF;
    v = (v | (v << 32)) & 0x001F_0000_0000_FFFF;
    v = (v | (v << 16)) & 0x001F_0000_FF00_00FF;
    v = (v | (v << 8)) & 0x100F_00F0_0F00_F00F;
    v = (v | (v << 4)) & 0x10C3_0C30_C30C_30C3;
    v = (v | (v << 2)) & 0x1249_2492_4924_9249;
    v
}

/// Points in Morton order: sorted position k is point `order[k]`, with Morton code `codes[k]`
/// and coordinates (`x[k]`, `y[k]`, and in space `z[k]`).
pub struct MortonOrder {
    /// The codes, ascending.
    pub codes: Vec<u64>,
    /// The original index of each sorted position.
    pub order: Vec<usize>,
    /// The x coordinates in sorted order.
    pub x: Vec<f64>,
    /// The y coordinates in sorted order.
    pub y: Vec<f64>,
    /// The z coordinates in sorted order, in space; empty in the plane.
    pub z: Vec<f64>,
    /// The least coordinate on each axis (zero beyond the dimension): the corner of the
    /// square (cube) the codes quantise.
    pub corner: [f64; 3],
    /// The side of that square (cube): a cell of level L has side `side / 2^L`.
    pub side: f64,
}

/// The points of the plane sorted along the Morton curve.
pub fn morton_order(x: &[f64], y: &[f64]) -> MortonOrder {
    morton_sorted([x, y])
}

/// The points sorted along the Morton curve. The codes quantise the points' bounding square (in
/// space, cube) to 2^[`max_level`] cells per side; ties are broken by the index, so the order is
/// the same for any thread count.
pub fn morton_sorted<const D: usize>(coordinates: [&[f64]; D]) -> MortonOrder {
    let n = coordinates[0].len();
    // The least and the greatest coordinate do not depend on the order they are taken in, so
    // the threads may split the scan.
    let bounds = coordinates.map(|c| {
        c.par_iter()
            .fold(
                || (f64::INFINITY, f64::NEG_INFINITY),
                |(lo, hi), &v| (lo.min(v), hi.max(v)),
            )
            .reduce(
                || (f64::INFINITY, f64::NEG_INFINITY),
                |(lo, hi), (l, h)| (lo.min(l), hi.max(h)),
            )
    });
    let side = bounds.iter().map(|(lo, hi)| hi - lo).fold(0.0, f64::max);
    let cells = (1u64 << max_level::<D>()) as f64;
    let scale = if side > 0.0 { cells / side } else { 0.0 };
    let quantise = |v: f64, low: f64| ((v - low) * scale).clamp(0.0, cells - 1.0) as u64;
    let spread = if D == 3 {
        spread_bits_by_three
    } else {
        spread_bits
    };
    let codes: Vec<u64> = (0..n)
        .into_par_iter()
        .map(|i| {
            (0..D).fold(0u64, |code, k| {
                code | (spread(quantise(coordinates[k][i], bounds[k].0)) << k)
            })
        })
        .collect();
    let keyed = sort_by_code(&codes, D as u32 * max_level::<D>());
    let (codes, order): (Vec<u64>, Vec<usize>) = keyed.into_par_iter().unzip();
    let sorted = |k: usize| -> Vec<f64> {
        if k < D {
            order.par_iter().map(|&i| coordinates[k][i]).collect()
        } else {
            Vec::new()
        }
    };
    let mut corner = [0.0; 3];
    for (k, (low, _)) in bounds.iter().enumerate() {
        corner[k] = *low;
    }
    MortonOrder {
        x: sorted(0),
        y: sorted(1),
        z: sorted(2),
        codes,
        order,
        corner,
        side,
    }
}

/// Points per bucket of [`sort_by_code`], about: few enough that sorting a bucket is a short
/// insertion sort.
const POINTS_PER_BUCKET: usize = 16;

/// Most buckets of [`sort_by_code`]: their counts stay in the cache.
const MOST_BUCKET_BITS: u32 = 16;

/// Points beyond which a bucket of [`sort_by_code`] (points clustered in one coarse cell) is
/// sorted on every thread.
const CROWDED_BUCKET: usize = 1 << 14;

/// One thread's share of the points in [`sort_by_code`]: its (code, index) pairs grouped by
/// bucket, and where each bucket's group starts (`starts[b]..starts[b + 1]`).
struct Share {
    grouped: Vec<(u64, usize)>,
    starts: Vec<usize>,
}

/// Every (code, index) pair of `codes` (each below 2^`bits`, `bits` ≤ 64), ascending. The
/// points are dealt into buckets by their codes' leading bits (their cell of a coarse level) by
/// a counting sort of each thread's share of the indices, the shares are joined bucket by
/// bucket, and each bucket is sorted on its own, all in parallel: one pass over the points where
/// a comparison sort takes about log₂ n. The pairs are distinct, so the result is the one order
/// however the work is split.
pub fn sort_by_code(codes: &[u64], bits: u32) -> Vec<(u64, usize)> {
    let n = codes.len();
    let bucket_bits = (n / POINTS_PER_BUCKET).max(1).ilog2().min(MOST_BUCKET_BITS);
    let buckets = 1usize << bucket_bits;
    // With one bucket the shift is the codes' whole width, which `>>` does not allow.
    let bucket = |code: u64| code.checked_shr(bits - bucket_bits).unwrap_or(0) as usize;
    let share = n.div_ceil(rayon::current_num_threads()).max(1);
    let shares: Vec<Share> = (0..n.div_ceil(share))
        .into_par_iter()
        .map(|part| {
            let indices = part * share..((part + 1) * share).min(n);
            let mut starts = vec![0; buckets + 1];
            for &code in &codes[indices.clone()] {
                starts[bucket(code) + 1] += 1;
            }
            for b in 0..buckets {
                starts[b + 1] += starts[b];
            }
            let mut next = starts.clone();
            let mut grouped = vec![(0, 0); indices.len()];
            for i in indices {
                let b = bucket(codes[i]);
                grouped[next[b]] = (codes[i], i);
                next[b] += 1;
            }
            Share { grouped, starts }
        })
        .collect();
    let mut keyed = vec![(0, 0); n];
    let mut rest = &mut keyed[..];
    let mut slices = Vec::with_capacity(buckets);
    for b in 0..buckets {
        let size = shares.iter().map(|s| s.starts[b + 1] - s.starts[b]).sum();
        let (slice, tail) = rest.split_at_mut(size);
        slices.push(slice);
        rest = tail;
    }
    slices.into_par_iter().enumerate().for_each(|(b, slice)| {
        let mut at = 0;
        for Share { grouped, starts } in &shares {
            let group = &grouped[starts[b]..starts[b + 1]];
            slice[at..at + group.len()].copy_from_slice(group);
            at += group.len();
        }
        if slice.len() > CROWDED_BUCKET {
            slice.par_sort_unstable();
        } else {
            slice.sort_unstable();
        }
    });
    keyed
}

/// The sorted position of every point: `ranks(order)[order[k]] == k`. The threads split the
/// points by their index, each scanning the whole order for its own, so that the writes, which
/// land all over the array, are shared without two threads writing one entry.
pub fn ranks(order: &[usize]) -> Vec<usize> {
    let n = order.len();
    let mut ranks = vec![0; n];
    let share = n.div_ceil(rayon::current_num_threads()).max(1);
    ranks
        .par_chunks_mut(share)
        .enumerate()
        .for_each(|(part, mine)| {
            let first = part * share;
            for (k, &i) in order.iter().enumerate() {
                if let Some(rank) = i.checked_sub(first).and_then(|at| mine.get_mut(at)) {
                    *rank = k;
                }
            }
        });
    ranks
}

/// The children of the quadtree node sorted[start..end] at `level`.
pub fn child_ranges(codes: &[u64], start: usize, end: usize, level: u32) -> Vec<(usize, usize)> {
    child_ranges_in::<2>(codes, start, end, level)
}

/// The children of the node sorted[start..end] at `level` of a tree in dimension D: the ranges
/// of its particles that share the next Morton digit (D bits), in order (within the node every
/// higher digit is equal, so the codes are sorted by this one).
pub fn child_ranges_in<const D: usize>(
    codes: &[u64],
    start: usize,
    end: usize,
    level: u32,
) -> Vec<(usize, usize)> {
    let shift = D as u32 * (max_level::<D>() - 1 - level);
    let digits = 1u64 << D;
    let mask = digits - 1;
    let mut children = Vec::with_capacity(digits as usize);
    let mut from = start;
    for d in 0..digits {
        let to = from + codes[from..end].partition_point(|&c| (c >> shift) & mask <= d);
        if to > from {
            children.push((from, to));
        }
        from = to;
    }
    children
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_bits_interleaves() {
        assert_eq!(spread_bits(0b1011), 0b1000101);
        assert_eq!(spread_bits(u32::MAX as u64), 0x5555_5555_5555_5555);
        assert_eq!(spread_bits_by_three(0b1011), 0b1_000_001_001);
        assert_eq!(spread_bits_by_three(0x1F_FFFF), 0x1249_2492_4924_9249);
        for v in [0, 1, 0b1011, 0xDEAD_BEEF, u32::MAX as u64] {
            assert_eq!(compact_bits(spread_bits(v)), v);
            assert_eq!(compact_bits(spread_bits(v) << 1), 0);
        }
    }

    #[test]
    fn the_bucketed_sort_sorts_every_pair() {
        // Codes crowded into one bucket, spread over many, and repeated, so that ties fall to
        // the index.
        for n in [0, 1, 5, 1000, 40_000] {
            let codes: Vec<u64> = (0..n as u64)
                .map(|i| match i % 3 {
                    0 => (i * 2_654_435_761) % (1 << 62),
                    1 => 12_345 + i % 7,
                    _ => (1 << 61) + i % 50,
                })
                .collect();
            let mut expected: Vec<(u64, usize)> = codes.iter().copied().zip(0..).collect();
            expected.sort_unstable();
            assert_eq!(sort_by_code(&codes, 62), expected, "n = {n}");
            // Codes of the whole width, as hashes are, with one bucket and with many.
            let wide: Vec<u64> = codes
                .iter()
                .map(|c| c.wrapping_mul(0x9e37_79b9_7f4a_7c15))
                .collect();
            let mut expected: Vec<(u64, usize)> = wide.iter().copied().zip(0..).collect();
            expected.sort_unstable();
            assert_eq!(sort_by_code(&wide, 64), expected, "n = {n}, 64 bits");
        }
    }

    #[test]
    fn ranks_invert_the_order() {
        let x: Vec<f64> = (0..1000).map(|i| ((i * 7919) % 1000) as f64).collect();
        let y: Vec<f64> = (0..1000).map(|i| ((i * 104_729) % 997) as f64).collect();
        let order = morton_order(&x, &y).order;
        let ranks = ranks(&order);
        assert!(order.iter().enumerate().all(|(k, &i)| ranks[i] == k));
    }

    #[test]
    fn the_octree_children_split_a_node_by_octant_in_order() {
        // The eight corners of a cube, listed out of order: one child each, in Morton order.
        let corners: Vec<[f64; 3]> = (0..8)
            .rev()
            .map(|c| [(c & 1) as f64, ((c >> 1) & 1) as f64, ((c >> 2) & 1) as f64])
            .collect();
        let column = |k: usize| corners.iter().map(|p| p[k]).collect::<Vec<f64>>();
        let (x, y, z) = (column(0), column(1), column(2));
        let sorted = morton_sorted([&x[..], &y[..], &z[..]]);
        assert_eq!(sorted.order, [7, 6, 5, 4, 3, 2, 1, 0]);
        let children = child_ranges_in::<3>(&sorted.codes, 0, 8, 0);
        assert_eq!(children, (0..8).map(|k| (k, k + 1)).collect::<Vec<_>>());
    }
}
