//! The browser boundary: the only module that names wasm-bindgen, js-sys or web-sys.
//!
//! It is thin glue over the pure Rust core. JavaScript receives opaque handles (classes whose
//! fields stay in wasm memory) and flat typed arrays; every typed error of the core becomes a JS
//! `Error` here, with its message from the error's `Display` and, where the core knows them,
//! the properties `file`, `line`, `column`, `joint` and `problem` so the page can lay them out.
//!
//! Conventions of the arrays handed out: positions are `Float32Array`s, frame-major, joint-minor,
//! `[x, y, z]` per joint (index `(frame * joints + joint) * 3`), in the source's units and axes
//! for [`Clip`].

use std::collections::BTreeMap;

use serde::Serialize;

use wasm_bindgen::prelude::*;

use crate::bvh::{self, Bvh, BvhError};
use crate::cycle::CycleOptions;
use crate::motion::{ClipFeatures, Playback};
use crate::skeleton::{Canonical, Mapping, Motion};

/// Sets a property on a JS object; a failure (frozen object) only loses that detail.
fn set(target: &JsValue, key: &str, value: JsValue) {
    let _ = js_sys::Reflect::set(target, &JsValue::from_str(key), &value);
}

/// Converts a located BVH error into a JS `Error` carrying its location as properties.
fn bvh_error(e: &BvhError) -> JsValue {
    let error: JsValue = js_sys::Error::new(&e.to_string()).into();
    set(&error, "name", JsValue::from_str("BvhError"));
    if let Some(file) = &e.file {
        set(&error, "file", JsValue::from_str(file));
    }
    set(&error, "line", JsValue::from_f64(e.line as f64));
    if let Some(column) = e.column {
        set(&error, "column", JsValue::from_f64(column as f64));
    }
    if let Some(joint) = &e.joint {
        set(&error, "joint", JsValue::from_str(joint));
    }
    set(&error, "problem", JsValue::from_str(&e.kind.to_string()));
    error
}

/// Converts any other typed error of the core into a JS `Error` (message = its `Display`), naming
/// the file when known.
fn core_error(e: &dyn std::fmt::Display, file: Option<&str>) -> JsValue {
    let problem = e.to_string();
    let message = match file {
        Some(name) => format!("{name}: {problem}"),
        None => problem.clone(),
    };
    let error: JsValue = js_sys::Error::new(&message).into();
    if let Some(name) = file {
        set(&error, "file", JsValue::from_str(name));
    }
    set(&error, "problem", JsValue::from_str(&problem));
    error
}

/// Flattens positions to `[x, y, z, x, y, z, ...]` as `f32`.
fn flat(points: &[[f64; 3]]) -> Vec<f32> {
    points.iter().flat_map(|p| p.map(|v| v as f32)).collect()
}

/// Converts a serializable value (mappings, summaries) into plain JS objects (maps included).
fn to_js<T: Serialize>(value: &T) -> JsValue {
    let serializer = serde_wasm_bindgen::Serializer::new().serialize_maps_as_objects(true);
    value.serialize(&serializer).unwrap_or(JsValue::NULL)
}

/// Returns the canonical skeleton: `{ names: string[], parents: Int32Array }` (-1 for the pelvis),
/// in the canonical joint order every canonical position array uses.
#[wasm_bindgen(js_name = canonicalSkeleton)]
pub fn canonical_skeleton() -> JsValue {
    let out: JsValue = js_sys::Object::new().into();
    let names = js_sys::Array::new();
    for c in Canonical::ALL {
        names.push(&JsValue::from_str(c.name()));
    }
    let parents: Vec<i32> = Canonical::ALL
        .iter()
        .map(|c| c.parent().map_or(-1, |p| p.index() as i32))
        .collect();
    set(&out, "names", names.into());
    set(
        &out,
        "parents",
        js_sys::Int32Array::from(parents.as_slice()).into(),
    );
    out
}

/// Returns the crate version, so the page can show which engine it runs.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_owned()
}

/// A parsed BVH clip: hierarchy, motion and forward kinematics.
#[wasm_bindgen]
pub struct Clip {
    bvh: Bvh,
}

#[wasm_bindgen]
impl Clip {
    /// Parses BVH text; `file` (optional) names the file in error messages.
    ///
    /// Throws an `Error` with `file`, `line`, `column`, `joint` and `problem` properties.
    pub fn parse(text: &str, file: Option<String>) -> Result<Clip, JsValue> {
        bvh::parse(text).map(|bvh| Clip { bvh }).map_err(|e| {
            let e = match file {
                Some(name) => e.in_file(&name),
                None => e,
            };
            bvh_error(&e)
        })
    }

    /// Parses BVH bytes (UTF-8; a BOM or invalid bytes are reported, never guessed).
    #[wasm_bindgen(js_name = fromBytes)]
    pub fn from_bytes(bytes: &[u8], file: Option<String>) -> Result<Clip, JsValue> {
        let named = |message: String| {
            let error: JsValue = js_sys::Error::new(&match &file {
                Some(name) => format!("{name}: {message}"),
                None => message.clone(),
            })
            .into();
            if let Some(name) = &file {
                set(&error, "file", JsValue::from_str(name));
            }
            set(&error, "problem", JsValue::from_str(&message));
            error
        };
        let text = std::str::from_utf8(bytes).map_err(|e| {
            named(format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.valid_up_to()
            ))
        })?;
        Clip::parse(text.strip_prefix('\u{feff}').unwrap_or(text), file)
    }

    /// Returns the number of frames.
    #[wasm_bindgen(getter, js_name = frameCount)]
    pub fn frame_count(&self) -> usize {
        self.bvh.frame_count()
    }

    /// Returns the number of joints (End Sites excluded).
    #[wasm_bindgen(getter, js_name = jointCount)]
    pub fn joint_count(&self) -> usize {
        self.bvh.joints.len()
    }

    /// Returns seconds per frame.
    #[wasm_bindgen(getter, js_name = frameTime)]
    pub fn frame_time(&self) -> f64 {
        self.bvh.frame_time
    }

    /// Returns the joint names in file order (plain strings: insert them as text, never as HTML).
    #[wasm_bindgen(js_name = jointNames)]
    pub fn joint_names(&self) -> Vec<String> {
        self.bvh.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Returns each joint's parent index, -1 for a root.
    pub fn parents(&self) -> Vec<i32> {
        self.bvh
            .joints
            .iter()
            .map(|j| j.parent.map_or(-1, |p| p as i32))
            .collect()
    }

    /// Computes world positions of every joint in every frame (file units and axes).
    #[wasm_bindgen(js_name = worldPositions)]
    pub fn world_positions(&self) -> Vec<f32> {
        flat(&self.bvh.world_positions().data)
    }

    /// Maps the clip onto the canonical skeleton: `{ positions: Float32Array (frames × 21 × 3, cm,
    /// Y up, floor at 0), frames, frameTime, mapping }` where `mapping` tells which source joint
    /// each canonical joint came from, the units and the up axis. Throws when the rig cannot be
    /// mapped (the message names the missing chain).
    pub fn canonical(&self, file: Option<String>) -> Result<JsValue, JsValue> {
        let (motion, mapping) =
            Motion::from_bvh(&self.bvh).map_err(|e| core_error(&e, file.as_deref()))?;
        let out: JsValue = js_sys::Object::new().into();
        set(
            &out,
            "positions",
            js_sys::Float32Array::from(flat(&motion.positions).as_slice()).into(),
        );
        set(&out, "frames", JsValue::from_f64(motion.frames as f64));
        set(&out, "frameTime", JsValue::from_f64(motion.frame_time));
        set(&out, "mapping", to_js(&mapping));
        Ok(out)
    }

    /// Writes the clip back as BVH text.
    #[wasm_bindgen(js_name = toBvh)]
    pub fn to_bvh(&self) -> String {
        bvh::write(&self.bvh)
    }
}

/// A loaded clip in a [`Workspace`]: its labels and cycle features (or why it has none).
struct Entry {
    name: String,
    labels: BTreeMap<String, String>,
    frames: usize,
    frame_time: f64,
    features: Result<ClipFeatures, String>,
    mapping: Mapping,
}

/// Returns a loop object `{ positions, frames, frameTime, shift, yaw }` for the page.
fn loop_object(playback: &Playback) -> JsValue {
    let out: JsValue = js_sys::Object::new().into();
    set(
        &out,
        "positions",
        js_sys::Float32Array::from(flat(&playback.positions).as_slice()).into(),
    );
    set(&out, "frames", JsValue::from_f64(playback.frames as f64));
    set(&out, "frameTime", JsValue::from_f64(playback.frame_time));
    let shift = js_sys::Float64Array::from(playback.loop_shift.as_slice());
    set(&out, "shift", shift.into());
    set(&out, "yaw", JsValue::from_f64(playback.loop_yaw));
    set(
        &out,
        "boneErrorAfter",
        JsValue::from_f64(playback.bone_error_after),
    );
    out
}

/// The summary of one workspace file handed to the page.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct FileInfo<'a> {
    index: usize,
    name: &'a str,
    labels: &'a BTreeMap<String, String>,
    frames: usize,
    frame_time: f64,
    cycles: usize,
    representative: usize,
    cycle_seconds: Vec<f64>,
    cycle_error: Option<&'a str>,
    units: &'static str,
    derived: Vec<&'static str>,
}

/// The page's working set: loaded clips with their cycle features, labels and (once built) the
/// signature model, plus every synthesized motion (addressed by id) for playback and export.
///
/// Methods that fail throw a JS `Error` and leave the workspace as it was.
#[wasm_bindgen]
pub struct Workspace {
    files: Vec<Entry>,
    options: CycleOptions,
}

impl Workspace {
    fn entry(&self, index: usize) -> Result<&Entry, JsValue> {
        self.files.get(index).ok_or_else(|| {
            core_error(
                &format!("no file {index} (the workspace holds {})", self.files.len()),
                None,
            )
        })
    }

    fn features(&self, index: usize) -> Result<&ClipFeatures, JsValue> {
        let entry = self.entry(index)?;
        entry
            .features
            .as_ref()
            .map_err(|e| core_error(e, Some(&entry.name)))
    }

    fn info(&self, index: usize) -> Result<JsValue, JsValue> {
        let e = self.entry(index)?;
        let (cycles, representative, seconds) = match &e.features {
            Ok(f) => (
                f.cycles.len(),
                f.representative,
                f.extraction.cycles.iter().map(|c| c.duration).collect(),
            ),
            Err(_) => (0, 0, Vec::new()),
        };
        Ok(to_js(&FileInfo {
            index,
            name: &e.name,
            labels: &e.labels,
            frames: e.frames,
            frame_time: e.frame_time,
            cycles,
            representative,
            cycle_seconds: seconds,
            cycle_error: e.features.as_ref().err().map(String::as_str),
            units: e.mapping.units.kind.name(),
            derived: e
                .mapping
                .derived()
                .into_iter()
                .map(Canonical::name)
                .collect(),
        }))
    }
}

#[wasm_bindgen]
impl Workspace {
    /// Creates an empty workspace (cycles resampled to the default 96 frames).
    #[wasm_bindgen(constructor)]
    pub fn new() -> Workspace {
        Workspace {
            files: Vec::new(),
            options: CycleOptions::default(),
        }
    }

    /// Returns the number of files loaded.
    #[wasm_bindgen(getter, js_name = fileCount)]
    pub fn file_count(&self) -> usize {
        self.files.len()
    }

    /// Parses a BVH file, maps it onto the canonical skeleton and extracts its cycles; returns its
    /// summary `{ index, name, labels, frames, frameTime, cycles, representative, cycleSeconds,
    /// cycleError, units, derived }`. A file that does not parse or map throws (and is not kept);
    /// one without a complete cycle is kept with `cycles: 0` and `cycleError` saying why.
    #[wasm_bindgen(js_name = addFile)]
    pub fn add_file(&mut self, name: String, bytes: &[u8]) -> Result<JsValue, JsValue> {
        let clip = Clip::from_bytes(bytes, Some(name.clone()))?;
        let (motion, mapping) =
            Motion::from_bvh(&clip.bvh).map_err(|e| core_error(&e, Some(&name)))?;
        let features = ClipFeatures::from_motion(&motion, &self.options).map_err(|e| e.to_string());
        self.files.push(Entry {
            labels: BTreeMap::new(),
            frames: motion.frames,
            frame_time: motion.frame_time,
            name,
            features,
            mapping,
        });
        self.info(self.files.len() - 1)
    }

    /// Returns the summary of file `index` (see [`Workspace::add_file`]).
    #[wasm_bindgen(js_name = fileInfo)]
    pub fn file_info(&self, index: usize) -> Result<JsValue, JsValue> {
        self.info(index)
    }

    /// Sets the labels of file `index` from a plain object of strings (`{ person, action, take }`).
    #[wasm_bindgen(js_name = setLabels)]
    pub fn set_labels(&mut self, index: usize, labels: JsValue) -> Result<(), JsValue> {
        let labels: BTreeMap<String, String> = serde_wasm_bindgen::from_value(labels)
            .map_err(|e| core_error(&format!("labels must be an object of strings: {e}"), None))?;
        self.entry(index)?;
        if let Some(entry) = self.files.get_mut(index) {
            entry.labels = labels;
        }
        Ok(())
    }

    /// Returns the playback of file `index`'s representative cycle on the file's own bone lengths:
    /// `{ positions: Float32Array (frames × 21 × 3), frames, frameTime, shift, yaw }` where `shift`
    /// is the root travel over one loop (cm) and `yaw` the turn (radians).
    pub fn cycle(&self, index: usize) -> Result<JsValue, JsValue> {
        let f = self.features(index)?;
        let playback = Playback::from_features(
            &f.layout,
            f.representative_features(),
            Some(&f.bone_lengths),
        )
        .map_err(|e| core_error(&e, None))?;
        Ok(loop_object(&playback))
    }
}

impl Default for Workspace {
    fn default() -> Self {
        Workspace::new()
    }
}
