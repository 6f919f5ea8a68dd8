//! Time stepping. The default is the paper's scheme (Section 4): one classical RK4 step of
//! dx_i/dt = F_i(X) that ignores the wall, then every particle that ended outside Ω is moved to
//! its nearest boundary point, i.e. projected back along the normal ν. The alternatives exist to
//! tell a real effect from an integrator artefact:
//!
//! | method | reference | order away from the wall | at the wall |
//! |---|---|---|---|
//! | `rk4` RK4 + projection | the paper, Section 4 | 4 | 1 (a projection per step) |
//! | `euler` projected explicit Euler | Maury & Venel's catching-up scheme (Maury, Venel 2011) | 1 | 1 |
//! | `penalty` the penalty ODE ẋ = F − k d∇d | the paper's Problem 2 | 4 | 2 in Δt for fixed k; → the projected flow as k → ∞ (the paper's approximation theorem) |
//! | `adaptive` Bogacki–Shampine 3(2) + projection | Bogacki & Shampine 1989 | 3, step size from the error estimate | 1; the step size also bounds the projection's error; steps that raise E are rejected |
//! | `event` event-driven Dormand–Prince 5(4) on the active set | Dormand & Prince 1980; Acary & Brogliato 2008 | 5, step size from the error estimate | 5 while sliding, steps cut at every attach and detach (see `event.rs`) |
//! | `em-projected`, `em-symmetrized`, `em-half-space`: Euler–Maruyama with noise | see `stochastic.rs` | weak 1 | weak 1/2, 1 and 1 |
//!
//! The penalty term is stiff (rate k), so it is not integrated explicitly: along the normal line
//! through a point outside Ω̄ the nearest boundary point q stays the same, and the exact flow of
//! ẋ = −k d∇d is x(t) = q + e^{−kt}(x₀ − q). A Strang splitting puts half a step of this exact
//! relaxation on each side of an RK4 step of F; it is stable for every k and Δt, and at
//! k Δt ≫ 1 it becomes the projection scheme.

use super::event::EventDriven;
use super::method::Method;
use super::stochastic::{self, StepNoise};
use crate::physics::energy::{Energy, Evaluation};
use crate::physics::geometry::Walls;
use crate::physics::pairs::tree::KeptTree;
use crate::physics::pairs::KernelChoice;
use crate::physics::vectors::{length, Forces, Positions};
use rayon::prelude::*;

/// An integrator with its stage buffers allocated once.
#[derive(Debug, Clone)]
pub struct Integrator<const D: usize = 2> {
    method: Method,
    k1: Forces<D>,
    k2: Forces<D>,
    k3: Forces<D>,
    k4: Forces<D>,
    stage: Positions<D>,
    /// F, E and the closest pair at the current positions and the time they hold for, when
    /// known.
    prepared: Option<(f64, Evaluation)>,
    /// The adaptive method's next step size.
    next_dt: f64,
    /// The event-driven method's active set and stages, made at its first step.
    event_driven: Option<Box<EventDriven<D>>>,
    /// √(2 T_i) for every particle (zero without noise).
    sigma: Vec<f64>,
    /// The seed and realisation the stochastic methods draw their noise from.
    noise_key: (u64, u64),
    /// Steps taken so far: the counter of the noise.
    steps_taken: u64,
    /// The tree code's structure, shared by the stages and the steps while the particles stay
    /// in its leaves.
    kept: KeptTree,
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// Particles that ended the unconstrained step outside Ω̄ and were moved back (projected,
    /// or for the penalty method relaxed towards ∂Ω).
    pub projected: usize,
    /// Largest distance a particle moved in the step.
    pub max_displacement: f64,
    /// The step size taken.
    pub dt: f64,
    /// Attempts the adaptive method rejected before this step (error too large or E rising).
    pub rejected: usize,
    /// The wall events located inside the step (by the event-driven method only; the step ends
    /// at the first of them).
    pub located: Located,
}

/// Attach and detach events located by the event-driven method: in one step, or added up over a
/// run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Located {
    /// Particles that reached ∂Ω and joined the active set.
    pub attached: u64,
    /// Particles that left the active set where F·ν reached 0.
    pub detached: u64,
    /// Steps cut short at an event (0 or 1 for one step).
    pub cut_steps: u64,
}

impl Located {
    /// Both counts of `self` and `other` added.
    pub fn plus(self, other: Located) -> Located {
        Located {
            attached: self.attached + other.attached,
            detached: self.detached + other.detached,
            cut_steps: self.cut_steps + other.cut_steps,
        }
    }

    /// Attach and detach events together.
    pub fn total(&self) -> u64 {
        self.attached + self.detached
    }
}

/// F(t, X) into `force` by the best kernel, on the tree the integrator keeps.
fn forces_into<const D: usize>(
    energy: &Energy<D>,
    kept: &mut KeptTree,
    t: f64,
    pos: &Positions<D>,
    force: &mut Forces<D>,
) {
    energy.evaluate_keeping(kept, KernelChoice::Best, t, pos, force, false);
}

fn axpy_into<const D: usize>(out: &mut Positions<D>, base: &Positions<D>, a: f64, k: &Forces<D>) {
    out.par_set(|i| base.get(i) + a * k.get(i));
}

/// Moves every particle outside Ω̄ onto ∂Ω; returns how many moved.
fn project_all<const D: usize>(domain: &dyn Walls<D>, pos: &mut Positions<D>) -> usize {
    relax_all(domain, pos, 0.0)
}

/// Moves every particle outside Ω̄ to q + factor (x − q), q its nearest boundary point (factor
/// 0 is the projection); returns how many were outside.
fn relax_all<const D: usize>(domain: &dyn Walls<D>, pos: &mut Positions<D>, factor: f64) -> usize {
    pos.par_update(|_, p| {
        let nearest = domain.nearest(p);
        if nearest.signed_distance > 0.0 {
            (nearest.point + factor * (p - nearest.point), 1)
        } else {
            (p, 0)
        }
    })
}

/// Local error of projecting the unconstrained step `from → to` back onto ∂Ω, largest over the
/// particles that left Ω̄: a step that moves a distance s along a wall of curvature κ and ends
/// δ outside is put back with an error of about κ s δ (zero on straight walls, where the
/// projection of a constant force is exact).
fn projection_error<const D: usize>(
    domain: &dyn Walls<D>,
    from: &Positions<D>,
    to: &Positions<D>,
) -> f64 {
    (0..to.len())
        .into_par_iter()
        .map(|i| {
            let nearest = domain.nearest(to.get(i));
            if nearest.signed_distance <= 0.0 {
                return 0.0;
            }
            let step = to.get(i) - from.get(i);
            let along = (step - step.dot(&nearest.normal) * nearest.normal).norm();
            nearest.curvature * along * nearest.signed_distance
        })
        .reduce(|| 0.0, f64::max)
}

fn max_distance<const D: usize>(a: &Positions<D>, b: &Positions<D>) -> f64 {
    (0..a.len())
        .into_par_iter()
        .map(|i| length(a.get(i) - b.get(i)))
        .reduce(|| 0.0, f64::max)
}

impl<const D: usize> Integrator<D> {
    /// `dt` is the fixed step, or the adaptive method's first trial step.
    pub fn new(method: Method, n: usize, dt: f64) -> Integrator<D> {
        Integrator {
            method,
            k1: Forces::zeros(n),
            k2: Forces::zeros(n),
            k3: Forces::zeros(n),
            k4: Forces::zeros(n),
            stage: Positions::zeros(n),
            prepared: None,
            next_dt: dt,
            event_driven: None,
            sigma: vec![0.0; n],
            noise_key: (0, 0),
            steps_taken: 0,
            kept: KeptTree::default(),
        }
    }

    /// The integrator with noise of temperature `temperatures[i]` on particle i, drawn from
    /// realisation `realisation` of the seed's stream (only the stochastic methods use it).
    pub fn with_noise(
        mut self,
        temperatures: &[f64],
        seed: u64,
        realisation: u64,
    ) -> Integrator<D> {
        self.sigma = temperatures.iter().map(|t| (2.0 * t).sqrt()).collect();
        self.noise_key = (seed, realisation);
        self
    }

    /// The method it steps with.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Evaluates F, E and the closest pair at time t and the current positions (reusing the
    /// evaluation the adaptive method made when it accepted the step). F is the first stage of
    /// every method, so the energy that is logged every step costs no extra pass over the pairs.
    pub fn prepare(&mut self, energy: &Energy<D>, t: f64, pos: &Positions<D>) -> Evaluation {
        if let Some((at, evaluation)) = self.prepared {
            if at == t || !energy.is_time_dependent() {
                return evaluation;
            }
        }
        let evaluation =
            energy.evaluate_full_keeping(&mut self.kept, KernelChoice::Best, t, pos, &mut self.k1);
        self.prepared = Some((t, evaluation));
        evaluation
    }

    /// The tree the stages and steps share, with how often it was built and refitted.
    pub fn kept_tree(&self) -> &KeptTree {
        &self.kept
    }

    /// The force F(X) found by the last [`Integrator::prepare`].
    pub fn current_force(&self) -> &Forces<D> {
        &self.k1
    }

    /// Advances `pos` from time t by one step of at most `dt` (fixed methods take exactly
    /// `dt`).
    pub fn advance(
        &mut self,
        energy: &Energy<D>,
        domain: &dyn Walls<D>,
        t: f64,
        pos: &mut Positions<D>,
        dt: f64,
    ) -> StepReport {
        let before_energy = self.prepare(energy, t, pos).energy;
        let start = pos.clone();
        self.prepared = None;
        let mut located = Located::default();
        let (projected, dt_taken, rejected) = match self.method {
            Method::Rk4Projection => {
                self.rk4_into_stage(energy, t, pos, dt);
                std::mem::swap(pos, &mut self.stage);
                (project_all(domain, pos), dt, 0)
            }
            Method::ProjectedEuler => {
                axpy_into(&mut self.stage, pos, dt, &self.k1);
                std::mem::swap(pos, &mut self.stage);
                (project_all(domain, pos), dt, 0)
            }
            Method::Penalty { k } => {
                let half = (-0.5 * k * dt).exp();
                if relax_all(domain, pos, half) > 0 {
                    forces_into(energy, &mut self.kept, t, pos, &mut self.k1);
                }
                self.rk4_into_stage(energy, t, pos, dt);
                std::mem::swap(pos, &mut self.stage);
                (relax_all(domain, pos, half), dt, 0)
            }
            Method::Adaptive { tolerance } => {
                self.adaptive(energy, domain, t, pos, dt, tolerance, before_energy)
            }
            Method::EventDriven { tolerance } => {
                let (n, first_dt) = (pos.len(), self.next_dt);
                let stepper = self.event_driven.get_or_insert_with(|| {
                    Box::new(EventDriven::new(tolerance, n, first_dt, domain))
                });
                let step = stepper.advance(energy, domain, t, pos, &mut self.k1, before_energy, dt);
                self.prepared = Some((t + step.dt, step.evaluation));
                located = Located {
                    attached: step.attached as u64,
                    detached: step.detached as u64,
                    cut_steps: u64::from(step.cut),
                };
                (step.attached, step.dt, step.rejected)
            }
            Method::Stochastic { wall } => {
                let noise = StepNoise {
                    sigma: &self.sigma,
                    seed: self.noise_key.0,
                    realisation: self.noise_key.1,
                    step: self.steps_taken,
                };
                let sent_back = stochastic::step_into(
                    wall,
                    domain,
                    (pos, &self.k1),
                    dt,
                    noise,
                    &mut self.stage,
                );
                std::mem::swap(pos, &mut self.stage);
                (sent_back, dt, 0)
            }
        };
        self.steps_taken += 1;
        StepReport {
            projected,
            max_displacement: max_distance(&start, pos),
            dt: dt_taken,
            rejected,
            located,
        }
    }

    /// One classical RK4 step from (t, `pos`) (with k1 = F(t, pos) already in place) into
    /// `stage`.
    fn rk4_into_stage(&mut self, energy: &Energy<D>, t: f64, pos: &Positions<D>, dt: f64) {
        let Integrator {
            kept,
            stage,
            k1,
            k2,
            k3,
            k4,
            ..
        } = self;
        axpy_into(stage, pos, 0.5 * dt, k1);
        forces_into(energy, kept, t + 0.5 * dt, stage, k2);
        axpy_into(stage, pos, 0.5 * dt, k2);
        forces_into(energy, kept, t + 0.5 * dt, stage, k3);
        axpy_into(stage, pos, dt, k3);
        forces_into(energy, kept, t + dt, stage, k4);
        let w = dt / 6.0;
        stage.par_set(|i| {
            pos.get(i) + w * (k1.get(i) + 2.0 * k2.get(i) + 2.0 * k3.get(i) + k4.get(i))
        });
    }

    /// Bogacki–Shampine 3(2): the difference of the third- and second-order solutions estimates
    /// the step's error. A step is accepted when that error is within `tolerance` and the
    /// projected state does not raise E beyond the fields' work; otherwise it is retried with a
    /// smaller Δt.
    #[allow(clippy::too_many_arguments)]
    fn adaptive(
        &mut self,
        energy: &Energy<D>,
        domain: &dyn Walls<D>,
        t: f64,
        pos: &mut Positions<D>,
        max_dt: f64,
        tolerance: f64,
        before_energy: f64,
    ) -> (usize, f64, usize) {
        let n = pos.len();
        let mut rejected = 0;
        let mut candidate = Positions::zeros(n);
        let mut candidate_force = Positions::zeros(n);
        loop {
            let dt = self.next_dt.min(max_dt);
            let best = KernelChoice::Best;
            let Integrator {
                kept,
                stage,
                k1,
                k2,
                k3,
                k4,
                ..
            } = &mut *self;
            axpy_into(stage, pos, 0.5 * dt, k1);
            forces_into(energy, kept, t + 0.5 * dt, stage, k2);
            axpy_into(stage, pos, 0.75 * dt, k2);
            forces_into(energy, kept, t + 0.75 * dt, stage, k3);
            candidate.par_set(|i| {
                pos.get(i) + dt * (2.0 / 9.0 * k1.get(i) + k2.get(i) / 3.0 + 4.0 / 9.0 * k3.get(i))
            });
            forces_into(energy, kept, t + dt, &candidate, k4);
            let (k1, k2, k3, k4) = (&*k1, &*k2, &*k3, &*k4);
            // Third minus second order solution: dt Σ (b_i − b*_i) k_i; and the projection's own
            // error, which the pair cannot see.
            let pair_error = (0..n)
                .into_par_iter()
                .map(|i| {
                    length(
                        dt * ((2.0 / 9.0 - 7.0 / 24.0) * k1.get(i)
                            + (1.0 / 3.0 - 0.25) * k2.get(i)
                            + (4.0 / 9.0 - 1.0 / 3.0) * k3.get(i)
                            - 0.125 * k4.get(i)),
                    )
                })
                .reduce(|| 0.0, f64::max);
            let error = pair_error.max(projection_error(domain, pos, &candidate));
            // The usual controller for a third-order pair, with a safety factor and bounds.
            let factor = (0.9 * (tolerance / error.max(f64::MIN_POSITIVE)).cbrt()).clamp(0.2, 5.0);
            if error > tolerance {
                self.next_dt = dt * factor;
                rejected += 1;
                continue;
            }
            let projected = project_all(domain, &mut candidate);
            let evaluation = energy.evaluate_full_keeping(
                &mut self.kept,
                best,
                t + dt,
                &candidate,
                &mut candidate_force,
            );
            // The exact flow never raises E beyond the fields' work (Prop. 3.2): a step that
            // does is too long. A step already at round-off size is taken anyway, so that the
            // run cannot stall.
            let allowance =
                energy.work_allowance(dt, energy.power(t, pos), energy.power(t + dt, &candidate));
            if energy.rose(before_energy, evaluation.energy, allowance)
                && dt > 1e-12 * max_dt.max(1.0)
            {
                self.next_dt = 0.5 * dt;
                rejected += 1;
                continue;
            }
            std::mem::swap(pos, &mut candidate);
            std::mem::swap(&mut self.k1, &mut candidate_force);
            self.prepared = Some((t + dt, evaluation));
            self.next_dt = dt * factor;
            return (projected, dt, rejected);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::geometry::{BoundaryQuery, Contour, Domain, Role};
    use crate::physics::interaction::{Drive, Field};
    use crate::physics::vectors::Vec2;

    /// The harness every integrator runs: a particle driven into the unit circle reaches the
    /// wall, stays in Ω̄ after every step, never raises E, and slides to the point where the
    /// drive is normal to the wall, F/|F|.
    #[test]
    fn every_method_drives_a_particle_to_the_wall_and_along_it_to_rest() {
        let domain = Domain::new(vec![(Contour::circle(Vec2::zeros(), 1.0), Role::Outer)]).unwrap();
        let energy = Energy::with_fields(vec![Field::Drive(Drive::constant(
            Vec2::new(1.0, 0.5),
            1.0,
        ))]);
        // A stiff penalty: its relaxation is then the projection to round-off. The stochastic
        // methods have their own tests (tests/noise.rs): without noise the mirror bounces a
        // pushed particle off the wall rather than letting it slide.
        let deterministic = Method::NAMES
            .iter()
            .filter(|n| !Method::stochastic_names().contains(n));
        for name in deterministic {
            let method = Method::from_name(name, 1e9, 1e-6).unwrap();
            let mut pos = Positions::new(&[Vec2::new(-0.5, -0.5)]);
            let mut stepper = Integrator::new(method, 1, 0.05);
            let mut time: f64 = 0.0;
            let mut previous = energy.energy(0.0, &pos);
            while time < 20.0 {
                let report =
                    stepper.advance(&energy, &domain, time, &mut pos, (20.0 - time).min(0.05));
                time += report.dt;
                for p in pos.iter() {
                    assert!(domain.signed_distance(p) <= 1e-15, "{name}: {p} outside");
                }
                let now = energy.energy(time, &pos);
                assert!(now <= previous + 1e-12 * previous.abs(), "{name}: E rose");
                previous = now;
            }
            // It slides to the point of the circle where the drive is normal to the wall: F/|F|.
            let target = Vec2::new(1.0, 0.5).normalize();
            let end = pos.get(0);
            assert!((end - target).norm() < 1e-3, "{name}: ended at {end}");
        }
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
            let mut stepper = Integrator::new(Method::Rk4Projection, 3, 1.0);
            let dt = horizon / steps as f64;
            for k in 0..steps {
                stepper.advance(&energy, &domain, k as f64 * dt, &mut pos, dt);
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
