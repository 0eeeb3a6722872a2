//! Feet on the floor: a synthesized cycle's root corrected so its stance feet neither sink into
//! the floor nor slide over it.
//!
//! A synthesized cycle mixes people and actions linearly, so its root height and its root travel
//! need not match what its legs do: feet can end below the floor (`y = 0`), and a foot that the
//! legs hold still can slide because the root moves at another speed. Two corrections on the
//! root only (the pose relative to the root stays as synthesized):
//! 1. **Root height.** Each frame whose lowest foot joint (ankles, toes) is below the floor is
//!    lifted by that depth, so no foot joint is below the floor afterwards.
//! 2. **Root travel.** Each frame-to-frame root step is blended towards the step that keeps the
//!    stance feet still, weighted by how firmly each toe stands ([`stance_weight`], the weight of
//!    [`Playback::foot_skating`], doubled and capped at 1): a foot on the ground pins the root's
//!    travel, a swinging foot leaves it as synthesized. The loop's yaw is unchanged, its shift is the corrected travel.

use super::Playback;
use crate::cycle::vec3::{add, dist, quantile, scale, sub, V3};
use crate::skeleton::{Canonical, JOINT_COUNT};

/// The foot joints kept above the floor.
const FEET: [Canonical; 4] = [
    Canonical::LeftAnkle,
    Canonical::LeftToe,
    Canonical::RightAnkle,
    Canonical::RightToe,
];

/// Returns how firmly a toe at height `h` above its lowest level stands, 0 to 1, for a leg of
/// `leg` cm: `clamp(2 − 2^(h/H), 0, 1)` with `H` = 3 % of the leg length.
pub(crate) fn stance_weight(h: f64, leg: f64) -> f64 {
    let big_h = (0.03 * leg).max(1e-6);
    (2.0 - (h / big_h).exp2()).clamp(0.0, 1.0)
}

impl Playback {
    /// Returns the median leg length over the loop (hip–knee–ankle, both sides averaged), cm.
    pub fn leg_length(&self) -> f64 {
        let l: Vec<f64> = (0..self.frames)
            .map(|f| {
                let a = |j| self.at(f, j);
                0.5 * (dist(a(Canonical::LeftHip), a(Canonical::LeftKnee))
                    + dist(a(Canonical::LeftKnee), a(Canonical::LeftAnkle))
                    + dist(a(Canonical::RightHip), a(Canonical::RightKnee))
                    + dist(a(Canonical::RightKnee), a(Canonical::RightAnkle)))
            })
            .collect();
        quantile(&l, 0.5).unwrap_or(0.0)
    }

    /// Returns the deepest any foot joint goes below the floor `y = 0` over the loop, cm (0 when
    /// the feet stay on or above it).
    pub fn floor_penetration(&self) -> f64 {
        let lowest = (0..self.frames)
            .flat_map(|f| FEET.map(|j| self.at(f, j)[1]))
            .fold(f64::INFINITY, f64::min);
        if lowest.is_finite() {
            (-lowest).max(0.0)
        } else {
            0.0
        }
    }

    /// Returns this loop with its root corrected so that the feet stay on the floor and the stance
    /// feet do not slide (see the module docs).
    pub fn on_floor(&self) -> Playback {
        let n = self.frames;
        let mut out = self.clone();
        if n == 0 || self.positions.len() != n * JOINT_COUNT {
            return out;
        }
        // 1. Root height: lift each frame out of the floor.
        for f in 0..n {
            let frame = &mut out.positions[f * JOINT_COUNT..(f + 1) * JOINT_COUNT];
            let lowest = FEET
                .iter()
                .map(|j| frame[j.index()][1])
                .fold(f64::INFINITY, f64::min);
            if lowest < 0.0 {
                frame.iter_mut().for_each(|p| p[1] -= lowest);
            }
        }
        // 2. Root travel: per frame the root's horizontal position and each joint's offset from it.
        let leg = out.leg_length();
        let pelvis = Canonical::Pelvis.index();
        let root: Vec<V3> = (0..n)
            .map(|f| {
                let p = out.positions[f * JOINT_COUNT + pelvis];
                [p[0], 0.0, p[2]]
            })
            .collect();
        let offset =
            |f: usize, j: Canonical| sub(out.positions[f * JOINT_COUNT + j.index()], root[f]);
        let toes = [Canonical::LeftToe, Canonical::RightToe];
        let floors: Vec<f64> = toes
            .iter()
            .map(|&t| {
                let h: Vec<f64> = (0..n).map(|f| out.at(f, t)[1]).collect();
                quantile(&h, 0.0).unwrap_or(0.0)
            })
            .collect();
        // The step from frame f to f + 1 (across the seam: into the next loop, whose offsets are
        // loop 0's turned by the loop yaw).
        let turn = |p: V3| crate::cycle::vec3::yaw_apply(self.loop_yaw, p);
        let mut new_root = vec![root[0]; n];
        let mut at = root[0];
        let mut steps = Vec::with_capacity(n);
        for f in 0..n {
            let g = (f + 1) % n;
            let original = if g == 0 {
                sub(add(turn(root[0]), self.loop_shift), root[f])
            } else {
                sub(root[g], root[f])
            };
            let (mut pinned, mut weight) = ([0.0; 3], 0.0);
            for (&t, &floor) in toes.iter().zip(&floors) {
                let w = stance_weight(out.at(f, t)[1] - floor, leg)
                    .min(stance_weight(out.at(g, t)[1] - floor, leg));
                if w > 0.0 {
                    let next = if g == 0 {
                        turn(offset(0, t))
                    } else {
                        offset(g, t)
                    };
                    let mut still = sub(offset(f, t), next);
                    still[1] = 0.0;
                    pinned = add(pinned, scale(still, w));
                    weight += w;
                }
            }
            let step = if weight > 0.0 {
                // Twice the weight, so a foot half on the ground already pins the root fully.
                let w = (2.0 * weight).min(1.0);
                add(scale(pinned, w / weight), scale(original, 1.0 - w))
            } else {
                original
            };
            steps.push(step);
        }
        for (f, step) in steps.iter().enumerate() {
            new_root[f] = at;
            at = add(at, *step);
        }
        for f in 0..n {
            let shift = sub(new_root[f], root[f]);
            for p in &mut out.positions[f * JOINT_COUNT..(f + 1) * JOINT_COUNT] {
                *p = add(*p, shift);
            }
        }
        // Loop 1 starts where the corrected travel ends, measured from loop 0's start turned.
        out.loop_shift = sub(at, turn(new_root[0]));
        out
    }
}
