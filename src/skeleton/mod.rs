//! The canonical skeleton: a fixed set of joints every rig is mapped onto, in centimetres, Y up.

use serde::Serialize;

/// The canonical joints, in this order everywhere (feature layouts, exports, the page).
///
/// The paper used 19 markers; this set is those 19 plus the two collars (clavicles):
/// [`Canonical::MARKERS_19`] lists the paper-style subset.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Canonical {
    /// Root of the body, between the hips.
    Pelvis,
    /// Lower spine.
    Spine,
    /// Upper spine / chest.
    Chest,
    /// Base of the neck.
    Neck,
    /// Head.
    Head,
    /// Left clavicle.
    LeftCollar,
    /// Left shoulder (upper-arm root).
    LeftShoulder,
    /// Left elbow.
    LeftElbow,
    /// Left wrist.
    LeftWrist,
    /// Right clavicle.
    RightCollar,
    /// Right shoulder (upper-arm root).
    RightShoulder,
    /// Right elbow.
    RightElbow,
    /// Right wrist.
    RightWrist,
    /// Left hip (thigh root).
    LeftHip,
    /// Left knee.
    LeftKnee,
    /// Left ankle.
    LeftAnkle,
    /// Left toe.
    LeftToe,
    /// Right hip (thigh root).
    RightHip,
    /// Right knee.
    RightKnee,
    /// Right ankle.
    RightAnkle,
    /// Right toe.
    RightToe,
}

/// Number of canonical joints.
pub const JOINT_COUNT: usize = 21;

impl Canonical {
    /// Every canonical joint in canonical order.
    pub const ALL: [Canonical; JOINT_COUNT] = [
        Canonical::Pelvis,
        Canonical::Spine,
        Canonical::Chest,
        Canonical::Neck,
        Canonical::Head,
        Canonical::LeftCollar,
        Canonical::LeftShoulder,
        Canonical::LeftElbow,
        Canonical::LeftWrist,
        Canonical::RightCollar,
        Canonical::RightShoulder,
        Canonical::RightElbow,
        Canonical::RightWrist,
        Canonical::LeftHip,
        Canonical::LeftKnee,
        Canonical::LeftAnkle,
        Canonical::LeftToe,
        Canonical::RightHip,
        Canonical::RightKnee,
        Canonical::RightAnkle,
        Canonical::RightToe,
    ];

    /// The paper-style 19 markers: every canonical joint but the two collars.
    pub const MARKERS_19: [Canonical; 19] = [
        Canonical::Pelvis,
        Canonical::Spine,
        Canonical::Chest,
        Canonical::Neck,
        Canonical::Head,
        Canonical::LeftShoulder,
        Canonical::LeftElbow,
        Canonical::LeftWrist,
        Canonical::RightShoulder,
        Canonical::RightElbow,
        Canonical::RightWrist,
        Canonical::LeftHip,
        Canonical::LeftKnee,
        Canonical::LeftAnkle,
        Canonical::LeftToe,
        Canonical::RightHip,
        Canonical::RightKnee,
        Canonical::RightAnkle,
        Canonical::RightToe,
    ];

    /// Returns the joint's index in canonical order.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Returns the canonical parent (`None` for the pelvis); bones are (parent, child) pairs.
    pub fn parent(self) -> Option<Canonical> {
        use Canonical::*;
        Some(match self {
            Pelvis => return None,
            Spine | LeftHip | RightHip => Pelvis,
            Chest => Spine,
            Neck | LeftCollar | RightCollar => Chest,
            Head => Neck,
            LeftShoulder => LeftCollar,
            LeftElbow => LeftShoulder,
            LeftWrist => LeftElbow,
            RightShoulder => RightCollar,
            RightElbow => RightShoulder,
            RightWrist => RightElbow,
            LeftKnee => LeftHip,
            LeftAnkle => LeftKnee,
            LeftToe => LeftAnkle,
            RightKnee => RightHip,
            RightAnkle => RightKnee,
            RightToe => RightAnkle,
        })
    }

    /// Returns a short snake_case name (`left_knee`), used in JSON and exported BVH.
    pub fn name(self) -> &'static str {
        use Canonical::*;
        match self {
            Pelvis => "pelvis",
            Spine => "spine",
            Chest => "chest",
            Neck => "neck",
            Head => "head",
            LeftCollar => "left_collar",
            LeftShoulder => "left_shoulder",
            LeftElbow => "left_elbow",
            LeftWrist => "left_wrist",
            RightCollar => "right_collar",
            RightShoulder => "right_shoulder",
            RightElbow => "right_elbow",
            RightWrist => "right_wrist",
            LeftHip => "left_hip",
            LeftKnee => "left_knee",
            LeftAnkle => "left_ankle",
            LeftToe => "left_toe",
            RightHip => "right_hip",
            RightKnee => "right_knee",
            RightAnkle => "right_ankle",
            RightToe => "right_toe",
        }
    }
}

/// A motion on the canonical skeleton: world positions in centimetres, Y up, right-handed.
///
/// Produced from any BVH by the mapping in this module; consumed by [`crate::cycle`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Motion {
    /// Seconds per frame.
    pub frame_time: f64,
    /// Number of frames.
    pub frames: usize,
    /// Frame-major positions: canonical joint `j` of frame `f` is `positions[f * JOINT_COUNT + j]`.
    pub positions: Vec<[f64; 3]>,
}

impl Motion {
    /// Returns the position of canonical joint `j` in frame `f`.
    pub fn at(&self, f: usize, j: Canonical) -> [f64; 3] {
        self.positions[f * JOINT_COUNT + j.index()]
    }

    /// Returns the canonical joint positions of frame `f`.
    pub fn frame(&self, f: usize) -> &[[f64; 3]] {
        &self.positions[f * JOINT_COUNT..(f + 1) * JOINT_COUNT]
    }
}
