//! The workspace's error type.

use std::fmt;

use crate::bvh::BvhError;
use crate::eval::EvalError;
use crate::model::ModelError;
use crate::motion::MotionError;
use crate::skeleton::SkeletonError;

/// Everything a workspace call can fail with. Each variant names what it is about (the file, the
/// label, the motion id, the option); a failed call leaves the workspace as it was.
#[derive(Clone, Debug, PartialEq)]
pub enum WorkspaceError {
    /// A file's bytes are not UTF-8 text.
    NotText {
        /// The file, when the caller named it.
        file: Option<String>,
        /// Byte offset of the first invalid byte.
        offset: usize,
    },
    /// A file is not valid BVH (the error holds file, line, column and joint).
    Bvh(BvhError),
    /// A file's rig cannot be mapped onto the canonical skeleton.
    Skeleton {
        /// The file, when the caller named it.
        file: Option<String>,
        /// Why the rig does not map.
        error: SkeletonError,
    },
    /// A file holds no usable cycle (too short, no steps, ...).
    Cycle {
        /// The file, when the caller named it.
        file: Option<String>,
        /// Why no cycle was found.
        error: MotionError,
    },
    /// There is no file with this index.
    NoFile {
        /// The index asked for.
        index: usize,
        /// How many files the workspace holds.
        count: usize,
    },
    /// A file lacks a label the model needs.
    MissingLabel {
        /// The file.
        file: String,
        /// The label field (`person`, `action`).
        field: &'static str,
    },
    /// A file's label is not one of the model's levels.
    UnknownLabel {
        /// The file.
        file: String,
        /// The label field (`person`, `action`).
        field: &'static str,
        /// The file's value ("" when it has none).
        value: String,
        /// The model's levels of that field.
        known: Vec<String>,
    },
    /// A file cannot join the model's corpus.
    Corpus {
        /// The file.
        file: String,
        /// Why.
        error: ModelError,
    },
    /// No files were given for the model.
    NoFiles,
    /// The call needs a model and none has been built.
    NoModel,
    /// The model knows no person of this name.
    NoPerson {
        /// The name asked for.
        name: String,
    },
    /// There is no synthesized motion with this id (or it was forgotten).
    NoMotion {
        /// The id asked for.
        id: usize,
    },
    /// A nearest-motion search was given no candidates.
    NoCandidates,
    /// A label pattern does not parse.
    Pattern(ModelError),
    /// A model option is not valid.
    BadOption {
        /// The option (`method`, ...).
        option: &'static str,
        /// Why.
        error: ModelError,
    },
    /// The signature model failed (fitting, synthesis, recognition).
    Model(ModelError),
    /// A synthesized motion cannot be decoded, played or exported.
    Motion(MotionError),
    /// The leave-one-out evaluation failed.
    Eval(EvalError),
}

impl WorkspaceError {
    /// Returns the file the error is about, when there is one.
    pub fn file(&self) -> Option<&str> {
        match self {
            WorkspaceError::Bvh(e) => e.file.as_deref(),
            WorkspaceError::NotText { file, .. }
            | WorkspaceError::Skeleton { file, .. }
            | WorkspaceError::Cycle { file, .. } => file.as_deref(),
            WorkspaceError::MissingLabel { file, .. }
            | WorkspaceError::UnknownLabel { file, .. }
            | WorkspaceError::Corpus { file, .. } => Some(file),
            _ => None,
        }
    }

    /// Returns the problem without the file name (for a BVH error: without file, line and
    /// joint, which it carries as fields).
    pub fn problem(&self) -> String {
        Problem(self).to_string()
    }
}

/// The problem part of a [`WorkspaceError`]'s message.
struct Problem<'a>(&'a WorkspaceError);

impl fmt::Display for Problem<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            WorkspaceError::NotText { offset, .. } => {
                write!(f, "not UTF-8 text (invalid byte at offset {offset})")
            }
            WorkspaceError::Bvh(e) => write!(f, "{}", e.kind),
            WorkspaceError::Skeleton { error, .. } => write!(f, "{error}"),
            WorkspaceError::Cycle { error, .. } | WorkspaceError::Motion(error) => {
                write!(f, "{error}")
            }
            WorkspaceError::NoFile { index, count } => {
                write!(f, "no file {index} (the workspace holds {count})")
            }
            WorkspaceError::MissingLabel { field, .. } => {
                write!(f, "no '{field}' label (set a pattern or edit the labels)")
            }
            WorkspaceError::UnknownLabel {
                field,
                value,
                known,
                ..
            } => write!(
                f,
                "its {field} {value:?} is not one of the model's ({})",
                known.join(", ")
            ),
            WorkspaceError::Corpus { error, .. }
            | WorkspaceError::Pattern(error)
            | WorkspaceError::BadOption { error, .. }
            | WorkspaceError::Model(error) => write!(f, "{error}"),
            WorkspaceError::NoFiles => write!(f, "no files given for the model"),
            WorkspaceError::NoModel => write!(f, "no model yet: build one first"),
            WorkspaceError::NoPerson { name } => write!(f, "no person '{name}' in the model"),
            WorkspaceError::NoMotion { id } => {
                write!(f, "no synthesized motion {id} (or it was forgotten)")
            }
            WorkspaceError::NoCandidates => write!(f, "no candidate motions"),
            WorkspaceError::Eval(e) => write!(f, "{e}"),
        }
    }
}

impl fmt::Display for WorkspaceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let WorkspaceError::Bvh(e) = self {
            return write!(f, "{e}");
        }
        if let Some(file) = self.file() {
            write!(f, "{file}: ")?;
        }
        write!(f, "{}", Problem(self))
    }
}

impl std::error::Error for WorkspaceError {}

impl From<BvhError> for WorkspaceError {
    fn from(e: BvhError) -> Self {
        WorkspaceError::Bvh(e)
    }
}

impl From<ModelError> for WorkspaceError {
    fn from(e: ModelError) -> Self {
        WorkspaceError::Model(e)
    }
}

impl From<MotionError> for WorkspaceError {
    fn from(e: MotionError) -> Self {
        WorkspaceError::Motion(e)
    }
}

impl From<EvalError> for WorkspaceError {
    fn from(e: EvalError) -> Self {
        WorkspaceError::Eval(e)
    }
}
