//! A parametric stick-figure walker with known gait cycles, for tests and demonstrations.

use super::vec3::{add, cross, dist, normalize, scale, sub, V3};
use crate::skeleton::{Canonical, Motion, JOINT_COUNT};

/// A synthetic walk on the canonical skeleton whose cycle boundaries are known exactly.
///
/// The left foot lands at `t = k × period` (k = 0, 1, …), the right foot half a period later; each
/// foot is planted (motionless) for the first `stance` fraction of its cycle and swings forward by
/// one stride in a smooth arc for the rest. The pelvis moves at constant speed along the travel
/// direction, bobbing twice per cycle; knees follow by two-bone inverse kinematics; arms swing
/// against the legs. Dimensions are those of a person about 170 cm tall, times `scale`.
#[derive(Clone, Debug, PartialEq)]
pub struct Walker {
    /// Cycle duration, seconds.
    pub period: f64,
    /// Stride length (distance covered per cycle), cm before `scale`.
    pub stride: f64,
    /// Facing yaw, radians (0 faces +Z, positive turns towards +X).
    pub facing: f64,
    /// Direction of travel relative to facing, radians (0 forward, π/2 to the body's left, π backward).
    pub travel: f64,
    /// Fraction of the cycle each foot is on the ground.
    pub stance: f64,
    /// Body size multiplier.
    pub scale: f64,
    /// Frames per second of the generated motion.
    pub fps: f64,
}

impl Default for Walker {
    fn default() -> Self {
        Walker {
            period: 1.1,
            stride: 120.0,
            facing: 0.0,
            travel: 0.0,
            stance: 0.6,
            scale: 1.0,
            fps: 30.0,
        }
    }
}

/// Leg segment lengths (thigh, shin) before scaling, cm.
const THIGH: f64 = 40.0;
const SHIN: f64 = 40.0;

impl Walker {
    /// Generates `frames` frames of the walk, starting `t0` seconds after a left-foot strike.
    pub fn motion(&self, frames: usize, t0: f64) -> Motion {
        let mut positions = Vec::with_capacity(frames * JOINT_COUNT);
        for f in 0..frames {
            positions.extend_from_slice(&self.pose(t0 + f as f64 / self.fps));
        }
        Motion {
            frame_time: 1.0 / self.fps,
            frames,
            positions,
        }
    }

    /// Returns the canonical joint positions at time `t` (seconds after a left strike).
    pub fn pose(&self, t: f64) -> [V3; JOINT_COUNT] {
        use Canonical::*;
        let k = self.scale;
        let (sf, cf) = self.facing.sin_cos();
        let forward = [sf, 0.0, cf];
        let left = [cf, 0.0, -sf];
        let (st, ct) = (self.facing + self.travel).sin_cos();
        let along = [st, 0.0, ct];
        let speed = self.stride / self.period;
        let phase = (t / self.period).rem_euclid(1.0);
        let body = |lat: f64, up: f64, fwd: f64, base: V3| {
            add(
                base,
                add(
                    scale(left, lat * k),
                    add([0.0, up * k, 0.0], scale(forward, fwd * k)),
                ),
            )
        };
        let pelvis = add(
            scale(along, speed * t * k),
            [
                0.0,
                (80.0 + 1.5 * (4.0 * std::f64::consts::PI * phase).cos()) * k,
                0.0,
            ],
        );
        let mut p = [[0.0; 3]; JOINT_COUNT];
        p[Pelvis.index()] = pelvis;
        p[Spine.index()] = body(0.0, 10.0, 0.0, pelvis);
        p[Chest.index()] = body(0.0, 25.0, 1.0, pelvis);
        p[Neck.index()] = body(0.0, 45.0, 1.0, pelvis);
        p[Head.index()] = body(0.0, 55.0, 2.0, pelvis);
        for (side, sign, leg_phase) in [(0, 1.0, 0.0), (1, -1.0, 0.5)] {
            let (collar, shoulder, elbow, wrist, hip, knee, ankle, toe) = if side == 0 {
                (
                    LeftCollar,
                    LeftShoulder,
                    LeftElbow,
                    LeftWrist,
                    LeftHip,
                    LeftKnee,
                    LeftAnkle,
                    LeftToe,
                )
            } else {
                (
                    RightCollar,
                    RightShoulder,
                    RightElbow,
                    RightWrist,
                    RightHip,
                    RightKnee,
                    RightAnkle,
                    RightToe,
                )
            };
            let chest = p[Chest.index()];
            p[collar.index()] = body(4.0 * sign, 16.0, 0.0, chest);
            p[shoulder.index()] = body(18.0 * sign, 16.0, 0.0, chest);
            // Arms swing against the leg of the same side.
            let swing = 0.35 * (2.0 * std::f64::consts::PI * (phase - leg_phase)).cos();
            let down = [0.0, -swing.cos(), 0.0];
            let arm = add(down, scale(forward, -swing.sin()));
            p[elbow.index()] = add(p[shoulder.index()], scale(arm, 28.0 * k));
            p[wrist.index()] = add(p[elbow.index()], scale(arm, 25.0 * k));
            let h = body(9.0 * sign, -5.0, 0.0, pelvis);
            p[hip.index()] = h;
            let a = self.foot(t - leg_phase * self.period, along, left, sign);
            p[ankle.index()] = a;
            p[toe.index()] = add(a, add(scale(forward, 12.0 * k), [0.0, -5.0 * k, 0.0]));
            p[knee.index()] = knee_position(h, a, forward, THIGH * k, SHIN * k);
        }
        p
    }

    /// Returns the ankle of a foot whose own cycle started (landed) at `t = 0`.
    fn foot(&self, t: f64, along: V3, left: V3, sign: f64) -> V3 {
        let k = self.scale;
        let speed = self.stride / self.period;
        let cycle = (t / self.period).floor();
        let phase = t / self.period - cycle;
        // Lands 0.3 stride ahead of the pelvis; planted through the stance.
        let landing = speed * cycle * self.period + 0.3 * self.stride;
        let (s, lift) = if phase < self.stance {
            (landing, 0.0)
        } else {
            let u = (phase - self.stance) / (1.0 - self.stance);
            let ease = 0.5 - 0.5 * (std::f64::consts::PI * u).cos();
            (
                landing + self.stride * ease,
                12.0 * (std::f64::consts::PI * u).sin(),
            )
        };
        add(
            add(scale(along, s * k), scale(left, 9.0 * sign * k)),
            [0.0, (8.0 + lift) * k, 0.0],
        )
    }
}

/// Places the knee between hip and ankle with the given segment lengths, bending forward.
fn knee_position(hip: V3, ankle: V3, forward: V3, thigh: f64, shin: f64) -> V3 {
    let d = dist(hip, ankle).clamp(1e-6, 0.999 * (thigh + shin));
    let axis = normalize(sub(ankle, hip)).unwrap_or([0.0, -1.0, 0.0]);
    let a = (thigh * thigh - shin * shin + d * d) / (2.0 * d);
    let h = (thigh * thigh - a * a).max(0.0).sqrt();
    let side = cross(axis, forward);
    let bend = normalize(cross(side, axis)).unwrap_or(forward);
    add(hip, add(scale(axis, a), scale(bend, h)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legs_keep_their_lengths_and_the_stance_foot_is_planted() {
        let w = Walker::default();
        let m = w.motion(40, 0.0);
        for f in 0..m.frames {
            let thigh = dist(m.at(f, Canonical::LeftHip), m.at(f, Canonical::LeftKnee));
            let shin = dist(m.at(f, Canonical::LeftKnee), m.at(f, Canonical::LeftAnkle));
            assert!(
                (thigh - THIGH).abs() < 1e-6 && (shin - SHIN).abs() < 1e-6,
                "frame {f}"
            );
        }
        // Left stance: the first 60 % of the cycle.
        let a = m.at(1, Canonical::LeftAnkle);
        let b = m.at(18, Canonical::LeftAnkle);
        assert!(dist(a, b) < 1e-9);
    }
}
