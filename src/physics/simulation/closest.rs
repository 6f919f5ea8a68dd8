//! The closest particles of a state: a pair on one point, and a particle's nearest partner.

use crate::physics::vectors::Positions;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// A hasher for the bit patterns of coordinates, which need no protection against chosen
/// collisions: the check runs every step on the main thread, where the standard SipHash cost
/// about 2 % of a run at n = 3000. Each word is mixed in by a multiply with an odd constant
/// (Fibonacci hashing) and a rotation.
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

/// A pair of particles at exactly the same position, if any. The pair kernels skip r = 0 (the
/// target itself), so such a pair would silently act as one particle; this O(n) check finds it.
pub(super) fn coincident_pair<const D: usize>(pos: &Positions<D>) -> Option<(usize, usize)> {
    let mut seen =
        HashMap::with_capacity_and_hasher(pos.len(), BuildHasherDefault::<BitsHasher>::default());
    for i in 0..pos.len() {
        let key: [u64; D] = std::array::from_fn(|k| pos.component(k)[i].to_bits());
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
