//! Errors of the canonical mapping.

use std::fmt;

/// Why a rig could not be mapped onto the canonical skeleton.
#[derive(Clone, Debug, PartialEq)]
pub enum SkeletonError {
    /// The hierarchy has no joints.
    Empty,
    /// Fewer limb ends than two feet, two hands and a head.
    TooFewLimbEnds {
        /// Root joint of the hierarchy.
        root: String,
        /// Names of the limb ends (joints without children) found.
        found: Vec<String>,
    },
    /// No two leg chains branch apart from the torso.
    NoLegs {
        /// Root joint of the hierarchy.
        root: String,
        /// The limb ends considered.
        ends: Vec<String>,
    },
    /// A limb chain lacks joints for the canonical roles it must fill.
    ChainTooShort {
        /// Which chain (`left leg`, `spine and head`, ...).
        chain: String,
        /// Joint the chain starts below.
        base: String,
        /// Joints of the chain, in order.
        joints: Vec<String>,
        /// The roles needed.
        needs: String,
    },
    /// A hierarchy built in code that no parser would produce.
    Malformed {
        /// The offending joint.
        joint: String,
        /// What is wrong with it.
        problem: String,
    },
    /// The joints found for the body have no size (every bone of zero length).
    Degenerate {
        /// Root joint of the hierarchy.
        root: String,
    },
}

impl fmt::Display for SkeletonError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SkeletonError::Empty => write!(f, "the hierarchy has no joints"),
            SkeletonError::TooFewLimbEnds { root, found } => write!(
                f,
                "only {} limb end(s) below '{root}' ({}): a body needs two legs, two arms and a head",
                found.len(),
                list(found)
            ),
            SkeletonError::NoLegs { root, ends } => write!(
                f,
                "no pair of leg chains found below '{root}' (limb ends: {}): two legs must branch \
                 apart from the chain carrying the arms and head",
                list(ends)
            ),
            SkeletonError::ChainTooShort {
                chain,
                base,
                joints,
                needs,
            } => write!(
                f,
                "the {chain} chain below '{base}' ({}) cannot hold {needs}",
                list(joints)
            ),
            SkeletonError::Malformed { joint, problem } => {
                write!(f, "malformed hierarchy: joint '{joint}' {problem}")
            }
            SkeletonError::Degenerate { root } => {
                write!(f, "the body below '{root}' has no size: every bone has zero length")
            }
        }
    }
}

impl std::error::Error for SkeletonError {}

/// Joins names for a message, quoting each and eliding long lists.
fn list(names: &[String]) -> String {
    const SHOWN: usize = 8;
    let mut s: Vec<String> = names.iter().take(SHOWN).map(|n| format!("'{n}'")).collect();
    if names.len() > SHOWN {
        s.push(format!("… {} more", names.len() - SHOWN));
    }
    if s.is_empty() {
        "none".into()
    } else {
        s.join(", ")
    }
}
