//! The rigid parts of the canonical skeleton: the two joints that carry three bones each.

use crate::cycle::vec3::{cross, dot, normalize, scale, sub, V3};
use crate::skeleton::{Canonical, JOINT_COUNT};

/// A row-major 3×3 matrix.
pub(crate) type Mat3 = [[f64; 3]; 3];

/// The branch joints `(joint, up child, left child, right child)`: the pelvis (spine, hips) and the
/// chest (neck, collars). Their three bones hang together rigidly in a real skeleton.
pub(crate) const BRANCHES: [(Canonical, Canonical, Canonical, Canonical); 2] = [
    (
        Canonical::Pelvis,
        Canonical::Spine,
        Canonical::LeftHip,
        Canonical::RightHip,
    ),
    (
        Canonical::Chest,
        Canonical::Neck,
        Canonical::LeftCollar,
        Canonical::RightCollar,
    ),
];

/// Returns the orientation of a branch joint from one frame's positions: columns X (across, towards
/// the left child), Y (along the up child), Z = X × Y (forward).
pub(crate) fn branch_frame(
    p: &[V3],
    (joint, up, left, right): (Canonical, Canonical, Canonical, Canonical),
) -> Mat3 {
    let y = normalize(sub(p[up.index()], p[joint.index()])).unwrap_or([0.0, 1.0, 0.0]);
    let across = sub(p[left.index()], p[right.index()]);
    let x = normalize(sub(across, scale(y, dot(across, y))))
        .or_else(|| normalize(cross(y, [0.0, 0.0, 1.0])))
        .unwrap_or([1.0, 0.0, 0.0]);
    let z = cross(x, y);
    [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
}

/// Returns the mean direction (unit, in the branch frame) of each branch's left and right bone over
/// the frames of `poses` (frame-major, `JOINT_COUNT` per frame).
pub(crate) fn branch_directions(poses: &[V3]) -> Vec<(Canonical, V3)> {
    let frames = poses.len() / JOINT_COUNT;
    let mut out = Vec::with_capacity(4);
    for branch in BRANCHES {
        let (joint, _, left, right) = branch;
        let mut sums = [[0.0; 3]; 2];
        for f in 0..frames {
            let p = &poses[f * JOINT_COUNT..(f + 1) * JOINT_COUNT];
            let r = transpose(&branch_frame(p, branch));
            for (sum, child) in sums.iter_mut().zip([left, right]) {
                let d = normalize(sub(p[child.index()], p[joint.index()])).unwrap_or([0.0; 3]);
                let local = apply(&r, d);
                *sum = [sum[0] + local[0], sum[1] + local[1], sum[2] + local[2]];
            }
        }
        for (sum, child) in sums.iter().zip([left, right]) {
            let fallback = if child == left {
                [1.0, 0.0, 0.0]
            } else {
                [-1.0, 0.0, 0.0]
            };
            out.push((child, normalize(*sum).unwrap_or(fallback)));
        }
    }
    out
}

pub(crate) fn transpose(m: &Mat3) -> Mat3 {
    let mut t = [[0.0; 3]; 3];
    for (r, row) in m.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            t[c][r] = *v;
        }
    }
    t
}

pub(crate) fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for (r, row) in m.iter_mut().enumerate() {
        for (c, cell) in row.iter_mut().enumerate() {
            *cell = (0..3).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    m
}

pub(crate) fn apply(m: &Mat3, v: V3) -> V3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}
