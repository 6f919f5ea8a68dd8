//! `confine recover FILE.partial`: a killed run's recording made complete.

use super::terminal::say;
use anyhow::{bail, Result};
use confine::output::file::{self, PARTIAL_SUFFIX};
use confine::output::run_progress;
use std::path::{Path, PathBuf};

/// Recovers `partial` into `save`, or into its own name without `.partial`.
pub fn recover(partial: &Path, save: Option<&Path>, force: bool) -> Result<()> {
    // Only a run's partial file is read and then removed: never a finished file of the user's.
    let name = partial.to_string_lossy();
    let stem = match name.strip_suffix(PARTIAL_SUFFIX) {
        Some(stem) if !stem.is_empty() => PathBuf::from(stem),
        _ => bail!(
            "{} does not end in {}: recover completes the partial file a killed run left, e.g. out.rrd.partial or out.arrow.partial",
            partial.display(),
            PARTIAL_SUFFIX
        ),
    };
    let table = file::is_table(partial);
    let target = save.map_or(stem, Path::to_path_buf);
    let same = |a: &Path, b: &Path| match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(a), Ok(b)) => {
            use std::os::unix::fs::MetadataExt;
            a.dev() == b.dev() && a.ino() == b.ino()
        }
        _ => false,
    };
    if same(partial, &target) {
        bail!(
            "--save {} is the partial file itself; name another file",
            target.display()
        );
    }
    let extension = if table { "arrow" } else { "rrd" };
    if target.extension().is_none_or(|e| e != extension) {
        bail!(
            "--save {}: {} holds a {}, which goes to a .{extension} file",
            target.display(),
            partial.display(),
            if table { "table" } else { "recording" }
        );
    }
    if table {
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
