//! The engine's half of the boundary: the workspace (clips, labels, the signature model,
//! synthesized motions) and the leave-one-out evaluation. Left out of a viewer build
//! (`--no-default-features`), which keeps only [`super::Clip`] and the canonical skeleton.

use std::cell::{RefCell, RefMut};
use std::collections::BTreeMap;

use serde::Serialize;

use wasm_bindgen::prelude::*;

use super::js::{self, to_js};
use super::{core_error, cycle_loop, loop_object, set, Clip};
use crate::cycle::CycleOptions;
use crate::eval::{
    read_snapshot, unfair_take, write_snapshot, EvalData, LeaveOneOut, Table, TablePart, Variant,
};
use crate::model::align::PhaseAlignment;
use crate::model::mirror::mirror_prior;
use crate::model::{
    Corpus, LabelPattern, Method, Repeats, Ridge, Sample, Signature, SignatureModel,
};
use crate::motion::{to_bvh, ClipFeatures, FeatureScales, Layout, Playback};
use crate::skeleton::{Canonical, Mapping, Motion};

/// A loaded clip in a [`Workspace`]: its labels and cycle features (or why it has none).
struct Entry {
    name: String,
    labels: BTreeMap<String, String>,
    frames: usize,
    frame_time: f64,
    features: Result<ClipFeatures, String>,
    mapping: Mapping,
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

/// A synthesized motion kept for playback and export.
struct Output {
    features: Vec<f64>,
    bone_lengths: Vec<f64>,
}

/// The current model and where its rows came from.
struct Built {
    model: SignatureModel,
    /// Workspace file of every corpus sample.
    files: Vec<usize>,
    people: Vec<String>,
    actions: Vec<String>,
    layout: Layout,
    /// How the training cycles were phase-aligned; new clips are aligned to the same templates.
    alignment: PhaseAlignment,
}

/// Returns the element-wise mean of vectors of equal length (empty input: empty output).
fn mean_of<'a>(rows: impl IntoIterator<Item = &'a [f64]>) -> Vec<f64> {
    let mut sum: Vec<f64> = Vec::new();
    let mut n = 0.0_f64;
    for r in rows {
        if sum.is_empty() {
            sum = vec![0.0; r.len()];
        }
        for (s, v) in sum.iter_mut().zip(r) {
            *s += v;
        }
        n += 1.0;
    }
    sum.iter_mut().for_each(|s| *s /= n.max(1.0));
    sum
}

/// The page's working set: loaded clips with their cycle features, labels and (once built) the
/// signature model, plus every synthesized motion (addressed by id) for playback and export.
///
/// Methods that fail throw a JS `Error` and leave the workspace as it was.
#[wasm_bindgen]
pub struct Workspace {
    files: Vec<Entry>,
    options: CycleOptions,
    built: Option<Built>,
    outputs: Vec<Output>,
    /// The last leave-one-out grid: phase-aligning the corpus costs as much as a sixth of the
    /// summary table, and the page asks for the same files again.
    evaluated: RefCell<Option<Evaluated>>,
}

/// A leave-one-out grid and what it was built from.
struct Evaluated {
    /// The files and their labels (a label edit builds the grid again).
    key: Vec<(u32, BTreeMap<String, String>)>,
    data: EvalData,
    layout: Layout,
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

    fn built(&self) -> Result<&Built, JsValue> {
        self.built
            .as_ref()
            .ok_or_else(|| core_error(&"no model yet: build one first", None))
    }

    /// Returns a file's cycles as a sample, phase-aligned to the built model's template of its
    /// action (as the training cycles were) when there is a model that knows the action.
    fn aligned(&self, index: usize) -> Result<Sample, JsValue> {
        let entry = self.entry(index)?;
        let f = self.features(index)?;
        let cycles = match &self.built {
            Some(b) => b.alignment.align_all(
                &b.layout,
                entry.labels.get(&b.alignment.field).map(String::as_str),
                &f.cycles,
            ),
            None => f.cycles.clone(),
        };
        Ok(Sample {
            name: String::new(),
            labels: BTreeMap::new(),
            cycles,
            representative: f.representative,
        })
    }

    /// Returns a file's aligned training vector (representative or mean cycle, as the model's
    /// options say).
    fn value(&self, index: usize, repeats: Repeats) -> Result<Vec<f64>, JsValue> {
        Ok(self.aligned(index)?.value(repeats))
    }

    /// Returns each observed file's level index (its `field` label looked up in `levels`) and the
    /// features it contributes under `repeats`; a label the model does not know is an error.
    fn observed_values(
        &self,
        observed: &[u32],
        field: &str,
        levels: &[String],
        repeats: Repeats,
    ) -> Result<Vec<(usize, Vec<f64>)>, JsValue> {
        let mut pairs = Vec::with_capacity(observed.len());
        for &i in observed {
            let i = i as usize;
            let entry = self.entry(i)?;
            let label = entry.labels.get(field);
            let Some(level) = label.and_then(|l| levels.iter().position(|x| x == l)) else {
                return Err(core_error(
                    &format!(
                        "its {field} {:?} is not one of the model's ({})",
                        label.map_or("", String::as_str),
                        levels.join(", ")
                    ),
                    Some(&entry.name),
                ));
            };
            pairs.push((level, self.value(i, repeats)?));
        }
        Ok(pairs)
    }

    /// Returns the mean bone lengths of some workspace files (a person's skeleton).
    fn bones_of(&self, files: &[usize]) -> Vec<f64> {
        mean_of(
            files
                .iter()
                .filter_map(|&i| self.features(i).ok())
                .map(|f| f.bone_lengths.as_slice()),
        )
    }

    /// Stores synthesized motions; returns their ids.
    fn keep(&mut self, motions: Vec<Vec<f64>>, bone_lengths: &[Vec<f64>]) -> Vec<usize> {
        motions
            .into_iter()
            .zip(bone_lengths)
            .map(|(features, bones)| {
                self.outputs.push(Output {
                    features,
                    bone_lengths: bones.clone(),
                });
                self.outputs.len() - 1
            })
            .collect()
    }

    fn output(&self, id: usize) -> Result<&Output, JsValue> {
        self.outputs
            .get(id)
            .filter(|o| !o.features.is_empty())
            .ok_or_else(|| {
                core_error(
                    &format!("no synthesized motion {id} (or it was forgotten)"),
                    None,
                )
            })
    }

    fn playback(&self, id: usize) -> Result<Playback, JsValue> {
        let out = self.output(id)?;
        let layout = &self.built()?.layout;
        let bones = (!out.bone_lengths.is_empty()).then_some(out.bone_lengths.as_slice());
        Playback::from_features(layout, &out.features, bones).map_err(|e| core_error(&e, None))
    }

    /// Returns the files of the model's people: person index → its files.
    fn person_files(&self, built: &Built) -> Vec<Vec<usize>> {
        built
            .people
            .iter()
            .map(|p| {
                built
                    .files
                    .iter()
                    .copied()
                    .filter(|&i| self.files.get(i).and_then(|e| e.labels.get("person")) == Some(p))
                    .collect()
            })
            .collect()
    }

    /// Builds a corpus of workspace files (each needs cycles and `person`/`action` labels), its
    /// cycles phase-aligned per action as `mosig eval` aligns them.
    fn corpus(
        &self,
        files: &[u32],
    ) -> Result<(Corpus, Vec<usize>, Layout, PhaseAlignment), JsValue> {
        let mut corpus = Corpus::new();
        let mut used = Vec::new();
        let mut layout = None;
        for &i in files {
            let i = i as usize;
            let entry = self.entry(i)?;
            let f = self.features(i)?;
            for field in ["person", "action"] {
                if !entry.labels.contains_key(field) {
                    return Err(core_error(
                        &format!("no '{field}' label (set a pattern or edit the labels)"),
                        Some(&entry.name),
                    ));
                }
            }
            corpus
                .push(
                    &entry.name,
                    entry.labels.clone(),
                    f.cycles.clone(),
                    f.representative,
                )
                .map_err(|e| core_error(&e, Some(&entry.name)))?;
            used.push(i);
            layout.get_or_insert_with(|| f.layout.clone());
        }
        let layout = layout.ok_or_else(|| core_error(&"no files given for the model", None))?;
        let alignment = PhaseAlignment::fit(&mut corpus, &layout, "action");
        Ok((corpus, used, layout, alignment))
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
            built: None,
            outputs: Vec::new(),
            evaluated: RefCell::new(None),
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
        let features = ClipFeatures::from_motion(&motion, &self.options, FeatureScales::default())
            .map_err(|e| e.to_string());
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
        let labels = js::string_map(&labels).map_err(|e| core_error(&e, None))?;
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
        cycle_loop(self.features(index)?).map_err(|e| core_error(&e, None))
    }
    /// Labels some files from their names through a pattern with named fields (e.g.
    /// `dataset-1_{action}_{person}_{take}`; directories and the extension are ignored). Files
    /// whose name does not match keep their labels. Returns, per file given, the reason it did not
    /// match or null. A malformed pattern throws and changes nothing.
    #[wasm_bindgen(js_name = applyPattern)]
    pub fn apply_pattern(&mut self, pattern: &str, files: &[u32]) -> Result<Vec<JsValue>, JsValue> {
        let parsed = LabelPattern::parse(pattern).map_err(|e| core_error(&e, None))?;
        for &i in files {
            self.entry(i as usize)?;
        }
        let mut out = Vec::with_capacity(files.len());
        for &i in files {
            let Some(entry) = self.files.get_mut(i as usize) else {
                continue;
            };
            match parsed.apply(&entry.name) {
                Ok(labels) => {
                    entry.labels = labels;
                    out.push(JsValue::NULL);
                }
                Err(e) => out.push(JsValue::from_str(&e.to_string())),
            }
        }
        Ok(out)
    }

    /// Returns the model methods `[{ name, description }]`, `best` first.
    pub fn methods(&self) -> JsValue {
        #[derive(Serialize)]
        struct Named {
            name: &'static str,
            description: &'static str,
        }
        let mut all = vec![Named {
            name: "best",
            description: Method::BEST.description(),
        }];
        all.extend(Method::ALL.iter().map(|m| Named {
            name: m.name(),
            description: m.description(),
        }));
        to_js(&all)
    }

    /// Builds the signature model of some files (`options` = `{ method, personRank, actionRank,
    /// ridge }`, nulls for the method's own); returns `{ people, actions, method, description,
    /// spectra: [{ name, values }], personCoords, actionCoords }` (coordinates: rows of the person
    /// and action factors). On error the previous model stays.
    pub fn build(&mut self, options: JsValue, files: &[u32]) -> Result<JsValue, JsValue> {
        let page = js::page_options(&options).map_err(|e| core_error(&e, None))?;
        let method = Method::parse(page.method.as_deref().unwrap_or("best"))
            .map_err(|e| core_error(&e, None))?;
        let mut opts = method.options();
        if page.person_rank.is_some() {
            opts.ranks.person = page.person_rank;
        }
        if page.action_rank.is_some() {
            opts.ranks.action = page.action_rank;
        }
        if let Some(r) = page.ridge {
            opts.ridge = Ridge::Fixed(r);
        }
        let (corpus, used, layout, alignment) = self.corpus(files)?;
        let model =
            SignatureModel::from_corpus(&corpus, &opts).map_err(|e| core_error(&e, None))?;
        let level = |mode: usize| {
            model
                .data
                .modes
                .get(mode)
                .map(|m| m.levels.clone())
                .unwrap_or_default()
        };
        let (people, actions) = (level(model.person_mode), level(model.action_mode));
        let hosvd = &model.people.hosvd;
        let coords = |mode: usize| -> Vec<Vec<f64>> {
            hosvd.factors.get(mode).map_or_else(Vec::new, |u| {
                u.row_iter()
                    .map(|r| r.iter().take(2).copied().collect())
                    .collect()
            })
        };
        let mut names: Vec<String> = model.data.modes.iter().map(|m| m.name.clone()).collect();
        names.push("features".into());
        #[derive(Serialize)]
        struct Spectrum<'a> {
            name: &'a str,
            values: &'a [f64],
        }
        let spectra: Vec<Spectrum> = names
            .iter()
            .zip(&hosvd.singular_values)
            .map(|(name, values)| Spectrum { name, values })
            .collect();
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct Summary<'a> {
            people: &'a [String],
            actions: &'a [String],
            method: &'static str,
            description: &'static str,
            spectra: Vec<Spectrum<'a>>,
            person_coords: Vec<Vec<f64>>,
            action_coords: Vec<Vec<f64>>,
        }
        let summary = to_js(&Summary {
            people: &people,
            actions: &actions,
            method: method.name(),
            description: method.description(),
            spectra,
            person_coords: coords(model.person_mode),
            action_coords: coords(model.action_mode),
        });
        self.built = Some(Built {
            model,
            files: used,
            people,
            actions,
            layout,
            alignment,
        });
        Ok(summary)
    }

    /// Solves a new person's signature from observed files (their `action` labels name the
    /// model's actions; several = eq. 8) and synthesizes every action: `{ motions: [{ action, id,
    /// mirrored }] }`. With `mirror`, an action whose left/right partner is observed is that
    /// observation mirrored instead ([`mirror_prior`]; `mirrored` says which).
    #[wasm_bindgen(js_name = synthesizePerson)]
    pub fn synthesize_person(
        &mut self,
        observed: &[u32],
        mirror: Option<bool>,
    ) -> Result<JsValue, JsValue> {
        let built = self.built()?;
        let repeats = built.model.options.repeats;
        let pairs = self.observed_values(observed, "action", &built.actions, repeats)?;
        let refs: Vec<(usize, &[f64])> = pairs.iter().map(|(a, v)| (*a, v.as_slice())).collect();
        let signature = built
            .model
            .signature(&refs)
            .map_err(|e| core_error(&e, None))?;
        let mut motions = built
            .model
            .synthesize(&signature)
            .map_err(|e| core_error(&e, None))?;
        let actions = built.actions.clone();
        let n = actions.len().min(motions.len());
        let mirrored = match mirror {
            Some(true) if motions.len() == actions.len() => mirror_prior(
                &mut motions,
                &refs,
                &actions,
                &built.model.people.cell_means,
                &built.layout,
            )
            .map_err(|e| core_error(&e, None))?,
            _ => Vec::new(),
        };
        let bones = self.bones_of(&observed.iter().map(|&i| i as usize).collect::<Vec<_>>());
        let ids = self.keep(motions.into_iter().take(n).collect(), &vec![bones; n]);
        Ok(named_motions("action", &actions, &ids, Some(&mirrored)))
    }

    /// Synthesizes a new action for every known person from observed files of known people
    /// (basis C): `{ motions: [{ person, id }] }`.
    #[wasm_bindgen(js_name = newAction)]
    pub fn new_action(&mut self, observed: &[u32]) -> Result<JsValue, JsValue> {
        let built = self.built()?;
        let repeats = built.model.options.repeats;
        let pairs = self.observed_values(observed, "person", &built.people, repeats)?;
        let refs: Vec<(usize, &[f64])> = pairs.iter().map(|(p, v)| (*p, v.as_slice())).collect();
        let (_, motions) = built
            .model
            .new_action(&refs)
            .map_err(|e| core_error(&e, None))?;
        let people = built.people.clone();
        let bones: Vec<Vec<f64>> = self
            .person_files(built)
            .iter()
            .map(|f| self.bones_of(f))
            .collect();
        let n = people.len().min(motions.len());
        let ids = self.keep(motions.into_iter().take(n).collect(), &bones);
        Ok(named_motions("person", &people, &ids, None))
    }

    /// Synthesizes every action of the signature `(1 − t)·a + t·b` of two known people (`t`
    /// outside [0, 1] extrapolates): `{ motions: [{ action, id }] }`.
    pub fn blend(&mut self, a: &str, b: &str, t: f64) -> Result<JsValue, JsValue> {
        let built = self.built()?;
        let find = |name: &str| {
            built
                .people
                .iter()
                .position(|p| p == name)
                .ok_or_else(|| core_error(&format!("no person '{name}' in the model"), None))
        };
        let (ia, ib) = (find(a)?, find(b)?);
        let m = &built.model;
        let sa = m.person_signature(ia).map_err(|e| core_error(&e, None))?;
        let sb = m.person_signature(ib).map_err(|e| core_error(&e, None))?;
        let mixed = Signature::blend(&sa, &sb, t).map_err(|e| core_error(&e, None))?;
        let motions = m.synthesize(&mixed).map_err(|e| core_error(&e, None))?;
        let files = self.person_files(built);
        let (ba, bb) = (self.bones_of(&files[ia]), self.bones_of(&files[ib]));
        let bones: Vec<f64> = ba
            .iter()
            .zip(&bb)
            .map(|(x, y)| (1.0 - t) * x + t * y)
            .collect();
        let actions = built.actions.clone();
        let n = actions.len().min(motions.len());
        let ids = self.keep(motions.into_iter().take(n).collect(), &vec![bones; n]);
        Ok(named_motions("action", &actions, &ids, None))
    }

    /// Recognizes file `index`: `{ person, action, people, actions, distances, residuals }`
    /// (distance of its signature to each known person; fit residual as each action).
    pub fn recognize(&self, index: usize) -> Result<JsValue, JsValue> {
        let built = self.built()?;
        let features = self.value(index, built.model.options.repeats)?;
        let r = built
            .model
            .recognize(&features)
            .map_err(|e| core_error(&e, None))?;
        #[derive(Serialize)]
        struct Out<'a> {
            person: &'a str,
            action: &'a str,
            people: &'a [String],
            actions: &'a [String],
            distances: &'a [f64],
            residuals: &'a [f64],
        }
        Ok(to_js(&Out {
            person: built.people.get(r.person).map_or("", String::as_str),
            action: built.actions.get(r.action).map_or("", String::as_str),
            people: &built.people,
            actions: &built.actions,
            distances: &r.distances,
            residuals: &r.action_residuals,
        }))
    }

    /// Returns the nearest of some files to synthesized motion `id` (plain Euclidean distance of
    /// the representative-cycle feature vectors, the evaluation's NN rule): `{ file, distance }`.
    pub fn nearest(&self, id: usize, candidates: &[u32]) -> Result<JsValue, JsValue> {
        let out = self.output(id)?;
        let mut best: Option<(usize, f64)> = None;
        for &i in candidates {
            let sample = self.aligned(i as usize)?;
            let d = sample
                .features()
                .iter()
                .zip(&out.features)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            if best.map_or(true, |(_, bd)| d < bd) {
                best = Some((i as usize, d));
            }
        }
        let (file, distance) = best.ok_or_else(|| core_error(&"no candidate motions", None))?;
        let o: JsValue = js_sys::Object::new().into();
        set(&o, "file", JsValue::from_f64(file as f64));
        set(&o, "distance", JsValue::from_f64(distance));
        Ok(o)
    }

    /// Compares synthesized motion `id` with file `index`'s representative cycle: `{ mpjpe (cm),
    /// rootVelocity (cm/s), duration (s) }`.
    pub fn compare(&self, id: usize, index: usize) -> Result<JsValue, JsValue> {
        let out = self.output(id)?;
        let layout = &self.built()?.layout;
        let sample = self.aligned(index)?;
        let real = sample.features();
        let o: JsValue = js_sys::Object::new().into();
        set(
            &o,
            "mpjpe",
            JsValue::from_f64(layout.mpjpe(&out.features, real)),
        );
        set(
            &o,
            "rootVelocity",
            JsValue::from_f64(layout.root_velocity_error(&out.features, real)),
        );
        set(
            &o,
            "duration",
            JsValue::from_f64(layout.duration_error(&out.features, real)),
        );
        Ok(o)
    }

    /// Frees synthesized motions the page no longer shows; their ids stay taken (and unusable).
    pub fn forget(&mut self, ids: &[u32]) {
        for &id in ids {
            if let Some(out) = self.outputs.get_mut(id as usize) {
                *out = Output {
                    features: Vec::new(),
                    bone_lengths: Vec::new(),
                };
            }
        }
    }

    /// Returns the playback loop of synthesized motion `id` (see [`Workspace::cycle`]).
    pub fn motion(&self, id: usize) -> Result<JsValue, JsValue> {
        Ok(loop_object(&self.playback(id)?))
    }

    /// Returns synthesized motion `id` as BVH text on the canonical skeleton.
    #[wasm_bindgen(js_name = exportBvh)]
    pub fn export_bvh(&self, id: usize) -> Result<String, JsValue> {
        Ok(to_bvh(&self.playback(id)?))
    }

    /// Computes the leave-one-out table over files forming a full person × action grid (take
    /// `001`, other takes as the noise floor): the summary rows (baselines, the paper's plain
    /// method, the best method), or with `all` every variant `mosig eval` prints:
    /// `{ columns, rows, cases, text }`.
    #[wasm_bindgen(js_name = leaveOneOut)]
    pub fn leave_one_out(&self, files: &[u32], all: bool) -> Result<JsValue, JsValue> {
        let evaluated = self.evaluated(files)?;
        let Evaluated { data, layout, .. } = &*evaluated;
        let loo = LeaveOneOut::new(data, layout).map_err(|e| core_error(&e, None))?;
        let table = loo
            .table(&table_variants(all))
            .map_err(|e| core_error(&e, None))?;
        Ok(table_object(&table))
    }

    /// Builds the leave-one-out grid of `files` ahead of [`Workspace::leave_one_out`] (phase
    /// alignment included), which then starts computing at once.
    #[wasm_bindgen(js_name = prepareLeaveOneOut)]
    pub fn prepare_leave_one_out(&self, files: &[u32]) -> Result<(), JsValue> {
        self.evaluated(files).map(|_| ())
    }

    /// Returns the leave-one-out grid of `files` (as [`Workspace::leave_one_out`] builds it) as
    /// snapshot bytes for [`Evaluation`]s on other threads: each computes a part of the table,
    /// and [`merge_leave_one_out`] puts the parts together.
    #[wasm_bindgen(js_name = leaveOneOutSnapshot)]
    pub fn leave_one_out_snapshot(&self, files: &[u32]) -> Result<Vec<u8>, JsValue> {
        let evaluated = self.evaluated(files)?;
        let Evaluated { data, layout, .. } = &*evaluated;
        Ok(write_snapshot(data, layout))
    }

    /// Returns the cached leave-one-out grid of `files`, built again when the files or their
    /// labels changed.
    fn evaluated(&self, files: &[u32]) -> Result<RefMut<'_, Evaluated>, JsValue> {
        // The same clips as `mosig eval`: a second take read circularly is no fair noise floor.
        let fair: Vec<u32> = files
            .iter()
            .copied()
            .filter(|&i| {
                let (Ok(entry), Ok(f)) = (self.entry(i as usize), self.features(i as usize)) else {
                    return true;
                };
                unfair_take(&entry.labels, f, "001").is_none()
            })
            .collect();
        let key = fair
            .iter()
            .map(|&i| Ok((i, self.entry(i as usize)?.labels.clone())))
            .collect::<Result<Vec<_>, JsValue>>()?;
        let mut cache = self.evaluated.borrow_mut();
        let grid = match cache.take() {
            Some(e) if e.key == key => e,
            old => {
                // The old grid goes before the new one is built (tens of MB).
                drop(old);
                let (corpus, _, layout, _) = self.corpus(&fair)?;
                let data =
                    EvalData::from_corpus(&corpus, &[], "001").map_err(|e| core_error(&e, None))?;
                Evaluated { key, data, layout }
            }
        };
        Ok(RefMut::map(cache, |c| c.insert(grid)))
    }
}

/// Returns the variants of the page's table: the summary rows, or with `all` every variant.
fn table_variants(all: bool) -> Vec<Variant> {
    if all {
        Variant::standard()
    } else {
        Variant::summary()
    }
}

/// Returns a leave-one-out table as `{ columns, rows, cases, text }`: rows of formatted cells.
fn table_object(table: &Table) -> JsValue {
    let pct = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v:.1}"));
    let rows: Vec<Vec<String>> = table
        .rows
        .iter()
        .map(|r| {
            vec![
                r.section.clone(),
                r.method.clone(),
                r.cases.to_string(),
                format!("{:.2}", r.mpjpe_cm),
                format!("{:.2}", r.root_velocity_error),
                format!("{:.3}", r.duration_error_s),
                pct(r.nn_all_pct),
                pct(r.nn_action_pct),
            ]
        })
        .collect();
    let columns = [
        "section",
        "method",
        "cases",
        "MPJPE cm",
        "root vel. err",
        "duration err s",
        "NN-all %",
        "NN-action %",
    ];
    #[derive(Serialize)]
    struct Out<'a> {
        columns: [&'a str; 8],
        rows: Vec<Vec<String>>,
        cases: usize,
        text: String,
    }
    to_js(&Out {
        columns,
        rows,
        cases: table.rows.iter().map(|r| r.cases).sum(),
        text: table.to_string(),
    })
}

/// A leave-one-out grid on another thread (a web worker): computes parts of the table.
#[wasm_bindgen]
pub struct Evaluation {
    data: EvalData,
    layout: Layout,
}

#[wasm_bindgen]
impl Evaluation {
    /// Reads snapshot bytes from [`Workspace::leave_one_out_snapshot`].
    #[wasm_bindgen(constructor)]
    pub fn new(snapshot: &[u8]) -> Result<Evaluation, JsValue> {
        let (data, layout) = read_snapshot(snapshot).map_err(|e| core_error(&e, None))?;
        Ok(Evaluation { data, layout })
    }

    /// Computes part `index` of `count` of the table (summary rows, or with `all` every variant)
    /// as bytes for [`merge_leave_one_out`].
    pub fn part(&self, all: bool, index: usize, count: usize) -> Result<Vec<u8>, JsValue> {
        let loo = LeaveOneOut::new(&self.data, &self.layout).map_err(|e| core_error(&e, None))?;
        loo.part(&table_variants(all), index, count)
            .map(|p| p.to_bytes())
            .map_err(|e| core_error(&e, None))
    }
}

/// Merges the parts of one table (bytes from [`Evaluation::part`], any order) into the table
/// [`Workspace::leave_one_out`] returns: `{ columns, rows, cases, text }`.
#[wasm_bindgen(js_name = mergeLeaveOneOut)]
pub fn merge_leave_one_out(parts: Vec<js_sys::Uint8Array>, all: bool) -> Result<JsValue, JsValue> {
    let parts = parts
        .iter()
        .map(|p| TablePart::from_bytes(&p.to_vec()))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| core_error(&e, None))?;
    let table = TablePart::merge(&parts, &table_variants(all)).map_err(|e| core_error(&e, None))?;
    Ok(table_object(&table))
}

impl Default for Workspace {
    fn default() -> Self {
        Workspace::new()
    }
}

/// Returns `{ motions: [{ <key>: name, id }] }` pairing names with output ids; with `mirrored`,
/// each motion also says whether its index is among those (`mirrored: bool`).
fn named_motions(
    key: &str,
    names: &[String],
    ids: &[usize],
    mirrored: Option<&[usize]>,
) -> JsValue {
    let motions = js_sys::Array::new();
    for (k, (name, id)) in names.iter().zip(ids).enumerate() {
        let m: JsValue = js_sys::Object::new().into();
        set(&m, key, JsValue::from_str(name));
        set(&m, "id", JsValue::from_f64(*id as f64));
        if let Some(mirrored) = mirrored {
            set(&m, "mirrored", JsValue::from_bool(mirrored.contains(&k)));
        }
        motions.push(&m);
    }
    let out: JsValue = js_sys::Object::new().into();
    set(&out, "motions", motions.into());
    out
}
