//! What a reproduction produced: the table of observations and the files written.

use std::fmt::Write as _;
use std::path::PathBuf;

/// One line of the table of observations.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The experiment.
    pub experiment: String,
    /// What the paper observes.
    pub observation: String,
    /// What was measured, and the result.
    pub measure: String,
    /// The result.
    pub value: String,
}

/// What a reproduction produced.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    /// The table of observations.
    pub rows: Vec<Row>,
    /// Named numbers behind the table (also written to `observations.csv`).
    pub values: Vec<(String, f64)>,
    /// The recordings written.
    pub recordings: Vec<PathBuf>,
    /// The figures written.
    pub figures: Vec<PathBuf>,
    /// The experiment a signal interrupted; the files of the earlier ones are complete.
    pub interrupted: Option<String>,
}

impl Report {
    /// The table of observations as Markdown.
    pub fn markdown(&self) -> String {
        let mut text = String::from(
            "| experiment | the paper observes | measured | value |\n|---|---|---|---|\n",
        );
        for row in &self.rows {
            let _ = writeln!(
                text,
                "| {} | {} | {} | {} |",
                row.experiment, row.observation, row.measure, row.value
            );
        }
        text
    }

    /// The named numbers as CSV.
    pub(super) fn csv(&self) -> String {
        let mut text = String::from("name,value\n");
        for (name, value) in &self.values {
            let _ = writeln!(text, "{name},{value}");
        }
        text
    }

    /// Adds a row.
    pub(super) fn push(
        &mut self,
        experiment: &str,
        observation: &str,
        measure: &str,
        value: String,
    ) {
        self.rows.push(Row {
            experiment: experiment.to_string(),
            observation: observation.to_string(),
            measure: measure.to_string(),
            value,
        });
    }

    /// Keeps a named number and returns it.
    pub(super) fn value(&mut self, name: impl Into<String>, value: f64) -> f64 {
        self.values.push((name.into(), value));
        value
    }
}
