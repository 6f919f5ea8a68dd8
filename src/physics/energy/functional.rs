//! Forces F_i = −∇_i E and the energy of the paper's eq. (E) with its class of laws and fields,
//!
//!   E(t, X) = 1/(n(n−1)) Σ_{i<j} c_{α(i)β(j)} V_{α(i)β(j)}(x_i − x_j) + Σ_fields w Σ_i W(t, x_i),
//!
//! which for one species, V(x) = 1/|x| and the linear W(x) = −f·x is the paper's. The pair sums
//! come from [`crate::physics::pairs`] (every pair, a tree code or a cell list); each target's
//! sum is taken in a fixed order, so results do not depend on the number of threads.

use crate::physics::interaction::{Field, Interaction};
use crate::physics::pairs::kernel::KernelChoice;
use crate::physics::pairs::tree::{self, KeptTree};
use crate::physics::pairs::{pair_sums, PairPlan, Summation};
use crate::physics::vectors::{Forces, Positions, Vector};

use super::alarm::{energy_rose_beyond, ENERGY_RISE_TOLERANCE};

/// The energy functional: the interaction, the external fields, and how the pair sums are
/// evaluated.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Energy<const D: usize = 2> {
    /// The species, their laws and strengths.
    pub interaction: Interaction,
    /// The external potentials, summed.
    pub fields: Vec<Field<D>>,
    /// How the pair sums are computed.
    pub summation: Summation,
}

/// What one full evaluation finds besides the forces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// E(t, X).
    pub energy: f64,
    /// Distance of the closest pair (infinite for a lone particle).
    pub closest_distance: f64,
    /// One particle of the closest pair.
    pub closest_particle: usize,
}

/// A bound on the relative energy error of the interpolation treecode at its default θ and
/// degree, |E| taken as at least [`Energy::rise_magnitude_floor`] (measured at n = 20 000: at
/// most 1.1e-7, for exp(−|x|/0.2)/|x| with half the particles on the wall, and 6e-8 or less for
/// the other laws and distributions of tests/laws.rs, which checks it).
pub const INTERPOLATION_ENERGY_ERROR: f64 = 3e-7;

impl Energy {
    /// 1/(n(n−1)), the pair prefactor of eq. (E); zero for a lone particle, which has no pairs.
    pub fn pair_prefactor(n: usize) -> f64 {
        if n < 2 {
            0.0
        } else {
            1.0 / (n as f64 * (n as f64 - 1.0))
        }
    }
}

impl<const D: usize> Energy<D> {
    /// The paper's energy with the given fields.
    pub fn with_fields(fields: Vec<Field<D>>) -> Energy<D> {
        Energy {
            fields,
            ..Default::default()
        }
    }

    /// Relative change of E below which a rise is not counted as real: round-off for the direct
    /// sum and the cell list (whose cut-off drops terms at round-off); for the tree codes their
    /// energy error, which for the paper's falls like θ^(ORDER+1) (tests/scale.rs checks the
    /// measured error against this bound on three distributions).
    pub fn rise_tolerance(&self) -> f64 {
        match self.summation {
            Summation::Direct | Summation::Cells => ENERGY_RISE_TOLERANCE,
            Summation::Tree(params) if self.interaction.is_paper() => {
                (tree::ENERGY_ERROR_AT_DEFAULT_THETA
                    * (params.theta / tree::DEFAULT_THETA).powi(tree::ORDER as i32 + 1))
                .max(ENERGY_RISE_TOLERANCE)
            }
            Summation::Tree(params) => (INTERPOLATION_ENERGY_ERROR
                * (params.theta / tree::DEFAULT_INTERPOLATION_THETA).powi(params.degree as i32)
                * 4f64.powi(tree::DEFAULT_DEGREE as i32 - params.degree as i32))
            .clamp(ENERGY_RISE_TOLERANCE, 1e-2),
        }
    }

    /// The least |E| that [`Energy::rise_tolerance`] is taken relative to. The interpolation
    /// treecode's energy error is relative to the size of the pair terms, not to their sum, and
    /// the sum of a law that changes sign (the log gas on a circle: E ≈ 4e-4 where its terms
    /// are of order 1) can nearly vanish; for distances of order 1 the terms are of order 1,
    /// so the floor is 1. The direct sum, the cell list and the paper's treecode (a positive
    /// energy) need none.
    pub fn rise_magnitude_floor(&self) -> f64 {
        match self.summation {
            Summation::Tree(_) if !self.interaction.is_paper() => 1.0,
            _ => 0.0,
        }
    }

    /// Whether E(before) → E(after) over a step that the fields could do `allowance` of work
    /// in is a real rise: more than the summation's error and the fields' work explain.
    pub fn rose(&self, before: f64, after: f64, allowance: f64) -> bool {
        energy_rose_beyond(
            before,
            after,
            allowance,
            self.rise_tolerance(),
            self.rise_magnitude_floor(),
        )
    }

    /// Whether E depends on time (through an oscillating drive).
    pub fn is_time_dependent(&self) -> bool {
        self.fields.iter().any(Field::is_time_dependent)
    }

    /// ∂E/∂t at (t, X): the power the fields put in.
    pub fn power(&self, t: f64, pos: &Positions<D>) -> f64 {
        if !self.is_time_dependent() {
            return 0.0;
        }
        let sum = Vector::<D>::from_fn(|k, _| pos.component(k).iter().sum());
        self.fields.iter().map(|f| f.power(sum, t)).sum()
    }

    /// How much E may rise over a step of length `dt` by the fields' work, from ∂E/∂t at both
    /// ends: the trapezoid rule's estimate of ∫ ∂E/∂t dt plus half the difference of the ends
    /// (together dt·max), plus the trapezoid's error for a field oscillating at ω,
    /// (ω dt)² dt max|∂E/∂t|/12, doubled for the motion of the particles within the step.
    /// Zero for static fields, where E never rises.
    pub fn work_allowance(&self, dt: f64, power_before: f64, power_after: f64) -> f64 {
        if !self.is_time_dependent() {
            return 0.0;
        }
        let omega = self
            .fields
            .iter()
            .map(Field::angular_frequency)
            .fold(0.0, f64::max);
        let largest = power_before.abs().max(power_after.abs());
        dt * power_before.max(power_after) + (omega * dt).powi(2) * dt * largest / 6.0
    }

    /// Writes F = −∇E at time t into `force` and returns E(t, X) when `with_energy` (fused: the
    /// energy costs one extra add per pair).
    pub fn evaluate(
        &self,
        t: f64,
        pos: &Positions<D>,
        force: &mut Forces<D>,
        with_energy: bool,
    ) -> Option<f64> {
        self.evaluate_with(KernelChoice::Best, t, pos, force, with_energy)
    }

    /// [`Energy::evaluate`] with a chosen pair kernel.
    pub fn evaluate_with(
        &self,
        choice: KernelChoice,
        t: f64,
        pos: &Positions<D>,
        force: &mut Forces<D>,
        with_energy: bool,
    ) -> Option<f64> {
        self.evaluate_keeping(&mut KeptTree::default(), choice, t, pos, force, with_energy)
    }

    /// [`Energy::evaluate_with`] on the tree `kept` holds from earlier evaluations (the
    /// paper's tree code in the plane refits it where it still holds the particles), which it
    /// keeps for the next: an integrator's stages and steps share one.
    pub fn evaluate_keeping(
        &self,
        kept: &mut KeptTree,
        choice: KernelChoice,
        t: f64,
        pos: &Positions<D>,
        force: &mut Forces<D>,
        with_energy: bool,
    ) -> Option<f64> {
        if with_energy {
            Some(
                self.evaluate_full_keeping(kept, choice, t, pos, force)
                    .energy,
            )
        } else {
            self.pass(kept, choice, t, pos, force, None);
            None
        }
    }

    /// Forces into `force`, and the energy and the closest pair, in one pass over the pairs.
    pub fn evaluate_full(
        &self,
        choice: KernelChoice,
        t: f64,
        pos: &Positions<D>,
        force: &mut Forces<D>,
    ) -> Evaluation {
        self.evaluate_full_keeping(&mut KeptTree::default(), choice, t, pos, force)
    }

    /// [`Energy::evaluate_full`] on the tree `kept` holds, as [`Energy::evaluate_keeping`].
    pub fn evaluate_full_keeping(
        &self,
        kept: &mut KeptTree,
        choice: KernelChoice,
        t: f64,
        pos: &Positions<D>,
        force: &mut Forces<D>,
    ) -> Evaluation {
        let n = pos.len();
        let mut potential = vec![0.0; n];
        let mut nearest_inverse = vec![0.0; n];
        self.pass(
            kept,
            choice,
            t,
            pos,
            force,
            Some((&mut potential, &mut nearest_inverse)),
        );
        // Σ_i Σ_{j≠i} counts each pair twice.
        let pairs: f64 = potential.iter().sum::<f64>() * 0.5 * Energy::pair_prefactor(n);
        let (particle, inverse) =
            nearest_inverse
                .iter()
                .copied()
                .enumerate()
                .fold(
                    (0, 0.0f64),
                    |best, (i, v)| if v > best.1 { (i, v) } else { best },
                );
        Evaluation {
            energy: pairs + self.external(t, pos),
            closest_distance: 1.0 / inverse,
            closest_particle: particle,
        }
    }

    /// Σ_fields w Σ_i W(t, x_i).
    pub fn external(&self, t: f64, pos: &Positions<D>) -> f64 {
        self.fields
            .iter()
            .map(|f| f.weight() * pos.iter().map(|p| f.potential(p, t)).sum::<f64>())
            .sum()
    }

    /// One parallel pass: forces always; per-target Σ c V and max 1/r when asked for.
    fn pass(
        &self,
        kept: &mut KeptTree,
        choice: KernelChoice,
        t: f64,
        pos: &Positions<D>,
        force: &mut Forces<D>,
        per_target: Option<(&mut [f64], &mut [f64])>,
    ) {
        let n = pos.len();
        let scale = Energy::pair_prefactor(n);
        let plan = PairPlan::new(&self.interaction, n);
        let sums = pair_sums(
            kept,
            &plan,
            self.summation,
            choice,
            pos,
            per_target.is_some(),
        );
        // Uniform fields (drives) are one vector for every particle.
        let uniform = self
            .fields
            .iter()
            .filter(|f| f.is_uniform())
            .map(|f| f.force(Vector::<D>::zeros(), t))
            .fold(None, |total: Option<Vector<D>>, f| {
                Some(total.map_or(f, |s| s + f))
            })
            .unwrap_or_else(Vector::<D>::zeros);
        let local: Vec<&Field<D>> = self.fields.iter().filter(|f| !f.is_uniform()).collect();
        force.par_set(|i| {
            let mut f = scale * sums.force(i) + uniform;
            if !local.is_empty() {
                let p = pos.get(i);
                for field in &local {
                    f += field.force(p, t);
                }
            }
            f
        });
        if let Some((potential, nearest)) = per_target {
            potential.copy_from_slice(&sums.potential);
            nearest.copy_from_slice(&sums.nearest_inverse);
        }
    }

    /// E(t, X) alone.
    pub fn energy(&self, t: f64, pos: &Positions<D>) -> f64 {
        let mut scratch = Positions::zeros(pos.len());
        self.evaluate(t, pos, &mut scratch, true)
            .expect("energy requested")
    }
}
