//! Numbers as messages show them: `{}` of an f64 writes every digit of 1e300 (301 of them) and of
//! 1e-300, so messages use [`Num`], which switches to scientific notation outside a readable
//! range and otherwise prints the shortest text that reads back as the same number.

use std::fmt;

/// An f64 for a message: `0.5`, `3000`, `1e300`, `1.349e-19`, `NaN`, `inf`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        let magnitude = x.abs();
        if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&magnitude) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// An energy as the run's summary prints it: nine decimals (`0.757965364`), or ten significant
/// digits in scientific notation where nine decimals would print hundreds of digits or none
/// (`5.000000000e299`, `1.234567890e-7`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy9(pub f64);

impl fmt::Display for Energy9 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&x.abs()) {
            write!(f, "{x:.9}")
        } else {
            write!(f, "{x:.9e}")
        }
    }
}

/// An f64 to four significant digits, for values that are measured rather than given: `0.06422`,
/// `3000`, `2.22e-13`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Approx(pub f64);

impl fmt::Display for Approx {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() {
            return write!(f, "{x}");
        }
        let rounded: f64 = format!("{x:.3e}").parse().unwrap_or(x);
        Num(rounded).fmt(f)
    }
}

/// "1 step", "3 steps": a count with its noun in the right number.
pub fn counted(count: u64, noun: &str) -> String {
    if count == 1 {
        format!("1 {noun}")
    } else {
        format!("{count} {noun}s")
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn energies_print_nine_decimals_or_ten_digits() {
        use super::Energy9;
        assert_eq!(Energy9(0.7579653641).to_string(), "0.757965364");
        assert_eq!(Energy9(-9.4722701234).to_string(), "-9.472270123");
        assert_eq!(Energy9(5e299).to_string(), "5.000000000e299");
        assert_eq!(Energy9(1.23456789012e-7).to_string(), "1.234567890e-7");
        assert_eq!(Energy9(0.0).to_string(), "0.000000000");
    }

    use super::*;

    #[test]
    fn extreme_numbers_stay_short_and_ordinary_ones_read_as_usual() {
        for (x, text) in [
            (0.5, "0.5"),
            (3000.0, "3000"),
            (-2.0, "-2"),
            (0.0, "0"),
            (1e300, "1e300"),
            (1e-300, "1e-300"),
            (1.349e-19, "1.349e-19"),
            (-2.5e20, "-2.5e20"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
            (f64::MAX, "1.7976931348623157e308"),
        ] {
            assert_eq!(Num(x).to_string(), text);
            if x.is_finite() {
                assert_eq!(Num(x).to_string().parse::<f64>().unwrap(), x);
            }
        }
    }

    #[test]
    fn measured_numbers_keep_four_digits() {
        for (x, text) in [
            (0.06422470088893448, "0.06422"),
            (3000.0, "3000"),
            (2.220446049250313e-13, "2.22e-13"),
            (123456789.0, "123500000"),
            (-1.5e300, "-1.5e300"),
        ] {
            assert_eq!(Approx(x).to_string(), text);
        }
    }

    #[test]
    fn counts_say_one_step_and_many_steps() {
        assert_eq!(counted(1, "step"), "1 step");
        assert_eq!(counted(0, "step"), "0 steps");
        assert_eq!(counted(12, "rk4 step"), "12 rk4 steps");
    }
}
