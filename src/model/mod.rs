//! The motion-signature model (paper section 2): labelled cycle features → data tensor → N-mode
//! SVD → bases B and C → signatures, synthesis, new actions and recognition.
//!
//! # Conventions
//! - A data tensor has the label modes first (in the order asked for, e.g. person, action) and the
//!   features last; levels are in order of first appearance in the corpus.
//! - A *cell* of a direction is a multi-index of the label modes other than the solved one,
//!   flattened with the first mode fastest. For a person × action × features tensor the cells of
//!   the people direction (basis B) are the actions, those of the action direction (basis C) the
//!   people.
//! - Pseudo-inverses drop singular values below [`PINV_RCOND`] times the largest.
//!
//! # Methods
//! [`Method::Plain`] is the paper: full-rank HOSVD of the raw data, `pᵀ = dᵀ pinv(B_a)`,
//! `D_p = B ×1 pᵀ`. The other variants are options ([`ModelOptions`]): centring per action,
//! truncated ranks, a ridge term, residual transfer, and how repeat cycles enter
//! ([`Repeats`]). Hyper-parameters marked `Auto` are chosen by leave-one-person-out inside the
//! training people only (see [`gram`]).

pub mod align;
mod corpus;
mod error;
pub mod gram;
pub mod identity;
mod labels;
pub mod mirror;
mod options;
mod signature;

pub use corpus::{Corpus, DataTensor, Mode, Repeats, Sample};
pub use error::ModelError;
pub use labels::{LabelPattern, LabelTable, Labeller, LabelsFileError, DEFAULT_PATTERN};
pub use options::{
    Centring, Method, ModelOptions, Ranks, Ridge, Transfer, PINV_RCOND, RIDGE_GRID, TRANSFER_MAX,
};
pub use signature::{
    cell_gram, Direction, Recognition, Signature, SignatureModel, SignatureSolver,
};
