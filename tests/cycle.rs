//! Gait-cycle extraction: a synthetic walker with known cycles, then every locomotion clip of the
//! shared data.

mod common;

use motion_signatures::bvh;
use motion_signatures::cycle::{
    CycleError, CycleOptions, Cycles, Foot, Kind, NotLocomotion, Walker,
};
use motion_signatures::motion::{ClipFeatures, FeatureScales};
use motion_signatures::skeleton::{Canonical, Motion};
use std::f64::consts::PI;

fn extract(m: &Motion) -> Cycles {
    Cycles::extract(m, &CycleOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn walker_cycles_have_the_known_period() {
    let w = Walker::default();
    // 5.2 cycles, starting mid-stride.
    let m = w.motion((5.2 * w.period * w.fps) as usize, 0.37);
    let c = extract(&m);
    assert!(
        (4..=5).contains(&c.cycles.len()),
        "{} cycles",
        c.cycles.len()
    );
    for cy in &c.cycles {
        assert!(
            (cy.duration - w.period).abs() < 0.01,
            "duration {}",
            cy.duration
        );
        assert!((cy.right_strike - 0.5).abs() < 0.02, "{}", cy.right_strike);
        assert!(!cy.wrapped);
        assert!((cy.travel - w.stride).abs() < 2.0, "travel {}", cy.travel);
    }
    // Strikes sit at one phase of the known cycle (left lands at t = k·period).
    let offsets: Vec<f64> = c
        .strikes
        .iter()
        .filter(|s| s.foot == Foot::Left)
        .map(|s| ((s.frame / w.fps + 0.37) / w.period).rem_euclid(1.0))
        .collect();
    for o in &offsets {
        assert!((o - offsets[0]).abs() < 0.005, "{offsets:?}");
    }
    // Exact repeats: every cycle resamples to the same poses.
    let rep = &c.cycles[c.representative].pose;
    for cy in &c.cycles {
        let e = cy.pose.mpjpe(rep).unwrap();
        assert!(e < 0.3, "repeat MPJPE {e}");
    }
}

#[test]
fn heading_frame_removes_facing_and_keeps_travel_direction() {
    let straight = Walker::default();
    let turned = Walker {
        facing: 2.0,
        ..Walker::default()
    };
    let frames = (3.5 * straight.period * straight.fps) as usize;
    let a = extract(&straight.motion(frames, 0.1));
    let b = extract(&turned.motion(frames, 0.1));
    let (pa, pb) = (&a.cycles[0].pose, &b.cycles[0].pose);
    assert!(pa.mpjpe(pb).unwrap() < 0.05, "{}", pa.mpjpe(pb).unwrap());
    // Heading frame: x left, z forward, pelvis horizontally at the origin.
    let k = 10;
    let left_hip = pa.at(k, Canonical::LeftHip);
    let head = pa.at(k, Canonical::Head);
    let pelvis = pa.at(k, Canonical::Pelvis);
    assert!(left_hip[0] > 5.0, "left is +x: {left_hip:?}");
    assert!(pelvis[0].abs() < 1e-9 && pelvis[2].abs() < 1e-9);
    assert!(head[1] > 120.0, "height above the ground kept: {head:?}");
    let speed = straight.stride / straight.period;
    let v = pa.root_velocity.iter().map(|v| v[0]).sum::<f64>() / pa.frames as f64;
    assert!((v - speed).abs() < 0.02 * speed, "forward {v} vs {speed}");

    // A diagonal walk to the body's left: facing and travel differ by 60°.
    let diagonal = Walker {
        travel: PI / 3.0,
        facing: -0.7,
        ..Walker::default()
    };
    let d = extract(&diagonal.motion(frames, 0.1));
    let pd = &d.cycles[0].pose;
    let mean = |c: usize| pd.root_velocity.iter().map(|v| v[c]).sum::<f64>() / pd.frames as f64;
    assert!(
        (mean(0) - speed * 0.5).abs() < 0.03 * speed,
        "forward {}",
        mean(0)
    );
    assert!(
        (mean(1) - speed * 0.866).abs() < 0.03 * speed,
        "left {}",
        mean(1)
    );
    assert!(mean(3).abs() < 0.01, "no turning: {}", mean(3));
}

#[test]
fn thresholds_follow_body_size() {
    let child = Walker {
        scale: 0.6,
        period: 0.8,
        ..Walker::default()
    };
    let c = extract(&child.motion((4.5 * child.period * child.fps) as usize, 0.2));
    assert!(c.cycles.len() >= 3, "{}", c.cycles.len());
    assert!((c.leg_length - 48.0).abs() < 1.0, "{}", c.leg_length);
    for cy in &c.cycles {
        assert!((cy.duration - child.period).abs() < 0.01);
    }
    // 120 fps, as CMU files.
    let fast = Walker {
        fps: 120.0,
        ..Walker::default()
    };
    let c = extract(&fast.motion((3.3 * fast.period * fast.fps) as usize, 0.5));
    assert!(c.cycles.len() >= 2);
    for cy in &c.cycles {
        assert!((cy.duration - fast.period).abs() < 0.005, "{}", cy.duration);
    }
}

#[test]
fn a_looping_clip_shorter_than_a_cycle_is_read_circularly() {
    let w = Walker::default();
    let frames = (w.period * w.fps).round() as usize; // exactly one loop: 33 frames
    let m = w.motion(frames, 0.6);
    let c = extract(&m);
    assert_eq!(c.cycles.len(), 1);
    let cy = &c.cycles[0];
    assert!(cy.wrapped);
    assert!((cy.duration - w.period).abs() < 1e-9);
    // It matches a cycle cut from a long take of the same walk.
    let long = extract(&w.motion(4 * frames, 0.6));
    let e = cy.pose.mpjpe(&long.cycles[1].pose).unwrap();
    assert!(e < 0.5, "circular vs real cycle: {e}");
}

#[test]
fn clips_without_a_cycle_say_why() {
    let w = Walker::default();
    // Half a cycle that does not loop.
    let short = w.motion(17, 0.0);
    let e = Cycles::extract(&short, &CycleOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            CycleError::NoStrikes { .. } | CycleError::NoCompleteCycle { .. }
        ),
        "{e}"
    );
    // Standing still: feet never leave the ground.
    let mut still = w.motion(60, 0.0);
    let first: Vec<[f64; 3]> = still.frame(0).to_vec();
    for f in 0..still.frames {
        still.positions[f * 21..(f + 1) * 21].copy_from_slice(&first);
    }
    let e = Cycles::extract(&still, &CycleOptions::default()).unwrap_err();
    assert!(matches!(e, CycleError::NoStrikes { .. }), "{e}");
    assert!(e.to_string().contains("not locomotion"), "{e}");
    // Broken input.
    let mut bad = w.motion(60, 0.0);
    bad.positions[30 * 21 + 3][1] = f64::NAN;
    let e = Cycles::extract(&bad, &CycleOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "position of neck in frame 30 is not a finite number"
    );
    bad.positions.pop();
    assert!(Cycles::extract(&bad, &CycleOptions::default()).is_err());
    let opts = CycleOptions {
        frames: 2,
        ..CycleOptions::default()
    };
    let e = Cycles::extract(&w.motion(60, 0.0), &opts).unwrap_err();
    assert!(e.to_string().contains("`frames`"), "{e}");
}

// ---- real data ----

use motion_signatures::eval::{BANDAI_STYLES as STYLES, LOCOMOTION as CONTENTS};

fn clip(path: &std::path::Path) -> ClipFeatures {
    let b = bvh::parse(&common::read(path)).unwrap();
    ClipFeatures::from_bvh(&b, &CycleOptions::default(), FeatureScales::default())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn dataset1_path(content: &str, style: &str, take: u32) -> String {
    format!("bandai-namco/dataset-1/dataset-1_{content}_{style}_{take:03}.bvh")
}

/// Tells whether every dataset-1 clip of `clips` (content, style, take) is there; reports the
/// missing ones when not (see tests/common/mod.rs).
fn have(clips: &[(&str, &str, u32)]) -> bool {
    let rels: Vec<String> = clips
        .iter()
        .map(|&(c, s, t)| dataset1_path(c, s, t))
        .collect();
    common::require_all(&rels.iter().map(String::as_str).collect::<Vec<_>>()).is_some()
}

/// Every locomotion content of every style, take 1.
fn grid() -> Vec<(&'static str, &'static str, u32)> {
    CONTENTS
        .iter()
        .flat_map(|&c| STYLES.iter().map(move |&s| (c, s, 1)))
        .collect()
}

/// Reads a dataset-1 clip the test checked with [`have`].
fn dataset1(content: &str, style: &str, take: u32) -> ClipFeatures {
    let path = common::require(&dataset1_path(content, style, take)).expect("checked by `have`");
    clip(&path)
}

fn median_duration(f: &ClipFeatures) -> f64 {
    let mut d: Vec<f64> = f.extraction.cycles.iter().map(|c| c.duration).collect();
    d.sort_by(f64::total_cmp);
    d[d.len() / 2]
}

#[test]
fn every_dataset1_locomotion_clip_has_plausible_cycles() {
    if !have(&grid()) {
        return;
    }
    let mut total = 0;
    let mut wrapped = Vec::new();
    for style in STYLES {
        let walk = dataset1("walk", style, 1);
        let walk_duration = median_duration(&walk);
        for content in CONTENTS {
            let f = if content == "walk" {
                walk.clone()
            } else {
                dataset1(content, style, 1)
            };
            let ex = &f.extraction;
            total += f.cycles.len();
            for c in &ex.cycles {
                assert!(c.end > c.start);
                let ok = if content.starts_with("walk") {
                    (0.6..=2.5).contains(&c.duration)
                } else {
                    (0.3..walk_duration).contains(&c.duration)
                };
                assert!(
                    ok,
                    "{content} {style}: cycle of {:.2} s (walk {walk_duration:.2} s)",
                    c.duration
                );
                if c.wrapped {
                    wrapped.push(format!("{content}_{style}"));
                }
            }
            // Clips holding several cycles yield several.
            let seconds = ex.frames as f64 * ex.frame_time;
            if seconds > 3.0 * walk_duration + 0.5 {
                assert!(
                    f.cycles.len() >= 2,
                    "{content} {style}: {} cycles in {seconds:.1} s",
                    f.cycles.len()
                );
            }
        }
    }
    // The three short `normal` clips are read circularly; nothing else is.
    wrapped.sort();
    assert_eq!(wrapped, ["dash_normal", "run_normal", "walk-back_normal"]);
    assert!(total >= 300, "{total} cycles in 90 clips");
}

#[test]
fn takes_keep_their_own_tempo() {
    let clips = [
        ("walk", "not-confident", 1),
        ("walk", "not-confident", 2),
        ("walk", "normal", 2),
    ];
    if !have(&clips) {
        return;
    }
    // README: not-confident walks at 1.43 s per cycle in take 1 and 0.80 s in take 2.
    let one = median_duration(&dataset1("walk", "not-confident", 1));
    let two = median_duration(&dataset1("walk", "not-confident", 2));
    assert!((one - 1.43).abs() < 0.1, "{one}");
    assert!((two - 0.80).abs() < 0.08, "{two}");
    // The 31-frame walk_normal_002 is one circular cycle.
    let short = dataset1("walk", "normal", 2);
    assert_eq!(short.cycles.len(), 1);
    assert!(short.extraction.cycles[0].wrapped);
}

#[test]
fn hop_and_irregular_walks_still_give_steady_cycles() {
    let clips = [
        ("walk-back", "happy", 1),
        ("walk", "musical", 1),
        ("walk-back", "sad", 1),
    ];
    if !have(&clips) {
        return;
    }
    for (content, style, take) in clips {
        let f = dataset1(content, style, take);
        assert!(f.cycles.len() >= 3, "{content} {style}: {}", f.cycles.len());
        let d: Vec<f64> = f.extraction.cycles.iter().map(|c| c.duration).collect();
        let med = median_duration(&f);
        for x in &d {
            assert!((x / med - 1.0).abs() <= 0.35, "{content} {style}: {d:?}");
        }
    }
}

#[test]
fn repeats_of_a_clip_agree_far_better_than_different_styles() {
    if !have(&grid()) {
        return;
    }
    let clips: Vec<(usize, ClipFeatures)> = CONTENTS
        .iter()
        .enumerate()
        .flat_map(|(ci, c)| STYLES.iter().map(move |s| (ci, dataset1(c, s, 1))))
        .collect();
    let layout = &clips[0].1.layout;
    let (mut repeat, mut nr) = (0.0, 0);
    let (mut other, mut no) = (0.0, 0);
    for (ci, f) in &clips {
        let rep = f.representative_features();
        for (i, c) in f.cycles.iter().enumerate() {
            if i != f.representative {
                repeat += layout.mpjpe(rep, c);
                nr += 1;
            }
        }
        for (cj, g) in &clips {
            if cj == ci && !std::ptr::eq(f, g) {
                other += layout.mpjpe(rep, g.representative_features());
                no += 1;
            }
        }
    }
    let (repeat, other) = (repeat / nr as f64, other / no as f64);
    assert!(nr > 200);
    assert!(repeat < 5.0, "repeat MPJPE {repeat:.2} cm");
    assert!(
        repeat < 0.4 * other,
        "repeat {repeat:.2} cm vs styles {other:.2} cm"
    );
}

#[test]
fn dataset2_walks_and_runs() {
    let Some(files) = common::bvh_files(&["bandai-namco/dataset-2"]) else {
        return;
    };
    let (mut walks, mut runs) = (0, 0);
    for path in files {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let (is_walk, is_run) = (name.contains("_walk_"), name.contains("_run_"));
        if !(is_walk || is_run) {
            continue;
        }
        walks += usize::from(is_walk);
        runs += usize::from(is_run);
        let f = clip(&path);
        for c in &f.extraction.cycles {
            let range = if is_walk { 0.6..2.5 } else { 0.3..1.2 };
            assert!(range.contains(&c.duration), "{name}: {:.2} s", c.duration);
        }
    }
    // File names are matched by content: a renamed data set must not pass by checking nothing.
    assert!(walks > 0 && runs > 0, "{walks} walks and {runs} runs");
}

#[test]
fn walking_files_of_other_rigs() {
    let Some(files) = common::require_all(&[
        "skeletons/cmu3dsmax_131_01_mj_start_walk_stop.bvh",
        "skeletons/m21_walk.bvh",
    ]) else {
        return;
    };
    // CMU, 120 fps, inches: starts standing, walks about two cycles, stops. Each cycle carries
    // the body forward by two steps of an adult walk.
    let cmu = clip(&files[0]);
    for c in &cmu.extraction.cycles {
        assert!((0.8..1.5).contains(&c.duration), "{}", c.duration);
        assert!((100.0..200.0).contains(&c.travel), "travel {} cm", c.travel);
        // The walk happens between frames ~500 and ~800 of 994.
        assert!(c.start > 450.0 && c.end < 850.0, "{} – {}", c.start, c.end);
    }
    assert!(
        !cmu.extraction.skipped.is_empty(),
        "start/stop spans are skipped"
    );
    let m21 = clip(&files[1]);
    for c in &m21.extraction.cycles {
        assert!((0.8..1.8).contains(&c.duration), "{}", c.duration);
        assert!((100.0..200.0).contains(&c.travel), "travel {} cm", c.travel);
    }
}

#[test]
fn non_locomotion_clips_are_clear_errors() {
    let contents = ["bow", "bye", "guide"];
    let mut rels = vec!["skeletons/mocapbank_test.bvh".to_owned()];
    rels.extend(contents.map(|c| dataset1_path(c, "normal", 1)));
    let Some(files) = common::require_all(&rels.iter().map(String::as_str).collect::<Vec<_>>())
    else {
        return;
    };
    let bow = bvh::parse(&common::read(&files[0])).unwrap();
    let e = ClipFeatures::from_bvh(&bow, &CycleOptions::default(), FeatureScales::default())
        .unwrap_err();
    assert!(e.to_string().contains("not locomotion"), "{e}");
    for (content, path) in contents.iter().zip(&files[1..]) {
        let b = bvh::parse(&common::read(path)).unwrap();
        let e = ClipFeatures::from_bvh(&b, &CycleOptions::default(), FeatureScales::default())
            .unwrap_err();
        assert!(e.to_string().contains("foot"), "{content}: {e}");
    }
}

#[test]
fn travel_direction_in_the_heading_frame() {
    if !have(&grid()) {
        return;
    }
    // Mean root velocity of the representative cycle: forward, left (cm/s).
    let travel = |content: &str, style: &str| {
        let f = dataset1(content, style, 1);
        let p = f.layout.decode(f.representative_features()).unwrap();
        let mean = |c: usize| p.root_velocity.iter().map(|v| v[c]).sum::<f64>() / p.frames as f64;
        (mean(0), mean(1))
    };
    let mut diagonal = Vec::new();
    for style in STYLES {
        let (fwd, left) = travel("walk", style);
        assert!(
            fwd > 30.0 && left.atan2(fwd).abs() < 15f64.to_radians(),
            "walk {style}: {fwd:.0} {left:.0}"
        );
        let (fwd, left) = travel("walk-back", style);
        assert!(
            fwd < -30.0 && left.atan2(-fwd).abs() < 20f64.to_radians(),
            "walk-back {style}: {fwd:.0} {left:.0}"
        );
        // Diagonal walks: the body faces away from where it goes, towards the other side.
        for (content, side) in [("walk-left", 1.0), ("walk-right", -1.0)] {
            let (fwd, left) = travel(content, style);
            let angle = (side * left).atan2(fwd).to_degrees();
            assert!(
                (5.0..65.0).contains(&angle),
                "{content} {style}: {angle:.0}° ({fwd:.0}, {left:.0})"
            );
            diagonal.push(angle);
        }
    }
    diagonal.sort_by(f64::total_cmp);
    let median = diagonal[diagonal.len() / 2];
    assert!(
        (20.0..45.0).contains(&median),
        "median facing-to-travel angle {median:.0}°"
    );
}

#[test]
fn extreme_frame_times_are_clear_errors() {
    let w = Walker::default();
    // 40 frames in 40 ns: every foot moves far faster than a resting one.
    let mut m = w.motion(40, 0.0);
    m.frame_time = 1e-9;
    let e = Cycles::extract(&m, &CycleOptions::default()).unwrap_err();
    assert!(matches!(e, CycleError::NoStrikes { .. }), "{e}");
    // 40 frames over 463 days: no span between strikes is a plausible cycle.
    m.frame_time = 1e6;
    let e = Cycles::extract(&m, &CycleOptions::default()).unwrap_err();
    assert!(matches!(e, CycleError::NoCompleteCycle { .. }), "{e}");
    m.frame_time = 0.0;
    assert!(matches!(
        Cycles::extract(&m, &CycleOptions::default()),
        Err(CycleError::Malformed { .. })
    ));
}

/// Every non-locomotion clip of dataset-1 and the shared Mixamo and mocapbank files.
fn non_locomotion_files() -> Option<Vec<std::path::PathBuf>> {
    let mut files: Vec<std::path::PathBuf> = common::bvh_files(&["bandai-namco/dataset-1"])?
        .into_iter()
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            let content = name.split('_').nth(1).unwrap_or("");
            common::GESTURES.contains(&content)
        })
        .collect();
    files.extend(common::require_all(&[
        "skeletons/mixamo_freebvh_test.bvh",
        "skeletons/mocapbank_test.bvh",
    ])?);
    Some(files)
}

#[test]
fn every_non_locomotion_clip_is_refused_with_a_reason() {
    let Some(files) = non_locomotion_files() else {
        return;
    };
    let mut accepted = Vec::new();
    for path in &files {
        let b = bvh::parse(&common::read(path)).unwrap();
        match ClipFeatures::from_bvh(&b, &CycleOptions::default(), FeatureScales::default()) {
            Ok(f) => accepted.push(format!(
                "{} as {}",
                path.display(),
                f.extraction.kind.kind.name()
            )),
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
    assert!(files.len() >= 60, "{} files", files.len());
    assert!(accepted.is_empty(), "accepted: {accepted:?}");
    // The in-place Mixamo loop and the dance turn on the spot.
    let mixamo = files
        .iter()
        .find(|p| p.ends_with("mixamo_freebvh_test.bvh"))
        .unwrap();
    let b = bvh::parse(&common::read(mixamo)).unwrap();
    let (m, _) = Motion::from_bvh(&b).unwrap();
    let e = Cycles::extract(&m, &CycleOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            CycleError::NotLocomotion {
                reason: NotLocomotion::Spins { .. },
                ..
            }
        ),
        "{e}"
    );
    assert!(e.is_not_locomotion());
}

#[test]
fn clip_kinds_of_both_data_sets() {
    let Some([one, two]) =
        common::bvh_folders(["bandai-namco/dataset-1", "bandai-namco/dataset-2"])
    else {
        return;
    };
    let (mut right, mut total, mut wrong) = (0, 0, Vec::new());
    for path in one.iter().chain(&two) {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let content = name.split('_').nth(1).unwrap_or("");
        let expected = match content {
            "walk-turn-left" | "walk-turn-right" => Kind::Turn,
            "walk" => Kind::Walk,
            "walk-back" => Kind::WalkBack,
            "walk-left" => Kind::WalkLeft,
            "walk-right" => Kind::WalkRight,
            "run" => Kind::Run,
            "dash" => Kind::Dash,
            _ => continue,
        };
        let f = clip(path);
        let k = f.extraction.kind;
        assert!((0.5..=1.0).contains(&k.confidence), "{name}: {k:?}");
        total += 1;
        if k.kind == expected {
            right += 1;
        } else {
            wrong.push(format!("{name}: {}", k.kind.name()));
        }
        // Walks in every direction and turns are told apart without error; run and dash differ
        // by degree only (and the elderly "run" of dataset-2 has no flight phase).
        let walking = matches!(
            expected,
            Kind::Walk | Kind::WalkBack | Kind::WalkLeft | Kind::WalkRight | Kind::Turn
        );
        if walking {
            assert_eq!(k.kind, expected, "{name}: {k:?}");
        } else {
            assert!(
                matches!(k.kind, Kind::Run | Kind::Dash | Kind::Walk),
                "{name}: {k:?}"
            );
        }
    }
    eprintln!("clip kinds: {right} of {total} as named; others: {wrong:?}");
    assert!(
        total >= 180 && right as f64 >= 0.9 * total as f64,
        "{right}/{total}: {wrong:?}"
    );
}

#[test]
fn a_cycle_from_the_right_foot_when_no_left_span_exists() {
    // 1.3 cycles starting just before a right strike: right, left, right strikes only.
    let w = Walker::default();
    let m = w.motion((1.3 * w.period * w.fps) as usize, 0.45 * w.period);
    let c = Cycles::extract(&m, &CycleOptions::default()).unwrap();
    assert_eq!(c.cycles.len(), 1);
    let cycle = &c.cycles[0];
    assert_eq!(cycle.read_from, Foot::Right);
    assert!(
        (cycle.duration - w.period).abs() < 0.05,
        "{}",
        cycle.duration
    );
    // Phase 0 is the left strike, the right strike half a cycle on.
    assert!(
        (cycle.right_strike - 0.5).abs() < 0.05,
        "{}",
        cycle.right_strike
    );
    // The same cycle as a full clip gives, sample by sample.
    let full = Cycles::extract(&w.motion(120, 0.0), &CycleOptions::default()).unwrap();
    let d = cycle.pose.mpjpe(&full.cycles[0].pose).unwrap();
    assert!(d < 1.0, "{d} cm");
}

#[test]
fn a_long_capture_keeps_an_evenly_spread_sample_of_its_cycles() {
    use motion_signatures::cycle::MAX_CYCLES;
    let w = Walker::default();
    let short = extract(&w.motion((20.2 * w.period * w.fps) as usize, 0.37));
    let long = extract(&w.motion((150.2 * w.period * w.fps) as usize, 0.37));
    assert_eq!(
        short.found,
        short.cycles.len(),
        "a short clip keeps every cycle"
    );
    assert!(long.found >= 148, "{} cycles found", long.found);
    assert_eq!(long.cycles.len(), MAX_CYCLES);
    // The sample spans the clip: its first and last cycles are the clip's first and last.
    let period = w.period * w.fps;
    assert!(
        long.cycles[0].start < 1.5 * period,
        "{}",
        long.cycles[0].start
    );
    let last = long.cycles[MAX_CYCLES - 1].end;
    assert!(last > long.frames as f64 - 1.5 * period, "{last}");
    // Evenly spread: no gap between kept cycles is more than twice the mean gap.
    let gaps: Vec<f64> = long
        .cycles
        .windows(2)
        .map(|p| p[1].start - p[0].start)
        .collect();
    let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
    assert!(gaps.iter().all(|&g| g > 0.0 && g < 2.0 * mean), "{gaps:?}");
    // The same motion: the representative is the short clip's, and the kind the same.
    let e = long
        .representative_cycle()
        .pose
        .mpjpe(&short.representative_cycle().pose)
        .unwrap();
    assert!(e < 0.3, "representative MPJPE {e}");
    assert_eq!(long.kind.kind, short.kind.kind);
}
