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

use std::time::Instant;

/// The cycles of one 512-bit fused multiply-add from its inputs to its result on the cores with
/// AVX-512 (Skylake-SP to Sapphire Rapids, Zen 4).
const FMA_LATENCY: f64 = 4.0;

/// Tries of each timing, a fraction of a millisecond each.
const TRIES: usize = 30;

/// A kernel's inner loop as `scripts/count-kernel-ops` counts it: its vector operations per block
/// of 8 pairs by class, besides its one `vrsqrt14pd`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Count {
    /// Multiplies and fused multiply-adds.
    pub multiplies: f64,
    /// Adds and subtractions.
    pub adds: f64,
    /// Min and max.
    pub min_max: f64,
    /// Compares into a mask.
    pub compares: f64,
    /// Ordered pairs each computed pair stands for: 2 when it is added to both particles.
    pub ordered_per_pair: f64,
}

impl Count {
    /// Vector operations per block besides the `vrsqrt14pd`.
    pub fn operations(&self) -> f64 {
        self.multiplies + self.adds + self.min_max + self.compares
    }
}

/// A count of `multiplies`, `adds`, `min_max` and `compares` for pairs computed once each
/// (`ordered_per_pair` 1) or added to both particles (2).
const fn count(
    multiplies: u32,
    adds: u32,
    min_max: u32,
    compares: u32,
    ordered_per_pair: u32,
) -> Count {
    Count {
        multiplies: multiplies as f64,
        adds: adds as f64,
        min_max: min_max as f64,
        compares: compares as f64,
        ordered_per_pair: ordered_per_pair as f64,
    }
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

/// What one operation of a class costs: the cycles it adds to a stream of multiplies that fills
/// the pipes multiplies go to, and to a stream of adds that fills theirs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cost {
    /// Cycles added to the multiplies' pipes.
    pub on_multiplies: f64,
    /// Cycles added to the adds' pipes.
    pub on_adds: f64,
}

/// The measured cost of each class of operation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Costs {
    /// `vmulpd`, standing for every multiply and fused multiply-add (the same units on every
    /// core with AVX-512).
    pub multiply: Cost,
    /// `vaddpd`, standing for adds and subtractions.
    pub add: Cost,
    /// `vmaxpd`, standing for min and max.
    pub min_max: Cost,
    /// `vcmppd` into a mask register.
    pub compare: Cost,
    /// `vrsqrt14pd`.
    pub root: Cost,
}

impl Cost {
    /// The lesser of two measurements on each pipe.
    fn least(&self, other: &Cost) -> Cost {
        Cost {
            on_multiplies: self.on_multiplies.min(other.on_multiplies),
            on_adds: self.on_adds.min(other.on_adds),
        }
    }
}

impl Costs {
    /// The lesser of two measurements of each class on each pipe: a disturbed timing only adds
    /// to a cost.
    pub fn least(&self, other: &Costs) -> Costs {
        Costs {
            multiply: self.multiply.least(&other.multiply),
            add: self.add.least(&other.add),
            min_max: self.min_max.least(&other.min_max),
            compare: self.compare.least(&other.compare),
            root: self.root.least(&other.root),
        }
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
            // A disturbed timing only adds to a cost, so each is the least any thread measured.
            let costs = measured.iter().map(|m| m.1).reduce(|a, b| a.least(&b))?;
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
        let c = &self.costs;
        let on = |pipes: fn(&Cost) -> f64| {
            count.multiplies * pipes(&c.multiply)
                + count.adds * pipes(&c.add)
                + count.min_max * pipes(&c.min_max)
                + count.compares * pipes(&c.compare)
                + pipes(&c.root)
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
mod x86 {
    use super::{best_per_iteration, Cost, Costs, FMA_LATENCY};
    use std::arch::asm;

    const ITERATIONS: u64 = 20_000;

    /// Operations of each kind per loop of the cost measurements.
    const PER_LOOP: f64 = 12.0;

    /// The clock: each loop is 50 steps of one fused multiply-add that depends on the step
    /// before and one multiply that does not, so a step takes one FMA latency on any core
    /// (two operations in four cycles fill no core's pipes) while the 512-bit units stay busy.
    ///
    /// # Safety
    /// The CPU must support AVX-512F.
    #[target_feature(enable = "avx512f")]
    unsafe fn clock_loop(n: u64) {
        // SAFETY: AVX-512F, as the caller ensures; the loop touches only named registers.
        unsafe {
            asm!(
                "vxorpd zmm0, zmm0, zmm0",
                "vxorpd zmm6, zmm6, zmm6",
                "2:",
                ".rept 50",
                "vfmadd231pd zmm0, zmm6, zmm6",
                "vmulpd zmm1, zmm6, zmm6",
                ".endr",
                "dec {n}",
                "jnz 2b",
                n = inout(reg) n => _,
                out("zmm0") _, out("zmm1") _, out("zmm6") _,
                options(nostack, nomem),
            );
        }
    }

    /// A loop of `PER_LOOP` copies of the operations given (one, or two interleaved), each
    /// writing its own register from the constant zmm14 and zmm15, so that nothing waits on
    /// anything but the pipes. (`.rept` takes a literal: 12 is `PER_LOOP`.)
    macro_rules! stream {
        ($name:ident: $($op:literal),+) => {
            /// # Safety
            /// The CPU must support AVX-512F.
            #[target_feature(enable = "avx512f")]
            unsafe fn $name(n: u64) {
                // SAFETY: AVX-512F, as the caller ensures; the loop touches only named
                // registers.
                unsafe {
                    asm!(
                        "vxorpd zmm14, zmm14, zmm14",
                        "vxorpd zmm15, zmm15, zmm15",
                        "2:",
                        ".rept 12",
                        $($op,)+
                        ".endr",
                        "dec {n}",
                        "jnz 2b",
                        n = inout(reg) n => _,
                        out("zmm0") _, out("zmm8") _, out("zmm14") _, out("zmm15") _,
                        out("k1") _,
                        options(nostack, nomem),
                    );
                }
            }
        };
    }

    stream!(multiplies: "vmulpd zmm0, zmm15, zmm15");
    stream!(adds: "vaddpd zmm0, zmm15, zmm14");
    stream!(multiply_multiplies: "vmulpd zmm8, zmm15, zmm15", "vmulpd zmm0, zmm15, zmm15");
    stream!(multiply_adds: "vmulpd zmm8, zmm15, zmm15", "vaddpd zmm0, zmm15, zmm14");
    stream!(add_multiplies: "vaddpd zmm8, zmm15, zmm14", "vmulpd zmm0, zmm15, zmm15");
    stream!(add_adds: "vaddpd zmm8, zmm15, zmm14", "vaddpd zmm0, zmm15, zmm14");
    stream!(max_multiplies: "vmaxpd zmm8, zmm15, zmm14", "vmulpd zmm0, zmm15, zmm15");
    stream!(max_adds: "vmaxpd zmm8, zmm15, zmm14", "vaddpd zmm0, zmm15, zmm14");
    stream!(compare_multiplies: "vcmppd k1, zmm15, zmm14, 14", "vmulpd zmm0, zmm15, zmm15");
    stream!(compare_adds: "vcmppd k1, zmm15, zmm14, 14", "vaddpd zmm0, zmm15, zmm14");
    stream!(root_multiplies: "vrsqrt14pd zmm8, zmm15", "vmulpd zmm0, zmm15, zmm15");
    stream!(root_adds: "vrsqrt14pd zmm8, zmm15", "vaddpd zmm0, zmm15, zmm14");

    /// The clock, Hz, and the cost of each class: the cycles `PER_LOOP` of its operations add
    /// to a loop of as many multiplies and to one of as many adds (a small negative difference
    /// of two timings is noise, and read as zero).
    ///
    /// # Safety
    /// The CPU must support AVX-512F.
    pub unsafe fn measure() -> (f64, Costs) {
        // SAFETY (every loop): AVX-512F, as the caller ensures.
        let t = best_per_iteration(
            ITERATIONS,
            &[
                &|n| unsafe { clock_loop(n) },
                &|n| unsafe { multiplies(n) },
                &|n| unsafe { adds(n) },
                &|n| unsafe { multiply_multiplies(n) },
                &|n| unsafe { multiply_adds(n) },
                &|n| unsafe { add_multiplies(n) },
                &|n| unsafe { add_adds(n) },
                &|n| unsafe { max_multiplies(n) },
                &|n| unsafe { max_adds(n) },
                &|n| unsafe { compare_multiplies(n) },
                &|n| unsafe { compare_adds(n) },
                &|n| unsafe { root_multiplies(n) },
                &|n| unsafe { root_adds(n) },
            ],
        );
        let clock = 50.0 * FMA_LATENCY / t[0];
        let cost = |k: usize| Cost {
            on_multiplies: ((t[k] - t[1]) * clock / PER_LOOP).max(0.0),
            on_adds: ((t[k + 1] - t[2]) * clock / PER_LOOP).max(0.0),
        };
        (
            clock,
            Costs {
                multiply: cost(3),
                add: cost(5),
                min_max: cost(7),
                compare: cost(9),
                root: cost(11),
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two ports that take any operation, two per cycle (Intel's), with a reciprocal square
    /// root of 3 port slots.
    fn shared_ports() -> Costs {
        let half = Cost {
            on_multiplies: 0.5,
            on_adds: 0.5,
        };
        Costs {
            multiply: half,
            add: half,
            min_max: half,
            compare: half,
            root: Cost {
                on_multiplies: 1.5,
                on_adds: 1.5,
            },
        }
    }

    /// One pipe pair for multiplies, roots and compares, one for adds and min/max (Zen 4's).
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
        Costs {
            multiply,
            add,
            min_max: add,
            compare: multiply,
            root: multiply,
        }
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
        assert_eq!(EACH_PAIR_ONCE_FORCES.operations(), 19.0);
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
            (0.25..2.0).contains(&c.multiply.on_multiplies),
            "{machine:?}"
        );
        assert!((0.25..2.0).contains(&c.add.on_adds), "{machine:?}");
        // Every class takes some pipe.
        for cost in [c.multiply, c.add, c.min_max, c.compare, c.root] {
            assert!(
                cost.on_multiplies.max(cost.on_adds) > 0.2,
                "{cost:?} in {machine:?}"
            );
        }
    }
}
