//! Errors of cycle extraction.

use std::fmt;

/// Why no usable cycle could be cut from a motion.
#[derive(Clone, Debug, PartialEq)]
pub enum CycleError {
    /// An option is out of its valid range.
    BadOption {
        /// The option's field name.
        option: &'static str,
        /// What is wrong with its value.
        problem: String,
    },
    /// The motion holds too few frames to find anything.
    TooShort {
        /// Frames in the motion.
        frames: usize,
        /// Frames needed at least.
        needed: usize,
    },
    /// The positions array does not hold `frames × 21` entries, or the frame time is not positive.
    Malformed {
        /// What is inconsistent.
        problem: String,
    },
    /// A joint position is NaN or infinite.
    NonFinite {
        /// 0-based frame.
        frame: usize,
        /// Canonical joint name.
        joint: &'static str,
    },
    /// The legs have (near) zero length, so no body scale can be measured.
    DegenerateSkeleton {
        /// The measured leg length in cm.
        leg_length: f64,
    },
    /// A foot never strikes the ground: the clip is not locomotion (or the foot is not tracked).
    NoStrikes {
        /// `"left"` or `"right"`.
        foot: &'static str,
        /// How often that foot was seen on the ground.
        contacts: usize,
        /// Clip length in seconds.
        seconds: f64,
    },
    /// Strikes were found, but no left-strike to left-strike span is a usable cycle.
    NoCompleteCycle {
        /// Left-foot strikes found.
        left_strikes: usize,
        /// Right-foot strikes found.
        right_strikes: usize,
        /// Clip length in seconds.
        seconds: f64,
        /// Why each candidate (or the clip as a whole) was rejected.
        reason: String,
    },
}

impl fmt::Display for CycleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CycleError::BadOption { option, problem } => {
                write!(f, "cycle option `{option}`: {problem}")
            }
            CycleError::TooShort { frames, needed } => write!(
                f,
                "motion has {frames} frames; at least {needed} are needed to look for a gait cycle"
            ),
            CycleError::Malformed { problem } => write!(f, "malformed motion: {problem}"),
            CycleError::NonFinite { frame, joint } => {
                write!(f, "position of {joint} in frame {frame} is not a finite number")
            }
            CycleError::DegenerateSkeleton { leg_length } => write!(
                f,
                "legs are {leg_length:.3} cm long: cannot measure the body scale the foot-contact thresholds need"
            ),
            CycleError::NoStrikes {
                foot,
                contacts,
                seconds,
            } => {
                if *contacts == 0 {
                    write!(
                        f,
                        "the {foot} foot never rests on the ground in {seconds:.2} s: no foot contact, not a walk or run"
                    )
                } else {
                    write!(
                        f,
                        "the {foot} foot never lands after a swing in {seconds:.2} s ({contacts} contact(s), none after a lift-off): \
                         not locomotion (standing, gesturing or in place)"
                    )
                }
            }
            CycleError::NoCompleteCycle {
                left_strikes,
                right_strikes,
                seconds,
                reason,
            } => write!(
                f,
                "no complete gait cycle in {seconds:.2} s ({left_strikes} left and {right_strikes} right foot strike(s)): {reason}"
            ),
        }
    }
}

impl std::error::Error for CycleError {}
