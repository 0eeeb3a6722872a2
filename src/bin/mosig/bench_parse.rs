//! `mosig bench parse DIR [--runs N]`: BVH parse and parse + forward-kinematics throughput over
//! every Bandai dataset-1 file, printed as MB/s (1 MB = 10^6 bytes of BVH text): the median of N
//! runs (default 7), and the best run, which is what a busy machine distorts least.
//!
//! DIR may be the dataset-1 folder itself, a folder holding `dataset-1/` (e.g. `bandai-namco/`), or
//! a folder holding `bandai-namco/dataset-1/` (e.g. the shared data root). The output lines have
//! the same shape as `bench/parse_three.mjs` prints for three.js's `BVHLoader`, so both compare.

use motion_signatures::bvh;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Runs the benchmark.
pub fn run(args: &[String]) -> Result<(), String> {
    let mut dir: Option<&str> = None;
    let mut runs = 7usize;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--runs" => {
                runs = it
                    .next()
                    .and_then(|n| n.parse().ok())
                    .filter(|&n| n > 0)
                    .ok_or("--runs needs a positive number")?;
            }
            other if dir.is_none() => dir = Some(other),
            other => return Err(format!("unexpected argument '{other}'")),
        }
    }
    let dir = dir.ok_or("usage: mosig bench parse DIR [--runs N]")?;
    let files = dataset1_files(Path::new(dir))?;
    let texts: Vec<String> = files
        .iter()
        .map(|p| std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display())))
        .collect::<Result<_, _>>()?;
    let bytes: usize = texts.iter().map(String::len).sum();

    // Parse once untimed: it checks every file and warms caches.
    let mut frames = 0usize;
    for (t, p) in texts.iter().zip(&files) {
        let b = bvh::parse(t).map_err(|e| e.in_file(&p.display().to_string()).to_string())?;
        frames += b.frame_count();
    }
    println!(
        "BVH parse benchmark: {} dataset-1 files, {:.2} MB, {frames} frames, median of {runs} runs",
        texts.len(),
        bytes as f64 / 1e6
    );

    let parse_only = sorted_seconds(runs, || {
        let mut n = 0usize;
        for t in &texts {
            n += bvh::parse(t).map_or(0, |b| b.motion.len());
        }
        n
    });
    report(
        "parse",
        &format!("rust {}", crate::ENGINE),
        bytes,
        &parse_only,
    );

    let with_fk = sorted_seconds(runs, || {
        let mut n = 0usize;
        for t in &texts {
            if let Ok(b) = bvh::parse(t) {
                n += b.world_positions().data.len();
            }
        }
        n
    });
    report(
        "parse+FK",
        &format!("rust {}", crate::ENGINE),
        bytes,
        &with_fk,
    );
    Ok(())
}

/// Prints one result line (the format `bench/parse_three.mjs` shares): median time and MB/s,
/// then the best run's MB/s.
fn report(what: &str, engine: &str, bytes: usize, times: &[f64]) {
    let median = times[times.len() / 2];
    let best = times[0];
    let mbps = |s: f64| bytes as f64 / 1e6 / s;
    println!(
        "{what:<10} {engine:<28} {:>9.1} ms {:>9.1} MB/s   (best {:.1} MB/s)",
        median * 1e3,
        mbps(median),
        mbps(best)
    );
}

/// Times `work` `runs` times (`runs` > 0) and returns the times in seconds, fastest first; the
/// work's result is kept observable so it cannot be optimised away.
fn sorted_seconds(runs: usize, mut work: impl FnMut() -> usize) -> Vec<f64> {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            std::hint::black_box(work());
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times
}

/// Finds the dataset-1 BVH files below `dir` (see the module doc for the accepted layouts).
fn dataset1_files(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let candidates = [
        dir.join("bandai-namco").join("dataset-1"),
        dir.join("dataset-1"),
        dir.to_path_buf(),
    ];
    for c in &candidates {
        let Ok(entries) = std::fs::read_dir(c) else {
            continue;
        };
        let mut files: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("dataset-1_") && n.ends_with(".bvh"))
            })
            .collect();
        if !files.is_empty() {
            files.sort();
            return Ok(files);
        }
    }
    Err(format!(
        "no dataset-1_*.bvh files in {} (nor in its dataset-1/ or bandai-namco/dataset-1/)",
        dir.display()
    ))
}
