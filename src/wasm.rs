//! The browser boundary: the only module that names wasm-bindgen (being built).
