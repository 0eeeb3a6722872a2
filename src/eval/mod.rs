//! Leave-one-out validation of the signature model against real recordings, with baselines and
//! noise floors (paper section 3's validation, made quantitative).
//!
//! Every case hides one person (or, for basis C, one action) from the model, gives it some of the
//! hidden recordings and compares what it synthesizes with the rest of them: MPJPE (cm), root
//! velocity and duration errors (from [`Metrics`]), and the paper's validation, nearest-neighbour
//! classification of each synthesized motion among all real motions (`NN-all`: right person and
//! action) and among the real motions of the target action (`NN-action`: right person).
//! Distances for the classification are plain Euclidean distances between feature vectors.
//!
//! Hyper-parameters are never tuned on the held-out data: `Auto` options are chosen by an inner
//! leave-one-out inside the training rows ([`crate::model::gram::InnerFolds`], and
//! [`kernel`] for kernel transfer). Any grid of at least 2 people × 2 actions gives a table: where
//! the training rows are too few for that (a model's inner leave-one-out needs 2, kernel
//! transfer's 3), the row uses documented defaults ([`DEFAULT_RIDGE`], [`DEFAULT_TRANSFER`],
//! [`DEFAULT_KERNEL_SCALE`], [`DEFAULT_KERNEL_RIDGE`]) and says so ([`Row::hyper_parameters`]);
//! kernel transfer on a single training row is skipped with the reason ([`Table::skipped`]).
//!
//! Several takes of a cell are training repeats for the methods on mean cycles (their mean pools
//! every take's cycles, [`EvalData::cell_mean`]); the truth is always the grid's own take, and
//! every pair of takes gives a take-to-take noise floor.
//!
//! [`load_clips`] phase-aligns every cycle to its action's template before anything is compared
//! ([`crate::model::align`]), so every row, the noise floors included, is measured in the same
//! aligned representation. A sample's template never contains its own person, but the training
//! people's templates do contain the held-out person once in fourteen; re-aligning per fold
//! (templates from the training people only) was measured to change the best method's 1 → 5
//! MPJPE on dataset-1 by 0.008 cm (6.559 → 6.567), so the table keeps the single alignment.

mod bytes;
mod data;
pub mod kernel;
mod load;
mod loo;
mod mirror;
pub mod newpeople;
mod paper;
mod parts;
mod snapshot;
mod sums;
mod table;
mod variants;

pub use data::{Clip, EvalData};
pub use load::{load_clips, unfair_take, Loaded};
pub use loo::LeaveOneOut;
pub use mirror::{mirror_estimates, mirror_partners};
pub use paper::{paper_experiment, PaperCase, PaperExperiment, PaperSetup};
pub use parts::TablePart;
pub use snapshot::{read_snapshot, write_snapshot};
pub use table::{Row, SkippedRow, Table};
pub use variants::{
    Estimator, Tuning, Variant, DEFAULT_KERNEL_RIDGE, DEFAULT_KERNEL_SCALE, DEFAULT_RIDGE,
    DEFAULT_TRANSFER,
};

use std::fmt;

use crate::model::ModelError;
use crate::motion::{Layout, MetricLayout};

/// The six locomotion contents of Bandai dataset-1, the default actions of the evaluation.
pub const LOCOMOTION: [&str; 6] = [
    "walk",
    "walk-back",
    "walk-left",
    "walk-right",
    "run",
    "dash",
];

/// The fifteen styles of Bandai dataset-1 (the evaluation's "people"), in the page's row order.
pub const BANDAI_STYLES: [&str; 15] = [
    "normal",
    "happy",
    "sad",
    "angry",
    "proud",
    "not-confident",
    "masculinity",
    "feminine",
    "childish",
    "old",
    "tired",
    "active",
    "musical",
    "giant",
    "chimpira",
];

/// The error measures of two feature vectors of the same layout.
pub trait Metrics {
    /// Returns the mean per-joint position error (cm) between two cycles.
    fn mpjpe(&self, a: &[f64], b: &[f64]) -> f64;
    /// Returns the mean root-velocity error (cm/s) between two cycles.
    fn root_velocity_error(&self, a: &[f64], b: &[f64]) -> f64;
    /// Returns the absolute cycle-duration difference (s).
    fn duration_error(&self, a: &[f64], b: &[f64]) -> f64;
    /// Returns the three errors of `a` against `b`: [`Metrics::mpjpe`],
    /// [`Metrics::root_velocity_error`] and [`Metrics::duration_error`].
    fn errors(&self, a: &[f64], b: &[f64]) -> [f64; 3] {
        [
            self.mpjpe(a, b),
            self.root_velocity_error(a, b),
            self.duration_error(a, b),
        ]
    }
    /// Returns [`Metrics::errors`] of the cycle `a + λ·d` against `b`. This default builds the
    /// sum; an implementation may add it where its errors read it instead.
    fn errors_of_sum(&self, a: &[f64], lambda: f64, d: &[f64], b: &[f64]) -> [f64; 3] {
        let sum: Vec<f64> = a.iter().zip(d).map(|(x, y)| x + lambda * y).collect();
        self.errors(&sum, b)
    }
    /// Returns the indices of the features these errors read and the same errors on vectors that
    /// hold only those features in that order, or `None` to keep whole vectors (synthesized
    /// motions are then built on every feature).
    fn compact(&self) -> Option<(Vec<usize>, Box<dyn Metrics>)> {
        None
    }

    /// Returns the feature layout the vectors follow, when known (estimators that transform a
    /// motion, such as the mirror prior, need it; without it they are unavailable).
    fn layout(&self) -> Option<&Layout> {
        None
    }
}

impl Metrics for Layout {
    fn mpjpe(&self, a: &[f64], b: &[f64]) -> f64 {
        Layout::mpjpe(self, a, b)
    }

    fn root_velocity_error(&self, a: &[f64], b: &[f64]) -> f64 {
        Layout::root_velocity_error(self, a, b)
    }

    fn duration_error(&self, a: &[f64], b: &[f64]) -> f64 {
        Layout::duration_error(self, a, b)
    }

    fn compact(&self) -> Option<(Vec<usize>, Box<dyn Metrics>)> {
        let (index, layout) = self.metric_layout();
        Some((index, Box::new(layout)))
    }

    fn layout(&self) -> Option<&Layout> {
        Some(self)
    }
}

impl Metrics for MetricLayout {
    fn mpjpe(&self, a: &[f64], b: &[f64]) -> f64 {
        MetricLayout::mpjpe(self, a, b)
    }

    fn root_velocity_error(&self, a: &[f64], b: &[f64]) -> f64 {
        MetricLayout::root_velocity_error(self, a, b)
    }

    fn duration_error(&self, a: &[f64], b: &[f64]) -> f64 {
        MetricLayout::duration_error(self, a, b)
    }

    fn errors_of_sum(&self, a: &[f64], lambda: f64, d: &[f64], b: &[f64]) -> [f64; 3] {
        MetricLayout::errors_of_sum(self, a, lambda, d, b)
    }
}

/// What can go wrong while evaluating.
#[derive(Clone, Debug, PartialEq)]
pub enum EvalError {
    /// The model failed.
    Model(ModelError),
    /// The data do not allow the evaluation (too few people, missing actions, ...).
    Data(String),
    /// A file could not be read or decoded.
    File {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
}

impl fmt::Display for EvalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EvalError::Model(e) => write!(f, "{e}"),
            EvalError::Data(m) => write!(f, "evaluation data: {m}"),
            EvalError::File { path, message } => write!(f, "{path}: {message}"),
        }
    }
}

impl std::error::Error for EvalError {}

impl From<ModelError> for EvalError {
    fn from(e: ModelError) -> Self {
        EvalError::Model(e)
    }
}
