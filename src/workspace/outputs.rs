//! Synthesized motions: made by the model (a new person, a new action, a blend of two people),
//! kept by id for playback, comparison and BVH export until forgotten.

use serde::Serialize;

use super::{Workspace, WorkspaceError};
use crate::model::identity::{synthesize_person, Tempo};
use crate::model::mirror::mirror_prior;
use crate::model::{Repeats, Signature};
use crate::motion::body::{is_measurable, retarget};
use crate::motion::{to_bvh_named, JointNames, Playback};

/// A synthesized motion kept for playback and export (empty once forgotten).
#[derive(Clone)]
pub(super) struct Output {
    /// On the model's reference body (`body`), as the model synthesized it.
    features: Vec<f64>,
    /// The body it is shown and exported on.
    bone_lengths: Vec<f64>,
    /// The reference body `features` are on (empty: none, shown as it is).
    body: Vec<f64>,
    /// The joint names of its BVH export.
    names: JointNames,
}

/// Synthesized motions, one per action or per person.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Synthesized<M> {
    /// The motions, in the model's order of actions or people.
    pub motions: Vec<M>,
}

/// A synthesized action of one person.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ActionMotion {
    /// The action.
    pub action: String,
    /// The motion's id.
    pub id: usize,
    /// Whether the mirror prior gave it (only said by [`Workspace::synthesize_person`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mirrored: Option<bool>,
}

/// A new action synthesized for one known person.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PersonMotion {
    /// The person.
    pub person: String,
    /// The motion's id.
    pub id: usize,
}

/// The file nearest to a synthesized motion.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Nearest {
    /// The file's index.
    pub file: usize,
    /// Euclidean distance of the feature vectors.
    pub distance: f64,
}

/// The errors of a synthesized motion against a real one.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Comparison {
    /// Mean per-joint position error, cm.
    pub mpjpe: f64,
    /// Root velocity error, cm/s.
    pub root_velocity: f64,
    /// Cycle duration error, s.
    pub duration: f64,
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

impl Workspace {
    /// Solves a new person's signature from observed files (their `action` labels name the
    /// model's actions; several = eq. 8) and synthesizes every action. With `mirror`, an action
    /// whose left/right partner is observed is that observation mirrored instead
    /// ([`mirror_prior`]; `mirrored` says which). The motions keep the person's own tempo
    /// ([`Tempo::Observed`]) and export with the joint names of the first observed file's rig
    /// ([`JointNames::from_mapping`]).
    pub fn synthesize_person(
        &mut self,
        observed: &[usize],
        mirror: bool,
    ) -> Result<Synthesized<ActionMotion>, WorkspaceError> {
        self.synthesize_person_with(observed, mirror, 0.0, Tempo::Observed)
    }

    /// [`Workspace::synthesize_person`] keeping `identity` of the person's own deviation (0 the
    /// model's error-optimal synthesis, 1 the additive offset, in between a mix) at `tempo`
    /// ([`synthesize_person`]); the mirror prior applies after both, so a mirrored observation
    /// keeps its recorded duration.
    pub fn synthesize_person_with(
        &mut self,
        observed: &[usize],
        mirror: bool,
        identity: f64,
        tempo: Tempo,
    ) -> Result<Synthesized<ActionMotion>, WorkspaceError> {
        let built = self.built()?;
        let repeats = built.model.options.repeats;
        let pairs = self.observed_values(observed, "action", &built.actions, repeats)?;
        let refs: Vec<(usize, &[f64])> = pairs.iter().map(|(a, v)| (*a, v.as_slice())).collect();
        let mut motions =
            synthesize_person(&built.model, &built.layout, &refs, identity, tempo)?.motions;
        let actions = built.actions.clone();
        let mirrored = if mirror && motions.len() == actions.len() {
            mirror_prior(
                &mut motions,
                &refs,
                &actions,
                &built.model.people.cell_means,
                &built.layout,
            )?
        } else {
            Vec::new()
        };
        motions.truncate(actions.len());
        let bones = self.bones_of(observed);
        let names = match observed.first() {
            Some(&i) => JointNames::from_mapping(&self.entry(i)?.mapping),
            None => JointNames::canonical(),
        };
        let ids = self.keep(motions, |_| bones.clone(), &names);
        let motions = actions
            .into_iter()
            .zip(ids)
            .enumerate()
            .map(|(k, (action, id))| ActionMotion {
                action,
                id,
                mirrored: Some(mirrored.contains(&k)),
            })
            .collect();
        Ok(Synthesized { motions })
    }

    /// Synthesizes a new action for every known person from observed files of known people
    /// (basis C).
    pub fn new_action(
        &mut self,
        observed: &[usize],
    ) -> Result<Synthesized<PersonMotion>, WorkspaceError> {
        let built = self.built()?;
        let repeats = built.model.options.repeats;
        let pairs = self.observed_values(observed, "person", &built.people, repeats)?;
        let refs: Vec<(usize, &[f64])> = pairs.iter().map(|(p, v)| (*p, v.as_slice())).collect();
        let (_, mut motions) = built.model.new_action(&refs)?;
        let people = built.people.clone();
        motions.truncate(people.len());
        let bones: Vec<Vec<f64>> = self
            .person_files()
            .iter()
            .map(|f| self.bones_of(f))
            .collect();
        let ids = self.keep(
            motions,
            |k| bones.get(k).cloned().unwrap_or_default(),
            &JointNames::canonical(),
        );
        let motions = people
            .into_iter()
            .zip(ids)
            .map(|(person, id)| PersonMotion { person, id })
            .collect();
        Ok(Synthesized { motions })
    }

    /// Synthesizes every action of the signature `(1 − t)·a + t·b` of two known people (`t`
    /// outside [0, 1] extrapolates), on their bone lengths mixed the same way.
    pub fn blend(
        &mut self,
        a: &str,
        b: &str,
        t: f64,
    ) -> Result<Synthesized<ActionMotion>, WorkspaceError> {
        let built = self.built()?;
        let find =
            |name: &str| {
                built.people.iter().position(|p| p == name).ok_or_else(|| {
                    WorkspaceError::NoPerson {
                        name: name.to_owned(),
                    }
                })
            };
        let (ia, ib) = (find(a)?, find(b)?);
        let m = &built.model;
        let mixed = Signature::blend(&m.person_signature(ia)?, &m.person_signature(ib)?, t)?;
        let mut motions = m.synthesize(&mixed)?;
        motions.truncate(built.actions.len());
        let files = self.person_files();
        let (ba, bb) = (self.bones_of(&files[ia]), self.bones_of(&files[ib]));
        let bones: Vec<f64> = ba
            .iter()
            .zip(&bb)
            .map(|(x, y)| (1.0 - t) * x + t * y)
            .collect();
        let actions = built.actions.clone();
        let ids = self.keep(motions, |_| bones.clone(), &JointNames::canonical());
        let motions = actions
            .into_iter()
            .zip(ids)
            .map(|(action, id)| ActionMotion {
                action,
                id,
                mirrored: None,
            })
            .collect();
        Ok(Synthesized { motions })
    }

    /// Returns the nearest of some files to synthesized motion `id` (plain Euclidean distance of
    /// the representative-cycle feature vectors, the evaluation's NN rule; the first on a tie).
    pub fn nearest(&self, id: usize, candidates: &[usize]) -> Result<Nearest, WorkspaceError> {
        let out = self.output(id)?;
        let mut best: Option<Nearest> = None;
        for &file in candidates {
            let distance = self
                .aligned_representative(file)?
                .iter()
                .zip(&out.features)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            if best.as_ref().map_or(true, |b| distance < b.distance) {
                best = Some(Nearest { file, distance });
            }
        }
        best.ok_or(WorkspaceError::NoCandidates)
    }

    /// Compares synthesized motion `id` with file `index`'s representative cycle.
    pub fn compare(&self, id: usize, index: usize) -> Result<Comparison, WorkspaceError> {
        let out = self.output(id)?;
        let layout = &self.built()?.layout;
        let real = self.aligned_representative(index)?;
        Ok(Comparison {
            mpjpe: layout.mpjpe(&out.features, &real),
            root_velocity: layout.root_velocity_error(&out.features, &real),
            duration: layout.duration_error(&out.features, &real),
        })
    }

    /// Frees synthesized motions no longer shown; their ids stay taken (and unusable). Ids that
    /// were never given are ignored.
    pub fn forget(&mut self, ids: &[usize]) {
        for &id in ids {
            if let Some(out) = self.outputs.get_mut(id) {
                out.features = Vec::new();
                out.bone_lengths = Vec::new();
                out.body = Vec::new();
            }
        }
    }

    /// Returns the playback loop of synthesized motion `id` (see [`Workspace::cycle`]): moved
    /// from the model's reference body onto the person's own ([`retarget`]: bones, root height,
    /// stride), its root corrected so the feet stay on the floor and the stance feet still
    /// ([`Playback::on_floor`]).
    pub fn motion(&self, id: usize) -> Result<Playback, WorkspaceError> {
        let out = self.output(id)?;
        let layout = &self.built()?.layout;
        let own = (!out.bone_lengths.is_empty()).then_some(out.bone_lengths.as_slice());
        let features = match own {
            Some(own) if is_measurable(&out.body) && is_measurable(own) => {
                retarget(layout, &out.features, &out.body, own)?
            }
            _ => out.features.clone(),
        };
        Ok(Playback::from_features(layout, &features, own)?.on_floor())
    }

    /// Returns synthesized motion `id` as BVH text on the canonical skeleton, its joints named
    /// after the observed person's rig for [`Workspace::synthesize_person`]'s motions (where the
    /// rig maps one to one; see [`JointNames::from_mapping`]), canonically for the others.
    pub fn export_bvh(&self, id: usize) -> Result<String, WorkspaceError> {
        Ok(to_bvh_named(&self.motion(id)?, &self.output(id)?.names))
    }

    /// Stores synthesized motions, motion `k` on bone lengths `bones(k)`, exported with `names`;
    /// returns their ids.
    fn keep(
        &mut self,
        motions: Vec<Vec<f64>>,
        bones: impl Fn(usize) -> Vec<f64>,
        names: &JointNames,
    ) -> Vec<usize> {
        let body = self
            .built
            .as_ref()
            .and_then(|b| b.body.clone())
            .unwrap_or_default();
        motions
            .into_iter()
            .enumerate()
            .map(|(k, features)| {
                self.outputs.push(Output {
                    features,
                    bone_lengths: bones(k),
                    body: body.clone(),
                    names: names.clone(),
                });
                self.outputs.len() - 1
            })
            .collect()
    }

    fn output(&self, id: usize) -> Result<&Output, WorkspaceError> {
        self.outputs
            .get(id)
            .filter(|o| !o.features.is_empty())
            .ok_or(WorkspaceError::NoMotion { id })
    }

    /// Returns each observed file's level index (its `field` label looked up in `levels`) and the
    /// features it contributes under `repeats`; a label the model does not know is an error.
    fn observed_values(
        &self,
        observed: &[usize],
        field: &'static str,
        levels: &[String],
        repeats: Repeats,
    ) -> Result<Vec<(usize, Vec<f64>)>, WorkspaceError> {
        let mut pairs = Vec::with_capacity(observed.len());
        for &i in observed {
            let entry = self.entry(i)?;
            let label = entry.labels.get(field);
            let Some(level) = label.and_then(|l| levels.iter().position(|x| x == l)) else {
                return Err(WorkspaceError::UnknownLabel {
                    file: entry.name.clone(),
                    field,
                    value: label.cloned().unwrap_or_default(),
                    known: levels.to_vec(),
                });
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

    /// Returns the model's files of each of its people (person index → its files).
    fn person_files(&self) -> Vec<Vec<usize>> {
        let Some(built) = &self.built else {
            return Vec::new();
        };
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
}
