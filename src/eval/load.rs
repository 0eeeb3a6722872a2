//! From BVH texts to the evaluation's labelled corpus (pure: the caller reads the files).

use std::collections::BTreeMap;

use crate::bvh;
use crate::cycle::CycleOptions;
use crate::model::align::PhaseAlignment;
use crate::model::{Corpus, Labeller};
use crate::motion::body::{is_measurable, retarget};
use crate::motion::{mean_bone_lengths, ClipFeatures, FeatureScales, Layout};

use super::EvalError;

/// The labelled cycle features of a set of BVH files.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// Every usable clip, labelled.
    pub corpus: Corpus,
    /// The feature layout shared by every clip.
    pub layout: Layout,
    /// Per corpus sample (same order), the clip's own bone lengths (cm, `motion::bones` order).
    pub bone_lengths: Vec<Vec<f64>>,
    /// The body every cycle of `corpus` is on (bone lengths, cm, `motion::bones` order; see
    /// [`crate::motion::body`]): the mean of the clips' own bones, or the model's body after
    /// [`Loaded::retarget_body`]. A synthesized motion goes back onto a person's own bones by
    /// [`retarget`] from this body to theirs.
    pub body: Vec<f64>,
    /// Files left out, with the reason.
    pub skipped: Vec<(String, String)>,
    /// How every cycle was phase-aligned to its action's template (see [`PhaseAlignment`]).
    pub alignment: PhaseAlignment,
}

/// Returns why a clip must stay out of the evaluation: a take other than `main_take` that holds
/// no complete cycle (read circularly from less than one cycle, it is no fair noise floor).
pub fn unfair_take(
    labels: &BTreeMap<String, String>,
    features: &ClipFeatures,
    main_take: &str,
) -> Option<&'static str> {
    let other_take = labels.get("take").is_some_and(|t| t != main_take);
    (other_take && features.extraction.cycles.iter().all(|c| c.wrapped))
        .then_some("a second take with no complete cycle (read circularly)")
}

/// Labels (by a pattern or a labels file), parses and encodes BVH files given as
/// `(file name, text)`.
///
/// Files whose `action` label is not in `actions` (when non-empty) are ignored silently. A clip of
/// another take than `main_take` is kept only when it holds a complete cycle (a take read
/// circularly from less than one cycle is no fair noise floor, see [`unfair_take`]); every other
/// problem skips the file with its reason.
pub fn load_clips(
    files: &[(String, String)],
    pattern: &dyn Labeller,
    actions: &[&str],
    main_take: &str,
    opts: &CycleOptions,
    scales: FeatureScales,
) -> Result<Loaded, EvalError> {
    let mut corpus = Corpus::new();
    let mut layout = None;
    let mut bone_lengths = Vec::new();
    let mut skipped = Vec::new();
    for (name, text) in files {
        let labels = match pattern.labels(name) {
            Ok(l) => l,
            Err(e) => {
                skipped.push((name.clone(), e.to_string()));
                continue;
            }
        };
        if !actions.is_empty()
            && !labels
                .get("action")
                .is_some_and(|a| actions.contains(&a.as_str()))
        {
            continue;
        }
        let features = bvh::parse(text)
            .map_err(|e| e.to_string())
            .and_then(|b| ClipFeatures::from_bvh(&b, opts, scales).map_err(|e| e.to_string()));
        let features = match features {
            Ok(f) => f,
            Err(e) => {
                skipped.push((name.clone(), e));
                continue;
            }
        };
        if !is_measurable(&features.bone_lengths) {
            skipped.push((
                name.clone(),
                "a bone of zero or unmeasurable length (no body to normalise)".into(),
            ));
            continue;
        }
        if let Some(why) = unfair_take(&labels, &features, main_take) {
            skipped.push((name.clone(), why.into()));
            continue;
        }
        if let Err(e) = corpus.push(
            name,
            labels,
            features.cycles.clone(),
            features.representative,
        ) {
            skipped.push((name.clone(), e.to_string()));
            continue;
        }
        bone_lengths.push(features.bone_lengths.clone());
        layout.get_or_insert(features.layout);
    }
    let layout = layout.ok_or_else(|| {
        EvalError::Data(format!(
            "no usable clip among {} file(s){}",
            files.len(),
            skipped.first().map_or(String::new(), |(f, r)| format!(
                " (first problem: {f}: {r})"
            ))
        ))
    })?;
    let body = mean_bone_lengths(bone_lengths.iter().map(Vec::as_slice))
        .ok_or_else(|| EvalError::Data("clips without bone lengths".into()))?;
    for (sample, own) in corpus.samples.iter_mut().zip(&bone_lengths) {
        retarget_cycles(&layout, sample, own, &body)?;
    }
    let alignment = PhaseAlignment::fit(&mut corpus, &layout, "action");
    Ok(Loaded {
        corpus,
        layout,
        bone_lengths,
        body,
        skipped,
        alignment,
    })
}

impl Loaded {
    /// Moves every cycle from [`Loaded::body`] onto `body` (the model's, for people new to it).
    pub fn retarget_body(&mut self, body: &[f64]) -> Result<(), EvalError> {
        for sample in &mut self.corpus.samples {
            retarget_cycles(&self.layout, sample, &self.body, body)?;
        }
        self.body = body.to_vec();
        Ok(())
    }
}

/// Moves every cycle of `sample` from body `from` onto body `to`.
fn retarget_cycles(
    layout: &Layout,
    sample: &mut crate::model::Sample,
    from: &[f64],
    to: &[f64],
) -> Result<(), EvalError> {
    for cycle in &mut sample.cycles {
        *cycle = retarget(layout, cycle, from, to)
            .map_err(|e| EvalError::Data(format!("{}: body normalisation: {e}", sample.name)))?;
    }
    Ok(())
}
