//! The page's working set as plain Rust: files added from bytes (parsed, mapped onto the
//! canonical skeleton, cut into gait cycles), their labels, the signature model built from them,
//! every synthesized motion (addressed by id, for playback and export) and the leave-one-out
//! table over them.
//!
//! The concerns live apart: [`files`] (adding, labelling and playing files), [`model`] (the
//! signature model and what it answers), [`outputs`] (synthesized motions by id) and
//! [`evaluation`] (the leave-one-out table, its cached grid and its parts for other threads).
//! Every call that fails returns a [`WorkspaceError`] naming the file, label, id or option, and
//! leaves the workspace as it was. The browser boundary (`wasm`) only converts these values.

pub mod error;
pub mod evaluation;
pub mod files;
pub mod model;
pub mod outputs;

pub use error::WorkspaceError;
pub use evaluation::{merge_leave_one_out, Evaluation, LooTable};
pub use files::{clip_cycle, parse_bvh, parse_bvh_with_progress, FileInfo, Labels};
pub use model::{
    methods, BuildOptions, IdentityChoice, MethodInfo, ModelSummary, Recognized, Spectrum,
};
pub use outputs::{ActionMotion, Comparison, Nearest, PersonMotion, Synthesized};

use crate::cycle::CycleOptions;
use crate::motion::{ClipFeatures, MotionError};
use crate::skeleton::Mapping;

/// A loaded file, its labels and its cycle features (or why it has none).
#[derive(Clone)]
struct Entry {
    name: String,
    labels: Labels,
    frames: usize,
    frame_time: f64,
    features: Result<ClipFeatures, MotionError>,
    mapping: Mapping,
    /// What the file has that is legal but likely wrong ([`crate::bvh::Bvh::warnings`]).
    warnings: Vec<String>,
}

/// The page's working set: loaded files with their cycle features and labels, the signature
/// model once built, every synthesized motion and the last leave-one-out grid. A clone is an
/// independent copy (what-if edits without touching the original).
#[derive(Clone)]
pub struct Workspace {
    files: Vec<Entry>,
    options: CycleOptions,
    built: Option<model::Built>,
    /// Models built before the current one, taken back by a build of the same key.
    kept: Vec<model::Built>,
    outputs: Vec<outputs::Output>,
    evaluated: Option<evaluation::Evaluated>,
}

impl Workspace {
    /// Creates an empty workspace (cycles resampled to the default 96 frames).
    pub fn new() -> Workspace {
        Workspace {
            files: Vec::new(),
            options: CycleOptions::default(),
            built: None,
            kept: Vec::new(),
            outputs: Vec::new(),
            evaluated: None,
        }
    }
}

impl Default for Workspace {
    fn default() -> Self {
        Workspace::new()
    }
}
