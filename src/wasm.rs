//! The browser boundary: the only module that names wasm-bindgen, js-sys or web-sys.
//!
//! It is thin glue over the pure Rust core ([`crate::workspace`] and the modules below it): each
//! export calls the core and converts its values with serde-wasm-bindgen (structs and maps become
//! plain objects, `None` becomes `undefined`) and its typed errors into JS `Error`s in one place
//! (`From<WorkspaceError> for JsValue`): the message is the error's `Display`, and the properties
//! `file`, `line`, `column`, `joint` and `problem` say what the core knows, so the page can lay
//! them out. JavaScript receives opaque handles (classes whose fields stay in wasm memory).
//!
//! Conventions of the arrays handed out: positions are `Float32Array`s, frame-major, joint-minor,
//! `[x, y, z]` per joint (index `(frame * joints + joint) * 3`), in the source's units and axes
//! for [`Clip`].
//!
//! The `engine` feature (on by default) adds the workspace, the signature model and the
//! leave-one-out evaluation (`engine.rs`); without it the module is the viewer build that an
//! embedded figure loads: [`Clip`] (parse, forward kinematics, canonical skeleton, its own cycle)
//! and [`canonical_skeleton`].

#[cfg(feature = "engine")]
mod engine;

use js_sys::{Float32Array, Float64Array, Int32Array};
use serde::Serialize;
// `preserve` puts a JS typed array into a serialized struct as itself.
use serde_wasm_bindgen::{preserve, Serializer};
use wasm_bindgen::prelude::*;

use crate::bvh::{self, Bvh, BvhError};
use crate::motion::Playback;
use crate::skeleton::{Canonical, Mapping, Motion};
use crate::workspace::{clip_cycle, parse_bvh, WorkspaceError};

#[cfg(feature = "engine")]
pub use engine::{merge_leave_one_out, Evaluation, FileBytes, Workspace};

/// The serializer of every value handed to the page: maps become plain objects (labels are
/// read as `info.labels.person`), `None` and `()` become `undefined`.
const JS: Serializer = Serializer::new().serialize_maps_as_objects(true);

/// Converts a core value into plain JS values.
fn to_js<T: Serialize + ?Sized>(value: &T) -> Result<JsValue, JsValue> {
    Ok(value.serialize(&JS)?)
}

/// Sets a property on a JS object; a failure (frozen object) only loses that detail.
fn set(target: &JsValue, key: &str, value: JsValue) {
    let _ = js_sys::Reflect::set(target, &JsValue::from_str(key), &value);
}

/// Returns a JS `Error` with `message`, naming `file` (when known) and `problem` as properties.
fn error_object(message: &str, file: Option<&str>, problem: &str) -> JsValue {
    let error: JsValue = js_sys::Error::new(message).into();
    if let Some(name) = file {
        set(&error, "file", JsValue::from_str(name));
    }
    set(&error, "problem", JsValue::from_str(problem));
    error
}

/// Converts a located BVH error into a JS `Error` carrying its location as properties.
fn bvh_error(e: &BvhError) -> JsValue {
    let error = error_object(&e.to_string(), e.file.as_deref(), &e.kind.to_string());
    set(&error, "name", JsValue::from_str("BvhError"));
    set(&error, "line", JsValue::from_f64(e.line as f64));
    if let Some(column) = e.column {
        set(&error, "column", JsValue::from_f64(column as f64));
    }
    if let Some(joint) = &e.joint {
        set(&error, "joint", JsValue::from_str(joint));
    }
    error
}

/// Every typed error of the core becomes a JS `Error` here (message = its `Display`).
impl From<WorkspaceError> for JsValue {
    fn from(e: WorkspaceError) -> JsValue {
        match &e {
            WorkspaceError::Bvh(b) => bvh_error(b),
            _ => error_object(&e.to_string(), e.file(), &e.problem()),
        }
    }
}

/// Returns a JS `Error` for an input the page passed that does not have the expected shape.
#[cfg(feature = "engine")]
fn input_error(what: &str, e: serde_wasm_bindgen::Error) -> JsValue {
    use wasm_bindgen::JsCast;
    let thrown = JsValue::from(e);
    let detail = thrown
        .dyn_ref::<js_sys::Error>()
        .map(|e| String::from(e.message()))
        .unwrap_or_default();
    let problem = format!("{what}: {detail}");
    error_object(&problem, None, &problem)
}

/// Flattens positions to `[x, y, z, x, y, z, ...]` as a `Float32Array`.
fn positions(points: &[[f64; 3]]) -> Float32Array {
    let flat: Vec<f32> = points.iter().flat_map(|p| p.map(|v| v as f32)).collect();
    Float32Array::from(flat.as_slice())
}

/// A playback loop as the page plays it.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Loop {
    #[serde(with = "preserve")]
    positions: Float32Array,
    frames: usize,
    frame_time: f64,
    #[serde(with = "preserve")]
    shift: Float64Array,
    yaw: f64,
    bone_error_after: f64,
}

/// Returns a loop object `{ positions, frames, frameTime, shift, yaw, boneErrorAfter }`.
fn loop_object(playback: &Playback) -> Result<JsValue, JsValue> {
    to_js(&Loop {
        positions: positions(&playback.positions),
        frames: playback.frames,
        frame_time: playback.frame_time,
        shift: Float64Array::from(playback.loop_shift.as_slice()),
        yaw: playback.loop_yaw,
        bone_error_after: playback.bone_error_after,
    })
}

/// Returns the canonical skeleton: `{ names: string[], parents: Int32Array }` (-1 for the pelvis),
/// in the canonical joint order every canonical position array uses.
#[wasm_bindgen(js_name = canonicalSkeleton)]
pub fn canonical_skeleton() -> Result<JsValue, JsValue> {
    #[derive(Serialize)]
    struct Skeleton {
        names: Vec<&'static str>,
        #[serde(with = "preserve")]
        parents: Int32Array,
    }
    let parents: Vec<i32> = Canonical::ALL
        .iter()
        .map(|c| c.parent().map_or(-1, |p| p.index() as i32))
        .collect();
    to_js(&Skeleton {
        names: Canonical::ALL.iter().map(|c| c.name()).collect(),
        parents: Int32Array::from(parents.as_slice()),
    })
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
        let bvh = bvh::parse(text).map_err(|e| match &file {
            Some(name) => e.in_file(name),
            None => e,
        });
        Ok(Clip {
            bvh: bvh.map_err(WorkspaceError::Bvh)?,
        })
    }

    /// Parses BVH bytes (UTF-8; a BOM or invalid bytes are reported, never guessed).
    #[wasm_bindgen(js_name = fromBytes)]
    pub fn from_bytes(bytes: &[u8], file: Option<String>) -> Result<Clip, JsValue> {
        Ok(Clip {
            bvh: parse_bvh(bytes, file.as_deref())?,
        })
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
        let points = self.bvh.world_positions().data;
        points.iter().flat_map(|p| p.map(|v| v as f32)).collect()
    }

    /// Maps the clip onto the canonical skeleton: `{ positions: Float32Array (frames × 21 × 3, cm,
    /// Y up, floor at 0), frames, frameTime, mapping }` where `mapping` tells which source joint
    /// each canonical joint came from, the units and the up axis. Throws when the rig cannot be
    /// mapped (the message names the missing chain).
    pub fn canonical(&self, file: Option<String>) -> Result<JsValue, JsValue> {
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct Mapped<'a> {
            #[serde(with = "preserve")]
            positions: Float32Array,
            frames: usize,
            frame_time: f64,
            mapping: &'a Mapping,
        }
        let (motion, mapping) = Motion::from_bvh(&self.bvh)
            .map_err(|error| WorkspaceError::Skeleton { file, error })?;
        to_js(&Mapped {
            positions: positions(&motion.positions),
            frames: motion.frames,
            frame_time: motion.frame_time,
            mapping: &mapping,
        })
    }

    /// Finds the clip's gait cycles and returns its representative one as a loop on the
    /// canonical skeleton, `{ positions, frames, frameTime, shift, yaw, boneErrorAfter }` (what
    /// `Workspace.cycle` gives for the same file). Throws when the rig cannot be mapped or the
    /// clip holds no complete cycle.
    pub fn cycle(&self, file: Option<String>) -> Result<JsValue, JsValue> {
        loop_object(&clip_cycle(&self.bvh, file.as_deref())?)
    }

    /// Writes the clip back as BVH text.
    #[wasm_bindgen(js_name = toBvh)]
    pub fn to_bvh(&self) -> String {
        bvh::write(&self.bvh)
    }
}
