//! Seeded mutation tests: the fixtures, and real files cut to a few frames, mutated thousands of
//! times by truncating, flipping bits, duplicating, deleting and inserting bytes, lines and
//! tokens. Parsing must return Ok or Err, never panic; whatever parses must survive FK and a
//! write → parse round trip unchanged.

mod common;

use motion_signatures::bvh::{self, Bvh};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// SplitMix64: a small, seedable, good-enough generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Returns a number in `0..n` (`n` > 0).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Keeps the first `frames` frame rows of a file and says so in its `Frames:` line.
fn first_frames(text: &str, frames: usize) -> String {
    let mut out = String::new();
    let mut rows = None;
    for line in text.lines() {
        match rows {
            Some(n) if n >= frames => break,
            Some(n) => rows = Some(n + 1),
            None if line.trim_start().starts_with("Frames") => {
                out += &format!("Frames: {frames}\n");
                continue;
            }
            None if line.trim_start().starts_with("Frame Time") => rows = Some(0),
            None => {}
        }
        out += line;
        out.push('\n');
    }
    out
}

fn fixtures() -> Vec<(String, String)> {
    vec![
        (
            "bvh_rig".to_owned(),
            include_str!("fixtures/bvh_rig.bvh").to_owned(),
        ),
        (
            "bvh_rig_quirks".to_owned(),
            include_str!("fixtures/bvh_rig_quirks.bvh").to_owned(),
        ),
    ]
}

/// One file of each real rig, cut to 4 frames; `None` (reported, see tests/common/mod.rs) when
/// one is not there.
fn real_files() -> Option<Vec<(String, String)>> {
    let rels = [
        "bandai-namco/dataset-1/dataset-1_dash_normal_001.bvh",
        "bandai-namco/dataset-2/dataset-2_walk_normal_001.bvh",
        "skeletons/cmu3dsmax_131_01_mj_start_walk_stop.bvh",
        "skeletons/m21_walk.bvh",
        "skeletons/mixamo_freebvh_test.bvh",
        "skeletons/mocapbank_test.bvh",
    ];
    let paths = common::require_all(&rels)?;
    let mut out = Vec::new();
    for (rel, path) in rels.iter().zip(paths) {
        let cut = first_frames(&common::read(&path), 4);
        assert!(bvh::parse(&cut).is_ok(), "{rel} cut to 4 frames must parse");
        out.push((rel.to_string(), cut));
    }
    Some(out)
}

const TOKENS: &[&str] = &[
    "{",
    "}",
    "JOINT x",
    "ROOT r",
    "End Site",
    "OFFSET",
    "OFFSET 1 2",
    "CHANNELS 3",
    "CHANNELS 0",
    "Xrotation",
    "Zposition",
    "nan",
    "inf",
    "-inf",
    "1e999",
    "1e-400",
    "-",
    ".",
    "+",
    "e5",
    "\r",
    "\n",
    "\r\n",
    "\t",
    " ",
    "\u{feff}",
    "é",
    "\u{3000}",
    "\u{2028}",
    "😀",
    "9999999999999999999999",
    "18446744073709551616",
    "Frames: 5",
    "Frames: 99999999999",
    "Frame Time: 0",
    "MOTION",
    "HIERARCHY",
    ":",
    "0",
    "-0",
    ".5",
    "5.",
    "1e5",
];

/// Applies one random mutation to `bytes`.
fn mutate(rng: &mut Rng, bytes: &mut Vec<u8>) {
    let len = bytes.len();
    let at = rng.below(len + 1);
    match rng.below(9) {
        0 => bytes.truncate(at),
        1 if len > 0 => bytes[at.min(len - 1)] ^= 1 << rng.below(8),
        2 => {
            let end = (at + 1 + rng.below(64)).min(len);
            let piece = bytes[at.min(end)..end].to_vec();
            let to = rng.below(len + 1);
            bytes.splice(to..to, piece);
        }
        3 => {
            let end = (at + 1 + rng.below(64)).min(len);
            bytes.drain(at.min(end)..end);
        }
        4..=5 => {
            let token = TOKENS[rng.below(TOKENS.len())].as_bytes();
            bytes.splice(at..at, token.iter().copied());
        }
        6 => {
            // A digit becomes another digit: often still a valid file, so FK and write run.
            let digits: Vec<usize> = (0..len).filter(|&i| bytes[i].is_ascii_digit()).collect();
            if !digits.is_empty() {
                let i = digits[rng.below(digits.len())];
                bytes[i] = b'0' + rng.below(10) as u8;
            }
        }
        _ => line_mutation(rng, bytes),
    }
}

/// Duplicates, deletes or swaps whole lines.
fn line_mutation(rng: &mut Rng, bytes: &mut Vec<u8>) {
    let mut lines: Vec<Vec<u8>> = bytes
        .split_inclusive(|&b| b == b'\n')
        .map(<[u8]>::to_vec)
        .collect();
    if lines.is_empty() {
        return;
    }
    let a = rng.below(lines.len());
    let b = rng.below(lines.len());
    match rng.below(3) {
        0 => {
            let l = lines[a].clone();
            lines.insert(b, l);
        }
        1 => {
            lines.remove(a);
        }
        _ => lines.swap(a, b),
    }
    *bytes = lines.concat();
}

fn without_lines(mut b: Bvh) -> Bvh {
    b.joints.iter_mut().for_each(|j| j.line = 0);
    b
}

/// Parses `text`; when it parses, checks the invariants, FK and the round trip.
/// Returns whether it parsed.
fn check(text: &str) -> Result<bool, String> {
    let Ok(b) = bvh::parse(text) else {
        return Ok(false);
    };
    if b.motion.len() != b.frame_count() * b.channel_count {
        return Err("motion length is not frames × channels".into());
    }
    let mut next = 0;
    for (j, joint) in b.joints.iter().enumerate() {
        if joint.parent.is_some_and(|p| p >= j) || joint.first_channel != next {
            return Err(format!("joint {j} breaks the layout"));
        }
        next += joint.channels.len();
    }
    let p = b.world_positions();
    if p.data.len() != b.frame_count() * b.joints.len() {
        return Err("FK output size".into());
    }
    let again = bvh::parse(&bvh::write(&b)).map_err(|e| format!("written file fails: {e}"))?;
    if without_lines(again.clone()) != without_lines(b.clone()) {
        return Err("round trip changed the file".into());
    }
    if again.world_positions() != p {
        return Err("round trip changed FK".into());
    }
    Ok(true)
}

/// Mutates `sources` in turn for `rounds` rounds; returns how many mutants parsed and how many
/// were rejected, and panics on a broken invariant or a panic.
fn mutate_rounds(sources: &[(String, String)], seed: u64, rounds: usize) -> (usize, usize) {
    let mut rng = Rng(seed);
    let (mut parsed, mut rejected) = (0usize, 0usize);
    for round in 0..rounds {
        let (name, base) = &sources[round % sources.len()];
        let mut bytes = base.as_bytes().to_vec();
        for _ in 0..1 + rng.below(3) {
            mutate(&mut rng, &mut bytes);
        }
        let text = String::from_utf8_lossy(&bytes).into_owned();
        match catch_unwind(AssertUnwindSafe(|| check(&text))) {
            Ok(Ok(true)) => parsed += 1,
            Ok(Ok(false)) => rejected += 1,
            Ok(Err(problem)) => {
                panic!("round {round} ({name}): {problem}\n--- input ---\n{text}")
            }
            Err(_) => panic!("round {round} ({name}) panicked\n--- input ---\n{text}"),
        }
    }
    (parsed, rejected)
}

#[test]
fn mutated_fixtures_never_panic() {
    let (parsed, rejected) = mutate_rounds(&fixtures(), 0x5EED_B0B5, 5_000);
    // Both outcomes must be well exercised, or the mutations are too weak or too strong.
    assert!(
        parsed > 250 && rejected > 3000,
        "parsed {parsed}, rejected {rejected}"
    );
}

#[test]
fn mutated_real_files_never_panic() {
    let Some(sources) = real_files() else {
        return;
    };
    let (parsed, rejected) = mutate_rounds(&sources, 0xB0B5_5EED, 10_000);
    assert!(
        parsed > 600 && rejected > 6000,
        "parsed {parsed}, rejected {rejected}"
    );
}
