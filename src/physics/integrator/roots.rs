//! A bracketed root finder for the event times: the Illinois variant of regula falsi.

/// A root search stops after this many iterations even if its bracket is wider than
/// the width asked for (the Illinois method needs about ten for a simple root).
const MAX_ROOT_ITERATIONS: usize = 100;

/// A root of `f` in [lo, hi] with f(lo) < 0 ≤ f(hi), by the Illinois variant of regula falsi
/// (Dowell & Jarratt 1971); returns the end of the final bracket where f ≥ 0, so that the state
/// there is past the event.
pub fn bracketed_root(
    mut f: impl FnMut(f64) -> f64,
    (mut lo, mut f_lo): (f64, f64),
    (mut hi, mut f_hi): (f64, f64),
    width: f64,
) -> f64 {
    let mut last_side = 0;
    for _ in 0..MAX_ROOT_ITERATIONS {
        if hi - lo <= width {
            break;
        }
        let secant = hi - f_hi * (hi - lo) / (f_hi - f_lo);
        let c = if secant > lo && secant < hi {
            secant
        } else {
            0.5 * (lo + hi)
        };
        let f_c = f(c);
        if f_c >= 0.0 {
            (hi, f_hi) = (c, f_c);
            if last_side == 1 {
                f_lo *= 0.5;
            }
            last_side = 1;
        } else {
            (lo, f_lo) = (c, f_c);
            if last_side == -1 {
                f_hi *= 0.5;
            }
            last_side = -1;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_illinois_root_is_bracketed_from_above_to_the_width() {
        let mut calls = 0;
        let root = bracketed_root(
            |x: f64| {
                calls += 1;
                x.powi(3) - 0.3
            },
            (0.0, -0.3),
            (1.0, 0.7),
            1e-14,
        );
        let exact = 0.3f64.cbrt();
        assert!(root >= exact && root - exact < 1e-14, "{root} vs {exact}");
        assert!(calls < 20, "{calls} evaluations");
    }
}
