//! `confine reproduce`: every experiment of Section 4 (or, with `--space`, its counterparts in
//! space), then the table of observations.

use super::terminal::{say, tell};
use anyhow::{Context, Result};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

pub fn reproduce(out: &Path, quick: bool, space: bool, stop: &AtomicBool) -> Result<bool> {
    let options = confine::reproduce::Options {
        out: out.to_path_buf(),
        quick,
        space,
    };
    let started = Instant::now();
    let report =
        confine::reproduce::run(&options, stop, &mut |line| tell(line)).context(if space {
            "reproducing Section 4 in space"
        } else {
            "reproducing Section 4"
        })?;
    if let Some(experiment) = &report.interrupted {
        say(&format!(
            "interrupted during {experiment}; the recordings written so far are complete"
        ))?;
        return Ok(true);
    }
    say(report.markdown().trim_end())?;
    say(&format!(
        "{} recordings and {} figures in {} ({:.1} s wall); the table is also in table.md and observations.csv.",
        report.recordings.len(),
        report.figures.len(),
        out.display(),
        started.elapsed().as_secs_f64()
    ))?;
    Ok(false)
}
