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
    let root = common::data_root();
    for dir in [
        root.clone(),
        root.join("bandai-namco"),
        root.join("bandai-namco/dataset-1"),
    ] {
        let out = bench(&dir);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{}: {stdout}", dir.display());
        let lines: Vec<&str> = stdout.lines().collect();
        assert_eq!(lines.len(), 3, "{stdout}");
        assert!(lines[0].starts_with("BVH parse benchmark: 174 dataset-1 files, "));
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
    let out = bench(&common::data_root().join("skeletons"));
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("no dataset-1_*.bvh files in") && stderr.contains("skeletons"),
        "{stderr}"
    );
}
