//! The closest particles of a state: a pair on one point, and a particle's nearest partner.

use crate::physics::vectors::Positions;

/// A pair of particles at exactly the same position, if any. The pair kernels skip r = 0 (the
/// target itself), so such a pair would silently act as one particle; this O(n) check finds it.
pub(super) fn coincident_pair<const D: usize>(pos: &Positions<D>) -> Option<(usize, usize)> {
    let mut seen = std::collections::HashMap::with_capacity(pos.len());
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
