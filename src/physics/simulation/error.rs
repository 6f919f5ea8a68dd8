//! Why a run stops early, and what to do about a time step that is too long.

use crate::physics::initial::PlacementError;
use crate::physics::num::{Approx, Num};
use crate::physics::observer::ObserverError;

/// Why a run stopped before its end.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The initial data could not be placed.
    #[error(transparent)]
    Placement(#[from] PlacementError),
    /// One realisation of an ensemble stopped early.
    #[error("realisation {realisation} of the ensemble: {source}")]
    InRealisation {
        /// Which one.
        realisation: usize,
        /// Why.
        source: Box<SimError>,
    },
    /// An observer (the recording) failed.
    #[error("the recording failed at step {step}")]
    Observer {
        /// The step being reported.
        step: u64,
        /// What went wrong.
        source: ObserverError,
    },
    /// The explicit scheme broke down: a non-finite state, two particles on one point, or a collapsing pair.
    #[error("step {step} (t = {}): {what}: particles {first} and {second} are {distance:.3e} apart (the closest pair was {previous:.3e} apart one step before). The explicit step overshoots at this range; {advice}. The recording up to here is kept.", Num(*time))]
    Collapse {
        /// The step.
        step: u64,
        /// Its time.
        time: f64,
        /// What happened.
        what: String,
        /// One particle of the pair.
        first: usize,
        /// The other.
        second: usize,
        /// Their distance.
        distance: f64,
        /// The closest distance one step before.
        previous: f64,
        /// What to do.
        advice: Advice,
    },
    /// The first step throws a particle farther than the domain is wide.
    #[error("the first step cannot resolve the start: one step of Δt = {} moves particle {particle} by {reach:.3e}, farther than the whole domain is wide ({size:.3e}), so where it ends is the projection's doing, not the flow's; the closest pair, particles {first} and {second}, begins {distance:.3e} apart (its energy alone is {energy:.3e}); {advice}", Num(*dt))]
    StartUnresolved {
        /// The time step.
        dt: f64,
        /// The particle thrown farthest.
        particle: usize,
        /// How far.
        reach: f64,
        /// The diagonal of the domain.
        size: f64,
        /// One particle of the pair.
        first: usize,
        /// The other.
        second: usize,
        /// Their distance.
        distance: f64,
        /// The pair's own energy.
        energy: f64,
        /// What to do.
        advice: Advice,
    },
    /// The energy of the initial state is not finite: a law or a field overflows f64 there.
    #[error("the energy of the initial state is {energy}: the model's values overflow f64 at these positions (the closest pair, particles {first} and {second}, is {distance:.3e} apart); choose parameters of the law and the fields whose values stay finite there")]
    StartNotFinite {
        /// The energy.
        energy: f64,
        /// One particle of the closest pair.
        first: usize,
        /// The other.
        second: usize,
        /// Their distance.
        distance: f64,
    },
    /// The adaptive step no longer moves time on.
    #[error("step {step} (t = {} of t_end = {}): the adaptive step size fell to {dt:.3e}, too small to advance time; the tolerance cannot be met here (a near collision, or a tolerance below what the forces allow). The recording up to here is kept.", Num(*time), Num(*t_end))]
    StepUnderflow {
        /// The step.
        step: u64,
        /// Its time.
        time: f64,
        /// The final time.
        t_end: f64,
        /// The time step.
        dt: f64,
    },
    /// The run reached the step limit before t_end.
    #[error("the run took {steps} steps, the limit, and reached only t = {} of t_end = {}; raise the limit with --max-steps, or loosen --tolerance. The recording up to here is kept.", Approx(*time), Num(*t_end))]
    TooManySteps {
        /// Steps taken.
        steps: u64,
        /// Its time.
        time: f64,
        /// The final time.
        t_end: f64,
    },
}

/// What to do about a time step that is too long: a smaller Δt, or the honest answer that no
/// practical Δt helps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Advice {
    /// A step that resolves the pair.
    pub dt: f64,
    /// The steps that Δt would take to the end of the run.
    pub steps: f64,
    /// The run's step limit.
    pub max_steps: u64,
}

impl Advice {
    /// Advice for a step `dt` in a run to `t_end` with `max_steps`.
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
