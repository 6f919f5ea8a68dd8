//! The pair potentials V(x) = V(|x|) of the interaction term 1/(n(n−1)) Σ_{i<j} V(x_i − x_j),
//! written as functions of the distance r: the potential V(r), the force factor
//! g(r) = −V'(r)/r (the pair pushes particle i by g(r)(x_i − x_j), so g > 0 repels), and the
//! curvature V''(r) that sets how fast a step must be to follow a close pair. Nothing here depends
//! on the dimension: r is a distance in any R^m.

use crate::physics::num::Num;

/// An interaction law, with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// Riesz V = r^(−s), s > 0; s = 1 is the paper's law (and in R³ the Coulomb law).
    Riesz {
        /// The exponent s.
        s: f64,
    },
    /// V = −log r, the Coulomb law of the plane (2D Coulomb or log gas).
    Log,
    /// Screened Coulomb (Yukawa) V = exp(−r/λ)/r.
    Yukawa {
        /// The screening length λ.
        length: f64,
    },
    /// A soft, bounded core V = ε exp(−r²/(2σ²)): particles may pass through each other.
    Gaussian {
        /// The height ε.
        strength: f64,
        /// The width σ.
        width: f64,
    },
    /// The attractive–repulsive power law of aggregation models, V = r^a/a − r^b/b with a > b,
    /// where an exponent 0 stands for log r (so b = 0 is the repulsion −log r, a = 0 the
    /// attraction log r).
    AttractRepel {
        /// The attraction exponent a.
        a: f64,
        /// The repulsion exponent b < a.
        b: f64,
    },
}

/// The paper's law, V(x) = 1/|x|.
pub const COULOMB: Law = Law::Riesz { s: 1.0 };

impl Default for Law {
    fn default() -> Law {
        COULOMB
    }
}

/// Why a law's parameters describe no law.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LawError {
    /// A parameter outside its range.
    #[error("{parameter} {reason}, got {}", Num(*value))]
    Parameter {
        /// The parameter's name as the scene file spells it.
        parameter: &'static str,
        /// What it must be.
        reason: &'static str,
        /// What it was.
        value: f64,
    },
}

fn check(
    parameter: &'static str,
    value: f64,
    ok: bool,
    reason: &'static str,
) -> Result<(), LawError> {
    if !value.is_finite() {
        Err(LawError::Parameter {
            parameter,
            reason: "must be a finite number",
            value,
        })
    } else if ok {
        Ok(())
    } else {
        Err(LawError::Parameter {
            parameter,
            reason,
            value,
        })
    }
}

/// r^p / p, or log r for p = 0 (its limit up to a constant).
fn power_over_exponent(r: f64, p: f64) -> f64 {
    if p == 0.0 {
        r.ln()
    } else {
        r.powf(p) / p
    }
}

impl Law {
    /// Checks the parameters: s > 0, λ > 0, ε and σ > 0, a > b (all finite).
    pub fn validate(&self) -> Result<(), LawError> {
        match *self {
            Law::Riesz { s } => {
                check("s", s, s > 0.0, "must be positive")?;
                check(
                    "s",
                    s,
                    (1.0 / s).is_finite(),
                    "is too small for f64: 1/s overflows",
                )
            }
            Law::Log => Ok(()),
            Law::Yukawa { length } => check("length", length, length > 0.0, "must be positive"),
            Law::Gaussian { strength, width } => {
                check("strength", strength, strength > 0.0, "must be positive")?;
                check("width", width, width > 0.0, "must be positive")?;
                // The kernels use 1/(2σ²) and ε/σ²: both must be finite numbers.
                check(
                    "width",
                    width,
                    (strength / (width * width)).is_finite(),
                    "is too small for f64: ε/σ² overflows",
                )
            }
            Law::AttractRepel { a, b } => {
                check("b", b, true, "must be finite")?;
                check("a", a, a > b, "must exceed the repulsion exponent b")
            }
        }
    }

    /// The law's name in scene files.
    pub fn name(&self) -> &'static str {
        match self {
            Law::Riesz { .. } => "riesz",
            Law::Log => "log",
            Law::Yukawa { .. } => "yukawa",
            Law::Gaussian { .. } => "gaussian",
            Law::AttractRepel { .. } => "attract-repel",
        }
    }

    /// Every law's name, the one place they are spelled.
    pub const NAMES: &'static [&'static str] =
        &["riesz", "log", "yukawa", "gaussian", "attract-repel"];

    /// The law as a formula with its parameters, for run summaries and legends.
    pub fn formula(&self) -> String {
        match *self {
            Law::Riesz { s: 1.0 } => "V = 1/|x|".to_string(),
            Law::Riesz { s } => format!("V = |x|^(−{})", Num(s)),
            Law::Log => "V = −log|x|".to_string(),
            Law::Yukawa { length } => format!("V = exp(−|x|/{})/|x|", Num(length)),
            Law::Gaussian { strength, width } => {
                format!("V = {} exp(−|x|²/(2·{}²))", Num(strength), Num(width))
            }
            Law::AttractRepel { a, b } => {
                let term = |p: f64| {
                    if p == 0.0 {
                        "log|x|".to_string()
                    } else {
                        format!("|x|^{}/{}", Num(p), Num(p))
                    }
                };
                format!("V = {} − {}", term(a), term(b))
            }
        }
    }

    /// V(r).
    pub fn potential(&self, r: f64) -> f64 {
        match *self {
            Law::Riesz { s } => r.powf(-s),
            Law::Log => -r.ln(),
            Law::Yukawa { length } => (-r / length).exp() / r,
            Law::Gaussian { strength, width } => strength * (-r * r / (2.0 * width * width)).exp(),
            Law::AttractRepel { a, b } => power_over_exponent(r, a) - power_over_exponent(r, b),
        }
    }

    /// g(r) = −V'(r)/r: the pair adds g(r)(x_i − x_j) to the force on particle i.
    pub fn force_factor(&self, r: f64) -> f64 {
        match *self {
            Law::Riesz { s } => s * r.powf(-s - 2.0),
            Law::Log => 1.0 / (r * r),
            Law::Yukawa { length } => (-r / length).exp() * (1.0 + r / length) / (r * r * r),
            Law::Gaussian { strength, width } => {
                strength / (width * width) * (-r * r / (2.0 * width * width)).exp()
            }
            Law::AttractRepel { a, b } => r.powf(b - 2.0) - r.powf(a - 2.0),
        }
    }

    /// |V''(r)|: how fast the pair force changes with the distance.
    pub fn curvature(&self, r: f64) -> f64 {
        match *self {
            Law::Riesz { s } => s * (s + 1.0) * r.powf(-s - 2.0),
            Law::Log => 1.0 / (r * r),
            Law::Yukawa { length } => {
                (-r / length).exp()
                    * (2.0 / (r * r * r) + 2.0 / (length * r * r) + 1.0 / (length * length * r))
            }
            Law::Gaussian { strength, width } => {
                let u = r * r / (width * width);
                strength / (width * width) * (-0.5 * u).exp() * (u - 1.0).abs()
            }
            Law::AttractRepel { a, b } => {
                ((a - 1.0) * r.powf(a - 2.0) - (b - 1.0) * r.powf(b - 2.0)).abs()
            }
        }
    }

    /// Whether V blows up when two particles meet, so that they never do (Section 3 of the
    /// paper); a bounded V lets them pass through each other and needs no collapse stop.
    pub fn is_singular(&self) -> bool {
        match *self {
            Law::Riesz { .. } | Law::Log | Law::Yukawa { .. } => true,
            Law::Gaussian { .. } => false,
            Law::AttractRepel { b, .. } => b <= 0.0,
        }
    }

    /// Whether the force |V'(r)| stays bounded as r → 0: the Gaussian core, and r^a/a − r^b/b
    /// for b ≥ 1 (whose force r^(b−1) − r^(a−1) then stays finite). Only such a law may attract
    /// (a negative strength) without pulling particles onto one point in finite time.
    pub fn has_bounded_force(&self) -> bool {
        match *self {
            Law::Gaussian { .. } => true,
            Law::AttractRepel { b, .. } => b >= 1.0,
            Law::Riesz { .. } | Law::Log | Law::Yukawa { .. } => false,
        }
    }

    /// Whether the force factor g stays finite at r = 0, so that the kernels need not exclude
    /// coincident particles (only the Gaussian core: every other g blows up or is undefined).
    pub fn is_smooth_at_origin(&self) -> bool {
        matches!(self, Law::Gaussian { .. })
    }

    /// V(0) for a bounded law that is finite there.
    pub fn potential_at_origin(&self) -> Option<f64> {
        match *self {
            Law::Gaussian { strength, .. } => Some(strength),
            Law::AttractRepel { a, b } if b > 0.0 && a > 0.0 => Some(0.0),
            _ => None,
        }
    }

    /// Whether the law decays fast enough that a cut-off at a few widths loses nothing
    /// measurable (the Gaussian core), so that a cell list rather than a tree sums it fast.
    pub fn is_short_range(&self) -> bool {
        matches!(self, Law::Gaussian { .. })
    }

    /// Whether this is the paper's law, whose kernels and tree code are specialised.
    pub fn is_coulomb(&self) -> bool {
        *self == COULOMB
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn laws() -> Vec<Law> {
        vec![
            COULOMB,
            Law::Riesz { s: 0.5 },
            Law::Riesz { s: 2.5 },
            Law::Log,
            Law::Yukawa { length: 0.3 },
            Law::Gaussian {
                strength: 2.0,
                width: 0.2,
            },
            Law::AttractRepel { a: 2.0, b: 0.0 },
            Law::AttractRepel { a: 1.5, b: -0.5 },
            Law::AttractRepel { a: 0.0, b: -1.0 },
            Law::AttractRepel { a: 3.0, b: 1.5 },
        ]
    }

    #[test]
    fn force_factor_and_curvature_are_the_derivatives_of_the_potential() {
        for law in laws() {
            for r in [0.05, 0.3, 1.0, 2.7] {
                let h = 1e-5 * r;
                let first = (law.potential(r + h) - law.potential(r - h)) / (2.0 * h);
                let second = (law.potential(r + h) - 2.0 * law.potential(r) + law.potential(r - h))
                    / (h * h);
                let g = law.force_factor(r);
                // Relative, and absolute where g passes through 0 (an equilibrium distance).
                assert!(
                    (g + first / r).abs() <= 1e-7 * g.abs() + 1e-9 / (r * r),
                    "{law:?} r={r}: g {g} against {}",
                    -first / r
                );
                assert!(
                    (law.curvature(r) - second.abs()).abs() <= 1e-4 * second.abs().max(1e-3),
                    "{law:?} r={r}: V'' {} against {second}",
                    law.curvature(r)
                );
            }
        }
    }

    #[test]
    fn bad_parameters_name_the_parameter() {
        for (law, parameter) in [
            (Law::Riesz { s: 0.0 }, "s"),
            (Law::Riesz { s: -1.0 }, "s"),
            (Law::Riesz { s: f64::NAN }, "s"),
            (Law::Yukawa { length: 0.0 }, "length"),
            (
                Law::Gaussian {
                    strength: 1.0,
                    width: 0.0,
                },
                "width",
            ),
            (
                Law::Gaussian {
                    strength: -1.0,
                    width: 1.0,
                },
                "strength",
            ),
            (Law::AttractRepel { a: 1.0, b: 1.0 }, "a"),
            (Law::AttractRepel { a: 0.0, b: 2.0 }, "a"),
        ] {
            match law.validate() {
                Err(LawError::Parameter { parameter: p, .. }) => assert_eq!(p, parameter),
                other => panic!("{law:?}: {other:?}"),
            }
        }
        for law in laws() {
            law.validate().unwrap();
        }
    }

    #[test]
    fn bounded_laws_are_those_finite_at_the_origin() {
        for law in laws() {
            let growth = (law.potential(1e-12) - law.potential(1e-6)).abs();
            assert_eq!(
                law.is_singular(),
                growth > 1.0,
                "{law:?}: V grew by {growth}"
            );
        }
    }
}
