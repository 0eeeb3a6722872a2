//! Shared helpers for integration tests: where the real motion data lives.
#![allow(dead_code)]

use std::path::PathBuf;

/// Returns the shared data root (`MOTION_DATA_ROOT`, else `../shared/data` beside the crate).
///
/// Panics with a clear message when it is missing: these tests are about real data.
pub fn data_root() -> PathBuf {
    let root = std::env::var_os("MOTION_DATA_ROOT")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data")));
    assert!(
        root.join("bandai-namco/dataset-1").is_dir(),
        "real motion data not found at {} (set MOTION_DATA_ROOT to the folder holding bandai-namco/ and skeletons/)",
        root.display()
    );
    root
}

/// Returns every `.bvh` file below `data_root()/sub`, sorted.
pub fn bvh_files(sub: &str) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(data_root().join(sub))
        .unwrap_or_else(|e| panic!("cannot list {sub}: {e}"))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("bvh")))
        .collect();
    out.sort();
    out
}

/// Reads a file of the shared data as text.
pub fn read(path: &std::path::Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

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

/// Loads and labels the six locomotion contents of the real dataset-1, as `mosig eval` does.
pub fn locomotion() -> (
    motion_signatures::eval::Loaded,
    motion_signatures::eval::EvalData,
) {
    use motion_signatures::cycle::CycleOptions;
    use motion_signatures::eval::{load_clips, EvalData, LOCOMOTION};
    use motion_signatures::model::LabelPattern;
    let pattern = LabelPattern::default();
    let files: Vec<(String, String)> = bvh_files("bandai-namco/dataset-1")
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
    )
    .expect("dataset-1 loads");
    let data = EvalData::from_corpus(&loaded.corpus, &LOCOMOTION, "001").expect("a full grid");
    (loaded, data)
}
