//! Body apart from style: a cycle moved from one body's proportions onto another's.
//!
//! # Convention
//! Bone lengths and proportions are not style. A cycle is put on a body (20 bone lengths, cm, in
//! [`super::bones`] order) by keeping every bone's direction at every sample and setting its length
//! to that body's, root outwards (the hips and collars ride rigidly on pelvis and chest, as in
//! [`super::Playback`]); the pelvis height and the root velocity (forward, left, up) are scaled by
//! the ratio of the two bodies' leg lengths ([`leg_length`]: hip → knee → ankle, mean of both sides),
//! so the stride and the speed grow with the legs; the yaw rate and the cycle's duration stay.
//!
//! The signature model sees every clip on one **reference body** (the mean bone lengths of the
//! model's people, [`super::mean_bone_lengths`]); a synthesized motion goes back onto a person's own
//! body by [`retarget`] from the reference to their bones. Moving a cycle from `a` to `b` and back
//! to `a` returns it up to the bone-length spread of the original (a real cycle's bones vary by a few
//! millimetres over its samples).

use super::playback::{check_lengths, restore};
use super::{bones, Layout, MotionError};
use crate::cycle::vec3::{add, scale};
use crate::cycle::CyclePose;
use crate::skeleton::Canonical;

/// Returns a body's leg length, cm: thigh plus shin, the mean of both sides (`lengths` in
/// [`super::bones`] order).
pub fn leg_length(lengths: &[f64]) -> f64 {
    let of = |child: Canonical| {
        bones()
            .iter()
            .position(|&(_, c)| c == child)
            .and_then(|i| lengths.get(i))
            .copied()
            .unwrap_or(0.0)
    };
    0.5 * (of(Canonical::LeftKnee)
        + of(Canonical::LeftAnkle)
        + of(Canonical::RightKnee)
        + of(Canonical::RightAnkle))
}

/// Returns whether `lengths` is a body cycles can be moved from or onto: every bone length
/// positive and finite, and the legs with a length.
pub fn is_measurable(lengths: &[f64]) -> bool {
    lengths.iter().all(|l| l.is_finite() && *l > 0.0) && leg_length(lengths) > 0.0
}

/// Moves a cycle from body `from` onto body `to` (see the module's convention).
pub fn retarget_pose(pose: &CyclePose, from: &[f64], to: &[f64]) -> Result<CyclePose, MotionError> {
    let (from, to) = (check_lengths(from)?, check_lengths(to)?);
    let ratio = leg_length(&to) / leg_length(&from);
    let mut out = pose.clone();
    let pelvis = Canonical::Pelvis.index();
    for frame in out.poses.chunks_mut(crate::skeleton::JOINT_COUNT) {
        // The whole frame moves with the pelvis, so no bone direction changes before `restore`.
        let shift = scale(frame[pelvis], ratio - 1.0);
        for p in frame.iter_mut() {
            *p = add(*p, shift);
        }
    }
    restore(&mut out.poses, &to);
    for v in &mut out.root_velocity {
        for c in &mut v[..3] {
            *c *= ratio;
        }
    }
    Ok(out)
}

/// Moves a feature vector of `layout` from body `from` onto body `to` (see the module's
/// convention).
pub fn retarget(
    layout: &Layout,
    features: &[f64],
    from: &[f64],
    to: &[f64],
) -> Result<Vec<f64>, MotionError> {
    layout.encode(&retarget_pose(&layout.decode(features)?, from, to)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::vec3::dist;
    use crate::motion::playback::median_lengths;
    use crate::motion::FeatureScales;
    use crate::skeleton::JOINT_COUNT;
    use crate::testing::value;

    /// A cycle of `n` samples on a made-up body whose limbs swing, travelling forward.
    fn walking_cycle(n: usize) -> CyclePose {
        let mut poses = vec![[0.0; 3]; n * JOINT_COUNT];
        for k in 0..n {
            let phase = std::f64::consts::TAU * k as f64 / n as f64;
            let frame = &mut poses[k * JOINT_COUNT..(k + 1) * JOINT_COUNT];
            frame[0] = [0.0, 90.0 + 2.0 * phase.cos(), 0.0];
            for (j, joint) in Canonical::ALL.iter().enumerate().skip(1) {
                let offset = [
                    10.0 * value(3 * j),
                    20.0 * value(3 * j + 1),
                    10.0 * value(3 * j + 2),
                ];
                let swings = matches!(
                    joint,
                    Canonical::LeftKnee
                        | Canonical::LeftAnkle
                        | Canonical::RightKnee
                        | Canonical::RightAnkle
                        | Canonical::LeftElbow
                        | Canonical::RightWrist
                );
                let a = if swings {
                    0.4 * (phase + j as f64).sin()
                } else {
                    0.0
                };
                let (s, c) = a.sin_cos();
                let turned = [
                    offset[0],
                    c * offset[1] - s * offset[2],
                    s * offset[1] + c * offset[2],
                ];
                let parent = frame[joint.parent().map_or(0, |p| p.index())];
                frame[joint.index()] = [
                    parent[0] + turned[0],
                    parent[1] + turned[1],
                    parent[2] + turned[2],
                ];
            }
        }
        CyclePose {
            frames: n,
            poses,
            root_velocity: (0..n)
                .map(|k| [120.0, 3.0, (k as f64).sin(), 0.1])
                .collect(),
            duration: 1.1,
        }
    }

    #[test]
    fn retarget_sets_every_bone_and_scales_the_root_by_the_legs() {
        let pose = walking_cycle(12);
        let own = median_lengths(&pose.poses);
        let to: Vec<f64> = own.iter().map(|l| l * 1.25).collect();
        let moved = retarget_pose(&pose, &own, &to).unwrap();
        for k in 0..pose.frames {
            for (&(p, c), &l) in bones().iter().zip(&to) {
                assert!((dist(moved.at(k, p), moved.at(k, c)) - l).abs() < 1e-9);
            }
            let (a, b) = (
                pose.at(k, Canonical::Pelvis),
                moved.at(k, Canonical::Pelvis),
            );
            assert!((b[1] - 1.25 * a[1]).abs() < 1e-9);
            assert!((moved.root_velocity[k][0] - 1.25 * pose.root_velocity[k][0]).abs() < 1e-9);
            assert_eq!(moved.root_velocity[k][3], pose.root_velocity[k][3]);
        }
        assert_eq!(moved.duration, pose.duration);
        let layout = Layout::new(12, FeatureScales::default());
        let f = layout.encode(&pose).unwrap();
        let back = retarget(
            &layout,
            &retarget(&layout, &f, &own, &to).unwrap(),
            &to,
            &own,
        )
        .unwrap();
        assert!(
            layout.mpjpe(&back, &f) < 0.5,
            "round trip {}",
            layout.mpjpe(&back, &f)
        );
    }

    #[test]
    fn bad_lengths_are_errors() {
        let pose = walking_cycle(8);
        let own = median_lengths(&pose.poses);
        assert!(retarget_pose(&pose, &own, &own[..3]).is_err());
        let mut zero = own.clone();
        zero[0] = 0.0;
        assert!(retarget_pose(&pose, &zero, &own).is_err());
    }
}
