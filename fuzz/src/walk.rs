//! Synthetic walks on a canonical-skeleton BVH rig: the pelvis travels at constant speed and bobs,
//! each foot is planted for the stance part of its cycle and swings forward one stride in an arc,
//! and hip, knee and ankle angles come from two-bone inverse kinematics in the sagittal plane, so
//! the feet really stand still on the ground while planted (what cycle detection looks for).

use std::fmt::Write as _;

/// The parameters of one walk.
#[derive(Clone, Debug, PartialEq)]
pub struct Gait {
    /// Body size multiplier (1: legs of 80 cm).
    pub scale: f64,
    /// Cycle duration, seconds.
    pub period: f64,
    /// Distance covered per cycle before `scale`, cm.
    pub stride: f64,
    /// Fraction of the cycle each foot is planted.
    pub stance: f64,
    /// Foot lift at mid-swing before `scale`, cm.
    pub lift: f64,
    /// Arm swing amplitude, degrees.
    pub arm_swing: f64,
    /// Frames per second.
    pub fps: f64,
    /// Frames written.
    pub frames: usize,
}

impl Default for Gait {
    fn default() -> Self {
        Gait {
            scale: 1.0,
            period: 1.1,
            stride: 100.0,
            stance: 0.6,
            lift: 8.0,
            arm_swing: 20.0,
            fps: 30.0,
            frames: 110,
        }
    }
}

/// Thigh and shin length before scaling, cm.
const THIGH: f64 = 40.0;
const SHIN: f64 = 40.0;
/// Ankle height above the ground with the foot flat, cm before scaling.
const ANKLE: f64 = 5.0;
/// Pelvis height before scaling, cm (legs slightly bent at full stride).
const PELVIS: f64 = 82.0;

/// The angles of one leg at one instant, degrees about X (positive swings the child backwards).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leg {
    /// Hip flexion (thigh relative to the pelvis).
    pub hip: f64,
    /// Knee angle (shin relative to the thigh).
    pub knee: f64,
    /// Ankle angle (foot relative to the shin), keeping the foot level.
    pub ankle: f64,
}

impl Gait {
    /// Pelvis position at time `t`, cm.
    pub fn pelvis(&self, t: f64) -> [f64; 3] {
        let k = self.scale;
        let phase = (t / self.period).rem_euclid(1.0);
        let bob = 1.5 * (4.0 * std::f64::consts::PI * phase).cos();
        [0.0, (PELVIS + bob) * k, self.stride / self.period * t * k]
    }

    /// Ankle height and forward position at time `t` for the foot whose cycle starts at
    /// `offset` (a fraction of the period), cm.
    fn ankle(&self, t: f64, offset: f64) -> (f64, f64) {
        let k = self.scale;
        let u = t / self.period - offset;
        let cycle = u.floor();
        let phase = u - cycle;
        // Lands 0.3 stride ahead of the pelvis; planted through the stance.
        let landing = self.stride * cycle + self.stride * offset + 0.3 * self.stride;
        let (z, lift) = if phase < self.stance {
            (landing, 0.0)
        } else {
            let s = (phase - self.stance) / (1.0 - self.stance);
            let smooth = s * s * (3.0 - 2.0 * s);
            (
                landing + self.stride * smooth,
                self.lift * (std::f64::consts::PI * s).sin(),
            )
        };
        ((ANKLE + lift) * k, z * k)
    }

    /// The angles of the leg whose cycle starts at `offset` (0 left, 0.5 right) at time `t`.
    pub fn leg(&self, t: f64, offset: f64) -> Leg {
        let k = self.scale;
        let pelvis = self.pelvis(t);
        // The hip joint sits 5 cm below the pelvis.
        let (hy, hz) = (pelvis[1] - 5.0 * k, pelvis[2]);
        let (ay, az) = self.ankle(t, offset);
        let (l1, l2) = (THIGH * k, SHIN * k);
        let (dy, dz) = (ay - hy, az - hz);
        let d = (dy * dy + dz * dz).sqrt().clamp(1e-9, 0.999 * (l1 + l2));
        // Direction angle θ: a bone along −Y turned by θ about X points (0, −cos θ, −sin θ).
        let line = (-dz).atan2(-dy);
        let bend = ((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d))
            .clamp(-1.0, 1.0)
            .acos();
        let thigh = line - bend;
        let (ky, kz) = (hy - l1 * thigh.cos(), hz - l1 * thigh.sin());
        let shin = (-(az - kz)).atan2(-(ay - ky));
        Leg {
            hip: thigh.to_degrees(),
            knee: (shin - thigh).to_degrees(),
            ankle: (-shin).to_degrees(),
        }
    }

    /// Writes the walk as BVH text on a rig with the given joint-name style.
    pub fn bvh(&self, names: &Names) -> String {
        let k = self.scale;
        let mut s = String::from("HIERARCHY\n");
        let n = |role: &str| names.name(role);
        let joint = |s: &mut String, depth: usize, kw: &str, name: String, off: [f64; 3]| {
            let pad = "  ".repeat(depth);
            let _ = writeln!(s, "{pad}{kw} {name}\n{pad}{{");
            let _ = writeln!(
                s,
                "{pad}  OFFSET {:.4} {:.4} {:.4}",
                off[0] * k,
                off[1] * k,
                off[2] * k
            );
            if kw == "ROOT" {
                let _ = writeln!(
                    s,
                    "{pad}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
                );
            } else {
                let _ = writeln!(s, "{pad}  CHANNELS 3 Zrotation Xrotation Yrotation");
            }
        };
        let end = |s: &mut String, depth: usize, off: [f64; 3]| {
            let pad = "  ".repeat(depth);
            let _ = writeln!(
                s,
                "{pad}End Site\n{pad}{{\n{pad}  OFFSET {:.4} {:.4} {:.4}\n{pad}}}",
                off[0] * k,
                off[1] * k,
                off[2] * k
            );
        };
        let close = |s: &mut String, depth: usize| {
            let _ = writeln!(s, "{}}}", "  ".repeat(depth));
        };
        joint(&mut s, 0, "ROOT", n("Hips"), [0.0; 3]);
        joint(&mut s, 1, "JOINT", n("Spine"), [0.0, 10.0, 0.0]);
        joint(&mut s, 2, "JOINT", n("Chest"), [0.0, 15.0, 0.0]);
        joint(&mut s, 3, "JOINT", n("Neck"), [0.0, 20.0, 0.0]);
        joint(&mut s, 4, "JOINT", n("Head"), [0.0, 10.0, 0.0]);
        end(&mut s, 5, [0.0, 15.0, 0.0]);
        close(&mut s, 4);
        close(&mut s, 3);
        for (side, x) in [("Left", 1.0), ("Right", -1.0)] {
            joint(
                &mut s,
                3,
                "JOINT",
                n(&format!("{side}Collar")),
                [4.0 * x, 16.0, 0.0],
            );
            joint(
                &mut s,
                4,
                "JOINT",
                n(&format!("{side}Arm")),
                [14.0 * x, 0.0, 0.0],
            );
            joint(
                &mut s,
                5,
                "JOINT",
                n(&format!("{side}ForeArm")),
                [28.0 * x, 0.0, 0.0],
            );
            joint(
                &mut s,
                6,
                "JOINT",
                n(&format!("{side}Hand")),
                [25.0 * x, 0.0, 0.0],
            );
            end(&mut s, 7, [8.0 * x, 0.0, 0.0]);
            for depth in (3..=6).rev() {
                close(&mut s, depth);
            }
        }
        close(&mut s, 2);
        close(&mut s, 1);
        for (side, x) in [("Left", 1.0), ("Right", -1.0)] {
            joint(
                &mut s,
                1,
                "JOINT",
                n(&format!("{side}UpLeg")),
                [9.0 * x, -5.0, 0.0],
            );
            joint(
                &mut s,
                2,
                "JOINT",
                n(&format!("{side}Leg")),
                [0.0, -THIGH, 0.0],
            );
            joint(
                &mut s,
                3,
                "JOINT",
                n(&format!("{side}Foot")),
                [0.0, -SHIN, 0.0],
            );
            joint(
                &mut s,
                4,
                "JOINT",
                n(&format!("{side}ToeBase")),
                [0.0, -ANKLE, 12.0],
            );
            end(&mut s, 5, [0.0, 0.0, 4.0]);
            for depth in (1..=4).rev() {
                close(&mut s, depth);
            }
        }
        close(&mut s, 0);
        let _ = write!(
            s,
            "MOTION\nFrames: {}\nFrame Time: {:.6}\n",
            self.frames,
            1.0 / self.fps
        );
        for f in 0..self.frames {
            let t = f as f64 / self.fps;
            let p = self.pelvis(t);
            let mut row = vec![p[0], p[1], p[2], 0.0, 0.0, 0.0];
            // Spine, chest, neck, head: still.
            row.extend([0.0; 12]);
            for offset in [0.0, 0.5] {
                let swing = self.arm_swing
                    * (2.0 * std::f64::consts::PI * (t / self.period - offset)).cos();
                // Collar, arm (swinging about Y, against the leg), forearm, hand.
                row.extend([0.0, 0.0, 0.0, 0.0, 0.0, swing, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
            }
            for offset in [0.0, 0.5] {
                let leg = self.leg(t, offset);
                row.extend([0.0, leg.hip, 0.0, 0.0, leg.knee, 0.0, 0.0, leg.ankle, 0.0]);
                row.extend([0.0; 3]);
            }
            let line: Vec<String> = row.iter().map(|v| format!("{v:.4}")).collect();
            s.push_str(&line.join(" "));
            s.push('\n');
        }
        s
    }
}

/// A joint-naming style: a prefix and how a side is written.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Names {
    /// Put before every name (`mixamorig:`, `Character1_`, ``).
    pub prefix: &'static str,
    /// Write the side as a trailing `_L`/`_R` instead of a leading `Left`/`Right`.
    pub side_suffix: bool,
}

impl Names {
    /// Returns the name of a role written `LeftUpLeg`-style in this naming style.
    pub fn name(&self, role: &str) -> String {
        let (side, rest) = if let Some(r) = role.strip_prefix("Left") {
            ("L", r)
        } else if let Some(r) = role.strip_prefix("Right") {
            ("R", r)
        } else {
            return format!("{}{role}", self.prefix);
        };
        if self.side_suffix {
            format!("{}{rest}_{side}", self.prefix)
        } else {
            format!("{}{role}", self.prefix)
        }
    }
}

/// The people and actions of the generated corpus.
pub const PEOPLE: [&str; 3] = ["tall", "short", "brisk"];
/// The corpus actions.
pub const ACTIONS: [&str; 2] = ["walk", "march"];

/// One generated corpus file.
#[derive(Clone, Debug, PartialEq)]
pub struct CorpusFile {
    /// Its file name.
    pub name: String,
    /// Its person label.
    pub person: &'static str,
    /// Its action label.
    pub action: &'static str,
    /// The BVH text.
    pub bvh: String,
}

/// Returns the gait of a corpus person doing a corpus action.
pub fn corpus_gait(person: usize, action: usize) -> Gait {
    let mut g = Gait {
        scale: [1.1, 0.9, 1.0][person % 3],
        period: [1.1, 1.0, 0.9][person % 3],
        arm_swing: [15.0, 20.0, 30.0][person % 3],
        ..Gait::default()
    };
    if action % 2 == 1 {
        // Marching: shorter strides, longer stance, high knees.
        g.stride *= 0.7;
        g.stance = 0.65;
        g.lift = 18.0;
        g.period *= 1.2;
    }
    g.frames = (3.2 * g.period * g.fps).ceil() as usize;
    g
}

/// Returns the generated corpus: every person of [`PEOPLE`] doing every action of [`ACTIONS`],
/// each on a different naming style.
pub fn corpus() -> Vec<CorpusFile> {
    let styles = [
        Names {
            prefix: "",
            side_suffix: false,
        },
        Names {
            prefix: "mixamorig:",
            side_suffix: false,
        },
        Names {
            prefix: "jnt_",
            side_suffix: true,
        },
    ];
    let mut out = Vec::new();
    for (p, person) in PEOPLE.iter().enumerate() {
        for (a, action) in ACTIONS.iter().enumerate() {
            out.push(CorpusFile {
                name: format!("{action}_{person}.bvh"),
                person,
                action,
                bvh: corpus_gait(p, a).bvh(&styles[(p + a) % styles.len()]),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planted_feet_stand_still_and_every_corpus_file_has_cycles() {
        let g = Gait::default();
        let b = motion_signatures::bvh::parse(&g.bvh(&Names {
            prefix: "",
            side_suffix: false,
        }))
        .expect("parses");
        let foot = b
            .joints
            .iter()
            .position(|j| j.name == "LeftFoot")
            .expect("a left foot");
        let p = b.world_positions();
        // The left foot is planted from frame 0 through 0.6 of the first cycle.
        let (a, z) = (p.at(1, foot), p.at(15, foot));
        for k in 0..3 {
            assert!(
                (a[k] - z[k]).abs() < 1e-3,
                "planted foot moved: {a:?} → {z:?}"
            );
        }
        assert!((a[1] - ANKLE).abs() < 1e-3, "ankle height {a:?}");
        let (_, files) = crate::pipeline::corpus_workspace();
        assert_eq!(files.len(), PEOPLE.len() * ACTIONS.len());
    }
}
