//! `--compare`: the energy of every run of a comparison on one time axis, and a summary line per
//! run.

use super::connection::{ConnectionWatch, WarningSink, Watcher};
use super::palette::rerun_colour;
use super::paths;
use crate::physics::num::{counted, Energy9, Num};
use crate::physics::observer::{Frame, Observer, ObserverError, RunInfo, Summary};
use rerun::RecordingStream;

/// Logs one run of a comparison: its energy under `compare/<label>` on the shared time axis.
pub struct CompareRecorder {
    rec: RecordingStream,
    label: String,
    timeline: &'static str,
    time_scale: f64,
    colour: [u8; 3],
    watcher: Watcher,
}

impl CompareRecorder {
    /// A recorder for the run labelled `label`, on `timeline` at `time_scale` × its time, in
    /// `colour`.
    pub fn new(
        rec: RecordingStream,
        label: &str,
        timeline: &'static str,
        time_scale: f64,
        colour: [u8; 3],
    ) -> CompareRecorder {
        CompareRecorder {
            rec,
            label: label.to_string(),
            timeline,
            time_scale,
            colour,
            watcher: Watcher::none(),
        }
    }

    /// Checks the live connections every step: a viewer that goes away is reported through
    /// `warn`, and ends the run when it was the only sink.
    pub fn watching(mut self, watch: ConnectionWatch, warn: WarningSink) -> CompareRecorder {
        self.watcher = Watcher { watch, warn };
        self
    }

    /// `compare/dt_0.5` for the run labelled `dt=0.5` ('=' would need escaping in a path).
    fn entity(&self) -> String {
        format!("{}/{}", paths::COMPARE, self.label.replace('=', "_"))
    }
}

impl<const D: usize> Observer<D> for CompareRecorder {
    fn start(&mut self, _run: &RunInfo<'_, D>) -> Result<(), ObserverError> {
        let c = self.colour;
        self.rec.log_static(
            self.entity(),
            &rerun::SeriesLines::new()
                .with_names([self.label.as_str()])
                .with_colors([rerun_colour(c)]),
        )?;
        Ok(())
    }

    fn frame(&mut self, frame: &Frame<'_, D>) -> Result<(), ObserverError> {
        self.watcher
            .check(&self.rec, paths::COMPARE_LOG, frame.step)?;
        self.rec
            .set_duration_secs(self.timeline, frame.time * self.time_scale);
        self.rec
            .log(self.entity(), &rerun::Scalars::single(frame.energy))?;
        Ok(())
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.rec.log(
            paths::COMPARE_LOG,
            &rerun::TextLog::new(format!(
                "{}: {} to t = {}, E from {} to {}, {}",
                self.label,
                counted(summary.steps, "step"),
                Num(summary.time),
                Energy9(summary.initial_energy),
                Energy9(summary.final_energy),
                rises_in_words(summary)
            ))
            .with_level(if summary.energy_rises > 0 {
                rerun::TextLogLevel::WARN
            } else {
                rerun::TextLogLevel::INFO
            }),
        )?;
        Ok(())
    }
}

/// "E rose in no step", "E rose in 1 step": how often the energy alarm went off in a run, or
/// that it was off.
pub fn rises_in_words(summary: &Summary) -> String {
    let rises = summary.energy_rises;
    if !summary.energy_alarm {
        "no energy alarm with noise (E fluctuates)".to_string()
    } else if rises == 0 {
        "E rose in no step".to_string()
    } else {
        format!("E rose in {}", counted(rises, "step"))
    }
}
