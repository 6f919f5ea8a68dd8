//! The active set's part of the dynamics: the sliding velocity of the particles the wall holds,
//! putting them back on ∂Ω, and how hard F pushes each of them into it.

use crate::physics::geometry::{BoundaryQuery, Domain};
use crate::physics::vectors::{Forces, Positions, Vec2};
use rayon::prelude::*;

/// The velocity of every particle under the current active set: F, or F without its normal part
/// for the particles the wall holds.
pub fn velocities(
    domain: &Domain,
    pos: &Positions,
    force: &Forces,
    held: &[bool],
    out: &mut Forces,
) {
    out.x
        .par_iter_mut()
        .zip(out.y.par_iter_mut())
        .enumerate()
        .for_each(|(i, (x, y))| {
            let mut v = force.get(i);
            if held[i] {
                let normal = domain.nearest(pos.get(i)).normal;
                v -= v.dot(&normal) * normal;
            }
            *x = v.x;
            *y = v.y;
        });
}

/// Puts every held particle back onto ∂Ω, its nearest point.
pub fn project_held(domain: &Domain, pos: &mut Positions, held: &[bool]) {
    pos.x
        .par_iter_mut()
        .zip(pos.y.par_iter_mut())
        .zip(held.par_iter())
        .filter(|(_, &h)| h)
        .for_each(|((x, y), _)| {
            let p = domain.nearest(Vec2::new(*x, *y)).point;
            *x = p.x;
            *y = p.y;
        });
}

/// F·ν of every held particle at `pos` into `pushes` (+∞ for the free ones); returns the
/// smallest (+∞ when none is held).
pub fn pushes_into(
    domain: &Domain,
    pos: &Positions,
    force: &Forces,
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
