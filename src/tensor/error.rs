//! The tensor module's error type.

use std::fmt;

/// Describes why a tensor operation could not run; every variant names the mode and shapes involved.
#[derive(Debug, Clone, PartialEq)]
pub enum TensorError {
    /// The shape has no modes at all.
    NoModes,
    /// A mode has size zero.
    EmptyMode {
        /// The offending mode (0-based).
        mode: usize,
        /// The full shape.
        shape: Vec<usize>,
    },
    /// The product of the mode sizes does not fit in `usize`.
    TooLarge {
        /// The full shape.
        shape: Vec<usize>,
    },
    /// The data length differs from the product of the mode sizes.
    DataLength {
        /// The shape.
        shape: Vec<usize>,
        /// Product of the mode sizes.
        expected: usize,
        /// Length of the data given.
        actual: usize,
    },
    /// Two tensors that must have the same shape do not.
    ShapeMismatch {
        /// The shape required.
        expected: Vec<usize>,
        /// The shape given.
        actual: Vec<usize>,
    },
    /// A mode index is not below the tensor order.
    ModeOutOfRange {
        /// The mode asked for.
        mode: usize,
        /// The tensor order.
        order: usize,
    },
    /// A matrix has the wrong shape for an operation along a mode.
    MatrixShape {
        /// The operation ("mode product", "fold", ...).
        operation: &'static str,
        /// The mode (0-based).
        mode: usize,
        /// The tensor shape involved.
        shape: Vec<usize>,
        /// The shape the matrix should have (`None` where a dimension is free).
        expected: (Option<usize>, Option<usize>),
        /// The matrix's shape.
        actual: (usize, usize),
    },
    /// The number of per-mode values (ranks, factors) differs from the tensor order.
    ModeCount {
        /// What was counted ("ranks", "factors").
        what: &'static str,
        /// The tensor order.
        order: usize,
        /// How many were given.
        actual: usize,
    },
    /// A requested rank is zero or larger than the mode allows.
    Rank {
        /// The mode (0-based).
        mode: usize,
        /// The rank asked for.
        rank: usize,
        /// The largest admissible rank, `min(I_n, Π_{k≠n} I_k)`.
        max: usize,
    },
    /// A tolerance or option is not a finite non-negative number.
    BadOption {
        /// The option's name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The tensor holds a NaN or an infinity.
    NonFinite {
        /// Multi-index of the first such entry.
        index: Vec<usize>,
        /// The value found.
        value: f64,
    },
}

/// Formats a shape as `3×4×2`.
pub(crate) fn shape_string(shape: &[usize]) -> String {
    let parts: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    parts.join("×")
}

fn dim_string(d: Option<usize>) -> String {
    d.map_or_else(|| "any".to_string(), |d| d.to_string())
}

impl fmt::Display for TensorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TensorError::NoModes => write!(f, "a tensor needs at least one mode"),
            TensorError::EmptyMode { mode, shape } => write!(
                f,
                "mode {mode} of shape {} has size 0; every mode needs at least one entry",
                shape_string(shape)
            ),
            TensorError::TooLarge { shape } => {
                write!(
                    f,
                    "shape {} has more entries than fit in memory",
                    shape_string(shape)
                )
            }
            TensorError::DataLength {
                shape,
                expected,
                actual,
            } => write!(
                f,
                "shape {} needs {expected} values but {actual} were given",
                shape_string(shape)
            ),
            TensorError::ShapeMismatch { expected, actual } => write!(
                f,
                "shapes differ: expected {}, got {}",
                shape_string(expected),
                shape_string(actual)
            ),
            TensorError::ModeOutOfRange { mode, order } => write!(
                f,
                "mode {mode} does not exist in a tensor of order {order} (modes are 0..{order})"
            ),
            TensorError::MatrixShape {
                operation,
                mode,
                shape,
                expected,
                actual,
            } => write!(
                f,
                "{operation} along mode {mode} of a {} tensor needs a {}×{} matrix, got {}×{}",
                shape_string(shape),
                dim_string(expected.0),
                dim_string(expected.1),
                actual.0,
                actual.1
            ),
            TensorError::ModeCount {
                what,
                order,
                actual,
            } => write!(
                f,
                "{actual} {what} given for a tensor of order {order}; need one per mode"
            ),
            TensorError::Rank { mode, rank, max } => write!(
                f,
                "rank {rank} for mode {mode} is out of range: it must be between 1 and {max}"
            ),
            TensorError::BadOption { name, value } => {
                write!(
                    f,
                    "option {name} = {value} must be a finite non-negative number"
                )
            }
            TensorError::NonFinite { index, value } => {
                write!(
                    f,
                    "tensor entry {index:?} is {value}; all entries must be finite"
                )
            }
        }
    }
}

impl std::error::Error for TensorError {}
