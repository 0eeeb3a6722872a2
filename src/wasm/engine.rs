//! The engine's half of the boundary: [`Workspace`] and [`Evaluation`] over
//! [`crate::workspace`], converting indices, inputs and results. Left out of a viewer build
//! (`--no-default-features`), which keeps only [`super::Clip`] and the canonical skeleton.

use wasm_bindgen::prelude::*;

use super::{error_object, input_error, loop_object, to_js, Clip};
use crate::model::identity::Tempo;
use crate::workspace::{self, parse_bvh_with_progress, BuildOptions, Labels, WorkspaceError};

/// Returns indices from the page (`Uint32Array`) as the core's.
fn indices(ids: &[u32]) -> Vec<usize> {
    ids.iter().map(|&i| i as usize).collect()
}

/// The page's working set: loaded clips with their cycle features, labels and (once built) the
/// signature model, plus every synthesized motion (addressed by id) for playback and export.
///
/// Methods that fail throw a JS `Error` and leave the workspace as it was.
#[wasm_bindgen]
#[derive(Default)]
pub struct Workspace {
    inner: workspace::Workspace,
}

#[wasm_bindgen]
impl Workspace {
    /// Creates an empty workspace (cycles resampled to the default 96 frames).
    #[wasm_bindgen(constructor)]
    pub fn new() -> Workspace {
        Workspace::default()
    }

    /// Returns the number of files loaded.
    #[wasm_bindgen(getter, js_name = fileCount)]
    pub fn file_count(&self) -> usize {
        self.inner.file_count()
    }

    /// Parses a BVH file, maps it onto the canonical skeleton and extracts its cycles; returns its
    /// summary `{ index, name, labels, frames, frameTime, cycles, representative, cycleSeconds,
    /// cycleError, notLocomotion, kind, kindConfidence, floorTiltDegrees, units, derived }`. A file
    /// that does not parse or map throws (and is not kept); one without a complete cycle is kept
    /// with `cycles: 0` and `cycleError` saying why (`notLocomotion` when it is not a walk or run).
    #[wasm_bindgen(js_name = addFile)]
    pub fn add_file(&mut self, name: String, bytes: &[u8]) -> Result<JsValue, JsValue> {
        to_js(&self.inner.add_file(&name, bytes)?)
    }

    /// Adds a clip parsed already (`FileBytes.parse`) as file `name`, as `addFile` does; the clip
    /// is used up (its memory freed once mapped, before the cycles are looked for).
    #[wasm_bindgen(js_name = addClip)]
    pub fn add_clip(&mut self, name: String, clip: Clip) -> Result<JsValue, JsValue> {
        to_js(&self.inner.add_bvh(&name, clip.bvh)?)
    }

    /// Returns the summary of file `index` (see [`Workspace::add_file`]).
    #[wasm_bindgen(js_name = fileInfo)]
    pub fn file_info(&self, index: usize) -> Result<JsValue, JsValue> {
        to_js(&self.inner.file_info(index)?)
    }

    /// Sets the labels of file `index` from a plain object of strings (`{ person, action, take }`).
    #[wasm_bindgen(js_name = setLabels)]
    pub fn set_labels(&mut self, index: usize, labels: JsValue) -> Result<(), JsValue> {
        let labels: Labels = serde_wasm_bindgen::from_value(labels)
            .map_err(|e| input_error("labels must be an object of strings", e))?;
        Ok(self.inner.set_labels(index, labels)?)
    }

    /// Returns the playback of file `index`'s representative cycle on the file's own bone lengths:
    /// `{ positions: Float32Array (frames × 21 × 3), frames, frameTime, shift, yaw,
    /// boneErrorAfter }` where `shift` is the root travel over one loop (cm) and `yaw` the turn
    /// (radians).
    pub fn cycle(&self, index: usize) -> Result<JsValue, JsValue> {
        loop_object(&self.inner.cycle(index)?)
    }

    /// Labels some files from their names through a pattern with named fields (e.g.
    /// `dataset-1_{action}_{person}_{take}`; directories and the extension are ignored). Files
    /// whose name does not match keep their labels. Returns, per file given, the reason it did not
    /// match or null. A malformed pattern throws and changes nothing.
    #[wasm_bindgen(js_name = applyPattern)]
    pub fn apply_pattern(&mut self, pattern: &str, files: &[u32]) -> Result<Vec<JsValue>, JsValue> {
        let misses = self.inner.apply_pattern(pattern, &indices(files))?;
        Ok(misses
            .iter()
            .map(|m| m.as_deref().map_or(JsValue::NULL, JsValue::from_str))
            .collect())
    }

    /// Returns the model methods `[{ name, description }]`, `best` first.
    pub fn methods(&self) -> Result<JsValue, JsValue> {
        to_js(&workspace::methods())
    }

    /// Builds the signature model of some files (`options` = `{ method, personRank, actionRank,
    /// ridge }`, nulls for the method's own); returns `{ people, actions, method, description,
    /// spectra: [{ name, values }], personCoords, actionCoords }` (coordinates: rows of the person
    /// and action factors). On error the previous model stays.
    pub fn build(&mut self, options: JsValue, files: &[u32]) -> Result<JsValue, JsValue> {
        let options: Option<BuildOptions> = serde_wasm_bindgen::from_value(options)
            .map_err(|e| input_error("bad model options", e))?;
        to_js(
            &self
                .inner
                .build(&options.unwrap_or_default(), &indices(files))?,
        )
    }

    /// Solves a new person's signature from observed files (their `action` labels name the
    /// model's actions; several = eq. 8) and synthesizes every action: `{ motions: [{ action, id,
    /// mirrored }] }`. With `mirror`, an action whose left/right partner is observed is that
    /// observation mirrored instead (`mirrored` says which). `identity` (default 0) is how much
    /// of the person's own deviation is kept: 0 the error-optimal synthesis, 1 the additive offset.
    /// `tempo` (default `'observed'`): every cycle's duration scaled by the observed cycles' over
    /// the model's reconstruction of them; `'model'` keeps the model's durations. The motions'
    /// BVH export names the joints after the first observed file's rig where it maps one to one.
    #[wasm_bindgen(js_name = synthesizePerson)]
    pub fn synthesize_person(
        &mut self,
        observed: &[u32],
        mirror: Option<bool>,
        identity: Option<f64>,
        tempo: Option<String>,
    ) -> Result<JsValue, JsValue> {
        let tempo = match tempo.as_deref() {
            None => Tempo::default(),
            Some(name) => Tempo::parse(name).map_err(|error| WorkspaceError::BadOption {
                option: "tempo",
                error,
            })?,
        };
        let motions = self.inner.synthesize_person_with(
            &indices(observed),
            mirror == Some(true),
            identity.unwrap_or(0.0),
            tempo,
        )?;
        to_js(&motions)
    }

    /// Synthesizes a new action for every known person from observed files of known people
    /// (basis C): `{ motions: [{ person, id }] }`.
    #[wasm_bindgen(js_name = newAction)]
    pub fn new_action(&mut self, observed: &[u32]) -> Result<JsValue, JsValue> {
        to_js(&self.inner.new_action(&indices(observed))?)
    }

    /// Synthesizes every action of the signature `(1 − t)·a + t·b` of two known people (`t`
    /// outside [0, 1] extrapolates): `{ motions: [{ action, id }] }`.
    pub fn blend(&mut self, a: &str, b: &str, t: f64) -> Result<JsValue, JsValue> {
        to_js(&self.inner.blend(a, b, t)?)
    }

    /// Recognizes file `index`: `{ person, action, people, actions, distances, residuals }`
    /// (distance of its signature to each known person; fit residual as each action).
    pub fn recognize(&self, index: usize) -> Result<JsValue, JsValue> {
        to_js(&self.inner.recognize(index)?)
    }

    /// Returns the nearest of some files to synthesized motion `id` (plain Euclidean distance of
    /// the representative-cycle feature vectors, the evaluation's NN rule): `{ file, distance }`.
    pub fn nearest(&self, id: usize, candidates: &[u32]) -> Result<JsValue, JsValue> {
        to_js(&self.inner.nearest(id, &indices(candidates))?)
    }

    /// Compares synthesized motion `id` with file `index`'s representative cycle: `{ mpjpe (cm),
    /// rootVelocity (cm/s), duration (s) }`.
    pub fn compare(&self, id: usize, index: usize) -> Result<JsValue, JsValue> {
        to_js(&self.inner.compare(id, index)?)
    }

    /// Frees synthesized motions the page no longer shows; their ids stay taken (and unusable).
    pub fn forget(&mut self, ids: &[u32]) {
        self.inner.forget(&indices(ids));
    }

    /// Returns the playback loop of synthesized motion `id` (see [`Workspace::cycle`]).
    pub fn motion(&self, id: usize) -> Result<JsValue, JsValue> {
        loop_object(&self.inner.motion(id)?)
    }

    /// Returns synthesized motion `id` as BVH text on the canonical skeleton (a new person's
    /// joints named after their rig where it maps one to one, canonical names elsewhere).
    #[wasm_bindgen(js_name = exportBvh)]
    pub fn export_bvh(&self, id: usize) -> Result<String, JsValue> {
        Ok(self.inner.export_bvh(id)?)
    }

    /// Computes the leave-one-out table over files forming a full person × action grid (take
    /// `001`, other takes as the noise floor): the summary rows (baselines, the paper's plain
    /// method, the best method), or with `all` every variant `mosig eval` prints:
    /// `{ columns, rows, cases, text }`.
    #[wasm_bindgen(js_name = leaveOneOut)]
    pub fn leave_one_out(&mut self, files: &[u32], all: bool) -> Result<JsValue, JsValue> {
        to_js(&self.inner.leave_one_out(&indices(files), all)?)
    }

    /// Builds the leave-one-out grid of `files` ahead of [`Workspace::leave_one_out`] (phase
    /// alignment included), which then starts computing at once.
    #[wasm_bindgen(js_name = prepareLeaveOneOut)]
    pub fn prepare_leave_one_out(&mut self, files: &[u32]) -> Result<(), JsValue> {
        Ok(self.inner.prepare_leave_one_out(&indices(files))?)
    }

    /// Returns the leave-one-out grid of `files` (as [`Workspace::leave_one_out`] builds it) as
    /// snapshot bytes for [`Evaluation`]s on other threads: each computes a part of the table,
    /// and [`merge_leave_one_out`] puts the parts together.
    #[wasm_bindgen(js_name = leaveOneOutSnapshot)]
    pub fn leave_one_out_snapshot(&mut self, files: &[u32]) -> Result<Vec<u8>, JsValue> {
        Ok(self.inner.leave_one_out_snapshot(&indices(files))?)
    }
}

/// A leave-one-out grid on another thread (a web worker): computes parts of the table.
#[wasm_bindgen]
pub struct Evaluation {
    inner: workspace::Evaluation,
}

#[wasm_bindgen]
impl Evaluation {
    /// Reads snapshot bytes from [`Workspace::leave_one_out_snapshot`].
    #[wasm_bindgen(constructor)]
    pub fn new(snapshot: &[u8]) -> Result<Evaluation, JsValue> {
        Ok(Evaluation {
            inner: workspace::Evaluation::from_snapshot(snapshot)?,
        })
    }

    /// Computes part `index` of `count` of the table (summary rows, or with `all` every variant)
    /// as bytes for [`merge_leave_one_out`].
    pub fn part(&self, all: bool, index: usize, count: usize) -> Result<Vec<u8>, JsValue> {
        Ok(self.inner.part(all, index, count)?)
    }

    /// Measures the error/identity curve on the grid's people one person further (two model
    /// builds, so that a worker can pause between people); returns the identity chosen on it once
    /// every person is measured, `{ curve: [{ identity, mpjpe_cm, nn_pct }], chosen, slackCm }`,
    /// and `null` before.
    #[wasm_bindgen(js_name = identityStep)]
    pub fn identity_step(&mut self) -> Result<JsValue, JsValue> {
        match self.inner.identity_step()? {
            Some(choice) => to_js(&choice),
            None => Ok(JsValue::NULL),
        }
    }
}

/// Merges the parts of one table (bytes from [`Evaluation::part`], any order) into the table
/// [`Workspace::leave_one_out`] returns: `{ columns, rows, cases, text }`.
#[wasm_bindgen(js_name = mergeLeaveOneOut)]
pub fn merge_leave_one_out(parts: Vec<js_sys::Uint8Array>, all: bool) -> Result<JsValue, JsValue> {
    let parts: Vec<Vec<u8>> = parts.iter().map(|p| p.to_vec()).collect();
    to_js(&workspace::merge_leave_one_out(&parts, all)?)
}

/// A file's bytes in wasm memory, filled by the page in slices (so that a large file exists once,
/// here, rather than in JS and then copied): `ptr` and `length` address them in the module's
/// memory (`new Uint8Array(memory.buffer, ptr, length)`, made anew after anything that may grow
/// the memory). `free()` gives the memory back.
#[wasm_bindgen]
pub struct FileBytes {
    bytes: Vec<u8>,
}

#[wasm_bindgen]
impl FileBytes {
    /// Allocates `length` zero bytes; throws when the memory cannot hold them.
    #[wasm_bindgen(constructor)]
    pub fn new(length: usize) -> Result<FileBytes, JsValue> {
        let mut bytes = Vec::new();
        bytes.try_reserve_exact(length).map_err(|_| {
            let problem = format!("{length} bytes do not fit in the page's memory");
            error_object(&problem, None, &problem)
        })?;
        bytes.resize(length, 0);
        Ok(FileBytes { bytes })
    }

    /// Returns where the bytes start in the module's memory.
    #[wasm_bindgen(getter)]
    pub fn ptr(&self) -> usize {
        self.bytes.as_ptr() as usize
    }

    /// Returns the number of bytes.
    #[wasm_bindgen(getter)]
    pub fn length(&self) -> usize {
        self.bytes.len()
    }

    /// Parses the bytes as BVH (as `Clip.fromBytes`), calling `progress(fraction)` every few MB
    /// of frame rows; `file` names the file in errors.
    pub fn parse(
        &self,
        file: Option<String>,
        progress: &js_sys::Function,
    ) -> Result<Clip, JsValue> {
        let mut report = |fraction: f64| {
            // A callback that throws only loses that report.
            let _ = progress.call1(&JsValue::NULL, &JsValue::from_f64(fraction));
        };
        Ok(Clip {
            bvh: parse_bvh_with_progress(&self.bytes, file.as_deref(), &mut report)?,
        })
    }
}
