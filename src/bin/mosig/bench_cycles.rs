//! `mosig bench cycles DIR [--long-mb N]`: cycle extraction + features for the 90 locomotion clips of Bandai
//! dataset-1 (6 contents × 15 styles, take 001), after parsing and mapping.
//!
//! DIR is the dataset-1 folder or a folder holding it (`bandai-namco/`). Prints the median and best
//! of several rounds in ms, split into mapping (canonical positions) and cycles + features; then
//! the time and peak memory of one long clip: the frames of `walk_normal_001` repeated to about
//! 100 MB (or N MB) of BVH text, written to the system's temporary folder and removed afterwards
//! (in WebAssembly, which has no temporary folder, kept in memory: the time leaves out the read).

use crate::eval::DEFAULT_ACTIONS as ACTIONS;
use motion_signatures::bvh;
use motion_signatures::cycle::CycleOptions;
use motion_signatures::motion::{ClipFeatures, FeatureScales, Layout};
use motion_signatures::skeleton::Motion;
use std::path::{Path, PathBuf};
use std::time::Instant;

const ROUNDS: usize = 7;

/// Returns the take-001 locomotion files of dataset-1 under `dir`, sorted.
fn locomotion_files(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let folder = if dir.join("dataset-1").is_dir() {
        dir.join("dataset-1")
    } else {
        dir.to_path_buf()
    };
    let entries = std::fs::read_dir(&folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default();
            let mut parts = name.trim_end_matches(".bvh").split('_');
            parts.next() == Some("dataset-1")
                && parts.next().is_some_and(|c| ACTIONS.contains(&c))
                && parts.nth(1) == Some("001")
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(format!(
            "no dataset-1_<walk|walk-back|walk-left|walk-right|run|dash>_<style>_001.bvh in {}",
            folder.display()
        ));
    }
    Ok(files)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

pub fn run(args: &[String]) -> Result<(), String> {
    const USAGE: &str =
        "usage: mosig bench cycles DIR [--long-mb N] (DIR: dataset-1 or the folder holding it)";
    let dir = args.first().ok_or(USAGE)?;
    let long_mb = match args.get(1..).unwrap_or_default() {
        [] => 100,
        [flag, n] if flag == "--long-mb" => n
            .parse::<usize>()
            .ok()
            .filter(|&n| (1..=100_000).contains(&n))
            .ok_or_else(|| format!("--long-mb takes a size in MB (1 to 100000), not '{n}'"))?,
        _ => return Err(USAGE.to_string()),
    };
    let files = locomotion_files(Path::new(dir))?;
    let mut parsed = Vec::with_capacity(files.len());
    let t = Instant::now();
    for f in &files {
        let text = std::fs::read_to_string(f).map_err(|e| format!("{}: {e}", f.display()))?;
        parsed
            .push(bvh::parse(&text).map_err(|e| e.in_file(&f.display().to_string()).to_string())?);
    }
    let parse_ms = t.elapsed().as_secs_f64() * 1e3;
    let (opts, scales) = (CycleOptions::default(), FeatureScales::default());
    let (mut map_ms, mut cycle_ms) = (Vec::new(), Vec::new());
    let mut cycles = 0;
    for _ in 0..ROUNDS {
        let t = Instant::now();
        let motions = parsed
            .iter()
            .map(Motion::from_bvh)
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.to_string())?;
        map_ms.push(t.elapsed().as_secs_f64() * 1e3);
        let t = Instant::now();
        cycles = 0;
        for ((m, _), f) in motions.iter().zip(&files) {
            let features = ClipFeatures::from_motion(m, &opts, scales)
                .map_err(|e| format!("{}: {e}", f.display()))?;
            cycles += features.cycles.len();
        }
        cycle_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    println!(
        "bench cycles ({}): {} clips, {cycles} cycles × {} features; parse {parse_ms:.1} ms (once)",
        crate::ENGINE,
        files.len(),
        Layout::new(opts.frames, scales).len()
    );
    println!(
        "  map to canonical: median {:.1} ms, best {:.1} ms",
        median(map_ms.clone()),
        map_ms.iter().copied().fold(f64::INFINITY, f64::min)
    );
    println!(
        "  cycles + features: median {:.1} ms, best {:.1} ms (target ≤ 100 ms in wasm)",
        median(cycle_ms.clone()),
        cycle_ms.iter().copied().fold(f64::INFINITY, f64::min)
    );
    long_clip(&files, long_mb * 1_000_000)
}

/// Times read + parse + map + cycles + features of a clip of about `size` bytes built by repeating the frames of
/// a real walk, and reports the peak resident memory over that run (Linux: `VmHWM` of
/// /proc/self/status after resetting it through /proc/self/clear_refs; elsewhere not measured).
fn long_clip(files: &[PathBuf], size: usize) -> Result<(), String> {
    let Some(walk) = files
        .iter()
        .find(|f| f.ends_with("dataset-1_walk_normal_001.bvh"))
    else {
        println!("  long clip: skipped (no dataset-1_walk_normal_001.bvh)");
        return Ok(());
    };
    let text = std::fs::read_to_string(walk).map_err(|e| format!("{}: {e}", walk.display()))?;
    let (head, motion) = text
        .split_once("MOTION")
        .ok_or_else(|| format!("{}: no MOTION section", walk.display()))?;
    let mut lines = motion.lines().filter(|l| !l.trim().is_empty());
    lines.next(); // Frames: N
    let frame_time = lines.next().unwrap_or("Frame Time: 0.0333333");
    let frames: Vec<&str> = lines.collect();
    let per_repeat = frames.iter().map(|l| l.len() + 1).sum::<usize>().max(1);
    let repeats = size.div_ceil(per_repeat);
    let write = |out: &mut dyn std::io::Write| -> std::io::Result<()> {
        write!(
            out,
            "{head}MOTION\nFrames: {}\n{frame_time}\n",
            repeats * frames.len()
        )?;
        for _ in 0..repeats {
            for l in &frames {
                writeln!(out, "{l}")?;
            }
        }
        out.flush()
    };
    // Reading, parsing, mapping, cycles and features, with each stage's input dropped once used.
    let analyse = |text: String| -> Result<usize, String> {
        let bvh = bvh::parse(&text).map_err(|e| e.to_string())?;
        drop(text);
        let (motion, _) = Motion::from_bvh(&bvh).map_err(|e| e.to_string())?;
        drop(bvh);
        let features =
            ClipFeatures::from_motion(&motion, &CycleOptions::default(), FeatureScales::default())
                .map_err(|e| e.to_string())?;
        Ok(features.cycles.len())
    };
    let (bytes, seconds, result, stages, reset) = if cfg!(target_family = "wasm") {
        let mut text = Vec::new();
        write(&mut text).map_err(|e| e.to_string())?;
        let text = String::from_utf8(text).map_err(|e| e.to_string())?;
        let bytes = text.len() as u64;
        let t = Instant::now();
        let result = analyse(text);
        (
            bytes,
            t.elapsed().as_secs_f64(),
            result,
            "parse + map + cycles + features",
            false,
        )
    } else {
        let path = std::env::temp_dir().join("mosig-bench-long-walk.bvh");
        let file = std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        write(&mut std::io::BufWriter::new(file))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        let reset = std::fs::write("/proc/self/clear_refs", "5").is_ok();
        let t = Instant::now();
        let result = std::fs::read_to_string(&path)
            .map_err(|e| e.to_string())
            .and_then(analyse);
        let seconds = t.elapsed().as_secs_f64();
        let _ = std::fs::remove_file(&path);
        (
            bytes,
            seconds,
            result,
            "read + parse + map + cycles + features",
            reset,
        )
    };
    let cycles = result?;
    let peak = peak_memory_mb().filter(|_| reset);
    println!(
        "  long clip ({:.0} MB, {} frames): {stages} {seconds:.2} s, {cycles} cycles, peak memory {}",
        bytes as f64 / 1e6,
        repeats * frames.len(),
        match peak {
            Some(mb) => format!("{mb:.0} MB ({:.1}× the file)", mb * 1e6 / bytes.max(1) as f64),
            None => "not measured here".to_string(),
        }
    );
    Ok(())
}

/// Peak resident memory of this process since the last reset, MB (Linux only).
fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1e3)
}
