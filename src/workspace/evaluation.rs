//! The leave-one-out table over workspace files: the grid it is computed on (kept between calls,
//! since phase-aligning the corpus costs as much as a sixth of the summary table and the page asks
//! for the same files again), and the table in parts for other threads.

use serde::Serialize;

use super::{IdentityChoice, Labels, Workspace, WorkspaceError};
use crate::eval::newpeople::{IdentityCurve, CURVE_POINTS};
use crate::eval::{
    read_snapshot, unfair_take, write_snapshot, EvalData, LeaveOneOut, Table, TablePart, Variant,
};
use crate::motion::Layout;

/// A leave-one-out table laid out for display: rows of formatted cells.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LooTable {
    /// The column headers.
    pub columns: [&'static str; 8],
    /// One row per section and method, cells formatted as `mosig eval` prints them.
    pub rows: Vec<Vec<String>>,
    /// Held-out cases over all rows.
    pub cases: usize,
    /// The table as `mosig eval` prints it.
    pub text: String,
}

impl LooTable {
    /// Lays out a computed table.
    pub fn new(table: &Table) -> LooTable {
        let pct = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v:.1}"));
        let rows = table
            .rows
            .iter()
            .map(|r| {
                vec![
                    r.section.clone(),
                    r.method.clone(),
                    r.cases.to_string(),
                    format!("{:.2}", r.mpjpe_cm),
                    format!("{:.2}", r.root_velocity_error),
                    format!("{:.3}", r.duration_error_s),
                    pct(r.nn_all_pct),
                    pct(r.nn_action_pct),
                ]
            })
            .collect();
        LooTable {
            columns: [
                "section",
                "method",
                "cases",
                "MPJPE cm",
                "root vel. err",
                "duration err s",
                "NN-all %",
                "NN-action %",
            ],
            rows,
            cases: table.rows.iter().map(|r| r.cases).sum(),
            text: table.to_string(),
        }
    }
}

/// A leave-one-out grid and what it was built from.
#[derive(Clone)]
pub(super) struct Evaluated {
    /// The files and their labels (a label edit builds the grid again).
    key: Vec<(usize, Labels)>,
    data: EvalData,
    layout: Layout,
}

/// Returns the variants of the page's table: the summary rows, or with `all` every variant.
fn variants(all: bool) -> Vec<Variant> {
    if all {
        Variant::standard()
    } else {
        Variant::summary()
    }
}

impl Workspace {
    /// Computes the leave-one-out table over files forming a full person × action grid (take
    /// `001`, other takes as the noise floor): the summary rows (baselines, the paper's plain
    /// method, the best method), or with `all` every variant `mosig eval` prints.
    pub fn leave_one_out(
        &mut self,
        files: &[usize],
        all: bool,
    ) -> Result<LooTable, WorkspaceError> {
        let grid = self.evaluated(files)?;
        let table = LeaveOneOut::new(&grid.data, &grid.layout)?.table(&variants(all))?;
        Ok(LooTable::new(&table))
    }

    /// Builds the leave-one-out grid of `files` ahead of [`Workspace::leave_one_out`] (phase
    /// alignment included), which then starts computing at once.
    pub fn prepare_leave_one_out(&mut self, files: &[usize]) -> Result<(), WorkspaceError> {
        self.evaluated(files).map(|_| ())
    }

    /// Returns the leave-one-out grid of `files` (as [`Workspace::leave_one_out`] builds it) as
    /// snapshot bytes for an [`Evaluation`] on another thread.
    pub fn leave_one_out_snapshot(&mut self, files: &[usize]) -> Result<Vec<u8>, WorkspaceError> {
        let grid = self.evaluated(files)?;
        Ok(write_snapshot(&grid.data, &grid.layout))
    }

    /// Returns the cached leave-one-out grid of `files`, built again when the files or their
    /// labels changed.
    fn evaluated(&mut self, files: &[usize]) -> Result<&Evaluated, WorkspaceError> {
        // The same clips as `mosig eval`: a second take read circularly is no fair noise floor.
        let fair: Vec<usize> = files
            .iter()
            .copied()
            .filter(|&i| match (self.entry(i), self.features(i)) {
                (Ok(entry), Ok(f)) => unfair_take(&entry.labels, f, "001").is_none(),
                _ => true,
            })
            .collect();
        let key = fair
            .iter()
            .map(|&i| Ok((i, self.entry(i)?.labels.clone())))
            .collect::<Result<Vec<_>, WorkspaceError>>()?;
        // A stale grid goes before the new one is built (tens of MB).
        if let Some(grid) = self.evaluated.take().filter(|e| e.key == key) {
            return Ok(self.evaluated.insert(grid));
        }
        let files = self.corpus(&fair)?;
        let data = EvalData::from_corpus(&files.corpus, &[], "001")?;
        Ok(self.evaluated.insert(Evaluated {
            key,
            data,
            layout: files.layout,
        }))
    }
}

/// A leave-one-out grid read from a snapshot (on another thread): computes parts of the table
/// and the identity curve.
pub struct Evaluation {
    data: EvalData,
    layout: Layout,
    /// The identity curve measured so far by [`Evaluation::identity_step`].
    curve: Option<IdentityCurve>,
}

impl Evaluation {
    /// Reads snapshot bytes from [`Workspace::leave_one_out_snapshot`].
    pub fn from_snapshot(snapshot: &[u8]) -> Result<Evaluation, WorkspaceError> {
        let (data, layout) = read_snapshot(snapshot)?;
        Ok(Evaluation {
            data,
            layout,
            curve: None,
        })
    }

    /// Measures the error/identity curve on the grid's people and the identity chosen on it
    /// (takes two model builds per person: the page runs it on a worker).
    pub fn identity_choice(&self) -> Result<IdentityChoice, WorkspaceError> {
        Ok(IdentityChoice::measure(&self.data, &self.layout)?)
    }

    /// Measures the identity curve one person further (two model builds), as
    /// [`Evaluation::identity_choice`] does all at once; returns the choice once every person
    /// is measured, `None` before.
    pub fn identity_step(&mut self) -> Result<Option<IdentityChoice>, WorkspaceError> {
        let curve = self
            .curve
            .get_or_insert_with(|| IdentityCurve::new(&CURVE_POINTS));
        if !curve.step(&self.data, &self.layout)? {
            return Ok(None);
        }
        Ok(Some(IdentityChoice::chosen_on(curve.points())))
    }

    /// Computes part `index` of `count` of the table (summary rows, or with `all` every variant)
    /// as bytes for [`merge_leave_one_out`].
    pub fn part(&self, all: bool, index: usize, count: usize) -> Result<Vec<u8>, WorkspaceError> {
        let loo = LeaveOneOut::new(&self.data, &self.layout)?;
        Ok(loo.part(&variants(all), index, count)?.to_bytes())
    }
}

/// Merges the parts of one table (bytes from [`Evaluation::part`], any order) into the table
/// [`Workspace::leave_one_out`] returns.
pub fn merge_leave_one_out<B: AsRef<[u8]>>(
    parts: &[B],
    all: bool,
) -> Result<LooTable, WorkspaceError> {
    let parts = parts
        .iter()
        .map(|p| TablePart::from_bytes(p.as_ref()))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(LooTable::new(&TablePart::merge(&parts, &variants(all))?))
}
