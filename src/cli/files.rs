//! What became of a run's recording files, in words: written, or where the data are and how to
//! complete them.

use confine::output::file::{Placed, WriteFailure};
use confine::output::Output;
use std::path::{Path, PathBuf};

/// What a failed file holds and where, and how to complete it if it is not complete.
pub fn placed_failure(failure: &WriteFailure, at: &Path) -> String {
    let holds = failure
        .progress
        .describe()
        .unwrap_or_else(|| "the data written before the failure".to_string());
    if failure.complete {
        format!(
            "the recording holds {holds} and is complete in {}",
            at.display()
        )
    } else {
        format!(
            "the recording, {holds}, is kept in {}; free space, then run `confine recover {}` to complete it",
            at.display(),
            at.display()
        )
    }
}

/// A recording file that did not end complete at its own name.
pub struct FileProblem {
    /// Why (a full disk, a file that appeared meanwhile).
    cause: String,
    /// What the file holds and where it is.
    note: String,
}

impl FileProblem {
    /// The problem in words, leaving out a cause that `said` already names.
    fn told_after(&self, said: &str) -> String {
        if self.note.is_empty() {
            self.cause.clone()
        } else if said.contains(&self.cause) {
            self.note.clone()
        } else {
            format!("{}; {}", self.cause, self.note)
        }
    }
}

/// Finishes every file of `output`: the files written complete, and the problems.
pub fn finish_files(output: &Output) -> (Vec<PathBuf>, Vec<FileProblem>) {
    let mut written = Vec::new();
    let mut problems = Vec::new();
    for placed in output.finish_files() {
        match placed {
            Ok(Placed::Complete(path)) => written.push(path),
            Ok(Placed::Failed { failure, at }) => problems.push(FileProblem {
                note: placed_failure(&failure, &at),
                cause: failure.reason,
            }),
            Err(error) => problems.push(FileProblem {
                cause: error.to_string(),
                note: String::new(),
            }),
        }
    }
    (written, problems)
}

/// One error for a run's failure (if any) and its files' problems.
pub fn failure_message(run_failure: Option<String>, problems: &[FileProblem]) -> Option<String> {
    let mut message = run_failure.unwrap_or_default();
    for problem in problems {
        let told = problem.told_after(&message);
        if message.is_empty() {
            message = told;
        } else {
            message.push_str(&format!("; {told}"));
        }
    }
    (!message.is_empty()).then_some(message)
}

/// " Recording written to a.rrd; open it with `rerun a.rrd`." (empty without files).
pub fn written_note(written: &[PathBuf]) -> String {
    if written.is_empty() {
        return String::new();
    }
    let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    format!(
        " Recording written to {}; open it with `rerun {}`.",
        names.join(", "),
        names[0]
    )
}
