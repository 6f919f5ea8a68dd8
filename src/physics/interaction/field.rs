//! External potentials: the terms w Σ_i W(t, x_i) of the energy, each with its weight w (1 applies
//! −∇W to every particle in full; the paper's eq. (E) has w = 1/n, the mean-field scaling). A
//! field may depend on time; then E does, and along the exact flow
//! dE/dt = ∂E/∂t − Σ_i |P(x_i, F_i)|², so E may rise by the field's work ∂E/∂t.

use crate::physics::vectors::Vec2;

/// A sinusoidal part of a drive, f₁ sin(ωt + φ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillation {
    /// f₁.
    pub amplitude: Vec2,
    /// ω.
    pub angular_frequency: f64,
    /// φ.
    pub phase: f64,
}

/// The linear potential W(t, x) = −f(t)·x, a uniform drive f(t) = f₀ + f₁ sin(ωt + φ) on every
/// particle (constant without the oscillation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// f₀.
    pub force: Vec2,
    /// f₁ sin(ωt + φ), if any.
    pub oscillation: Option<Oscillation>,
    /// w, the weight of Σ_i W(t, x_i) in E.
    pub weight: f64,
}

impl Drive {
    /// A constant drive f with weight w.
    pub fn constant(force: Vec2, weight: f64) -> Drive {
        Drive {
            force,
            oscillation: None,
            weight,
        }
    }

    /// f(t).
    pub fn force_at(&self, t: f64) -> Vec2 {
        match self.oscillation {
            None => self.force,
            Some(o) => self.force + o.amplitude * (o.angular_frequency * t + o.phase).sin(),
        }
    }

    /// df/dt.
    pub fn rate_at(&self, t: f64) -> Vec2 {
        match self.oscillation {
            None => Vec2::zeros(),
            Some(o) => {
                o.amplitude * (o.angular_frequency * (o.angular_frequency * t + o.phase).cos())
            }
        }
    }

    /// W(t, p) = −f(t)·p.
    pub fn potential(&self, p: Vec2, t: f64) -> f64 {
        -self.force_at(t).dot(&p)
    }
}

/// The quadratic well W(x) = (k/2)|x − c|², pulling every particle towards c with force
/// −k(x − c).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Well {
    /// k.
    pub stiffness: f64,
    /// c.
    pub centre: Vec2,
    /// w, the weight of Σ_i W(x_i) in E.
    pub weight: f64,
}

/// One external term.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Field {
    /// A uniform drive, constant or oscillating.
    Drive(Drive),
    /// A quadratic well.
    Well(Well),
}

impl Field {
    /// w.
    pub fn weight(&self) -> f64 {
        match self {
            Field::Drive(d) => d.weight,
            Field::Well(w) => w.weight,
        }
    }

    /// W(t, p), without the weight.
    pub fn potential(&self, p: Vec2, t: f64) -> f64 {
        match self {
            Field::Drive(d) => d.potential(p, t),
            Field::Well(w) => 0.5 * w.stiffness * (p - w.centre).norm_squared(),
        }
    }

    /// −w ∇W(t, p): what the term adds to the force on a particle at p.
    pub fn force(&self, p: Vec2, t: f64) -> Vec2 {
        match self {
            Field::Drive(d) => d.weight * d.force_at(t),
            Field::Well(w) => -(w.weight * w.stiffness) * (p - w.centre),
        }
    }

    /// Whether the force is the same at every point (then it is computed once per evaluation).
    pub fn is_uniform(&self) -> bool {
        matches!(self, Field::Drive(_))
    }

    /// Whether W depends on time.
    pub fn is_time_dependent(&self) -> bool {
        matches!(
            self,
            Field::Drive(Drive {
                oscillation: Some(_),
                ..
            })
        )
    }

    /// ∂/∂t of w Σ_i W(t, x_i), from the sum of the positions.
    pub fn power(&self, position_sum: Vec2, t: f64) -> f64 {
        match self {
            Field::Drive(d) => -d.weight * d.rate_at(t).dot(&position_sum),
            Field::Well(_) => 0.0,
        }
    }

    /// The largest angular frequency in the term (0 for a static one).
    pub fn angular_frequency(&self) -> f64 {
        match self {
            Field::Drive(Drive {
                oscillation: Some(o),
                ..
            }) => o.angular_frequency.abs(),
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forces_and_power_are_the_derivatives_of_the_potential() {
        let fields = [
            Field::Drive(Drive {
                force: Vec2::new(0.3, -0.2),
                oscillation: Some(Oscillation {
                    amplitude: Vec2::new(-0.5, 1.5),
                    angular_frequency: 2.0,
                    phase: 0.4,
                }),
                weight: 0.5,
            }),
            Field::Well(Well {
                stiffness: 3.0,
                centre: Vec2::new(0.1, 0.2),
                weight: 0.25,
            }),
        ];
        let (p, t, h) = (Vec2::new(0.7, -0.4), 1.3, 1e-6);
        for field in fields {
            let w = field.weight();
            let f = field.force(p, t);
            for axis in 0..2 {
                let mut e = Vec2::zeros();
                e[axis] = h;
                let derivative =
                    w * (field.potential(p + e, t) - field.potential(p - e, t)) / (2.0 * h);
                assert!((f[axis] + derivative).abs() < 1e-8, "{field:?} axis {axis}");
            }
            let rate = w * (field.potential(p, t + h) - field.potential(p, t - h)) / (2.0 * h);
            assert!((field.power(p, t) - rate).abs() < 1e-8, "{field:?}");
        }
    }
}
