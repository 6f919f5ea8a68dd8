//! What a pair sum yields per target: Σ (x_i − x_j)/r³ (the force of the 1/|x| law before its
//! prefactor), Σ 1/r (the potential) and max 1/r (the nearest neighbour), for one target or for
//! all of them.

use crate::physics::vectors::Vector;

/// The sums for one target over its sources; `nearest_inverse` gives the distance of its nearest
/// neighbour at the cost of one max per pair.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TargetSums {
    /// Σ_j (x_i − x_j)/r³.
    pub fx: f64,
    /// Σ_j (y_i − y_j)/r³.
    pub fy: f64,
    /// Σ_j 1/r.
    pub potential: f64,
    /// max_j 1/r.
    pub nearest_inverse: f64,
}

impl TargetSums {
    /// The planar sums of a kernel written for any dimension, which returns the force sums by
    /// component, Σ 1/r and max 1/r.
    pub fn in_plane((force, potential, nearest_inverse): ([f64; 3], f64, f64)) -> TargetSums {
        TargetSums {
            fx: force[0],
            fy: force[1],
            potential,
            nearest_inverse,
        }
    }
}

/// Sums of every target over all others (by the pairwise kernel or the tree code), in the
/// particles' order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PairSums<const D: usize = 2> {
    /// Σ_j (x_i − x_j)/r³.
    pub x: Vec<f64>,
    /// Σ_j (y_i − y_j)/r³.
    pub y: Vec<f64>,
    /// Σ_j (z_i − z_j)/r³ in space; empty in the plane.
    pub z: Vec<f64>,
    /// Σ_j 1/r (zero unless asked for). The each-pair-once sum adds each pair to the earlier
    /// particle alone, twice: its entries are not each particle's own sum, but they add up
    /// over the particles to Σ_i Σ_{j≠i} 1/r as every other summation's do, all the energy needs.
    pub potential: Vec<f64>,
    /// max_j 1/r (zero unless asked for); from the tree, over the neighbouring leaves, where the
    /// nearest neighbour lies unless a particle is far from every other one; from the
    /// each-pair-once sum over the later particles j > i alone, so that the largest entry is
    /// still the closest pair's and the first particle holding it is that pair's earlier one.
    pub nearest_inverse: Vec<f64>,
}

impl<const D: usize> PairSums<D> {
    /// All sums zero, for `n` targets.
    pub fn zeros(n: usize) -> PairSums<D> {
        PairSums {
            x: vec![0.0; n],
            y: vec![0.0; n],
            z: if D == 3 { vec![0.0; n] } else { Vec::new() },
            potential: vec![0.0; n],
            nearest_inverse: vec![0.0; n],
        }
    }

    /// Target i's force sum as a vector.
    #[inline]
    pub fn force(&self, i: usize) -> Vector<D> {
        let mut v = Vector::<D>::zeros();
        v[0] = self.x[i];
        v[1] = self.y[i];
        if D == 3 {
            v[2] = self.z[i];
        }
        v
    }
}
