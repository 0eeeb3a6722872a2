//! Errors of feature building, decoding, playback and export.

use crate::cycle::CycleError;
use crate::skeleton::SkeletonError;
use std::fmt;

/// What went wrong turning a clip into features or features back into motion.
#[derive(Clone, Debug, PartialEq)]
pub enum MotionError {
    /// The file could not be mapped onto the canonical skeleton.
    Skeleton(SkeletonError),
    /// No usable cycle could be cut from the clip.
    Cycle(CycleError),
    /// A vector or array has the wrong size.
    Shape {
        /// What was measured.
        what: &'static str,
        /// The size the layout needs.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// A feature value is NaN or infinite.
    NonFinite {
        /// Index of the first such value.
        index: usize,
    },
    /// The decoded cycle duration is not positive.
    BadDuration {
        /// The decoded duration, seconds.
        seconds: f64,
    },
    /// A joint's mirror partner is not in the layout, so the layout cannot be mirrored.
    NoMirror {
        /// The joint whose partner is missing.
        joint: &'static str,
    },
    /// A feature scale is not a positive finite number.
    BadScales {
        /// What is wrong, naming the scale.
        problem: String,
    },
    /// A given bone length is not a positive finite number.
    BadBoneLength {
        /// The bone's child joint name (the bone runs from its parent to it).
        bone: &'static str,
        /// The value given.
        value: f64,
    },
}

impl fmt::Display for MotionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MotionError::Skeleton(e) => write!(f, "{e}"),
            MotionError::Cycle(e) => write!(f, "{e}"),
            MotionError::Shape {
                what,
                expected,
                found,
            } => write!(
                f,
                "{what} holds {found} values; the layout needs {expected}"
            ),
            MotionError::NonFinite { index } => {
                write!(f, "feature value {index} is not a finite number")
            }
            MotionError::BadDuration { seconds } => {
                write!(f, "decoded cycle duration {seconds} s is not positive")
            }
            MotionError::NoMirror { joint } => write!(
                f,
                "the layout holds {joint} but not its mirror partner, so it cannot be mirrored"
            ),
            MotionError::BadScales { problem } => write!(f, "feature scales: {problem}"),
            MotionError::BadBoneLength { bone, value } => write!(
                f,
                "bone length to {bone} is {value}; it must be a positive number of cm"
            ),
        }
    }
}

impl std::error::Error for MotionError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            MotionError::Skeleton(e) => Some(e),
            MotionError::Cycle(e) => Some(e),
            _ => None,
        }
    }
}

impl From<CycleError> for MotionError {
    fn from(e: CycleError) -> Self {
        MotionError::Cycle(e)
    }
}

impl From<SkeletonError> for MotionError {
    fn from(e: SkeletonError) -> Self {
        MotionError::Skeleton(e)
    }
}
