//! The heading-aligned, root-on-ground frame: body scale, ground level, facing, local poses and
//! root velocity per frame.

use super::vec3::{dist, quantile, sub, yaw_unapply, V3};
use crate::skeleton::{Canonical, Motion, JOINT_COUNT};

/// Returns the median leg length (hip → knee → ankle, mean of both legs) in cm.
pub(crate) fn leg_length(motion: &Motion) -> f64 {
    use Canonical::*;
    let per_frame: Vec<f64> = (0..motion.frames)
        .map(|f| {
            let leg = |h, k, a| {
                dist(motion.at(f, h), motion.at(f, k)) + dist(motion.at(f, k), motion.at(f, a))
            };
            0.5 * (leg(LeftHip, LeftKnee, LeftAnkle) + leg(RightHip, RightKnee, RightAnkle))
        })
        .collect();
    quantile(&per_frame, 0.5).unwrap_or(0.0)
}

/// Returns the ground height: the lowest of the four foot joints' floor levels (5 % quantiles).
pub(crate) fn ground(motion: &Motion) -> f64 {
    use Canonical::*;
    [LeftAnkle, LeftToe, RightAnkle, RightToe]
        .iter()
        .filter_map(|&j| {
            let h: Vec<f64> = (0..motion.frames).map(|f| motion.at(f, j)[1]).collect();
            quantile(&h, 0.05)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Returns the per-frame facing yaw (radians, unwrapped, Gaussian-smoothed with `sigma_frames`).
///
/// Facing is perpendicular to the sum of the horizontal unit "across" vectors right hip → left hip and
/// right shoulder → left shoulder (hips and shoulders counter-rotate in gait, so their sum is steadier
/// than either). Yaw 0 faces +Z; see [`super::vec3::yaw_apply`].
pub(crate) fn heading(motion: &Motion, sigma_frames: f64) -> Vec<f64> {
    use Canonical::*;
    let horizontal_unit = |v: V3| {
        let n = v[0].hypot(v[2]);
        if n > 1e-9 {
            [v[0] / n, v[2] / n]
        } else {
            [0.0, 0.0]
        }
    };
    let mut raw = Vec::with_capacity(motion.frames);
    let mut last = 0.0;
    for f in 0..motion.frames {
        let hips = horizontal_unit(sub(motion.at(f, LeftHip), motion.at(f, RightHip)));
        let shoulders =
            horizontal_unit(sub(motion.at(f, LeftShoulder), motion.at(f, RightShoulder)));
        let (ax, az) = (hips[0] + shoulders[0], hips[1] + shoulders[1]);
        // forward = across × up = (−az, 0, ax).
        let yaw = if ax.hypot(az) > 1e-6 {
            (-az).atan2(ax)
        } else {
            last
        };
        last = yaw;
        raw.push(yaw);
    }
    unwrap(&mut raw);
    smooth(&raw, sigma_frames)
}

/// Removes 2π jumps between consecutive angles.
pub(crate) fn unwrap(angles: &mut [f64]) {
    use std::f64::consts::{PI, TAU};
    for i in 1..angles.len() {
        let d = angles[i] - angles[i - 1];
        angles[i] -= TAU * ((d + PI) / TAU).floor();
    }
}

/// Gaussian smoothing with a kernel truncated at 3σ and renormalised at the clip ends.
fn smooth(x: &[f64], sigma: f64) -> Vec<f64> {
    if sigma < 0.5 {
        return x.to_vec();
    }
    // Capped at the clip length: a wider kernel adds nothing (and a tiny frame time must not
    // allocate by its claimed width).
    let radius = (3.0 * sigma).ceil().min(x.len() as f64) as isize;
    let weights: Vec<f64> = (-radius..=radius)
        .map(|k| (-0.5 * (k as f64 / sigma).powi(2)).exp())
        .collect();
    let n = x.len() as isize;
    (0..n)
        .map(|i| {
            let (mut sum, mut weight) = (0.0, 0.0);
            for (k, w) in (-radius..=radius).zip(&weights) {
                let j = i + k;
                if (0..n).contains(&j) {
                    sum += w * x[j as usize];
                    weight += w;
                }
            }
            sum / weight
        })
        .collect()
}

/// Returns every frame's joints in its heading frame (x left, y up above `ground`, z forward), with the
/// pelvis horizontally at the origin: frame-major, `JOINT_COUNT` per frame.
pub(crate) fn local_poses(motion: &Motion, yaw: &[f64], ground: f64) -> Vec<V3> {
    let mut out = Vec::with_capacity(motion.frames * JOINT_COUNT);
    for (f, &yaw) in yaw.iter().enumerate().take(motion.frames) {
        let pelvis = motion.at(f, Canonical::Pelvis);
        let origin = [pelvis[0], ground, pelvis[2]];
        // yaw_unapply with the sine and cosine taken once per frame.
        let (s, c) = yaw.sin_cos();
        out.extend(motion.frame(f).iter().map(|&p| {
            let d = sub(p, origin);
            [d[0] * c - d[2] * s, d[1], d[0] * s + d[2] * c]
        }));
    }
    out
}

/// Returns per-frame root velocity in the heading frame: `[forward, left, up]` cm/s and yaw rate rad/s
/// (central differences, one-sided at the ends).
pub(crate) fn root_velocity(motion: &Motion, yaw: &[f64]) -> Vec<[f64; 4]> {
    let n = motion.frames;
    (0..n)
        .map(|f| {
            let a = f.saturating_sub(1);
            let b = (f + 1).min(n - 1);
            let dt = (b - a).max(1) as f64 * motion.frame_time;
            let d = sub(
                motion.at(b, Canonical::Pelvis),
                motion.at(a, Canonical::Pelvis),
            );
            let mid = 0.5 * (yaw[a] + yaw[b]);
            let l = yaw_unapply(mid, d);
            [l[2] / dt, l[0] / dt, l[1] / dt, (yaw[b] - yaw[a]) / dt]
        })
        .collect()
}
