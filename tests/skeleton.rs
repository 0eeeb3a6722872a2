//! Canonical skeleton mapping: real rigs of every convention in the shared data, and fixtures.

mod common;

use motion_signatures::bvh;
use motion_signatures::skeleton::{self, Canonical, Mapping, Motion, SideBasis, Source};
use std::path::{Path, PathBuf};

fn load(path: &Path) -> bvh::Bvh {
    bvh::parse(&common::read(path))
        .unwrap_or_else(|e| panic!("{}", e.in_file(&path.display().to_string())))
}

fn fixture(name: &str) -> bvh::Bvh {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures")).join(name);
    load(&p)
}

fn shared_files() -> Vec<PathBuf> {
    let mut files = common::bvh_files("bandai-namco/dataset-1");
    files.extend(common::bvh_files("bandai-namco/dataset-2"));
    files.extend(common::bvh_files("skeletons"));
    files
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Body measures of a canonical motion, used by the real-data and fixture tests.
struct Measures {
    /// Fraction of frames where the left hip is on the body's left (facing from the feet).
    left_hip_left: f64,
    /// Same for the shoulders.
    left_shoulder_left: f64,
    /// Median over frames of head height above the lowest foot joint, cm.
    head_above_feet: f64,
    /// 5th percentile of the lowest foot joint's height, cm.
    foot_floor: f64,
    /// Fraction of frames with the head above the pelvis.
    head_up: f64,
}

fn percentile(mut v: Vec<f64>, q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn measures(m: &Motion) -> Measures {
    use Canonical::*;
    let mut hip_ok = 0usize;
    let mut sh_ok = 0usize;
    let mut counted = 0usize;
    let mut head = Vec::new();
    let mut low = Vec::new();
    let mut up = 0usize;
    for f in 0..m.frames {
        let feet = [LeftAnkle, LeftToe, RightAnkle, RightToe].map(|c| m.at(f, c)[1]);
        let lowest = feet.iter().copied().fold(f64::INFINITY, f64::min);
        low.push(lowest);
        head.push(m.at(f, Head)[1] - lowest);
        if m.at(f, Head)[1] > m.at(f, Pelvis)[1] {
            up += 1;
        }
        // Facing from the standing (lower) foot, independent of the side labels' hip line.
        let (ankle, toe) = if m.at(f, LeftAnkle)[1] <= m.at(f, RightAnkle)[1] {
            (LeftAnkle, LeftToe)
        } else {
            (RightAnkle, RightToe)
        };
        let fw = sub(m.at(f, toe), m.at(f, ankle));
        // left = up × forward = (fz, 0, −fx).
        let left = [fw[2], 0.0, -fw[0]];
        if norm(left) < 1e-6 {
            continue;
        }
        counted += 1;
        let across = |a, b| {
            let d = sub(m.at(f, a), m.at(f, b));
            d[0] * left[0] + d[2] * left[2]
        };
        hip_ok += usize::from(across(LeftHip, RightHip) > 0.0);
        sh_ok += usize::from(across(LeftShoulder, RightShoulder) > 0.0);
    }
    let c = counted.max(1) as f64;
    Measures {
        left_hip_left: hip_ok as f64 / c,
        left_shoulder_left: sh_ok as f64 / c,
        head_above_feet: percentile(head, 0.5),
        foot_floor: percentile(low, 0.05),
        head_up: up as f64 / m.frames.max(1) as f64,
    }
}

fn source_name(m: &Mapping, c: Canonical) -> &str {
    m.source_name(c).unwrap_or("<derived>")
}

#[test]
fn every_shared_file_maps_with_plausible_body() {
    let files = shared_files();
    assert!(
        files.len() > 250,
        "expected all shared files, found {}",
        files.len()
    );
    for path in files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let bvh = load(&path);
        let (motion, mapping) = Motion::from_bvh(&bvh).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(motion.frames, bvh.frame_count(), "{name}");
        assert_eq!(
            motion.positions.len(),
            motion.frames * skeleton::JOINT_COUNT
        );
        assert!(
            motion
                .positions
                .iter()
                .all(|p| p.iter().all(|v| v.is_finite())),
            "{name}: non-finite canonical position"
        );
        for c in [
            Canonical::Pelvis,
            Canonical::Head,
            Canonical::LeftShoulder,
            Canonical::RightShoulder,
            Canonical::LeftElbow,
            Canonical::RightElbow,
            Canonical::LeftWrist,
            Canonical::RightWrist,
            Canonical::LeftHip,
            Canonical::RightHip,
            Canonical::LeftKnee,
            Canonical::RightKnee,
            Canonical::LeftAnkle,
            Canonical::RightAnkle,
        ] {
            assert!(
                matches!(mapping.source(c), Source::Joint { .. }),
                "{name}: {} not read from a joint: {:?}",
                c.name(),
                mapping.source(c)
            );
        }
        let m = measures(&motion);
        assert!(
            (140.0..=200.0).contains(&mapping.stature_cm),
            "{name}: stature {:.1} cm",
            mapping.stature_cm
        );
        // The head joint (skull base) stands about 0.8–0.9 of stature above the feet joints.
        assert!(
            (110.0..=185.0).contains(&m.head_above_feet),
            "{name}: head {:.1} cm above the feet",
            m.head_above_feet
        );
        assert!(
            m.foot_floor.abs() <= 15.0,
            "{name}: feet rest at {:.1} cm",
            m.foot_floor
        );
        assert!(
            m.head_up > 0.95,
            "{name}: head above pelvis in {:.2}",
            m.head_up
        );
        assert!(
            m.left_hip_left > 0.75 && m.left_shoulder_left > 0.75,
            "{name}: left hip on the left in {:.2}, left shoulder in {:.2} of frames",
            m.left_hip_left,
            m.left_shoulder_left
        );
        assert!(!mapping.mirrored, "{name}: mirrored");
    }
}

#[test]
fn bandai_maps_by_name() {
    use Canonical::*;
    for sub in ["bandai-namco/dataset-1", "bandai-namco/dataset-2"] {
        let path = &common::bvh_files(sub)[0];
        let m = skeleton::map(&load(path)).unwrap();
        let expect = [
            (Pelvis, "Hips"),
            (Spine, "Spine"),
            (Chest, "Chest"),
            (Neck, "Neck"),
            (Head, "Head"),
            (LeftCollar, "Shoulder_L"),
            (LeftShoulder, "UpperArm_L"),
            (LeftElbow, "LowerArm_L"),
            (LeftWrist, "Hand_L"),
            (RightCollar, "Shoulder_R"),
            (RightWrist, "Hand_R"),
            (LeftHip, "UpperLeg_L"),
            (LeftKnee, "LowerLeg_L"),
            (LeftAnkle, "Foot_L"),
            (LeftToe, "Toes_L"),
            (RightHip, "UpperLeg_R"),
            (RightToe, "Toes_R"),
        ];
        for (c, n) in expect {
            assert_eq!(source_name(&m, c), n, "{}: {}", path.display(), c.name());
        }
        assert_eq!(m.units.kind, skeleton::UnitKind::Centimetre);
        assert_eq!(m.up, skeleton::UpAxis::Y);
        assert_eq!(m.sides.legs, SideBasis::Names);
        assert_eq!(m.unused, vec!["joint_Root".to_owned()]);
    }
}
