//! The workspace's signature model: building it from labelled files with the page's options,
//! what it tells about its people and actions, and recognition of a file.

use std::collections::HashMap;
use std::sync::Mutex;

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize};

use super::{Workspace, WorkspaceError};
use crate::eval::newpeople::{
    choose_identity, identity_curve, CurvePoint, CURVE_POINTS, IDENTITY_SLACK_CM,
};
use crate::eval::{EvalData, EvalError};
use crate::model::align::PhaseAlignment;
use crate::model::{Corpus, Method, Repeats, Ridge, Sample, SignatureModel};
use crate::motion::body::{is_measurable, retarget};
use crate::motion::{mean_bone_lengths, ClipFeatures, Layout};

/// The options of a model build: `{ method, personRank, actionRank, ridge }`, each missing or
/// null for the method's own (`method` defaults to `best`).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase", default)]
pub struct BuildOptions {
    /// The method's name ([`methods`]).
    #[serde(deserialize_with = "method_name")]
    pub method: Option<String>,
    /// Rank of the person mode.
    #[serde(deserialize_with = "person_rank")]
    pub person_rank: Option<usize>,
    /// Rank of the action mode.
    #[serde(deserialize_with = "action_rank")]
    pub action_rank: Option<usize>,
    /// A fixed relative ridge strength.
    #[serde(deserialize_with = "ridge")]
    pub ridge: Option<f64>,
}

fn method_name<'de, D: Deserializer<'de>>(d: D) -> Result<Option<String>, D::Error> {
    Option::<String>::deserialize(d)
        .map_err(|_| D::Error::custom("bad model options: method must be a string"))
}

fn person_rank<'de, D: Deserializer<'de>>(d: D) -> Result<Option<usize>, D::Error> {
    rank(d, "personRank")
}

fn action_rank<'de, D: Deserializer<'de>>(d: D) -> Result<Option<usize>, D::Error> {
    rank(d, "actionRank")
}

/// Reads a rank: a whole number ≥ 0 (a JS number arrives as a float), or null.
fn rank<'de, D: Deserializer<'de>>(d: D, name: &str) -> Result<Option<usize>, D::Error> {
    let bad = || {
        D::Error::custom(format!(
            "bad model options: {name} must be a whole number ≥ 0"
        ))
    };
    match Option::<f64>::deserialize(d).map_err(|_| bad())? {
        Some(r) if r >= 0.0 && r.fract() == 0.0 && r <= f64::from(u32::MAX) => Ok(Some(r as usize)),
        Some(_) => Err(bad()),
        None => Ok(None),
    }
}

fn ridge<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    Option::<f64>::deserialize(d)
        .map_err(|_| D::Error::custom("bad model options: ridge must be a number"))
}

/// A model method the page offers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MethodInfo {
    /// Its name for [`BuildOptions::method`].
    pub name: &'static str,
    /// What it does.
    pub description: &'static str,
}

/// Returns the model methods, `best` first.
pub fn methods() -> Vec<MethodInfo> {
    let best = MethodInfo {
        name: "best",
        description: Method::BEST.description(),
    };
    std::iter::once(best)
        .chain(Method::ALL.iter().map(|m| MethodInfo {
            name: m.name(),
            description: m.description(),
        }))
        .collect()
}

/// One mode's singular values.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Spectrum {
    /// The mode (`person`, `action`, ..., `features`).
    pub name: String,
    /// Its singular values, largest first.
    pub values: Vec<f64>,
}

/// What a model build tells the page.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ModelSummary {
    /// The model's people.
    pub people: Vec<String>,
    /// The model's actions.
    pub actions: Vec<String>,
    /// The method built.
    pub method: &'static str,
    /// What the method does.
    pub description: &'static str,
    /// Every mode's singular values.
    pub spectra: Vec<Spectrum>,
    /// The first two coordinates of each person in the person factor.
    pub person_coords: Vec<Vec<f64>>,
    /// The first two coordinates of each action in the action factor.
    pub action_coords: Vec<Vec<f64>>,
}

/// A recognized file: the nearest person and the best-fitting action.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Recognized {
    /// The nearest known person.
    pub person: String,
    /// The recognized action.
    pub action: String,
    /// The model's people.
    pub people: Vec<String>,
    /// The model's actions.
    pub actions: Vec<String>,
    /// Distance of the file's signature to each person's.
    pub distances: Vec<f64>,
    /// Relative fit residual as each action.
    pub residuals: Vec<f64>,
}

/// How much of a new person's own deviation the synthesis keeps, measured on a grid's people:
/// each in turn new to a model of the others (the default method, whatever the page built),
/// observing one action, the others synthesized at every identity of [`CURVE_POINTS`].
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct IdentityChoice {
    /// MPJPE (cm) and nearest-neighbour identity (%) at each identity, 0 (the error optimum)
    /// to 1 (the additive offset).
    pub curve: Vec<CurvePoint>,
    /// The identity a dropped file gets by default: the highest NN within `slack_cm` of the
    /// curve's lowest error ([`choose_identity`]).
    pub chosen: f64,
    /// The error the chosen identity may cost over the lowest, cm.
    pub slack_cm: f64,
}

impl IdentityChoice {
    /// Measures the curve on the people of `data` and chooses on it.
    pub fn measure(data: &EvalData, layout: &Layout) -> Result<IdentityChoice, EvalError> {
        Ok(IdentityChoice::chosen_on(identity_curve(
            data,
            layout,
            &CURVE_POINTS,
        )?))
    }

    /// Chooses on a measured `curve` (at [`CURVE_POINTS`]).
    pub fn chosen_on(curve: Vec<CurvePoint>) -> IdentityChoice {
        IdentityChoice {
            chosen: choose_identity(&curve),
            curve,
            slack_cm: IDENTITY_SLACK_CM,
        }
    }
}

/// Models kept besides the current one, most recent last: building one of them again (the same
/// options, files and labels) takes it back instead of recomputing it. The page switches between
/// its grid's model and one without a held-out style; a dropped new person needs the grid's. Each
/// kept model of the default data holds about 35 MB.
const KEPT_MODELS: usize = 1;

/// What a model is built from: the options and each file with its labels at the time.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct BuildKey {
    options: BuildOptions,
    files: Vec<(usize, super::Labels)>,
}

/// The current model and where its rows came from.
#[derive(Clone)]
pub(super) struct Built {
    /// What it was built from.
    pub(super) key: BuildKey,
    /// What its build returned.
    pub(super) summary: ModelSummary,
    pub(super) model: SignatureModel,
    /// Workspace file of every corpus sample.
    pub(super) files: Vec<usize>,
    pub(super) people: Vec<String>,
    pub(super) actions: Vec<String>,
    pub(super) layout: Layout,
    /// How the training cycles were phase-aligned; new clips are aligned to the same templates.
    pub(super) alignment: PhaseAlignment,
    /// The reference body every cycle the model sees is on ([`FileCorpus::body`]).
    pub(super) body: Option<Vec<f64>>,
    /// Files' representative cycles aligned to the templates, by file and label of the
    /// alignment's field (what nearest and compare read; the model's own files filled at build).
    aligned: AlignedCache,
}

/// Aligned representative cycles by `(file, its label of the alignment field)`: a file's cycles
/// never change, and a relabelled file is another key.
#[derive(Default)]
struct AlignedCache(Mutex<HashMap<AlignedKey, Vec<f64>>>);

/// A file and its label of the alignment's field.
type AlignedKey = (usize, Option<String>);

impl Clone for AlignedCache {
    fn clone(&self) -> Self {
        let map = self.0.lock().map(|m| m.clone()).unwrap_or_default();
        AlignedCache(Mutex::new(map))
    }
}

/// A corpus of workspace files and what it was built from.
pub(super) struct FileCorpus {
    pub(super) corpus: Corpus,
    /// The workspace file of every sample.
    pub(super) files: Vec<usize>,
    pub(super) layout: Layout,
    pub(super) alignment: PhaseAlignment,
    /// The reference body (bone lengths, cm, [`crate::motion::bones`] order) its cycles are on:
    /// the mean of the files' own bones, as `mosig eval` puts a data set on one body
    /// ([`crate::motion::body`]); `None` when no file has a measurable body.
    pub(super) body: Option<Vec<f64>>,
}

/// Returns `f`'s cycles moved from the clip's own bones onto `body` (as they are without a body,
/// or when the clip's bones cannot be measured).
fn on_body(layout: &Layout, f: &ClipFeatures, body: Option<&[f64]>) -> Vec<Vec<f64>> {
    f.cycles
        .iter()
        .map(|c| cycle_on_body(layout, f, c, body))
        .collect()
}

/// Returns one of `f`'s cycles moved onto `body`, as [`on_body`] moves them.
fn cycle_on_body(
    layout: &Layout,
    f: &ClipFeatures,
    cycle: &[f64],
    body: Option<&[f64]>,
) -> Vec<f64> {
    match body {
        Some(body) if is_measurable(&f.bone_lengths) => {
            retarget(layout, cycle, &f.bone_lengths, body).unwrap_or_else(|_| cycle.to_vec())
        }
        _ => cycle.to_vec(),
    }
}

impl Workspace {
    /// Builds the signature model of some files (each needs cycles and `person` and `action`
    /// labels). On error the previous model stays. A model of the same options, files and labels
    /// as the current one or the one built before it is taken back as it was.
    pub fn build(
        &mut self,
        options: &BuildOptions,
        files: &[usize],
    ) -> Result<ModelSummary, WorkspaceError> {
        let key = BuildKey {
            options: options.clone(),
            files: files
                .iter()
                .map(|&i| Ok((i, self.entry(i)?.labels.clone())))
                .collect::<Result<_, WorkspaceError>>()?,
        };
        if let Some(b) = self.built.as_ref().filter(|b| b.key == key) {
            return Ok(b.summary.clone());
        }
        if let Some(k) = self.kept.iter().position(|b| b.key == key) {
            let b = self.kept.remove(k);
            let summary = b.summary.clone();
            self.keep_model(b);
            return Ok(summary);
        }
        let method =
            Method::parse(options.method.as_deref().unwrap_or("best")).map_err(|error| {
                WorkspaceError::BadOption {
                    option: "method",
                    error,
                }
            })?;
        let mut opts = method.options();
        if options.person_rank.is_some() {
            opts.ranks.person = options.person_rank;
        }
        if options.action_rank.is_some() {
            opts.ranks.action = options.action_rank;
        }
        if let Some(r) = options.ridge {
            opts.ridge = Ridge::Fixed(r);
        }
        let FileCorpus {
            corpus,
            files,
            layout,
            alignment,
            body,
        } = self.corpus(files)?;
        let model = SignatureModel::from_corpus(&corpus, &opts)?;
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
        let names = model
            .data
            .modes
            .iter()
            .map(|m| m.name.clone())
            .chain(["features".to_owned()]);
        let spectra = names
            .zip(&hosvd.singular_values)
            .map(|(name, values)| Spectrum {
                name,
                values: values.clone(),
            })
            .collect();
        let summary = ModelSummary {
            people: people.clone(),
            actions: actions.clone(),
            method: method.name(),
            description: method.description(),
            spectra,
            person_coords: coords(model.person_mode),
            action_coords: coords(model.action_mode),
        };
        self.keep_model(Built {
            key,
            summary: summary.clone(),
            model,
            files: files.clone(),
            people,
            actions,
            layout,
            alignment,
            body,
            aligned: AlignedCache::default(),
        });
        // The model's own files are every synthesis's nearest-neighbour candidates.
        for &i in &files {
            self.aligned_representative(i)?;
        }
        Ok(summary)
    }

    /// Makes `b` the current model; the one before joins the kept models.
    fn keep_model(&mut self, b: Built) {
        if let Some(old) = self.built.replace(b) {
            self.kept.push(old);
            if self.kept.len() > KEPT_MODELS {
                self.kept.remove(0);
            }
        }
    }

    /// Recognizes file `index`: the distance of its signature to each known person's and its fit
    /// residual as each action.
    pub fn recognize(&self, index: usize) -> Result<Recognized, WorkspaceError> {
        let built = self.built()?;
        let features = self.value(index, built.model.options.repeats)?;
        let r = built.model.recognize(&features)?;
        let name = |names: &[String], i: usize| names.get(i).cloned().unwrap_or_default();
        Ok(Recognized {
            person: name(&built.people, r.person),
            action: name(&built.actions, r.action),
            people: built.people.clone(),
            actions: built.actions.clone(),
            distances: r.distances,
            residuals: r.action_residuals,
        })
    }

    pub(super) fn built(&self) -> Result<&Built, WorkspaceError> {
        self.built.as_ref().ok_or(WorkspaceError::NoModel)
    }

    /// Returns a file's cycles as a sample, on the built model's reference body and
    /// phase-aligned to its template of the file's action (as the training cycles were) when
    /// there is a model that knows the action.
    pub(super) fn aligned(&self, index: usize) -> Result<Sample, WorkspaceError> {
        let entry = self.entry(index)?;
        let f = self.features(index)?;
        let cycles = match &self.built {
            Some(b) => b.alignment.align_all(
                &b.layout,
                entry.labels.get(&b.alignment.field).map(String::as_str),
                &on_body(&b.layout, f, b.body.as_deref()),
            ),
            None => f.cycles.clone(),
        };
        Ok(Sample {
            name: String::new(),
            labels: Default::default(),
            cycles,
            representative: f.representative,
        })
    }

    /// Returns a file's representative cycle, on the reference body and phase-aligned as
    /// [`Workspace::aligned`] puts it (each cycle is aligned on its own, so this is
    /// `aligned(index)?.features()` without the other cycles).
    pub(super) fn aligned_representative(&self, index: usize) -> Result<Vec<f64>, WorkspaceError> {
        let entry = self.entry(index)?;
        let f = self.features(index)?;
        let one = f
            .cycles
            .get(f.representative)
            .or(f.cycles.first())
            .map(std::slice::from_ref)
            .unwrap_or_default();
        let Some(b) = &self.built else {
            return Ok(one.first().cloned().unwrap_or_default());
        };
        let level = entry.labels.get(&b.alignment.field);
        let key = (index, level.cloned());
        if let Some(v) = b.aligned.0.lock().ok().and_then(|m| m.get(&key).cloned()) {
            return Ok(v);
        }
        let one: Vec<Vec<f64>> = one
            .iter()
            .map(|c| cycle_on_body(&b.layout, f, c, b.body.as_deref()))
            .collect();
        let aligned = b
            .alignment
            .align_all(&b.layout, level.map(String::as_str), &one)
            .into_iter()
            .next()
            .unwrap_or_default();
        if let Ok(mut m) = b.aligned.0.lock() {
            m.insert(key, aligned.clone());
        }
        Ok(aligned)
    }

    /// Returns a file's aligned training vector (representative or mean cycle, as the model's
    /// options say).
    pub(super) fn value(&self, index: usize, repeats: Repeats) -> Result<Vec<f64>, WorkspaceError> {
        Ok(self.aligned(index)?.value(repeats))
    }

    /// Builds a corpus of workspace files (each needs cycles and `person`/`action` labels), its
    /// cycles on the files' reference body ([`FileCorpus::body`]) and phase-aligned per action,
    /// as `mosig eval` builds its corpus.
    pub(super) fn corpus(&self, files: &[usize]) -> Result<FileCorpus, WorkspaceError> {
        let mut corpus = Corpus::new();
        let mut used = Vec::with_capacity(files.len());
        let mut layout = None;
        let body = mean_bone_lengths(
            files
                .iter()
                .filter_map(|&i| self.features(i).ok())
                .map(|f| f.bone_lengths.as_slice())
                .filter(|b| is_measurable(b)),
        );
        for &i in files {
            let entry = self.entry(i)?;
            let f = self.features(i)?;
            for field in ["person", "action"] {
                if !entry.labels.contains_key(field) {
                    return Err(WorkspaceError::MissingLabel {
                        file: entry.name.clone(),
                        field,
                    });
                }
            }
            corpus
                .push(
                    &entry.name,
                    entry.labels.clone(),
                    on_body(&f.layout, f, body.as_deref()),
                    f.representative,
                )
                .map_err(|error| WorkspaceError::Corpus {
                    file: entry.name.clone(),
                    error,
                })?;
            used.push(i);
            layout.get_or_insert_with(|| f.layout.clone());
        }
        let layout = layout.ok_or(WorkspaceError::NoFiles)?;
        let alignment = PhaseAlignment::fit(&mut corpus, &layout, "action");
        Ok(FileCorpus {
            corpus,
            files: used,
            layout,
            alignment,
            body,
        })
    }
}
