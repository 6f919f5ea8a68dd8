//! Forces F_i = −∇_i E and the energy of the paper's eq. (E),
//!
//!   E(X) = 1/(n(n−1)) Σ_{i<j} V(x_i − x_j) + w Σ_i W(x_i),   V(x) = 1/|x|,  W(x) = −f·x,
//!
//! so that F_i = 1/(n(n−1)) Σ_{j≠i} (x_i − x_j)/|x_i − x_j|³ + w f. The pair sum is all-pairs
//! over structure-of-arrays positions, parallel over blocks of targets with rayon; each target's
//! sum is accumulated in a fixed order, so results do not depend on the number of threads. For
//! large n the same sums come from the tree code ([`crate::tree`]) instead.

use crate::physics::pairs::kernel::KernelChoice;
use crate::physics::pairs::{all_pairs, tree, Summation};
use crate::physics::vectors::{Forces, Positions, Vec2};
use rayon::prelude::*;

/// An energy increase larger than this fraction of |E| is more than round-off: the exact flow
/// never increases E (paper, Prop. 3.2), so such a step is an integrator artefact.
pub const ENERGY_RISE_TOLERANCE: f64 = 1e-12;

/// Whether going from `before` to `after` is a real rise of the energy: more than `tolerance`
/// relative to |E| (see [`Energy::rise_tolerance`]).
pub fn energy_rose(before: f64, after: f64, tolerance: f64) -> bool {
    after - before > tolerance * before.abs().max(after.abs())
}

/// The linear external potential W(x) = −f·x, i.e. a constant drive f on every particle, with
/// the weight w that multiplies Σ W in the energy (1 applies the full drive to each particle; the
/// paper's eq. (E) literally has w = 1/n).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// f = −∇W.
    pub force: Vec2,
    /// w, the weight of Σ_i W(x_i) in E.
    pub weight: f64,
}

impl Drive {
    /// W(p) = −f·p.
    pub fn potential(&self, p: Vec2) -> f64 {
        -self.force.dot(&p)
    }
}

/// The energy functional: the paper's interaction plus an optional drive, and how its pair
/// sums are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energy {
    /// The external potential, if any.
    pub drive: Option<Drive>,
    /// How the pair sums are computed.
    pub summation: Summation,
}

/// What one full evaluation finds besides the forces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// E(X).
    pub energy: f64,
    /// Distance of the closest pair (infinite for a lone particle).
    pub closest_distance: f64,
    /// One particle of the closest pair.
    pub closest_particle: usize,
}

/// Targets per parallel work item: large enough to amortise scheduling, small enough to balance.
const BLOCK: usize = 64;

impl Energy {
    /// 1/(n(n−1)), the pair prefactor of eq. (E); zero for a lone particle, which has no pairs.
    pub fn pair_prefactor(n: usize) -> f64 {
        if n < 2 {
            0.0
        } else {
            1.0 / (n as f64 * (n as f64 - 1.0))
        }
    }

    /// Relative change of E below which a rise is not counted as real: round-off for the direct
    /// sum; for the tree its energy error, which falls like θ^(ORDER+1) (tests/scale.rs checks
    /// the measured error against this bound on three distributions).
    pub fn rise_tolerance(&self) -> f64 {
        match self.summation {
            Summation::Direct => ENERGY_RISE_TOLERANCE,
            Summation::Tree(params) => (tree::ENERGY_ERROR_AT_DEFAULT_THETA
                * (params.theta / tree::DEFAULT_THETA).powi(tree::ORDER as i32 + 1))
            .max(ENERGY_RISE_TOLERANCE),
        }
    }

    /// Writes F = −∇E into `force` and returns E(X) when `with_energy` (fused: the energy costs
    /// one extra add per pair).
    pub fn evaluate(&self, pos: &Positions, force: &mut Forces, with_energy: bool) -> Option<f64> {
        self.evaluate_with(KernelChoice::Best, pos, force, with_energy)
    }

    /// [`Energy::evaluate`] with a chosen pair kernel.
    pub fn evaluate_with(
        &self,
        choice: KernelChoice,
        pos: &Positions,
        force: &mut Forces,
        with_energy: bool,
    ) -> Option<f64> {
        if with_energy {
            Some(self.evaluate_full(choice, pos, force).energy)
        } else {
            self.pass(choice, pos, force, None);
            None
        }
    }

    /// Forces into `force`, and the energy and the closest pair, in one pass over the pairs.
    pub fn evaluate_full(
        &self,
        choice: KernelChoice,
        pos: &Positions,
        force: &mut Forces,
    ) -> Evaluation {
        let n = pos.len();
        let mut potential = vec![0.0; n];
        let mut nearest_inverse = vec![0.0; n];
        self.pass(
            choice,
            pos,
            force,
            Some((&mut potential, &mut nearest_inverse)),
        );
        // Σ_i Σ_{j≠i} counts each pair twice.
        let pairs: f64 = potential.iter().sum::<f64>() * 0.5 * Self::pair_prefactor(n);
        let external = self
            .drive
            .map(|d| d.weight * pos.iter().map(|p| d.potential(p)).sum::<f64>())
            .unwrap_or(0.0);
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
            energy: pairs + external,
            closest_distance: 1.0 / inverse,
            closest_particle: particle,
        }
    }

    /// One parallel pass: forces always; per-target Σ 1/r and max 1/r when asked for.
    fn pass(
        &self,
        choice: KernelChoice,
        pos: &Positions,
        force: &mut Forces,
        per_target: Option<(&mut [f64], &mut [f64])>,
    ) {
        let kernel = choice.kernel();
        let scale = Self::pair_prefactor(pos.len());
        let drive = self
            .drive
            .map(|d| d.weight * d.force)
            .unwrap_or_else(Vec2::zeros);
        let stats = per_target.is_some();
        let whole = match self.summation {
            Summation::Tree(params) => Some(tree::sums(pos, params, kernel, stats)),
            Summation::Direct => choice
                .pairwise_allowed()
                .then(|| all_pairs(kernel, &pos.x, &pos.y, stats))
                .flatten(),
        };
        if let Some(sums) = whole {
            for i in 0..pos.len() {
                force.x[i] = scale * sums.x[i] + drive.x;
                force.y[i] = scale * sums.y[i] + drive.y;
            }
            if let Some((potential, nearest)) = per_target {
                potential.copy_from_slice(&sums.potential);
                nearest.copy_from_slice(&sums.nearest_inverse);
            }
            return;
        }
        let (x, y) = (&pos.x[..], &pos.y[..]);
        let fill = |block: usize,
                    fx: &mut [f64],
                    fy: &mut [f64],
                    mut stats: Option<(&mut [f64], &mut [f64])>| {
            let base = block * BLOCK;
            for k in 0..fx.len() {
                let i = base + k;
                let sums = kernel.sums(x[i], y[i], x, y);
                fx[k] = scale * sums.fx + drive.x;
                fy[k] = scale * sums.fy + drive.y;
                if let Some((phi, near)) = stats.as_mut() {
                    phi[k] = sums.potential;
                    near[k] = sums.nearest_inverse;
                }
            }
        };
        let blocks = force
            .x
            .par_chunks_mut(BLOCK)
            .zip(force.y.par_chunks_mut(BLOCK))
            .enumerate();
        match per_target {
            Some((potential, nearest)) => blocks
                .zip(potential.par_chunks_mut(BLOCK))
                .zip(nearest.par_chunks_mut(BLOCK))
                .for_each(|(((b, (fx, fy)), phi), near)| fill(b, fx, fy, Some((phi, near)))),
            None => blocks.for_each(|(b, (fx, fy))| fill(b, fx, fy, None)),
        }
    }

    /// E(X) alone.
    pub fn energy(&self, pos: &Positions) -> f64 {
        let mut scratch = Positions::zeros(pos.len());
        self.evaluate(pos, &mut scratch, true)
            .expect("energy requested")
    }
}

/// Straightforward double loop over i < j, kept as the reference the fast kernel is checked
/// against.
pub fn reference_energy_and_forces(energy: &Energy, pos: &Positions) -> (f64, Vec<Vec2>) {
    let n = pos.len();
    let scale = Energy::pair_prefactor(n);
    let mut forces = vec![Vec2::zeros(); n];
    let mut e = 0.0;
    for i in 0..n {
        for j in 0..i {
            let d = pos.get(i) - pos.get(j);
            let r = d.norm();
            e += scale / r;
            let f = scale * d / (r * r * r);
            forces[i] += f;
            forces[j] -= f;
        }
    }
    if let Some(drive) = energy.drive {
        for (i, p) in pos.iter().enumerate() {
            e += drive.weight * drive.potential(p);
            forces[i] += drive.weight * drive.force;
        }
    }
    (e, forces)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::pairs::Kernel;

    fn scattered(n: usize) -> Positions {
        // A deterministic, irregular cloud (golden-angle spiral).
        let points: Vec<Vec2> = (0..n)
            .map(|k| {
                let r = ((k as f64 + 0.5) / n as f64).sqrt();
                let a = k as f64 * 2.399_963_229_728_653;
                Vec2::new(r * a.cos(), r * a.sin())
            })
            .collect();
        Positions::new(&points)
    }

    #[test]
    fn three_particles_by_hand() {
        // Right triangle with legs 3 and 4 (scaled by 0.1): distances 0.3, 0.4, 0.5.
        let pos = Positions::new(&[
            Vec2::new(0.0, 0.0),
            Vec2::new(0.3, 0.0),
            Vec2::new(0.0, 0.4),
        ]);
        let energy = Energy::default();
        let mut f = Positions::zeros(3);
        let e = energy.evaluate(&pos, &mut f, true).unwrap();
        let expected = (1.0 / 0.3 + 1.0 / 0.4 + 1.0 / 0.5) / 6.0;
        assert!((e - expected).abs() < 1e-14);
        // Particle 0 is pushed away from 1 along −x with 1/0.3² and from 2 along −y with 1/0.4².
        let f0 = f.get(0);
        assert!((f0.x + 1.0 / 0.09 / 6.0).abs() < 1e-12);
        assert!((f0.y + 1.0 / 0.16 / 6.0).abs() < 1e-12);
    }

    #[test]
    fn forces_are_minus_the_gradient_of_the_energy() {
        let energy = Energy {
            drive: Some(Drive {
                force: Vec2::new(0.002, -0.001),
                weight: 1.0,
            }),
            ..Default::default()
        };
        let pos = scattered(40);
        let mut f = Positions::zeros(40);
        energy.evaluate(&pos, &mut f, false);
        let h = 1e-6;
        for i in [0, 7, 39] {
            for axis in 0..2 {
                let mut plus = pos.clone();
                let mut minus = pos.clone();
                let mut e = Vec2::zeros();
                e[axis] = h;
                plus.set(i, pos.get(i) + e);
                minus.set(i, pos.get(i) - e);
                let derivative = (energy.energy(&plus) - energy.energy(&minus)) / (2.0 * h);
                let fi = f.get(i)[axis];
                assert!(
                    (fi + derivative).abs() < 1e-6 * fi.abs().max(1e-3),
                    "particle {i} axis {axis}: F = {fi}, -dE = {}",
                    -derivative
                );
            }
        }
    }

    /// Every way this CPU can sum the pairs, with how close each must come to the reference
    /// (relative to |E| and to the largest force): each per-target kernel, the each-pair-once
    /// sum where the CPU has it, and the tree code at its default opening angle.
    fn every_summation() -> Vec<(String, Summation, KernelChoice, f64, f64)> {
        let mut methods: Vec<(String, Summation, KernelChoice, f64, f64)> = Kernel::available()
            .into_iter()
            .map(|k| {
                (
                    k.name().to_string(),
                    Summation::Direct,
                    KernelChoice::PerTarget(k),
                    1e-13,
                    1e-12,
                )
            })
            .collect();
        if all_pairs(Kernel::best(), &[0.0, 1.0], &[0.0, 0.0], false).is_some() {
            methods.push((
                "each pair once".to_string(),
                Summation::Direct,
                KernelChoice::Best,
                1e-13,
                1e-12,
            ));
        }
        methods.push((
            "tree".to_string(),
            Summation::Tree(Default::default()),
            KernelChoice::Best,
            tree::ENERGY_ERROR_AT_DEFAULT_THETA,
            1e-2,
        ));
        methods
    }

    /// The harness every pair-sum method runs: energy and forces against the double loop, the
    /// closest pair, and bit-identical results on one and two threads.
    #[test]
    fn every_summation_gives_the_reference_energy_forces_and_closest_pair_on_any_thread_count() {
        let pos = scattered(2000);
        let drive = Some(Drive {
            force: Vec2::new(0.002, 0.0),
            weight: 1.0 / 2000.0,
        });
        let (e_ref, f_ref) = reference_energy_and_forces(
            &Energy {
                drive,
                ..Default::default()
            },
            &pos,
        );
        let scale = f_ref.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let closest = (0..pos.len())
            .flat_map(|i| (0..i).map(move |j| (i, j)))
            .map(|(i, j)| (pos.get(i) - pos.get(j)).norm())
            .fold(f64::INFINITY, f64::min);
        for (name, summation, choice, energy_tolerance, force_tolerance) in every_summation() {
            let energy = Energy { drive, summation };
            let run = |threads: usize| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                pool.install(|| {
                    let mut f = Positions::zeros(pos.len());
                    let evaluation = energy.evaluate_full(choice, &pos, &mut f);
                    (evaluation, f)
                })
            };
            let ((one, f1), (two, f2)) = (run(1), run(2));
            assert_eq!(one.energy.to_bits(), two.energy.to_bits(), "{name}");
            assert_eq!(f1, f2, "{name}");
            assert!(
                (one.energy - e_ref).abs() < energy_tolerance * e_ref.abs(),
                "{name}: E = {} against {e_ref}",
                one.energy
            );
            for (i, fr) in f_ref.iter().enumerate() {
                assert!(
                    (f1.get(i) - fr).norm() < force_tolerance * scale,
                    "{name}: particle {i}"
                );
            }
            assert!(
                (one.closest_distance - closest).abs() < 1e-12 * closest,
                "{name}: closest {} against {closest}",
                one.closest_distance
            );
        }
    }
}
