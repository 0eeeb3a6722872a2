//! `mosig eval` on labelled data sets other than dataset-1's full grid: dataset-2 end to end,
//! small grids cut out of dataset-1 (hyper-parameters by documented defaults where there are too
//! few training rows), files named without Bandai's names, and the paper experiment as an option.

mod common;

use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;

/// A folder of copies of real files under new names, removed when dropped (outside the repo).
struct LinkDir(PathBuf);

impl LinkDir {
    /// Copies every `(name, target)` into a fresh temporary folder named after `tag` (copies, not
    /// symbolic links, so that the tests also build for targets without them).
    fn new(tag: &str, links: &[(String, PathBuf)]) -> LinkDir {
        let dir = std::env::temp_dir().join(format!("mosig-datasets-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        for (name, target) in links {
            std::fs::copy(target, dir.join(name)).expect("a copy");
        }
        LinkDir(dir)
    }
}

impl Drop for LinkDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `mosig eval` with `args`; returns its exit status, stdout and stderr.
fn eval(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mosig"))
        .arg("eval")
        .args(args)
        .output()
        .expect("mosig runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `mosig eval --json` and returns the report, failing on a non-zero exit.
fn eval_json(args: &[&str]) -> Value {
    let mut all = args.to_vec();
    all.push("--json");
    let (code, out, err) = eval(&all);
    assert_eq!(code, 0, "mosig eval {args:?} failed: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("not JSON ({e}): {out}"))
}

/// Returns the table rows of a report.
fn rows(report: &Value) -> &Vec<Value> {
    report["table"]["rows"].as_array().expect("rows")
}

/// Returns the row of `method` in the section starting with `section`.
fn row<'a>(report: &'a Value, section: &str, method: &str) -> Option<&'a Value> {
    rows(report).iter().find(|r| {
        r["method"] == method
            && r["section"]
                .as_str()
                .is_some_and(|s| s.starts_with(section))
    })
}

/// Checks that every figure of every row is a finite number.
fn assert_finite(report: &Value) {
    for r in rows(report) {
        for key in ["mpjpe_cm", "root_velocity_error", "duration_error_s"] {
            let v = r[key].as_f64();
            assert!(v.is_some_and(f64::is_finite), "{key} of {r}");
        }
        assert!(r["cases"].as_u64().is_some_and(|c| c > 0), "{r}");
    }
}

/// Returns the dataset-1 take-001 files of `people × actions` linked as the original names.
fn dataset_one_subset(tag: &str, people: &[&str], actions: &[&str]) -> Option<LinkDir> {
    let dir = common::require("bandai-namco/dataset-1")?;
    let mut links = Vec::new();
    for p in people {
        for a in actions {
            let name = format!("dataset-1_{a}_{p}_001.bvh");
            links.push((name.clone(), dir.join(&name)));
        }
    }
    Some(LinkDir::new(tag, &links))
}

fn path(d: &LinkDir) -> &str {
    d.0.to_str().expect("a UTF-8 temporary path")
}

const PEOPLE: [&str; 2] = ["1 observed", "all other actions"];
const ACTIONS: [&str; 2] = ["new action (basis C): 1", "new action (basis C): all"];

#[test]
fn dataset_two_gives_the_full_table_with_a_noise_floor_per_take_pair() {
    let Some(dir) = common::require("bandai-namco/dataset-2") else {
        return;
    };
    let dir = dir.to_str().expect("a UTF-8 path");
    let actions = "walk,run,walk-turn-left,walk-turn-right";
    let report = eval_json(&["--data", dir, "--actions", actions]);
    assert_finite(&report);
    assert_eq!(report["table"]["people"].as_array().map(Vec::len), Some(7));
    for a in actions.split(',') {
        for (later, earlier) in [(2, 1), (3, 1), (3, 2)] {
            let name = format!("{a} take {later} vs take {earlier}");
            let r = row(&report, "noise floor", &name).unwrap_or_else(|| panic!("no {name}"));
            assert_eq!(r["cases"], 7, "{r}");
        }
    }
    // Seven people give six training rows: everything is chosen by inner leave-one-out.
    for r in rows(&report) {
        let h = r["hyper_parameters"].as_str().unwrap_or_default();
        assert!(h == "none" || h == "inner leave-one-out", "{r}");
    }
    let transfer = row(&report, PEOPLE[1], "transfer").expect("transfer, all others observed");
    let mean = row(&report, PEOPLE[1], "baseline: mean").expect("the mean baseline");
    assert!(transfer["mpjpe_cm"].as_f64() < mean["mpjpe_cm"].as_f64());
    assert_eq!(report["paper"]["ran"], false);
    let note = report["paper"]["note"].as_str().unwrap_or_default();
    assert!(
        note.contains("childish") && note.contains("--paper"),
        "{note}"
    );
}

#[test]
fn a_two_by_two_grid_gives_a_table_with_the_defaults_named() {
    let Some(dir) = dataset_one_subset("2x2", &["normal", "happy"], &["walk", "run"]) else {
        return;
    };
    let report = eval_json(&["--data", path(&dir), "--actions", "walk,run"]);
    assert_finite(&report);
    // One training row everywhere: transfer uses its defaults, kernel transfer cannot run.
    for section in PEOPLE.iter().chain(&ACTIONS) {
        let t = row(&report, section, "transfer").expect("a transfer row");
        let h = t["hyper_parameters"].as_str().unwrap_or_default();
        assert!(h.starts_with("defaults ρ = 0.1, λ = 1"), "{h}");
        assert!(row(&report, section, "kernel transfer").is_none());
        assert!(row(&report, section, "plain").is_some());
    }
    let skipped = report["table"]["skipped"].as_array().expect("skipped rows");
    assert!(skipped.iter().any(|s| s["method"] == "kernel transfer"
        && s["reason"]
            .as_str()
            .is_some_and(|r| r.contains("at least 2 training rows"))));
    assert_eq!(report["paper"]["ran"], false);
}

#[test]
fn a_three_by_two_grid_tunes_where_it_can_and_defaults_where_it_cannot() {
    let people = ["normal", "happy", "sad"];
    let Some(dir) = dataset_one_subset("3x2", &people, &["walk", "run"]) else {
        return;
    };
    let report = eval_json(&["--data", path(&dir), "--actions", "walk,run"]);
    assert_finite(&report);
    let hyper = |section: &str, method: &str| -> String {
        row(&report, section, method)
            .and_then(|r| r["hyper_parameters"].as_str())
            .unwrap_or("(no row)")
            .to_string()
    };
    // New people: two training people, enough for inner leave-one-out of the linear model and
    // for kernel transfer's defaults; new actions: one training action.
    assert_eq!(hyper(PEOPLE[0], "transfer"), "inner leave-one-out");
    assert!(hyper(PEOPLE[0], "kernel transfer").starts_with("defaults s = 1"));
    assert!(hyper(ACTIONS[0], "transfer").starts_with("defaults ρ"));
    assert_eq!(hyper(ACTIONS[0], "kernel transfer"), "(no row)");
    // The paper experiment runs when asked on names of this grid.
    let report = eval_json(&[
        "--data",
        path(&dir),
        "--actions",
        "walk,run",
        "--paper",
        "normal,happy:sad:walk",
    ]);
    assert_eq!(report["paper"]["ran"], true, "{}", report["paper"]);
    assert_eq!(report["paper"]["setup"]["targets"][0], "run");
    assert!(!report["paper"]["cases"]
        .as_array()
        .expect("cases")
        .is_empty());
}

#[test]
fn files_without_bandai_names_give_a_table_and_skip_the_paper_experiment() {
    let Some(d1) = common::require("bandai-namco/dataset-1") else {
        return;
    };
    let mut links = Vec::new();
    for (person, style) in [("ann", "normal"), ("bo", "angry"), ("cy", "proud")] {
        for (action, content) in [("stroll", "walk"), ("sprint", "dash")] {
            let target = d1.join(format!("dataset-1_{content}_{style}_001.bvh"));
            links.push((format!("{person}-{action}.bvh"), target));
        }
    }
    let dir = LinkDir::new("names", &links);
    let args = ["--data", path(&dir), "--labels", "{person}-{action}"];
    let report = eval_json(&[&args[..], &["--actions", "stroll,sprint"]].concat());
    assert_finite(&report);
    assert_eq!(report["table"]["people"].as_array().map(Vec::len), Some(3));
    assert_eq!(report["paper"]["ran"], false);
    // The text output says so too, after the table.
    let (code, out, _) = eval(&[&args[..], &["--actions", "stroll,sprint"]].concat());
    assert_eq!(code, 0);
    assert!(out.contains("hyper-parameters") && out.contains("paper's experiment skipped"));
    // A paper set-up naming people the grid lacks is refused before anything is computed.
    let (code, _, err) = eval(
        &[
            &args[..],
            &["--actions", "stroll,sprint", "--paper", "ann:zed:stroll"],
        ]
        .concat(),
    );
    assert_ne!(code, 0);
    assert!(err.contains("no person 'zed'"), "{err}");
}

#[test]
fn a_grid_with_holes_lists_every_missing_cell() {
    let Some(d1) = common::require("bandai-namco/dataset-1") else {
        return;
    };
    let links: Vec<(String, PathBuf)> = [
        ("normal", "walk"),
        ("normal", "run"),
        ("happy", "walk"),
        ("sad", "walk"),
    ]
    .iter()
    .map(|(p, a)| {
        let name = format!("dataset-1_{a}_{p}_001.bvh");
        (name.clone(), d1.join(&name))
    })
    .collect();
    let dir = LinkDir::new("holes", &links);
    let (code, _, err) = eval(&["--data", path(&dir), "--actions", "walk,run"]);
    assert_ne!(code, 0);
    assert!(
        err.contains("2 of 6 cells") && err.contains("happy/run") && err.contains("sad/run"),
        "{err}"
    );
}

#[test]
fn repeated_actions_are_refused() {
    let (code, _, err) = eval(&["--data", ".", "--actions", "walk,walk,run,dash"]);
    assert_ne!(code, 0);
    assert!(err.contains("'walk' twice"), "{err}");
}

/// Links a 3 × 2 subset of dataset-1 as `<actor>_<gait>_<action>.bvh`: people of two parts.
fn two_part_people(tag: &str) -> Option<LinkDir> {
    let d1 = common::require("bandai-namco/dataset-1")?;
    let mut links = Vec::new();
    for (person, style) in [
        ("ann_slow", "old"),
        ("ann_fast", "active"),
        ("bo_slow", "tired"),
    ] {
        for action in ["walk", "run"] {
            let target = d1.join(format!("dataset-1_{action}_{style}_001.bvh"));
            links.push((format!("{person}_{action}.bvh"), target));
        }
    }
    Some(LinkDir::new(tag, &links))
}

#[test]
fn a_person_can_span_two_parts_of_the_name() {
    let Some(dir) = two_part_people("two-part") else {
        return;
    };
    let report = eval_json(&[
        "--data",
        path(&dir),
        "--labels",
        "{person:2}_{action}",
        "--actions",
        "walk,run",
    ]);
    let people: Vec<&str> = report["table"]["people"]
        .as_array()
        .expect("people")
        .iter()
        .filter_map(Value::as_str)
        .collect();
    assert_eq!(people, ["ann_fast", "ann_slow", "bo_slow"]);
    assert_finite(&report);
}

#[test]
fn a_labels_file_gives_the_table_its_pattern_gives() {
    let Some(dir) = two_part_people("labels-file") else {
        return;
    };
    let pattern = ["--labels", "{person:2}_{action}", "--actions", "walk,run"];
    let by_pattern = eval_json(&[&["--data", path(&dir)][..], &pattern].concat());
    // The same labels written as a CSV file (one quoted value), read back by --labels-file.
    let mut csv = String::from("file,person,action,take\n");
    for entry in std::fs::read_dir(&dir.0).expect("the link folder") {
        let name = entry
            .expect("an entry")
            .file_name()
            .to_string_lossy()
            .to_string();
        let (person, action) = name
            .trim_end_matches(".bvh")
            .rsplit_once('_')
            .expect("person_action");
        csv.push_str(&format!("\"{name}\",{person},{action},001\n"));
    }
    let file = std::env::temp_dir().join(format!("mosig-labels-{}.csv", std::process::id()));
    std::fs::write(&file, csv).expect("the labels file");
    let by_file = eval_json(&[
        "--data",
        path(&dir),
        "--labels-file",
        file.to_str().expect("a UTF-8 path"),
        "--actions",
        "walk,run",
    ]);
    let _ = std::fs::remove_file(&file);
    assert_eq!(by_file["table"]["people"], by_pattern["table"]["people"]);
    assert_eq!(by_file["table"]["rows"], by_pattern["table"]["rows"]);
    // A bad labels file names its line.
    let bad = std::env::temp_dir().join(format!("mosig-labels-bad-{}.csv", std::process::id()));
    std::fs::write(&bad, "file,person,action\na.bvh,ann\n").expect("a bad labels file");
    let (code, _, err) = eval(&["--data", path(&dir), "--labels-file", bad.to_str().unwrap()]);
    let _ = std::fs::remove_file(&bad);
    assert_ne!(code, 0);
    assert!(err.contains("line 2"), "{err}");
}

#[test]
fn every_subcommand_prints_its_usage_on_help() {
    for command in ["inspect", "cycles", "eval", "manifest", "bench"] {
        for flag in ["--help", "-h"] {
            let out = Command::new(env!("CARGO_BIN_EXE_mosig"))
                .args([command, flag])
                .output()
                .expect("mosig runs");
            let text = String::from_utf8_lossy(&out.stdout);
            assert!(out.status.success(), "{command} {flag}: {out:?}");
            assert!(
                text.starts_with(&format!("usage: mosig {command} ")),
                "{command} {flag}: {text}"
            );
        }
    }
}

#[test]
fn output_into_a_closed_pipe_ends_quietly() {
    let Some(file) = common::require("bandai-namco/dataset-1/dataset-1_walk_normal_001.bvh") else {
        return;
    };
    let file = file.to_str().expect("a UTF-8 path");
    for args in [
        vec!["inspect", file],
        vec!["inspect", file, "--json"],
        vec!["cycles", file, "--json"],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_mosig"))
            .args(&args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("mosig runs");
        // Closing the reading end at once: every write of the output meets a broken pipe.
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("mosig ends");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    }
}

#[test]
fn the_page_names_utf16_files_too() {
    let rig = include_str!("fixtures/bvh_rig.bvh");
    let le: Vec<u8> = [0xFF, 0xFE]
        .into_iter()
        .chain(rig.encode_utf16().flat_map(u16::to_le_bytes))
        .collect();
    let e = motion_signatures::workspace::parse_bvh(&le, Some("wide.bvh")).unwrap_err();
    assert!(
        e.to_string().contains("wide.bvh") && e.to_string().contains("UTF-16LE"),
        "{e}"
    );
    // Other bytes that are not UTF-8 keep their offset.
    let latin1 = [rig.as_bytes(), b"\xe9"].concat();
    let e = motion_signatures::workspace::parse_bvh(&latin1, Some("x.bvh")).unwrap_err();
    assert!(
        e.to_string().contains(&format!("offset {}", rig.len())),
        "{e}"
    );
}
