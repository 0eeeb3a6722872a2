//! The running sums of the table's rows: per held-out row and variant, what the section rows
//! average ([`Acc`]), kept apart per held-out row so that parts of the table merge in a fixed
//! order ([`RowSums`]).

use super::table::Row;

/// Which mode is left out: people (signatures, basis B) or actions (new actions, basis C).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Roles {
    People,
    Actions,
}

/// Running sums of one row of the table.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Acc {
    pub(super) cases: usize,
    pub(super) mpjpe: f64,
    pub(super) velocity: f64,
    pub(super) duration: f64,
    pub(super) nn_all: usize,
    pub(super) nn_action: usize,
}

impl Acc {
    /// Adds the sums of `other` (one scored motion, or one held-out row's sums).
    pub(super) fn add(&mut self, other: &Acc) {
        self.cases += other.cases;
        self.mpjpe += other.mpjpe;
        self.velocity += other.velocity;
        self.duration += other.duration;
        self.nn_all += other.nn_all;
        self.nn_action += other.nn_action;
    }

    /// Counts one case with its `[mpjpe, velocity, duration]` errors.
    pub(super) fn add_errors(&mut self, [mpjpe, velocity, duration]: [f64; 3]) {
        self.cases += 1;
        self.mpjpe += mpjpe;
        self.velocity += velocity;
        self.duration += duration;
    }

    /// Returns the row of these sums: every figure averaged over the cases.
    pub(super) fn row(&self, section: &str, name: &str, description: &str) -> Row {
        let n = self.cases.max(1) as f64;
        Row {
            section: section.to_string(),
            method: name.to_string(),
            description: description.to_string(),
            cases: self.cases,
            mpjpe_cm: self.mpjpe / n,
            root_velocity_error: self.velocity / n,
            duration_error_s: self.duration / n,
            nn_all_pct: Some(100.0 * self.nn_all as f64 / n),
            nn_action_pct: Some(100.0 * self.nn_action as f64 / n),
            hyper_parameters: "none".into(),
        }
    }
}

/// The sums of one held-out row: per variant, one observed cell and all others observed.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct RowSums {
    /// People (basis B) or actions (basis C) held out.
    pub(super) roles: Roles,
    /// The held-out row.
    pub(super) row: usize,
    /// Per variant, `[one observed, all others observed]`.
    pub(super) sums: Vec<[Acc; 2]>,
}
