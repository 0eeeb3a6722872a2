//! Cycle features, their inverse, bone-length restoration and BVH export, on the real data and on
//! a synthetic walker.

mod common;

use motion_signatures::bvh;
use motion_signatures::cycle::CycleOptions;
use motion_signatures::motion::{bones, BvhExport, ClipFeatures, Layout, Playback};
use motion_signatures::skeleton::{Canonical, JOINT_COUNT};

fn features(path: &std::path::Path) -> ClipFeatures {
    let b = bvh::parse(&common::read(path)).unwrap();
    ClipFeatures::from_bvh(&b, &CycleOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn dataset1(content: &str, style: &str, take: u32) -> std::path::PathBuf {
    common::data_root().join(format!(
        "bandai-namco/dataset-1/dataset-1_{content}_{style}_{take:03}.bvh"
    ))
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
    let f = features(&dataset1("walk", "normal", 1));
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
fn export_reproduces_positions() {
    let f = features(&dataset1("walk", "happy", 1));
    let p = Playback::from_features(
        &f.layout,
        f.representative_features(),
        Some(&f.bone_lengths),
    )
    .unwrap();
    let e = BvhExport::new(&p);
    assert!(e.max_error < 0.5, "{}", e.max_error);
}
