//! The Dormand–Prince 5(4) pair (Dormand & Prince 1980) with its continuous extension of order 4
//! (Hairer, Nørsett & Wanner, Solving ODEs I, Section II.6): the coefficients, the combination of
//! stages, the error estimate and the dense output between a step's two ends.

use crate::physics::vectors::{ParticleVectors, Positions, Vector};

/// Stages of the pair; the seventh is the slope at the step's end (first same as last).
pub const STAGES: usize = 7;

/// c_s: where in the step stage s is evaluated.
pub const NODES: [f64; STAGES] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];

/// a_sj, the row of stage s (j < s).
pub const COUPLING: [&[f64]; STAGES] = [
    &[],
    &[0.2],
    &[3.0 / 40.0, 9.0 / 40.0],
    &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
    &[
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
    ],
    &[
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
    ],
    &[
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];

/// The fifth-order weights: the last row of the coupling (the seventh stage, the slope at the
/// end, has weight 0).
pub const WEIGHTS: &[f64] = COUPLING[STAGES - 1];

/// Fifth- minus fourth-order weights: Δt Σ_s e_s k_s estimates the local error of the
/// fourth-order solution, and so bounds that of the fifth-order one that is kept.
pub const ERROR_WEIGHTS: [f64; STAGES] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// The weights of the continuous extension's last coefficient (Hairer's `d` of DOPRI5).
const DENSE_WEIGHTS: [f64; STAGES] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// `base + dt Σ_j weights_j slopes_j` for every particle, into `out`.
pub fn combine<const D: usize>(
    out: &mut Positions<D>,
    base: &Positions<D>,
    dt: f64,
    weights: &[f64],
    slopes: &[ParticleVectors<D>],
) {
    out.par_set(|i| {
        let mut sum = Vector::<D>::zeros();
        for (w, k) in weights.iter().zip(slopes) {
            sum += *w * k.get(i);
        }
        base.get(i) + dt * sum
    });
}

/// The local error estimate of particle `i` in a step of `dt`.
pub fn local_error<const D: usize>(i: usize, dt: f64, slopes: &[ParticleVectors<D>]) -> Vector<D> {
    let mut e = Vector::<D>::zeros();
    for (w, k) in ERROR_WEIGHTS.iter().zip(slopes) {
        e += *w * k.get(i);
    }
    dt * e
}

/// One particle's path through a step: the quartic through both ends with the slopes of the
/// pair's continuous extension.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DensePath<const D: usize = 2> {
    start: Vector<D>,
    chord: Vector<D>,
    c3: Vector<D>,
    c4: Vector<D>,
    c5: Vector<D>,
}

impl<const D: usize> DensePath<D> {
    /// Particle `i`'s path from `start` to `end` over a step of `dt` with the stage slopes.
    pub fn new(
        i: usize,
        start: &Positions<D>,
        end: &Positions<D>,
        dt: f64,
        slopes: &[ParticleVectors<D>],
    ) -> DensePath<D> {
        let (y0, y1) = (start.get(i), end.get(i));
        let chord = y1 - y0;
        let c3 = dt * slopes[0].get(i) - chord;
        let c4 = chord - dt * slopes[STAGES - 1].get(i) - c3;
        let mut c5 = Vector::<D>::zeros();
        for (w, k) in DENSE_WEIGHTS.iter().zip(slopes) {
            c5 += *w * k.get(i);
        }
        DensePath {
            start: y0,
            chord,
            c3,
            c4,
            c5: dt * c5,
        }
    }

    /// A bound on the path's length over the whole step: |x'(θ)| ≤ |chord| + |c3| + |c4| +
    /// |c5|·√3/9 on [0, 1] (the largest slopes of θ(1−θ), θ²(1−θ) and θ²(1−θ)² there).
    pub fn length_bound(&self) -> f64 {
        self.chord.norm() + self.c3.norm() + self.c4.norm() + self.c5.norm() * 3f64.sqrt() / 9.0
    }

    /// The position at the fraction `theta` ∈ [0, 1] of the step.
    pub fn at(&self, theta: f64) -> Vector<D> {
        let rest = 1.0 - theta;
        self.start + theta * (self.chord + rest * (self.c3 + theta * (self.c4 + rest * self.c5)))
    }
}

/// Every particle's position at the fraction `theta` of the step, into `out`.
pub fn dense_into<const D: usize>(
    out: &mut Positions<D>,
    start: &Positions<D>,
    end: &Positions<D>,
    dt: f64,
    slopes: &[ParticleVectors<D>],
    theta: f64,
) {
    out.par_set(|i| DensePath::new(i, start, end, dt, slopes).at(theta));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::vectors::Vec2;

    /// ẏ = (y₂, −y₁) from (1, 0): the exact solution is (cos t, −sin t).
    fn rotate(p: Vec2) -> Vec2 {
        Vec2::new(p.y, -p.x)
    }

    fn step(dt: f64) -> (Positions, Positions, Vec<ParticleVectors>) {
        let start = Positions::new(&[Vec2::new(1.0, 0.0)]);
        let mut slopes = vec![ParticleVectors::zeros(1); STAGES];
        let mut stage = Positions::zeros(1);
        for s in 0..STAGES {
            combine(&mut stage, &start, dt, COUPLING[s], &slopes[..s]);
            slopes[s].set(0, rotate(stage.get(0)));
        }
        let mut end = Positions::zeros(1);
        combine(&mut end, &start, dt, WEIGHTS, &slopes);
        (start, end, slopes)
    }

    #[test]
    fn the_tableau_is_consistent_and_the_seventh_stage_is_the_end() {
        for (s, row) in COUPLING.iter().enumerate() {
            let sum: f64 = row.iter().sum();
            assert!((sum - NODES[s]).abs() < 1e-14, "row {s}: {sum}");
        }
        assert!(ERROR_WEIGHTS.iter().sum::<f64>().abs() < 1e-15);
        let (_, end, slopes) = step(0.1);
        assert!((slopes[STAGES - 1].get(0) - rotate(end.get(0))).norm() < 1e-15);
    }

    #[test]
    fn local_errors_are_fifth_order_and_the_dense_path_fourth_order() {
        let exact = |t: f64| Vec2::new(t.cos(), -t.sin());
        let errors = |dt: f64| {
            let (start, end, slopes) = step(dt);
            let path = DensePath::new(0, &start, &end, dt, &slopes);
            let dense = (0..=20)
                .map(|k| k as f64 / 20.0)
                .map(|theta| (path.at(theta) - exact(theta * dt)).norm())
                .fold(0.0, f64::max);
            ((end.get(0) - exact(dt)).norm(), dense)
        };
        let (coarse, fine) = (errors(0.2), errors(0.1));
        // Local errors: O(Δt⁶) for the step, O(Δt⁵) along the dense path.
        let step_order = (coarse.0 / fine.0).log2();
        let dense_order = (coarse.1 / fine.1).log2();
        assert!((5.5..6.5).contains(&step_order), "{step_order}");
        assert!((4.5..5.6).contains(&dense_order), "{dense_order}");
        // Both ends of the path are the step's ends.
        let (start, end, slopes) = step(0.1);
        let path = DensePath::new(0, &start, &end, 0.1, &slopes);
        assert_eq!(path.at(0.0), start.get(0));
        assert!((path.at(1.0) - end.get(0)).norm() < 1e-16);
    }
}
