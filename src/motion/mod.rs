//! Cycle features: fixed-length feature vectors of gait cycles and their inverse.
//!
//! [`ClipFeatures`] turns a clip into one feature vector per complete cycle ([`Layout`] documents the
//! vector); [`Playback`] turns any feature vector, real or synthesized, back into a playable, looping
//! world-space motion (optionally on a given person's bone lengths); [`BvhExport`] writes such a
//! motion as BVH on the canonical skeleton (joints named canonically or after the observed rig,
//! [`JointNames`]). The metrics every later stage reports — MPJPE, root
//! velocity error, duration error, foot skating — live on [`Layout`] and [`Playback`].
//!
//! Bones are the 20 `(parent, child)` pairs of the canonical skeleton, indexed by child: bone `i`
//! ends at `Canonical::ALL[i + 1]` (see [`bones`]).

pub mod body;
mod error;
mod export;
mod floor;
mod layout;
mod playback;
mod rig;

pub use error::MotionError;
pub use export::{to_bvh, to_bvh_named, BvhExport, JointNames};
pub(crate) use layout::MetricLayout;
pub use layout::{Block, FeatureScales, Layout};
pub use playback::Playback;

pub use crate::cycle::CyclePose;

use crate::bvh::Bvh;
use crate::cycle::vec3::{dist, quantile};
use crate::cycle::{CycleOptions, Cycles};
use crate::skeleton::{Canonical, Mapping, Motion};
use serde::Serialize;

/// Number of canonical bones.
pub const BONE_COUNT: usize = 20;

/// Returns the canonical bones as `(parent, child)` pairs, in the order of their child in
/// [`Canonical::ALL`] (the pelvis has no bone).
pub fn bones() -> [(Canonical, Canonical); BONE_COUNT] {
    let mut out = [(Canonical::Pelvis, Canonical::Spine); BONE_COUNT];
    for (slot, child) in out.iter_mut().zip(Canonical::ALL.iter().skip(1)) {
        *slot = (child.parent().unwrap_or(Canonical::Pelvis), *child);
    }
    out
}

/// Measures a motion's bone lengths: the median over frames of each bone's length, cm, in
/// [`bones`] order.
pub fn bone_lengths(motion: &Motion) -> Vec<f64> {
    bones()
        .iter()
        .map(|&(p, c)| {
            let l: Vec<f64> = (0..motion.frames)
                .map(|f| dist(motion.at(f, p), motion.at(f, c)))
                .collect();
            quantile(&l, 0.5).unwrap_or(0.0)
        })
        .collect()
}

/// Returns the mean of several people's bone lengths (each in [`bones`] order), for a synthetic
/// person with no skeleton of their own; `None` when `people` is empty or the lengths disagree in
/// count.
pub fn mean_bone_lengths<'a>(people: impl IntoIterator<Item = &'a [f64]>) -> Option<Vec<f64>> {
    let mut sum = [0.0; BONE_COUNT];
    let mut n = 0usize;
    for lengths in people {
        if lengths.len() != BONE_COUNT {
            return None;
        }
        for (s, l) in sum.iter_mut().zip(lengths) {
            *s += l;
        }
        n += 1;
    }
    (n > 0).then(|| sum.iter().map(|s| s / n as f64).collect())
}

/// The feature vectors of every complete cycle of one clip.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClipFeatures {
    /// The layout of every vector in `cycles`.
    pub layout: Layout,
    /// One feature vector per complete cycle, in clip order (real repeats of the same motion).
    pub cycles: Vec<Vec<f64>>,
    /// Index of the representative cycle in `cycles` (the medoid by MPJPE).
    pub representative: usize,
    /// How the file's joints were mapped onto the canonical skeleton; `None` when the features were
    /// built from an already mapped [`Motion`] ([`ClipFeatures::from_motion`]), whose caller holds it.
    pub mapping: Option<Mapping>,
    /// The person's bone lengths in cm, median over the clip, in [`bones`] order.
    pub bone_lengths: Vec<f64>,
    /// The cycle analysis the vectors came from (strikes, contacts, timing).
    pub extraction: Cycles,
}

impl ClipFeatures {
    /// Maps a BVH clip onto the canonical skeleton, extracts its cycles (`opts`) and encodes each
    /// in the layout of `opts.frames` samples with the block scales `scales`.
    pub fn from_bvh(
        bvh: &Bvh,
        opts: &CycleOptions,
        scales: FeatureScales,
    ) -> Result<ClipFeatures, MotionError> {
        let (motion, mapping) = Motion::from_bvh(bvh)?;
        let mut features = ClipFeatures::from_motion(&motion, opts, scales)?;
        features.mapping = Some(mapping);
        Ok(features)
    }

    /// Extracts the cycles of an already mapped motion (`opts`) and encodes each as a feature
    /// vector in the layout of `opts.frames` samples with the block scales `scales`.
    pub fn from_motion(
        motion: &Motion,
        opts: &CycleOptions,
        scales: FeatureScales,
    ) -> Result<ClipFeatures, MotionError> {
        scales
            .validate()
            .map_err(|problem| MotionError::BadScales { problem })?;
        let extraction = Cycles::extract(motion, opts)?;
        let layout = Layout::new(opts.frames, scales);
        let cycles = extraction
            .cycles
            .iter()
            .map(|c| layout.encode(&c.pose))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ClipFeatures {
            layout,
            cycles,
            representative: extraction.representative,
            mapping: None,
            bone_lengths: bone_lengths(motion),
            extraction,
        })
    }

    /// Returns the representative cycle's feature vector.
    pub fn representative_features(&self) -> &[f64] {
        &self.cycles[self.representative]
    }
}
