//! The energy and forces by the plainest double loop over i < j, with the laws' scalar formulas:
//! the reference every kernel, tree and cell list is checked against. The laws depend on
//! |x_i − x_j| alone and the fields are written for any dimension, so the one loop serves the
//! plane and space.

use super::functional::Energy;
use crate::physics::interaction::{Field, Interaction};
use crate::physics::vectors::{Positions, Vector};

/// E(t, X) and F = −∇E by a straightforward double loop over i < j.
pub fn reference_energy_and_forces<const D: usize>(
    energy: &Energy<D>,
    t: f64,
    pos: &Positions<D>,
) -> (f64, Vec<Vector<D>>) {
    let points: Vec<Vector<D>> = pos.iter().collect();
    reference_sums(&energy.interaction, &energy.fields, t, &points)
}

/// The pair terms of `interaction` and the terms of `fields` at the points of R^D, with the
/// pair prefactor 1/(n(n − 1)): E(t, X) and F = −∇E by the double loop over i < j.
pub fn reference_sums<const D: usize>(
    interaction: &Interaction,
    fields: &[Field<D>],
    t: f64,
    points: &[Vector<D>],
) -> (f64, Vec<Vector<D>>) {
    let n = points.len();
    let scale = Energy::pair_prefactor(n);
    let mut forces = vec![Vector::<D>::zeros(); n];
    // Millions of terms: summed with Neumaier's compensation, so that the reference is exact
    // to round-off of the total rather than of the running sum.
    let mut e = 0.0;
    let mut carry = 0.0;
    let mut add = |v: f64| {
        let t = e + v;
        carry += if e.abs() >= v.abs() {
            (e - t) + v
        } else {
            (v - t) + e
        };
        e = t;
    };
    for i in 0..n {
        for j in 0..i {
            let term = interaction.term(interaction.species_of(i), interaction.species_of(j));
            let d = points[i] - points[j];
            let r = d.norm();
            add(scale * term.strength * term.law.potential(r));
            if r > 0.0 {
                let f = scale * term.strength * term.law.force_factor(r) * d;
                forces[i] += f;
                forces[j] -= f;
            }
        }
    }
    for field in fields {
        for (i, &p) in points.iter().enumerate() {
            add(field.weight() * field.potential(p, t));
            forces[i] += field.force(p, t);
        }
    }
    (e + carry, forces)
}

/// The naive double loop over i < j, the baseline the benchmarks measure speed against: the
/// paper's law as 1/r and d/r³ per pair, any other by its scalar formulas, summed plainly.
pub fn naive_energy_and_forces<const D: usize>(
    energy: &Energy<D>,
    pos: &Positions<D>,
) -> (f64, Vec<Vector<D>>) {
    let n = pos.len();
    let scale = Energy::pair_prefactor(n);
    let interaction = &energy.interaction;
    let mut forces = vec![Vector::<D>::zeros(); n];
    let mut e = 0.0;
    let paper = interaction.is_paper();
    for i in 0..n {
        for j in 0..i {
            let d = pos.get(i) - pos.get(j);
            let r = d.norm();
            if paper {
                e += scale / r;
                let f = scale * d / (r * r * r);
                forces[i] += f;
                forces[j] -= f;
            } else {
                let term = interaction.term(interaction.species_of(i), interaction.species_of(j));
                e += scale * term.strength * term.law.potential(r);
                let f = scale * term.strength * term.law.force_factor(r) * d;
                forces[i] += f;
                forces[j] -= f;
            }
        }
    }
    (e, forces)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::energy::functional::INTERPOLATION_ENERGY_ERROR;
    use crate::physics::interaction::{
        Drive, Field, Interaction, Law, Oscillation, PairTerm, Well, COULOMB,
    };
    use crate::physics::pairs::{all_pairs, tree, Kernel, KernelChoice, Summation};
    use crate::physics::vectors::Vec2;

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

    /// Every law with parameters that make it differ from the others, and a three-species table
    /// with different laws and strengths.
    fn energies(n: usize) -> Vec<(String, Energy)> {
        let laws = [
            COULOMB,
            Law::Riesz { s: 0.5 },
            Law::Riesz { s: 1.37 },
            Law::Log,
            Law::Yukawa { length: 0.2 },
            Law::Gaussian {
                strength: 2.0,
                width: 0.15,
            },
            Law::AttractRepel { a: 2.0, b: 0.0 },
            Law::AttractRepel { a: 1.5, b: -0.5 },
        ];
        let mut energies: Vec<(String, Energy)> = laws
            .iter()
            .map(|&law| {
                (
                    law.formula(),
                    Energy {
                        interaction: Interaction::single(law),
                        ..Default::default()
                    },
                )
            })
            .collect();
        let term = |law, strength| PairTerm { law, strength };
        let (a, b) = (n / 3, n / 4);
        let table = Interaction::species(
            vec![a, b, n - a - b],
            vec![
                vec![term(COULOMB, 1.0), term(COULOMB, 3.0), term(Law::Log, 0.5)],
                vec![
                    term(COULOMB, 3.0),
                    term(Law::Riesz { s: 0.5 }, 2.0),
                    term(COULOMB, 0.0),
                ],
                vec![
                    term(Law::Log, 0.5),
                    term(COULOMB, 0.0),
                    term(Law::Yukawa { length: 0.3 }, 1.5),
                ],
            ],
        )
        .unwrap();
        energies.push((
            "three species".to_string(),
            Energy {
                interaction: table,
                ..Default::default()
            },
        ));
        energies
    }

    fn fields() -> Vec<Field> {
        vec![
            Field::Drive(Drive {
                force: Vec2::new(0.002, -0.001),
                oscillation: Some(Oscillation {
                    amplitude: Vec2::new(0.001, 0.003),
                    angular_frequency: 1.7,
                    phase: 0.3,
                }),
                weight: 1.0,
            }),
            Field::Well(Well {
                stiffness: 2.0,
                centre: Vec2::new(0.1, -0.2),
                weight: 0.01,
            }),
        ]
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
        let e = energy.evaluate(0.0, &pos, &mut f, true).unwrap();
        let expected = (1.0 / 0.3 + 1.0 / 0.4 + 1.0 / 0.5) / 6.0;
        assert!((e - expected).abs() < 1e-14);
        // Particle 0 is pushed away from 1 along −x with 1/0.3² and from 2 along −y with 1/0.4².
        let f0 = f.get(0);
        assert!((f0.x + 1.0 / 0.09 / 6.0).abs() < 1e-12);
        assert!((f0.y + 1.0 / 0.16 / 6.0).abs() < 1e-12);
    }

    /// Central differences of E against F for every law, every field and a species table, at
    /// particles of a close pair (1e-3 apart) and elsewhere, with the step scaled to the pair.
    #[test]
    fn forces_are_minus_the_gradient_of_the_energy_for_every_law_field_and_species_table() {
        let n = 40;
        let mut pos = scattered(n);
        // A close pair: particle 1 moved to 1e-3 from particle 0.
        pos.set(1, pos.get(0) + Vec2::new(6e-4, 8e-4));
        let t = 0.8;
        for (name, mut energy) in energies(n) {
            energy.fields = fields();
            let mut f = Positions::zeros(n);
            energy.evaluate(t, &pos, &mut f, false);
            let h = 1e-7;
            for i in [0, 1, 7, 39] {
                for axis in 0..2 {
                    let mut plus = pos.clone();
                    let mut minus = pos.clone();
                    let mut e = Vec2::zeros();
                    e[axis] = h;
                    plus.set(i, pos.get(i) + e);
                    minus.set(i, pos.get(i) - e);
                    let derivative =
                        (energy.energy(t, &plus) - energy.energy(t, &minus)) / (2.0 * h);
                    let fi = f.get(i)[axis];
                    assert!(
                        (fi + derivative).abs() < 1e-5 * fi.abs().max(1e-3),
                        "{name}: particle {i} axis {axis}: F = {fi}, -dE = {}",
                        -derivative
                    );
                }
            }
            let (e_ref, f_ref) = reference_energy_and_forces(&energy, t, &pos);
            let e = energy.energy(t, &pos);
            assert!(
                (e - e_ref).abs() < 1e-12 * e_ref.abs(),
                "{name}: {e} {e_ref}"
            );
            for (i, fr) in f_ref.iter().enumerate() {
                assert!(
                    (f.get(i) - fr).norm() < 1e-11 * fr.norm().max(1e-3),
                    "{name} {i}"
                );
            }
            let h = 1e-6;
            let rate = (energy.energy(t + h, &pos) - energy.energy(t - h, &pos)) / (2.0 * h);
            assert!((energy.power(t, &pos) - rate).abs() < 1e-8, "{name}: ∂E/∂t");
        }
    }

    /// Every way this CPU can sum the pairs of `energy`, with how close each must come to the
    /// reference (relative to |E| and to the largest force): each per-target kernel, the
    /// each-pair-once sum where the CPU has it, and the fast summation of the law.
    fn every_summation(energy: &Energy) -> Vec<(String, Summation, KernelChoice, f64, f64)> {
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
        if energy.interaction.is_short_range() {
            methods.push((
                "cells".to_string(),
                Summation::Cells,
                KernelChoice::Best,
                1e-13,
                1e-12,
            ));
        } else if energy.interaction.is_paper() {
            methods.push((
                "tree".to_string(),
                Summation::Tree(Default::default()),
                KernelChoice::Best,
                tree::ENERGY_ERROR_AT_DEFAULT_THETA,
                1e-2,
            ));
        } else {
            methods.push((
                "interpolation tree".to_string(),
                Summation::Tree(tree::TreeParams::interpolation()),
                KernelChoice::Best,
                INTERPOLATION_ENERGY_ERROR,
                1e-4,
            ));
        }
        methods
    }

    /// The harness every pair-sum method runs, for every law and a species table: energy and
    /// forces against the double loop, the closest pair, and bit-identical results on one and
    /// two threads.
    #[test]
    fn every_summation_gives_the_reference_energy_forces_and_closest_pair_on_any_thread_count() {
        let n = 2000;
        let pos = scattered(n);
        let fields = vec![Field::Drive(Drive::constant(
            Vec2::new(0.002, 0.0),
            1.0 / n as f64,
        ))];
        let closest = (0..n)
            .flat_map(|i| (0..i).map(move |j| (i, j)))
            .map(|(i, j)| (pos.get(i) - pos.get(j)).norm())
            .fold(f64::INFINITY, f64::min);
        for (law, mut energy) in energies(n) {
            energy.fields = fields.clone();
            let (e_ref, f_ref) = reference_energy_and_forces(&energy, 0.0, &pos);
            let scale = f_ref.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for (name, summation, choice, energy_tolerance, force_tolerance) in
                every_summation(&energy)
            {
                let energy = Energy {
                    summation,
                    ..energy.clone()
                };
                let run = |threads: usize| {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(threads)
                        .build()
                        .unwrap();
                    pool.install(|| {
                        let mut f = Positions::zeros(pos.len());
                        let evaluation = energy.evaluate_full(choice, 0.0, &pos, &mut f);
                        (evaluation, f)
                    })
                };
                let ((one, f1), (two, f2)) = (run(1), run(2));
                assert_eq!(one.energy.to_bits(), two.energy.to_bits(), "{law} {name}");
                assert_eq!(f1, f2, "{law} {name}");
                assert!(
                    (one.energy - e_ref).abs() < energy_tolerance * e_ref.abs(),
                    "{law} {name}: E = {} against {e_ref}",
                    one.energy
                );
                let worst = f_ref
                    .iter()
                    .enumerate()
                    .map(|(i, fr)| (f1.get(i) - fr).norm())
                    .fold(0.0, f64::max);
                assert!(
                    worst < force_tolerance * scale,
                    "{law} {name}: force error {worst:e} against {scale:e}"
                );
                assert!(
                    (one.closest_distance - closest).abs() < 1e-12 * closest,
                    "{law} {name}: closest {} against {closest}",
                    one.closest_distance
                );
                let p = one.closest_particle;
                let partner = (0..n)
                    .filter(|&j| j != p)
                    .map(|j| (pos.get(p) - pos.get(j)).norm())
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(
                    partner, closest,
                    "{law} {name}: particle {p} is not in the pair"
                );
            }
        }
    }
}
