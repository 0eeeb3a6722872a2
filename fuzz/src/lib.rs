//! Input generators for the fuzz targets: synthetic walks on a canonical rig (the generated corpus
//! the `pipeline` target builds its model from) and a structure-aware BVH generator.

pub mod pipeline;
pub mod rig;
pub mod walk;
