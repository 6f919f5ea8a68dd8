//! What a running simulation reports, and to whom. The physics knows only this trait; the Rerun
//! recording, the progress bar and the tests are all observers, and `()` observes nothing.

use crate::physics::contact::ContactTracker;
use crate::physics::integrator::Located;
use crate::physics::vectors::{Forces, Positions};

/// Whatever went wrong in an observer (a recording that failed, a viewer that went away).
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// Fixed facts of a run, reported once before the first step.
#[derive(Debug, Clone, Copy)]
pub struct RunInfo<'a, const D: usize = 2> {
    /// X°.
    pub initial: &'a Positions<D>,
    /// Steps of the run (an estimate, t_end/Δt, for the adaptive integrator).
    pub steps: u64,
}

/// The state at the start of step `step`, i.e. at time `time`.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a, const D: usize = 2> {
    /// The step number, 0 for the initial state.
    pub step: u64,
    /// The simulated time.
    pub time: f64,
    /// E(X).
    pub energy: f64,
    /// E now minus E one step before (`None` at step 0).
    pub energy_change: Option<f64>,
    /// Whether that change is a rise beyond the evaluation's error (never for the exact flow).
    pub energy_rose: bool,
    /// Particles on ∂Ω.
    pub on_boundary: usize,
    /// Particles projected back onto ∂Ω by the step that led here.
    pub projected: usize,
    /// Positions, present every `log_every` steps and at the last step.
    pub positions: Option<&'a Positions<D>>,
    /// Positions at this step, logged or not.
    pub current: &'a Positions<D>,
    /// F = −∇E at this state.
    pub forces: &'a Forces<D>,
    /// Contact state of every particle, and the attach and detach events of the last step.
    pub contacts: &'a ContactTracker<D>,
    /// Distance of the closest pair of particles.
    pub closest_distance: f64,
    /// Largest distance a particle moved in the step that led here (0 at step 0).
    pub max_displacement: f64,
    /// The step that led here (the adaptive integrator's accepted Δt; 0 at step 0).
    pub step_taken: f64,
    /// Attempts the adaptive integrator rejected before that step.
    pub rejected: usize,
    /// Wall events the event-driven integrator located in that step, which ends at the first.
    pub located: Located,
    /// Something the user should know about this step (at step 0: a start that the first step
    /// resolves poorly).
    pub warning: Option<&'a str>,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Whether the run was stopped (Ctrl-C, SIGTERM) before its end time.
    pub interrupted: bool,
    /// Steps taken.
    pub steps: u64,
    /// The time reached.
    pub time: f64,
    /// E at the end.
    pub final_energy: f64,
    /// E(X°).
    pub initial_energy: f64,
    /// Particles on ∂Ω at the end.
    pub on_boundary: usize,
    /// Particles.
    pub n: usize,
    /// Steps in which E rose beyond the evaluation's error (each one also a frame's
    /// `energy_rose`).
    pub energy_rises: u64,
    /// Wall events the event-driven integrator located, over the whole run.
    pub located: Located,
    /// Whether E was watched for rises: not with noise, under which E fluctuates.
    pub energy_alarm: bool,
    /// Evaluations by the paper's tree code in the plane that built its tree anew.
    pub tree_builds: u64,
    /// Evaluations by it that refitted the tree kept from the evaluation before.
    pub tree_refits: u64,
}

/// Whoever wants to hear about a run: one report before the first step, one per step, one at
/// the end. An error stops the run.
pub trait Observer<const D: usize = 2> {
    /// Before the first step.
    fn start(&mut self, _run: &RunInfo<'_, D>) -> Result<(), ObserverError> {
        Ok(())
    }

    /// At every step, the initial state and the last one included.
    fn frame(&mut self, frame: &Frame<'_, D>) -> Result<(), ObserverError>;

    /// After the last frame.
    fn finish(&mut self, _summary: &Summary) -> Result<(), ObserverError> {
        Ok(())
    }
}

impl<const D: usize> Observer<D> for () {
    fn frame(&mut self, _frame: &Frame<'_, D>) -> Result<(), ObserverError> {
        Ok(())
    }
}

impl<const D: usize, A: Observer<D>, B: Observer<D>> Observer<D> for (A, B) {
    fn start(&mut self, run: &RunInfo<'_, D>) -> Result<(), ObserverError> {
        self.0.start(run)?;
        self.1.start(run)
    }

    fn frame(&mut self, frame: &Frame<'_, D>) -> Result<(), ObserverError> {
        self.0.frame(frame)?;
        self.1.frame(frame)
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.0.finish(summary)?;
        self.1.finish(summary)
    }
}

/// An observer that may be absent (an output the user did not ask for).
impl<const D: usize, O: Observer<D>> Observer<D> for Option<O> {
    fn start(&mut self, run: &RunInfo<'_, D>) -> Result<(), ObserverError> {
        self.as_mut().map_or(Ok(()), |o| o.start(run))
    }

    fn frame(&mut self, frame: &Frame<'_, D>) -> Result<(), ObserverError> {
        self.as_mut().map_or(Ok(()), |o| o.frame(frame))
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.as_mut().map_or(Ok(()), |o| o.finish(summary))
    }
}

impl<const D: usize, O: Observer<D> + ?Sized> Observer<D> for &mut O {
    fn start(&mut self, run: &RunInfo<'_, D>) -> Result<(), ObserverError> {
        (**self).start(run)
    }

    fn frame(&mut self, frame: &Frame<'_, D>) -> Result<(), ObserverError> {
        (**self).frame(frame)
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        (**self).finish(summary)
    }
}
