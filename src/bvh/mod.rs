//! BVH motion files: parsing, writing and forward kinematics.
//!
//! A [`Bvh`] holds the joint hierarchy (joints in file order, every parent before its children) and the
//! motion as one flat, frame-major array of channel values. Parsing never panics and never allocates
//! by a size the file merely claims; every error carries the line (and column and joint where
//! useful) it was found on. See [`parse`] for the accepted grammar and its limits.
//!
//! Conventions (the ones the real files need; see the shared data README for why they matter):
//! - a joint's position channels *replace* the matching components of its OFFSET (the joint's whole
//!   local translation), and components without a channel keep the OFFSET value. three.js's
//!   `BVHLoader` instead adds the channel values to OFFSET, which puts the hips of the Bandai files
//!   near 186 cm instead of 90 cm;
//! - rotation channels are in degrees and compose intrinsically in file order: channels
//!   `Zrotation Xrotation Yrotation` give the local rotation `Rz · Rx · Ry`;
//! - world positions are in file units and file axes (see [`Positions`]).

mod error;
mod fk;
mod parse;
mod write;

pub use error::{BvhError, BvhErrorKind};
pub(crate) use fk::end_site_world;
pub use fk::Positions;
pub use parse::{parse, parse_with_progress, text_of, MAX_FRAME_TIME, MIN_FRAME_TIME};
pub use write::write;

use serde::Serialize;

/// One animation channel of a joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Channel {
    /// Translation along the parent's X axis.
    Xposition,
    /// Translation along the parent's Y axis.
    Yposition,
    /// Translation along the parent's Z axis.
    Zposition,
    /// Rotation about the local X axis, degrees.
    Xrotation,
    /// Rotation about the local Y axis, degrees.
    Yrotation,
    /// Rotation about the local Z axis, degrees.
    Zrotation,
}

impl Channel {
    /// Returns the channel's name as BVH writes it.
    pub fn name(self) -> &'static str {
        match self {
            Channel::Xposition => "Xposition",
            Channel::Yposition => "Yposition",
            Channel::Zposition => "Zposition",
            Channel::Xrotation => "Xrotation",
            Channel::Yrotation => "Yrotation",
            Channel::Zrotation => "Zrotation",
        }
    }

    /// Parses a channel name, ignoring ASCII case.
    pub fn from_name(name: &str) -> Option<Channel> {
        const ALL: [Channel; 6] = [
            Channel::Xposition,
            Channel::Yposition,
            Channel::Zposition,
            Channel::Xrotation,
            Channel::Yrotation,
            Channel::Zrotation,
        ];
        ALL.into_iter()
            .find(|c| c.name().eq_ignore_ascii_case(name))
    }

    /// Returns the axis index (0 = X, 1 = Y, 2 = Z).
    pub fn axis(self) -> usize {
        match self {
            Channel::Xposition | Channel::Xrotation => 0,
            Channel::Yposition | Channel::Yrotation => 1,
            Channel::Zposition | Channel::Zrotation => 2,
        }
    }

    /// Tells whether this is a translation channel.
    pub fn is_position(self) -> bool {
        matches!(
            self,
            Channel::Xposition | Channel::Yposition | Channel::Zposition
        )
    }
}

/// One joint of the hierarchy.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Joint {
    /// Name as written after ROOT/JOINT (may hold spaces and colons, e.g. `mixamorig:Hips`).
    pub name: String,
    /// Index of the parent joint in [`Bvh::joints`]; `None` for a root.
    pub parent: Option<usize>,
    /// Rest translation from the parent, in file units.
    pub offset: [f64; 3],
    /// Channels in file order.
    pub channels: Vec<Channel>,
    /// Index of this joint's first channel within a frame row.
    pub first_channel: usize,
    /// OFFSET of the joint's `End Site`, when it has one.
    pub end_site: Option<[f64; 3]>,
    /// Line of the file where the joint was declared (1-based; 0 for joints built in code).
    pub line: usize,
}

/// A parsed BVH file: hierarchy plus motion.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bvh {
    /// Joints in file order; a parent always comes before its children.
    pub joints: Vec<Joint>,
    /// Seconds per frame (> 0).
    pub frame_time: f64,
    /// Number of values in one frame row (sum of all joints' channels).
    pub channel_count: usize,
    /// Channel values, frame-major: value `c` of frame `f` is `motion[f * channel_count + c]`.
    pub motion: Vec<f64>,
}

impl Bvh {
    /// Returns the number of frames.
    pub fn frame_count(&self) -> usize {
        self.motion
            .len()
            .checked_div(self.channel_count)
            .unwrap_or_default()
    }

    /// Returns the frame rate in frames per second.
    pub fn fps(&self) -> f64 {
        1.0 / self.frame_time
    }

    /// Returns the channel values of frame `f`.
    ///
    /// Panics when `f` is not below [`Bvh::frame_count`].
    pub fn frame(&self, f: usize) -> &[f64] {
        &self.motion[f * self.channel_count..(f + 1) * self.channel_count]
    }

    /// Returns the index of the joint with this exact name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Returns the indices of the children of joint `j`.
    pub fn children(&self, j: usize) -> impl Iterator<Item = usize> + '_ {
        self.joints
            .iter()
            .enumerate()
            .filter(move |(_, c)| c.parent == Some(j))
            .map(|(i, _)| i)
    }

    /// Computes world joint positions for every frame (see [`Positions`]).
    pub fn world_positions(&self) -> Positions {
        fk::world_positions(self)
    }
}
