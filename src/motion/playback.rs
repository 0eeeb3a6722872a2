//! From a cycle (feature vector) back to a looping world-space motion.

use super::rig::{apply, branch_directions, branch_frame, BRANCHES};
use super::{bones, Layout, MotionError, BONE_COUNT};
use crate::cycle::vec3::{add, dist, normalize, quantile, scale, sub, yaw_apply, V3};
use crate::cycle::CyclePose;
use crate::skeleton::{Canonical, JOINT_COUNT};
use serde::Serialize;

/// A playable cycle: world positions of every canonical joint per frame, looping seamlessly.
///
/// World frame: cm, Y up, ground at `y = 0`; the first frame faces +Z with the pelvis above the
/// origin. The root trajectory is re-integrated from the cycle's root velocity and yaw rate
/// (trapezoidal rule, periodic), so repeating the loop continues the walk: loop `l` is loop 0 turned
/// by `l × loop_yaw` about +Y and moved to where loop `l − 1` ended (see [`Playback::pose_at`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Playback {
    /// Seconds per frame: the cycle's duration divided by its sample count.
    pub frame_time: f64,
    /// Frames in one loop.
    pub frames: usize,
    /// Frame-major world positions of loop 0: joint `j` of frame `f` is `positions[f * 21 + j]`.
    pub positions: Vec<[f64; 3]>,
    /// Yaw turned over one loop, radians (positive towards the left).
    pub loop_yaw: f64,
    /// Horizontal root displacement over one loop, in loop 0's world frame, cm.
    pub loop_shift: [f64; 3],
    /// Largest deviation of any bone from its target length before restoration, cm (the target is
    /// the given bone lengths, or each bone's median over the cycle when none were given).
    pub bone_error_before: f64,
    /// The same after restoration, cm (equal to `bone_error_before` when no lengths were given).
    pub bone_error_after: f64,
}

impl Playback {
    /// Decodes a feature vector and builds its playback; with `bone_lengths` (cm, [`bones`] order:
    /// the person's own from [`super::ClipFeatures::bone_lengths`], or [`super::mean_bone_lengths`]
    /// for a fully synthetic one) every bone is set to its given length, root outwards, keeping its
    /// direction, and the hips and collars sit rigidly on pelvis and chest — a rigid skeleton, which
    /// [`super::BvhExport`] then reproduces exactly.
    pub fn from_features(
        layout: &Layout,
        features: &[f64],
        bone_lengths: Option<&[f64]>,
    ) -> Result<Playback, MotionError> {
        Playback::from_pose(&layout.decode(features)?, bone_lengths)
    }

    /// Builds the playback of a resampled cycle (see [`Playback::from_features`]).
    pub fn from_pose(
        pose: &CyclePose,
        bone_lengths: Option<&[f64]>,
    ) -> Result<Playback, MotionError> {
        let n = pose.frames;
        if n == 0 || pose.poses.len() != n * JOINT_COUNT || pose.root_velocity.len() != n {
            return Err(MotionError::Shape {
                what: "cycle pose",
                expected: n * JOINT_COUNT,
                found: pose.poses.len(),
            });
        }
        if pose.duration.is_nan() || pose.duration <= 0.0 {
            return Err(MotionError::BadDuration {
                seconds: pose.duration,
            });
        }
        let mut local = pose.poses.clone();
        let (before, after) = match bone_lengths {
            Some(lengths) => {
                let lengths = check_lengths(lengths)?;
                let before = bone_error(&local, &lengths);
                restore(&mut local, &lengths);
                (before, bone_error(&local, &lengths))
            }
            None => {
                let e = bone_error(&local, &median_lengths(&local));
                (e, e)
            }
        };
        let dt = pose.duration / n as f64;
        let v = &pose.root_velocity;
        let mut yaw = 0.0;
        let mut root = [0.0, 0.0, 0.0];
        let mut positions = Vec::with_capacity(n * JOINT_COUNT);
        for k in 0..n {
            let frame = &local[k * JOINT_COUNT..(k + 1) * JOINT_COUNT];
            positions.extend(frame.iter().map(|&p| add(yaw_apply(yaw, p), root)));
            let next = &v[(k + 1) % n];
            let step_yaw = 0.5 * (v[k][3] + next[3]) * dt;
            let mid = yaw + 0.5 * step_yaw;
            let forward = 0.5 * (v[k][0] + next[0]) * dt;
            let left = 0.5 * (v[k][1] + next[1]) * dt;
            root = add(root, yaw_apply(mid, [left, 0.0, forward]));
            yaw += step_yaw;
        }
        Ok(Playback {
            frame_time: dt,
            frames: n,
            positions,
            loop_yaw: yaw,
            loop_shift: root,
            bone_error_before: before,
            bone_error_after: after,
        })
    }

    /// Returns the position of canonical joint `j` in frame `f` of loop 0.
    pub fn at(&self, f: usize, j: Canonical) -> [f64; 3] {
        self.positions[f * JOINT_COUNT + j.index()]
    }

    /// Returns the joint positions of global frame `t` when the cycle is repeated: loop `t / frames`,
    /// frame `t % frames`, carried on along the re-integrated root trajectory.
    pub fn pose_at(&self, t: usize) -> Vec<[f64; 3]> {
        let (lp, f) = (t / self.frames.max(1), t % self.frames.max(1));
        let origin = self.loop_origin(lp);
        let yaw = lp as f64 * self.loop_yaw;
        self.positions[f * JOINT_COUNT..(f + 1) * JOINT_COUNT]
            .iter()
            .map(|&p| add(yaw_apply(yaw, p), origin))
            .collect()
    }

    /// Returns where loop `l` starts: `Σ_{i<l} R(i · loop_yaw) · loop_shift`, in closed form (a
    /// geometric series of turns; horizontal vectors as complex numbers `z + i x`).
    fn loop_origin(&self, l: usize) -> [f64; 3] {
        let (x, z) = (self.loop_shift[0], self.loop_shift[2]);
        let n = l as f64;
        let (s1, c1) = self.loop_yaw.sin_cos();
        let (sn, cn) = (n * self.loop_yaw).sin_cos();
        // (1 − e^{inΘ}) / (1 − e^{iΘ}), or n when the loop does not turn.
        let (den_re, den_im) = (1.0 - c1, -s1);
        let den = den_re * den_re + den_im * den_im;
        let (g_re, g_im) = if den < 1e-18 {
            (n, 0.0)
        } else {
            let (num_re, num_im) = (1.0 - cn, -sn);
            (
                (num_re * den_re + num_im * den_im) / den,
                (num_im * den_re - num_re * den_im) / den,
            )
        };
        // (z + i x) · g
        [x * g_re + z * g_im, 0.0, z * g_re - x * g_im]
    }

    /// Measures foot skating, cm/s: the mean horizontal toe speed weighted by closeness to the
    /// ground, `Σ v·w / Σ w` over frames and both toes with `w = clamp(2 − 2^(h/H), 0, 1)`, `h` the toe
    /// height above its lowest level in the cycle and `H` = 3 % of the leg length (the usual skating
    /// weight, with H relative to body size). Speeds are central differences across the loop seam.
    pub fn foot_skating(&self) -> f64 {
        let n = self.frames;
        let leg = self.leg_length();
        let (mut sum, mut weight) = (0.0, 0.0);
        for toe in [Canonical::LeftToe, Canonical::RightToe] {
            let heights: Vec<f64> = (0..n).map(|f| self.at(f, toe)[1]).collect();
            let floor = quantile(&heights, 0.0).unwrap_or(0.0);
            for (f, height) in heights.iter().enumerate() {
                let prev = self.pose_at(f + n - 1)[toe.index()];
                let next = self.pose_at(f + n + 1)[toe.index()];
                let speed = (next[0] - prev[0]).hypot(next[2] - prev[2]) / (2.0 * self.frame_time);
                let h = height - floor;
                let w = super::floor::stance_weight(h, leg);
                sum += speed * w;
                weight += w;
            }
        }
        if weight > 0.0 {
            sum / weight
        } else {
            0.0
        }
    }
}

pub(crate) fn check_lengths(lengths: &[f64]) -> Result<Vec<f64>, MotionError> {
    if lengths.len() != BONE_COUNT {
        return Err(MotionError::Shape {
            what: "bone lengths",
            expected: BONE_COUNT,
            found: lengths.len(),
        });
    }
    for (&l, (_, child)) in lengths.iter().zip(bones()) {
        if !(l.is_finite() && l > 0.0) {
            return Err(MotionError::BadBoneLength {
                bone: child.name(),
                value: l,
            });
        }
    }
    Ok(lengths.to_vec())
}

/// Returns each bone's median length over the frames of `poses`.
pub(crate) fn median_lengths(poses: &[V3]) -> Vec<f64> {
    let frames = poses.len() / JOINT_COUNT;
    bones()
        .iter()
        .map(|&(p, c)| {
            let l: Vec<f64> = (0..frames)
                .map(|f| {
                    dist(
                        poses[f * JOINT_COUNT + p.index()],
                        poses[f * JOINT_COUNT + c.index()],
                    )
                })
                .collect();
            quantile(&l, 0.5).unwrap_or(0.0)
        })
        .collect()
}

/// Returns the largest `| |child − parent| − length |` over frames and bones.
pub(crate) fn bone_error(poses: &[V3], lengths: &[f64]) -> f64 {
    let frames = poses.len() / JOINT_COUNT;
    let mut worst: f64 = 0.0;
    for f in 0..frames {
        let frame = &poses[f * JOINT_COUNT..(f + 1) * JOINT_COUNT];
        for (&(p, c), &l) in bones().iter().zip(lengths) {
            worst = worst.max((dist(frame[p.index()], frame[c.index()]) - l).abs());
        }
    }
    worst
}

/// Sets every bone to its length, root outwards, keeping bone directions — except the hips and
/// collars, which are set rigidly on their branch joint (pelvis, chest) at their mean direction in
/// the branch's frame, as in a real skeleton (see [`super::rig`]). Parents come before children in
/// canonical order, so one pass per frame suffices.
pub(crate) fn restore(poses: &mut [V3], lengths: &[f64]) {
    let frames = poses.len() / JOINT_COUNT;
    let templates = branch_directions(poses);
    for f in 0..frames {
        let frame = &mut poses[f * JOINT_COUNT..(f + 1) * JOINT_COUNT];
        let original: Vec<V3> = frame.to_vec();
        for (&(p, c), &l) in bones().iter().zip(lengths) {
            let branch = BRANCHES.iter().find(|b| b.0 == p && b.1 != c);
            let dir = match (branch, templates.iter().find(|t| t.0 == c)) {
                (Some(&(joint, up, left, right)), Some(&(_, local))) => {
                    // The branch frame: up from the restored up child, across from the original sides.
                    let mut q = original.clone();
                    q[up.index()] = frame[up.index()];
                    q[joint.index()] = frame[joint.index()];
                    apply(&branch_frame(&q, (joint, up, left, right)), local)
                }
                _ => normalize(sub(original[c.index()], original[p.index()]))
                    .unwrap_or([0.0, 1.0, 0.0]),
            };
            frame[c.index()] = add(frame[p.index()], scale(dir, l));
        }
    }
}
