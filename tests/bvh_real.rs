//! BVH reader, writer and forward kinematics on every real file (both Bandai datasets and
//! skeletons/): values checked against an independent naive reading, exact write → parse round
//! trips, FK against an independent matrix implementation, and the Bandai format traps.

mod common;

use motion_signatures::bvh::{self, Bvh, Channel};
use std::path::PathBuf;

/// Runs every per-file check on the BVH files of `folder` (below a data root); reports the
/// folder when it is missing (see tests/common/mod.rs).
fn check_folder(folder: &str) {
    let Some(files) = common::bvh_files(&[folder]) else {
        return;
    };
    parses_to_the_naive_values(&files);
    round_trips_exactly(&files);
    fk_matches_the_reference(&files);
}

#[test]
fn dataset1_files_read_write_and_move_right() {
    check_folder("bandai-namco/dataset-1");
}

#[test]
fn dataset2_files_read_write_and_move_right() {
    check_folder("bandai-namco/dataset-2");
}

#[test]
fn skeleton_files_read_write_and_move_right() {
    check_folder("skeletons");
}

fn parse_file(path: &std::path::Path) -> (String, Bvh) {
    let text = common::read(path);
    let b =
        bvh::parse(&text).unwrap_or_else(|e| panic!("{}", e.in_file(&path.display().to_string())));
    (text, b)
}

/// Reads the frame rows the simplest way: every whitespace-separated word after the
/// `Frame Time` line, through `str::parse`.
fn naive_motion(text: &str) -> Vec<f64> {
    let start = text.find("Frame Time").expect("Frame Time line");
    let rows = &text[start..];
    let rows = &rows[rows.find('\n').expect("rows")..];
    rows.split_whitespace()
        .map(|w| w.parse().expect("number"))
        .collect()
}

type M3 = [[f64; 3]; 3];

fn mat_mul(a: &M3, b: &M3) -> M3 {
    let mut m = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            m[r][c] = (0..3).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    m
}

fn rotation(axis: usize, degrees: f64) -> M3 {
    let (s, c) = degrees.to_radians().sin_cos();
    match axis {
        0 => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
    }
}

/// Conventions a reader could pick; the crate's are `intrinsic` and `replace_offset`.
#[derive(Clone, Copy)]
struct Reading {
    intrinsic: bool,
    replace_offset: bool,
}

/// Independent forward kinematics, written from the definition: full matrix products, world
/// transforms kept per joint, each joint composed from its parent's.
fn reference_fk(b: &Bvh, f: usize, how: Reading) -> Vec<[f64; 3]> {
    let row = b.frame(f);
    let mut pos: Vec<[f64; 3]> = Vec::new();
    let mut rot: Vec<M3> = Vec::new();
    for joint in &b.joints {
        let mut t = joint.offset;
        let mut moved = [0.0; 3];
        let mut local = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        for (k, ch) in joint.channels.iter().enumerate() {
            let v = row[joint.first_channel + k];
            let axis = match ch {
                Channel::Xposition | Channel::Xrotation => 0,
                Channel::Yposition | Channel::Yrotation => 1,
                Channel::Zposition | Channel::Zrotation => 2,
            };
            if ch.is_position() {
                moved[axis] = v;
                if how.replace_offset {
                    t[axis] = v;
                }
            } else if how.intrinsic {
                local = mat_mul(&local, &rotation(axis, v));
            } else {
                local = mat_mul(&rotation(axis, v), &local);
            }
        }
        if !how.replace_offset {
            t = [t[0] + moved[0], t[1] + moved[1], t[2] + moved[2]];
        }
        let (p, r) = match joint.parent {
            Some(parent) => {
                let pr = &rot[parent];
                let d: Vec<f64> = (0..3)
                    .map(|i| (0..3).map(|k| pr[i][k] * t[k]).sum())
                    .collect();
                let pp = pos[parent];
                (
                    [pp[0] + d[0], pp[1] + d[1], pp[2] + d[2]],
                    mat_mul(pr, &local),
                )
            }
            None => (t, local),
        };
        pos.push(p);
        rot.push(r);
    }
    pos
}

const CRATE: Reading = Reading {
    intrinsic: true,
    replace_offset: true,
};

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn parses_to_the_naive_values(files: &[PathBuf]) {
    for path in files {
        let (text, b) = parse_file(path);
        let name = path.display().to_string();
        let naive = naive_motion(&text);
        assert_eq!(b.motion.len(), naive.len(), "{name}");
        assert!(
            b.motion
                .iter()
                .zip(&naive)
                .all(|(a, n)| a.to_bits() == n.to_bits()),
            "{name}: values differ from str::parse"
        );
        let declared = text.matches("ROOT").count() + text.matches("JOINT").count();
        assert_eq!(b.joints.len(), declared, "{name}");
        assert_eq!(
            b.channel_count,
            b.joints.iter().map(|j| j.channels.len()).sum::<usize>()
        );
        assert_eq!(b.motion.len(), b.frame_count() * b.channel_count, "{name}");
        assert!(b.frame_count() > 0 && b.frame_time > 0.0, "{name}");
        for (j, joint) in b.joints.iter().enumerate() {
            assert!(joint.parent.map_or(true, |p| p < j), "{name}: parent order");
        }
    }
}

fn round_trips_exactly(files: &[PathBuf]) {
    for path in files {
        let (_, b) = parse_file(path);
        let name = path.display().to_string();
        let again = bvh::parse(&bvh::write(&b)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(again.joints.len(), b.joints.len(), "{name}");
        for (x, y) in again.joints.iter().zip(&b.joints) {
            assert_eq!(
                (
                    &x.name,
                    x.parent,
                    x.offset,
                    &x.channels,
                    x.first_channel,
                    x.end_site
                ),
                (
                    &y.name,
                    y.parent,
                    y.offset,
                    &y.channels,
                    y.first_channel,
                    y.end_site
                ),
                "{name}"
            );
        }
        assert_eq!(again.frame_time.to_bits(), b.frame_time.to_bits(), "{name}");
        assert_eq!(again.channel_count, b.channel_count);
        assert!(
            again
                .motion
                .iter()
                .zip(&b.motion)
                .all(|(a, v)| a.to_bits() == v.to_bits()),
            "{name}: motion changed"
        );
        assert_eq!(again.motion.len(), b.motion.len());
        assert_eq!(again.world_positions(), b.world_positions(), "{name}");
    }
}

fn fk_matches_the_reference(files: &[PathBuf]) {
    for path in files {
        let (_, b) = parse_file(path);
        let name = path.display().to_string();
        let p = b.world_positions();
        assert_eq!((p.frames, p.joints), (b.frame_count(), b.joints.len()));
        // Every frame of the short skeleton files, a spread of frames of the big ones.
        let step = (b.frame_count() / 40).max(1);
        for f in (0..b.frame_count()).step_by(step) {
            let want = reference_fk(&b, f, CRATE);
            let scale = want
                .iter()
                .map(|w| distance(*w, [0.0; 3]))
                .fold(1.0, f64::max);
            for (j, w) in want.iter().enumerate() {
                assert!(
                    distance(p.at(f, j), *w) <= 1e-9 * scale,
                    "{name} frame {f} joint {}: {:?} vs {w:?}",
                    b.joints[j].name,
                    p.at(f, j)
                );
            }
        }
    }
}

/// The shared data README's traps: position channels replace OFFSET (hips near 90 cm, not 186),
/// and rotations compose intrinsically (extrinsic moves joints by tens of cm).
#[test]
fn bandai_traps() {
    let Some(files) = common::bvh_files(&["bandai-namco/dataset-1"]) else {
        return;
    };
    let walks: Vec<PathBuf> = files
        .into_iter()
        .filter(|p| p.to_string_lossy().contains("_walk_"))
        .collect();
    // 15 styles × takes 001 and 002, in the shared data and in build.sh's download alike.
    assert_eq!(walks.len(), 30);
    for path in &walks {
        let (_, b) = parse_file(path);
        let name = path.display().to_string();
        let hips = b.joint_index("Hips").expect("Hips");
        let p = b.world_positions();
        let mean_y = (0..p.frames).map(|f| p.at(f, hips)[1]).sum::<f64>() / p.frames as f64;
        assert!((75.0..105.0).contains(&mean_y), "{name}: hips at {mean_y}");
        let added = Reading {
            intrinsic: true,
            replace_offset: false,
        };
        let y_added = reference_fk(&b, 0, added)[hips][1];
        assert!(y_added > 160.0, "{name}: adding OFFSET gives {y_added}");
    }
    let (_, b) = parse_file(&walks[walks.len() / 2]);
    let extrinsic = Reading {
        intrinsic: false,
        replace_offset: true,
    };
    let p = b.world_positions();
    let mut sum = 0.0;
    let mut n = 0;
    for f in (0..p.frames).step_by(5) {
        for (j, e) in reference_fk(&b, f, extrinsic).iter().enumerate() {
            sum += distance(p.at(f, j), *e);
            n += 1;
        }
    }
    let mean = sum / n as f64;
    assert!(
        mean > 10.0,
        "extrinsic reading moves joints by only {mean} cm"
    );
}
