//! Vectors of the plane and of space: one point, and one vector per particle.

use rayon::prelude::*;
use std::any::Any;

/// Points and vectors of R^D, for code written once for the plane and for space.
pub type Vector<const D: usize> = nalgebra::SVector<f64, D>;

/// Points and vectors of the plane.
pub type Vec2 = Vector<2>;

/// Points and vectors of space.
pub type Vec3 = Vector<3>;

/// One vector of R^D per particle, structure of arrays: the positions of a state, the forces on
/// it, a Runge–Kutta stage. The pair kernels stream `x`, `y` (and in space `z`) as separate
/// arrays. D is 2 (the default) or 3.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParticleVectors<const D: usize = 2> {
    /// First components, one per particle.
    pub x: Vec<f64>,
    /// Second components, one per particle.
    pub y: Vec<f64>,
    /// Third components, one per particle in space; empty in the plane.
    pub z: Vec<f64>,
}

/// Where the particles are.
pub type Positions<const D: usize = 2> = ParticleVectors<D>;

/// F_i = −∇_i E for every particle (or a stage's slope in an integrator).
pub type Forces<const D: usize = 2> = ParticleVectors<D>;

impl<const D: usize> ParticleVectors<D> {
    const DIMENSION_IS_TWO_OR_THREE: () = assert!(D == 2 || D == 3, "the plane or space");

    /// The vectors of `points`, in order.
    pub fn new(points: &[Vector<D>]) -> ParticleVectors<D> {
        let component = |k: usize| points.iter().map(|p| p[k]).collect();
        let () = Self::DIMENSION_IS_TWO_OR_THREE;
        ParticleVectors {
            x: component(0),
            y: component(1),
            z: if D == 3 { component(2) } else { Vec::new() },
        }
    }

    /// `n` zero vectors.
    pub fn zeros(n: usize) -> ParticleVectors<D> {
        let () = Self::DIMENSION_IS_TWO_OR_THREE;
        ParticleVectors {
            x: vec![0.0; n],
            y: vec![0.0; n],
            z: if D == 3 { vec![0.0; n] } else { Vec::new() },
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
    #[inline]
    pub fn get(&self, i: usize) -> Vector<D> {
        let mut v = Vector::<D>::zeros();
        v[0] = self.x[i];
        v[1] = self.y[i];
        if D == 3 {
            v[2] = self.z[i];
        }
        v
    }

    /// Sets particle `i`'s vector.
    #[inline]
    pub fn set(&mut self, i: usize, p: Vector<D>) {
        self.x[i] = p[0];
        self.y[i] = p[1];
        if D == 3 {
            self.z[i] = p[2];
        }
    }

    /// Every particle's vector, in order.
    pub fn iter(&self) -> impl Iterator<Item = Vector<D>> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }

    /// The `k`-th components of every particle (k < D).
    pub fn component(&self, k: usize) -> &[f64] {
        match k {
            0 => &self.x,
            1 => &self.y,
            _ => &self.z,
        }
    }

    /// Sets every particle's vector to `f(i)`, in parallel.
    pub fn par_set(&mut self, f: impl Fn(usize) -> Vector<D> + Sync + Send) {
        self.par_update(|i, _| (f(i), 0));
    }

    /// Replaces every particle's vector v_i by the first of `f(i, v_i)`, in parallel, and adds up
    /// the second (how many particles something happened to).
    pub fn par_update(
        &mut self,
        f: impl Fn(usize, Vector<D>) -> (Vector<D>, usize) + Sync + Send,
    ) -> usize {
        if D == 3 {
            (&mut self.x, &mut self.y, &mut self.z)
                .into_par_iter()
                .enumerate()
                .map(|(i, (x, y, z))| {
                    let mut v = Vector::<D>::zeros();
                    (v[0], v[1], v[2]) = (*x, *y, *z);
                    let (w, count) = f(i, v);
                    (*x, *y, *z) = (w[0], w[1], w[2]);
                    count
                })
                .sum()
        } else {
            (&mut self.x, &mut self.y)
                .into_par_iter()
                .enumerate()
                .map(|(i, (x, y))| {
                    let mut v = Vector::<D>::zeros();
                    (v[0], v[1]) = (*x, *y);
                    let (w, count) = f(i, v);
                    (*x, *y) = (w[0], w[1]);
                    count
                })
                .sum()
        }
    }

    /// The same vectors as the plane's when D = 2: the plane keeps kernels of its own (the
    /// AVX-512 tiles, the quadtree, the cell list). D is known when the code is compiled, so
    /// the check costs nothing.
    pub fn planar(&self) -> Option<&ParticleVectors<2>> {
        (self as &dyn Any).downcast_ref()
    }
}

/// |v| by `hypot`, one component at a time: free of overflow and underflow in the squares, and
/// in the plane exactly x.hypot(y), which the step control and the reports have always used.
#[inline]
pub fn length<const D: usize>(v: Vector<D>) -> f64 {
    v.iter().skip(1).fold(v[0], |sum, c| sum.hypot(*c))
}

/// `value` as the type `T` it is when the dimension is what the caller checked (the plane's
/// results handed back to code written for any dimension); `None` when it is not.
pub fn same_type<S: Any, T: Any>(value: S) -> Option<T> {
    let mut slot = Some(value);
    (&mut slot as &mut dyn Any)
        .downcast_mut::<Option<T>>()
        .and_then(Option::take)
}
