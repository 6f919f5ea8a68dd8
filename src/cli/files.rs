//! What became of a run's recording files, in words: written, or where the data are and how to
//! complete them.

use confine::output::file::{FileError, Placed, TableFile, WriteFailure};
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

impl FileProblem {
    /// The table's problem: a write that failed leaves its whole frames in the partial file.
    pub fn of_table<W, const D: usize>(error: &FileError, table: &TableFile<W, D>) -> FileProblem {
        let note = match error {
            FileError::Write { .. } if !table.is_empty() => format!(
                "the table, {}, is kept in {}; free space, then run `confine recover {}` to complete it",
                table.holds(),
                table.partial().display(),
                table.partial().display()
            ),
            _ => String::new(),
        };
        FileProblem {
            cause: error.to_string(),
            note,
        }
    }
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

/// " Recording written to a.rrd; open it with `rerun a.rrd`. Table written to a.arrow." (empty
/// without files).
pub fn written_note(written: &[PathBuf]) -> String {
    let (tables, recordings): (Vec<&PathBuf>, Vec<&PathBuf>) = written
        .iter()
        .partition(|p| p.extension().is_some_and(|e| e == "arrow"));
    let names = |paths: &[&PathBuf]| -> Vec<String> {
        paths.iter().map(|p| p.display().to_string()).collect()
    };
    let mut note = String::new();
    if let Some(first) = recordings.first() {
        note.push_str(&format!(
            " Recording written to {}; open it with `rerun {}`.",
            names(&recordings).join(", "),
            first.display()
        ));
    }
    if !tables.is_empty() {
        note.push_str(&format!(" Table written to {}.", names(&tables).join(", ")));
    }
    note
}
