//! The roofline of the AVX-512 pair kernels: the pairs per second the machine's vector pipes
//! allow, from each kernel's vector operations per block of 8 pairs (counted by class in the
//! machine code by `scripts/count-kernel-ops`), what each class of operation costs on this
//! machine's pipes, and its clock, both measured here under load, so that `confine bench` can
//! say what fraction of it each kernel reaches.
//!
//! Cores differ in where 512-bit operations go. On Intel's (Skylake-SP to Sapphire Rapids) two
//! ports take any of them, two per cycle; on AMD's Zen 4 one pair of pipes takes the multiplies,
//! fused multiply-adds, reciprocal square roots and compares, another the adds and min/max, one
//! 512-bit operation per cycle each. So each class's cost is measured against a stream of
//! multiplies and a stream of adds that fill their pipes: the cycles it adds to each. A block
//! takes at least as long as the busier of the two, which bounds a kernel on either kind of
//! core. This machine's virtual CPUs expose no cycle counters, so the clock is timed on a chain
//! of dependent fused multiply-adds of known latency.

use crate::physics::interaction::Law;
use crate::physics::pairs::terms::LawTerms;
use std::time::Instant;

/// The cycles of one 512-bit fused multiply-add from its inputs to its result on the cores with
/// AVX-512 (Skylake-SP to Sapphire Rapids, Zen 4).
const FMA_LATENCY: f64 = 4.0;

/// Tries of each timing, a fraction of a millisecond each.
const TRIES: usize = 30;

/// The classes of vector operations a roofline counts, in the order `scripts/count-kernel-ops`
/// reports them: multiplies and fused multiply-adds, adds and subtractions, min and max,
/// compares into a mask, reciprocal square roots (`vrsqrt14pd`), reciprocals (`vrcp14pd`), the
/// table lookups of exp and log (`vpermi2pd`, `vpermt2pd`), `vscalefpd`, `vgetexppd`,
/// `vgetmantpd`, integer shifts and blends (`vblendmpd`, and masked moves between registers).
pub const CLASS_NAMES: [&str; CLASSES] = [
    "multiply",
    "add",
    "min/max",
    "compare",
    "root",
    "reciprocal",
    "permute",
    "scale",
    "exponent",
    "mantissa",
    "shift",
    "blend",
];

/// How many classes of operation the rooflines tell apart.
pub const CLASSES: usize = 12;

/// A kernel's inner loop as `scripts/count-kernel-ops` counts it: its vector operations per block
/// of 8 pairs, by class (in the order of [`CLASS_NAMES`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Count {
    /// Operations of each class per block.
    pub per_class: [f64; CLASSES],
    /// Ordered pairs each computed pair stands for: 2 when it is added to both particles.
    pub ordered_per_pair: f64,
}

impl Count {
    /// Vector operations per block.
    pub fn operations(&self) -> f64 {
        self.per_class.iter().sum()
    }
}

/// A count of the classes in [`CLASS_NAMES`]' order, for pairs computed once each
/// (`ordered_per_pair` 1) or added to both particles (2).
const fn classes(per_class: [u32; CLASSES], ordered_per_pair: u32) -> Count {
    let mut counted = [0.0; CLASSES];
    let mut k = 0;
    while k < CLASSES {
        counted[k] = per_class[k] as f64;
        k += 1;
    }
    Count {
        per_class: counted,
        ordered_per_pair: ordered_per_pair as f64,
    }
}

/// A count of the paper's kernels: `multiplies`, `adds`, `min_max` and `compares`, and one
/// reciprocal square root per block.
const fn count(
    multiplies: u32,
    adds: u32,
    min_max: u32,
    compares: u32,
    ordered_per_pair: u32,
) -> Count {
    classes(
        [multiplies, adds, min_max, compares, 1, 0, 0, 0, 0, 0, 0, 0],
        ordered_per_pair,
    )
}

/// The per-target kernel with the energy's sums, two Newton steps.
pub const PER_TARGET: Count = count(12, 3, 1, 1, 1);

/// The each-pair-once tile with the energy's sums (the first RK4 stage and every logged step),
/// which go to the target alone.
pub const EACH_PAIR_ONCE: Count = count(12, 7, 1, 1, 2);

/// The each-pair-once tile, forces only (three of the four RK4 stages).
pub const EACH_PAIR_ONCE_FORCES: Count = count(12, 6, 1, 0, 2);

/// The tree's near-field tile (one Newton step) with the energy's sums, to both particles.
pub const NEAR_FIELD_PAIRS: Count = count(9, 8, 2, 1, 2);

/// The tree's near-field tile, forces only.
pub const NEAR_FIELD_PAIRS_FORCES: Count = count(9, 6, 1, 0, 2);

/// The per-target kernel in space (1/|x|, the Coulomb law) with the energy's sums.
pub const SPACE_PER_TARGET: Count = count(14, 4, 1, 1, 1);

/// The per-target kernel in space, forces only.
pub const SPACE_PER_TARGET_FORCES: Count = count(14, 3, 1, 0, 1);

/// The each-pair-once tile in space (the Coulomb law) with the energy's sums, to the target
/// alone.
pub const SPACE_EACH_PAIR_ONCE: Count = count(14, 10, 1, 1, 2);

/// The each-pair-once tile in space, forces only.
pub const SPACE_EACH_PAIR_ONCE_FORCES: Count = count(14, 9, 1, 0, 2);

/// The counts of one law's kernels, each `[forces only, with the energy's sums]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawCounts {
    /// The per-target kernel in the plane (`avx512_law_sums_in` with D = 2).
    pub per_target: [Count; 2],
    /// The each-pair-once tile in the plane (`avx512_law_tile`).
    pub each_pair_once: [Count; 2],
    /// The per-target kernel in space (`avx512_law_sums_in` with D = 3), the one kernel of the
    /// laws other than Coulomb's there.
    pub in_space: [Count; 2],
}

/// A law's counts, each `[forces only, with the energy's sums]`: per target and each pair once
/// in the plane, per target in space.
const fn law(
    per_target: [[u32; CLASSES]; 2],
    each_pair_once: [[u32; CLASSES]; 2],
    in_space: [[u32; CLASSES]; 2],
) -> LawCounts {
    LawCounts {
        per_target: [classes(per_target[0], 1), classes(per_target[1], 1)],
        each_pair_once: [classes(each_pair_once[0], 2), classes(each_pair_once[1], 2)],
        in_space: [classes(in_space[0], 1), classes(in_space[1], 1)],
    }
}

/// The law kernels whose main loop takes one path, named by their terms as the kernels'
/// instances name them (`scripts/count-kernel-ops`), with their counts. The main loop takes
/// two blocks a turn; its masked tail, a few pairs per target, is not counted. Exact powers
/// and the attractive–repulsive laws branch inside their loops (a power by a loop over its
/// exponent, terms picked at run time), so no single count holds for them.
pub const COUNTED_LAWS: [(&str, LawCounts); 4] = [
    (
        "RieszTerms<GeneralPower>",
        law(
            [
                [35, 4, 0, 3, 0, 0, 3, 1, 1, 1, 1, 2],
                [37, 5, 1, 3, 0, 0, 3, 1, 1, 1, 1, 4],
            ],
            [
                [36, 8, 0, 3, 0, 0, 3, 1, 1, 1, 1, 2],
                [39, 9, 1, 3, 0, 0, 3, 1, 1, 1, 1, 3],
            ],
            [
                [37, 5, 0, 3, 0, 0, 3, 1, 1, 1, 1, 2],
                [39, 6, 1, 3, 0, 0, 3, 1, 1, 1, 1, 4],
            ],
        ),
    ),
    (
        "LogTerms",
        law(
            [
                [8, 2, 0, 1, 0, 1, 0, 0, 0, 0, 0, 0],
                [25, 3, 1, 1, 0, 1, 2, 0, 1, 1, 1, 1],
            ],
            [
                [9, 6, 0, 1, 0, 1, 0, 0, 0, 0, 0, 0],
                [27, 7, 1, 1, 0, 1, 2, 0, 1, 1, 1, 1],
            ],
            [
                [10, 3, 0, 1, 0, 1, 0, 0, 0, 0, 0, 0],
                [27, 4, 1, 1, 0, 1, 2, 0, 1, 1, 1, 1],
            ],
        ),
    ),
    (
        "YukawaTerms",
        law(
            [
                [31, 4, 0, 3, 1, 0, 1, 1, 0, 0, 0, 2],
                [31, 5, 1, 3, 1, 0, 1, 1, 0, 0, 0, 4],
            ],
            [
                [32, 8, 0, 3, 1, 0, 1, 1, 0, 0, 0, 2],
                [33, 9, 1, 3, 1, 0, 1, 1, 0, 0, 0, 3],
            ],
            [
                [33, 5, 0, 3, 1, 0, 1, 1, 0, 0, 0, 2],
                [33, 6, 1, 3, 1, 0, 1, 1, 0, 0, 0, 4],
            ],
        ),
    ),
    (
        "GaussianTerms",
        law(
            [
                [19, 4, 0, 2, 0, 0, 1, 1, 0, 0, 0, 2],
                [20, 5, 1, 3, 0, 0, 1, 1, 0, 0, 0, 3],
            ],
            [
                [20, 8, 0, 2, 0, 0, 1, 1, 0, 0, 0, 2],
                [22, 9, 1, 3, 0, 0, 1, 1, 0, 0, 0, 3],
            ],
            [
                [21, 5, 0, 2, 0, 0, 1, 1, 0, 0, 0, 2],
                [22, 6, 1, 3, 0, 0, 1, 1, 0, 0, 0, 3],
            ],
        ),
    ),
];

/// The counts of `law`'s kernels: the paper's law by its own kernels (whose per-target kernel
/// in the plane always takes the energy's sums), a law of [`COUNTED_LAWS`] by its entry, and
/// none for the laws whose loops branch.
pub fn law_counts(law: Law) -> Option<LawCounts> {
    let terms = LawTerms::new(law);
    if terms.is_coulomb() {
        return Some(LawCounts {
            per_target: [PER_TARGET, PER_TARGET],
            each_pair_once: [EACH_PAIR_ONCE_FORCES, EACH_PAIR_ONCE],
            in_space: [SPACE_PER_TARGET_FORCES, SPACE_PER_TARGET],
        });
    }
    let name = match terms {
        LawTerms::Riesz(_) => "RieszTerms<GeneralPower>",
        LawTerms::Log(_) => "LogTerms",
        LawTerms::Yukawa(_) => "YukawaTerms",
        LawTerms::Gaussian(_) => "GaussianTerms",
        LawTerms::RieszExact(_) | LawTerms::AttractRepelExact(_) | LawTerms::AttractRepel(_) => {
            return None
        }
    };
    COUNTED_LAWS
        .iter()
        .find(|(counted, _)| *counted == name)
        .map(|(_, counts)| *counts)
}

/// What one operation of a class costs: the cycles it adds to a stream of multiplies that fills
/// the pipes multiplies go to, and to a stream of adds that fills theirs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cost {
    /// Cycles added to the multiplies' pipes.
    pub on_multiplies: f64,
    /// Cycles added to the adds' pipes.
    pub on_adds: f64,
}

/// The measured cost of each class of operation, in the order of [`CLASS_NAMES`]; each class
/// is measured on one instruction that stands for it (`vmulpd` for multiplies and fused
/// multiply-adds, the same units on every core with AVX-512; `vaddpd`, `vmaxpd`, `vcmppd`,
/// `vrsqrt14pd`, `vrcp14pd`, `vpermt2pd`, `vscalefpd`, `vgetexppd`, `vgetmantpd`, `vpsrlq`,
/// `vblendmpd`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Costs {
    /// What an operation of each class costs.
    pub per_class: [Cost; CLASSES],
}

impl Costs {
    /// The median of each class's cost on each pipe over `measured`, `None` for none. A timing
    /// that another process disturbed adds to a cost when it falls on the class's loop and takes
    /// from it when it falls on the stream the class is measured against, so neither the least
    /// nor the largest measurement is the cost; with twelve classes measured after every row,
    /// the least of a run once put the reciprocal square root at 0.60 cycles of the multiplies'
    /// pipes, against 0.95 in every quiet measurement.
    pub fn median(measured: &[Costs]) -> Option<Costs> {
        if measured.is_empty() {
            return None;
        }
        let median = |pipe: &dyn Fn(&Costs) -> f64| {
            let mut values: Vec<f64> = measured.iter().map(pipe).collect();
            values.sort_by(f64::total_cmp);
            let m = values.len();
            (values[(m - 1) / 2] + values[m / 2]) / 2.0
        };
        Some(Costs {
            per_class: std::array::from_fn(|k| Cost {
                on_multiplies: median(&|c| c.per_class[k].on_multiplies),
                on_adds: median(&|c| c.per_class[k].on_adds),
            }),
        })
    }
}

/// What the machine does under load on every thread, measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Machine {
    /// The core clock, Hz, while every thread streams 512-bit fused multiply-adds.
    pub clock_hz: f64,
    /// What each class of operation costs on the pipes.
    pub costs: Costs,
    /// Threads the kernels run on.
    pub threads: usize,
}

impl Machine {
    /// The measurement, on CPUs with AVX-512; `None` elsewhere.
    pub fn measure() -> Option<Machine> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx512f") {
            // Every thread at once, as the kernels run: a lone core may clock higher.
            let measured: Vec<(f64, Costs)> = rayon::broadcast(|_| {
                // SAFETY: AVX-512F was detected above.
                unsafe { x86::measure() }
            });
            let threads = measured.len();
            let costs = Costs::median(&measured.iter().map(|m| m.1).collect::<Vec<_>>())?;
            return Some(Machine {
                clock_hz: measured.iter().map(|m| m.0).sum::<f64>() / threads as f64,
                costs,
                threads,
            });
        }
        None
    }

    /// The cycles a block of `count` takes at least: the busier pipes' share.
    pub fn cycles_per_block(&self, count: Count) -> f64 {
        let on = |pipes: fn(&Cost) -> f64| {
            count
                .per_class
                .iter()
                .zip(&self.costs.per_class)
                .map(|(operations, cost)| operations * pipes(cost))
                .sum::<f64>()
        };
        on(|c| c.on_multiplies).max(on(|c| c.on_adds))
    }

    /// The most ordered pairs per second a kernel with `count` can reach on every thread.
    pub fn roofline(&self, count: Count) -> f64 {
        self.threads as f64 * self.clock_hz / self.cycles_per_block(count)
            * 8.0
            * count.ordered_per_pair
    }
}

/// Times each of `loops`, each running the given number of iterations, at its best of many
/// short tries, in seconds per iteration: a try that another process shared the core with, or
/// that ran while the clock dipped, takes longer. The tries go round the loops, so that a
/// spell of either touches one try of every loop and not all the tries of one.
fn best_per_iteration(iterations: u64, loops: &[&dyn Fn(u64)]) -> Vec<f64> {
    let mut best = vec![f64::INFINITY; loops.len()];
    for _ in 0..TRIES {
        for (f, best) in loops.iter().zip(&mut best) {
            let started = Instant::now();
            f(iterations);
            *best = best.min(started.elapsed().as_secs_f64() / iterations as f64);
        }
    }
    best
}

#[cfg(target_arch = "x86_64")]
mod x86;

#[cfg(test)]
mod tests {
    use super::*;

    /// Two ports that take any operation, two per cycle (Intel's), with a reciprocal square
    /// root of 3 port slots.
    fn shared_ports() -> Costs {
        let mut per_class = [Cost {
            on_multiplies: 0.5,
            on_adds: 0.5,
        }; CLASSES];
        per_class[4] = Cost {
            on_multiplies: 1.5,
            on_adds: 1.5,
        };
        Costs { per_class }
    }

    /// One pipe pair for multiplies, roots, compares and the rest, one for adds, min/max and
    /// blends (Zen 4's, roughly).
    fn split_pipes() -> Costs {
        let (multiply, add) = (
            Cost {
                on_multiplies: 1.0,
                on_adds: 0.0,
            },
            Cost {
                on_multiplies: 0.0,
                on_adds: 1.0,
            },
        );
        let mut per_class = [multiply; CLASSES];
        for k in [1, 2, 11] {
            per_class[k] = add;
        }
        Costs { per_class }
    }

    #[test]
    fn the_roofline_is_the_clock_over_the_busier_pipes_cycles_per_block() {
        let machine = |costs| Machine {
            clock_hz: 3.0e9,
            costs,
            threads: 2,
        };
        // Shared ports: (12 + 6 + 1 operations + 3 slots) / 2 = 11 cycles for 8 pairs, each
        // standing for 2 ordered pairs: 2 × 3e9 / 11 × 16.
        let shared = machine(shared_ports());
        assert_eq!(shared.cycles_per_block(EACH_PAIR_ONCE_FORCES), 11.0);
        let expected = 2.0 * 3.0e9 / 11.0 * 16.0;
        assert!((shared.roofline(EACH_PAIR_ONCE_FORCES) - expected).abs() < 1.0);
        // Split pipes: the 12 multiplies and the root outweigh the 6 adds and the min.
        let split = machine(split_pipes());
        assert_eq!(split.cycles_per_block(EACH_PAIR_ONCE_FORCES), 13.0);
        // With the energy a compare joins the multiplies, and the adds and max go to the
        // pipes that had room.
        assert_eq!(split.cycles_per_block(EACH_PAIR_ONCE), 14.0);
        assert!(shared.roofline(EACH_PAIR_ONCE) < shared.roofline(EACH_PAIR_ONCE_FORCES));
        assert_eq!(EACH_PAIR_ONCE_FORCES.operations(), 20.0);
        // A law's count takes every class it holds: the Gaussian tile's 20 multiplies, 2
        // compares, a permute and a scaling on the multiplies' pipes against 8 adds and 2
        // blends.
        let gaussian = law_counts(Law::Gaussian {
            strength: 1.0,
            width: 0.05,
        })
        .unwrap();
        assert_eq!(split.cycles_per_block(gaussian.each_pair_once[0]), 24.0);
        assert_eq!(
            law_counts(crate::physics::interaction::COULOMB)
                .unwrap()
                .each_pair_once,
            [EACH_PAIR_ONCE_FORCES, EACH_PAIR_ONCE]
        );
        // Exact powers and attractive–repulsive laws branch: no count.
        assert_eq!(law_counts(Law::Riesz { s: 2.0 }), None);
        assert_eq!(law_counts(Law::AttractRepel { a: 1.5, b: 0.5 }), None);
        assert!(law_counts(Law::Riesz { s: 0.5 }).is_some());
    }

    #[test]
    fn the_measured_clock_and_costs_are_plausible_where_avx512_runs() {
        let Some(machine) = Machine::measure() else {
            return;
        };
        assert!((0.8e9..6.0e9).contains(&machine.clock_hz), "{machine:?}");
        let c = machine.costs;
        // A 512-bit multiply or add: between a quarter of a cycle and two on its own pipes,
        // as on every core with AVX-512 documented so far.
        assert!(
            (0.25..2.0).contains(&c.per_class[0].on_multiplies),
            "{machine:?}"
        );
        assert!((0.25..2.0).contains(&c.per_class[1].on_adds), "{machine:?}");
        // The paper's classes each take some pipe. A class that either pipe pair takes (blends
        // on Zen 4) adds nothing to a stream that fills only one of them, so the others may
        // read zero; none costs more than a few cycles.
        for (k, cost) in c.per_class.iter().enumerate() {
            if k < 5 {
                assert!(
                    cost.on_multiplies.max(cost.on_adds) > 0.2,
                    "{} {cost:?} in {machine:?}",
                    CLASS_NAMES[k]
                );
            }
            assert!(
                cost.on_multiplies.max(cost.on_adds) < 4.0,
                "{} {cost:?} in {machine:?}",
                CLASS_NAMES[k]
            );
        }
    }
}
