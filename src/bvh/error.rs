//! Located BVH parse errors.

use std::fmt;

/// What went wrong while reading a BVH file.
#[derive(Clone, Debug, PartialEq)]
pub enum BvhErrorKind {
    /// The file does not start with `HIERARCHY`.
    MissingHierarchy,
    /// A keyword other than the expected one(s) was found.
    Unexpected {
        /// What the grammar allows here.
        expected: String,
        /// What the file holds instead.
        found: String,
    },
    /// The file ended inside the hierarchy or before the motion header was complete.
    UnexpectedEnd {
        /// What was still expected.
        expected: String,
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
        declared: String,
        /// How many names follow.
        listed: usize,
    },
    /// A joint without a name.
    MissingName,
    /// `Frame Time` is zero, negative or not finite.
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
}

/// A BVH error with the place it was found.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhError {
    /// File name, when the caller knows it (see [`BvhError::in_file`]).
    pub file: Option<String>,
    /// 1-based line number.
    pub line: usize,
    /// 1-based column, where it helps.
    pub column: Option<usize>,
    /// The joint being read, if any.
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
        self.joint = joint.map(str::to_owned);
        self
    }

    /// Attaches the file name so the message names it.
    pub fn in_file(mut self, file: &str) -> Self {
        self.file = Some(file.to_owned());
        self
    }
}

impl fmt::Display for BvhErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BvhErrorKind::MissingHierarchy => write!(f, "not a BVH file: expected HIERARCHY"),
            BvhErrorKind::Unexpected { expected, found } => {
                write!(f, "expected {expected}, found {}", shorten(found))
            }
            BvhErrorKind::UnexpectedEnd { expected } => {
                write!(f, "file ends early: expected {expected}")
            }
            BvhErrorKind::BadNumber { text } => write!(f, "not a number: {}", shorten(text)),
            BvhErrorKind::NonFinite { text } => {
                write!(f, "value {} is not a finite number", shorten(text))
            }
            BvhErrorKind::BadChannel { name } => write!(
                f,
                "unknown channel {} (expected X/Y/Z position or rotation)",
                shorten(name)
            ),
            BvhErrorKind::ChannelCount { declared, listed } => write!(
                f,
                "CHANNELS declares {} but lists {listed} channel names",
                shorten(declared)
            ),
            BvhErrorKind::MissingName => write!(f, "joint has no name"),
            BvhErrorKind::BadFrameTime { value } => {
                write!(
                    f,
                    "Frame Time must be a positive number of seconds, found {value}"
                )
            }
            BvhErrorKind::RowLength {
                frame,
                found,
                expected,
            } => write!(
                f,
                "frame {} has {found} values, expected {expected} (one per channel)",
                frame + 1
            ),
            BvhErrorKind::FrameCount { declared, found } => write!(
                f,
                "header says Frames: {declared} but the file holds {found} frame rows"
            ),
            BvhErrorKind::NoChannels => write!(f, "the hierarchy declares no channels"),
        }
    }
}

/// Keeps hostile input (a 1 GB token) out of error messages.
fn shorten(text: &str) -> String {
    const MAX: usize = 40;
    if text.chars().count() <= MAX {
        format!("'{text}'")
    } else {
        let head: String = text.chars().take(MAX).collect();
        format!("'{head}…'")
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
            write!(f, " (joint {})", shorten(j))?;
        }
        write!(f, ": {}", self.kind)
    }
}

impl std::error::Error for BvhError {}
