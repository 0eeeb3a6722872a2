//! Located BVH parse errors.

use std::fmt;

/// What went wrong while reading a BVH file.
///
/// Texts quoted from the file (`found`, `text`, `name`, ...) are cut to 40 characters when they are
/// stored, so an error about a 1 GB token stays small.
#[derive(Clone, Debug, PartialEq)]
pub enum BvhErrorKind {
    /// The text is empty or holds only whitespace.
    Empty,
    /// The file does not start with `HIERARCHY`.
    MissingHierarchy {
        /// The first word of the file.
        found: String,
    },
    /// A keyword or value other than the expected one(s) was found.
    Unexpected {
        /// What the grammar allows here.
        expected: String,
        /// What the file holds instead.
        found: String,
    },
    /// A line ended before everything it must hold (e.g. the three numbers of an OFFSET).
    LineEnds {
        /// What was still expected on the line.
        expected: String,
    },
    /// The file ended before the hierarchy or the motion header was complete.
    UnexpectedEnd {
        /// What was still expected.
        expected: String,
    },
    /// A `}` with no open joint or End Site block.
    UnbalancedBrace,
    /// `MOTION` or the end of the file reached while joint blocks are still open.
    Unclosed {
        /// How many blocks are still open.
        open: usize,
        /// What was reached (`MOTION` or the end of the file).
        found: String,
    },
    /// A value that should be a number is not one.
    BadNumber {
        /// The text that failed to parse.
        text: String,
    },
    /// A number is NaN or infinite.
    NonFinite {
        /// The text of the value.
        text: String,
    },
    /// An unknown channel name in a CHANNELS line.
    BadChannel {
        /// The unknown name.
        name: String,
    },
    /// A CHANNELS count that disagrees with the names listed.
    ChannelCount {
        /// The declared count.
        declared: usize,
        /// How many names follow.
        listed: usize,
    },
    /// A joint without a name.
    MissingName,
    /// `Frame Time` is zero, negative or implausible (outside [`MIN_FRAME_TIME`](super::MIN_FRAME_TIME)
    /// to [`MAX_FRAME_TIME`](super::MAX_FRAME_TIME) seconds).
    BadFrameTime {
        /// The value read.
        value: f64,
    },
    /// A frame row with the wrong number of values.
    RowLength {
        /// 0-based frame index.
        frame: usize,
        /// Values found on the row.
        found: usize,
        /// Values every row must hold.
        expected: usize,
    },
    /// `Frames:` disagrees with the number of frame rows in the file.
    FrameCount {
        /// The declared count.
        declared: usize,
        /// Rows actually present.
        found: usize,
    },
    /// The hierarchy declares no channels at all.
    NoChannels,
    /// `Frames:` is not a whole number ≥ 0 (a negative count, a fraction, ...).
    BadFrameCount {
        /// The text of the value.
        text: String,
    },
    /// The bytes are text in another encoding than UTF-8 (or not text at all).
    Encoding {
        /// The encoding recognised (`UTF-16LE`, `UTF-16BE`), or what is wrong with the UTF-8.
        found: String,
    },
    /// Joints × frames exceeds what the file's size can honestly hold (see [`parse`](super::parse)).
    TooLarge {
        /// Joints in the hierarchy.
        joints: usize,
        /// Frame rows in the motion.
        frames: usize,
        /// The largest joints × frames allowed for this file.
        limit: usize,
    },
}

/// A BVH error with the place it was found.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhError {
    /// File name, when the caller knows it (see [`BvhError::in_file`]).
    pub file: Option<String>,
    /// 1-based line number.
    pub line: usize,
    /// 1-based column (in characters; a tab counts as one), where it helps.
    pub column: Option<usize>,
    /// The joint being read (in the motion: the joint owning the value), if any.
    pub joint: Option<String>,
    /// What went wrong.
    pub kind: BvhErrorKind,
}

impl BvhError {
    pub(crate) fn new(line: usize, kind: BvhErrorKind) -> Self {
        BvhError {
            file: None,
            line,
            column: None,
            joint: None,
            kind,
        }
    }

    pub(crate) fn at_column(mut self, column: usize) -> Self {
        self.column = Some(column);
        self
    }

    pub(crate) fn in_joint(mut self, joint: Option<&str>) -> Self {
        self.joint = joint.map(snippet);
        self
    }

    /// Attaches the file name so the message names it.
    pub fn in_file(mut self, file: &str) -> Self {
        self.file = Some(file.to_owned());
        self
    }
}

/// Returns `text` cut to at most 40 characters (with `…` when cut), for storing in an error.
pub(crate) fn snippet(text: &str) -> String {
    const MAX: usize = 40;
    match text.char_indices().nth(MAX) {
        None => text.to_owned(),
        Some((cut, _)) => format!("{}…", &text[..cut]),
    }
}

impl fmt::Display for BvhErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BvhErrorKind::Empty => {
                write!(f, "the file is empty (a BVH file starts with HIERARCHY)")
            }
            BvhErrorKind::MissingHierarchy { found } => {
                write!(f, "not a BVH file: expected HIERARCHY, found '{found}'")
            }
            BvhErrorKind::Unexpected { expected, found } => {
                write!(f, "expected {expected}, found '{found}'")
            }
            BvhErrorKind::LineEnds { expected } => {
                write!(f, "line ends early: expected {expected}")
            }
            BvhErrorKind::UnexpectedEnd { expected } => {
                write!(f, "file ends early: expected {expected}")
            }
            BvhErrorKind::UnbalancedBrace => {
                write!(f, "unbalanced '}}': no joint or End Site block is open")
            }
            BvhErrorKind::Unclosed { open, found } => {
                let blocks = if *open == 1 { "block" } else { "blocks" };
                write!(
                    f,
                    "{found} reached with {open} {blocks} still open (missing '}}')"
                )
            }
            BvhErrorKind::BadNumber { text } => write!(f, "not a number: '{text}'"),
            BvhErrorKind::NonFinite { text } => {
                write!(f, "value '{text}' is not a finite number")
            }
            BvhErrorKind::BadChannel { name } => write!(
                f,
                "unknown channel '{name}' (expected Xposition, Yposition, Zposition, Xrotation, \
                 Yrotation or Zrotation)"
            ),
            BvhErrorKind::ChannelCount { declared, listed } => write!(
                f,
                "CHANNELS declares {declared} but lists {listed} channel names"
            ),
            BvhErrorKind::MissingName => write!(f, "joint has no name"),
            BvhErrorKind::BadFrameTime { value } if *value > 0.0 => write!(
                f,
                "Frame Time {value:e} s is implausible: expected {} to {} s ({} to {} frames per second)",
                super::MIN_FRAME_TIME,
                super::MAX_FRAME_TIME,
                1.0 / super::MIN_FRAME_TIME,
                1.0 / super::MAX_FRAME_TIME
            ),
            BvhErrorKind::BadFrameTime { value } => {
                write!(
                    f,
                    "Frame Time must be a positive number of seconds, found {value}"
                )
            }
            BvhErrorKind::BadFrameCount { text } => write!(
                f,
                "Frames: '{text}' is not a frame count (expected a whole number ≥ 0)"
            ),
            BvhErrorKind::Encoding { found } => write!(
                f,
                "the file is {found}, not UTF-8 text (save it as UTF-8)"
            ),
            BvhErrorKind::RowLength {
                frame,
                found,
                expected,
            } => write!(
                f,
                "frame {} has {found} values, expected {expected} (one per channel)",
                frame + 1
            ),
            BvhErrorKind::FrameCount { declared, found } => {
                let rows = if *found == 1 { "row" } else { "rows" };
                write!(
                    f,
                    "header says Frames: {declared} but the file holds {found} frame {rows}"
                )
            }
            BvhErrorKind::NoChannels => write!(f, "the hierarchy declares no channels"),
            BvhErrorKind::TooLarge {
                joints,
                frames,
                limit,
            } => write!(
                f,
                "{joints} joints × {frames} frames exceeds the limit of {limit} joint positions \
                 for a file of this size"
            ),
        }
    }
}

impl fmt::Display for BvhError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{file}: ")?;
        }
        write!(f, "line {}", self.line)?;
        if let Some(c) = self.column {
            write!(f, ", column {c}")?;
        }
        if let Some(j) = &self.joint {
            write!(f, " (joint '{j}')")?;
        }
        write!(f, ": {}", self.kind)
    }
}

impl std::error::Error for BvhError {}
