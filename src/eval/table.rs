//! The leave-one-out table: rows per section and method, printable and serializable.

use std::fmt;

use serde::Serialize;

/// Section titles, in table order.
pub(crate) const SECTIONS: [&str; 5] = [
    "1 observed action -> each other action (eq. 7)",
    "all other actions observed -> the last (eq. 8)",
    "new action (basis C): 1 person observed -> each other person",
    "new action (basis C): all other people observed -> the last",
    "noise floor and bounds: real recordings (the oracle sees the truth)",
];

/// One row: a method (or baseline, or noise floor) in one section, averaged over its cases.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// Section title (which direction and how many observed).
    pub section: String,
    /// Method name.
    pub method: String,
    /// What the method does.
    pub description: String,
    /// Number of synthesized (or compared) motions.
    pub cases: usize,
    /// Mean per-joint position error, cm.
    pub mpjpe_cm: f64,
    /// Mean root-velocity error (units of the feature layout, cm/s).
    pub root_velocity_error: f64,
    /// Mean absolute cycle-duration error, s.
    pub duration_error_s: f64,
    /// % whose nearest real motion (of all) is the right person and action.
    pub nn_all_pct: Option<f64>,
    /// % whose nearest real motion of the target action is the right person.
    pub nn_action_pct: Option<f64>,
    /// How the row's hyper-parameters were set: `none`, `inner leave-one-out`, or the defaults
    /// used when there are too few training rows (see [`super::Tuning`]).
    pub hyper_parameters: String,
}

/// A row the table could not compute on this grid, with the reason.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SkippedRow {
    /// Section title.
    pub section: String,
    /// Method name.
    pub method: String,
    /// Why it is missing (too few training rows, ...).
    pub reason: String,
}

/// The whole leave-one-out table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table {
    /// People (rows of the data grid).
    pub people: Vec<String>,
    /// Actions (columns of the data grid).
    pub actions: Vec<String>,
    /// Feature vector length.
    pub feature_len: usize,
    /// Rows, grouped by section in order.
    pub rows: Vec<Row>,
    /// Rows that need more data than the grid holds, with the reason.
    pub skipped: Vec<SkippedRow>,
    /// Time taken, when the caller measured it (ms).
    pub elapsed_ms: Option<f64>,
}

impl Table {
    /// Returns the row of a method in a section whose title starts with `section`.
    pub fn find(&self, section: &str, method: &str) -> Option<&Row> {
        self.rows
            .iter()
            .find(|r| r.section.starts_with(section) && r.method == method)
    }
}

fn pct(v: Option<f64>) -> String {
    v.map_or("—".to_string(), |v| format!("{v:.1}"))
}

impl fmt::Display for Table {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "leave-one-out over {} people × {} actions ({}), {} features; chance NN-all {:.1} %, NN-action {:.1} %",
            self.people.len(),
            self.actions.len(),
            self.actions.join(", "),
            self.feature_len,
            100.0 / (self.people.len() * self.actions.len()).max(1) as f64,
            100.0 / self.people.len().max(1) as f64
        )?;
        // The method column fits the longest name (noise-floor rows name actions and takes).
        let w = self
            .rows
            .iter()
            .map(|r| r.method.chars().count())
            .max()
            .unwrap_or(0)
            .max(24);
        let mut section = "";
        for r in &self.rows {
            if r.section != section {
                section = &r.section;
                writeln!(f, "\n## {section}")?;
                writeln!(
                    f,
                    "| {:<w$} | {:>5} | {:>8} | {:>9} | {:>8} | {:>6} | {:>9} | hyper-parameters",
                    "method", "cases", "MPJPE cm", "root vel.", "dur. s", "NN-all", "NN-action"
                )?;
                writeln!(
                    f,
                    "|{:-<w2$}|{:->7}|{:->10}|{:->11}|{:->10}|{:->8}|{:->11}|{:-<18}",
                    "",
                    "",
                    "",
                    "",
                    "",
                    "",
                    "",
                    "",
                    w2 = w + 2
                )?;
            }
            writeln!(
                f,
                "| {:<w$} | {:>5} | {:>8.2} | {:>9.2} | {:>8.3} | {:>6} | {:>9} | {}",
                r.method,
                r.cases,
                r.mpjpe_cm,
                r.root_velocity_error,
                r.duration_error_s,
                pct(r.nn_all_pct),
                pct(r.nn_action_pct),
                r.hyper_parameters
            )?;
        }
        if !self.skipped.is_empty() {
            writeln!(f)?;
        }
        for s in &self.skipped {
            writeln!(f, "skipped {} in '{}': {}", s.method, s.section, s.reason)?;
        }
        if let Some(ms) = self.elapsed_ms {
            writeln!(f, "\ncomputed in {ms:.0} ms")?;
        }
        Ok(())
    }
}
