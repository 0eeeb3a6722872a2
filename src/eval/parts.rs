//! The leave-one-out table in parts, so that threads or web workers can share one table.
//!
//! The table's work is one task per held-out row: the people's rows (new people, basis B), then
//! the actions' rows (new actions, basis C). Part `index` of `count` owns the tasks `t` with
//! `t % count == index` and the last part also computes the noise floors
//! ([`LeaveOneOut::part`](super::LeaveOneOut::part)). Each task's sums are kept apart, and
//! [`TablePart::merge`] adds them up in task order whatever the number of parts, so a table
//! merged from parts equals one computed in a single part.

use super::bytes::{Reader, Writer};
use super::sums::{Acc, Roles, RowSums};
use super::table::{Row, SkippedRow, Table, SECTIONS};
use super::variants::{Tuning, Variant};
use super::EvalError;

const MAGIC: &[u8; 8] = b"MOSIGTP2";

/// One part of a leave-one-out table: the sums of the held-out rows it owns.
#[derive(Clone, Debug, PartialEq)]
pub struct TablePart {
    /// This part's index, `0..count`.
    pub index: usize,
    /// How many parts the table is split into.
    pub count: usize,
    /// People of the data grid, in index order.
    pub people: Vec<String>,
    /// Actions of the data grid, in index order.
    pub actions: Vec<String>,
    /// Feature vector length.
    pub feature_len: usize,
    /// The names of the variants evaluated, in order.
    pub variants: Vec<String>,
    /// The owned rows' sums, in task order.
    pub(super) rows: Vec<RowSums>,
    /// The noise-floor rows (the last part only).
    pub noise: Option<Vec<Row>>,
}

impl TablePart {
    /// Returns which of `count` parts owns task `task` (held-out rows numbered people first).
    pub(super) fn owner(task: usize, count: usize) -> usize {
        task % count.max(1)
    }

    /// Returns the part as bytes that [`TablePart::from_bytes`] reads back exactly
    /// (little-endian: the magic `MOSIGTP2`, then the fields in order; counts as u32, sums as
    /// f64, text as a u32 length and UTF-8).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer(MAGIC.to_vec());
        w.u32(self.index);
        w.u32(self.count);
        w.strings(&self.people);
        w.strings(&self.actions);
        w.u32(self.feature_len);
        w.strings(&self.variants);
        w.u32(self.rows.len());
        for s in &self.rows {
            w.0.push(u8::from(s.roles == Roles::Actions));
            w.u32(s.row);
            w.u32(s.sums.len());
            for acc in s.sums.iter().flatten() {
                w.u32(acc.cases);
                w.f64(acc.mpjpe);
                w.f64(acc.velocity);
                w.f64(acc.duration);
                w.u32(acc.nn_all);
                w.u32(acc.nn_action);
            }
        }
        w.0.push(u8::from(self.noise.is_some()));
        if let Some(noise) = &self.noise {
            w.u32(noise.len());
            for row in noise {
                w.str(&row.section);
                w.str(&row.method);
                w.str(&row.description);
                w.str(&row.hyper_parameters);
                w.u32(row.cases);
                w.f64(row.mpjpe_cm);
                w.f64(row.root_velocity_error);
                w.f64(row.duration_error_s);
                for pct in [row.nn_all_pct, row.nn_action_pct] {
                    w.0.push(u8::from(pct.is_some()));
                    w.f64(pct.unwrap_or(0.0));
                }
            }
        }
        w.0
    }

    /// Reads a part written by [`TablePart::to_bytes`]; fails, naming the byte offset and what was
    /// read there, on bytes that are not a whole part.
    pub fn from_bytes(bytes: &[u8]) -> Result<TablePart, EvalError> {
        let mut r = Reader::new(bytes, MAGIC, "a leave-one-out table part")?;
        let index = r.u32("the part's index")?;
        let count = r.u32("the part count")?;
        let people = r.strings("a person's name")?;
        let actions = r.strings("an action's name")?;
        let feature_len = r.u32("the feature length")?;
        let variants = r.strings("a variant's name")?;
        // A held-out row takes at least 9 bytes, a variant's sums 72, a noise-floor row 62.
        let n = r.count("the held-out rows", 9)?;
        let mut rows = Vec::with_capacity(n);
        for _ in 0..n {
            let roles = match r.u8("a held-out row's role")? {
                0 => Roles::People,
                1 => Roles::Actions,
                other => return Err(r.error(&format!("role {other} (0 people or 1 actions)"))),
            };
            let row = r.u32("a held-out row")?;
            let v = r.count("a row's variants", 72)?;
            let sums = (0..v)
                .map(|_| Ok([read_acc(&mut r)?, read_acc(&mut r)?]))
                .collect::<Result<Vec<_>, EvalError>>()?;
            rows.push(RowSums { roles, row, sums });
        }
        let noise = match r.u8("the noise-floor flag")? {
            0 => None,
            1 => {
                let n = r.count("the noise-floor rows", 62)?;
                Some((0..n).map(|_| read_row(&mut r)).collect::<Result<_, _>>()?)
            }
            other => return Err(r.error(&format!("noise-floor flag {other} (0 or 1)"))),
        };
        r.finish()?;
        Ok(TablePart {
            index,
            count,
            people,
            actions,
            feature_len,
            variants,
            rows,
            noise,
        })
    }

    /// Merges the `count` parts of one table of `variants` (in any order) into the table.
    ///
    /// Fails, naming the problem, when the parts do not belong together: another data grid or
    /// variant list, a part missing or repeated, or a held-out row missing or computed twice.
    pub fn merge(parts: &[TablePart], variants: &[Variant]) -> Result<Table, EvalError> {
        let (mut rows, skipped) = TablePart::merge_rows(parts, variants)?;
        let mut noise = parts.iter().filter_map(|p| p.noise.as_ref());
        match (noise.next(), noise.next()) {
            (Some(n), None) => rows.extend(n.iter().cloned()),
            (None, _) => return Err(bad("no part holds the noise-floor rows")),
            (Some(_), Some(_)) => return Err(bad("two parts hold the noise-floor rows")),
        }
        let first = &parts[0];
        Ok(Table {
            people: first.people.clone(),
            actions: first.actions.clone(),
            feature_len: first.feature_len,
            rows,
            skipped,
            elapsed_ms: None,
        })
    }

    /// Merges the parts' sums into the rows of the four leave-one-out sections (no noise floors),
    /// and lists the rows the grid is too small for.
    pub(super) fn merge_rows(
        parts: &[TablePart],
        variants: &[Variant],
    ) -> Result<(Vec<Row>, Vec<SkippedRow>), EvalError> {
        let first = parts.first().ok_or_else(|| bad("no parts to merge"))?;
        let count = first.count;
        let names: Vec<&str> = variants.iter().map(|v| v.name.as_str()).collect();
        let mut seen = vec![false; count];
        for p in parts {
            if p.count != count || p.index >= count {
                return Err(bad(&format!(
                    "part {} of {} does not belong to a table in {count} parts",
                    p.index, p.count
                )));
            }
            if std::mem::replace(&mut seen[p.index], true) {
                return Err(bad(&format!("part {} is given twice", p.index)));
            }
            if p.people != first.people
                || p.actions != first.actions
                || p.feature_len != first.feature_len
            {
                return Err(bad(&format!(
                    "part {} was computed on another data grid",
                    p.index
                )));
            }
            if p.variants
                .iter()
                .map(String::as_str)
                .ne(names.iter().copied())
            {
                return Err(bad(&format!(
                    "part {} evaluated other variants ({}) than asked ({})",
                    p.index,
                    p.variants.join(", "),
                    names.join(", ")
                )));
            }
        }
        if let Some(missing) = seen.iter().position(|s| !s) {
            return Err(bad(&format!("part {missing} of {count} is missing")));
        }
        let mut sections: Vec<Vec<Row>> = vec![Vec::new(); 4];
        let mut skipped = Vec::new();
        let grid = [first.people.len(), first.actions.len()];
        for (k, roles) in [Roles::People, Roles::Actions].into_iter().enumerate() {
            let mut totals = vec![[Acc::default(), Acc::default()]; variants.len()];
            for r in 0..grid[k] {
                let mut found = parts
                    .iter()
                    .flat_map(|p| &p.rows)
                    .filter(|s| s.roles == roles && s.row == r);
                let sums = match (found.next(), found.next()) {
                    (Some(s), None) => s,
                    (None, _) => {
                        return Err(bad(&format!("held-out {} {r} is missing", role(roles))))
                    }
                    (Some(_), Some(_)) => {
                        return Err(bad(&format!(
                            "held-out {} {r} was computed twice",
                            role(roles)
                        )))
                    }
                };
                if sums.sums.len() != variants.len() {
                    return Err(bad(&format!(
                        "held-out {} {r} has sums of {} variants, not {}",
                        role(roles),
                        sums.sums.len(),
                        variants.len()
                    )));
                }
                for (total, row) in totals.iter_mut().zip(&sums.sums) {
                    total[0].add(&row[0]);
                    total[1].add(&row[1]);
                }
            }
            let training = grid[k].saturating_sub(1);
            for (v, [one, rest]) in variants.iter().zip(&totals) {
                let tuning = Tuning::of(&v.estimator, training);
                for (s, acc) in [(2 * k, one), (2 * k + 1, rest)] {
                    if let Tuning::Unavailable(reason) = &tuning {
                        skipped.push(SkippedRow {
                            section: SECTIONS[s].to_string(),
                            method: v.name.clone(),
                            reason: reason.clone(),
                        });
                        continue;
                    }
                    let mut row = acc.row(SECTIONS[s], &v.name, &v.description);
                    row.hyper_parameters = tuning.note();
                    sections[s].push(row);
                }
            }
        }
        Ok((sections.into_iter().flatten().collect(), skipped))
    }
}

/// Reads one variant's sums of a held-out row.
fn read_acc(r: &mut Reader<'_>) -> Result<Acc, EvalError> {
    Ok(Acc {
        cases: r.u32("a case count")?,
        mpjpe: r.f64("an MPJPE sum")?,
        velocity: r.f64("a velocity error sum")?,
        duration: r.f64("a duration error sum")?,
        nn_all: r.u32("a nearest-neighbour count")?,
        nn_action: r.u32("a nearest-neighbour count")?,
    })
}

/// Reads one noise-floor row.
fn read_row(r: &mut Reader<'_>) -> Result<Row, EvalError> {
    let section = r.string("a row's section")?;
    let method = r.string("a row's method")?;
    let description = r.string("a row's description")?;
    let hyper_parameters = r.string("a row's hyper-parameters")?;
    let cases = r.u32("a row's cases")?;
    let mpjpe_cm = r.f64("a row's MPJPE")?;
    let root_velocity_error = r.f64("a row's velocity error")?;
    let duration_error_s = r.f64("a row's duration error")?;
    let mut pct = || -> Result<Option<f64>, EvalError> {
        let some = r.u8("a percentage flag")? != 0;
        let v = r.f64("a percentage")?;
        Ok(some.then_some(v))
    };
    let (nn_all_pct, nn_action_pct) = (pct()?, pct()?);
    Ok(Row {
        section,
        method,
        description,
        cases,
        mpjpe_cm,
        root_velocity_error,
        duration_error_s,
        nn_all_pct,
        nn_action_pct,
        hyper_parameters,
    })
}

/// Returns the name of a held-out row's kind.
fn role(roles: Roles) -> &'static str {
    match roles {
        Roles::People => "person",
        Roles::Actions => "action",
    }
}

/// Returns the error of parts that do not merge.
fn bad(problem: &str) -> EvalError {
    EvalError::Data(format!("the table parts do not merge: {problem}"))
}
