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
//!
//! The `engine` feature (on by default) adds the workspace, the signature model and the
//! leave-one-out evaluation (`engine.rs`); without it the module is the viewer build that an
//! embedded figure loads: [`Clip`] (parse, forward kinematics, canonical skeleton, its own cycle)
//! and [`canonical_skeleton`].

#[cfg(feature = "engine")]
mod engine;
mod js;

use wasm_bindgen::prelude::*;

use crate::bvh::{self, Bvh, BvhError};
use crate::cycle::CycleOptions;
use crate::motion::{ClipFeatures, FeatureScales, MotionError, Playback};
use crate::skeleton::{Canonical, Motion};

#[cfg(feature = "engine")]
pub use engine::{merge_leave_one_out, Evaluation, Workspace};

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

use js::to_js;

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

    /// Finds the clip's gait cycles and returns its representative one as a loop on the
    /// canonical skeleton, `{ positions, frames, frameTime, shift, yaw, boneErrorAfter }` (what
    /// `Workspace.cycle` gives for the same file). Throws when the rig cannot be mapped or the
    /// clip holds no complete cycle.
    pub fn cycle(&self, file: Option<String>) -> Result<JsValue, JsValue> {
        let named = |e: &dyn std::fmt::Display| core_error(e, file.as_deref());
        let (motion, _) = Motion::from_bvh(&self.bvh).map_err(|e| named(&e))?;
        let features =
            ClipFeatures::from_motion(&motion, &CycleOptions::default(), FeatureScales::default())
                .map_err(|e| named(&e))?;
        cycle_loop(&features).map_err(|e| named(&e))
    }

    /// Writes the clip back as BVH text.
    #[wasm_bindgen(js_name = toBvh)]
    pub fn to_bvh(&self) -> String {
        bvh::write(&self.bvh)
    }
}

/// Returns the loop object of a clip's representative cycle on its own bone lengths.
fn cycle_loop(f: &ClipFeatures) -> Result<JsValue, MotionError> {
    let playback = Playback::from_features(
        &f.layout,
        f.representative_features(),
        Some(&f.bone_lengths),
    )?;
    Ok(loop_object(&playback))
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
