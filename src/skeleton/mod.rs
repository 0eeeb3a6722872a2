//! The canonical skeleton: a fixed set of joints every rig is mapped onto, in centimetres, Y up.
//!
//! [`map`] finds, in any BVH rig, which joints play the canonical roles (by names where they are
//! telling, by topology and proportions where not), the file's length unit and up axis, and the
//! body's left and right (see [`detect`] for the method). [`Motion::from_bvh`] then gives the
//! canonical world positions per frame.
//!
//! Canonical coordinates: centimetres, Y up, right-handed, the floor at y = 0 (where the lowest
//! foot joint rests), the file's horizontal origin kept. The pelvis is the joint where the legs and
//! the spine branch (the hips joint, not a dummy root above it); hips are the thigh roots, knees,
//! ankles, shoulders (upper-arm roots), elbows and wrists their joints; the toe is the toe-base /
//! ball joint; the head is the head joint (skull base), not the head top.

mod chain;
pub mod detect;
mod error;
mod mapping;
mod names;

pub use error::SkeletonError;
pub use mapping::{
    Derivation, JointSource, Mapping, SideBasis, Sides, Source, UnitKind, Units, UpAxis,
    TOE_FRACTION,
};

use crate::bvh::Bvh;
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

    /// Returns the joint's mirror image across the body's sagittal plane: left and right swapped,
    /// the joints on the midline (pelvis, spine, chest, neck, head) unchanged.
    pub fn mirror(self) -> Canonical {
        use Canonical::*;
        match self {
            Pelvis | Spine | Chest | Neck | Head => self,
            LeftCollar => RightCollar,
            LeftShoulder => RightShoulder,
            LeftElbow => RightElbow,
            LeftWrist => RightWrist,
            RightCollar => LeftCollar,
            RightShoulder => LeftShoulder,
            RightElbow => LeftElbow,
            RightWrist => LeftWrist,
            LeftHip => RightHip,
            LeftKnee => RightKnee,
            LeftAnkle => RightAnkle,
            LeftToe => RightToe,
            RightHip => LeftHip,
            RightKnee => LeftKnee,
            RightAnkle => LeftAnkle,
            RightToe => LeftToe,
        }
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

/// Checks what the parser guarantees but a [`Bvh`] built in code may break: parents come before
/// their children and channels lie inside the frame row.
fn check(bvh: &Bvh) -> Result<(), SkeletonError> {
    for (j, joint) in bvh.joints.iter().enumerate() {
        let problem = match joint.parent {
            Some(p) if p >= j => Some(format!("has parent index {p}, not an earlier joint")),
            _ if joint.first_channel.saturating_add(joint.channels.len()) > bvh.channel_count => {
                Some(format!(
                    "has channels from {} on, beyond the {} of a frame row",
                    joint.first_channel, bvh.channel_count
                ))
            }
            _ => None,
        };
        if let Some(problem) = problem {
            return Err(SkeletonError::Malformed {
                joint: joint.name.clone(),
                problem,
            });
        }
    }
    Ok(())
}

/// Returns `bvh` itself, or a one-frame copy in its rest pose (OFFSETs, no rotation) when it has
/// no frames, so that geometry is always available.
fn with_frames(bvh: &Bvh) -> std::borrow::Cow<'_, Bvh> {
    if bvh.frame_count() > 0 {
        return std::borrow::Cow::Borrowed(bvh);
    }
    let mut row = vec![0.0; bvh.channel_count];
    for joint in &bvh.joints {
        for (k, ch) in joint.channels.iter().enumerate() {
            if ch.is_position() {
                if let Some(v) = row.get_mut(joint.first_channel + k) {
                    *v = joint.offset[ch.axis()];
                }
            }
        }
    }
    let mut rest = bvh.clone();
    rest.motion = row;
    std::borrow::Cow::Owned(rest)
}

/// Maps a rig onto the canonical skeleton: which joint plays each canonical role, units, up axis,
/// sides (see [`detect`]).
pub fn map(bvh: &Bvh) -> Result<Mapping, SkeletonError> {
    check(bvh)?;
    let geo = with_frames(bvh);
    let positions = geo.world_positions();
    detect::map_positions(&geo, &positions)
}

impl Motion {
    /// Maps `bvh` (see [`map`]) and returns its canonical world positions for every frame, with
    /// the mapping used.
    pub fn from_bvh(bvh: &Bvh) -> Result<(Motion, Mapping), SkeletonError> {
        check(bvh)?;
        let geo = with_frames(bvh);
        let positions = geo.world_positions();
        let mapping = detect::map_positions(&geo, &positions)?;
        let frames = bvh.frame_count();
        let mut out = Vec::with_capacity(frames * JOINT_COUNT);
        for f in 0..frames {
            out.extend_from_slice(&detect::canonical_frame(&mapping, bvh, &positions, f));
        }
        Ok((
            Motion {
                frame_time: bvh.frame_time,
                frames,
                positions: out,
            },
            mapping,
        ))
    }
}
