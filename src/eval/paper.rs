//! The paper's own experiment, with real ground truth: train on two people, observe a new
//! person's walk, synthesize their other actions and compare with their real recordings.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::model::{Corpus, Method, Repeats, SignatureModel};

use super::{EvalData, EvalError, Metrics};

/// Who and what the experiment uses (defaults: the paper's set-up mapped onto Bandai styles).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PaperSetup {
    /// Training people (the paper: a child and a young man → `childish`, `normal`).
    pub train: Vec<String>,
    /// The new person (the paper: an old man → `old`).
    pub new_person: String,
    /// The observed action.
    pub observed: String,
    /// The synthesized actions.
    pub targets: Vec<String>,
}

impl Default for PaperSetup {
    fn default() -> Self {
        PaperSetup {
            train: vec!["childish".into(), "normal".into()],
            new_person: "old".into(),
            observed: "walk".into(),
            targets: vec!["run".into(), "dash".into()],
        }
    }
}

impl PaperSetup {
    /// Reads `TRAIN_PEOPLE:NEW_PERSON:OBSERVED[:TARGETS]`: comma-separated training people, the
    /// new person, the observed action and optionally comma-separated target actions (without
    /// them, every other action of the grid), e.g. `childish,normal:old:walk:run,dash`.
    pub fn parse(spec: &str) -> Result<PaperSetup, EvalError> {
        let list = |s: &str| -> Vec<String> {
            s.split(',')
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .map(String::from)
                .collect()
        };
        let parts: Vec<&str> = spec.split(':').map(str::trim).collect();
        let bad = |why: &str| {
            EvalError::Data(format!(
                "--paper '{spec}': {why} (expected TRAIN_PEOPLE:NEW_PERSON:OBSERVED[:TARGETS], e.g. childish,normal:old:walk)"
            ))
        };
        if !(3..=4).contains(&parts.len()) {
            return Err(bad(&format!("{} ':'-separated parts", parts.len())));
        }
        let setup = PaperSetup {
            train: list(parts[0]),
            new_person: parts[1].to_string(),
            observed: parts[2].to_string(),
            targets: parts.get(3).map_or_else(Vec::new, |t| list(t)),
        };
        if setup.train.is_empty() {
            return Err(bad("no training person"));
        }
        if setup.new_person.is_empty() || setup.observed.is_empty() {
            return Err(bad("an empty new person or observed action"));
        }
        if parts.len() == 4 && setup.targets.is_empty() {
            return Err(bad("an empty target list"));
        }
        Ok(setup)
    }

    /// Returns the set-up as it runs on `data` (targets filled in: every action but the observed
    /// one when none are given), or why it cannot run there (a name the grid lacks, the new
    /// person also trained on, the observed action among the targets).
    pub fn on(&self, data: &EvalData) -> Result<PaperSetup, EvalError> {
        let mut missing: Vec<String> = Vec::new();
        for p in self.train.iter().chain([&self.new_person]) {
            if data.person(p).is_err() {
                missing.push(format!("person '{p}'"));
            }
        }
        for a in self.targets.iter().chain([&self.observed]) {
            if data.action(a).is_err() {
                missing.push(format!("action '{a}'"));
            }
        }
        if !missing.is_empty() {
            return Err(EvalError::Data(format!(
                "no {} in the grid (people: {}; actions: {})",
                missing.join(", no "),
                data.people.join(", "),
                data.actions.join(", ")
            )));
        }
        if self.train.contains(&self.new_person) {
            return Err(EvalError::Data(format!(
                "'{}' is both trained on and new",
                self.new_person
            )));
        }
        if self.targets.contains(&self.observed) {
            return Err(EvalError::Data(format!(
                "the observed action '{}' is also a target",
                self.observed
            )));
        }
        let mut setup = self.clone();
        if setup.targets.is_empty() {
            setup.targets = data
                .actions
                .iter()
                .filter(|a| **a != self.observed)
                .cloned()
                .collect();
        }
        Ok(setup)
    }
}

/// One synthesized motion of the experiment and how it compares with the real one.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PaperCase {
    /// Method or baseline name.
    pub method: String,
    /// Target action.
    pub target: String,
    /// MPJPE against the real recording, cm.
    pub mpjpe_cm: f64,
    /// Root-velocity error.
    pub root_velocity_error: f64,
    /// Duration error, s.
    pub duration_error_s: f64,
    /// Nearest real motion of all: `person/action`.
    pub nearest_all: String,
    /// Nearest person among the real motions of the target action.
    pub nearest_in_action: String,
    /// The synthesized feature vector.
    #[serde(skip)]
    pub features: Vec<f64>,
}

/// The experiment's set-up and results.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PaperExperiment {
    /// The set-up.
    pub setup: PaperSetup,
    /// One case per (method, target).
    pub cases: Vec<PaperCase>,
}

/// Runs the experiment for the given methods plus the mean and additive baselines.
pub fn paper_experiment(
    data: &EvalData,
    metrics: &dyn Metrics,
    setup: &PaperSetup,
    methods: &[Method],
) -> Result<PaperExperiment, EvalError> {
    let train: Vec<usize> = setup
        .train
        .iter()
        .map(|p| data.person(p))
        .collect::<Result<_, _>>()?;
    let new = data.person(&setup.new_person)?;
    let observed = data.action(&setup.observed)?;
    let targets: Vec<usize> = setup
        .targets
        .iter()
        .map(|a| data.action(a))
        .collect::<Result<_, _>>()?;
    let mut actions = vec![observed];
    actions.extend(targets.iter().copied().filter(|&a| a != observed));
    if train.contains(&new) {
        return Err(EvalError::Data(format!(
            "'{}' is both trained on and new",
            setup.new_person
        )));
    }
    let clip = |p: usize, e: usize| {
        data.clip(p, e)
            .ok_or_else(|| EvalError::Data(format!("no clip for person {p}, action {e}")))
    };
    let nearest = |v: &[f64], only: Option<usize>| -> String {
        let mut best = (f64::INFINITY, String::new());
        for (p, person) in data.people.iter().enumerate() {
            for (e, action) in data.actions.iter().enumerate() {
                if only.is_some_and(|a| a != e) {
                    continue;
                }
                if let Some(c) = data.clip(p, e) {
                    let d: f64 = c
                        .features()
                        .iter()
                        .zip(v)
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum();
                    if d < best.0 {
                        best = (
                            d,
                            if only.is_some() {
                                person.clone()
                            } else {
                                format!("{person}/{action}")
                            },
                        );
                    }
                }
            }
        }
        best.1
    };
    let case = |method: &str, e: usize, features: Vec<f64>| -> Result<PaperCase, EvalError> {
        let truth = clip(new, e)?.features();
        Ok(PaperCase {
            method: method.to_string(),
            target: data.actions[e].clone(),
            mpjpe_cm: metrics.mpjpe(&features, truth),
            root_velocity_error: metrics.root_velocity_error(&features, truth),
            duration_error_s: metrics.duration_error(&features, truth),
            nearest_all: nearest(&features, None),
            nearest_in_action: nearest(&features, Some(e)),
            features,
        })
    };
    let mut cases = Vec::new();
    for &method in methods {
        let options = method.options();
        let mut corpus = Corpus::new();
        for &p in &train {
            for &e in &actions {
                let c = clip(p, e)?;
                let labels = BTreeMap::from([
                    ("person".to_string(), data.people[p].clone()),
                    ("action".to_string(), data.actions[e].clone()),
                ]);
                corpus.push(&c.name, labels, c.cycles.clone(), c.representative)?;
            }
        }
        let model = SignatureModel::from_corpus(&corpus, &options)?;
        let obs = match options.repeats {
            Repeats::Mean => clip(new, observed)?.mean(),
            _ => clip(new, observed)?.features().to_vec(),
        };
        let sig = model.signature(&[(0, &obs)])?;
        let synth = model.synthesize(&sig)?;
        for (k, &e) in actions.iter().enumerate().skip(1) {
            cases.push(case(method.name(), e, synth[k].clone())?);
        }
    }
    let mean = |e: usize| -> Result<Vec<f64>, EvalError> {
        let mut m = vec![0.0; data.feature_len];
        for &p in &train {
            for (a, v) in m.iter_mut().zip(clip(p, e)?.features()) {
                *a += v / train.len() as f64;
            }
        }
        Ok(m)
    };
    let m_obs = mean(observed)?;
    let x_obs = clip(new, observed)?.features();
    for &e in &actions[1..] {
        let m_e = mean(e)?;
        cases.push(case("baseline: mean", e, m_e.clone())?);
        let additive = m_e
            .iter()
            .zip(x_obs.iter().zip(&m_obs))
            .map(|(m, (x, o))| m + x - o)
            .collect();
        cases.push(case("baseline: additive", e, additive)?);
    }
    Ok(PaperExperiment {
        setup: setup.clone(),
        cases,
    })
}
