//! The run loop: the initial data, one step after another, the checks that stop a run that has
//! broken down, and the reports to the observer.

use super::clock::Clock;
use super::closest::{closest_partner, coincident_pair};
use super::error::{Advice, SimError};
use super::start::judge_start;
use crate::physics::contact::{ContactTracker, LeaveAngle};
use crate::physics::energy::{Energy, Evaluation};
use crate::physics::geometry::Walls;
use crate::physics::integrator::{Integrator, Located, Method};
use crate::physics::observer::{Frame, Observer, RunInfo, Summary};
use crate::physics::setup::Setup;
use crate::physics::vectors::Positions;
use std::sync::atomic::{AtomicBool, Ordering};

/// Particles closer than this fraction of the initial closest distance stop the run: their pair
/// force is 10¹² times what it was, which an explicit step cannot follow. (Circle case 2 at the
/// paper's unstable Δt = 3 comes within 1e-3 of it and recovers, as in the paper.)
pub const COLLAPSE_FRACTION: f64 = 1e-6;

/// A time step that resolves a pair at distance `r`: the pair force s c V'(r) changes by
/// s c |V''(r)| per unit distance (s the pair prefactor; 2s/r³ for the paper's law), so
/// Δt s c |V''| ≤ 1/2 keeps one step from overshooting; a further factor 10 allows for the many
/// neighbours that push together in a dense packing (for circle case 2, r = 0.012 gives 0.39,
/// and the paper finds Δt = 0.5 stable and Δt = 3 not).
fn resolving_dt<const D: usize>(energy: &Energy<D>, r: f64, n: usize) -> f64 {
    1.0 / (20.0 * Energy::pair_prefactor(n) * energy.interaction.curvature(r))
}

/// The state the explicit scheme can no longer follow, if it is one: not finite, or, under a
/// singular law, two particles on one point or a pair closer than [`COLLAPSE_FRACTION`] × the
/// initial closest distance (a bounded law lets particles meet and pass).
fn collapse<W: Walls<D>, const D: usize>(
    setup: &Setup<W, D>,
    clock: &Clock,
    pos: &Positions<D>,
    evaluation: &Evaluation,
    collapse_below: f64,
    previous_closest: f64,
) -> Option<SimError> {
    let (energy, closest) = (evaluation.energy, evaluation.closest_distance);
    let not_finite = !energy.is_finite()
        || pos
            .x
            .iter()
            .chain(&pos.y)
            .chain(&pos.z)
            .any(|v| !v.is_finite());
    if !not_finite && !setup.energy.interaction.is_singular() {
        return None;
    }
    let coincident = coincident_pair(pos);
    let what = if not_finite {
        format!("the energy became {energy}")
    } else if coincident.is_some() {
        "two particles landed on the same point".to_string()
    } else if closest < collapse_below {
        format!("two particles came closer than {COLLAPSE_FRACTION} × the initial closest distance")
    } else {
        return None;
    };
    let (first, second, distance) = match coincident {
        Some((a, b)) => (a, b, 0.0),
        None => {
            let first = evaluation.closest_particle;
            (first, closest_partner(pos, first), closest)
        }
    };
    if not_finite && clock.step() == 0 {
        // Nothing was stepped yet: no Δt helps, the parameters do.
        return Some(SimError::StartNotFinite {
            energy,
            first,
            second,
            distance,
        });
    }
    // The last distance the scheme still resolved (at step 0, the current one).
    let reference = if previous_closest.is_finite() {
        previous_closest
    } else {
        closest
    };
    let last_step = clock.last_step();
    Some(SimError::Collapse {
        step: clock.step(),
        time: clock.time(),
        what,
        first,
        second,
        distance,
        previous: previous_closest,
        advice: Advice::new(
            resolving_dt(&setup.energy, reference, pos.len()).min(
                0.5 * if last_step > 0.0 {
                    last_step
                } else {
                    setup.run.dt
                },
            ),
            setup.run.t_end,
            setup.run.max_steps,
        ),
    })
}

/// Steps of a run with noise in which the force of a close pair threw a particle: with noise,
/// particles come closer than the deterministic flow lets them, and an explicit step then
/// overshoots. The noise alone moves a particle more than 10 noise lengths √(2TΔt) with
/// probability e^{−50}, so a larger step that also exceeds the closest distance before it is
/// the force's doing.
struct Thrown {
    noise_length: f64,
    seen: u64,
}

/// Steps of [`Thrown`] that are reported; the last one says that the rest are not.
const THROWN_REPORTED: u64 = 5;

impl Thrown {
    fn new<W, const D: usize>(setup: &Setup<W, D>) -> Thrown {
        Thrown {
            noise_length: (2.0 * setup.noise.max_temperature() * setup.run.dt).sqrt(),
            seen: 0,
        }
    }

    /// A warning for the step that moved a particle `moved` at most, if it threw one.
    fn judge(&mut self, moved: f64, closest_before: f64) -> Option<String> {
        if moved <= 10.0 * self.noise_length || moved <= closest_before {
            return None;
        }
        self.seen += 1;
        (self.seen <= THROWN_REPORTED).then(|| {
            format!(
                "a particle moved {moved:.3e} in the last step, more than 10 noise lengths √(2TΔt) = {:.3e} and more than the closest pair's distance {closest_before:.3e} before it: the force of a close pair threw it, which a shorter Δt resolves{}",
                self.noise_length,
                if self.seen == THROWN_REPORTED {
                    " (further such steps are not listed)"
                } else {
                    ""
                }
            )
        })
    }
}

/// Runs the setup to its end, reporting every step to `observer`.
pub fn run<W: Walls<D>, const D: usize>(
    setup: &Setup<W, D>,
    observer: impl Observer<D>,
) -> Result<Summary, SimError> {
    run_until(setup, observer, &AtomicBool::new(false))
}

/// [`run`], stopping early (after the step in progress, with a final frame and `finish`) once
/// `stop` is set, e.g. by a Ctrl-C handler.
pub fn run_until<W: Walls<D>, const D: usize>(
    setup: &Setup<W, D>,
    mut observer: impl Observer<D>,
    stop: &AtomicBool,
) -> Result<Summary, SimError> {
    let initial = setup.initial_positions()?;
    let mut pos = Positions::new(&initial);
    let mut clock = setup.run.clock();
    observer
        .start(&RunInfo {
            initial: &pos,
            steps: clock.planned_steps(),
        })
        .map_err(|source| SimError::Observer { step: 0, source })?;

    let temperatures: Vec<f64> = (0..pos.len())
        .map(|i| {
            setup
                .noise
                .temperature(setup.energy.interaction.species_of(i))
        })
        .collect();
    let mut stepper = Integrator::<D>::new(setup.run.method, pos.len(), setup.run.dt).with_noise(
        &temperatures,
        setup.run.seed,
        setup.noise.realisation,
    );
    // With noise E rises and falls all the time: the alarm for a rise, which flags a step too
    // long for the deterministic flow (Prop. 3.2), does not apply.
    let energy_alarm = !setup.noise.is_on();
    let mut thrown = Thrown::new(setup);
    let mut contacts = ContactTracker::<D>::measuring(match setup.run.method {
        Method::EventDriven { .. } => LeaveAngle::OfTheVelocity,
        _ => LeaveAngle::OfTheStep,
    });
    let mut projected = 0;
    let mut initial_energy = f64::NAN;
    // E and ∂E/∂t one step before.
    let mut previous_energy: Option<(f64, f64)> = None;
    let mut previous_closest = f64::INFINITY;
    let mut collapse_below = 0.0;
    let mut max_displacement = 0.0;
    let mut rejected = 0;
    let mut energy_rises = 0;
    let mut located = Located::default();
    let mut located_in_run = Located::default();
    loop {
        let step = clock.step();
        let evaluation = stepper.prepare(&setup.energy, clock.time(), &pos);
        let energy = evaluation.energy;
        let power = setup.energy.power(clock.time(), &pos);
        let closest = evaluation.closest_distance;
        if step == 0 {
            initial_energy = energy;
            collapse_below = COLLAPSE_FRACTION * closest;
        }
        if let Some(error) = collapse(
            setup,
            &clock,
            &pos,
            &evaluation,
            collapse_below,
            previous_closest,
        ) {
            return Err(error);
        }
        let warning = if step == 0 {
            judge_start(
                setup,
                &pos,
                stepper.current_force(),
                evaluation.closest_particle,
                closest,
            )?
        } else if setup.noise.is_on() {
            thrown.judge(max_displacement, previous_closest)
        } else {
            None
        };
        contacts.update(&setup.domain, &pos, stepper.current_force());
        let on_boundary = contacts.on_boundary();
        let interrupted = stop.load(Ordering::Relaxed);
        let last = clock.at_end() || interrupted;
        let energy_rose = energy_alarm
            && previous_energy.is_some_and(|(before, before_power)| {
                setup.energy.rose(
                    before,
                    energy,
                    setup
                        .energy
                        .work_allowance(clock.last_step(), before_power, power),
                )
            });
        energy_rises += u64::from(energy_rose);
        let frame = Frame {
            step,
            time: clock.time(),
            energy,
            energy_change: previous_energy.map(|(before, _)| energy - before),
            energy_rose,
            on_boundary,
            projected,
            // The last frame of a run is logged whole, also of one that stops at --max-steps.
            positions: (step.is_multiple_of(setup.run.log_every)
                || last
                || step >= setup.run.max_steps)
                .then_some(&pos),
            current: &pos,
            forces: stepper.current_force(),
            contacts: &contacts,
            closest_distance: closest,
            max_displacement,
            step_taken: clock.last_step(),
            rejected,
            located,
            warning: warning.as_deref(),
        };
        previous_energy = Some((energy, power));
        previous_closest = closest;
        observer
            .frame(&frame)
            .map_err(|source| SimError::Observer { step, source })?;
        if last {
            let summary = Summary {
                interrupted: interrupted && !clock.at_end(),
                steps: step,
                time: clock.time(),
                final_energy: energy,
                initial_energy,
                on_boundary,
                n: pos.len(),
                energy_rises,
                located: located_in_run,
                energy_alarm,
                tree_builds: stepper.kept_tree().builds(),
                tree_refits: stepper.kept_tree().refits(),
            };
            observer
                .finish(&summary)
                .map_err(|source| SimError::Observer { step, source })?;
            return Ok(summary);
        }
        if step >= setup.run.max_steps {
            return Err(SimError::TooManySteps {
                steps: step,
                time: clock.time(),
                t_end: setup.run.t_end,
            });
        }
        let time = clock.time();
        let report = stepper.advance(&setup.energy, &setup.domain, time, &mut pos, clock.budget());
        // A step that no longer moves time on would repeat for ever.
        clock
            .advance(report.dt)
            .map_err(|stalled| SimError::StepUnderflow {
                step,
                time,
                t_end: setup.run.t_end,
                dt: stalled.taken,
            })?;
        projected = report.projected;
        max_displacement = report.max_displacement;
        rejected = report.rejected;
        located = report.located;
        located_in_run = located_in_run.plus(located);
    }
}
