//! The roofline of the AVX-512 pair kernels: the pairs per second the two 512-bit vector ports
//! allow, from each kernel's vector operations per block of 8 pairs (counted in the machine code
//! by `scripts/count-kernel-ops`) and the clock measured here under load, so that `confine bench`
//! can say what fraction of it each kernel reaches. This machine's virtual CPUs expose no cycle
//! counters, so the clock is timed on a chain of dependent fused multiply-adds of known latency.

use std::time::Instant;

/// The cycles of one 512-bit fused multiply-add from its inputs to its result on the cores with
/// AVX-512 (Skylake-SP to Sapphire Rapids, Zen 4).
const FMA_LATENCY: f64 = 4.0;

/// Tries of each timing, a few milliseconds each.
const TRIES: usize = 30;

/// Vector operations per cycle: ports 0 and 5 take 512-bit work.
pub const VECTOR_PORTS: f64 = 2.0;

/// A kernel's inner loop as `scripts/count-kernel-ops` counts it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Count {
    /// Vector operations per block of 8 pairs besides the one `vrsqrt14pd`.
    pub operations: f64,
    /// Ordered pairs each computed pair stands for: 2 when it is added to both particles.
    pub ordered_per_pair: f64,
}

/// The per-target kernel with the energy's sums, two Newton steps.
pub const PER_TARGET: Count = Count {
    operations: 17.0,
    ordered_per_pair: 1.0,
};

/// The each-pair-once tile with the energy's sums (the first RK4 stage and every logged step),
/// which go to the target alone.
pub const EACH_PAIR_ONCE: Count = Count {
    operations: 21.0,
    ordered_per_pair: 2.0,
};

/// The each-pair-once tile, forces only (three of the four RK4 stages).
pub const EACH_PAIR_ONCE_FORCES: Count = Count {
    operations: 19.0,
    ordered_per_pair: 2.0,
};

/// The tree's near-field tile (one Newton step) with the energy's sums.
pub const NEAR_FIELD_PAIRS: Count = Count {
    operations: 20.0,
    ordered_per_pair: 2.0,
};

/// The tree's near-field tile, forces only.
pub const NEAR_FIELD_PAIRS_FORCES: Count = Count {
    operations: 16.0,
    ordered_per_pair: 2.0,
};

/// The per-target kernel in space (1/|x|, the Coulomb law) with the energy's sums.
pub const SPACE_PER_TARGET: Count = Count {
    operations: 20.0,
    ordered_per_pair: 1.0,
};

/// The per-target kernel in space, forces only.
pub const SPACE_PER_TARGET_FORCES: Count = Count {
    operations: 18.0,
    ordered_per_pair: 1.0,
};

/// The each-pair-once tile in space (the Coulomb law) with the energy's sums, to the target
/// alone.
pub const SPACE_EACH_PAIR_ONCE: Count = Count {
    operations: 26.0,
    ordered_per_pair: 2.0,
};

/// The each-pair-once tile in space, forces only.
pub const SPACE_EACH_PAIR_ONCE_FORCES: Count = Count {
    operations: 24.0,
    ordered_per_pair: 2.0,
};

/// What the machine does under load on every thread, measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Machine {
    /// The core clock, Hz, while every thread keeps three quarters of the vector ports busy.
    pub clock_hz: f64,
    /// Port slots one `vrsqrt14pd` of 8 lanes takes, from the time it adds to a stream of
    /// multiplies.
    pub rsqrt_slots: f64,
    /// Threads the kernels run on.
    pub threads: usize,
}

impl Machine {
    /// The measurement, on CPUs with AVX-512; `None` elsewhere.
    pub fn measure() -> Option<Machine> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx512f") {
            // Every thread at once, as the kernels run: a lone core may clock higher.
            let measured: Vec<(f64, f64)> = rayon::broadcast(|_| {
                // SAFETY: AVX-512F was detected above.
                unsafe {
                    let clock = x86::clock_hz();
                    (clock, x86::rsqrt_slots(clock))
                }
            });
            let threads = measured.len();
            let mean =
                |f: fn(&(f64, f64)) -> f64| measured.iter().map(f).sum::<f64>() / threads as f64;
            return Some(Machine {
                clock_hz: mean(|m| m.0),
                rsqrt_slots: mean(|m| m.1),
                threads,
            });
        }
        None
    }

    /// The most ordered pairs per second a kernel with `count` can reach on every thread.
    pub fn roofline(&self, count: Count) -> f64 {
        let slots_per_block = count.operations + self.rsqrt_slots;
        self.threads as f64 * self.clock_hz * VECTOR_PORTS / slots_per_block
            * 8.0
            * count.ordered_per_pair
    }
}

/// Times `f`, which runs `iterations` loops, at its best of many short tries, in seconds per
/// loop: a try that another process shared the core with takes longer, and some of the tries
/// fall between the scheduler's slices.
fn best_per_iteration(iterations: u64, f: impl Fn(u64)) -> f64 {
    (0..TRIES)
        .map(|_| {
            let started = Instant::now();
            f(iterations);
            started.elapsed().as_secs_f64() / iterations as f64
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{best_per_iteration, FMA_LATENCY, VECTOR_PORTS};
    use std::arch::asm;

    const ITERATIONS: u64 = 20_000;

    /// The clock: each loop is 50 steps of six chains of dependent fused multiply-adds on
    /// zeros, so a step takes one FMA latency and keeps 6 of the 8 port slots busy, the load
    /// the kernels put on the ports.
    ///
    /// # Safety
    /// The CPU must support AVX-512F.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn clock_hz() -> f64 {
        let seconds = best_per_iteration(ITERATIONS, |n| {
            // SAFETY: AVX-512F, as the caller ensures; the loop touches only named registers.
            unsafe {
                asm!(
                    "vxorpd zmm0, zmm0, zmm0",
                    "vxorpd zmm1, zmm1, zmm1",
                    "vxorpd zmm2, zmm2, zmm2",
                    "vxorpd zmm3, zmm3, zmm3",
                    "vxorpd zmm4, zmm4, zmm4",
                    "vxorpd zmm5, zmm5, zmm5",
                    "vxorpd zmm6, zmm6, zmm6",
                    "2:",
                    ".rept 50",
                    "vfmadd231pd zmm0, zmm6, zmm6",
                    "vfmadd231pd zmm1, zmm6, zmm6",
                    "vfmadd231pd zmm2, zmm6, zmm6",
                    "vfmadd231pd zmm3, zmm6, zmm6",
                    "vfmadd231pd zmm4, zmm6, zmm6",
                    "vfmadd231pd zmm5, zmm6, zmm6",
                    ".endr",
                    "dec {n}",
                    "jnz 2b",
                    n = inout(reg) n => _,
                    out("zmm0") _, out("zmm1") _, out("zmm2") _, out("zmm3") _,
                    out("zmm4") _, out("zmm5") _, out("zmm6") _,
                    options(nostack, nomem),
                );
            }
        });
        50.0 * FMA_LATENCY / seconds
    }

    /// The port slots of one `vrsqrt14pd`: 8 of them with 16 independent multiplies per loop
    /// fill the two ports for (8 s + 16) / 2 cycles, s the slots of one, at `clock` Hz.
    ///
    /// # Safety
    /// The CPU must support AVX-512F.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn rsqrt_slots(clock: f64) -> f64 {
        let seconds = best_per_iteration(ITERATIONS, |n| {
            // SAFETY: as above.
            unsafe {
                asm!(
                    "vxorpd zmm8, zmm8, zmm8",
                    "2:",
                    ".rept 10",
                    "vrsqrt14pd zmm0, zmm8",
                    "vmulpd zmm10, zmm8, zmm8",
                    "vmulpd zmm11, zmm8, zmm8",
                    "vrsqrt14pd zmm1, zmm8",
                    "vmulpd zmm12, zmm8, zmm8",
                    "vmulpd zmm13, zmm8, zmm8",
                    "vrsqrt14pd zmm2, zmm8",
                    "vmulpd zmm14, zmm8, zmm8",
                    "vmulpd zmm15, zmm8, zmm8",
                    "vrsqrt14pd zmm3, zmm8",
                    "vmulpd zmm10, zmm8, zmm8",
                    "vmulpd zmm11, zmm8, zmm8",
                    "vrsqrt14pd zmm4, zmm8",
                    "vmulpd zmm12, zmm8, zmm8",
                    "vmulpd zmm13, zmm8, zmm8",
                    "vrsqrt14pd zmm5, zmm8",
                    "vmulpd zmm14, zmm8, zmm8",
                    "vmulpd zmm15, zmm8, zmm8",
                    "vrsqrt14pd zmm6, zmm8",
                    "vmulpd zmm10, zmm8, zmm8",
                    "vmulpd zmm11, zmm8, zmm8",
                    "vrsqrt14pd zmm7, zmm8",
                    "vmulpd zmm12, zmm8, zmm8",
                    "vmulpd zmm13, zmm8, zmm8",
                    ".endr",
                    "dec {n}",
                    "jnz 2b",
                    n = inout(reg) n => _,
                    out("zmm0") _, out("zmm1") _, out("zmm2") _, out("zmm3") _,
                    out("zmm4") _, out("zmm5") _, out("zmm6") _, out("zmm7") _,
                    out("zmm8") _, out("zmm10") _, out("zmm11") _, out("zmm12") _,
                    out("zmm13") _, out("zmm14") _, out("zmm15") _,
                    options(nostack, nomem),
                );
            }
        });
        let cycles_per_eight = seconds * clock / 10.0;
        (cycles_per_eight * VECTOR_PORTS - 16.0) / 8.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_roofline_is_the_ports_over_the_slots_a_block_takes() {
        let machine = Machine {
            clock_hz: 3.0e9,
            rsqrt_slots: 3.0,
            threads: 2,
        };
        // 22 slots per 8 pairs, each standing for 2 ordered pairs: 2 × 3e9 × 2 / 22 × 16.
        let expected = 2.0 * 3.0e9 * 2.0 / 22.0 * 16.0;
        assert!((machine.roofline(EACH_PAIR_ONCE_FORCES) - expected).abs() < 1.0);
        assert!(machine.roofline(EACH_PAIR_ONCE) < machine.roofline(EACH_PAIR_ONCE_FORCES));
    }

    #[test]
    fn the_measured_clock_and_root_are_plausible_where_avx512_runs() {
        let Some(machine) = Machine::measure() else {
            return;
        };
        assert!((0.8e9..6.0e9).contains(&machine.clock_hz), "{machine:?}");
        // One to four slots on every core with AVX-512 documented so far.
        assert!((0.5..5.0).contains(&machine.rsqrt_slots), "{machine:?}");
    }
}
