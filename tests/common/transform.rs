//! Transformations of parsed BVH documents for the metamorphic tests: each returns a new document
//! that the crate's writer turns into real BVH text.
#![allow(dead_code)]

use motion_signatures::bvh::{Bvh, Channel};

/// A 3×3 rotation, row-major, acting on column vectors.
pub type Mat3 = [[f64; 3]; 3];

fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

/// Applies `m` to `v`.
pub fn apply(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

/// Rotation by `degrees` about the unit `axis` (0 = X, 1 = Y, 2 = Z).
pub fn axis_rotation(axis: usize, degrees: f64) -> Mat3 {
    let (s, c) = degrees.to_radians().sin_cos();
    match axis {
        0 => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
    }
}

/// Rotation by `degrees` about a horizontal axis at `yaw` degrees from +X (towards −Z).
pub fn tilt(yaw: f64, degrees: f64) -> Mat3 {
    let turn = axis_rotation(1, yaw);
    let back = axis_rotation(1, -yaw);
    mul(&turn, &mul(&axis_rotation(0, degrees), &back))
}

fn axis_of(c: Channel) -> Option<usize> {
    match c {
        Channel::Xrotation => Some(0),
        Channel::Yrotation => Some(1),
        Channel::Zrotation => Some(2),
        _ => None,
    }
}

fn position_axis(c: Channel) -> Option<usize> {
    match c {
        Channel::Xposition => Some(0),
        Channel::Yposition => Some(1),
        Channel::Zposition => Some(2),
        _ => None,
    }
}

/// The rotation of Euler angles (degrees) composed intrinsically in `order` (axes 0..3).
pub fn euler_matrix(order: [usize; 3], angles: [f64; 3]) -> Mat3 {
    let mut m = axis_rotation(order[0], angles[0]);
    for k in 1..3 {
        m = mul(&m, &axis_rotation(order[k], angles[k]));
    }
    m
}

/// Euler angles (degrees) of `m` composed intrinsically in the Tait–Bryan `order`.
pub fn euler_angles(order: [usize; 3], m: &Mat3) -> [f64; 3] {
    let [i, j, k] = order;
    let e = if (j + 3 - i) % 3 == 1 { 1.0 } else { -1.0 };
    let b = (e * m[i][k]).clamp(-1.0, 1.0).asin();
    let a = (-e * m[j][k]).atan2(m[k][k]);
    let c = (-e * m[i][j]).atan2(m[i][i]);
    [a.to_degrees(), b.to_degrees(), c.to_degrees()]
}

/// Indices (within a frame row) and axes of a joint's rotation channels, in file order.
fn rotation_channels(bvh: &Bvh, joint: usize) -> Vec<(usize, usize)> {
    let j = &bvh.joints[joint];
    j.channels
        .iter()
        .enumerate()
        .filter_map(|(k, &c)| axis_of(c).map(|a| (j.first_channel + k, a)))
        .collect()
}

/// Moves the whole motion rigidly: every world point `p` becomes `rot · p + shift`.
pub fn rigid(bvh: &Bvh, rot: &Mat3, shift: [f64; 3]) -> Bvh {
    let mut out = bvh.clone();
    let cc = bvh.channel_count;
    for (ji, joint) in bvh.joints.iter().enumerate() {
        if joint.parent.is_some() {
            continue;
        }
        let has_position = joint.channels.iter().any(|c| position_axis(*c).is_some());
        let o = apply(rot, joint.offset);
        out.joints[ji].offset = if has_position {
            o
        } else {
            [o[0] + shift[0], o[1] + shift[1], o[2] + shift[2]]
        };
        let rots = rotation_channels(bvh, ji);
        let order: Vec<usize> = rots.iter().map(|r| r.1).collect();
        let positions: Vec<(usize, usize)> = joint
            .channels
            .iter()
            .enumerate()
            .filter_map(|(k, &c)| position_axis(c).map(|a| (joint.first_channel + k, a)))
            .collect();
        for f in 0..bvh.frame_count() {
            let row = &mut out.motion[f * cc..(f + 1) * cc];
            if positions.len() == 3 {
                let mut p = [0.0; 3];
                for &(i, a) in &positions {
                    p[a] = row[i];
                }
                let q = apply(rot, p);
                for &(i, a) in &positions {
                    row[i] = q[a] + shift[a];
                }
            }
            if let [a, b, c] = order[..] {
                let order = [a, b, c];
                let angles = [row[rots[0].0], row[rots[1].0], row[rots[2].0]];
                let m = mul(rot, &euler_matrix(order, angles));
                let new = euler_angles(order, &m);
                for (k, &(i, _)) in rots.iter().enumerate() {
                    row[i] = new[k];
                }
            }
        }
    }
    out
}

/// Scales every length (offsets, end sites, position channels) by `s`: a change of units.
pub fn scale(bvh: &Bvh, s: f64) -> Bvh {
    let mut out = bvh.clone();
    for (ji, j) in bvh.joints.iter().enumerate() {
        out.joints[ji].offset = j.offset.map(|v| v * s);
        out.joints[ji].end_site = j.end_site.map(|e| e.map(|v| v * s));
        for (k, &c) in j.channels.iter().enumerate() {
            if position_axis(c).is_some() {
                let i = j.first_channel + k;
                for f in 0..bvh.frame_count() {
                    out.motion[f * bvh.channel_count + i] *= s;
                }
            }
        }
    }
    out
}

/// Resamples to `fps` frames per second by linear interpolation of the channels (rotation
/// channels unwrapped first, so no interpolation crosses a ±180° wrap).
pub fn resample(bvh: &Bvh, fps: f64) -> Bvh {
    let cc = bvh.channel_count;
    let n = bvh.frame_count();
    let mut motion = bvh.motion.clone();
    for (ji, _) in bvh.joints.iter().enumerate() {
        for (i, _) in rotation_channels(bvh, ji) {
            for f in 1..n {
                let prev = motion[(f - 1) * cc + i];
                let v = &mut motion[f * cc + i];
                *v -= 360.0 * ((*v - prev) / 360.0).round();
            }
        }
    }
    let seconds = (n - 1) as f64 * bvh.frame_time;
    let frames = (seconds * fps).floor() as usize + 1;
    let mut out = Vec::with_capacity(frames * cc);
    for g in 0..frames {
        let t = g as f64 / fps / bvh.frame_time;
        let a = (t.floor() as usize).min(n - 1);
        let b = (a + 1).min(n - 1);
        let u = t - a as f64;
        for c in 0..cc {
            out.push(motion[a * cc + c] * (1.0 - u) + motion[b * cc + c] * u);
        }
    }
    Bvh {
        joints: bvh.joints.clone(),
        frame_time: 1.0 / fps,
        channel_count: cc,
        motion: out,
    }
}

/// Keeps frames `start..start + frames`.
pub fn trim(bvh: &Bvh, start: usize, frames: usize) -> Bvh {
    let cc = bvh.channel_count;
    let end = (start + frames).min(bvh.frame_count());
    Bvh {
        motion: bvh.motion[start * cc..end * cc].to_vec(),
        ..bvh.clone()
    }
}

/// Re-encodes every joint's rotation channels in `order` (axes 0..3), angles recomputed; every
/// second frame's angles are wrapped into (180°, 360°] where they are negative.
pub fn reorder(bvh: &Bvh, order: [usize; 3]) -> Bvh {
    let mut out = bvh.clone();
    let cc = bvh.channel_count;
    let axis_channel = [Channel::Xrotation, Channel::Yrotation, Channel::Zrotation];
    for ji in 0..bvh.joints.len() {
        let rots = rotation_channels(bvh, ji);
        if rots.len() != 3 {
            continue;
        }
        let old: [usize; 3] = [rots[0].1, rots[1].1, rots[2].1];
        // The rotation channels keep their slots; only their axes and values change.
        let first = bvh.joints[ji].first_channel;
        for (k, &(i, _)) in rots.iter().enumerate() {
            out.joints[ji].channels[i - first] = axis_channel[order[k]];
        }
        for f in 0..bvh.frame_count() {
            let row = &mut out.motion[f * cc..(f + 1) * cc];
            let m = euler_matrix(old, [row[rots[0].0], row[rots[1].0], row[rots[2].0]]);
            let new = euler_angles(order, &m);
            for (k, &(i, _)) in rots.iter().enumerate() {
                let v = new[k];
                row[i] = if f % 2 == 1 && v < 0.0 { v + 360.0 } else { v };
            }
        }
    }
    out
}

/// Removes the joints whose name satisfies `drop` (leaves: their parent gets an end site where
/// they were), and their channels.
pub fn remove_joints(bvh: &Bvh, drop: impl Fn(&str) -> bool) -> Bvh {
    let gone: Vec<bool> = bvh.joints.iter().map(|j| drop(&j.name)).collect();
    let mut joints = Vec::new();
    let mut new_index = vec![usize::MAX; bvh.joints.len()];
    let mut keep_channels = Vec::new();
    let mut first = 0;
    for (i, j) in bvh.joints.iter().enumerate() {
        if gone[i] {
            if let Some(p) = j.parent {
                let np = new_index[p];
                if np != usize::MAX {
                    let parent: &mut motion_signatures::bvh::Joint = &mut joints[np];
                    parent.end_site = Some(j.offset);
                }
            }
            continue;
        }
        let mut nj = j.clone();
        nj.parent = j.parent.map(|p| new_index[p]);
        nj.first_channel = first;
        first += j.channels.len();
        keep_channels.extend(j.first_channel..j.first_channel + j.channels.len());
        new_index[i] = joints.len();
        joints.push(nj);
    }
    let cc = bvh.channel_count;
    let mut motion = Vec::with_capacity(bvh.frame_count() * keep_channels.len());
    for f in 0..bvh.frame_count() {
        motion.extend(keep_channels.iter().map(|&c| bvh.motion[f * cc + c]));
    }
    Bvh {
        joints,
        frame_time: bvh.frame_time,
        channel_count: keep_channels.len(),
        motion,
    }
}

/// Swaps the performer's sides: mirrors through the X = 0 plane (X of offsets and positions
/// negated, rotations about Y and Z reversed) and renames left joints right and back.
pub fn mirror(bvh: &Bvh) -> Bvh {
    let mut out = bvh.clone();
    let cc = bvh.channel_count;
    for (ji, j) in bvh.joints.iter().enumerate() {
        let nj = &mut out.joints[ji];
        nj.offset[0] = -j.offset[0];
        if let Some(e) = &mut nj.end_site {
            e[0] = -e[0];
        }
        nj.name = swap_side(&j.name);
        for (k, &c) in j.channels.iter().enumerate() {
            let negate = matches!(
                c,
                Channel::Xposition | Channel::Yrotation | Channel::Zrotation
            );
            if negate {
                let i = j.first_channel + k;
                for f in 0..bvh.frame_count() {
                    out.motion[f * cc + i] = -out.motion[f * cc + i];
                }
            }
        }
    }
    out
}

fn swap_side(name: &str) -> String {
    let tmp = name
        .replace("_L", "\u{1}")
        .replace("_R", "_L")
        .replace('\u{1}', "_R");
    tmp.replace("Left", "\u{1}")
        .replace("Right", "Left")
        .replace('\u{1}', "Right")
}

/// Renames every joint with `rename` (the old name in, the new out).
pub fn rename(bvh: &Bvh, rename: impl Fn(&str) -> String) -> Bvh {
    let mut out = bvh.clone();
    for j in &mut out.joints {
        j.name = rename(&j.name);
    }
    out
}

/// A Bandai joint name in another rig's naming convention, `style` 0 to 3: Mixamo
/// (`mixamorig:LeftUpLeg`), 3ds Max Biped, mocapbank, CMU ASF.
pub fn convention(name: &str, style: usize) -> String {
    let (base, side) = match name.strip_suffix("_L") {
        Some(b) => (b, "L"),
        None => match name.strip_suffix("_R") {
            Some(b) => (b, "R"),
            None => (name, ""),
        },
    };
    let long = if side == "L" { "Left" } else { "Right" };
    let short = if side == "L" { "l" } else { "r" };
    // Mixamo, Biped, mocapbank, CMU ASF.
    let table: [(&str, [&str; 4]); 13] = [
        ("joint_Root", ["Reference", "Bip01", "Root", "root"]),
        ("Hips", ["Hips", "Pelvis", "Hips", "lowerback"]),
        ("Spine", ["Spine", "Spine", "Chest", "upperback"]),
        ("Chest", ["Spine1", "Spine1", "Chest2", "thorax"]),
        ("Neck", ["Neck", "Neck", "Neck", "lowerneck"]),
        ("Head", ["Head", "Head", "Head", "head"]),
        ("Shoulder", ["Shoulder", "Clavicle", "Collar", "clavicle"]),
        ("UpperArm", ["Arm", "UpperArm", "Shoulder", "humerus"]),
        ("LowerArm", ["ForeArm", "Forearm", "Elbow", "radius"]),
        ("Hand", ["Hand", "Hand", "Wrist", "hand"]),
        ("UpperLeg", ["UpLeg", "Thigh", "Hip", "femur"]),
        ("LowerLeg", ["Leg", "Calf", "Knee", "tibia"]),
        ("Foot", ["Foot", "Foot", "Ankle", "foot"]),
    ];
    let toe = ["ToeBase", "Toe0", "Toe", "toes"];
    let part = table
        .iter()
        .find(|(b, _)| *b == base)
        .map(|(_, names)| names[style])
        .unwrap_or(if base == "Toes" { toe[style] } else { base });
    match (style, side) {
        (0, "") => format!("mixamorig:{part}"),
        (0, _) => format!("mixamorig:{long}{part}"),
        (1, "") if base == "joint_Root" => part.to_string(),
        (1, "") => format!("Bip01 {part}"),
        (1, _) => format!("Bip01 {side} {part}"),
        (2, "") => part.to_string(),
        (2, _) => format!("{long}{part}"),
        (_, "") => part.to_string(),
        (_, _) => format!("{short}{part}"),
    }
}
