//! Forward kinematics: channel values to world joint positions.
//!
//! World position of joint `j` with parent `p`: `pos[j] = pos[p] + R[p] · t[j]`, world rotation
//! `R[j] = R[p] · L[j]`, where `t[j]` is the OFFSET with position channels replacing their
//! components and `L[j]` is the product of the joint's rotation channels in file order
//! (intrinsic composition). Roots use the identity as parent rotation and the origin as parent
//! position. Rotation matrices act on column vectors.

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
    ///
    /// Panics when `f` or `j` is out of range.
    pub fn at(&self, f: usize, j: usize) -> [f64; 3] {
        self.data[f * self.joints + j]
    }

    /// Returns all joint positions of frame `f`.
    ///
    /// Panics when `f` is out of range.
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

/// Returns `(sin, cos)` of an angle in degrees, within about one ulp of the exact values and
/// exact at multiples of 90° (where `to_radians().sin_cos()` leaves e.g. cos 90° = 6e-17).
///
/// The angle is reduced in degrees, which is exact: `r = d − 90·q` with `q` the nearest integer
/// to `d / 90` (`|r| ≤ 45`, no rounding since `90·q` and `d` share their units in the last
/// place). `r` in radians then goes through fdlibm's `__kernel_sin`/`__kernel_cos` polynomials
/// (minimax on [−π/4, π/4], Sun Microsystems 1993, freely distributable), and `q mod 4` picks
/// the quadrant. Several times faster than libm's general `sin_cos`, natively and in wasm.
#[inline]
pub(crate) fn sin_cos_degrees(d: f64) -> (f64, f64) {
    // Adding and subtracting 1.5·2^52 rounds to the nearest integer (for |x| < 2^51).
    const ROUND: f64 = 6_755_399_441_055_744.0;
    // Huge angles first lose whole turns (`%` is exact); NaN and infinities stay NaN.
    let d = if d.abs() >= 1e12 { d % 360.0 } else { d };
    let q = (d * (1.0 / 90.0) + ROUND) - ROUND;
    let x = (d - q * 90.0).to_radians();
    let z = x * x;
    let sin = {
        // fdlibm's coefficients (bit patterns 0xBFC5555555555549 ... in k_sin.c / k_cos.c).
        const S1: f64 = -1.666_666_666_666_663_2e-1;
        const S2: f64 = 8.333_333_333_322_49e-3;
        const S3: f64 = -1.984_126_982_985_795e-4;
        const S4: f64 = 2.755_731_370_707_006_8e-6;
        const S5: f64 = -2.505_076_025_340_686_3e-8;
        const S6: f64 = 1.589_690_995_211_55e-10;
        let r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
        x + z * x * (S1 + z * r)
    };
    let cos = {
        const C1: f64 = 4.166_666_666_666_66e-2;
        const C2: f64 = -1.388_888_888_887_411e-3;
        const C3: f64 = 2.480_158_728_947_673e-5;
        const C4: f64 = -2.755_731_435_139_066_3e-7;
        const C5: f64 = 2.087_572_321_298_175e-9;
        const C6: f64 = -1.135_964_755_778_819_5e-11;
        let r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
        let hz = 0.5 * z;
        let w = 1.0 - hz;
        w + (((1.0 - w) - hz) + z * r)
    };
    // Quadrant k = q mod 4 gives (sin, cos), (cos, −sin), (−sin, −cos), (−cos, sin): swap for odd
    // k, negate the sine for k = 2, 3 and the cosine for k = 1, 2. Done with bit masks, because
    // angles in motion data change quadrant unpredictably.
    let k = (q as i64 as u64) & 3;
    let swap = 0u64.wrapping_sub(k & 1);
    let (sb, cb) = (sin.to_bits(), cos.to_bits());
    let s_out = (sb & !swap) | (cb & swap);
    let c_out = (cb & !swap) | (sb & swap);
    (
        f64::from_bits(s_out ^ ((k & 2) << 62)),
        f64::from_bits(c_out ^ (((k + 1) & 2) << 62)),
    )
}

/// Returns the rotation by `degrees` about axis 0 (X), 1 (Y) or 2 (Z).
// One of the crate's shared rotation helpers (API.md); no module uses it yet.
#[allow(dead_code)]
pub(crate) fn axis_rotation(axis: usize, degrees: f64) -> Mat3 {
    let (s, c) = sin_cos_degrees(degrees);
    match axis {
        0 => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
    }
}

/// Returns the two columns a right-multiplied rotation about `axis` changes, in the order
/// `rotate_columns` takes them: X turns (Y, Z), Y turns (Z, X), Z turns (X, Y).
fn turned_columns(axis: usize) -> (usize, usize) {
    match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    }
}

/// Multiplies `m` on the right by the rotation of `degrees` about the axis that turns columns
/// `(a, b)` (see [`turned_columns`]), in place: the columns become `(c·a + s·b, c·b − s·a)`.
///
/// Equal to `mul(m, &axis_rotation(axis, degrees))`, but only the two affected columns change.
#[inline]
fn rotate_columns(m: &mut Mat3, (a, b): (usize, usize), degrees: f64) {
    let (s, c) = sin_cos_degrees(degrees);
    for row in m.iter_mut() {
        let (x, y) = (row[a % 3], row[b % 3]);
        row[a % 3] = c * x + s * y;
        row[b % 3] = c * y - s * x;
    }
}

/// Returns joint `j`'s local translation and rotation in one frame row.
///
/// Channels whose index falls outside `row` are ignored.
pub(crate) fn local_transform(bvh: &Bvh, j: usize, row: &[f64]) -> ([f64; 3], Mat3) {
    let joint = &bvh.joints[j];
    let mut t = joint.offset;
    let mut r = IDENTITY;
    for (k, ch) in joint.channels.iter().enumerate() {
        let Some(&v) = row.get(joint.first_channel + k) else {
            continue;
        };
        if ch.is_position() {
            t[ch.axis()] = v;
        } else {
            rotate_columns(&mut r, turned_columns(ch.axis()), v);
        }
    }
    (t, r)
}

/// One channel's job in a frame: which axis (for a rotation, the columns it turns), and where
/// its value sits in the row.
#[derive(Clone, Copy)]
struct Op {
    axis: usize,
    columns: (usize, usize),
    index: usize,
}

/// What forward kinematics needs of one joint, worked out once per file.
struct JointPlan {
    /// Parent index, always below this joint's own.
    parent: Option<usize>,
    offset: [f64; 3],
    /// Ranges into the shared position and rotation op lists.
    positions: std::ops::Range<usize>,
    rotations: std::ops::Range<usize>,
    /// Only joints with children need their world rotation.
    needs_rotation: bool,
}

/// Precomputed per-joint channel plans for a [`Bvh`].
struct Plan {
    joints: Vec<JointPlan>,
    position_ops: Vec<Op>,
    rotation_ops: Vec<Op>,
}

impl Plan {
    /// Builds the plan. A parent index that does not come before its child is treated as no
    /// parent, and channels outside the frame row are ignored, so a hand-built inconsistent
    /// [`Bvh`] cannot make forward kinematics panic (parsed files never have either).
    fn new(bvh: &Bvh) -> Plan {
        let n = bvh.joints.len();
        let mut has_children = vec![false; n];
        let parents: Vec<Option<usize>> = bvh
            .joints
            .iter()
            .enumerate()
            .map(|(j, joint)| joint.parent.filter(|&p| p < j))
            .collect();
        for p in parents.iter().flatten() {
            has_children[*p] = true;
        }
        let mut plan = Plan {
            joints: Vec::with_capacity(n),
            position_ops: Vec::new(),
            rotation_ops: Vec::new(),
        };
        for (j, joint) in bvh.joints.iter().enumerate() {
            let p0 = plan.position_ops.len();
            let r0 = plan.rotation_ops.len();
            for (k, ch) in joint.channels.iter().enumerate() {
                let index = joint.first_channel.saturating_add(k);
                if index >= bvh.channel_count {
                    continue;
                }
                let op = Op {
                    axis: ch.axis(),
                    columns: turned_columns(ch.axis()),
                    index,
                };
                if ch.is_position() {
                    plan.position_ops.push(op);
                } else if has_children[j] {
                    plan.rotation_ops.push(op);
                }
            }
            plan.joints.push(JointPlan {
                parent: parents[j],
                offset: joint.offset,
                positions: p0..plan.position_ops.len(),
                rotations: r0..plan.rotation_ops.len(),
                needs_rotation: has_children[j],
            });
        }
        plan
    }
}

pub(crate) fn world_positions(bvh: &Bvh) -> Positions {
    let n = bvh.joints.len();
    let frames = bvh.frame_count();
    let plan = Plan::new(bvh);
    let mut data = vec![[0.0; 3]; frames * n];
    let mut rot = vec![IDENTITY; n];
    if n == 0 || bvh.channel_count == 0 {
        return Positions {
            frames,
            joints: n,
            data,
        };
    }
    for (row, out) in bvh
        .motion
        .chunks_exact(bvh.channel_count)
        .zip(data.chunks_exact_mut(n))
    {
        for (j, jp) in plan.joints.iter().enumerate() {
            let mut t = jp.offset;
            for op in &plan.position_ops[jp.positions.clone()] {
                t[op.axis] = row[op.index];
            }
            let (base, mut m) = match jp.parent {
                Some(p) => (out[p], rot[p]),
                None => ([0.0; 3], IDENTITY),
            };
            let d = apply(&m, t);
            out[j] = [base[0] + d[0], base[1] + d[1], base[2] + d[2]];
            if jp.needs_rotation {
                for op in &plan.rotation_ops[jp.rotations.clone()] {
                    let v = row[op.index];
                    if v != 0.0 {
                        rotate_columns(&mut m, op.columns, v);
                    }
                }
                rot[j] = m;
            }
        }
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
    // Only earlier joints count as parents, so a hand-built cycle cannot loop forever.
    while let Some(p) = bvh.joints[at].parent.filter(|&p| p < at) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Compares with libm: on [−45°, 45°] both start from the same radians, so they agree to
    /// about one ulp; wider angles are compared after libm gets the exactly reduced angle
    /// (`d % 360` is exact), whose radians it rounds once more.
    #[test]
    fn sin_cos_degrees_matches_libm() {
        let worst = |ds: &mut dyn Iterator<Item = f64>, reduce: bool| {
            let mut worst: f64 = 0.0;
            for d in ds {
                let (s, c) = sin_cos_degrees(d);
                let r = if reduce { d % 360.0 } else { d };
                let (rs, rc) = r.to_radians().sin_cos();
                worst = worst.max((s - rs).abs()).max((c - rc).abs());
                assert!((s * s + c * c - 1.0).abs() < 4e-16, "{d}");
            }
            worst
        };
        let near = worst(
            &mut (-450_000..=450_000).map(|i| f64::from(i) * 1e-4),
            false,
        );
        assert!(near < 2.3e-16, "worst difference {near:e} within ±45°");
        let mut wide = (-400_000..=400_000)
            .map(|i| f64::from(i) * 0.001_7)
            .chain((0..600).map(|k| 10f64.powi(k - 300)))
            .chain((0..600).map(|k| -(10f64.powi(k - 300))))
            .chain([
                0.0,
                -0.0,
                44.999_999,
                45.0,
                45.000_001,
                1e6 + 0.123,
                -7.5e9,
                1e300,
            ]);
        let far = worst(&mut wide, true);
        assert!(far < 1e-15, "worst difference {far:e}");
        for q in -12i32..=12 {
            let (s, c) = sin_cos_degrees(f64::from(q) * 90.0);
            let want = [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0)][q.rem_euclid(4) as usize];
            assert_eq!((s + 0.0, c + 0.0), (want.0 + 0.0, want.1 + 0.0), "{q}");
        }
        assert!(sin_cos_degrees(f64::NAN).0.is_nan());
        assert!(sin_cos_degrees(f64::INFINITY).1.is_nan());
    }

    #[test]
    fn rotate_columns_equals_full_product() {
        let mut m = mul(&axis_rotation(0, 31.0), &axis_rotation(1, -47.0));
        for axis in 0..3 {
            let full = mul(&m, &axis_rotation(axis, 23.5));
            rotate_columns(&mut m, turned_columns(axis), 23.5);
            for r in 0..3 {
                for c in 0..3 {
                    assert!((m[r][c] - full[r][c]).abs() < 1e-15, "axis {axis}");
                }
            }
        }
    }
}
