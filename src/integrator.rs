//! The paper's time stepping (Section 4): one classical RK4 step of dx_i/dt = F_i(X) that ignores
//! the wall, then every particle that ended outside Ω is moved to its nearest boundary point,
//! i.e. projected back along the normal ν. After every step all particles lie in Ω̄.

use crate::forces::{Energy, Evaluation, KernelChoice, Positions};
use crate::geometry::Domain;
use crate::Vec2;
use rayon::prelude::*;

/// RK4 followed by normal projection, with its stage buffers allocated once.
#[derive(Debug, Clone)]
pub struct Rk4Projection {
    k1: Positions,
    k2: Positions,
    k3: Positions,
    k4: Positions,
    stage: Positions,
    /// Whether `k1` holds F at the current positions (set by [`Rk4Projection::prepare`]).
    prepared: bool,
}

/// What one step did at the wall.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// Particles that left Ω during the unconstrained RK4 step and were projected back.
    pub projected: usize,
    /// Largest distance a particle moved in the step.
    pub max_displacement: f64,
}

fn axpy_into(out: &mut Positions, base: &Positions, a: f64, k: &Positions) {
    out.x
        .par_iter_mut()
        .zip(out.y.par_iter_mut())
        .enumerate()
        .for_each(|(i, (x, y))| {
            *x = base.x[i] + a * k.x[i];
            *y = base.y[i] + a * k.y[i];
        });
}

impl Rk4Projection {
    pub fn new(n: usize) -> Rk4Projection {
        Rk4Projection {
            k1: Positions::zeros(n),
            k2: Positions::zeros(n),
            k3: Positions::zeros(n),
            k4: Positions::zeros(n),
            stage: Positions::zeros(n),
            prepared: false,
        }
    }

    /// Evaluates F and E at the current positions. The first RK4 stage is exactly this force,
    /// so the energy that is logged every step costs no extra pass over the pairs.
    pub fn prepare(&mut self, energy: &Energy, pos: &Positions) -> Evaluation {
        self.prepared = true;
        energy.evaluate_full(KernelChoice::Best, pos, &mut self.k1)
    }

    /// The force F(X) found by the last [`Rk4Projection::prepare`].
    pub fn current_force(&self) -> &Positions {
        &self.k1
    }

    /// Advances `pos` by `dt`. Calls [`Rk4Projection::prepare`] first if it has not been called
    /// for these positions.
    pub fn advance(
        &mut self,
        energy: &Energy,
        domain: &Domain,
        pos: &mut Positions,
        dt: f64,
    ) -> StepReport {
        if !self.prepared {
            self.prepare(energy, pos);
        }
        self.prepared = false;
        axpy_into(&mut self.stage, pos, 0.5 * dt, &self.k1);
        energy.evaluate(&self.stage, &mut self.k2, false);
        axpy_into(&mut self.stage, pos, 0.5 * dt, &self.k2);
        energy.evaluate(&self.stage, &mut self.k3, false);
        axpy_into(&mut self.stage, pos, dt, &self.k3);
        energy.evaluate(&self.stage, &mut self.k4, false);
        let (k1, k2, k3, k4) = (&self.k1, &self.k2, &self.k3, &self.k4);
        let w = dt / 6.0;
        let (projected, max_displacement) = pos
            .x
            .par_iter_mut()
            .zip(pos.y.par_iter_mut())
            .enumerate()
            .map(|(i, (x, y))| {
                let before = Vec2::new(*x, *y);
                let moved = Vec2::new(
                    *x + w * (k1.x[i] + 2.0 * k2.x[i] + 2.0 * k3.x[i] + k4.x[i]),
                    *y + w * (k1.y[i] + 2.0 * k2.y[i] + 2.0 * k3.y[i] + k4.y[i]),
                );
                let nearest = domain.nearest(moved);
                let (p, escaped) = if nearest.signed_distance > 0.0 {
                    (nearest.point, 1)
                } else {
                    (moved, 0)
                };
                *x = p.x;
                *y = p.y;
                (escaped, (p - before).norm())
            })
            .reduce(|| (0, 0.0), |a, b| (a.0 + b.0, a.1.max(b.1)));
        StepReport {
            projected,
            max_displacement,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forces::Drive;
    use crate::geometry::{Contour, Role};

    #[test]
    fn driven_particle_reaches_the_wall_and_stays_on_it() {
        let domain = Domain::new(vec![(Contour::circle(Vec2::zeros(), 1.0), Role::Outer)]).unwrap();
        let energy = Energy {
            drive: Some(Drive {
                force: Vec2::new(1.0, 0.5),
                weight: 1.0,
            }),
        };
        let mut pos = Positions::new(&[Vec2::new(-0.5, -0.5)]);
        let mut stepper = Rk4Projection::new(1);
        for _ in 0..400 {
            stepper.advance(&energy, &domain, &mut pos, 0.05);
            for p in pos.iter() {
                assert!(domain.signed_distance(p) <= 1e-15);
            }
        }
        // It slides to the point of the circle where the drive is normal to the wall: F/|F|.
        let target = Vec2::new(1.0, 0.5).normalize();
        let end = pos.get(0);
        assert!((end - target).norm() < 1e-3, "ended at {end}");
    }

    #[test]
    fn interior_two_body_motion_is_fourth_order() {
        let domain =
            Domain::new(vec![(Contour::circle(Vec2::zeros(), 10.0), Role::Outer)]).unwrap();
        let energy = Energy::default();
        let start = Positions::new(&[
            Vec2::new(-0.3, 0.0),
            Vec2::new(0.3, 0.1),
            Vec2::new(0.0, 0.4),
        ]);
        let horizon = 2.0;
        let run = |steps: usize| {
            let mut pos = start.clone();
            let mut stepper = Rk4Projection::new(3);
            for _ in 0..steps {
                stepper.advance(&energy, &domain, &mut pos, horizon / steps as f64);
            }
            pos.get(0)
        };
        let reference = run(8192);
        let errors: Vec<f64> = [32, 64, 128]
            .iter()
            .map(|&s| (run(s) - reference).norm())
            .collect();
        let order = (errors[1] / errors[2]).log2();
        assert!(
            (3.7..4.3).contains(&order),
            "errors {errors:?}, order {order}"
        );
    }
}
