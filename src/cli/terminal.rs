//! What the terminal shows: lines on standard output and error that never panic, and the
//! progress bar.

use anyhow::{Context, Result};
use confine::output::WarningSink;
use confine::physics::observer::{Frame, Observer, ObserverError, RunInfo, Summary};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::Write;

/// Writes one line to standard output; a closed or full output is an error that names it, not a
/// panic.
pub fn say(line: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}")
        .and_then(|()| out.flush())
        .context("cannot write to standard output")
}

/// Writes one line to standard error; if even that is closed there is nobody left to tell.
pub fn tell(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// Shows steps and simulated time on a terminal; draws nothing otherwise.
pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    /// Prints warnings above the bar instead of through it.
    pub fn warnings(&self) -> WarningSink {
        let bar = self.bar.clone();
        Box::new(move |warning| bar.suspend(|| tell(&format!("warning: {warning}"))))
    }

    /// A bar on standard error when `visible`, nothing otherwise.
    pub fn new(visible: bool) -> Progress {
        Progress {
            bar: bar(
                visible,
                None,
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} steps  {msg}  eta {eta}",
            ),
        }
    }
}

/// A bar of `length` drawn by `template` on standard error when `visible`, hidden otherwise.
fn bar(visible: bool, length: Option<u64>, template: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(
        length,
        if visible {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        },
    );
    bar.set_style(ProgressStyle::with_template(template).expect("valid progress template"));
    bar
}

/// Counts the realisations of an ensemble that have ended, on a terminal; draws nothing until
/// the first count, nor when not visible.
pub struct Realisations {
    bar: ProgressBar,
}

impl Realisations {
    /// A counter of `count` realisations.
    pub fn new(visible: bool, count: u64) -> Realisations {
        Realisations {
            bar: bar(
                visible,
                Some(count),
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} realisations ended  eta {eta}",
            ),
        }
    }

    /// `ended` realisations have ended.
    pub fn ended(&self, ended: usize) {
        self.bar.set_position(ended as u64);
    }

    /// Removes the counter.
    pub fn clear(&self) {
        self.bar.finish_and_clear();
    }
}

impl<const D: usize> Observer<D> for Progress {
    fn start(&mut self, run: &RunInfo<'_, D>) -> Result<(), ObserverError> {
        self.bar.set_length(run.steps);
        Ok(())
    }

    fn frame(&mut self, frame: &Frame<'_, D>) -> Result<(), ObserverError> {
        if let Some(warning) = frame.warning {
            self.bar
                .suspend(|| tell(&format!("warning: step {}: {warning}", frame.step)));
        }
        self.bar.set_position(frame.step);
        if frame.step.is_multiple_of(10) {
            self.bar.set_message(format!(
                "t = {:.1}  E = {:.6}  on wall {}",
                frame.time, frame.energy, frame.on_boundary
            ));
        }
        Ok(())
    }

    fn finish(&mut self, _summary: &Summary) -> Result<(), ObserverError> {
        self.bar.finish_and_clear();
        Ok(())
    }
}
