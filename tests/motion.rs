//! Cycle features, their inverse, bone-length restoration and BVH export, on the real data and on
//! a synthetic walker.

mod common;

use motion_signatures::bvh;
use motion_signatures::cycle::{CycleOptions, Walker};
use motion_signatures::motion::{
    bones, mean_bone_lengths, BvhExport, ClipFeatures, FeatureScales, Layout, MotionError, Playback,
};
use motion_signatures::skeleton::{Canonical, JOINT_COUNT};

fn features(path: &std::path::Path) -> ClipFeatures {
    let b = bvh::parse(&common::read(path)).unwrap();
    ClipFeatures::from_bvh(&b, &CycleOptions::default(), FeatureScales::default())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Plays a clip's representative cycle on the clip's own bone lengths.
fn restored(f: &ClipFeatures) -> Playback {
    Playback::from_features(
        &f.layout,
        f.representative_features(),
        Some(&f.bone_lengths),
    )
    .unwrap()
}

/// The features of dataset-1 clips `(content, style)`, take 1, in order; `None` (reported, see
/// tests/common/mod.rs) when one of the files is not there.
fn dataset1<const N: usize>(clips: [(&str, &str); N]) -> Option<[ClipFeatures; N]> {
    let rels = clips.map(|(c, s)| format!("bandai-namco/dataset-1/dataset-1_{c}_{s}_001.bvh"));
    let paths = common::require_all(&rels.each_ref().map(String::as_str))?;
    Some(std::array::from_fn(|i| features(&paths[i])))
}

#[test]
fn layout_length_matches_blocks() {
    let l = Layout::new(96, Default::default());
    assert_eq!(l.len(), 96 * JOINT_COUNT * 3 + 96 * 4 + 1);
    let total: usize = l.blocks.iter().map(|b| b.len).sum();
    assert_eq!(total, l.len());
    for w in l.blocks.windows(2) {
        assert_eq!(w[0].offset + w[0].len, w[1].offset);
    }
}

#[test]
fn walk_features_decode_and_play_back() {
    let Some([f]) = dataset1([("walk", "normal")]) else {
        return;
    };
    assert!(f.cycles.len() >= 3, "{} cycles", f.cycles.len());
    let rep = f.representative_features();
    assert_eq!(rep.len(), f.layout.len());
    // Encode ∘ decode is the identity.
    let pose = f.layout.decode(rep).unwrap();
    let again = f.layout.encode(&pose).unwrap();
    let worst = rep
        .iter()
        .zip(&again)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst}");
    assert!((0.6..2.5).contains(&pose.duration), "{}", pose.duration);
    assert_eq!(f.layout.mpjpe(rep, rep), 0.0);

    let p = Playback::from_features(&f.layout, rep, Some(&f.bone_lengths)).unwrap();
    assert_eq!(p.frames, 96);
    assert!((p.frame_time * 96.0 - pose.duration).abs() < 1e-12);
    // A forward walk moves forward: about one stride (1–2 m) per cycle.
    let stride = p.loop_shift[0].hypot(p.loop_shift[2]);
    assert!((80.0..220.0).contains(&stride), "stride {stride} cm");
    assert!(
        p.loop_shift[2] > 0.9 * stride,
        "walks forward: {:?}",
        p.loop_shift
    );
    assert!(p.bone_error_after < 1e-9);
}

#[test]
fn scales_shape_the_vectors_and_bad_scales_are_errors() {
    let w = Walker::default();
    let m = w.motion((3.5 * w.period * w.fps) as usize, 0.1);
    let opts = CycleOptions::default();
    let plain = ClipFeatures::from_motion(&m, &opts, FeatureScales::default()).unwrap();
    let doubled = FeatureScales {
        duration: 200.0,
        ..FeatureScales::default()
    };
    let slow = ClipFeatures::from_motion(&m, &opts, doubled).unwrap();
    let d = plain.layout.duration_index();
    assert_eq!(slow.layout.scales, doubled);
    assert!((slow.cycles[0][d] - 2.0 * plain.cycles[0][d]).abs() < 1e-9);
    assert_eq!(slow.cycles[0][..d], plain.cycles[0][..d]);
    let bad = FeatureScales {
        velocity: 0.0,
        ..FeatureScales::default()
    };
    let e = ClipFeatures::from_motion(&m, &opts, bad).unwrap_err();
    assert!(matches!(e, MotionError::BadScales { .. }), "{e:?}");
    assert!(e.to_string().contains("`velocity`"), "{e}");
}

#[test]
fn bad_vectors_are_errors_not_panics() {
    let l = Layout::new(8, Default::default());
    assert!(l.decode(&[0.0; 3]).is_err());
    let mut v = vec![0.0; l.len()];
    assert!(l.decode(&v).is_err(), "zero duration");
    v[l.duration_index()] = 100.0;
    assert!(l.decode(&v).is_ok());
    v[5] = f64::NAN;
    let e = l.decode(&v).unwrap_err().to_string();
    assert!(e.contains("value 5"), "{e}");
    assert!(l.mpjpe(&v, &[1.0]).is_nan());
    v[5] = 0.0;
    assert!(Playback::from_features(&l, &v, Some(&[1.0; 3])).is_err());
    let mut lengths = vec![10.0; bones().len()];
    lengths[3] = -1.0;
    let e = Playback::from_features(&l, &v, Some(&lengths))
        .unwrap_err()
        .to_string();
    assert!(e.contains(Canonical::ALL[4].name()), "{e}");
}

#[test]
fn export_of_unrestored_real_cycles_stays_within_half_a_centimetre() {
    let contents = ["walk", "walk-right", "run"];
    let Some(clips) = dataset1(contents.map(|c| (c, "happy"))) else {
        return;
    };
    for (content, f) in contents.iter().zip(clips) {
        let p = Playback::from_features(&f.layout, f.representative_features(), None).unwrap();
        let e = BvhExport::new(&p);
        assert!(e.max_error < 0.5, "{content}: {}", e.max_error);
        let fk = e.reconstruct();
        assert_eq!((fk.frames, fk.joints), (p.frames, JOINT_COUNT));
    }
}

#[test]
fn playback_loops_seamlessly() {
    let names = [
        ("walk", "normal"),
        ("run", "angry"),
        ("walk-left", "proud"),
        ("dash", "normal"),
    ];
    let Some(clips) = dataset1(names) else {
        return;
    };
    for ((content, style), f) in names.iter().zip(clips) {
        let p = restored(&f);
        let n = p.frames;
        let step = |a: &[[f64; 3]], b: &[[f64; 3]]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| {
                    ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt()
                })
                .sum::<f64>()
                / a.len() as f64
        };
        let steps: Vec<f64> = (0..n - 1)
            .map(|k| step(&p.pose_at(k), &p.pose_at(k + 1)))
            .collect();
        let largest = steps.iter().copied().fold(0.0, f64::max);
        let mean = steps.iter().sum::<f64>() / steps.len() as f64;
        // First frame of loop 1 vs the wrapped last frame of loop 0.
        let seam = step(&p.pose_at(n - 1), &p.pose_at(n));
        assert!(
            seam <= largest * 1.05 && seam < 2.0 * mean,
            "{content} {style}: seam {seam:.3}, steps mean {mean:.3} max {largest:.3}"
        );
        // Loop 1 is loop 0 carried on: same shape, moved by the loop's travel.
        let later = p.pose_at(2 * n + 5);
        let base = p.pose_at(5);
        let d_pelvis = (later[0][1] - base[0][1]).abs();
        assert!(d_pelvis < 1e-9, "root height repeats");
    }
}

#[test]
fn bone_lengths_are_restored_on_synthesized_motion() {
    let Some([a, b]) = dataset1([("walk", "old"), ("run", "giant")]) else {
        return;
    };
    // A synthetic vector: the mean of two unrelated cycles, so limbs shrink and stretch.
    let mix: Vec<f64> = a
        .representative_features()
        .iter()
        .zip(b.representative_features())
        .map(|(x, y)| 0.5 * (x + y))
        .collect();
    // Data-set mean bone lengths, as for a fully synthetic person.
    let mean = mean_bone_lengths([a.bone_lengths.as_slice(), &b.bone_lengths]).unwrap();
    assert!((mean[0] - 0.5 * (a.bone_lengths[0] + b.bone_lengths[0])).abs() < 1e-12);
    let raw = Playback::from_features(&a.layout, &mix, None).unwrap();
    let fixed = Playback::from_features(&a.layout, &mix, Some(&mean)).unwrap();
    assert!(
        fixed.bone_error_before > 0.5,
        "mixing shortens limbs: {}",
        fixed.bone_error_before
    );
    assert!(fixed.bone_error_after < 1e-9, "{}", fixed.bone_error_after);
    // Restoration moves joints, but only by about the bone error.
    let moved = raw
        .positions
        .iter()
        .zip(&fixed.positions)
        .map(|(x, y)| {
            ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt()
        })
        .fold(0.0, f64::max);
    assert!(moved < 4.0 * fixed.bone_error_before + 1.0, "moved {moved}");
    // The restored skeleton is rigid, so its BVH export reproduces it exactly; the raw one does not.
    let exact = BvhExport::new(&fixed).max_error;
    let loose = BvhExport::new(&raw).max_error;
    assert!(exact < 1e-6, "rigid export error {exact}");
    assert!(loose > 10.0 * exact, "unrestored export error {loose}");
    for (i, (p, c)) in bones().iter().enumerate() {
        let l = ((fixed.at(7, *p)[0] - fixed.at(7, *c)[0]).powi(2)
            + (fixed.at(7, *p)[1] - fixed.at(7, *c)[1]).powi(2)
            + (fixed.at(7, *p)[2] - fixed.at(7, *c)[2]).powi(2))
        .sqrt();
        assert!((l - mean[i]).abs() < 1e-9);
    }
}

#[test]
fn export_parse_fk_round_trip() {
    let out_dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("bvh-export");
    std::fs::create_dir_all(&out_dir).unwrap();
    let names = [
        ("walk", "normal"),
        ("walk-back", "sad"),
        ("dash", "childish"),
    ];
    let Some(clips) = dataset1(names) else {
        return;
    };
    for ((content, style), f) in names.iter().zip(clips) {
        let p = restored(&f);
        let export = BvhExport::new(&p);
        let text = export.text();
        let parsed = bvh::parse(&text).unwrap();
        assert_eq!(parsed.joints.len(), JOINT_COUNT);
        assert_eq!(parsed.frame_count(), p.frames);
        assert!((parsed.frame_time - p.frame_time).abs() < 1e-12);
        for (j, c) in parsed.joints.iter().zip(Canonical::ALL) {
            assert_eq!(j.name, c.name());
        }
        let fk = parsed.world_positions();
        let mut worst: f64 = 0.0;
        for k in 0..p.frames {
            for j in 0..JOINT_COUNT {
                let (a, b) = (fk.at(k, j), p.positions[k * JOINT_COUNT + j]);
                worst = worst.max(
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt(),
                );
            }
        }
        assert!(
            worst <= 0.5,
            "{content} {style}: FK of the export is {worst:.3} cm off"
        );
        assert!((worst - export.max_error).abs() < 1e-6);
        // Leave the file and its positions for tests/node/bvhloader_accepts.mjs.
        let stem = out_dir.join(format!("{content}_{style}"));
        std::fs::write(stem.with_extension("bvh"), &text).unwrap();
        let json = serde_json::to_string(&p.positions).unwrap();
        std::fs::write(stem.with_extension("positions.json"), json).unwrap();
    }
}

#[test]
fn metrics_measure_what_they_say() {
    let Some([f, g]) = dataset1([("walk", "proud"), ("run", "proud")]) else {
        return;
    };
    let l = &f.layout;
    let (a, b) = (f.representative_features(), g.representative_features());
    let (pa, pb) = (l.decode(a).unwrap(), l.decode(b).unwrap());
    assert!((l.duration_error(a, b) - (pa.duration - pb.duration).abs()).abs() < 1e-12);
    assert!(l.duration_error(a, b) > 0.3, "walk vs run tempo");
    let speed = |p: &motion_signatures::motion::CyclePose| {
        p.root_velocity.iter().map(|v| v[0]).sum::<f64>() / p.frames as f64
    };
    let dv = l.root_velocity_error(a, b);
    assert!(dv >= (speed(&pb) - speed(&pa)).abs() - 1e-9, "{dv}");
    assert_eq!(l.root_velocity_error(a, a), 0.0);
    assert!(l.mpjpe(a, b) > 5.0);
    assert!((l.mpjpe(a, b) - pa.mpjpe(&pb).unwrap()).abs() < 1e-9);

    // A planted foot does not slide in a real walk; the same poses walked in place slide it back at
    // walking speed.
    let real = l.foot_skating(a).unwrap();
    let mut in_place = a.to_vec();
    for k in 0..l.frames {
        for c in 0..3 {
            in_place[l.velocity_index(k, c)] = 0.0;
        }
    }
    let sliding = l.foot_skating(&in_place).unwrap();
    assert!(
        real < 0.4 * speed(&pa),
        "real skating {real:.1} cm/s at {:.0} cm/s",
        speed(&pa)
    );
    assert!(sliding > 0.6 * speed(&pa), "in place {sliding:.1} cm/s");
}

#[test]
fn repeated_loops_follow_a_turning_walk() {
    let Some([f]) = dataset1([("walk-left", "chimpira")]) else {
        return;
    };
    let p = restored(&f);
    assert!(p.loop_yaw.abs() > 0.05, "this walk turns: {}", p.loop_yaw);
    // Loop l + 1 starts where loop l would have continued: one more frame after its last.
    let n = p.frames;
    for l in [1usize, 2, 7, 40] {
        let end = p.pose_at(l * n - 1)[0];
        let start = p.pose_at(l * n)[0];
        let step = ((end[0] - start[0]).powi(2) + (end[2] - start[2]).powi(2)).sqrt();
        assert!(step < 5.0, "loop {l}: pelvis jumps {step:.2} cm");
    }
    // A far-away frame costs no more than a near one and stays finite.
    assert!(p
        .pose_at(usize::MAX)
        .iter()
        .all(|q| q.iter().all(|v| v.is_finite())));
}
