//! The leave-one-out table on the real Bandai dataset-1 against its recorded figures
//! (`tests/golden/eval-dataset-1.json`, the table `mosig eval --json` prints): every error within
//! 1e-9 relative, every case and nearest-neighbour count exact.

mod common;

use motion_signatures::eval::{LeaveOneOut, Row, Variant};
use serde_json::Value;

const GOLDEN: &str = include_str!("golden/eval-dataset-1.json");

/// Methods of the recorded table that the table no longer computes (options or ablations whose
/// figures docs/research.md keeps).
const REMOVED: [&str; 6] = [
    "plain-rank3",
    "centred",
    "centred-rank3",
    "transfer, rep. cycles",
    "shrunk offset",
    "full transfer",
];

/// Relative tolerance of every error figure.
const TOLERANCE: f64 = 1e-9;

/// Returns field `key` of a golden row as a number.
fn number(row: &Value, key: &str) -> f64 {
    row[key]
        .as_f64()
        .unwrap_or_else(|| panic!("golden row {row}: no number {key}"))
}

/// Returns how many of `cases` a percentage counts (the nearest-neighbour hits).
fn hits(pct: Option<f64>, cases: usize) -> Option<i64> {
    pct.map(|p| (p * cases as f64 / 100.0).round() as i64)
}

/// Returns the section and method of a golden row.
fn key(row: &Value) -> (Option<&str>, Option<&str>) {
    (row["section"].as_str(), row["method"].as_str())
}

/// Returns the differences between a computed row and its golden record, one line each.
fn differences(row: &Row, golden: &Value) -> Vec<String> {
    let mut out = Vec::new();
    let cases = number(golden, "cases") as usize;
    if row.cases != cases {
        out.push(format!("cases {} vs {cases}", row.cases));
    }
    for (key, got) in [
        ("mpjpe_cm", row.mpjpe_cm),
        ("root_velocity_error", row.root_velocity_error),
        ("duration_error_s", row.duration_error_s),
    ] {
        let want = number(golden, key);
        if (got - want).abs() > TOLERANCE * want.abs().max(got.abs()) {
            out.push(format!("{key} {got} vs {want}"));
        }
    }
    for (key, got) in [
        ("nn_all_pct", row.nn_all_pct),
        ("nn_action_pct", row.nn_action_pct),
    ] {
        let want = golden[key].as_f64();
        if hits(got, row.cases) != hits(want, cases) {
            out.push(format!("{key} {got:?} vs {want:?}"));
        }
    }
    out
}

#[test]
fn the_real_data_table_keeps_its_recorded_figures() {
    let golden: Value = serde_json::from_str(GOLDEN).expect("the golden file is JSON");
    let Some((loaded, data)) = common::locomotion() else {
        return;
    };
    let names = |key: &str| -> Vec<String> {
        golden[key]
            .as_array()
            .expect("a name list")
            .iter()
            .map(|v| v.as_str().expect("a name").to_string())
            .collect()
    };
    assert_eq!(data.people, names("people"));
    assert_eq!(data.actions, names("actions"));
    assert_eq!(data.feature_len as f64, number(&golden, "feature_len"));
    let loo = LeaveOneOut::new(&data, &loaded.layout).unwrap();
    let table = loo.table(&Variant::standard()).unwrap();
    let recorded = golden["rows"].as_array().expect("golden rows");
    let mut problems = Vec::new();
    for g in recorded {
        let (Some(section), Some(method)) = key(g) else {
            panic!("golden row without section or method: {g}");
        };
        let found = table
            .rows
            .iter()
            .find(|r| r.section == section && r.method == method);
        match (found, REMOVED.contains(&method)) {
            (Some(_), true) => {
                problems.push(format!("{section} / {method}: removed, yet computed"))
            }
            (None, true) => {}
            (None, false) => problems.push(format!("{section} / {method}: missing")),
            (Some(row), false) => problems.extend(
                differences(row, g)
                    .into_iter()
                    .map(|d| format!("{section} / {method}: {d}")),
            ),
        }
    }
    for r in &table.rows {
        let known = recorded
            .iter()
            .any(|g| key(g) == (Some(r.section.as_str()), Some(r.method.as_str())));
        if !known {
            problems.push(format!(
                "{} / {}: not in the golden file",
                r.section, r.method
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
