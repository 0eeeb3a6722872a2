//! The result of mapping a rig: where each canonical joint comes from, units, axes, sides.

use super::{Canonical, JOINT_COUNT};
use serde::Serialize;

/// Where one canonical joint's position comes from.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Source {
    /// The world position of a source joint.
    Joint {
        /// Index in [`crate::bvh::Bvh::joints`].
        index: usize,
        /// The joint's name in the file.
        name: String,
    },
    /// A point on the way from a source joint to its End Site: `joint + fraction · (end − joint)`.
    ///
    /// Used for a toe when the ankle is a chain end (the End Site is the toe tip; the ball of the
    /// foot lies about [`TOE_FRACTION`] of the way to it).
    EndSite {
        /// Index of the joint owning the End Site.
        index: usize,
        /// The joint's name in the file.
        name: String,
        /// Fraction of the way from the joint to its End Site.
        fraction: f64,
    },
    /// Derived from other canonical joints (the rig has no joint for it).
    Derived(Derivation),
}

/// How a canonical joint missing from the rig is placed.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "rule", rename_all = "snake_case")]
pub enum Derivation {
    /// `from + t · (to − from)`.
    Between {
        /// Start joint.
        from: Canonical,
        /// End joint.
        to: Canonical,
        /// Fraction of the way.
        t: f64,
    },
    /// In front of the ankle along the body's facing (from the hip line) and below it, in cm.
    ForwardOfAnkle {
        /// The ankle it hangs from.
        ankle: Canonical,
        /// Distance forward, cm.
        forward_cm: f64,
        /// Distance down, cm.
        down_cm: f64,
    },
}

/// Fraction of the ankle→toe-tip segment where the canonical toe (ball of the foot) is placed.
pub const TOE_FRACTION: f64 = 0.7;

/// One canonical joint and its source.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointSource {
    /// The canonical joint.
    pub joint: Canonical,
    /// Where its position comes from.
    pub source: Source,
}

/// Length unit of a file, found from the body's size.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UnitKind {
    /// Millimetres.
    Millimetre,
    /// Centimetres.
    Centimetre,
    /// Inches.
    Inch,
    /// CMU ASF units: 1 unit = 1/0.45 inch = 5.644 cm.
    CmuUnit,
    /// Metres.
    Metre,
    /// None fits: the body is scaled to [`super::detect::DEFAULT_STATURE_CM`].
    ScaledToHeight,
}

impl UnitKind {
    /// Returns a short human name.
    pub fn name(self) -> &'static str {
        match self {
            UnitKind::Millimetre => "mm",
            UnitKind::Centimetre => "cm",
            UnitKind::Inch => "inch",
            UnitKind::CmuUnit => "CMU unit (1/0.45 inch)",
            UnitKind::Metre => "m",
            UnitKind::ScaledToHeight => "unknown (scaled to 170 cm body height)",
        }
    }
}

/// Units of a file and the factor to centimetres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Units {
    /// The unit found.
    pub kind: UnitKind,
    /// File units × `scale_to_cm` = centimetres.
    pub scale_to_cm: f64,
}

/// The file axis pointing up (against gravity).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum UpAxis {
    /// +X up.
    X,
    /// +Y up (the BVH custom).
    Y,
    /// +Z up (3ds Max, some exporters).
    Z,
    /// −X up.
    NegX,
    /// −Y up.
    NegY,
    /// −Z up.
    NegZ,
}

impl UpAxis {
    /// Returns the signed axis as a unit vector in file coordinates.
    pub fn vector(self) -> [f64; 3] {
        match self {
            UpAxis::X => [1.0, 0.0, 0.0],
            UpAxis::Y => [0.0, 1.0, 0.0],
            UpAxis::Z => [0.0, 0.0, 1.0],
            UpAxis::NegX => [-1.0, 0.0, 0.0],
            UpAxis::NegY => [0.0, -1.0, 0.0],
            UpAxis::NegZ => [0.0, 0.0, -1.0],
        }
    }

    /// Returns the proper rotation (rows) taking this axis to +Y.
    pub fn to_y_up(self) -> [[f64; 3]; 3] {
        match self {
            UpAxis::Y => [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            UpAxis::Z => [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]],
            UpAxis::NegY => [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]],
            UpAxis::NegZ => [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
            UpAxis::X => [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
            UpAxis::NegX => [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        }
    }
}

/// How left and right were told apart for a limb pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SideBasis {
    /// Side markers in the joint names (`Left…`, `_L`, `.R`, `l…`).
    Names,
    /// Geometry: the left limb is on the side `up × facing`.
    Geometry,
}

/// Side decisions for legs and arms.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Sides {
    /// How the legs were sided.
    pub legs: SideBasis,
    /// How the arms were sided.
    pub arms: SideBasis,
}

/// A rig mapped onto the canonical skeleton.
///
/// File coordinates become canonical ones as `p_cm = R · (scale_to_cm · p)`, then X negated when
/// [`Mapping::mirrored`], then `floor_cm` subtracted from Y (see [`Mapping::to_canonical`]):
/// centimetres, Y up, right-handed, the floor at y = 0, horizontal origin kept.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mapping {
    /// One entry per canonical joint, in canonical order.
    pub joints: Vec<JointSource>,
    /// Units found.
    pub units: Units,
    /// Up axis found.
    pub up: UpAxis,
    /// Rotation (rows) taking file axes to Y up.
    pub rotation: [[f64; 3]; 3],
    /// How sides were decided.
    pub sides: Sides,
    /// Names and geometry disagreed on sides: the file is left-handed and was mirrored (X negated).
    pub mirrored: bool,
    /// Body height estimated from the leg bones, cm (standing stature, floor to crown).
    pub stature_cm: f64,
    /// Height (cm, after scaling and rotation) moved to y = 0: where the lowest foot joint rests,
    /// or 0 when the file's own floor was plausible and kept.
    pub floor_cm: f64,
    /// Index of the hierarchy's root joint.
    pub root: usize,
    /// Source joints no canonical joint comes from (dummies, fingers, twist bones, extra spine).
    pub unused: Vec<String>,
}

impl Mapping {
    /// Returns the source of canonical joint `c`.
    pub fn source(&self, c: Canonical) -> &Source {
        &self.joints[c.index()].source
    }

    /// Returns the source joint's name when `c` comes from a joint (or its End Site).
    pub fn source_name(&self, c: Canonical) -> Option<&str> {
        match self.source(c) {
            Source::Joint { name, .. } | Source::EndSite { name, .. } => Some(name),
            Source::Derived(_) => None,
        }
    }

    /// Returns the canonical joints that are derived rather than read from a joint.
    pub fn derived(&self) -> Vec<Canonical> {
        self.joints
            .iter()
            .filter(|j| matches!(j.source, Source::Derived(_)))
            .map(|j| j.joint)
            .collect()
    }

    /// Converts a point in file units and axes to canonical coordinates (cm, Y up, floor at 0).
    pub fn to_canonical(&self, p: [f64; 3]) -> [f64; 3] {
        let s = self.units.scale_to_cm;
        let r = &self.rotation;
        let mut q = [0.0; 3];
        for (k, row) in r.iter().enumerate() {
            q[k] = s * (row[0] * p[0] + row[1] * p[1] + row[2] * p[2]);
        }
        if self.mirrored {
            q[0] = -q[0];
        }
        q[1] -= self.floor_cm;
        q
    }

    /// Fills the derived joints of one canonical frame whose other joints are set.
    pub(crate) fn fill_derived(&self, frame: &mut [[f64; 3]; JOINT_COUNT]) {
        // Spine chain first, then collars (may use a derived neck), then toes (use the hips).
        for c in DERIVE_ORDER {
            if let Source::Derived(d) = self.source(c) {
                frame[c.index()] = match d {
                    Derivation::Between { from, to, t } => {
                        lerp(frame[from.index()], frame[to.index()], *t)
                    }
                    Derivation::ForwardOfAnkle {
                        ankle,
                        forward_cm,
                        down_cm,
                    } => {
                        let a = frame[ankle.index()];
                        let f = facing(frame);
                        [
                            a[0] + forward_cm * f[0],
                            a[1] - down_cm,
                            a[2] + forward_cm * f[2],
                        ]
                    }
                };
            }
        }
    }
}

const DERIVE_ORDER: [Canonical; 7] = [
    Canonical::Spine,
    Canonical::Chest,
    Canonical::Neck,
    Canonical::LeftCollar,
    Canonical::RightCollar,
    Canonical::LeftToe,
    Canonical::RightToe,
];

/// Returns `a + t (b − a)`.
pub(crate) fn lerp(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [
        a[0] + t * (b[0] - a[0]),
        a[1] + t * (b[1] - a[1]),
        a[2] + t * (b[2] - a[2]),
    ]
}

/// Returns the horizontal unit facing of a canonical frame: `across × up` with across = right→left hip.
pub(crate) fn facing(frame: &[[f64; 3]; JOINT_COUNT]) -> [f64; 3] {
    let l = frame[Canonical::LeftHip.index()];
    let r = frame[Canonical::RightHip.index()];
    // across × (0, 1, 0) = (−across_z, 0, across_x).
    let (ax, az) = (l[0] - r[0], l[2] - r[2]);
    let n = (ax * ax + az * az).sqrt();
    if n > 1e-9 {
        [-az / n, 0.0, ax / n]
    } else {
        [0.0, 0.0, 1.0]
    }
}
