//! A corpus of labelled feature vectors and the data tensor it forms.

use std::collections::BTreeMap;

use crate::tensor::Tensor;

use super::ModelError;

/// How the repeat cycles of a clip enter the data tensor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum Repeats {
    /// Only the representative cycle of each clip (the paper: one cycle per motion).
    #[default]
    Representative,
    /// The mean of all complete cycles of each clip (less cycle-to-cycle noise).
    Mean,
    /// An extra tensor mode `repeat` (placed just before the features) holding the cycles: the
    /// representative first, then the others in clip order; clips with fewer cycles than the longest
    /// repeat theirs from the start.
    Mode,
}

/// One labelled clip: its representative cycle and every other complete cycle.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Where it came from (file name), for messages.
    pub name: String,
    /// Field name → value (from a [`super::LabelPattern`]).
    pub labels: BTreeMap<String, String>,
    /// Every complete cycle's feature vector, in clip order (at least one).
    pub cycles: Vec<Vec<f64>>,
    /// Index into `cycles` of the representative cycle.
    pub representative: usize,
}

impl Sample {
    /// Returns the representative cycle's features.
    pub fn features(&self) -> &[f64] {
        self.cycles
            .get(self.representative)
            .or(self.cycles.first())
            .map_or(&[], |c| c.as_slice())
    }

    /// Returns the mean over all cycles.
    pub fn mean_cycle(&self) -> Vec<f64> {
        let mut mean = vec![0.0; self.features().len()];
        for c in &self.cycles {
            for (m, v) in mean.iter_mut().zip(c) {
                *m += v;
            }
        }
        let n = self.cycles.len().max(1) as f64;
        mean.iter_mut().for_each(|m| *m /= n);
        mean
    }

    /// Returns the cycles with the representative first, the others after it in clip order.
    pub fn cycles_representative_first(&self) -> Vec<&[f64]> {
        let mut out = vec![self.features()];
        out.extend(
            self.cycles
                .iter()
                .enumerate()
                .filter(|(k, _)| *k != self.representative)
                .map(|(_, c)| c.as_slice()),
        );
        out
    }

    /// Returns the vector this sample contributes under `repeats` (`Mode` gives the representative).
    pub fn value(&self, repeats: Repeats) -> Vec<f64> {
        match repeats {
            Repeats::Mean => self.mean_cycle(),
            Repeats::Representative | Repeats::Mode => self.features().to_vec(),
        }
    }
}

/// One non-feature mode of a data tensor: its name (a label field) and its levels in index order.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Mode {
    /// Label field (`person`, `action`, `repeat`, ...).
    pub name: String,
    /// Level names; index `i` of the mode is `levels[i]`.
    pub levels: Vec<String>,
}

/// A data tensor built from a corpus: modes from labels, the features last.
///
/// `tensor.shape` is `[modes[0].levels.len(), …, feature length]`; storage order is the tensor
/// module's (first index fastest).
#[derive(Clone, Debug, PartialEq)]
pub struct DataTensor {
    /// The tensor `D`, label modes first, features last.
    pub tensor: Tensor,
    /// The label modes in tensor order.
    pub modes: Vec<Mode>,
    /// For every cell of the corpus's label modes (multi-index, first index fastest; the
    /// `repeat` mode of [`Repeats::Mode`] not included) the corpus sample it holds.
    pub samples: Vec<usize>,
}

impl DataTensor {
    /// Returns the index of the mode named `name`.
    pub fn mode_index(&self, name: &str) -> Result<usize, ModelError> {
        self.modes
            .iter()
            .position(|m| m.name == name)
            .ok_or_else(|| {
                ModelError::Corpus(format!(
                    "no mode '{name}' (modes: {})",
                    self.modes
                        .iter()
                        .map(|m| m.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })
    }

    /// Returns the feature length (size of the last mode).
    pub fn feature_len(&self) -> usize {
        self.tensor.shape.last().copied().unwrap_or(0)
    }
}

/// Labelled feature vectors (plus every repeat cycle), all of the same length.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Corpus {
    /// Feature vector length shared by all samples (0 until the first push).
    pub dim: usize,
    /// The samples in the order they were added.
    pub samples: Vec<Sample>,
}

impl Corpus {
    /// Creates an empty corpus.
    pub fn new() -> Corpus {
        Corpus::default()
    }

    /// Adds a clip: its labels, every complete cycle's features and the representative's index.
    pub fn push(
        &mut self,
        name: &str,
        labels: BTreeMap<String, String>,
        cycles: Vec<Vec<f64>>,
        representative: usize,
    ) -> Result<(), ModelError> {
        let Some(first) = cycles.first() else {
            return Err(ModelError::Corpus(format!("{name}: no cycle")));
        };
        if representative >= cycles.len() {
            return Err(ModelError::Index {
                what: format!("{name}: representative cycle"),
                index: representative,
                len: cycles.len(),
            });
        }
        let dim = if self.samples.is_empty() {
            first.len()
        } else {
            self.dim
        };
        if dim == 0 {
            return Err(ModelError::Corpus(format!("{name}: empty feature vector")));
        }
        for (k, c) in cycles.iter().enumerate() {
            if c.len() != dim {
                return Err(ModelError::Dimension {
                    what: format!("{name}, cycle {k}"),
                    expected: dim,
                    found: c.len(),
                });
            }
            if let Some(j) = c.iter().position(|v| !v.is_finite()) {
                return Err(ModelError::Numeric(format!(
                    "{name}, cycle {k}: feature {j} is not finite"
                )));
            }
        }
        self.dim = dim;
        self.samples.push(Sample {
            name: name.to_string(),
            labels,
            cycles,
            representative,
        });
        Ok(())
    }

    /// Returns the distinct values of a label field in order of first appearance.
    pub fn levels(&self, field: &str) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for s in &self.samples {
            if let Some(v) = s.labels.get(field) {
                if !out.contains(v) {
                    out.push(v.clone());
                }
            }
        }
        out
    }

    /// Returns the samples whose `field` is one of `values` (all samples when `values` is empty).
    pub fn filter(&self, field: &str, values: &[&str]) -> Corpus {
        Corpus {
            dim: self.dim,
            samples: self
                .samples
                .iter()
                .filter(|s| {
                    values.is_empty()
                        || s.labels
                            .get(field)
                            .is_some_and(|v| values.contains(&v.as_str()))
                })
                .cloned()
                .collect(),
        }
    }

    /// Returns the index of the sample whose labels include every `(field, value)` given.
    pub fn find(&self, labels: &[(&str, &str)]) -> Option<usize> {
        self.samples.iter().position(|s| {
            labels
                .iter()
                .all(|(f, v)| s.labels.get(*f).is_some_and(|x| x == v))
        })
    }

    /// Builds the data tensor with the given label modes (in order) and the features last, one
    /// representative cycle per cell. Levels follow first appearance in the corpus.
    pub fn tensor(&self, modes: &[&str]) -> Result<DataTensor, ModelError> {
        self.tensor_with(modes, Repeats::Representative)
    }

    /// Builds the data tensor like [`Corpus::tensor`], with repeat cycles entering as `repeats` says.
    ///
    /// Every combination of mode levels must hold exactly one sample: a missing or a doubled cell
    /// is an error naming the labels (filter the corpus, or add the differing field as a mode).
    pub fn tensor_with(&self, modes: &[&str], repeats: Repeats) -> Result<DataTensor, ModelError> {
        if modes.is_empty() {
            return Err(ModelError::Corpus("no label mode given".into()));
        }
        if self.samples.is_empty() {
            return Err(ModelError::Corpus("the corpus is empty".into()));
        }
        let mut label_modes = Vec::new();
        for (k, &m) in modes.iter().enumerate() {
            if modes[..k].contains(&m) {
                return Err(ModelError::Corpus(format!("mode '{m}' given twice")));
            }
            if let Some(s) = self.samples.iter().find(|s| !s.labels.contains_key(m)) {
                return Err(ModelError::Corpus(format!(
                    "{} has no label '{m}' (labels: {})",
                    s.name,
                    s.labels.keys().cloned().collect::<Vec<_>>().join(", ")
                )));
            }
            label_modes.push(Mode {
                name: m.to_string(),
                levels: self.levels(m),
            });
        }
        let cells: usize = label_modes.iter().map(|m| m.levels.len()).product();
        let mut samples: Vec<Option<usize>> = vec![None; cells];
        for (i, s) in self.samples.iter().enumerate() {
            let mut cell = 0;
            let mut stride = 1;
            for m in &label_modes {
                let v = s
                    .labels
                    .get(&m.name)
                    .map(String::as_str)
                    .unwrap_or_default();
                cell += stride * m.levels.iter().position(|l| l == v).unwrap_or(0);
                stride *= m.levels.len();
            }
            if let Some(j) = samples[cell] {
                return Err(ModelError::Corpus(format!(
                    "{} and {} fill the same cell ({}); filter the corpus or add the field that \
                     tells them apart as a mode",
                    self.samples[j].name,
                    s.name,
                    describe_cell(&label_modes, cell)
                )));
            }
            samples[cell] = Some(i);
        }
        let mut filled = Vec::with_capacity(cells);
        for (cell, s) in samples.iter().enumerate() {
            match s {
                Some(i) => filled.push(*i),
                None => {
                    return Err(ModelError::Corpus(format!(
                        "no sample for {}",
                        describe_cell(&label_modes, cell)
                    )))
                }
            }
        }
        let dim = self.dim;
        let mut shape: Vec<usize> = label_modes.iter().map(|m| m.levels.len()).collect();
        let (data, repeat_levels) = if repeats == Repeats::Mode {
            let r = filled
                .iter()
                .map(|&i| self.samples[i].cycles.len())
                .max()
                .unwrap_or(1);
            // Column-major: the cell index runs fastest, then the repeat, then the feature.
            let mut data = vec![0.0; cells * r * dim];
            for (cell, &i) in filled.iter().enumerate() {
                let cyc = self.samples[i].cycles_representative_first();
                for k in 0..r {
                    let c = cyc[k % cyc.len()];
                    for (g, v) in c.iter().enumerate() {
                        data[cell + cells * (k + r * g)] = *v;
                    }
                }
            }
            (data, Some(r))
        } else {
            let mut data = vec![0.0; cells * dim];
            for (cell, &i) in filled.iter().enumerate() {
                for (g, v) in self.samples[i].value(repeats).iter().enumerate() {
                    data[cell + cells * g] = *v;
                }
            }
            (data, None)
        };
        if let Some(r) = repeat_levels {
            shape.push(r);
            label_modes.push(Mode {
                name: "repeat".into(),
                levels: (1..=r).map(|k| k.to_string()).collect(),
            });
        }
        shape.push(dim);
        let tensor = Tensor::new(shape, data).map_err(|e| ModelError::Tensor(e.to_string()))?;
        Ok(DataTensor {
            tensor,
            modes: label_modes,
            samples: filled,
        })
    }
}

fn describe_cell(modes: &[Mode], mut cell: usize) -> String {
    let mut parts = Vec::new();
    for m in modes {
        let n = m.levels.len().max(1);
        parts.push(format!(
            "{}={}",
            m.name,
            m.levels.get(cell % n).map(String::as_str).unwrap_or("?")
        ));
        cell /= n;
    }
    parts.join(", ")
}
