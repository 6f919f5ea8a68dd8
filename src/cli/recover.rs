//! `confine recover FILE.partial`: a killed run's recording made complete.

use super::terminal::say;
use anyhow::{bail, Result};
use confine::output::file::{self, PARTIAL_SUFFIX};
use confine::output::run_progress;
use std::path::{Path, PathBuf};

/// Recovers `partial` into `save`, or into its own name without `.partial`.
pub fn recover(partial: &Path, save: Option<&Path>, force: bool) -> Result<()> {
    let target = match save {
        Some(path) => path.to_path_buf(),
        None => {
            let name = partial.to_string_lossy();
            match name.strip_suffix(PARTIAL_SUFFIX) {
                Some(stem) if !stem.is_empty() => PathBuf::from(stem),
                _ => bail!(
                    "{} does not end in {}; name the complete recording with --save FILE.rrd",
                    partial.display(),
                    PARTIAL_SUFFIX
                ),
            }
        }
    };
    if file::is_table(partial) {
        let recovered = file::recover_table(partial, &target, force)?;
        return say(&format!(
            "recovered {} whole frames ({} rows) of the table into {}; removed {}.",
            recovered.frames,
            recovered.rows,
            recovered.written.display(),
            partial.display()
        ));
    }
    let recovered = file::recover(partial, &target, force, run_progress())?;
    let holds = recovered
        .progress
        .describe()
        .map_or(String::new(), |steps| format!("{steps}, "));
    say(&format!(
        "recovered {holds}{} messages, into {}{}; removed {}. Open it with `rerun {}`.",
        recovered.messages,
        recovered.written.display(),
        if recovered.dropped_bytes > 0 {
            format!(
                "; left out the last {} bytes, a message cut off when the run was killed",
                recovered.dropped_bytes
            )
        } else {
            String::new()
        },
        partial.display(),
        recovered.written.display()
    ))
}
