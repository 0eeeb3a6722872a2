//! Shared helpers for integration tests: where the real motion data lives, and what a test does
//! when the part it needs is not there.
//!
//! Tests name data by its place below a data root: `bandai-namco/dataset-1/...`,
//! `bandai-namco/dataset-2/...` or `skeletons/...`. The data is looked for in the first of:
//! 1. `MOTION_DATA`: the folder holding `dataset-1/` (build.sh's variable, such as
//!    `../shared/data/bandai-namco`); `skeletons/` is looked for beside that folder;
//! 2. `MOTION_DATA_ROOT`: the folder holding `bandai-namco/` and `skeletons/`;
//! 3. `../shared/data` beside the crate, when it holds `bandai-namco/dataset-1/`;
//! 4. `.data/bandai-namco` in the crate, where `./build.sh` downloads dataset-1's locomotion
//!    clips when nothing local exists (no dataset-2, no skeletons).
//!
//! A test missing what it needs prints one line naming it and where it looked, and returns
//! (skips). With `CI=true` in the environment a missing file fails the test instead.
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};

/// Where the data is looked for: the Bandai Namco folder (holding `dataset-1/`), the skeletons
/// folder, and which rule of the module docs chose them.
struct Place {
    bandai: PathBuf,
    skeletons: PathBuf,
    rule: &'static str,
}

fn place() -> Place {
    if let Some(dir) = std::env::var_os("MOTION_DATA").filter(|v| !v.is_empty()) {
        let bandai = PathBuf::from(dir);
        let skeletons = bandai.join("../skeletons");
        return Place {
            bandai,
            skeletons,
            rule: "MOTION_DATA",
        };
    }
    let from_root = |root: PathBuf, rule| Place {
        bandai: root.join("bandai-namco"),
        skeletons: root.join("skeletons"),
        rule,
    };
    if let Some(root) = std::env::var_os("MOTION_DATA_ROOT").filter(|v| !v.is_empty()) {
        return from_root(PathBuf::from(root), "MOTION_DATA_ROOT");
    }
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let shared = crate_dir.join("../shared/data");
    if shared.join("bandai-namco/dataset-1").is_dir() {
        return from_root(shared, "../shared/data");
    }
    from_root(
        crate_dir.join(".data"),
        ".data, build.sh's download (no MOTION_DATA, MOTION_DATA_ROOT or ../shared/data)",
    )
}

/// Returns the file or folder `rel` (below a data root, see the module docs) would be at.
fn locate(place: &Place, rel: &str) -> PathBuf {
    let (top, rest) = rel.split_once('/').unwrap_or((rel, ""));
    let base = match top {
        "bandai-namco" => &place.bandai,
        "skeletons" => &place.skeletons,
        _ => panic!("test data path {rel:?} is neither below bandai-namco/ nor skeletons/"),
    };
    if rest.is_empty() {
        base.clone()
    } else {
        base.join(rest)
    }
}

/// Tells whether `CI=true`: missing data is then a failure, not a skip.
fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v.eq_ignore_ascii_case("true") || v == "1")
}

/// Reports what is missing (`what`: paths below a data root, each perhaps with a note): one line
/// on stderr (past the test harness's capture, so it shows in `cargo test` output) and `None`,
/// or a panic under CI.
fn missing<T>(what: &[String], place: &Place) -> Option<T> {
    let test = std::thread::current()
        .name()
        .unwrap_or("a test")
        .to_string();
    let mut looked = Vec::new();
    for top in ["bandai-namco", "skeletons"] {
        if what.iter().any(|w| w.starts_with(top)) {
            looked.push(format!("{top}/ = {}", locate(place, top).display()));
        }
    }
    let line = format!(
        "{test} needs {}; looked in {}, from {} (see tests/common/mod.rs)",
        what.join(", "),
        looked.join(" and "),
        place.rule
    );
    if in_ci() {
        panic!("CI=true and the motion data is incomplete: {line}");
    }
    let _ = writeln!(std::io::stderr(), "skipped: {line}");
    None
}

/// Returns the paths of `rels` (files or folders below a data root) when all exist; otherwise
/// reports the missing ones (see [`missing`]).
pub fn require_all(rels: &[&str]) -> Option<Vec<PathBuf>> {
    let place = place();
    let paths: Vec<PathBuf> = rels.iter().map(|r| locate(&place, r)).collect();
    let absent: Vec<String> = rels
        .iter()
        .zip(&paths)
        .filter(|(_, p)| !p.exists())
        .map(|(r, _)| r.to_string())
        .collect();
    if absent.is_empty() {
        Some(paths)
    } else {
        missing(&absent, &place)
    }
}

/// Returns the path of `rel` (a file or folder below a data root) when it exists.
pub fn require(rel: &str) -> Option<PathBuf> {
    require_all(&[rel]).map(|mut p| p.remove(0))
}

/// Returns every `.bvh` file in the folders `subs` (below a data root): each folder's sorted, in
/// the order of `subs`; `None` (reported) when a folder is absent or holds no `.bvh` file.
pub fn bvh_files(subs: &[&str]) -> Option<Vec<PathBuf>> {
    folders(subs).map(|folders| folders.concat())
}

/// Returns, per folder of `subs` (below a data root), its `.bvh` files sorted; `None` (reported)
/// when a folder is absent or holds no `.bvh` file.
pub fn bvh_folders<const N: usize>(subs: [&str; N]) -> Option<[Vec<PathBuf>; N]> {
    folders(&subs).map(|f| f.try_into().expect("one list per folder"))
}

fn folders(subs: &[&str]) -> Option<Vec<Vec<PathBuf>>> {
    let place = place();
    let mut out = Vec::new();
    let mut absent = Vec::new();
    for sub in subs {
        let dir = locate(&place, sub);
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .map(|entries| {
                entries
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("bvh")))
                    .collect()
            })
            .unwrap_or_default();
        if files.is_empty() {
            absent.push(if dir.is_dir() {
                format!("{sub} (it holds no .bvh file)")
            } else {
                sub.to_string()
            });
        }
        files.sort();
        out.push(files);
    }
    if absent.is_empty() {
        Some(out)
    } else {
        missing(&absent, &place)
    }
}

/// Reads a file of the data as text.
pub fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// Reads files of the data as `(file name, text)`, as `eval::load_clips` takes them.
pub fn named_texts(paths: &[PathBuf]) -> Vec<(String, String)> {
    paths
        .iter()
        .map(|p| {
            let name = p.file_name().map(|n| n.to_string_lossy().to_string());
            (name.unwrap_or_default(), read(p))
        })
        .collect()
}

/// The non-locomotion contents of dataset-1 (gestures, greetings, fights, a dance).
pub const GESTURES: [&str; 10] = [
    "bow",
    "bye",
    "byebye",
    "guide",
    "call",
    "dance-short",
    "punch",
    "kick",
    "respond",
    "slash",
];

/// Deterministic pseudo-random numbers in [-1, 1) (xorshift64*), for planted test data.
pub struct Rng(pub u64);

impl Rng {
    /// Returns the next number in [-1, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (v >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Loads and labels the six locomotion contents of the real dataset-1, as `mosig eval` does;
/// `None` (reported) when dataset-1 is not there.
pub fn locomotion() -> Option<(
    motion_signatures::eval::Loaded,
    motion_signatures::eval::EvalData,
)> {
    use motion_signatures::cycle::CycleOptions;
    use motion_signatures::eval::{load_clips, EvalData, LOCOMOTION};
    use motion_signatures::model::LabelPattern;
    use motion_signatures::motion::FeatureScales;
    let pattern = LabelPattern::default();
    let files: Vec<(String, String)> = bvh_files(&["bandai-namco/dataset-1"])?
        .into_iter()
        .filter_map(|p| {
            let name = p.file_name()?.to_string_lossy().to_string();
            let l = pattern.apply(&name).ok()?;
            LOCOMOTION
                .contains(&l["action"].as_str())
                .then(|| (name, read(&p)))
        })
        .collect();
    let loaded = load_clips(
        &files,
        &pattern,
        &LOCOMOTION,
        "001",
        &CycleOptions::default(),
        FeatureScales::default(),
    )
    .expect("dataset-1 loads");
    let data = EvalData::from_corpus(&loaded.corpus, &LOCOMOTION, "001").expect("a full grid");
    Some((loaded, data))
}
