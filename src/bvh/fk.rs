//! Forward kinematics: channel values to world joint positions.

use super::Bvh;

/// World positions of every joint in every frame, in file units and file axes.
#[derive(Clone, Debug, PartialEq)]
pub struct Positions {
    /// Number of frames.
    pub frames: usize,
    /// Number of joints (as in [`Bvh::joints`]).
    pub joints: usize,
    /// Frame-major positions: joint `j` of frame `f` is `data[f * joints + j]`.
    pub data: Vec<[f64; 3]>,
}

impl Positions {
    /// Returns the position of joint `j` in frame `f`.
    pub fn at(&self, f: usize, j: usize) -> [f64; 3] {
        self.data[f * self.joints + j]
    }

    /// Returns all joint positions of frame `f`.
    pub fn frame(&self, f: usize) -> &[[f64; 3]] {
        &self.data[f * self.joints..(f + 1) * self.joints]
    }
}

/// A row-major 3×3 rotation matrix.
pub(crate) type Mat3 = [[f64; 3]; 3];

pub(crate) const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub(crate) fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for (r, row) in m.iter_mut().enumerate() {
        for (c, cell) in row.iter_mut().enumerate() {
            *cell = a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c];
        }
    }
    m
}

pub(crate) fn apply(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// Returns the rotation by `degrees` about axis 0 (X), 1 (Y) or 2 (Z).
pub(crate) fn axis_rotation(axis: usize, degrees: f64) -> Mat3 {
    let (s, c) = degrees.to_radians().sin_cos();
    match axis {
        0 => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
    }
}

/// Returns joint `j`'s local translation and rotation in one frame row.
pub(crate) fn local_transform(bvh: &Bvh, j: usize, row: &[f64]) -> ([f64; 3], Mat3) {
    let joint = &bvh.joints[j];
    let mut t = joint.offset;
    let mut r = IDENTITY;
    for (k, ch) in joint.channels.iter().enumerate() {
        let v = row[joint.first_channel + k];
        if ch.is_position() {
            t[ch.axis()] = v;
        } else {
            r = mul(&r, &axis_rotation(ch.axis(), v));
        }
    }
    (t, r)
}

pub(crate) fn world_positions(bvh: &Bvh) -> Positions {
    let n = bvh.joints.len();
    let frames = bvh.frame_count();
    let mut data = Vec::with_capacity(frames * n);
    let mut rot = vec![IDENTITY; n];
    let mut pos = vec![[0.0; 3]; n];
    for f in 0..frames {
        let row = bvh.frame(f);
        for j in 0..n {
            let (t, r) = local_transform(bvh, j, row);
            match bvh.joints[j].parent {
                Some(p) => {
                    let d = apply(&rot[p], t);
                    pos[j] = [pos[p][0] + d[0], pos[p][1] + d[1], pos[p][2] + d[2]];
                    rot[j] = mul(&rot[p], &r);
                }
                None => {
                    pos[j] = t;
                    rot[j] = r;
                }
            }
        }
        data.extend_from_slice(&pos);
    }
    Positions {
        frames,
        joints: n,
        data,
    }
}

/// Returns the world position of joint `j`'s End Site in one frame row (`None` without an End Site).
///
/// Composes the transforms of `j`'s ancestors only, so it costs the joint's depth, not the rig size.
pub(crate) fn end_site_world(bvh: &Bvh, j: usize, row: &[f64]) -> Option<[f64; 3]> {
    let tip = bvh.joints.get(j)?.end_site?;
    let mut chain = vec![j];
    let mut at = j;
    while let Some(p) = bvh.joints[at].parent {
        chain.push(p);
        at = p;
    }
    let mut pos = [0.0; 3];
    let mut rot = IDENTITY;
    for &k in chain.iter().rev() {
        let (t, r) = local_transform(bvh, k, row);
        let d = apply(&rot, t);
        pos = [pos[0] + d[0], pos[1] + d[1], pos[2] + d[2]];
        rot = mul(&rot, &r);
    }
    let d = apply(&rot, tip);
    Some([pos[0] + d[0], pos[1] + d[1], pos[2] + d[2]])
}
