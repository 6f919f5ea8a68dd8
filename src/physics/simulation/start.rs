//! Whether the first step can follow the start at all: a particle thrown farther than the domain
//! is wide is refused, a closest pair moved by more than half its distance is reported.

use super::closest::closest_partner;
use super::error::{Advice, SimError};
use crate::physics::energy::Energy;
use crate::physics::geometry::Walls;
use crate::physics::num::Num;
use crate::physics::pairs::KernelChoice;
use crate::physics::setup::Setup;
use crate::physics::vectors::{Positions, Vector};

/// Relative motion of the closest pair in the first step, as a fraction of their distance,
/// beyond which the start is reported as unresolved: the explicit step then throws the pair
/// past each other or into the wall. The paper's scenes start far below it (circle case 2 at
/// n = 3000: 0.16 of it), short runs at small n often above it.
pub const START_MOTION_LIMIT: f64 = 0.5;

/// The size of the domain for [`check_start`]: the diagonal of its finite part, or of the
/// particles' box when that is larger (a channel's walls are finite only near their corners).
fn domain_size<W: Walls<D>, const D: usize>(setup: &Setup<W, D>, pos: &Positions<D>) -> f64 {
    let (lo, hi) = setup.domain.finite_bounding_box();
    let (mut plo, mut phi) = (
        Vector::<D>::repeat(f64::INFINITY),
        Vector::<D>::repeat(f64::NEG_INFINITY),
    );
    for p in pos.iter() {
        plo = plo.inf(&p);
        phi = phi.sup(&p);
    }
    (hi - lo).norm().max((phi - plo).norm())
}

/// What the first step does with the start `pos`, whose forces are `forces`: an error when it
/// throws a particle farther than the domain is wide (the run would show the projection, not
/// the dynamics), a warning when it moves the closest pair by more than
/// [`START_MOTION_LIMIT`] of their distance. Adaptive runs choose their own first step.
pub(super) fn judge_start<W: Walls<D>, const D: usize>(
    setup: &Setup<W, D>,
    pos: &Positions<D>,
    forces: &Positions<D>,
    closest: usize,
    distance: f64,
) -> Result<Option<String>, SimError> {
    if setup.run.method.chooses_its_steps() || pos.len() < 2 {
        return Ok(None);
    }
    let dt = setup.run.dt;
    let partner = closest_partner(pos, closest);
    let force_difference = (forces.get(closest) - forces.get(partner)).norm();
    let (particle, largest) =
        forces
            .iter()
            .map(|f| f.norm())
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (i, f)| if f > best.1 { (i, f) } else { best },
            );
    let size = domain_size(setup, pos);
    let resolving =
        (0.5 * START_MOTION_LIMIT * distance / force_difference).min(0.1 * size / largest);
    let advice = Advice::new(resolving, setup.run.t_end, setup.run.max_steps);
    if dt * largest > size {
        return Err(SimError::StartUnresolved {
            dt,
            particle,
            reach: dt * largest,
            size,
            first: closest,
            second: partner,
            distance,
            energy: {
                let interaction = &setup.energy.interaction;
                let term = interaction.term(
                    interaction.species_of(closest),
                    interaction.species_of(partner),
                );
                Energy::pair_prefactor(pos.len()) * term.strength * term.law.potential(distance)
            },
            advice,
        });
    }
    if dt * force_difference > START_MOTION_LIMIT * distance {
        return Ok(Some(format!(
            "the first step does not resolve the closest pair: particles {closest} and {partner} begin {distance:.3e} apart, and a step of Δt = {} moves them {:.3e} relative to each other; near them the run shows the scheme, not the flow; {advice}",
            Num(dt),
            dt * force_difference
        )));
    }
    Ok(None)
}

/// [`judge_start`] for a scene's initial data, before anything is recorded: `Err` for a start
/// whose energy is not finite or that the first step cannot resolve at all; a warning for one it
/// resolves poorly.
pub fn check_start<W: Walls<D>, const D: usize>(
    setup: &Setup<W, D>,
    initial: &[Vector<D>],
) -> Result<Option<String>, SimError> {
    let pos = Positions::new(initial);
    let mut forces = Positions::zeros(pos.len());
    let evaluation = setup
        .energy
        .evaluate_full(KernelChoice::Best, 0.0, &pos, &mut forces);
    if !evaluation.energy.is_finite() && pos.len() >= 2 {
        let first = evaluation.closest_particle;
        return Err(SimError::StartNotFinite {
            energy: evaluation.energy,
            first,
            second: closest_partner(&pos, first),
            distance: evaluation.closest_distance,
        });
    }
    judge_start(
        setup,
        &pos,
        &forces,
        evaluation.closest_particle,
        evaluation.closest_distance,
    )
}
