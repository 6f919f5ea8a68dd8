//! The active set's part of the dynamics: the sliding velocity of the particles the wall holds,
//! putting them back on ∂Ω, and how hard F pushes each of them into it.

use crate::physics::geometry::Walls;
use crate::physics::vectors::{Forces, Positions};
use rayon::prelude::*;

/// The velocity of every particle under the current active set: F, or F without its normal part
/// for the particles the wall holds.
pub fn velocities<const D: usize>(
    domain: &dyn Walls<D>,
    pos: &Positions<D>,
    force: &Forces<D>,
    held: &[bool],
    out: &mut Forces<D>,
) {
    out.par_set(|i| {
        let mut v = force.get(i);
        if held[i] {
            let normal = domain.nearest(pos.get(i)).normal;
            v -= v.dot(&normal) * normal;
        }
        v
    });
}

/// Puts every held particle back onto ∂Ω, its nearest point.
pub fn project_held<const D: usize>(domain: &dyn Walls<D>, pos: &mut Positions<D>, held: &[bool]) {
    pos.par_update(|i, p| {
        if held[i] {
            (domain.nearest(p).point, 1)
        } else {
            (p, 0)
        }
    });
}

/// F·ν of every held particle at `pos` into `pushes` (+∞ for the free ones); returns the
/// smallest (+∞ when none is held).
pub fn pushes_into<const D: usize>(
    domain: &dyn Walls<D>,
    pos: &Positions<D>,
    force: &Forces<D>,
    held: &[bool],
    pushes: &mut [f64],
) -> f64 {
    pushes
        .par_iter_mut()
        .enumerate()
        .map(|(i, push)| {
            *push = if held[i] {
                force.get(i).dot(&domain.nearest(pos.get(i)).normal)
            } else {
                f64::INFINITY
            };
            *push
        })
        .reduce(|| f64::INFINITY, f64::min)
}
