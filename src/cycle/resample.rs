//! Phase resampling of one cycle to a fixed number of samples.

use super::vec3::{add, dist, norm, normalize, scale, sub, V3};
use super::CyclePose;
use crate::skeleton::{Canonical, JOINT_COUNT};

/// Interpolates a per-frame signal of `width` values at fractional frame `t` (Catmull-Rom).
/// Frames outside the clip clamp to its ends.
fn interpolate(data: &[f64], width: usize, t: f64, out: &mut [f64]) {
    let frames = (data.len() / width.max(1)) as isize;
    let i = t.floor();
    let u = t - i;
    let i = i as isize;
    let at = |k: isize| (i + k).clamp(0, frames - 1) as usize * width;
    let (a, b, c, d) = (at(-1), at(0), at(1), at(2));
    // Catmull-Rom as weights of the four neighbours (they sum to 1).
    let (u2, u3) = (u * u, u * u * u);
    let w = [
        0.5 * (-u + 2.0 * u2 - u3),
        0.5 * (2.0 - 5.0 * u2 + 3.0 * u3),
        0.5 * (u + 4.0 * u2 - 3.0 * u3),
        0.5 * (u3 - u2),
    ];
    let rows = (
        &data[a..a + width],
        &data[b..b + width],
        &data[c..c + width],
        &data[d..d + width],
    );
    for ((((o, p0), p1), p2), p3) in out
        .iter_mut()
        .zip(rows.0)
        .zip(rows.1)
        .zip(rows.2)
        .zip(rows.3)
    {
        *o = w[0] * p0 + w[1] * p1 + w[2] * p2 + w[3] * p3;
    }
}

/// Returns how far the pose at `t1` is from the pose at `t0`: the mean over the paper's 19 markers of
/// the distance in the heading frame, cm. Small for a span that is one period of a repeating motion.
pub(crate) fn pose_gap(poses: &[V3], t0: f64, t1: f64) -> f64 {
    let flat: &[f64] = poses.as_flattened();
    let pw = JOINT_COUNT * 3;
    let (mut a, mut b) = (vec![0.0; pw], vec![0.0; pw]);
    interpolate(flat, pw, t0, &mut a);
    interpolate(flat, pw, t1, &mut b);
    Canonical::MARKERS_19
        .iter()
        .map(|j| {
            let i = j.index() * 3;
            dist([a[i], a[i + 1], a[i + 2]], [b[i], b[i + 1], b[i + 2]])
        })
        .sum::<f64>()
        / Canonical::MARKERS_19.len() as f64
}

/// The end-to-start mismatch of a cycle, per joint: for the pelvis its position, for every other
/// joint the direction (unit vector) of its bone.
struct Mismatch([V3; JOINT_COUNT]);

impl Mismatch {
    fn new(start: &[V3], end: &[V3]) -> Mismatch {
        let mut m = [[0.0; 3]; JOINT_COUNT];
        let pelvis = Canonical::Pelvis.index();
        m[pelvis] = sub(end[pelvis], start[pelvis]);
        for (child, parent) in bones() {
            let (c, p) = (child.index(), parent.index());
            m[c] = sub(unit(end[c], end[p]), unit(start[c], start[p]));
        }
        Mismatch(m)
    }

    /// Removes the fraction `phase` of the mismatch from one pose without stretching bones: the
    /// pelvis moves by `phase × mismatch` and every bone direction turns by the same fraction of its
    /// own mismatch, keeping the bone's length in this pose.
    fn remove(&self, pose: &[V3; JOINT_COUNT], phase: f64) -> [V3; JOINT_COUNT] {
        let mut o = *pose;
        let pelvis = Canonical::Pelvis.index();
        o[pelvis] = sub(pose[pelvis], scale(self.0[pelvis], phase));
        for (child, parent) in bones() {
            let (c, p) = (child.index(), parent.index());
            let bone = sub(pose[c], pose[p]);
            let len = norm(bone);
            o[c] = match normalize(sub(
                scale(bone, 1.0 / len.max(1e-12)),
                scale(self.0[c], phase),
            )) {
                Some(d) if len > 1e-12 => add(o[p], scale(d, len)),
                _ => add(o[p], bone),
            };
        }
        o
    }
}

/// Returns every canonical `(child, parent)` pair, parents before children.
fn bones() -> impl Iterator<Item = (Canonical, Canonical)> {
    Canonical::ALL
        .iter()
        .filter_map(|&c| c.parent().map(|p| (c, p)))
}

fn unit(a: V3, b: V3) -> V3 {
    normalize(sub(a, b)).unwrap_or([0.0; 3])
}

/// Resamples the span `t0..t1` (fractional frames) of per-frame local poses and root velocities to
/// `n` samples at phases `(shift + k / n) mod 1`, `k = 0..n` (the end itself is the next cycle's
/// first sample): `shift` 0 starts at `t0`; otherwise the span is read circularly from `shift`
/// through its end and on from its start, which the closing below makes seamless.
///
/// The residual between the signal at `t1` and at `t0` (a real cycle never closes exactly) is spread
/// linearly over the samples, so the cycle repeats without a jump: for poses on the pelvis height and
/// on each bone's direction (see [`Mismatch::remove`]), so bones keep their lengths; for velocities on the
/// values.
pub(crate) fn resample(
    poses: &[V3],
    velocity: &[[f64; 4]],
    t0: f64,
    t1: f64,
    shift: f64,
    n: usize,
    frame_time: f64,
) -> CyclePose {
    let flat_pose: &[f64] = poses.as_flattened();
    let flat_vel: &[f64] = velocity.as_flattened();
    let pw = JOINT_COUNT * 3;
    let mut pose_start = vec![0.0; pw];
    let mut pose_end = vec![0.0; pw];
    interpolate(flat_pose, pw, t0, &mut pose_start);
    interpolate(flat_pose, pw, t1, &mut pose_end);
    let mut vel_start = [0.0; 4];
    let mut vel_end = [0.0; 4];
    interpolate(flat_vel, 4, t0, &mut vel_start);
    interpolate(flat_vel, 4, t1, &mut vel_end);

    let mut out_poses = Vec::with_capacity(n * JOINT_COUNT);
    let mut out_vel = Vec::with_capacity(n);
    let mut buf = vec![0.0; pw];
    let as_joints =
        |flat: &[f64]| -> Vec<V3> { flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect() };
    let mismatch = Mismatch::new(&as_joints(&pose_start), &as_joints(&pose_end));
    let mut pose = [[0.0; 3]; JOINT_COUNT];
    for k in 0..n {
        let phase = (shift + k as f64 / n as f64).rem_euclid(1.0);
        let t = t0 + phase * (t1 - t0);
        interpolate(flat_pose, pw, t, &mut buf);
        for (j, p) in pose.iter_mut().enumerate() {
            *p = [buf[3 * j], buf[3 * j + 1], buf[3 * j + 2]];
        }
        out_poses.extend_from_slice(&mismatch.remove(&pose, phase));
        let mut v = [0.0; 4];
        interpolate(flat_vel, 4, t, &mut v);
        for c in 0..4 {
            v[c] -= phase * (vel_end[c] - vel_start[c]);
        }
        out_vel.push(v);
    }
    CyclePose {
        frames: n,
        poses: out_poses,
        root_velocity: out_vel,
        duration: (t1 - t0) * frame_time,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catmull_rom_reproduces_samples_and_lines() {
        let data: Vec<f64> = (0..6).map(|i| 2.0 * i as f64 + 1.0).collect();
        let mut out = [0.0];
        for t in [0.0, 1.0, 2.5, 3.25] {
            interpolate(&data, 1, t, &mut out);
            assert!((out[0] - (2.0 * t + 1.0)).abs() < 1e-12, "t = {t}");
        }
        interpolate(&data, 1, 5.0, &mut out);
        assert!((out[0] - 11.0).abs() < 1e-12);
    }
}
