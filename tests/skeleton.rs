//! Canonical skeleton mapping: real rigs of every convention in the real data, and fixtures.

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
fn every_dataset1_file_maps_with_plausible_body() {
    if let Some(files) = common::bvh_files(&["bandai-namco/dataset-1"]) {
        plausible_bodies(&files);
    }
}

#[test]
fn every_dataset2_file_maps_with_plausible_body() {
    if let Some(files) = common::bvh_files(&["bandai-namco/dataset-2"]) {
        plausible_bodies(&files);
    }
}

#[test]
fn every_skeletons_file_maps_with_plausible_body() {
    if let Some(files) = common::bvh_files(&["skeletons"]) {
        plausible_bodies(&files);
    }
}

/// Maps each file and checks the body: every main joint read from a joint, stature, head height,
/// feet on the floor, head up, left on the left, not mirrored.
fn plausible_bodies(files: &[PathBuf]) {
    for path in files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let bvh = load(path);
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
fn bandai_dataset1_maps_by_name() {
    bandai_maps_by_name("bandai-namco/dataset-1");
}

#[test]
fn bandai_dataset2_maps_by_name() {
    bandai_maps_by_name("bandai-namco/dataset-2");
}

fn bandai_maps_by_name(sub: &str) {
    use Canonical::*;
    let Some(files) = common::bvh_files(&[sub]) else {
        return;
    };
    let path = &files[0];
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

/// Reads `skeletons/{name}`; `None` (reported, see tests/common/mod.rs) when it is not there.
fn skeleton_file(name: &str) -> Option<bvh::Bvh> {
    common::require(&format!("skeletons/{name}")).map(|p| load(&p))
}

/// Asserts that each canonical joint comes from the named source joint.
fn assert_sources(m: &Mapping, file: &str, expect: &[(Canonical, &str)]) {
    for &(c, n) in expect {
        assert_eq!(source_name(m, c), n, "{file}: {}", c.name());
    }
}

#[test]
fn cmu_3dsmax_names_map_and_units_are_cmu() {
    use Canonical::*;
    let Some(file) = skeleton_file("cmu3dsmax_131_01_mj_start_walk_stop.bvh") else {
        return;
    };
    let m = skeleton::map(&file).unwrap();
    assert_sources(
        &m,
        "cmu3dsmax",
        &[
            (Pelvis, "Hips"),
            (Spine, "Chest"),
            (Chest, "Chest2"),
            (Neck, "Neck"),
            (Head, "Head"),
            (LeftShoulder, "LeftShoulder"),
            (LeftElbow, "LeftElbow"),
            (LeftWrist, "LeftWrist"),
            (RightWrist, "RightWrist"),
            (LeftHip, "LeftHip"),
            (LeftKnee, "LeftKnee"),
            (LeftAnkle, "LeftAnkle"),
            (LeftToe, "LeftToe"),
            (RightHip, "RightHip"),
            (RightToe, "RightToe"),
        ],
    );
    // LeftCollar sits on Chest2 (zero offset): it carries no position, the collar is derived.
    assert!(matches!(m.source(LeftCollar), Source::Derived(_)));
    assert!(m.unused.contains(&"LHipJoint".to_owned()));
    assert!(m.unused.contains(&"LFingers".to_owned()));
    assert_eq!(m.units.kind, skeleton::UnitKind::CmuUnit);
    assert!((m.units.scale_to_cm - 2.54 / 0.45).abs() < 1e-12);
}

#[test]
fn cmu_m21_names_map() {
    use Canonical::*;
    let Some(file) = skeleton_file("m21_walk.bvh") else {
        return;
    };
    let m = skeleton::map(&file).unwrap();
    assert_sources(
        &m,
        "m21",
        &[
            (Pelvis, "Hips"),
            (Spine, "Spine"),
            (Chest, "Spine1"),
            (Neck, "Neck1"),
            (Head, "Head"),
            (LeftShoulder, "LeftArm"),
            (LeftElbow, "LeftForeArm"),
            (LeftWrist, "LeftHand"),
            (RightShoulder, "RightArm"),
            (LeftHip, "LeftUpLeg"),
            (LeftKnee, "LeftLeg"),
            (LeftAnkle, "LeftFoot"),
            (LeftToe, "LeftToeBase"),
            (RightKnee, "RightLeg"),
        ],
    );
    assert_eq!(m.units.kind, skeleton::UnitKind::Centimetre);
}

#[test]
fn mixamo_names_map_and_fingers_are_unused() {
    use Canonical::*;
    let Some(file) = skeleton_file("mixamo_freebvh_test.bvh") else {
        return;
    };
    let m = skeleton::map(&file).unwrap();
    assert_sources(
        &m,
        "mixamo",
        &[
            (Pelvis, "mixamorig:Hips"),
            (Spine, "mixamorig:Spine"),
            (Chest, "mixamorig:Spine2"),
            (Neck, "mixamorig:Neck"),
            (Head, "mixamorig:Head"),
            (LeftCollar, "mixamorig:LeftShoulder"),
            (LeftShoulder, "mixamorig:LeftArm"),
            (LeftElbow, "mixamorig:LeftForeArm"),
            (LeftWrist, "mixamorig:LeftHand"),
            (RightWrist, "mixamorig:RightHand"),
            (LeftHip, "mixamorig:LeftUpLeg"),
            (LeftKnee, "mixamorig:LeftLeg"),
            (LeftAnkle, "mixamorig:LeftFoot"),
            (LeftToe, "mixamorig:LeftToeBase"),
            (RightToe, "mixamorig:RightToeBase"),
        ],
    );
    for unused in [
        "mixamorig:HeadTop_End",
        "mixamorig:LeftHandIndex1",
        "mixamorig:LeftEye",
    ] {
        assert!(m.unused.contains(&unused.to_owned()), "{unused} used");
    }
}

#[test]
fn mocapbank_toe_comes_from_the_ankle_end_site() {
    use Canonical::*;
    let Some(bvh) = skeleton_file("mocapbank_test.bvh") else {
        return;
    };
    let (motion, m) = Motion::from_bvh(&bvh).unwrap();
    assert_sources(
        &m,
        "mocapbank",
        &[
            (Pelvis, "Hips"),
            (Spine, "Chest"),
            (Chest, "Chest2"),
            (Neck, "Neck"),
            (Head, "Head"),
            (LeftCollar, "LeftCollar"),
            (LeftShoulder, "LeftShoulder"),
            (LeftElbow, "LeftElbow"),
            (LeftWrist, "LeftWrist"),
            (LeftHip, "LeftHip"),
            (LeftKnee, "LeftKnee"),
            (LeftAnkle, "LeftAnkle"),
            (LeftToe, "LeftAnkle"),
            (RightToe, "RightAnkle"),
        ],
    );
    assert!(matches!(m.source(LeftToe), Source::EndSite { .. }));
    // The End Site is 19.3 cm from the ankle; the toe point sits at 70 % of it, rigidly.
    let tip = (1.1879f64.powi(2) + 7.4484f64.powi(2) + 17.8063f64.powi(2)).sqrt();
    for f in [0, motion.frames / 2, motion.frames - 1] {
        let d = norm(sub(motion.at(f, LeftToe), motion.at(f, LeftAnkle)));
        assert!(
            (d - skeleton::TOE_FRACTION * tip).abs() < 1e-6,
            "frame {f}: {d}"
        );
    }
}

/// Canonical positions relative to the pelvis, frame by frame.
fn relative(m: &Motion) -> Vec<[f64; 3]> {
    (0..m.frames)
        .flat_map(|f| {
            let p = m.at(f, Canonical::Pelvis);
            m.frame(f)
                .iter()
                .map(move |q| sub(*q, p))
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Largest distance between two relative motions over the given joints.
fn max_gap(a: &[[f64; 3]], b: &[[f64; 3]], joints: &[Canonical]) -> f64 {
    let n = skeleton::JOINT_COUNT;
    let frames = a.len() / n;
    assert_eq!(a.len(), b.len());
    let mut worst = 0.0f64;
    for f in 0..frames {
        for c in joints {
            worst = worst.max(norm(sub(a[f * n + c.index()], b[f * n + c.index()])));
        }
    }
    worst
}

/// The fixtures are one body (legs 41 + 40 cm, T-pose, walking 8 frames) written in different
/// conventions: their canonical poses must agree whatever the names, units, up axis or handedness.
#[test]
fn fixture_conventions_give_the_same_canonical_body() {
    use Canonical::*;
    let reference = Motion::from_bvh(&fixture("skel_metre.bvh")).unwrap();
    let reference_rel = relative(&reference.0);
    let no_toes: Vec<Canonical> = Canonical::ALL
        .into_iter()
        .filter(|c| !matches!(c, LeftToe | RightToe))
        .collect();
    for (file, toes) in [
        ("skel_renamed.bvh", true),
        ("skel_zup_inch.bvh", true),
        ("skel_mirrored.bvh", true),
        ("skel_fingers_twist.bvh", false),
    ] {
        let (motion, mapping) = Motion::from_bvh(&fixture(file)).unwrap();
        let joints = if toes {
            &Canonical::ALL[..]
        } else {
            &no_toes[..]
        };
        let gap = max_gap(&reference_rel, &relative(&motion), joints);
        assert!(gap < 0.05, "{file}: {gap:.4} cm from the metre version");
        assert!((mapping.stature_cm - 81.0 / 0.491).abs() < 0.1, "{file}");
        let m = measures(&motion);
        assert!(m.foot_floor.abs() < 6.0, "{file}: feet at {}", m.foot_floor);
        assert_eq!(m.left_hip_left, 1.0, "{file}");
    }
    assert_eq!(reference.1.units.kind, skeleton::UnitKind::Metre);
    // Forward travel of the root is 9 cm per frame along the body's facing (+Z).
    let step = sub(reference.0.at(1, Pelvis), reference.0.at(0, Pelvis));
    assert!(
        (step[2] - 9.0).abs() < 1e-6 && step[0].abs() < 1e-6,
        "{step:?}"
    );
}

#[test]
fn renamed_rig_maps_by_topology_and_geometry() {
    use Canonical::*;
    let (motion, m) = Motion::from_bvh(&fixture("skel_renamed.bvh")).unwrap();
    assert_sources(
        &m,
        "renamed",
        &[
            (Pelvis, "qa"),
            (Spine, "zorb"),
            (Chest, "x17"),
            (Neck, "kel"),
            (Head, "mup"),
            (LeftCollar, "vwi"),
            (LeftShoulder, "ddo"),
            (LeftElbow, "yab"),
            (LeftWrist, "fen"),
            (RightCollar, "gro"),
            (RightShoulder, "hik"),
            (RightElbow, "jul"),
            (RightWrist, "pna"),
            (LeftHip, "sto"),
            (LeftKnee, "tiv"),
            (LeftAnkle, "wex"),
            (LeftToe, "bry"),
            (RightHip, "cqu"),
            (RightKnee, "nox"),
            (RightAnkle, "gop"),
            (RightToe, "irk"),
        ],
    );
    assert_eq!(m.sides.legs, SideBasis::Geometry);
    assert_eq!(m.sides.arms, SideBasis::Geometry);
    assert_eq!(m.unused, vec!["n0".to_owned()]);
    // The body stands 94 cm below the file's origin: the floor is moved to y = 0.
    assert!((m.floor_cm + 94.4).abs() < 0.5, "floor {}", m.floor_cm);
    assert!(measures(&motion).foot_floor.abs() < 1e-6);
}

#[test]
fn z_up_inch_biped_rig_is_detected() {
    use Canonical::*;
    let m = skeleton::map(&fixture("skel_zup_inch.bvh")).unwrap();
    assert_eq!(m.up, skeleton::UpAxis::Z);
    assert_eq!(m.units.kind, skeleton::UnitKind::Inch);
    assert_sources(
        &m,
        "biped",
        &[
            // The thighs hang from "Bip01 Spine"; the pelvis is the pelvis-named joint above.
            (Pelvis, "Bip01 Pelvis"),
            (Spine, "Bip01 Spine"),
            (Chest, "Bip01 Spine1"),
            (LeftCollar, "Bip01 L Clavicle"),
            (LeftShoulder, "Bip01 L UpperArm"),
            (RightElbow, "Bip01 R Forearm"),
            (LeftHip, "Bip01 L Thigh"),
            (LeftKnee, "Bip01 L Calf"),
            (LeftToe, "Bip01 L Toe0"),
        ],
    );
    assert_eq!(m.unused, vec!["Bip01".to_owned()]);
}

#[test]
fn left_handed_file_is_mirrored_back() {
    let m = skeleton::map(&fixture("skel_mirrored.bvh")).unwrap();
    assert!(m.mirrored);
    assert_eq!(m.sides.legs, SideBasis::Names);
    assert_eq!(m.source_name(Canonical::LeftHip), Some("LeftHip"));
}

#[test]
fn fingers_and_twist_bones_are_skipped() {
    use Canonical::*;
    let m = skeleton::map(&fixture("skel_fingers_twist.bvh")).unwrap();
    assert_sources(
        &m,
        "motionbuilder",
        &[
            (Spine, "Ab"),
            (Chest, "Chest"),
            (LeftCollar, "LeftCollar"),
            (LeftShoulder, "LeftShoulder"),
            (LeftElbow, "LeftElbow"),
            (LeftWrist, "LeftWrist"),
            (RightWrist, "RightWrist"),
            (LeftHip, "LeftHip"),
            (LeftKnee, "LeftKnee"),
            (LeftAnkle, "LeftAnkle"),
            (RightKnee, "RightKnee"),
        ],
    );
    assert!(matches!(m.source(LeftToe), Source::EndSite { .. }));
    for unused in [
        "LeftUpLegRoll",
        "LeftArmTwist",
        "LeftHandIndex1",
        "RightHandThumb2",
    ] {
        assert!(m.unused.contains(&unused.to_owned()), "{unused} used");
    }
}

#[test]
fn rig_without_legs_is_a_clear_error() {
    let err = skeleton::map(&fixture("skel_nolegs.bvh")).unwrap_err();
    assert!(
        matches!(err, skeleton::SkeletonError::NoLegs { .. }),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(msg.contains("leg") && msg.contains("'Hips'"), "{msg}");
    // Without fingers only three limb ends remain.
    let tiny = "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n \
        JOINT Head\n {\n  OFFSET 0 50 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 10 0\n  }\n }\n \
        JOINT LeftArm\n {\n  OFFSET 20 40 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 30 0 0\n  }\n }\n \
        JOINT RightArm\n {\n  OFFSET -20 40 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET -30 0 0\n  }\n }\n}\n\
        MOTION\nFrames: 1\nFrame Time: 0.04\n0 90 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
    let err = skeleton::map(&bvh::parse(tiny).unwrap()).unwrap_err();
    assert!(
        matches!(err, skeleton::SkeletonError::TooFewLimbEnds { ref found, .. } if found.len() == 3),
        "{err:?}"
    );
    assert!(err.to_string().contains("two legs"), "{err}");
}

#[test]
fn rest_pose_is_used_without_frames() {
    let text = common::read(
        &PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures"))
            .join("skel_metre.bvh"),
    );
    let header = &text[..text.find("Frames:").unwrap()];
    let bvh = bvh::parse(&format!("{header}Frames: 0\nFrame Time: 0.0333333\n")).unwrap();
    let (motion, m) = Motion::from_bvh(&bvh).unwrap();
    assert_eq!(motion.frames, 0);
    assert_eq!(m.units.kind, skeleton::UnitKind::Metre);
    assert_eq!(
        m.source_name(Canonical::LeftKnee),
        Some("Character1_LeftLeg")
    );
}

/// Joint names replaced by meaningless ones: only topology and geometry remain.
fn anonymised(bvh: &bvh::Bvh) -> bvh::Bvh {
    let mut out = bvh.clone();
    for (i, j) in out.joints.iter_mut().enumerate() {
        j.name = format!("q{}", 7919 * (i + 3) % 10007);
    }
    out
}

/// Mapping by topology alone finds the same joints (and sides) as mapping by names, on fixtures
/// with fingers, twist and IK bones.
#[test]
fn topology_alone_agrees_with_names_on_fixtures() {
    let fixtures = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures"));
    // (Not the Biped fixture: its pelvis above the thighs' joint is found by name only.)
    let files = ["skel_unreal_ik.bvh", "skel_fingers_twist.bvh"].map(|f| fixtures.join(f));
    topology_agrees_with_names(&files);
}

/// The same on every rig of the real data: a file of each Bandai data set and skeletons/.
#[test]
fn topology_alone_agrees_with_names_on_real_rigs() {
    let Some([dataset1, dataset2, skeletons]) = common::bvh_folders([
        "bandai-namco/dataset-1",
        "bandai-namco/dataset-2",
        "skeletons",
    ]) else {
        return;
    };
    let mut rigs = vec![dataset1[0].clone(), dataset2[0].clone()];
    rigs.extend(skeletons);
    topology_agrees_with_names(&rigs);
}

fn topology_agrees_with_names(files: &[PathBuf]) {
    for path in files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let bvh = load(path);
        let named = skeleton::map(&bvh).unwrap();
        let anon = skeleton::map(&anonymised(&bvh)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(anon.sides.legs, SideBasis::Geometry, "{name}");
        let index = |s: &Source| match s {
            Source::Joint { index, .. } | Source::EndSite { index, .. } => Some(*index),
            Source::Derived(_) => None,
        };
        let mut differ = Vec::new();
        for c in Canonical::ALL {
            if index(named.source(c)) != index(anon.source(c)) {
                differ.push(format!(
                    "{}: {:?} vs {:?}",
                    c.name(),
                    named.source_name(c),
                    anon.source(c)
                ));
            }
        }
        assert!(differ.is_empty(), "{name}: {}", differ.join("; "));
        assert_eq!(named.units, anon.units, "{name}");
        assert_eq!(named.up, anon.up, "{name}");
    }
}

/// A small deterministic generator (64-bit LCG) for the robustness test.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    fn real(&mut self, scale: f64) -> f64 {
        (self.next() as f64 / (1u64 << 31) as f64 - 0.5) * 2.0 * scale
    }
}

/// Random hierarchies (random trees, offsets, channels, motion, degenerate sizes) and real rigs
/// with joints cut away: mapping returns Ok or a typed error, never panics, and an Ok mapping
/// fills every canonical joint with finite positions.
#[test]
fn random_and_damaged_rigs_never_panic() {
    use bvh::{Bvh, Channel, Joint};
    let channels = [
        Channel::Xposition,
        Channel::Yposition,
        Channel::Zposition,
        Channel::Zrotation,
        Channel::Xrotation,
        Channel::Yrotation,
    ];
    let mut rng = Lcg(0x5eed);
    let mut oks = 0;
    for case in 0..300 {
        let n = 1 + rng.below(40);
        let scale = [0.0, 1e-9, 1.0, 50.0, 1e6][rng.below(5)];
        let mut joints = Vec::new();
        let mut first = 0;
        for j in 0..n {
            let ch: Vec<Channel> = (0..rng.below(7)).map(|_| channels[rng.below(6)]).collect();
            joints.push(Joint {
                name: format!("j{j}"),
                parent: (j > 0).then(|| rng.below(j)),
                offset: [rng.real(scale), rng.real(scale), rng.real(scale)],
                channels: ch.clone(),
                first_channel: first,
                end_site: (rng.below(2) == 0).then(|| [rng.real(scale), 0.0, rng.real(scale)]),
                line: 0,
            });
            first += ch.len();
        }
        let frames = rng.below(5);
        let motion = (0..frames * first).map(|_| rng.real(90.0)).collect();
        let bvh = Bvh {
            joints,
            frame_time: 0.04,
            channel_count: first,
            motion,
        };
        if let Ok((m, _)) = Motion::from_bvh(&bvh) {
            oks += 1;
            assert!(
                m.positions.iter().all(|p| p.iter().all(|v| v.is_finite())),
                "case {case}"
            );
        }
    }
    assert!(oks < 300, "random trees should mostly fail to be bodies");
    // Real rigs with a random joint (and its subtree) cut away (skipped, and reported, without
    // skeletons/).
    if let Some(files) = common::bvh_files(&["skeletons"]) {
        let (mut mapped, mut refused) = (0, 0);
        for path in files {
            let full = load(&path);
            for _ in 0..20 {
                let cut = rng.below(full.joints.len());
                let mut keep = vec![true; full.joints.len()];
                for (j, joint) in full.joints.iter().enumerate() {
                    keep[j] = j != cut && joint.parent.map_or(true, |p| keep[p]);
                }
                let name = &full.joints[cut].name;
                match Motion::from_bvh(&prune(&full, &keep)) {
                    Ok((m, _)) => {
                        mapped += 1;
                        assert_eq!(m.positions.len(), m.frames * skeleton::JOINT_COUNT);
                        assert!(
                            m.positions.iter().all(|p| p.iter().all(|v| v.is_finite())),
                            "{}: without {name}",
                            path.display()
                        );
                    }
                    Err(_) => refused += 1,
                }
            }
        }
        // Cutting a finger or an end leaves a body; cutting a leg or the spine does not.
        assert!(
            mapped > 0 && refused > 0,
            "{mapped} mapped, {refused} refused"
        );
    }
    // A hierarchy built in code with a parent after its child, or channels beyond the row.
    let mut bad = fixture("skel_metre.bvh");
    bad.joints[1].parent = Some(5);
    let err = skeleton::map(&bad).unwrap_err();
    assert!(err.to_string().contains("Character1_Spine"), "{err}");
    let mut bad = fixture("skel_metre.bvh");
    bad.joints[3].first_channel = bad.channel_count;
    assert!(matches!(
        skeleton::map(&bad),
        Err(skeleton::SkeletonError::Malformed { .. })
    ));
}

/// Returns `bvh` with only the kept joints (a kept joint's parent is kept).
fn prune(bvh: &bvh::Bvh, keep: &[bool]) -> bvh::Bvh {
    let mut map = vec![usize::MAX; bvh.joints.len()];
    let mut joints = Vec::new();
    let mut first = 0;
    for (j, joint) in bvh.joints.iter().enumerate() {
        if !keep[j] {
            continue;
        }
        map[j] = joints.len();
        let mut nj = joint.clone();
        nj.parent = joint.parent.map(|p| map[p]);
        nj.first_channel = first;
        first += joint.channels.len();
        joints.push(nj);
    }
    let frames = bvh.frame_count();
    let mut motion = Vec::with_capacity(frames * first);
    for f in 0..frames {
        let row = bvh.frame(f);
        for (j, joint) in bvh.joints.iter().enumerate() {
            if keep[j] {
                motion.extend_from_slice(
                    &row[joint.first_channel..joint.first_channel + joint.channels.len()],
                );
            }
        }
    }
    bvh::Bvh {
        joints,
        frame_time: bvh.frame_time,
        channel_count: first,
        motion,
    }
}

fn mosig(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_mosig"))
        .args(args)
        .output()
        .expect("mosig runs")
}

#[test]
fn inspect_prints_mapping_as_text_and_json() {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/skel_zup_inch.bvh"
    );
    let out = mosig(&["inspect", file]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "frames: 8",
        "fps: 30.000",
        "units: inch",
        "up axis: Z",
        "Bip01 L Thigh",
        "left_hip        'Bip01 L Thigh'",
        "missing: none",
    ] {
        assert!(text.contains(needle), "'{needle}' not in:\n{text}");
    }
    let out = mosig(&["inspect", file, "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["frames"], 8);
    assert_eq!(v["joints"].as_array().unwrap().len(), 22);
    assert_eq!(v["mapping"]["up"], "Z");
    assert_eq!(v["mapping"]["units"]["kind"], "inch");
    let joints = v["mapping"]["joints"].as_array().unwrap();
    assert_eq!(joints.len(), skeleton::JOINT_COUNT);
    assert_eq!(joints[13]["joint"], "LeftHip");
    assert_eq!(joints[13]["source"]["name"], "Bip01 L Thigh");
    assert_eq!(v["found"].as_array().unwrap().len(), skeleton::JOINT_COUNT);
}

#[test]
fn inspect_errors_name_the_file() {
    let dir = std::env::temp_dir().join(format!("mosig-inspect-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let broken = dir.join("broken.bvh");
    std::fs::write(&broken, "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 zero\n").unwrap();
    let legless = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/skel_nolegs.bvh"
    );
    for (file, needle) in [
        (broken.to_str().unwrap(), "zero"),
        (legless, "no pair of leg chains"),
        ("/nonexistent/walk.bvh", "walk.bvh"),
    ] {
        let out = mosig(&["inspect", file]);
        assert!(!out.status.success(), "{file}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(file) && err.contains(needle), "{file}: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Removes joint `j`, hanging its children from its parent (offsets composed; its channels are
/// dropped, which is exact here as the fixtures never rotate the removed joints).
fn collapse(bvh: &bvh::Bvh, j: usize) -> bvh::Bvh {
    let mut out = bvh.clone();
    let removed = out.joints[j].clone();
    for joint in &mut out.joints {
        if joint.parent == Some(j) {
            joint.parent = removed.parent;
            for k in 0..3 {
                joint.offset[k] += removed.offset[k];
            }
        }
    }
    let keep: Vec<bool> = (0..bvh.joints.len()).map(|k| k != j).collect();
    let mut map = vec![0; bvh.joints.len()];
    let mut next = 0;
    for (k, kept) in keep.iter().enumerate() {
        map[k] = next;
        next += usize::from(*kept);
    }
    for joint in &mut out.joints {
        joint.parent = joint.parent.map(|p| map[p]);
    }
    let mut pruned = out.clone();
    pruned.joints = out
        .joints
        .iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(jt, _)| jt.clone())
        .collect();
    pruned.channel_count = bvh.channel_count - removed.channels.len();
    let mut first = 0;
    for jt in &mut pruned.joints {
        jt.first_channel = first;
        first += jt.channels.len();
    }
    pruned.motion = (0..bvh.frame_count())
        .flat_map(|f| {
            let row = bvh.frame(f);
            bvh.joints
                .iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .flat_map(move |(jt, _)| {
                    row[jt.first_channel..jt.first_channel + jt.channels.len()].to_vec()
                })
                .collect::<Vec<_>>()
        })
        .collect();
    pruned
}

#[test]
fn missing_joints_are_derived_and_reported() {
    use skeleton::Derivation;
    use Canonical::*;
    // No spine joint between pelvis and chest: placed at 0.25/0.55 of the way pelvis → chest.
    let full = fixture("skel_metre.bvh");
    let spine = full.joint_index("Character1_Spine").unwrap();
    let (motion, m) = Motion::from_bvh(&collapse(&full, spine)).unwrap();
    match m.source(Spine) {
        Source::Derived(Derivation::Between { from, to, t }) => {
            assert_eq!((*from, *to), (Pelvis, Chest));
            assert!((t - 0.25 / 0.55).abs() < 1e-12);
        }
        other => panic!("spine from {other:?}"),
    }
    assert_eq!(m.derived(), vec![Spine]);
    let f = 3;
    let (p, c, s) = (
        motion.at(f, Pelvis),
        motion.at(f, Chest),
        motion.at(f, Spine),
    );
    let t = 0.25 / 0.55;
    for k in 0..3 {
        assert!((s[k] - (p[k] + t * (c[k] - p[k]))).abs() < 1e-9);
    }
    // No toe joint and no End Site: the toe is put in front of the ankle along the hip line's
    // facing, and facing comes from the knees' bend.
    let mut bare = fixture("skel_fingers_twist.bvh");
    for j in &mut bare.joints {
        if j.name.ends_with("Ankle") {
            j.end_site = None;
        }
    }
    let (motion, m) = Motion::from_bvh(&bare).unwrap();
    assert!(matches!(
        m.source(LeftToe),
        Source::Derived(Derivation::ForwardOfAnkle {
            ankle: LeftAnkle,
            ..
        })
    ));
    assert_eq!(m.sides.legs, SideBasis::Names);
    assert!(!m.mirrored, "knee-bend facing disagrees with the names");
    for f in 0..motion.frames {
        let d = sub(motion.at(f, RightToe), motion.at(f, RightAnkle));
        // The body walks along +Z.
        assert!(
            d[2] > 10.0 && d[0].abs() < 1e-6 && d[1] < 0.0,
            "frame {f}: {d:?}"
        );
    }
}

#[test]
fn unreal_rig_with_ik_and_twist_bones_maps() {
    use Canonical::*;
    let (motion, m) = Motion::from_bvh(&fixture("skel_unreal_ik.bvh")).unwrap();
    assert_sources(
        &m,
        "unreal",
        &[
            (Pelvis, "pelvis"),
            (Spine, "spine_01"),
            (Chest, "spine_03"),
            (Neck, "neck_01"),
            (Head, "head"),
            (LeftCollar, "clavicle_l"),
            (LeftShoulder, "upperarm_l"),
            (LeftElbow, "lowerarm_l"),
            (LeftWrist, "hand_l"),
            (RightWrist, "hand_r"),
            (LeftHip, "thigh_l"),
            (LeftKnee, "calf_l"),
            (LeftAnkle, "foot_l"),
            (LeftToe, "ball_l"),
            (RightToe, "ball_r"),
        ],
    );
    for unused in [
        "ik_foot_l",
        "ik_hand_gun",
        "upperarm_twist_01_l",
        "spine_02",
        "thumb_01_r",
    ] {
        assert!(m.unused.contains(&unused.to_owned()), "{unused} used");
    }
    let reference = Motion::from_bvh(&fixture("skel_metre.bvh")).unwrap().0;
    let gap = max_gap(&relative(&reference), &relative(&motion), &Canonical::ALL);
    assert!(gap < 0.05, "{gap}");
}
