//! The closest particles of a state: a pair on one point, and a particle's nearest partner.

use crate::physics::pairs::sort_by_code;
use crate::physics::vectors::Positions;
use rayon::prelude::*;

/// A pair of particles at exactly the same position, if any: the first particle whose position
/// an earlier one holds, and that earlier one. The pair kernels skip r = 0 (the target itself),
/// so such a pair would silently act as one particle; this check, run after every step, finds
/// it in one pass over the particles: by a table of the points seen, or from many particles on,
/// on every thread, by sorting their hashes.
pub(super) fn coincident_pair<const D: usize>(pos: &Positions<D>) -> Option<(usize, usize)> {
    if pos.len() < PARALLEL_FROM {
        first_repeat_in_table(pos, mix)
    } else {
        first_repeat_sorted(pos, mix)
    }
}

/// From this many particles the check runs on every thread. Below, the single pass takes less
/// than the threads' start and the sort: 7.3 µs against 100 µs at n = 3000, 0.85 ms against
/// 1.8 ms at n = 10⁵ (two threads); at n = 10⁶, 25–31 ms against 19–33 ms.
const PARALLEL_FROM: usize = 500_000;

/// The bits of particle `i`'s coordinates, with −0.0 read as 0.0: the same point, at which the
/// pair kernels find r = 0 as well.
fn key<const D: usize>(pos: &Positions<D>, i: usize) -> [u64; D] {
    std::array::from_fn(|k| (pos.component(k)[i] + 0.0).to_bits())
}

/// A hash of a key, which needs no protection against chosen collisions: each word is mixed in
/// by a rotation and a multiply with an odd constant (Fibonacci hashing), and the high bits,
/// which the multiplies mix best, are folded into the low ones.
fn mix<const D: usize>(key: [u64; D]) -> u64 {
    let folded = key.iter().fold(0u64, |h, &word| {
        (h.rotate_left(26) ^ word).wrapping_mul(0x9e37_79b9_7f4a_7c15)
    });
    folded ^ (folded >> 29)
}

/// The first (earlier, later) pair of particles on one point, in increasing index of the later,
/// with the points hashed by `hash`, in one pass on one thread: each particle looks for its
/// point in an open-addressing table of the first particle on each point seen so far, and
/// enters it there if it is new. With at least twice as many slots as particles, at most half
/// of them are taken, so a look-up probes a few neighbouring slots, and the table (4 bytes a
/// slot, 4 MiB at the most particles it serves) stays in the cache.
fn first_repeat_in_table<const D: usize>(
    pos: &Positions<D>,
    hash: impl Fn([u64; D]) -> u64,
) -> Option<(usize, usize)> {
    let n = pos.len();
    let slots = (2 * n).next_power_of_two().max(2);
    let mask = slots - 1;
    // 1 + the index of the first particle on a point; 0 marks an empty slot.
    let mut table = vec![0u32; slots];
    for later in 0..n {
        let point = key(pos, later);
        let mut slot = hash(point) as usize & mask;
        loop {
            match table[slot] {
                0 => {
                    // n < PARALLEL_FROM, far below 2³², when the run loop calls this.
                    table[slot] = (later + 1) as u32;
                    break;
                }
                held => {
                    let earlier = held as usize - 1;
                    if key(pos, earlier) == point {
                        return Some((earlier, later));
                    }
                    slot = (slot + 1) & mask;
                }
            }
        }
    }
    None
}

/// [`first_repeat_in_table`]'s answer on every thread. Equal points have equal hashes, so after
/// sorting the (hash, index) pairs every point's copies lie in one run of equal hashes, in
/// increasing index; a run's first repeat is found by comparing its members' keys, and the
/// first repeat overall is the one with the least later index among the runs'. The sort and the
/// runs split among the threads, and the answer is the same for any thread count.
fn first_repeat_sorted<const D: usize>(
    pos: &Positions<D>,
    hash: impl Fn([u64; D]) -> u64 + Sync,
) -> Option<(usize, usize)> {
    let hashes: Vec<u64> = (0..pos.len())
        .into_par_iter()
        .map(|i| hash(key(pos, i)))
        .collect();
    let sorted = sort_by_code(&hashes, u64::BITS);
    sorted
        .par_chunk_by(|a, b| a.0 == b.0)
        .filter(|run| run.len() > 1)
        .filter_map(|run| {
            run.iter().enumerate().find_map(|(at, &(_, later))| {
                let point = key(pos, later);
                run[..at]
                    .iter()
                    .find(|&&(_, earlier)| key(pos, earlier) == point)
                    .map(|&(_, earlier)| (earlier, later))
            })
        })
        .min_by_key(|&(_, later)| later)
}

/// The particle nearest to particle `i`.
pub(super) fn closest_partner<const D: usize>(pos: &Positions<D>, i: usize) -> usize {
    let p = pos.get(i);
    (0..pos.len())
        .filter(|&j| j != i)
        .min_by(|&a, &b| (pos.get(a) - p).norm().total_cmp(&(pos.get(b) - p).norm()))
        .unwrap_or(i)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::Vec2;

    /// n distinct points of the unit square (a Weyl sequence), then `pairs` copied onto others.
    fn points_with(n: usize, pairs: &[(usize, usize)]) -> Positions {
        let mut points: Vec<Vec2> = (0..n)
            .map(|k| {
                let t = k as f64;
                Vec2::new((t * 0.618_033_988_7).fract(), (t * 0.414_213_562_3).fract())
            })
            .collect();
        for &(from, to) in pairs {
            points[to] = points[from];
        }
        Positions::new(&points)
    }

    /// The first repeat by its definition: the least later index whose point an earlier one
    /// holds, with the first of those earlier ones.
    fn first_repeat_by_definition(pos: &Positions) -> Option<(usize, usize)> {
        (0..pos.len()).find_map(|later| {
            (0..later)
                .find(|&earlier| pos.get(earlier) == pos.get(later))
                .map(|earlier| (earlier, later))
        })
    }

    #[test]
    fn the_check_finds_the_first_repeat_in_index_order() {
        let n = PARALLEL_FROM + 50_000;
        assert_eq!(coincident_pair(&points_with(n, &[])), None);
        // Two copies: the later one's index decides which pair is first, not the earlier's.
        let pos = points_with(n, &[(100_000, 140_000), (7, 120_000), (5, n - 1)]);
        assert_eq!(coincident_pair(&pos), Some((7, 120_000)));
        let one_thread = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        assert_eq!(
            one_thread.install(|| coincident_pair(&pos)),
            Some((7, 120_000))
        );
        let small = points_with(1000, &[(3, 900), (10, 500)]);
        assert_eq!(coincident_pair(&small), Some((10, 500)));
        assert_eq!(first_repeat_by_definition(&small), Some((10, 500)));
        // Three on one point: the second names the first.
        let triple = points_with(1000, &[(40, 300), (40, 200)]);
        assert_eq!(coincident_pair(&triple), Some((40, 200)));
    }

    #[test]
    fn points_whose_hashes_collide_are_told_apart_by_their_coordinates() {
        // Every point hashed alike: one run (one probe sequence) holds them all, and only the
        // coordinates decide.
        let pos = points_with(500, &[(17, 450), (2, 460), (450, 470)]);
        let all_alike = |_: [u64; 2]| 0;
        let four_values = |key: [u64; 2]| mix(key) % 4;
        type Hash<'a> = &'a (dyn Fn([u64; 2]) -> u64 + Sync);
        type Pass = fn(&Positions, Hash) -> Option<(usize, usize)>;
        let passes: [Pass; 2] = [
            |pos, hash| first_repeat_in_table(pos, hash),
            |pos, hash| first_repeat_sorted(pos, hash),
        ];
        for first_repeat in passes {
            assert_eq!(first_repeat(&pos, &all_alike), Some((17, 450)));
            assert_eq!(first_repeat(&points_with(500, &[]), &all_alike), None);
            assert_eq!(first_repeat(&pos, &four_values), Some((17, 450)));
        }
    }

    proptest::proptest! {
        #[test]
        fn both_passes_agree_with_the_definition(
            n in 2usize..400,
            copies in proptest::collection::vec((0usize..400, 0usize..400), 0..6),
        ) {
            let copies: Vec<(usize, usize)> =
                copies.into_iter().map(|(from, to)| (from % n, to % n)).collect();
            let pos = points_with(n, &copies);
            let expected = first_repeat_by_definition(&pos);
            let three_values = |key: [u64; 2]| mix(key) % 3;
            proptest::prop_assert_eq!(first_repeat_in_table(&pos, mix), expected);
            proptest::prop_assert_eq!(first_repeat_sorted(&pos, mix), expected);
            proptest::prop_assert_eq!(first_repeat_in_table(&pos, three_values), expected);
            proptest::prop_assert_eq!(first_repeat_sorted(&pos, three_values), expected);
        }
    }

    #[test]
    fn minus_zero_and_zero_are_one_point() {
        let mut points = [
            Vec2::new(0.5, 0.0),
            Vec2::new(0.25, 0.5),
            Vec2::new(0.5, -0.0),
        ];
        assert_eq!(coincident_pair(&Positions::new(&points)), Some((0, 2)));
        points[2] = Vec2::new(0.5, f64::MIN_POSITIVE);
        assert_eq!(coincident_pair(&Positions::new(&points)), None);
    }
}
