//! An ensemble's statistics in the recording of its first realisation: the density profile as a
//! bar chart, and the fractions on ∂Ω and in the wall layer and the mean energy with their 95 %
//! bands as time series,
//! all on the realisation's own timelines.

use super::palette::{rerun_colour, BLUE_RGB, ENERGY_RGB, SLIDING_RGB, WALL_RGB};
use super::paths;
use crate::physics::observer::ObserverError;
use crate::physics::simulation::{EnsembleStatistics, Estimate};
use rerun::{RecordingStream, RecordingStreamResult};

/// A recorder of an ensemble's first realisation, which logs the ensemble's statistics after
/// the run.
pub trait EnsembleLog<const D: usize> {
    /// Logs an ensemble's statistics after its first realisation's run, and sends them.
    fn log_ensemble(&mut self, statistics: &EnsembleStatistics<D>) -> Result<(), ObserverError>;
}

/// Logs `statistics` into `rec`, one entry per logged step.
pub(super) fn log_ensemble<const D: usize>(
    rec: &RecordingStream,
    statistics: &EnsembleStatistics<D>,
) -> RecordingStreamResult<()> {
    let k = statistics.realisations;
    let layer = format!("fraction within {:.3} of ∂Ω", statistics.layer);
    for (path, what, rgb) in [
        (paths::ENSEMBLE_WALL_FRACTION, "fraction on ∂Ω", SLIDING_RGB),
        (paths::ENSEMBLE_LAYER_FRACTION, layer.as_str(), BLUE_RGB),
        (paths::ENSEMBLE_ENERGY, "mean E", ENERGY_RGB),
    ] {
        rec.log_static(
            format!("{path}/mean"),
            &rerun::SeriesLines::new()
                .with_names([format!("{what}, mean of {k} realisations")])
                .with_colors([rerun_colour(rgb)])
                .with_widths([2.0]),
        )?;
        for bound in ["low", "high"] {
            rec.log_static(
                format!("{path}/{bound}"),
                &rerun::SeriesLines::new()
                    .with_names([format!("{what}, 95 % band ({bound})")])
                    .with_colors([rerun_colour(WALL_RGB)])
                    .with_widths([1.0]),
            )?;
        }
    }
    if let (Some(warning), Some(last)) = (statistics.warning(), statistics.frames.last()) {
        rec.set_time_sequence("step", last.step as i64);
        rec.set_duration_secs("sim_time", last.time);
        rec.log(
            paths::EVENTS,
            &rerun::TextLog::new(format!("ensemble: {warning}"))
                .with_level(rerun::TextLogLevel::WARN),
        )?;
    }
    let edges = statistics.profile.edges();
    let centres: Vec<f64> = edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let width = (edges[1] - edges[0]) as f32;
    for frame in &statistics.frames {
        rec.set_time_sequence("step", frame.step as i64);
        rec.set_duration_secs("sim_time", frame.time);
        rec.log(
            paths::ENSEMBLE_DENSITY,
            &rerun::BarChart::new(frame.density.as_slice())
                .with_abscissa(centres.as_slice())
                .with_widths([width])
                .with_color(rerun_colour(BLUE_RGB)),
        )?;
        // Fractions lie in [0, 1], whatever the normal approximation's band says.
        for (path, estimate, range) in [
            (
                paths::ENSEMBLE_WALL_FRACTION,
                frame.wall_fraction,
                (0.0, 1.0),
            ),
            (
                paths::ENSEMBLE_LAYER_FRACTION,
                frame.layer_fraction,
                (0.0, 1.0),
            ),
            (
                paths::ENSEMBLE_ENERGY,
                frame.energy,
                (f64::NEG_INFINITY, f64::INFINITY),
            ),
        ] {
            log_band(rec, path, estimate, range)?;
        }
    }
    Ok(())
}

fn log_band(
    rec: &RecordingStream,
    path: &str,
    estimate: Estimate,
    (lowest, highest): (f64, f64),
) -> RecordingStreamResult<()> {
    for (series, value) in [
        ("mean", estimate.mean),
        ("low", (estimate.mean - estimate.half_width).max(lowest)),
        ("high", (estimate.mean + estimate.half_width).min(highest)),
    ] {
        rec.log(format!("{path}/{series}"), &rerun::Scalars::single(value))?;
    }
    Ok(())
}
