//! Motion signatures: learn per-person motion signatures from motion capture with N-mode SVD
//! (Vasilescu 2002; Kalanov, Cho, Ohya) and synthesize motions that were never recorded.
//!
//! The modules follow the pipeline:
//! [`bvh`] (parse/write, forward kinematics) → [`skeleton`] (canonical joints, name mapping, units,
//! up axis) → [`cycle`] (gait cycles, resampling) → [`motion`] (feature vectors and their inverse) →
//! [`tensor`] (unfold, n-mode product, HOSVD) → [`model`] (signatures, synthesis, recognition) →
//! [`eval`] (leave-one-out validation, baselines); [`workspace`] holds the page's working set of
//! files, model and synthesized motions. Everything computes in plain Rust; the `wasm` module is
//! the only place that knows about the browser.
#![deny(missing_docs)]

pub mod bvh;
pub mod cycle;
pub mod eval;
mod linalg;
pub mod model;
pub mod motion;
pub mod skeleton;
pub mod tensor;
#[cfg(test)]
mod testing;
pub mod workspace;

#[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
pub mod wasm;
