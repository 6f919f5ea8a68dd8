//! Vectors of the plane and of space: one point, and one vector per particle.

/// Points and vectors of R^D, for code written once for the plane and for space.
pub type Vector<const D: usize> = nalgebra::SVector<f64, D>;

/// Points and vectors of the plane.
pub type Vec2 = Vector<2>;

/// Points and vectors of space.
pub type Vec3 = Vector<3>;

/// One vector of the plane per particle, structure of arrays: the positions of a state, the
/// forces on it, a Runge–Kutta stage. The pair kernels stream `x` and `y` as separate arrays.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParticleVectors {
    /// First components, one per particle.
    pub x: Vec<f64>,
    /// Second components, one per particle.
    pub y: Vec<f64>,
}

/// Where the particles are.
pub type Positions = ParticleVectors;

/// F_i = −∇_i E for every particle (or a stage's slope in an integrator).
pub type Forces = ParticleVectors;

impl ParticleVectors {
    /// The vectors of `points`, in order.
    pub fn new(points: &[Vec2]) -> ParticleVectors {
        ParticleVectors {
            x: points.iter().map(|p| p.x).collect(),
            y: points.iter().map(|p| p.y).collect(),
        }
    }

    /// `n` zero vectors.
    pub fn zeros(n: usize) -> ParticleVectors {
        ParticleVectors {
            x: vec![0.0; n],
            y: vec![0.0; n],
        }
    }

    /// The number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Particle `i`'s vector.
    pub fn get(&self, i: usize) -> Vec2 {
        Vec2::new(self.x[i], self.y[i])
    }

    /// Sets particle `i`'s vector.
    pub fn set(&mut self, i: usize, p: Vec2) {
        self.x[i] = p.x;
        self.y[i] = p.y;
    }

    /// Every particle's vector, in order.
    pub fn iter(&self) -> impl Iterator<Item = Vec2> + '_ {
        self.x.iter().zip(&self.y).map(|(&x, &y)| Vec2::new(x, y))
    }
}
