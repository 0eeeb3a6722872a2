//! The model's error type.

use std::fmt;

/// Everything that can go wrong while labelling files, building a data tensor or fitting and using a
/// signature model. Each variant says where (pattern position, file, mode, shape).
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    /// A label pattern does not parse; `at` is the 0-based character position in the pattern.
    Pattern {
        /// The pattern as given.
        pattern: String,
        /// Character position of the problem.
        at: usize,
        /// What is wrong.
        reason: String,
    },
    /// A file name does not match the label pattern.
    Label {
        /// The file name (without directories).
        file: String,
        /// The pattern it was matched against.
        pattern: String,
        /// Why it does not match.
        reason: String,
    },
    /// The corpus cannot form the requested tensor (missing or duplicated cells, unknown mode, ...).
    Corpus(String),
    /// A feature vector has the wrong length.
    Dimension {
        /// Which vector (file name, "observed action 2", ...).
        what: String,
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// An index (action, person, cell) is out of range.
    Index {
        /// Which mode or list the index is for.
        what: String,
        /// The index given.
        index: usize,
        /// Number of valid entries.
        len: usize,
    },
    /// The model's options do not fit the data (rank larger than the mode, negative ridge, ...).
    Options(String),
    /// A numeric problem: non-finite input or a failed decomposition.
    Numeric(String),
    /// The tensor algebra failed.
    Tensor(String),
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::Pattern {
                pattern,
                at,
                reason,
            } => write!(f, "label pattern '{pattern}', at character {at}: {reason}"),
            ModelError::Label {
                file,
                pattern,
                reason,
            } => write!(
                f,
                "file '{file}' does not match label pattern '{pattern}': {reason}"
            ),
            ModelError::Corpus(m) => write!(f, "corpus: {m}"),
            ModelError::Dimension {
                what,
                expected,
                found,
            } => write!(
                f,
                "{what}: expected {expected} feature values, found {found}"
            ),
            ModelError::Index { what, index, len } => {
                write!(f, "{what} index {index} out of range (0..{len})")
            }
            ModelError::Options(m) => write!(f, "model options: {m}"),
            ModelError::Numeric(m) => write!(f, "numeric: {m}"),
            ModelError::Tensor(m) => write!(f, "tensor: {m}"),
        }
    }
}

impl std::error::Error for ModelError {}
