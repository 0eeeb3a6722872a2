//! Errors of cycle extraction.

use serde::Serialize;
use std::fmt;

/// Why a clip whose feet were tracked is not locomotion.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum NotLocomotion {
    /// The feet step, but no strike-to-strike span carries the body anywhere.
    InPlace {
        /// The largest root travel of a candidate span, cm.
        travel: f64,
        /// The body's leg length, cm.
        leg_length: f64,
    },
    /// The body travels, but its feet do not take turns in stance: one stays planted while the
    /// other steps, or both leave and land together.
    FeetDoNotAlternate {
        /// Fraction of the cycles' frames with both feet on the ground.
        double_support: f64,
        /// Fraction of the cycles' frames with neither foot on the ground.
        flight: f64,
    },
    /// The body turns on the spot (a dance, a pirouette, an in-place loop): its facing changes by
    /// more per cycle than any walk along a curve.
    Spins {
        /// Facing change per cycle, degrees (positive to the left).
        degrees_per_cycle: f64,
    },
}

impl fmt::Display for NotLocomotion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NotLocomotion::InPlace { travel, leg_length } => write!(
                f,
                "the feet step but the body stays in place (at most {travel:.0} cm per cycle, {:.2} leg lengths)",
                travel / leg_length.max(1e-9)
            ),
            NotLocomotion::FeetDoNotAlternate {
                double_support,
                flight,
            } => write!(
                f,
                "the feet do not take turns on the ground (both down {:.0} % and both up {:.0} % of the time)",
                100.0 * double_support,
                100.0 * flight
            ),
            NotLocomotion::Spins { degrees_per_cycle } => write!(
                f,
                "the body turns on the spot ({:.0}° per cycle), it does not walk along a path",
                degrees_per_cycle.abs()
            ),
        }
    }
}

/// Why no usable cycle could be cut from a motion.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "error", rename_all = "snake_case")]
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
    /// The clip is not locomotion (in place, a dance, a gesture, a fight), for the reason given.
    NotLocomotion {
        /// What shows it.
        reason: NotLocomotion,
        /// Clip length in seconds.
        seconds: f64,
    },
}

impl CycleError {
    /// Tells whether the clip was refused for not being locomotion (rather than for being
    /// malformed or too short): [`CycleError::NotLocomotion`], or a foot that never lands after
    /// a swing ([`CycleError::NoStrikes`] with contacts).
    pub fn is_not_locomotion(&self) -> bool {
        matches!(
            self,
            CycleError::NotLocomotion { .. } | CycleError::NoStrikes { contacts: 1.., .. }
        )
    }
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
            CycleError::NotLocomotion { reason, seconds } => {
                write!(f, "not locomotion ({seconds:.2} s): {reason}")
            }
        }
    }
}

impl std::error::Error for CycleError {}
