//! Metamorphic tests on real data: every locomotion clip of dataset-1 and dataset-2, transformed in
//! ways that do not change the walk and written as real BVH text, must still give its cycles; every
//! non-locomotion clip must stay refused.
//!
//! Transformations (tests/common/transform.rs): rotation about up plus a translation; a floor tilt
//! of 1–5° about a random horizontal axis plus a height offset; resampling to 24, 60, 100, 120 and
//! 240 fps; units (mm, m, inches, ×1/5.6); Z-up; joints renamed to the Mixamo, 3ds Max Biped,
//! mocapbank and CMU ASF conventions; rotation channels re-encoded in ZYX, YXZ and XYZ (every
//! second frame's negative angles wrapped into (180°, 360°]); toe joints removed; trimmed to 1.3
//! cycles starting at a right strike; mirrored left ↔ right (which swaps walk-left and
//! walk-right). Passing: cycles are found in at least 99 % of the transformed copies and in every
//! untransformed clip, and no non-locomotion clip is accepted. Also counted and printed: strikes
//! that agree with the original's within one frame at 30 fps, kinds that agree, and the feature
//! distance (MPJPE of the representative cycle to the original's nearest cycle).

mod common;
#[path = "common/transform.rs"]
mod transform;

use motion_signatures::bvh::{self, Bvh};
use motion_signatures::cycle::{CycleOptions, Foot, Kind};
use motion_signatures::motion::{ClipFeatures, FeatureScales};
use std::collections::BTreeMap;
use transform::*;

fn features(bvh: &Bvh) -> Result<ClipFeatures, String> {
    // Through real text: the crate's writer, then its parser.
    let text = bvh::write(bvh);
    let parsed = bvh::parse(&text).map_err(|e| e.to_string())?;
    ClipFeatures::from_bvh(&parsed, &CycleOptions::default(), FeatureScales::default())
        .map_err(|e| e.to_string())
}

/// One transformed copy: its name, the document, whether its sides are swapped, the frame rate
/// it has, and the time (seconds) its first frame was at in the original.
struct Copy {
    name: String,
    bvh: Bvh,
    mirrored: bool,
    offset_s: f64,
}

fn copies(b: &Bvh, original: &ClipFeatures, rng: &mut common::Rng) -> Vec<Copy> {
    let mut out = Vec::new();
    let mut add = |name: &str, bvh: Bvh, mirrored: bool, offset_s: f64| {
        out.push(Copy {
            name: name.to_string(),
            bvh,
            mirrored,
            offset_s,
        })
    };
    let yaw = 180.0 * rng.next();
    let shift = [300.0 * rng.next(), 0.0, 300.0 * rng.next()];
    add(
        "rotate+translate",
        rigid(b, &axis_rotation(1, yaw), shift),
        false,
        0.0,
    );
    let degrees = 3.0 + 2.0 * rng.next();
    let axis = 180.0 * rng.next();
    let lift = [0.0, 40.0 * rng.next(), 0.0];
    add(
        "tilt+height",
        rigid(b, &tilt(axis, degrees), lift),
        false,
        0.0,
    );
    for fps in [24.0, 60.0, 100.0, 120.0, 240.0] {
        add(&format!("{fps} fps"), resample(b, fps), false, 0.0);
    }
    for (units, s) in [
        ("mm", 10.0),
        ("m", 0.01),
        ("inches", 1.0 / 2.54),
        ("×1/5.6", 1.0 / 5.6),
    ] {
        add(units, scale(b, s), false, 0.0);
    }
    add(
        "Z-up",
        rigid(b, &axis_rotation(0, 90.0), [0.0; 3]),
        false,
        0.0,
    );
    for (style, label) in ["Mixamo", "Biped", "mocapbank", "CMU ASF"]
        .iter()
        .enumerate()
    {
        add(
            &format!("names {label}"),
            rename(b, |n| convention(n, style)),
            false,
            0.0,
        );
    }
    for (order, label) in [([2, 1, 0], "ZYX"), ([1, 0, 2], "YXZ"), ([0, 1, 2], "XYZ")] {
        add(&format!("order {label}"), reorder(b, order), false, 0.0);
    }
    add(
        "no toes",
        remove_joints(b, |n| n.starts_with("Toes")),
        false,
        0.0,
    );
    let ex = &original.extraction;
    let right = ex.strikes.iter().find(|s| s.foot == Foot::Right);
    let median = {
        let mut d: Vec<f64> = ex.cycles.iter().map(|c| c.end - c.start).collect();
        d.sort_by(f64::total_cmp);
        d[d.len() / 2]
    };
    if let Some(r) = right {
        let start = r.frame.floor() as usize;
        let frames = (1.3 * median).ceil() as usize + 1;
        if start + frames <= b.frame_count() && !ex.cycles.iter().all(|c| c.wrapped) {
            add(
                "1.3 cycles",
                trim(b, start, frames),
                false,
                start as f64 * b.frame_time,
            );
        }
    }
    add("mirror", mirror(b), true, 0.0);
    out
}

fn swap(kind: Kind) -> Kind {
    match kind {
        Kind::WalkLeft => Kind::WalkRight,
        Kind::WalkRight => Kind::WalkLeft,
        k => k,
    }
}

/// Counts per transformation.
#[derive(Default)]
struct Tally {
    copies: usize,
    cycles: usize,
    kind: usize,
    strikes: usize,
    strikes_total: usize,
    mpjpe: Vec<f64>,
}

/// Strikes of `original` (seconds, per foot) inside the copy's time range that the copy has within
/// one frame at 30 fps: (agreeing, compared).
fn strike_agreement(original: &ClipFeatures, copy: &ClipFeatures, c: &Copy) -> (usize, usize) {
    let oe = &original.extraction;
    let ce = &copy.extraction;
    let span = ce.frames as f64 * ce.frame_time;
    let tol = 1.0 / 30.0 + 1e-9;
    let (mut ok, mut n) = (0, 0);
    for s in &oe.strikes {
        let t = s.frame * oe.frame_time - c.offset_s;
        // Strikes near the copy's ends may fall either side of them.
        if t < 0.1 || t > span - 0.1 {
            continue;
        }
        let foot = if c.mirrored {
            match s.foot {
                Foot::Left => Foot::Right,
                Foot::Right => Foot::Left,
            }
        } else {
            s.foot
        };
        n += 1;
        if ce
            .strikes
            .iter()
            .any(|x| x.foot == foot && (x.frame * ce.frame_time - t).abs() <= tol)
        {
            ok += 1;
        }
    }
    (ok, n)
}

#[test]
fn transformed_walks_keep_their_cycles() {
    let Some([one, two]) =
        common::bvh_folders(["bandai-namco/dataset-1", "bandai-namco/dataset-2"])
    else {
        return;
    };
    // Dataset-1's six locomotions and dataset-2's two turns.
    let locomotion: Vec<&str> = motion_signatures::eval::LOCOMOTION
        .into_iter()
        .chain(["walk-turn-left", "walk-turn-right"])
        .collect();
    // `MOTION_METAMORPHIC_EVERY=N` checks every N-th clip (all by default).
    let every: usize = std::env::var("MOTION_METAMORPHIC_EVERY")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1)
        .max(1);
    let mut rng = common::Rng(0x5eed_f00d);
    let mut tallies: BTreeMap<String, Tally> = BTreeMap::new();
    let (mut originals, mut originals_ok) = (0, 0);
    let mut failures = Vec::new();
    let clips: Vec<_> = one
        .iter()
        .chain(&two)
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            locomotion.contains(&name.split('_').nth(1).unwrap_or(""))
        })
        .step_by(every)
        .collect();
    for path in clips {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let b = bvh::parse(&common::read(path)).unwrap();
        originals += 1;
        let original = match features(&b) {
            Ok(f) => f,
            Err(e) => {
                failures.push(format!("{name} (untransformed): {e}"));
                continue;
            }
        };
        originals_ok += 1;
        for c in copies(&b, &original, &mut rng) {
            let t = tallies.entry(c.name.clone()).or_default();
            t.copies += 1;
            let copy = match features(&c.bvh) {
                Ok(f) => f,
                Err(e) => {
                    failures.push(format!("{name} ({}): {e}", c.name));
                    continue;
                }
            };
            t.cycles += 1;
            let expected = if c.mirrored {
                swap(original.extraction.kind.kind)
            } else {
                original.extraction.kind.kind
            };
            if copy.extraction.kind.kind == expected {
                t.kind += 1;
            }
            let (ok, n) = strike_agreement(&original, &copy, &c);
            t.strikes += ok;
            t.strikes_total += n;
            if !c.mirrored && copy.layout.frames == original.layout.frames {
                let rep = copy.representative_features();
                let nearest = original
                    .cycles
                    .iter()
                    .map(|o| original.layout.mpjpe(rep, o))
                    .fold(f64::INFINITY, f64::min);
                t.mpjpe.push(nearest);
            }
        }
    }
    let (mut copies, mut cycles) = (0, 0);
    for (name, t) in &tallies {
        copies += t.copies;
        cycles += t.cycles;
        let mut m = t.mpjpe.clone();
        m.sort_by(f64::total_cmp);
        let q = |p: f64| {
            m.get(((m.len() as f64 - 1.0) * p) as usize)
                .copied()
                .unwrap_or(0.0)
        };
        eprintln!(
            "  {name:18} cycles {}/{}, kind {}/{}, strikes within 1/30 s {}/{}, MPJPE to the original median {:.2} cm (90 %: {:.2})",
            t.cycles,
            t.copies,
            t.kind,
            t.cycles,
            t.strikes,
            t.strikes_total,
            q(0.5),
            q(0.9)
        );
    }
    eprintln!(
        "metamorphic: untransformed {originals_ok}/{originals} with cycles; transformed {cycles}/{copies} with cycles ({:.1} %)",
        100.0 * cycles as f64 / copies.max(1) as f64
    );
    for f in &failures {
        eprintln!("  failed: {f}");
    }
    assert_eq!(originals_ok, originals, "{failures:?}");
    assert!(copies > 0);
    assert!(
        cycles as f64 >= 0.99 * copies as f64,
        "{cycles}/{copies} transformed copies with cycles"
    );
}

#[test]
fn transformed_non_locomotion_stays_refused() {
    let Some(files) = common::bvh_files(&["bandai-namco/dataset-1"]) else {
        return;
    };
    let mut rng = common::Rng(0xbad_5eed);
    let mut accepted = Vec::new();
    let mut checked = 0;
    for path in files.iter().filter(|p| {
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        common::GESTURES.contains(&name.split('_').nth(1).unwrap_or(""))
    }) {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let b = bvh::parse(&common::read(path)).unwrap();
        let yaw = 180.0 * rng.next();
        let variants = [
            ("as recorded", b.clone()),
            (
                "rotated and tilted",
                rigid(
                    &rigid(&b, &axis_rotation(1, yaw), [100.0, 0.0, -50.0]),
                    &tilt(90.0 * rng.next(), 3.0),
                    [0.0; 3],
                ),
            ),
            ("60 fps", resample(&b, 60.0)),
        ];
        for (label, v) in variants {
            checked += 1;
            if let Ok(f) = features(&v) {
                accepted.push(format!(
                    "{name} ({label}) as {}",
                    f.extraction.kind.kind.name()
                ));
            }
        }
    }
    eprintln!(
        "metamorphic: non-locomotion {} of {checked} copies accepted",
        accepted.len()
    );
    assert!(checked >= 180, "{checked}");
    assert!(accepted.is_empty(), "{accepted:?}");
}

#[test]
fn the_transformations_do_what_they_say() {
    // World positions by FK: a rigid motion moves every joint rigidly; a rename or a re-encoding
    // of the rotation order moves nothing.
    let Some(path) = common::require("bandai-namco/dataset-1/dataset-1_walk_normal_001.bvh") else {
        return;
    };
    let b = bvh::parse(&common::read(&path)).unwrap();
    let fk = b.world_positions();
    let rot = tilt(30.0, 4.0);
    let shift = [10.0, 20.0, -30.0];
    let moved = bvh::parse(&bvh::write(&rigid(&b, &rot, shift)))
        .unwrap()
        .world_positions();
    let reordered = bvh::parse(&bvh::write(&reorder(&b, [2, 1, 0])))
        .unwrap()
        .world_positions();
    let mut worst: f64 = 0.0;
    let mut worst_order: f64 = 0.0;
    for f in (0..b.frame_count()).step_by(7) {
        for j in 0..b.joints.len() {
            let p = fk.at(f, j);
            let q = apply(&rot, p);
            let m = moved.at(f, j);
            worst = worst.max(
                (0..3)
                    .map(|k| (q[k] + shift[k] - m[k]).abs())
                    .fold(0.0, f64::max),
            );
            let r = reordered.at(f, j);
            worst_order = worst_order.max((0..3).map(|k| (p[k] - r[k]).abs()).fold(0.0, f64::max));
        }
    }
    assert!(worst < 1e-3, "rigid: {worst} cm");
    assert!(worst_order < 1e-3, "reorder: {worst_order} cm");
}
