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

#[cfg(test)]
mod tests {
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
}
