//! The measurements behind the rooflines: the clock on a chain of dependent FMAs, and each
//! class's cost against streams that fill the multiplies' and the adds' pipes.

use super::{best_per_iteration, Cost, Costs, CLASSES, FMA_LATENCY};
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

/// A loop of `PER_LOOP` copies of the operations given (`copies` of the class measured,
/// interleaved with as many of the stream's), each writing a register of its own from the
/// constant zmm14 and zmm15, so that nothing waits on anything but the pipes. (`.rept`
/// takes a literal: 12 is `PER_LOOP`.)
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
                    out("zmm0") _, out("zmm1") _, out("zmm2") _, out("zmm3") _,
                    out("zmm4") _, out("zmm5") _, out("zmm6") _, out("zmm7") _,
                    out("zmm8") _, out("zmm9") _, out("zmm14") _, out("zmm15") _,
                    out("k1") _,
                    options(nostack, nomem),
                );
            }
        }
    };
}

/// A class measured against the multiplies' stream and the adds': the two loops, with the
/// operations of the class in each turn of `.rept`.
macro_rules! class {
    ($with_multiplies:ident, $with_adds:ident: $($op:literal),+) => {
        stream!($with_multiplies: $($op, "vmulpd zmm0, zmm15, zmm15"),+);
        stream!($with_adds: $($op, "vaddpd zmm0, zmm15, zmm14"),+);
    };
}

stream!(multiplies: "vmulpd zmm0, zmm15, zmm15");
stream!(adds: "vaddpd zmm0, zmm15, zmm14");
class!(multiply_multiplies, multiply_adds: "vmulpd zmm8, zmm15, zmm15");
class!(add_multiplies, add_adds: "vaddpd zmm8, zmm15, zmm14");
class!(max_multiplies, max_adds: "vmaxpd zmm8, zmm15, zmm14");
class!(compare_multiplies, compare_adds: "vcmppd k1, zmm15, zmm14, 14");
class!(root_multiplies, root_adds: "vrsqrt14pd zmm8, zmm15");
class!(reciprocal_multiplies, reciprocal_adds: "vrcp14pd zmm8, zmm15");
// vpermt2pd overwrites its first table, so eight registers take turns: with four, each one's
// next permute came before the last one's result and its latency showed (0.55–0.58 cycles a
// permute on each side, against 0.35–0.49 with eight or twelve).
class!(
    permute_multiplies, permute_adds:
    "vpermt2pd zmm1, zmm14, zmm15",
    "vpermt2pd zmm2, zmm14, zmm15",
    "vpermt2pd zmm3, zmm14, zmm15",
    "vpermt2pd zmm4, zmm14, zmm15",
    "vpermt2pd zmm5, zmm14, zmm15",
    "vpermt2pd zmm6, zmm14, zmm15",
    "vpermt2pd zmm7, zmm14, zmm15",
    "vpermt2pd zmm9, zmm14, zmm15"
);
class!(scale_multiplies, scale_adds: "vscalefpd zmm8, zmm15, zmm14");
class!(exponent_multiplies, exponent_adds: "vgetexppd zmm8, zmm15");
class!(mantissa_multiplies, mantissa_adds: "vgetmantpd zmm8, zmm15, 0");
class!(shift_multiplies, shift_adds: "vpsrlq zmm8, zmm15, 48");
class!(blend_multiplies, blend_adds: "vblendmpd zmm8 {{k1}}, zmm15, zmm14");

/// The copies of its operation in each turn of a class's loops, by class; the permutes
/// take eight.
const COPIES: [f64; CLASSES] = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 8.0, 1.0, 1.0, 1.0, 1.0, 1.0];

/// The clock, Hz, and the cost of each class: the cycles its operations add to a loop of as
/// many multiplies and to one of as many adds (a small negative difference of two timings is
/// noise, and read as zero).
///
/// # Safety
/// The CPU must support AVX-512F.
pub unsafe fn measure() -> (f64, Costs) {
    // SAFETY (every loop): AVX-512F, as the caller ensures.
    let classes: [[&dyn Fn(u64); 2]; CLASSES] = [
        [&|n| unsafe { multiply_multiplies(n) }, &|n| unsafe {
            multiply_adds(n)
        }],
        [&|n| unsafe { add_multiplies(n) }, &|n| unsafe {
            add_adds(n)
        }],
        [&|n| unsafe { max_multiplies(n) }, &|n| unsafe {
            max_adds(n)
        }],
        [&|n| unsafe { compare_multiplies(n) }, &|n| unsafe {
            compare_adds(n)
        }],
        [&|n| unsafe { root_multiplies(n) }, &|n| unsafe {
            root_adds(n)
        }],
        [&|n| unsafe { reciprocal_multiplies(n) }, &|n| unsafe {
            reciprocal_adds(n)
        }],
        [&|n| unsafe { permute_multiplies(n) }, &|n| unsafe {
            permute_adds(n)
        }],
        [&|n| unsafe { scale_multiplies(n) }, &|n| unsafe {
            scale_adds(n)
        }],
        [&|n| unsafe { exponent_multiplies(n) }, &|n| unsafe {
            exponent_adds(n)
        }],
        [&|n| unsafe { mantissa_multiplies(n) }, &|n| unsafe {
            mantissa_adds(n)
        }],
        [&|n| unsafe { shift_multiplies(n) }, &|n| unsafe {
            shift_adds(n)
        }],
        [&|n| unsafe { blend_multiplies(n) }, &|n| unsafe {
            blend_adds(n)
        }],
    ];
    let mut loops: Vec<&dyn Fn(u64)> = vec![
        &|n| unsafe { clock_loop(n) },
        &|n| unsafe { multiplies(n) },
        &|n| unsafe { adds(n) },
    ];
    loops.extend(classes.iter().flatten());
    let t = best_per_iteration(ITERATIONS, &loops);
    let clock = 50.0 * FMA_LATENCY / t[0];
    let cost = |k: usize| {
        let (copies, [with_multiplies, with_adds]) = (COPIES[k], [t[3 + 2 * k], t[4 + 2 * k]]);
        let added = |with: f64, alone: f64| {
            ((with - copies * alone) * clock / (copies * PER_LOOP)).max(0.0)
        };
        Cost {
            on_multiplies: added(with_multiplies, t[1]),
            on_adds: added(with_adds, t[2]),
        }
    };
    (
        clock,
        Costs {
            per_class: std::array::from_fn(cost),
        },
    )
}
