//! The run loop: initial data, RK4 + projection steps, and the reports to the observer.

use crate::contact::ContactTracker;
use crate::forces::{Energy, KernelChoice, Positions};
use crate::integrator::Integrator;
use crate::num::{Approx, Num};
use crate::observer::{Frame, Observer, ObserverError, RunInfo, Summary};
use crate::scene::{Scene, SceneError};
use std::sync::atomic::{AtomicBool, Ordering};

pub use crate::contact::ON_WALL_TOLERANCE;

/// An energy increase larger than this fraction of |E| is more than round-off: the exact flow
/// never increases E (paper, Prop. 3.2), so such a step is an integrator artefact.
pub const ENERGY_RISE_TOLERANCE: f64 = 1e-12;

/// Whether going from `before` to `after` is a real rise of the energy: more than `tolerance`
/// relative to |E| (see [`Energy::rise_tolerance`]).
pub fn energy_rose(before: f64, after: f64, tolerance: f64) -> bool {
    after - before > tolerance * before.abs().max(after.abs())
}

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error("the recording failed at step {step}")]
    Observer { step: u64, source: ObserverError },
    #[error("step {step} (t = {}): {what}: particles {first} and {second} are {distance:.3e} apart (the closest pair was {previous:.3e} apart one step before). The explicit step overshoots at this range; {advice}. The recording up to here is kept.", Num(*time))]
    Collapse {
        step: u64,
        time: f64,
        what: String,
        first: usize,
        second: usize,
        distance: f64,
        previous: f64,
        advice: Advice,
    },
    #[error("the first step cannot resolve the start: one step of Δt = {} moves particle {particle} by {reach:.3e}, farther than the whole domain is wide ({size:.3e}), so where it ends is the projection's doing, not the flow's; the closest pair, particles {first} and {second}, begins {distance:.3e} apart (its energy alone is {energy:.3e}); {advice}", Num(*dt))]
    StartUnresolved {
        dt: f64,
        particle: usize,
        reach: f64,
        size: f64,
        first: usize,
        second: usize,
        distance: f64,
        energy: f64,
        advice: Advice,
    },
    #[error("step {step} (t = {} of t_end = {}): the adaptive step size fell to {dt:.3e}, too small to advance time; the tolerance cannot be met here (a near collision, or a tolerance below what the forces allow). The recording up to here is kept.", Num(*time), Num(*t_end))]
    StepUnderflow {
        step: u64,
        time: f64,
        t_end: f64,
        dt: f64,
    },
    #[error("the run took {steps} steps, the limit, and reached only t = {} of t_end = {}; raise the limit with --max-steps, or loosen --tolerance. The recording up to here is kept.", Approx(*time), Num(*t_end))]
    TooManySteps { steps: u64, time: f64, t_end: f64 },
}

/// What to do about a time step that is too long: a smaller Δt, or the honest answer that no
/// practical Δt helps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Advice {
    /// A step that resolves the pair.
    pub dt: f64,
    /// The steps that Δt would take to the end of the run.
    pub steps: f64,
    pub max_steps: u64,
}

impl Advice {
    pub fn new(dt: f64, t_end: f64, max_steps: u64) -> Advice {
        Advice {
            dt,
            steps: t_end / dt,
            max_steps,
        }
    }

    /// Whether the suggested step fits within the step limit.
    pub fn is_practical(&self) -> bool {
        self.dt > 0.0 && self.steps <= self.max_steps as f64
    }
}

impl std::fmt::Display for Advice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_practical() {
            write!(f, "try --dt {:.3e} or smaller", self.dt)
        } else {
            write!(
                f,
                "no practical Δt resolves this: it takes Δt ≤ {:.3e}, about {:.1e} steps to the end of the run (the limit is {}), so move the particles apart instead",
                self.dt,
                self.steps,
                self.max_steps
            )
        }
    }
}

/// Relative motion of the closest pair in the first step, as a fraction of their distance,
/// beyond which the start is reported as unresolved: the explicit step then throws the pair
/// past each other or into the wall. The paper's scenes start far below it (circle case 2 at
/// n = 3000: 0.16 of it), short runs at small n often above it.
pub const START_MOTION_LIMIT: f64 = 0.5;

/// The size of the domain for [`check_start`]: the diagonal of its finite part, or of the
/// particles' box when that is larger (a channel's walls are finite only near their corners).
fn domain_size(scene: &Scene, pos: &Positions) -> f64 {
    let (lo, hi) = scene.domain.finite_bounding_box();
    let (mut plo, mut phi) = (
        crate::Vec2::repeat(f64::INFINITY),
        crate::Vec2::repeat(f64::NEG_INFINITY),
    );
    for p in pos.iter() {
        plo = plo.inf(&p);
        phi = phi.sup(&p);
    }
    (hi - lo).norm().max((phi - plo).norm())
}

/// What the first step does with the start `pos`, whose forces are `forces`: an error when it
/// throws a particle farther than the domain is wide (the run would show the projection, not
/// the dynamics), a warning when it moves the closest pair by more than
/// [`START_MOTION_LIMIT`] of their distance. Adaptive runs choose their own first step.
fn judge_start(
    scene: &Scene,
    pos: &Positions,
    forces: &Positions,
    closest: usize,
    distance: f64,
) -> Result<Option<String>, SimError> {
    if scene.run.method.is_adaptive() || pos.len() < 2 {
        return Ok(None);
    }
    let dt = scene.run.dt;
    let partner = closest_partner(pos, closest);
    let force_difference = (forces.get(closest) - forces.get(partner)).norm();
    let (particle, largest) =
        forces
            .iter()
            .map(|f| f.norm())
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (i, f)| if f > best.1 { (i, f) } else { best },
            );
    let size = domain_size(scene, pos);
    let resolving =
        (0.5 * START_MOTION_LIMIT * distance / force_difference).min(0.1 * size / largest);
    let advice = Advice::new(resolving, scene.run.t_end, scene.run.max_steps);
    if dt * largest > size {
        return Err(SimError::StartUnresolved {
            dt,
            particle,
            reach: dt * largest,
            size,
            first: closest,
            second: partner,
            distance,
            energy: Energy::pair_prefactor(pos.len()) / distance,
            advice,
        });
    }
    if dt * force_difference > START_MOTION_LIMIT * distance {
        return Ok(Some(format!(
            "the first step does not resolve the closest pair: particles {closest} and {partner} begin {distance:.3e} apart, and a step of Δt = {} moves them {:.3e} relative to each other; near them the run shows the scheme, not the flow; {advice}",
            Num(dt),
            dt * force_difference
        )));
    }
    Ok(None)
}

/// [`judge_start`] for a scene's initial data, before anything is recorded: `Err` for a start
/// the first step cannot resolve at all; a warning for one it resolves poorly.
pub fn check_start(scene: &Scene, initial: &[crate::Vec2]) -> Result<Option<String>, SimError> {
    let pos = Positions::new(initial);
    let mut forces = Positions::zeros(pos.len());
    let evaluation = scene
        .energy
        .evaluate_full(KernelChoice::Best, &pos, &mut forces);
    judge_start(
        scene,
        &pos,
        &forces,
        evaluation.closest_particle,
        evaluation.closest_distance,
    )
}

/// Particles closer than this fraction of the initial closest distance stop the run: their pair
/// force is 10¹² times what it was, which an explicit step cannot follow. (Circle case 2 at the
/// paper's unstable Δt = 3 comes within 1e-3 of it and recovers, as in the paper.)
pub const COLLAPSE_FRACTION: f64 = 1e-6;

/// A time step that resolves a pair at distance `r`: the pair force s/r² changes by 2s/r³ per
/// unit distance, so Δt·2s/r³ ≤ 1/2 keeps one step from overshooting; a further factor 10
/// allows for the many neighbours that push together in a dense packing (for circle case 2,
/// r = 0.012 gives 0.39, and the paper finds Δt = 0.5 stable and Δt = 3 not).
fn resolving_dt(r: f64, n: usize) -> f64 {
    r.powi(3) / (40.0 * Energy::pair_prefactor(n))
}

/// A pair of particles at exactly the same position, if any. The pair kernels skip r = 0 (the
/// target itself), so such a pair would silently act as one particle; this O(n) check finds it.
fn coincident_pair(pos: &Positions) -> Option<(usize, usize)> {
    let mut seen = std::collections::HashMap::with_capacity(pos.len());
    for i in 0..pos.len() {
        if let Some(&j) = seen.get(&(pos.x[i].to_bits(), pos.y[i].to_bits())) {
            return Some((j, i));
        }
        seen.insert((pos.x[i].to_bits(), pos.y[i].to_bits()), i);
    }
    None
}

fn closest_partner(pos: &Positions, i: usize) -> usize {
    let p = pos.get(i);
    (0..pos.len())
        .filter(|&j| j != i)
        .min_by(|&a, &b| (pos.get(a) - p).norm().total_cmp(&(pos.get(b) - p).norm()))
        .unwrap_or(i)
}

/// Runs the scene to its end, reporting every step to `observer`.
pub fn run(scene: &Scene, observer: impl Observer) -> Result<Summary, SimError> {
    run_until(scene, observer, &AtomicBool::new(false))
}

/// [`run`], stopping early (after the step in progress, with a final frame and `finish`) once
/// `stop` is set, e.g. by a Ctrl-C handler.
pub fn run_until(
    scene: &Scene,
    mut observer: impl Observer,
    stop: &AtomicBool,
) -> Result<Summary, SimError> {
    let initial = scene.initial_positions()?;
    let classes = scene.classes(&initial);
    let mut pos = Positions::new(&initial);
    let steps = scene.run.steps();
    let initial_positions = pos.clone();
    observer
        .start(&RunInfo {
            scene,
            classes: &classes,
            initial: &initial_positions,
            steps,
        })
        .map_err(|source| SimError::Observer { step: 0, source })?;

    let method = scene.run.method;
    let mut stepper = Integrator::new(method, pos.len(), scene.run.dt);
    let mut contacts = ContactTracker::new();
    let mut projected = 0;
    let mut initial_energy = f64::NAN;
    let mut previous_energy = None;
    let mut previous_closest = f64::INFINITY;
    let mut collapse_below = 0.0;
    let mut max_displacement = 0.0;
    let mut last_dt = 0.0;
    let mut rejected = 0;
    let mut summary = None;
    let mut time = 0.0;
    // Fixed-step methods land on k Δt exactly; the adaptive one ends within round-off of t_end.
    let end_reached = |step: u64, time: f64| {
        if method.is_adaptive() {
            time >= scene.run.t_end * (1.0 - 1e-12)
        } else {
            step >= steps
        }
    };
    for step in 0.. {
        let evaluation = stepper.prepare(&scene.energy, &pos);
        let energy = evaluation.energy;
        let closest = evaluation.closest_distance;
        if step == 0 {
            initial_energy = energy;
            collapse_below = COLLAPSE_FRACTION * closest;
        }
        let coincident = coincident_pair(&pos);
        let broken = if !energy.is_finite() || pos.x.iter().chain(&pos.y).any(|v| !v.is_finite()) {
            Some(format!("the energy became {energy}"))
        } else if coincident.is_some() {
            Some("two particles landed on the same point".to_string())
        } else if closest < collapse_below {
            Some(format!(
                "two particles came closer than {COLLAPSE_FRACTION} × the initial closest distance"
            ))
        } else {
            None
        };
        if let Some(what) = broken {
            let (first, second, distance) = match coincident {
                Some((a, b)) => (a, b, 0.0),
                None => {
                    let first = evaluation.closest_particle;
                    (first, closest_partner(&pos, first), closest)
                }
            };
            // The last distance the scheme still resolved (at step 0, the current one).
            let reference = if previous_closest.is_finite() {
                previous_closest
            } else {
                closest
            };
            return Err(SimError::Collapse {
                step,
                time,
                what,
                first,
                second,
                distance,
                previous: previous_closest,
                advice: Advice::new(
                    resolving_dt(reference, pos.len())
                        .min(0.5 * if last_dt > 0.0 { last_dt } else { scene.run.dt }),
                    scene.run.t_end,
                    scene.run.max_steps,
                ),
            });
        }
        let warning = if step == 0 {
            judge_start(
                scene,
                &pos,
                stepper.current_force(),
                evaluation.closest_particle,
                closest,
            )?
        } else {
            None
        };
        contacts.update(&scene.domain, &pos, stepper.current_force());
        let on_boundary = contacts.on_boundary();
        let interrupted = stop.load(Ordering::Relaxed);
        let last = end_reached(step, time) || interrupted;
        let frame = Frame {
            step,
            time,
            energy,
            energy_change: previous_energy.map(|before| energy - before),
            energy_rose: previous_energy
                .is_some_and(|before| energy_rose(before, energy, scene.energy.rise_tolerance())),
            on_boundary,
            projected,
            positions: (step % scene.run.log_every == 0 || last).then_some(&pos),
            current: &pos,
            forces: stepper.current_force(),
            contacts: &contacts,
            closest_distance: closest,
            max_displacement,
            dt: last_dt,
            rejected,
            warning: warning.as_deref(),
        };
        previous_energy = Some(energy);
        previous_closest = closest;
        observer
            .frame(&frame)
            .map_err(|source| SimError::Observer { step, source })?;
        if last {
            summary = Some(Summary {
                interrupted: interrupted && !end_reached(step, time),
                steps: step,
                time,
                final_energy: energy,
                initial_energy,
                on_boundary,
                n: pos.len(),
            });
            break;
        }
        let dt = if method.is_adaptive() {
            scene.run.t_end - time
        } else {
            scene.run.time_of(step + 1) - time
        };
        if step >= scene.run.max_steps {
            return Err(SimError::TooManySteps {
                steps: step,
                time,
                t_end: scene.run.t_end,
            });
        }
        let report = stepper.advance(&scene.energy, &scene.domain, &mut pos, dt);
        // A step that no longer moves time on would repeat for ever.
        if method.is_adaptive() && time + report.dt <= time {
            return Err(SimError::StepUnderflow {
                step,
                time,
                t_end: scene.run.t_end,
                dt: report.dt,
            });
        }
        projected = report.projected;
        max_displacement = report.max_displacement;
        last_dt = report.dt;
        rejected = report.rejected;
        time = if method.is_adaptive() {
            time + report.dt
        } else {
            scene.run.time_of(step + 1)
        };
    }
    let summary = summary.expect("the loop always reaches its last step");
    observer
        .finish(&summary)
        .map_err(|source| SimError::Observer {
            step: summary.steps,
            source,
        })?;
    Ok(summary)
}
