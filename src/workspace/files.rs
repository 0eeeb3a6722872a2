//! Files in the workspace: adding them from bytes, their summaries, labels and label patterns,
//! and a file's own representative cycle.

use std::collections::BTreeMap;

use serde::Serialize;

use super::{Entry, Workspace, WorkspaceError};
use crate::bvh::{self, Bvh};
use crate::cycle::CycleOptions;
use crate::model::LabelPattern;
use crate::motion::{ClipFeatures, FeatureScales, Playback};
use crate::skeleton::{Canonical, Motion};

/// A file's labels: field → value (`person`, `action`, `take`, ...).
pub type Labels = BTreeMap<String, String>;

/// The summary of one workspace file.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct FileInfo {
    /// The file's index in the workspace.
    pub index: usize,
    /// The file name as given.
    pub name: String,
    /// Its labels.
    pub labels: Labels,
    /// Frames in the file.
    pub frames: usize,
    /// Seconds per frame.
    pub frame_time: f64,
    /// Complete gait cycles kept (0 when none).
    pub cycles: usize,
    /// Complete gait cycles in the clip: `cycles`, or more when a long capture kept a sample of
    /// them ([`crate::cycle::MAX_CYCLES`]).
    pub cycles_found: usize,
    /// Index of the representative cycle.
    pub representative: usize,
    /// Duration of each cycle, seconds.
    pub cycle_seconds: Vec<f64>,
    /// Why no cycle was found, when none was.
    pub cycle_error: Option<String>,
    /// The file was refused for not being locomotion (in place, a gesture, a dance): `cycle_error`
    /// says what showed it.
    pub not_locomotion: bool,
    /// The kind of locomotion found (`walk`, `walk-back`, `walk-left`, `walk-right`, `turn`, `run`,
    /// `dash`), when cycles were.
    pub kind: Option<&'static str>,
    /// How sure that kind is, 0.5 (on a decision boundary) to 1.
    pub kind_confidence: Option<f64>,
    /// Tilt of the fitted floor, degrees, when cycles were found.
    pub floor_tilt_degrees: Option<f64>,
    /// The units the rig was found in (`cm`, `m`, `inch`, ...).
    pub units: &'static str,
    /// Canonical joints derived from others rather than read from a joint.
    pub derived: Vec<&'static str>,
    /// What the file has that is legal but likely wrong, one sentence each (joint names used by
    /// more than one joint).
    pub warnings: Vec<String>,
}

/// Parses BVH bytes (UTF-8; a BOM is skipped, invalid bytes are reported, never guessed); `file`
/// names the file in errors.
pub fn parse_bvh(bytes: &[u8], file: Option<&str>) -> Result<Bvh, WorkspaceError> {
    parse_bvh_with_progress(bytes, file, &mut |_| {})
}

/// Parses BVH bytes as [`parse_bvh`] does, telling `progress` the fraction read every few MB
/// (see [`bvh::parse_with_progress`]).
pub fn parse_bvh_with_progress(
    bytes: &[u8],
    file: Option<&str>,
    progress: &mut dyn FnMut(f64),
) -> Result<Bvh, WorkspaceError> {
    // UTF-16 is named as such; other bytes that are not UTF-8 keep the offset of the first.
    let text = bvh::text_of(bytes).map_err(|e| match &e.kind {
        bvh::BvhErrorKind::Encoding { found } if found.starts_with("UTF-16") => {
            WorkspaceError::Bvh(match file {
                Some(name) => e.in_file(name),
                None => e,
            })
        }
        _ => WorkspaceError::NotText {
            file: file.map(str::to_owned),
            offset: std::str::from_utf8(bytes)
                .err()
                .map_or(0, |u| u.valid_up_to()),
        },
    })?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    bvh::parse_with_progress(text, progress).map_err(|e| {
        WorkspaceError::Bvh(match file {
            Some(name) => e.in_file(name),
            None => e,
        })
    })
}

/// Maps a clip onto the canonical skeleton, finds its gait cycles and returns its representative
/// one as a loop on the clip's own bone lengths (what [`Workspace::cycle`] gives for the file).
pub fn clip_cycle(bvh: &Bvh, file: Option<&str>) -> Result<Playback, WorkspaceError> {
    let (motion, _) = Motion::from_bvh(bvh).map_err(|error| WorkspaceError::Skeleton {
        file: file.map(str::to_owned),
        error,
    })?;
    let features =
        ClipFeatures::from_motion(&motion, &CycleOptions::default(), FeatureScales::default())
            .map_err(|error| WorkspaceError::Cycle {
                file: file.map(str::to_owned),
                error,
            })?;
    representative_loop(&features)
}

/// Returns the loop of a clip's representative cycle on its own bone lengths.
fn representative_loop(f: &ClipFeatures) -> Result<Playback, WorkspaceError> {
    Ok(Playback::from_features(
        &f.layout,
        f.representative_features(),
        Some(&f.bone_lengths),
    )?)
}

impl Workspace {
    /// Returns the number of files loaded.
    pub fn file_count(&self) -> usize {
        self.files.len()
    }

    /// Parses a BVH file, maps it onto the canonical skeleton and extracts its cycles; returns its
    /// summary. A file that does not parse or map is an error (and is not kept); one without a
    /// complete cycle is kept with `cycles: 0` and `cycle_error` saying why.
    pub fn add_file(&mut self, name: &str, bytes: &[u8]) -> Result<FileInfo, WorkspaceError> {
        self.add_bvh(name, parse_bvh(bytes, Some(name))?)
    }

    /// Adds a clip parsed already (see [`Workspace::add_file`]); the clip is dropped once mapped,
    /// before its cycles are looked for.
    pub fn add_bvh(&mut self, name: &str, bvh: Bvh) -> Result<FileInfo, WorkspaceError> {
        let (motion, mapping) =
            Motion::from_bvh(&bvh).map_err(|error| WorkspaceError::Skeleton {
                file: Some(name.to_owned()),
                error,
            })?;
        let warnings = bvh.warnings();
        drop(bvh);
        self.files.push(Entry {
            name: name.to_owned(),
            labels: Labels::new(),
            frames: motion.frames,
            frame_time: motion.frame_time,
            features: ClipFeatures::from_motion(&motion, &self.options, FeatureScales::default()),
            mapping,
            warnings,
        });
        self.file_info(self.files.len() - 1)
    }

    /// Returns the summary of file `index` (see [`Workspace::add_file`]).
    pub fn file_info(&self, index: usize) -> Result<FileInfo, WorkspaceError> {
        let e = self.entry(index)?;
        let (cycles, representative, cycle_seconds) = match &e.features {
            Ok(f) => (
                f.cycles.len(),
                f.representative,
                f.extraction.cycles.iter().map(|c| c.duration).collect(),
            ),
            Err(_) => (0, 0, Vec::new()),
        };
        Ok(FileInfo {
            index,
            name: e.name.clone(),
            labels: e.labels.clone(),
            frames: e.frames,
            frame_time: e.frame_time,
            cycles,
            cycles_found: e.features.as_ref().map_or(0, |f| f.extraction.found),
            representative,
            cycle_seconds,
            cycle_error: e.features.as_ref().err().map(ToString::to_string),
            not_locomotion: matches!(
                &e.features,
                Err(crate::motion::MotionError::Cycle(c)) if c.is_not_locomotion()
            ),
            kind: e
                .features
                .as_ref()
                .ok()
                .map(|f| f.extraction.kind.kind.name()),
            kind_confidence: e
                .features
                .as_ref()
                .ok()
                .map(|f| f.extraction.kind.confidence),
            floor_tilt_degrees: e
                .features
                .as_ref()
                .ok()
                .map(|f| f.extraction.ground_fit.tilt_degrees),
            units: e.mapping.units.kind.name(),
            derived: e
                .mapping
                .derived()
                .into_iter()
                .map(Canonical::name)
                .collect(),
            warnings: e.warnings.clone(),
        })
    }

    /// Sets the labels of file `index`.
    pub fn set_labels(&mut self, index: usize, labels: Labels) -> Result<(), WorkspaceError> {
        let count = self.files.len();
        let entry = self
            .files
            .get_mut(index)
            .ok_or(WorkspaceError::NoFile { index, count })?;
        entry.labels = labels;
        Ok(())
    }

    /// Labels some files from their names through a pattern with named fields (e.g.
    /// `dataset-1_{action}_{person}_{take}`; directories and the extension are ignored). Files
    /// whose name does not match keep their labels. Returns, per file given, why it did not match
    /// (`None` when it did). A malformed pattern or an unknown file is an error and changes
    /// nothing.
    pub fn apply_pattern(
        &mut self,
        pattern: &str,
        files: &[usize],
    ) -> Result<Vec<Option<String>>, WorkspaceError> {
        let parsed = LabelPattern::parse(pattern).map_err(WorkspaceError::Pattern)?;
        for &i in files {
            self.entry(i)?;
        }
        let mut misses = Vec::with_capacity(files.len());
        for &i in files {
            let Some(entry) = self.files.get_mut(i) else {
                continue;
            };
            misses.push(match parsed.apply(&entry.name) {
                Ok(labels) => {
                    entry.labels = labels;
                    None
                }
                Err(e) => Some(e.to_string()),
            });
        }
        Ok(misses)
    }

    /// Returns the playback of file `index`'s representative cycle on the file's own bone
    /// lengths (its `loop_shift` is the root travel over one loop, `loop_yaw` the turn).
    pub fn cycle(&self, index: usize) -> Result<Playback, WorkspaceError> {
        representative_loop(self.features(index)?)
    }

    pub(super) fn entry(&self, index: usize) -> Result<&Entry, WorkspaceError> {
        self.files.get(index).ok_or(WorkspaceError::NoFile {
            index,
            count: self.files.len(),
        })
    }

    /// Returns file `index`'s cycle features, or why it has none.
    pub(super) fn features(&self, index: usize) -> Result<&ClipFeatures, WorkspaceError> {
        let entry = self.entry(index)?;
        entry
            .features
            .as_ref()
            .map_err(|error| WorkspaceError::Cycle {
                file: Some(entry.name.clone()),
                error: error.clone(),
            })
    }
}
