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

use wasm_bindgen::prelude::*;

use crate::bvh::{self, Bvh, BvhError};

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
        self.bvh
            .world_positions()
            .data
            .iter()
            .flat_map(|p| p.map(|v| v as f32))
            .collect()
    }

    /// Writes the clip back as BVH text.
    #[wasm_bindgen(js_name = toBvh)]
    pub fn to_bvh(&self) -> String {
        bvh::write(&self.bvh)
    }
}
