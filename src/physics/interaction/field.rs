//! External potentials: the terms w Σ_i W(t, x_i) of the energy, each with its weight w (1 applies
//! −∇W to every particle in full; the paper's eq. (E) has w = 1/n, the mean-field scaling). A
//! field may depend on time; then E does, and along the exact flow
//! dE/dt = ∂E/∂t − Σ_i |P(x_i, F_i)|², so E may rise by the field's work ∂E/∂t.

use crate::physics::vectors::Vector;

/// A sinusoidal part of a drive, f₁ sin(ωt + φ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillation<const D: usize = 2> {
    /// f₁.
    pub amplitude: Vector<D>,
    /// ω.
    pub angular_frequency: f64,
    /// φ.
    pub phase: f64,
}

/// The linear potential W(t, x) = −f(t)·x, a uniform drive f(t) = f₀ + f₁ sin(ωt + φ) on every
/// particle (constant without the oscillation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive<const D: usize = 2> {
    /// f₀.
    pub force: Vector<D>,
    /// f₁ sin(ωt + φ), if any.
    pub oscillation: Option<Oscillation<D>>,
    /// w, the weight of Σ_i W(t, x_i) in E.
    pub weight: f64,
}

impl<const D: usize> Drive<D> {
    /// A constant drive f with weight w.
    pub fn constant(force: Vector<D>, weight: f64) -> Drive<D> {
        Drive {
            force,
            oscillation: None,
            weight,
        }
    }

    /// f(t).
    pub fn force_at(&self, t: f64) -> Vector<D> {
        match self.oscillation {
            None => self.force,
            Some(o) => self.force + o.amplitude * (o.angular_frequency * t + o.phase).sin(),
        }
    }

    /// df/dt.
    pub fn rate_at(&self, t: f64) -> Vector<D> {
        match self.oscillation {
            None => Vector::<D>::zeros(),
            Some(o) => {
                o.amplitude * (o.angular_frequency * (o.angular_frequency * t + o.phase).cos())
            }
        }
    }

    /// W(t, p) = −f(t)·p.
    pub fn potential(&self, p: Vector<D>, t: f64) -> f64 {
        -self.force_at(t).dot(&p)
    }
}

/// The quadratic well W(x) = (k/2)|x − c|², pulling every particle towards c with force
/// −k(x − c).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Well<const D: usize = 2> {
    /// k.
    pub stiffness: f64,
    /// c.
    pub centre: Vector<D>,
    /// w, the weight of Σ_i W(x_i) in E.
    pub weight: f64,
}

/// One external term.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Field<const D: usize = 2> {
    /// A uniform drive, constant or oscillating.
    Drive(Drive<D>),
    /// A quadratic well.
    Well(Well<D>),
}

impl<const D: usize> Field<D> {
    /// w.
    pub fn weight(&self) -> f64 {
        match self {
            Field::Drive(d) => d.weight,
            Field::Well(w) => w.weight,
        }
    }

    /// W(t, p), without the weight.
    pub fn potential(&self, p: Vector<D>, t: f64) -> f64 {
        match self {
            Field::Drive(d) => d.potential(p, t),
            Field::Well(w) => 0.5 * w.stiffness * (p - w.centre).norm_squared(),
        }
    }

    /// −w ∇W(t, p): what the term adds to the force on a particle at p.
    pub fn force(&self, p: Vector<D>, t: f64) -> Vector<D> {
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
    pub fn power(&self, position_sum: Vector<D>, t: f64) -> f64 {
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
    use crate::physics::vectors::{Vec2, Vec3};

    /// −∇W and ∂W/∂t by central differences, in any dimension.
    fn check_derivatives<const D: usize>(fields: &[Field<D>], p: Vector<D>) {
        let (t, h) = (1.3, 1e-6);
        for field in fields {
            let w = field.weight();
            let f = field.force(p, t);
            for axis in 0..D {
                let mut e = Vector::<D>::zeros();
                e[axis] = h;
                let derivative =
                    w * (field.potential(p + e, t) - field.potential(p - e, t)) / (2.0 * h);
                assert!((f[axis] + derivative).abs() < 1e-8, "{field:?} axis {axis}");
            }
            let rate = w * (field.potential(p, t + h) - field.potential(p, t - h)) / (2.0 * h);
            assert!((field.power(p, t) - rate).abs() < 1e-8, "{field:?}");
        }
    }

    fn fields<const D: usize>(
        force: Vector<D>,
        amplitude: Vector<D>,
        centre: Vector<D>,
    ) -> [Field<D>; 2] {
        [
            Field::Drive(Drive {
                force,
                oscillation: Some(Oscillation {
                    amplitude,
                    angular_frequency: 2.0,
                    phase: 0.4,
                }),
                weight: 0.5,
            }),
            Field::Well(Well {
                stiffness: 3.0,
                centre,
                weight: 0.25,
            }),
        ]
    }

    #[test]
    fn forces_and_power_are_the_derivatives_of_the_potential_in_the_plane_and_in_space() {
        let plane = fields(
            Vec2::new(0.3, -0.2),
            Vec2::new(-0.5, 1.5),
            Vec2::new(0.1, 0.2),
        );
        check_derivatives(&plane, Vec2::new(0.7, -0.4));
        let space = fields(
            Vec3::new(0.3, -0.2, 0.9),
            Vec3::new(-0.5, 1.5, -0.7),
            Vec3::new(0.1, 0.2, -0.3),
        );
        check_derivatives(&space, Vec3::new(0.7, -0.4, 0.25));
    }
}
