//! The data of an evaluation: a full person × action grid of clips, plus their other takes.

use crate::model::{Corpus, Sample};

use super::EvalError;

/// One recorded clip: every complete cycle's features and which one represents the clip.
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    /// File name.
    pub name: String,
    /// Every complete cycle's feature vector, in clip order.
    pub cycles: Vec<Vec<f64>>,
    /// Index of the representative cycle in `cycles`.
    pub representative: usize,
    /// The take label (empty when the files carry none).
    pub take: String,
}

impl Clip {
    /// Returns the representative cycle (the clip's recording as the tensor holds it).
    pub fn features(&self) -> &[f64] {
        self.cycles
            .get(self.representative)
            .or(self.cycles.first())
            .map_or(&[], Vec::as_slice)
    }

    /// Returns the mean of all cycles.
    pub fn mean(&self) -> Vec<f64> {
        let mut m = vec![0.0; self.features().len()];
        for c in &self.cycles {
            for (a, v) in m.iter_mut().zip(c) {
                *a += v;
            }
        }
        let n = self.cycles.len().max(1) as f64;
        m.iter_mut().for_each(|a| *a /= n);
        m
    }

    fn from_sample(s: &Sample) -> Clip {
        Clip {
            name: s.name.clone(),
            cycles: s.cycles.clone(),
            representative: s.representative,
            take: s.labels.get("take").cloned().unwrap_or_default(),
        }
    }
}

/// A person × action grid of clips (one take each) and any further takes for noise floors.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalData {
    /// Person (style) names, in index order.
    pub people: Vec<String>,
    /// Action names, in index order.
    pub actions: Vec<String>,
    /// Clips, person-major: clip of person `p`, action `e` at `p * actions.len() + e`.
    pub clips: Vec<Clip>,
    /// Other takes of a grid cell: `(person, action, clip)`.
    pub second_takes: Vec<(usize, usize, Clip)>,
    /// Feature vector length.
    pub feature_len: usize,
}

impl EvalData {
    /// Builds the grid from a labelled corpus (`person`, `action` and optionally `take` labels).
    ///
    /// `actions` picks and orders the actions (empty: every action in order of appearance). With
    /// a `take` label the grid uses take `main_take` (or the smallest take present for a cell) and
    /// keeps the other takes as second takes.
    pub fn from_corpus(
        corpus: &Corpus,
        actions: &[&str],
        main_take: &str,
    ) -> Result<EvalData, EvalError> {
        let actions: Vec<String> = if actions.is_empty() {
            corpus.levels("action")
        } else {
            actions.iter().map(|a| a.to_string()).collect()
        };
        let wanted = |s: &Sample| s.labels.get("action").is_some_and(|a| actions.contains(a));
        let mut people: Vec<String> = Vec::new();
        for s in corpus.samples.iter().filter(|s| wanted(s)) {
            if let Some(p) = s.labels.get("person") {
                if !people.contains(p) {
                    people.push(p.clone());
                }
            }
        }
        if people.len() < 2 || actions.len() < 2 {
            return Err(EvalError::Data(format!(
                "leave-one-out needs at least 2 people and 2 actions, found {} people ({}) and {} actions ({})",
                people.len(),
                people.join(", "),
                actions.len(),
                actions.join(", ")
            )));
        }
        let mut clips = Vec::with_capacity(people.len() * actions.len());
        let mut second_takes = Vec::new();
        let mut missing = Vec::new();
        for (p, person) in people.iter().enumerate() {
            for (e, action) in actions.iter().enumerate() {
                let mut cell: Vec<&Sample> = corpus
                    .samples
                    .iter()
                    .filter(|s| {
                        s.labels.get("person") == Some(person)
                            && s.labels.get("action") == Some(action)
                    })
                    .collect();
                fn take(s: &Sample) -> &str {
                    s.labels.get("take").map_or("", String::as_str)
                }
                cell.sort_by(|a, b| {
                    (take(a) != main_take, take(a)).cmp(&(take(b) != main_take, take(b)))
                });
                let Some((first, others)) = cell.split_first() else {
                    missing.push(format!("{person}/{action}"));
                    continue;
                };
                clips.push(Clip::from_sample(first));
                for s in others {
                    second_takes.push((p, e, Clip::from_sample(s)));
                }
            }
        }
        if !missing.is_empty() {
            return Err(EvalError::Data(format!(
                "every person needs every action; {} of {} cells have no clip: {}",
                missing.len(),
                people.len() * actions.len(),
                missing.join(", ")
            )));
        }
        Ok(EvalData {
            people,
            actions,
            clips,
            second_takes,
            feature_len: corpus.dim,
        })
    }

    /// Returns the mean cycle of grid cell `index` (person-major) over every take: the cycles
    /// of its clip and of its other takes pooled, so that methods trained on mean cycles use
    /// every take as a repeat.
    pub fn cell_mean(&self, index: usize) -> Vec<f64> {
        let Some(clip) = self.clips.get(index) else {
            return Vec::new();
        };
        let g = clip.features().len();
        let mut m = vec![0.0; g];
        let mut n = 0usize;
        for v in self.cell_cycles(index).filter(|v| v.len() == g) {
            m.iter_mut().zip(v).for_each(|(a, x)| *a += x);
            n += 1;
        }
        m.iter_mut().for_each(|a| *a /= n.max(1) as f64);
        m
    }

    /// Returns every cycle of grid cell `index` (person-major): its clip's, then its other takes'.
    pub fn cell_cycles(&self, index: usize) -> impl Iterator<Item = &Vec<f64>> {
        let e = self.actions.len().max(1);
        let takes = self
            .second_takes
            .iter()
            .filter(move |(p, a, _)| p * e + a == index)
            .map(|t| &t.2);
        self.clips
            .get(index)
            .into_iter()
            .chain(takes)
            .flat_map(|c| c.cycles.iter())
    }

    /// Returns the clip of person `p`, action `e`.
    pub fn clip(&self, p: usize, e: usize) -> Option<&Clip> {
        self.clips.get(p * self.actions.len() + e)
    }

    /// Returns the index of a person by name.
    pub fn person(&self, name: &str) -> Result<usize, EvalError> {
        self.people.iter().position(|p| p == name).ok_or_else(|| {
            EvalError::Data(format!(
                "no person '{name}' (people: {})",
                self.people.join(", ")
            ))
        })
    }

    /// Returns the index of an action by name.
    pub fn action(&self, name: &str) -> Result<usize, EvalError> {
        self.actions.iter().position(|a| a == name).ok_or_else(|| {
            EvalError::Data(format!(
                "no action '{name}' (actions: {})",
                self.actions.join(", ")
            ))
        })
    }
}
