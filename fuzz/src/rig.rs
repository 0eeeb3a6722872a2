//! A structure-aware BVH generator for the fuzzer: [`Spec`] is built by `arbitrary` from the
//! fuzzer's bytes and written as BVH text. Joint trees are either a human template (the canonical
//! chain, each joint named from the synonyms the rig mapper knows, written in one of the rig
//! styles, with extra joints inserted and joints dropped) or random trees of such names; channel
//! orders and counts, offsets and frame times vary; the motion is a walking-like periodic swing of
//! hips and knees with the root travelling forward. Occasionally an extreme: one frame, repeated
//! frames, zero offsets, every joint the same name, angles of 1e300, non-numbers.

use std::fmt::Write as _;

use arbitrary::Arbitrary;

use crate::walk;

/// Synonyms per body role, as the mapper's vocabulary spells them (`src/skeleton/names.rs`).
const ROLES: &[&[&str]] = &[
    &["Hips", "Pelvis", "root", "Hip"],
    &["Spine", "LowerBack", "Abdomen", "Waist", "Spine1", "Torso"],
    &[
        "Chest",
        "Spine2",
        "UpperChest",
        "Thorax",
        "UpperBack",
        "Spine3",
    ],
    &["Neck", "Neck1", "LowerNeck", "NeckBase"],
    &["Head", "Skull", "HeadTop_End"],
    &["Shoulder", "Collar", "Clavicle", "Scapula"],
    &["Arm", "UpperArm", "Humerus", "Shoulder"],
    &["ForeArm", "LowerArm", "Elbow", "Radius"],
    &["Hand", "Wrist", "Palm"],
    &["UpLeg", "Thigh", "UpperLeg", "Femur", "Hip"],
    &["Leg", "Knee", "LowerLeg", "Shin", "Calf", "Tibia"],
    &["Foot", "Ankle", "Talus"],
    &["ToeBase", "Toe", "Toes", "Ball", "Toe_End"],
];
/// Names of joints the mapper skips (fingers, twists, helpers, face).
const EXTRAS: &[&str] = &[
    "LeftHandIndex1",
    "RightHandThumb2",
    "LeftForeArmTwist",
    "RightUpLegRoll",
    "IK_Foot_L",
    "Jaw",
    "LeftEye",
    "Prop1",
    "Heel_R",
    "HeadTop_End",
    "Finger0",
    "Dummy",
    "",
];
/// Rig prefixes (`mixamorig:LeftUpLeg`, `Bip01 L Thigh`, `Character1_LeftLeg`, ...).
const PREFIXES: &[&str] = &[
    "",
    "mixamorig:",
    "Bip01 ",
    "Character1_",
    "jnt_",
    "DEF-",
    "CC_Base_",
    "b_",
    "Skel::",
    "c_",
];

/// Indices into [`ROLES`].
const PELVIS: usize = 0;
const THIGH: usize = 9;
const SHIN: usize = 10;
const FOOT: usize = 11;

/// How a side is written.
#[derive(Arbitrary, Clone, Copy, Debug)]
enum SideStyle {
    Word,
    Letter,
    Suffix,
    SuffixLower,
    Spaced,
    Lowercase,
}

fn side_name(style: SideStyle, left: bool, base: &str) -> String {
    let (word, letter) = if left { ("Left", "L") } else { ("Right", "R") };
    match style {
        SideStyle::Word => format!("{word}{base}"),
        SideStyle::Letter => format!("{letter}{base}"),
        SideStyle::Suffix => format!("{base}_{letter}"),
        SideStyle::SuffixLower => format!("{base}.{}", letter.to_lowercase()),
        SideStyle::Spaced => format!("{letter} {base}"),
        SideStyle::Lowercase => format!("{}{}", letter.to_lowercase(), base.to_lowercase()),
    }
}

/// One joint's name: a role, a synonym, a side (for limbs) and decorations.
#[derive(Arbitrary, Clone, Debug)]
struct NameSpec {
    synonym: u8,
    prefix: u8,
    number: Option<u8>,
    extra: Option<u8>,
}

/// How a joint's channels are written.
#[derive(Arbitrary, Clone, Debug)]
enum Channels {
    /// `Zrotation Xrotation Yrotation` (or the root's six).
    Usual,
    /// Rotations in another order (a permutation index).
    Order(u8),
    /// Positions and rotations on a non-root joint too.
    Six(u8),
    /// No channels.
    None,
    /// Any channels in any count, possibly repeated (each byte picks one).
    Any(Vec<u8>),
}

/// A joint of the tree.
#[derive(Arbitrary, Clone, Debug)]
struct JointSpec {
    /// Parent: an index into the joints written so far (taken modulo their count).
    parent: u8,
    role: u8,
    left: bool,
    name: NameSpec,
    channels: Channels,
    offset: [i8; 3],
    end_site: bool,
}

/// The tree's shape.
#[derive(Arbitrary, Clone, Debug)]
enum Tree {
    /// The human template, with joints inserted and dropped.
    Human {
        insert: Vec<(u8, u8)>,
        drop: Vec<u8>,
    },
    /// A random tree.
    Random(Vec<JointSpec>),
}

/// The frame time.
#[derive(Arbitrary, Clone, Copy, Debug)]
enum FrameTime {
    /// 1/fps for fps in 10..=265.
    Fps(u8),
    /// Any finite f64 as written by Rust.
    Raw(f64),
    Zero,
    Tiny,
    Huge,
}

/// Something unusual done to the file.
#[derive(Arbitrary, Clone, Copy, Debug)]
enum Extreme {
    None,
    OneFrame,
    RepeatedFrames,
    ZeroOffsets,
    SameName,
    HugeAngles,
    HugeOffsets,
    NonNumber,
    NoFrames,
    FewerValues,
}

/// The whole file, as the fuzzer builds it.
#[derive(Arbitrary, Clone, Debug)]
pub struct Spec {
    tree: Tree,
    side_style: SideStyle,
    prefix: u8,
    /// The frame time, 1/30 s unless its first byte is below 64.
    frame_time: (u8, FrameTime),
    /// Frames: up to 2 × 255.
    frames: u8,
    long: bool,
    /// Cycle period in frames (8..=71).
    period: u8,
    /// Hip swing, knee bend and root speed amplitudes.
    amplitude: [u8; 3],
    /// Up axis: 0 Y, 1 Z, 2 X (rotations and travel are swapped accordingly).
    up: u8,
    /// Units multiplier: cm, m, inches, mm.
    units: u8,
    /// Something unusual, used for about one file in five.
    extreme: (u8, Extreme),
    /// Per-frame jitter bytes, cycled.
    jitter: Vec<i8>,
}

/// A joint ready to be written.
struct Node {
    name: String,
    parent: Option<usize>,
    role: Option<usize>,
    left: bool,
    offset: [f64; 3],
    channels: Vec<&'static str>,
    end_site: Option<[f64; 3]>,
}

const ROT: [&str; 3] = ["Xrotation", "Yrotation", "Zrotation"];
const POS: [&str; 3] = ["Xposition", "Yposition", "Zposition"];
const PERMS: [[usize; 3]; 6] = [
    [2, 0, 1],
    [0, 1, 2],
    [0, 2, 1],
    [1, 0, 2],
    [1, 2, 0],
    [2, 1, 0],
];

fn channels_of(c: &Channels, root: bool) -> Vec<&'static str> {
    let rot = |p: u8| {
        PERMS[p as usize % 6]
            .iter()
            .map(|&i| ROT[i])
            .collect::<Vec<_>>()
    };
    match c {
        Channels::Usual if root => POS.iter().copied().chain(rot(0)).collect(),
        Channels::Usual => rot(0),
        Channels::Order(p) if root => POS.iter().copied().chain(rot(*p)).collect(),
        Channels::Order(p) => rot(*p),
        Channels::Six(p) => POS.iter().copied().chain(rot(*p)).collect(),
        Channels::None => Vec::new(),
        Channels::Any(v) => v
            .iter()
            .take(12)
            .map(|&b| [POS, ROT].concat()[b as usize % 6])
            .collect(),
    }
}

/// The human template: (role, left, parent, offset in cm with Y up).
const HUMAN: &[(usize, bool, Option<usize>, [f64; 3])] = &[
    (0, false, None, [0.0, 0.0, 0.0]),
    (1, false, Some(0), [0.0, 10.0, 0.0]),
    (2, false, Some(1), [0.0, 15.0, 0.0]),
    (3, false, Some(2), [0.0, 20.0, 0.0]),
    (4, false, Some(3), [0.0, 10.0, 0.0]),
    (5, true, Some(2), [4.0, 16.0, 0.0]),
    (6, true, Some(5), [14.0, 0.0, 0.0]),
    (7, true, Some(6), [28.0, 0.0, 0.0]),
    (8, true, Some(7), [25.0, 0.0, 0.0]),
    (5, false, Some(2), [-4.0, 16.0, 0.0]),
    (6, false, Some(9), [-14.0, 0.0, 0.0]),
    (7, false, Some(10), [-28.0, 0.0, 0.0]),
    (8, false, Some(11), [-25.0, 0.0, 0.0]),
    (9, true, Some(0), [9.0, -5.0, 0.0]),
    (10, true, Some(13), [0.0, -40.0, 0.0]),
    (11, true, Some(14), [0.0, -40.0, 0.0]),
    (12, true, Some(15), [0.0, -5.0, 12.0]),
    (9, false, Some(0), [-9.0, -5.0, 0.0]),
    (10, false, Some(17), [0.0, -40.0, 0.0]),
    (11, false, Some(18), [0.0, -40.0, 0.0]),
    (12, false, Some(19), [0.0, -5.0, 12.0]),
];

impl Spec {
    fn extreme(&self) -> Extreme {
        if self.extreme.0 < 52 {
            self.extreme.1
        } else {
            Extreme::None
        }
    }

    fn name(&self, role: usize, left: bool, n: Option<&NameSpec>, index: usize) -> String {
        let syn = ROLES[role % ROLES.len()];
        let pick = n.map_or(0, |n| n.synonym as usize);
        let base = syn[pick % syn.len()];
        let sided = (5..=12).contains(&(role % ROLES.len()));
        let mut name = if sided {
            side_name(self.side_style, left, base)
        } else {
            base.to_owned()
        };
        let prefix = n.map_or(self.prefix, |n| n.prefix.wrapping_add(self.prefix) / 2);
        name = format!("{}{name}", PREFIXES[prefix as usize % PREFIXES.len()]);
        if let Some(k) = n.and_then(|n| n.number) {
            let _ = write!(name, "{}", k % 4);
        }
        if let Some(e) = n.and_then(|n| n.extra) {
            if e % 5 == 0 {
                name = EXTRAS[(e as usize / 5) % EXTRAS.len()].to_owned();
            }
        }
        if matches!(self.extreme(), Extreme::SameName) {
            return "Hips".to_owned();
        }
        if name.trim().is_empty() {
            name = format!("j{index}");
        }
        name
    }

    fn nodes(&self) -> Vec<Node> {
        let mut nodes = Vec::new();
        match &self.tree {
            Tree::Human { insert, drop } => {
                let dropped: Vec<usize> = drop.iter().take(4).map(|&d| d as usize % 21).collect();
                let mut index_of = vec![None; HUMAN.len()];
                for (i, &(role, left, parent, offset)) in HUMAN.iter().enumerate() {
                    // A dropped joint's children hang from its parent (the root is never dropped).
                    if i > 0 && dropped.contains(&i) {
                        index_of[i] = parent.and_then(|p| index_of[p]);
                        continue;
                    }
                    let parent = parent.and_then(|p| index_of[p]);
                    let channels = if i == 0 {
                        channels_of(&Channels::Usual, true)
                    } else {
                        channels_of(&Channels::Usual, false)
                    };
                    let end_site = matches!(role, 4 | 8 | 12).then_some([0.0, 5.0, 0.0]);
                    index_of[i] = Some(nodes.len());
                    nodes.push(Node {
                        name: self.name(role, left, None, i),
                        parent,
                        role: Some(role),
                        left,
                        offset,
                        channels,
                        end_site,
                    });
                    for &(at, extra) in insert.iter().take(8) {
                        if at as usize % 21 == i {
                            nodes.push(Node {
                                name: EXTRAS[extra as usize % EXTRAS.len()].to_owned(),
                                parent: Some(nodes.len() - 1),
                                role: None,
                                left,
                                offset: [1.0, (extra % 7) as f64, 0.0],
                                channels: channels_of(&Channels::Order(extra), false),
                                end_site: Some([0.0, 1.0, 0.0]),
                            });
                            if nodes.last().is_some_and(|n| n.name.is_empty()) {
                                let k = nodes.len();
                                if let Some(n) = nodes.last_mut() {
                                    n.name = format!("extra{k}");
                                }
                            }
                        }
                    }
                }
            }
            Tree::Random(joints) => {
                for (i, j) in joints.iter().take(48).enumerate() {
                    let parent = (i > 0).then(|| j.parent as usize % i);
                    let role = j.role as usize % ROLES.len();
                    nodes.push(Node {
                        name: self.name(role, j.left, Some(&j.name), i),
                        parent,
                        role: Some(role),
                        left: j.left,
                        offset: j.offset.map(|v| f64::from(v) * 0.5),
                        channels: channels_of(&j.channels, i == 0),
                        end_site: j.end_site.then_some([0.0, 3.0, 0.0]),
                    });
                }
                if nodes.is_empty() {
                    nodes.push(Node {
                        name: "Hips".to_owned(),
                        parent: None,
                        role: Some(PELVIS),
                        left: false,
                        offset: [0.0; 3],
                        channels: channels_of(&Channels::Usual, true),
                        end_site: Some([0.0, 1.0, 0.0]),
                    });
                }
            }
        }
        nodes
    }

    /// Writes the file as BVH text.
    pub fn to_bvh(&self) -> String {
        let nodes = self.nodes();
        let units = [1.0, 0.01, 1.0 / 2.54, 10.0][self.units as usize % 4];
        let up = self.up % 3;
        // Maps a Y-up vector (x, y, z) onto the file's up axis.
        let axes = |v: [f64; 3]| -> [f64; 3] {
            match up {
                1 => [v[0], -v[2], v[1]],
                2 => [v[1], v[2], v[0]],
                _ => v,
            }
        };
        let offset_scale = match self.extreme() {
            Extreme::ZeroOffsets => 0.0,
            Extreme::HugeOffsets => 1e300,
            _ => units,
        };
        let mut s = String::from("HIERARCHY\n");
        let children = |i: usize| {
            nodes
                .iter()
                .enumerate()
                .filter(move |(_, n)| n.parent == Some(i))
        };
        // Iterative depth-first writing keeps deep random trees off the stack.
        let mut stack: Vec<(usize, bool, usize)> = vec![(0, false, 0)];
        // Channels appear in the frame rows in the order joints are written.
        let mut order = Vec::with_capacity(nodes.len());
        while let Some((i, done, depth)) = stack.pop() {
            let n = &nodes[i];
            let pad = "  ".repeat(depth.min(64));
            if done {
                if let Some(e) = n.end_site {
                    let e = axes(e).map(|v| v * offset_scale);
                    let _ = writeln!(
                        s,
                        "{pad}  End Site\n{pad}  {{\n{pad}    OFFSET {} {} {}\n{pad}  }}",
                        e[0], e[1], e[2]
                    );
                }
                let _ = writeln!(s, "{pad}}}");
                continue;
            }
            order.push(i);
            let kw = if n.parent.is_none() { "ROOT" } else { "JOINT" };
            let o = axes(n.offset).map(|v| v * offset_scale);
            let _ = writeln!(s, "{pad}{kw} {}\n{pad}{{", n.name);
            let _ = writeln!(s, "{pad}  OFFSET {} {} {}", o[0], o[1], o[2]);
            let count = if matches!(self.extreme(), Extreme::FewerValues) && i == 1 {
                n.channels.len() + 1
            } else {
                n.channels.len()
            };
            let _ = writeln!(s, "{pad}  CHANNELS {count} {}", n.channels.join(" "));
            stack.push((i, true, depth));
            let kids: Vec<usize> = children(i).map(|(k, _)| k).collect();
            for &k in kids.iter().rev() {
                stack.push((k, false, depth + 1));
            }
        }
        let frames = match self.extreme() {
            Extreme::OneFrame => 1,
            Extreme::NoFrames => 0,
            _ => self.frames as usize * if self.long { 2 } else { 1 },
        };
        let frame_time = match self.frame_time.1 {
            _ if self.frame_time.0 >= 64 => 1.0 / 30.0,
            FrameTime::Fps(f) => 1.0 / (10.0 + f64::from(f)),
            FrameTime::Raw(t) if t.is_finite() => t,
            FrameTime::Raw(_) => 1.0 / 30.0,
            FrameTime::Zero => 0.0,
            FrameTime::Tiny => 1e-300,
            FrameTime::Huge => 1e300,
        };
        let _ = write!(s, "MOTION\nFrames: {frames}\nFrame Time: {frame_time}\n");
        // Legs by the planted-foot walk of [`walk::Gait`] (the template's leg lengths are its own).
        let [stance, lift, stride] = self.amplitude.map(f64::from);
        let gait = walk::Gait {
            period: (8.0 + f64::from(self.period % 64)) / 30.0,
            stride: 40.0 + stride / 4.0,
            stance: 0.5 + stance / 1000.0,
            lift: 4.0 + lift / 16.0,
            ..walk::Gait::default()
        };
        for f in 0..frames {
            let t = if matches!(self.extreme(), Extreme::RepeatedFrames) {
                (f / 4) as f64 / 30.0
            } else {
                f as f64 / 30.0
            };
            let legs = [gait.leg(t, 0.0), gait.leg(t, 0.5)];
            let position = axes(gait.pelvis(t)).map(|v| v * units);
            let jitter = |k: usize| {
                if self.jitter.is_empty() {
                    0.0
                } else {
                    f64::from(self.jitter[(f * 7 + k) % self.jitter.len()]) * 0.05
                }
            };
            let mut row: Vec<String> = Vec::new();
            for &i in &order {
                let n = &nodes[i];
                let leg = legs[usize::from(!n.left)];
                // The rotation about the body's lateral axis, degrees.
                let lateral = match n.role {
                    Some(THIGH) => leg.hip,
                    Some(SHIN) => leg.knee,
                    Some(FOOT) => leg.ankle,
                    _ => 0.0,
                };
                let rotation = axes([lateral, 0.0, 0.0]);
                for (k, ch) in n.channels.iter().enumerate() {
                    let axis = match ch.as_bytes()[0] {
                        b'X' => 0,
                        b'Y' => 1,
                        _ => 2,
                    };
                    let mut v = if ch.ends_with("position") {
                        if n.parent.is_none() {
                            position[axis]
                        } else {
                            axes(n.offset)[axis] * units
                        }
                    } else {
                        rotation[axis]
                    };
                    v += jitter(i * 6 + k);
                    if matches!(self.extreme(), Extreme::HugeAngles) && ch.ends_with("rotation") {
                        v *= 1e300;
                    }
                    if matches!(self.extreme(), Extreme::NonNumber) && f == frames / 2 && k == 0 {
                        row.push(["nan", "inf", "-inf", "1e999", "x"][i % 5].to_owned());
                        continue;
                    }
                    row.push(format!("{v}"));
                }
            }
            s.push_str(&row.join(" "));
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use arbitrary::Unstructured;

    #[test]
    fn generated_files_reach_every_stage() {
        let mut x: u64 = 0x2545_F491_4F6C_DD1D;
        for _ in 0..300 {
            let bytes: Vec<u8> = (0..400)
                .map(|_| {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    (x >> 24) as u8
                })
                .collect();
            if let Ok(spec) = Spec::arbitrary_take_rest(Unstructured::new(&bytes)) {
                crate::pipeline::run(spec.to_bvh().as_bytes());
            }
        }
        let c = crate::pipeline::counts();
        eprintln!("{}", crate::pipeline::report());
        assert!(
            c[7] > 0,
            "no generated file reaches the model rebuild: {c:?}"
        );
    }
}
