//! Writes the seed corpora of both fuzz targets: the hand-written fixtures (`tests/fixtures/`),
//! the generated corpus walks and a few variants of them (metres, Z up, one frame, renamed).
//! The pipeline target's seeds carry its mode byte (even: raw bytes).
//!
//! Run from the crate root: `cargo run --manifest-path fuzz/Cargo.toml --bin seeds`.

use std::path::Path;

use motion_signatures_fuzz::walk::{self, Gait, Names};

fn main() -> std::io::Result<()> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    let mut fixtures: Vec<_> = std::fs::read_dir(root.join("tests/fixtures"))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "bvh"))
        .collect();
    fixtures.sort();
    for p in fixtures {
        let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
        files.push((name.unwrap_or_default(), std::fs::read(&p)?));
    }
    for f in walk::corpus() {
        files.push((format!("gen_{}", f.name), f.bvh.into_bytes()));
    }
    let style = Names {
        prefix: "Bip01 ",
        side_suffix: false,
    };
    let variants = [
        (
            "gen_short.bvh",
            Gait {
                frames: 20,
                ..Gait::default()
            },
        ),
        (
            "gen_one_frame.bvh",
            Gait {
                frames: 1,
                ..Gait::default()
            },
        ),
        (
            "gen_metre.bvh",
            Gait {
                scale: 0.01,
                ..Gait::default()
            },
        ),
        (
            "gen_fast.bvh",
            Gait {
                fps: 100.0,
                frames: 240,
                ..Gait::default()
            },
        ),
        (
            "gen_run.bvh",
            Gait {
                stance: 0.35,
                period: 0.7,
                stride: 140.0,
                ..Gait::default()
            },
        ),
    ];
    for (name, g) in variants {
        files.push((name.to_owned(), g.bvh(&style).into_bytes()));
    }
    for (target, mode) in [("parse", None), ("pipeline", Some(0u8))] {
        let dir = root.join("fuzz/corpus").join(target);
        std::fs::create_dir_all(&dir)?;
        for (name, bytes) in &files {
            let mut out = Vec::with_capacity(bytes.len() + 1);
            out.extend(mode);
            out.extend_from_slice(bytes);
            std::fs::write(dir.join(format!("seed_{name}")), out)?;
        }
        if mode.is_some() {
            // Structured mode (odd first byte): fixed pseudo-random bytes for the generator.
            for k in 0..8u64 {
                let mut x = k.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
                let bytes: Vec<u8> = std::iter::once(1)
                    .chain((0..512).map(|_| {
                        x ^= x << 13;
                        x ^= x >> 7;
                        x ^= x << 17;
                        (x >> 24) as u8
                    }))
                    .collect();
                std::fs::write(dir.join(format!("seed_structured_{k}")), bytes)?;
            }
        }
        println!("seeds written to {}", dir.display());
    }
    Ok(())
}
