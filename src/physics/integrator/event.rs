//! One cohesive event-driven integrator, the reference that stays high order through contacts.
//!
//! Time-stepping schemes such as the paper's RK4 + projection are first order once a particle
//! touches a curved wall, because a step flies straight through the contact and is projected
//! back. Event-driven schemes (Acary & Brogliato, Numerical Methods for Nonsmooth Dynamical
//! Systems, 2008, Ch. 7) instead keep the order of a smooth integrator between events and cut
//! the step at each event. Here the smooth integrator is Dormand–Prince 5(4) with error control,
//! applied to the dynamics of the current active set A (the particles the wall holds):
//!
//! - a particle outside A follows ẋ = F;
//! - a particle in A follows the sliding law ẋ = F − (F·ν)ν, with ν the normal at its nearest wall
//!   point. This field is tangent to the level sets of the distance to ∂Ω, so its exact flow keeps
//!   the particle on ∂Ω; the step's end is projected onto ∂Ω (the standard projection method,
//!   which keeps the order of the pair: Hairer, Lubich & Wanner, Geometric Numerical Integration,
//!   Section IV.4).
//!
//! Events are located on the pair's continuous extension of order 4:
//!
//! - attach: a free particle's signed distance changes sign; its root is found on the dense path
//!   (no force evaluation needed), checked at several points of it for any particle that can
//!   reach ∂Ω, in steps short enough that no path crosses an obstacle between the checks;
//! - detach: F·ν of a particle in A reaches 0 (Prop. 2.5 of the paper: it leaves tangentially);
//!   F depends on every particle, so each iteration of this root evaluates the forces on the dense
//!   state.
//!
//! The step is cut at the earliest event, and every particle is then classified again: a free
//! particle within the tolerance of ∂Ω that F pushes outward joins A (events closer than the
//! tolerance are handled together), a particle of A that F no longer pushes leaves it. A step
//! that raises E, which the exact flow never does (Prop. 3.2), is retried shorter.

use super::active_set::{project_held, pushes_into, velocities};
use super::dopri::{self, DensePath, COUPLING, NODES, STAGES, WEIGHTS};
use super::roots::bracketed_root;
use crate::physics::energy::{Energy, Evaluation};
use crate::physics::geometry::Walls;
use crate::physics::pairs::KernelChoice;
use crate::physics::vectors::{Forces, ParticleVectors, Positions, Vector};
use rayon::prelude::*;

/// Events are located to this many units of time, relative to max(1, |t|): far below the
/// tolerances the method is used at, a few hundred round-offs above what f64 times resolve.
const TIME_RESOLUTION: f64 = 1e-13;

/// A point this close to its nearest wall point, relative to its size, is on the wall.
const ROUND_OFF: f64 = 4.0 * f64::EPSILON;

/// A free particle is outside Ω̄ when its signed distance exceeds this many round-offs of the
/// domain's coordinates: nearer than that, a particle at rest on the wall or moving along it would
/// seem to leave Ω̄ by round-off and cut every step.
const OUTSIDE_ROUND_OFFS: f64 = 16.0;

/// A free particle on ∂Ω is taken into the active set when F pushes it outward by more than
/// this fraction of |F|: a force along the wall to round-off would otherwise take it in and let
/// it go at every step. (A particle whose attach was located is held for any outward push.)
const HOLD_PUSH_FRACTION: f64 = 1e-12;

/// Points of the dense path at which a free particle that can reach ∂Ω in the step is checked
/// for a crossing. With the step's travel at most half the smallest wall radius R, a path that
/// leaves Ω̄ and comes back between two of them goes at most R/(32·16²) outside.
const CROSSING_SAMPLES: usize = 16;

/// The event-driven integrator's state: the active set and the stage buffers.
#[derive(Debug, Clone)]
pub struct EventDriven<const D: usize = 2> {
    tolerance: f64,
    next_dt: f64,
    /// The most a free particle may travel in one step: half the smallest radius of the walls,
    /// so that no path crosses an obstacle or a bend of the wall between the dense checks.
    reach: f64,
    /// Signed distances above this are outside Ω̄ (see [`OUTSIDE_ROUND_OFFS`]).
    outside: f64,
    /// The active set A: whether the wall holds particle i (then it is on ∂Ω and slides).
    held: Vec<bool>,
    /// Particles let go at the event that ended the step: F·ν is 0 there to round-off, and the
    /// classification must not take them back.
    released: Vec<bool>,
    /// F·ν of every held particle on the last dense state probed.
    pushes: Vec<f64>,
    classified: bool,
    slopes: Vec<ParticleVectors<D>>,
    stage: Positions<D>,
    stage_force: Forces<D>,
    end: Positions<D>,
    end_force: Forces<D>,
    probe: Positions<D>,
    probe_force: Forces<D>,
}

/// What one accepted step of the event-driven integrator did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventStep {
    /// The step taken: the trial step, or less when it was cut at an event.
    pub dt: f64,
    /// Trial steps rejected by the error control before this one.
    pub rejected: usize,
    /// Particles that reached ∂Ω in the step and joined the active set.
    pub attached: usize,
    /// Particles that left the active set in the step (F·ν reached 0).
    pub detached: usize,
    /// Whether the step was cut short at an event.
    pub cut: bool,
    /// E and the closest pair at the step's end.
    pub evaluation: Evaluation,
}

/// Where a trial step starts, and what it is stepped in.
#[derive(Clone, Copy)]
struct Start<'a, const D: usize> {
    energy: &'a Energy<D>,
    domain: &'a dyn Walls<D>,
    t: f64,
    pos: &'a Positions<D>,
    /// F(t, pos).
    force: &'a Forces<D>,
}

/// What a classification changed.
#[derive(Debug, Clone, Copy, Default)]
struct Changes {
    attached: usize,
    detached: usize,
    /// Whether a particle was moved onto the wall (then F must be evaluated again).
    moved: bool,
}

impl<const D: usize> EventDriven<D> {
    /// Steps of at most `tolerance` local error in `domain`, the first trial step `dt`.
    pub fn new(tolerance: f64, n: usize, dt: f64, domain: &dyn Walls<D>) -> EventDriven<D> {
        let (lo, hi) = domain.finite_bounding_box();
        let scale = lo.abs().max().max(hi.abs().max()).max(1.0);
        EventDriven {
            tolerance,
            next_dt: dt,
            reach: domain
                .min_curvature_radius()
                .map_or(f64::INFINITY, |radius| 0.5 * radius),
            outside: OUTSIDE_ROUND_OFFS * f64::EPSILON * scale,
            held: vec![false; n],
            released: vec![false; n],
            pushes: vec![f64::INFINITY; n],
            classified: false,
            slopes: vec![ParticleVectors::zeros(n); STAGES],
            stage: Positions::zeros(n),
            stage_force: Forces::zeros(n),
            end: Positions::zeros(n),
            end_force: Forces::zeros(n),
            probe: Positions::zeros(n),
            probe_force: Forces::zeros(n),
        }
    }

    /// The active set after an event or at the start: a free particle within the tolerance of
    /// ∂Ω (or past it) that F pushes outward is put on ∂Ω and held (`attacher`, whose attach was
    /// located, for any outward push; the others for more than [`HOLD_PUSH_FRACTION`] |F|); a
    /// held particle that F no longer pushes is let go; a free particle past ∂Ω that F does not
    /// push is put back on it.
    fn classify(
        &mut self,
        domain: &dyn Walls<D>,
        pos: &mut Positions<D>,
        force: &Forces<D>,
        attacher: Option<usize>,
    ) -> Changes {
        let (snap, outside) = (self.tolerance, self.outside);
        let (held, released) = (&self.held, &self.released);
        // Each particle's new place (if it moves), whether it is held, and what changed.
        let classified: Vec<(Option<Vector<D>>, bool, Changes)> = (0..pos.len())
            .into_par_iter()
            .map(|i| {
                let mut changes = Changes::default();
                if released[i] {
                    return (None, held[i], changes);
                }
                let p = pos.get(i);
                let nearest = domain.nearest(p);
                let f = force.get(i);
                let push = f.dot(&nearest.normal);
                if held[i] {
                    if push <= 0.0 {
                        changes.detached = 1;
                        return (None, false, changes);
                    }
                    return (None, true, changes);
                }
                let threshold = if attacher == Some(i) {
                    0.0
                } else {
                    HOLD_PUSH_FRACTION * f.norm()
                };
                let pushed = push > threshold;
                if nearest.signed_distance > outside || (nearest.signed_distance >= -snap && pushed)
                {
                    changes.attached = usize::from(pushed);
                    // A particle on ∂Ω to round-off stays where it is: moving it would only
                    // cost another force evaluation.
                    if (nearest.point - p).norm() > ROUND_OFF * p.norm().max(1.0) {
                        changes.moved = true;
                        return (Some(nearest.point), pushed, changes);
                    }
                    return (None, pushed, changes);
                }
                (None, false, changes)
            })
            .collect();
        let mut total = Changes::default();
        for (i, (moved_to, held, changes)) in classified.into_iter().enumerate() {
            if let Some(p) = moved_to {
                pos.set(i, p);
            }
            self.held[i] = held;
            total.attached += changes.attached;
            total.detached += changes.detached;
            total.moved |= changes.moved;
        }
        total
    }

    /// Classifies at `pos` and evaluates F again where that moved a particle; returns the
    /// changes.
    fn settle(
        &mut self,
        energy: &Energy<D>,
        domain: &dyn Walls<D>,
        t: f64,
        pos: &mut Positions<D>,
        force: &mut Forces<D>,
        attacher: Option<usize>,
    ) -> (Changes, Option<Evaluation>) {
        let changes = self.classify(domain, pos, force, attacher);
        let evaluation = changes
            .moved
            .then(|| energy.evaluate_full(KernelChoice::Best, t, pos, force));
        (changes, evaluation)
    }

    /// One trial step of `dt` from `start`: the stage slopes, the
    /// end in `end` with F there in `end_force`, and the error estimate.
    fn trial(&mut self, start: Start<'_, D>, dt: f64) -> (Evaluation, f64) {
        let Start {
            energy,
            domain,
            t,
            pos,
            force,
        } = start;
        let best = KernelChoice::Best;
        velocities(domain, pos, force, &self.held, &mut self.slopes[0]);
        for s in 1..STAGES - 1 {
            let (done, rest) = self.slopes.split_at_mut(s);
            dopri::combine(&mut self.stage, pos, dt, COUPLING[s], done);
            energy.evaluate_with(
                best,
                t + NODES[s] * dt,
                &self.stage,
                &mut self.stage_force,
                false,
            );
            velocities(
                domain,
                &self.stage,
                &self.stage_force,
                &self.held,
                &mut rest[0],
            );
        }
        dopri::combine(&mut self.end, pos, dt, WEIGHTS, &self.slopes);
        project_held(domain, &mut self.end, &self.held);
        let evaluation = energy.evaluate_full(best, t + dt, &self.end, &mut self.end_force);
        velocities(
            domain,
            &self.end,
            &self.end_force,
            &self.held,
            &mut self.slopes[STAGES - 1],
        );
        let slopes = &self.slopes;
        let error = (0..pos.len())
            .into_par_iter()
            .map(|i| dopri::local_error(i, dt, slopes).norm())
            .reduce(|| 0.0, f64::max);
        (evaluation, error)
    }

    /// The earliest attach in the trial step from the start to `end`, as a fraction of the step,
    /// and the particle. A free particle whose path cannot reach ∂Ω (its distance to it exceeds
    /// a bound on the path's length) is skipped; the others are checked at
    /// [`CROSSING_SAMPLES`] points of their dense path and the first crossing is refined.
    fn earliest_attach(
        &self,
        Start { domain, pos, .. }: Start<'_, D>,
        dt: f64,
        width: f64,
    ) -> Option<(f64, usize)> {
        let slopes = &self.slopes;
        let outside = self.outside;
        (0..pos.len())
            .into_par_iter()
            .filter(|&i| !self.held[i])
            .filter_map(|i| {
                let path = DensePath::new(i, pos, &self.end, dt, slopes);
                // The path's distance past the round-off band: negative inside.
                let beyond = |theta: f64| domain.signed_distance(path.at(theta)) - outside;
                let start = beyond(0.0);
                if start + path.length_bound() < 0.0 {
                    return None;
                }
                let mut below = (0.0, start);
                for k in 1..=CROSSING_SAMPLES {
                    let theta = k as f64 / CROSSING_SAMPLES as f64;
                    let here = beyond(theta);
                    if here >= 0.0 {
                        if below.1 >= 0.0 {
                            // Past the wall at the start: the classification puts such a
                            // particle back, so this is round-off at a wall point.
                            return None;
                        }
                        return Some((bracketed_root(beyond, below, (theta, here), width), i));
                    }
                    below = (theta, here);
                }
                None
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }

    /// The longest path any free particle may take in the trial step (a bound from its dense
    /// path's coefficients).
    fn free_travel(&self, pos: &Positions<D>, dt: f64) -> f64 {
        let slopes = &self.slopes;
        (0..pos.len())
            .into_par_iter()
            .filter(|&i| !self.held[i])
            .map(|i| DensePath::new(i, pos, &self.end, dt, slopes).length_bound())
            .reduce(|| 0.0, f64::max)
    }

    /// The earliest detach in [0, `limit`] of the trial step, as a fraction of the step, and the
    /// particles that leave there: where the least F·ν over the held particles along the dense
    /// path first reaches 0 (the forces on the dense state are evaluated for each iteration).
    fn earliest_detach(
        &mut self,
        start: Start<'_, D>,
        dt: f64,
        limit: f64,
        width: f64,
    ) -> Option<(f64, Vec<usize>)> {
        let Start {
            domain, pos, force, ..
        } = start;
        let at_limit = if limit == 1.0 {
            pushes_into(
                domain,
                &self.end,
                &self.end_force,
                &self.held,
                &mut self.pushes,
            )
        } else {
            self.push_at(start, dt, limit)
        };
        if at_limit > 0.0 {
            return None;
        }
        let at_start = pushes_into(domain, pos, force, &self.held, &mut self.pushes);
        let root = bracketed_root(
            |theta| -self.push_at(start, dt, theta),
            (0.0, -at_start),
            (limit, -at_limit),
            width,
        );
        self.push_at(start, dt, root);
        let leaving = (0..pos.len()).filter(|&i| self.pushes[i] <= 0.0).collect();
        Some((root, leaving))
    }

    /// The least F·ν over the held particles on the dense state at the fraction `theta` (and
    /// every held particle's in `pushes`).
    fn push_at(&mut self, start: Start<'_, D>, dt: f64, theta: f64) -> f64 {
        let Start {
            energy,
            domain,
            t,
            pos,
            ..
        } = start;
        dopri::dense_into(&mut self.probe, pos, &self.end, dt, &self.slopes, theta);
        // The dense path is off ∂Ω by up to the tolerance: F·ν is measured where the state at
        // the event will be, with the held particles on the wall.
        project_held(domain, &mut self.probe, &self.held);
        energy.evaluate_with(
            KernelChoice::Best,
            t + theta * dt,
            &self.probe,
            &mut self.probe_force,
            false,
        );
        pushes_into(
            domain,
            &self.probe,
            &self.probe_force,
            &self.held,
            &mut self.pushes,
        )
    }

    /// Advances (t, `pos`), with F(t, pos) in `force` and E(t, pos) = `energy_before` on entry,
    /// by one step of at most `max_dt`: the largest step within the tolerance, cut at the
    /// earliest attach or detach event. On return `force` holds F at the new state.
    #[allow(clippy::too_many_arguments)]
    pub fn advance(
        &mut self,
        energy: &Energy<D>,
        domain: &dyn Walls<D>,
        t: f64,
        pos: &mut Positions<D>,
        force: &mut Forces<D>,
        energy_before: f64,
        max_dt: f64,
    ) -> EventStep {
        if !self.classified {
            // Particles that start on the wall and are pushed against it are held from the
            // start: that is the initial active set, not an attach event.
            self.classified = true;
            self.settle(energy, domain, t, pos, force, None);
        }
        let width_in_time = TIME_RESOLUTION * t.abs().max(1.0);
        let power_before = energy.power(t, pos);
        let mut rejected = 0;
        loop {
            let dt = self.next_dt.min(max_dt);
            let start = Start {
                energy,
                domain,
                t,
                pos: &*pos,
                force: &*force,
            };
            let (evaluation, error) = self.trial(start, dt);
            // The usual controller for a pair of order 5(4), with a safety factor and bounds.
            let factor =
                (0.9 * (self.tolerance / error.max(f64::MIN_POSITIVE)).powf(0.2)).clamp(0.2, 5.0);
            let resolvable = dt > width_in_time;
            if error > self.tolerance && resolvable {
                self.next_dt = dt * factor;
                rejected += 1;
                continue;
            }
            let travel = self.free_travel(pos, dt);
            if travel > self.reach && resolvable {
                self.next_dt = dt * (0.9 * self.reach / travel).max(0.1);
                rejected += 1;
                continue;
            }
            let width = width_in_time / dt;
            let attach = self.earliest_attach(start, dt, width);
            let limit = attach.map_or(1.0, |a| a.0);
            let detach = self.earliest_detach(start, dt, limit, width);
            let Some(cut) = detach.as_ref().map(|d| d.0).or(attach.map(|a| a.0)) else {
                // No event: the whole trial step, unless it raised E. The exact flow never
                // does beyond the fields' work (Prop. 3.2); near an equilibrium the controller
                // can settle at the explicit pair's stability limit, where it would by round-off
                // amounts at every step.
                let allowance =
                    energy.work_allowance(dt, power_before, energy.power(t + dt, &self.end));
                if energy.rose(energy_before, evaluation.energy, allowance) && resolvable {
                    self.next_dt = 0.5 * dt;
                    rejected += 1;
                    continue;
                }
                self.next_dt = dt * factor;
                std::mem::swap(pos, &mut self.end);
                std::mem::swap(force, &mut self.end_force);
                let (changes, settled) = self.settle(energy, domain, t + dt, pos, force, None);
                return EventStep {
                    dt,
                    rejected,
                    attached: changes.attached,
                    detached: changes.detached,
                    cut: false,
                    evaluation: settled.unwrap_or(evaluation),
                };
            };
            self.next_dt = dt * factor;
            // Cut at the event: the dense state there, the held particles back on ∂Ω, and the
            // active set classified again under F at that state.
            let dt_cut = cut * dt;
            dopri::dense_into(&mut self.probe, pos, &self.end, dt, &self.slopes, cut);
            std::mem::swap(pos, &mut self.probe);
            project_held(domain, pos, &self.held);
            let mut detached = 0;
            let mut attacher = None;
            match (&detach, attach) {
                (Some((_, leaving)), _) => {
                    for &i in leaving {
                        self.held[i] = false;
                        self.released[i] = true;
                    }
                    detached = leaving.len();
                }
                (None, Some((_, particle))) => {
                    // The root is past the wall by at most the time resolution: on it.
                    let nearest = domain.nearest(pos.get(particle));
                    pos.set(particle, nearest.point);
                    attacher = Some(particle);
                }
                (None, None) => {}
            }
            let evaluation = energy.evaluate_full(KernelChoice::Best, t + dt_cut, pos, force);
            let (changes, settled) = self.settle(energy, domain, t + dt_cut, pos, force, attacher);
            self.released.fill(false);
            return EventStep {
                dt: dt_cut,
                rejected,
                attached: changes.attached,
                detached: detached + changes.detached,
                cut: true,
                evaluation: settled.unwrap_or(evaluation),
            };
        }
    }
}
