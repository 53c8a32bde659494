//! Time series recorded by a simulation run, and the summary figures computed from them.
//!
//! A [`Trace`] is a table: named columns with units, one row per control period. A
//! [`Summary`] is a flat, ordered map of named figures (RMS errors, settling times, …) that
//! `plantc simulate` writes to `summary.json` and tests assert bounds on.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

/// One column of a trace.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Column {
    /// Column name, e.g. `theta_m3_true`.
    pub name: String,
    /// SI unit, e.g. `rad`.
    pub unit: String,
}

/// A recorded simulation: column headers and rows of equal length.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Trace {
    columns: Vec<Column>,
    rows: Vec<Vec<f64>>,
}

impl Trace {
    /// A trace with the given `(name, unit)` columns and no rows.
    pub fn new<'a>(columns: impl IntoIterator<Item = (&'a str, &'a str)>) -> Self {
        Trace {
            columns: columns
                .into_iter()
                .map(|(name, unit)| Column {
                    name: name.to_owned(),
                    unit: unit.to_owned(),
                })
                .collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row. Invariant: `row.len()` equals the number of columns (checked in debug
    /// builds; a mismatch is a bug in the scenario that records it).
    pub fn push(&mut self, row: Vec<f64>) {
        debug_assert_eq!(row.len(), self.columns.len(), "trace row length");
        self.rows.push(row);
    }

    /// The column headers.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// The rows in time order.
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// All values of the column called `name`, if there is one.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let index = self.columns.iter().position(|column| column.name == name)?;
        Some(self.rows.iter().map(|row| row[index]).collect())
    }

    /// CSV with a header row `name [unit]`.
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        let header: Vec<String> = self
            .columns
            .iter()
            .map(|c| format!("{} [{}]", c.name, c.unit))
            .collect();
        out.push_str(&header.join(","));
        out.push('\n');
        for row in &self.rows {
            for (index, value) in row.iter().enumerate() {
                if index > 0 {
                    out.push(',');
                }
                // `{:e}` keeps full precision and round-trips through a parser.
                let _ = write!(out, "{value:e}");
            }
            out.push('\n');
        }
        out
    }
}

/// Named summary figures of a run, in SI units, in a stable order.
pub type Summary = BTreeMap<String, f64>;
