//! `mosig bench parse`: finds the dataset-1 files from any of the accepted folders and prints
//! its figures; a folder without them is a clear error.

mod common;

use std::process::Command;

fn bench(dir: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mosig"))
        .args(["bench", "parse"])
        .arg(dir)
        .args(["--runs", "1"])
        .output()
        .expect("mosig runs")
}

#[test]
fn prints_parse_figures_from_every_accepted_folder() {
    let Some(dataset1) = common::require("bandai-namco/dataset-1") else {
        return;
    };
    let count = std::fs::read_dir(&dataset1)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.starts_with("dataset-1_") && n.ends_with(".bvh"))
        .count();
    // The dataset-1 folder, the folder holding it, and that one's parent when it is named
    // bandai-namco/ (the data root).
    let mut dirs = vec![dataset1.clone()];
    let bandai = dataset1.parent().unwrap().to_path_buf();
    if bandai.file_name().is_some_and(|n| n == "bandai-namco") {
        dirs.push(bandai.parent().unwrap().to_path_buf());
    }
    dirs.push(bandai);
    for dir in dirs {
        let out = bench(&dir);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{}: {stdout}", dir.display());
        let lines: Vec<&str> = stdout.lines().collect();
        assert_eq!(lines.len(), 3, "{stdout}");
        let head = format!("BVH parse benchmark: {count} dataset-1 files, ");
        assert!(lines[0].starts_with(&head), "{} vs {head}", lines[0]);
        for (line, what) in lines[1..].iter().zip(["parse ", "parse+FK "]) {
            assert!(
                line.starts_with(what) && line.contains(" rust native "),
                "{line}"
            );
            let mbps: f64 = line
                .split(" MB/s")
                .next()
                .and_then(|head| head.split_whitespace().last())
                .and_then(|v| v.parse().ok())
                .unwrap_or_else(|| panic!("no MB/s in {line}"));
            assert!(mbps > 0.0, "{line}");
        }
    }
}

#[test]
fn a_folder_without_dataset1_files_is_an_error() {
    // The fixtures hold BVH files, none of them named dataset-1_*.
    let fixtures = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures"));
    let out = bench(fixtures);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("no dataset-1_*.bvh files in") && stderr.contains("fixtures"),
        "{stderr}"
    );
}
