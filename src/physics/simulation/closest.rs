//! The closest particles of a state: a pair on one point, and a particle's nearest partner.

use crate::physics::vectors::Positions;
use rayon::prelude::*;
use std::collections::HashMap;
use std::hash::{BuildHasher, BuildHasherDefault, Hasher};

/// A hasher for the bit patterns of coordinates, which need no protection against chosen
/// collisions: the check runs every step (on one thread below `PARALLEL_FROM` particles), where
/// the standard SipHash cost about 2 % of a run at n = 3000. Each word is mixed in by a multiply
/// with an odd constant (Fibonacci hashing) and a rotation.
#[derive(Default)]
struct BitsHasher(u64);

impl Hasher for BitsHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }

    fn write_u64(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(26) ^ word).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }

    fn finish(&self) -> u64 {
        self.0 ^ (self.0 >> 29)
    }
}

/// A pair of particles at exactly the same position, if any: the first particle whose position
/// an earlier one holds, and that earlier one. The pair kernels skip r = 0 (the target itself),
/// so such a pair would silently act as one particle; this O(n) check finds it.
pub(super) fn coincident_pair<const D: usize>(pos: &Positions<D>) -> Option<(usize, usize)> {
    let n = pos.len();
    let key = |i: usize| -> [u64; D] { std::array::from_fn(|k| pos.component(k)[i].to_bits()) };
    if n < PARALLEL_FROM {
        return first_repeat((0..n).map(|i| (i, key(i))), n);
    }
    // Equal positions have equal hashes, so the particles split by their hash into parts that
    // the threads check apart; the first repeat over all parts is the one a single pass finds.
    let build = BuildHasherDefault::<BitsHasher>::default();
    let part_of: Vec<u8> = (0..n)
        .into_par_iter()
        .map(|i| ((build.hash_one(key(i)) >> 32) % PARTS) as u8)
        .collect();
    (0..PARTS as u8)
        .into_par_iter()
        .filter_map(|part| {
            let members = (0..n).filter(|&i| part_of[i] == part);
            first_repeat(members.map(|i| (i, key(i))), n / PARTS as usize)
        })
        .min_by_key(|&(_, i)| i)
}

/// From this many particles the check runs on every thread: below, a single pass takes less
/// than the threads' start.
const PARALLEL_FROM: usize = 50_000;

/// The parts of the parallel check, a few per thread so that they balance.
const PARTS: u64 = 8;

/// The first (earlier, later) pair of equal keys among `keyed`, taken in increasing index.
fn first_repeat<K: std::hash::Hash + Eq>(
    keyed: impl Iterator<Item = (usize, K)>,
    capacity: usize,
) -> Option<(usize, usize)> {
    let mut seen =
        HashMap::with_capacity_and_hasher(capacity, BuildHasherDefault::<BitsHasher>::default());
    for (i, key) in keyed {
        if let Some(&j) = seen.get(&key) {
            return Some((j, i));
        }
        seen.insert(key, i);
    }
    None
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

    #[test]
    fn the_parallel_check_finds_the_first_repeat_a_single_pass_finds() {
        let n = 3 * PARALLEL_FROM;
        assert_eq!(coincident_pair(&points_with(n, &[])), None);
        // Two copies: the later one's index decides which pair is first, not the earlier's.
        let pos = points_with(n, &[(100_000, 140_000), (7, 120_000), (5, 149_999)]);
        assert_eq!(coincident_pair(&pos), Some((7, 120_000)));
        let serial = first_repeat(
            (0..n).map(|i| (i, [pos.x[i].to_bits(), pos.y[i].to_bits()])),
            n,
        );
        assert_eq!(serial, Some((7, 120_000)));
        // Below the threshold the single pass answers alike.
        let small = points_with(1000, &[(3, 900), (10, 500)]);
        assert_eq!(coincident_pair(&small), Some((10, 500)));
    }
}
