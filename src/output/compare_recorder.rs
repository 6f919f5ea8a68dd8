//! `--compare`: the energy of every run of a comparison on one time axis, and a summary line per
//! run.

use super::connection::{ConnectionWatch, WarningSink, Watcher};
use super::palette::rerun_colour;
use super::paths;
use crate::physics::observer::{Frame, Observer, ObserverError, RunInfo, Summary};
use rerun::RecordingStream;

/// Logs one run of a comparison: its energy under `compare/<label>` on the shared time axis.
pub struct CompareRecorder {
    rec: RecordingStream,
    label: String,
    timeline: &'static str,
    time_scale: f64,
    colour: [u8; 3],
    rises: usize,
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
            rises: 0,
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

impl Observer for CompareRecorder {
    fn start(&mut self, _run: &RunInfo<'_>) -> Result<(), ObserverError> {
        let c = self.colour;
        self.rec.log_static(
            self.entity(),
            &rerun::SeriesLines::new()
                .with_names([self.label.as_str()])
                .with_colors([rerun_colour(c)]),
        )?;
        Ok(())
    }

    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        self.watcher
            .check(&self.rec, paths::COMPARE_LOG, frame.step)?;
        self.rec
            .set_duration_secs(self.timeline, frame.time * self.time_scale);
        self.rec
            .log(self.entity(), &rerun::Scalars::single(frame.energy))?;
        if frame.energy_rose {
            self.rises += 1;
        }
        Ok(())
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.rec.log(
            paths::COMPARE_LOG,
            &rerun::TextLog::new(format!(
                "{}: {} steps to t = {}, E from {:.9} to {:.9}, {} steps in which E rose",
                self.label,
                summary.steps,
                summary.time,
                summary.initial_energy,
                summary.final_energy,
                self.rises
            ))
            .with_level(if self.rises > 0 {
                rerun::TextLogLevel::WARN
            } else {
                rerun::TextLogLevel::INFO
            }),
        )?;
        Ok(())
    }
}
