//! Simulated time, owned in one place: the step budget, the step taken, the shortened last step
//! and the time of every step. The run loop asks the clock instead of telling fixed-step methods
//! from the adaptive one.

/// Where a run is in time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clock {
    dt: f64,
    t_end: f64,
    /// Whether the method takes the steps the clock gives it (every method but the adaptive).
    fixed: bool,
    steps: u64,
    step: u64,
    time: f64,
    last_step: f64,
}

/// A step that did not move time on: the adaptive step underflowed next to `time`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stalled {
    /// The step that was taken.
    pub taken: f64,
}

impl Clock {
    /// The clock of a run to `t_end` at t = 0, in steps of `dt` when `fixed`, otherwise with
    /// `dt` as the first trial step of a method that chooses its own.
    pub fn new(dt: f64, t_end: f64, fixed: bool) -> Clock {
        let whole = t_end / dt;
        let rounded = whole.round();
        // t_end a whole number of steps up to round-off counts as whole; otherwise the last
        // step is shortened so that the run ends exactly at t_end.
        let steps = if (whole - rounded).abs() <= 1e-9 * whole.max(1.0) {
            rounded as u64
        } else {
            whole.ceil() as u64
        };
        Clock {
            dt,
            t_end,
            fixed,
            steps,
            step: 0,
            time: 0.0,
            last_step: 0.0,
        }
    }

    /// Steps of the whole run: exact for fixed steps, t_end/Δt as an estimate for the adaptive
    /// method.
    pub fn planned_steps(&self) -> u64 {
        self.steps
    }

    /// Steps taken so far.
    pub fn step(&self) -> u64 {
        self.step
    }

    /// The simulated time now.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The step that led here (0 at the start).
    pub fn last_step(&self) -> f64 {
        self.last_step
    }

    /// Time at the start of fixed step `k`: k Δt, the last one shortened to end at t_end.
    pub fn time_of(&self, k: u64) -> f64 {
        (k as f64 * self.dt).min(self.t_end)
    }

    /// Whether the run has reached t_end: fixed methods land on it exactly, the adaptive one
    /// within round-off.
    pub fn at_end(&self) -> bool {
        if self.fixed {
            self.step >= self.steps
        } else {
            self.time >= self.t_end * (1.0 - 1e-12)
        }
    }

    /// The step the integrator may take now: exactly the next fixed step, or for the adaptive
    /// method the most it may take, what is left to t_end.
    pub fn budget(&self) -> f64 {
        if self.fixed {
            self.time_of(self.step + 1) - self.time
        } else {
            self.t_end - self.time
        }
    }

    /// Moves time on by the step the integrator took.
    pub fn advance(&mut self, taken: f64) -> Result<(), Stalled> {
        if self.fixed {
            // The time grid, not the sum of steps, so that step k is at k Δt exactly.
            self.time = self.time_of(self.step + 1);
        } else {
            if self.time + taken <= self.time {
                return Err(Stalled { taken });
            }
            self.time += taken;
        }
        self.step += 1;
        self.last_step = taken;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_uneven_horizon_shortens_the_last_step_and_ends_exactly() {
        let mut clock = Clock::new(0.3, 1.0, true);
        assert_eq!(clock.planned_steps(), 4);
        let mut budgets = Vec::new();
        while !clock.at_end() {
            let budget = clock.budget();
            budgets.push(budget);
            clock.advance(budget).unwrap();
        }
        assert_eq!(clock.time(), 1.0);
        assert_eq!(clock.step(), 4);
        assert!((budgets[3] - 0.1).abs() < 1e-15, "{budgets:?}");
    }

    #[test]
    fn the_adaptive_clock_adds_the_steps_taken_and_refuses_one_that_stalls() {
        let mut clock = Clock::new(0.5, 1.0, false);
        assert_eq!(clock.budget(), 1.0);
        clock.advance(0.25).unwrap();
        assert_eq!(
            (clock.time(), clock.last_step(), clock.budget()),
            (0.25, 0.25, 0.75)
        );
        assert_eq!(clock.advance(1e-300), Err(Stalled { taken: 1e-300 }));
        clock.advance(0.75).unwrap();
        assert!(clock.at_end());
    }
}
