//! The motion-signature model: HOSVD of the data tensor, bases B and C, signatures, synthesis,
//! new actions and recognition (paper section 2, eq. 3–8).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::tensor::{Hosvd, HosvdOptions, Tensor};

use super::gram::{needs_selection, FoldOptions, InnerFolds, Selection};
use super::options::PINV_RCOND;
use super::{Centring, Corpus, DataTensor, ModelError, ModelOptions, Ridge, Transfer};

/// One direction of the model: the mode solved for (people for basis B, actions for basis C),
/// with its decomposition and basis.
///
/// *Cells* are the multi-indices of the other label modes, flattened in increasing mode order with
/// the first fastest (for a person × action × features tensor: the actions for B, the people for C).
#[derive(Clone, Debug)]
pub struct Direction {
    /// Index of the solved-for mode in the data tensor.
    pub mode: usize,
    /// HOSVD of the data (centred over `mode` when the options say so).
    pub hosvd: Hosvd,
    /// The basis tensor: `S ×n U_n` for every mode but `mode` (eq. 4 for people, eq. 5 for
    /// actions); the solved mode has the size of its rank.
    pub basis: Tensor,
    /// Per cell, the mean over the solved mode that was subtracted (zeros when not centred).
    pub means: Vec<Vec<f64>>,
    /// Per cell, the mean of the data over the solved mode (centred or not).
    pub cell_means: Vec<Vec<f64>>,
    /// Per cell, the basis matrix `B_c` (rank × features): the mode-`mode` unfolding's columns
    /// of that cell.
    pub blocks: Vec<DMatrix<f64>>,
    /// Inner leave-one-out folds for choosing ridge / transfer (only when options ask for it).
    inner: Option<InnerFolds>,
}

/// What solving a signature from one set of observed cells needs besides the observed values:
/// the hyper-parameters chosen for those cells and the SVD of their basis matrices
/// ([`SignatureModel::solver`]).
#[derive(Clone, Debug)]
pub struct SignatureSolver {
    cells: Vec<usize>,
    selection: Selection,
    svd: crate::linalg::Svd,
}

/// A solved signature (or, for basis C, the parameters of a new action).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Signature {
    /// Coefficients `p` (person parameters; length = person rank): eq. 7 / 8.
    pub p: Vec<f64>,
    /// Mean residual of the observed motions not explained by `p` (zeros without transfer).
    pub residual: Vec<f64>,
    /// Residual-transfer weight per cell (zeros without transfer).
    pub transfer: Vec<f64>,
    /// Relative ridge strength used (0 = pseudo-inverse).
    pub ridge: f64,
    /// The observed cells.
    pub observed: Vec<usize>,
}

impl Signature {
    /// Returns the signature `(1 − t)·a + t·b` (a style blend; `t` outside `[0, 1]` extrapolates).
    pub fn blend(a: &Signature, b: &Signature, t: f64) -> Result<Signature, ModelError> {
        if a.p.len() != b.p.len() || a.residual.len() != b.residual.len() {
            return Err(ModelError::Dimension {
                what: "blended signatures".into(),
                expected: a.p.len(),
                found: b.p.len(),
            });
        }
        let mix = |x: &[f64], y: &[f64]| -> Vec<f64> {
            x.iter()
                .zip(y)
                .map(|(u, v)| (1.0 - t) * u + t * v)
                .collect()
        };
        Ok(Signature {
            p: mix(&a.p, &b.p),
            residual: mix(&a.residual, &b.residual),
            transfer: mix(&a.transfer, &b.transfer),
            ridge: (1.0 - t) * a.ridge + t * b.ridge,
            observed: Vec::new(),
        })
    }
}

/// What [`SignatureModel::recognize`] found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Recognition {
    /// Index of the nearest known person (by signature distance, for the recognized action).
    pub person: usize,
    /// Index of the recognized action (smallest relative residual of the signature fit).
    pub action: usize,
    /// Distance of the motion's signature to every known person's signature (recognized action).
    pub distances: Vec<f64>,
    /// Relative residual `‖d − d̂‖ / ‖d‖` of the fit as each action.
    pub action_residuals: Vec<f64>,
}

/// The generative model built from a data tensor (paper eq. 3–8 and the C equations).
#[derive(Clone, Debug)]
pub struct SignatureModel {
    /// The training data tensor.
    pub data: DataTensor,
    /// The options it was built with.
    pub options: ModelOptions,
    /// Index of the person mode.
    pub person_mode: usize,
    /// Index of the action mode.
    pub action_mode: usize,
    /// People direction: basis B, signatures and synthesis.
    pub people: Direction,
    /// Action direction: basis C, new actions.
    pub actions: Direction,
    /// Gram matrix of the data cells (for inner leave-one-out), when options need it.
    gram: Option<DMatrix<f64>>,
}

fn tensor_err(e: impl std::fmt::Display) -> ModelError {
    ModelError::Tensor(e.to_string())
}

/// Returns the label-cell index and the feature count of a data tensor.
fn cell_count(t: &Tensor) -> (usize, usize) {
    let g = t.shape.last().copied().unwrap_or(0);
    (t.data.len() / g.max(1), g)
}

/// Returns the label modes' multi-index of a flat label cell (first index fastest).
fn unflatten(mut cell: usize, sizes: &[usize]) -> Vec<usize> {
    sizes
        .iter()
        .map(|&s| {
            let i = cell % s;
            cell /= s;
            i
        })
        .collect()
}

impl Direction {
    fn new(
        data: &DataTensor,
        mode: usize,
        options: &ModelOptions,
        person_mode: usize,
        gram: Option<&DMatrix<f64>>,
        shared: Option<&Hosvd>,
    ) -> Result<Direction, ModelError> {
        let t = &data.tensor;
        let (ncells, g) = cell_count(t);
        let sizes: Vec<usize> = t.shape[..t.shape.len() - 1].to_vec();
        let rows = sizes[mode];
        let cells = ncells / rows;
        // ids[row][cell]: flat label cell of (row, other indices flattened first-fastest).
        let mut ids = vec![vec![0usize; cells]; rows];
        for flat in 0..ncells {
            let idx = unflatten(flat, &sizes);
            let mut cell = 0;
            let mut stride = 1;
            for (n, (&i, &s)) in idx.iter().zip(&sizes).enumerate() {
                if n != mode {
                    cell += i * stride;
                    stride *= s;
                }
            }
            ids[idx[mode]][cell] = flat;
        }
        let centred = options.centring == Centring::Mean;
        let mut cell_means = vec![vec![0.0; g]; cells];
        for (c, mean) in cell_means.iter_mut().enumerate() {
            for row in &ids {
                for (k, m) in mean.iter_mut().enumerate() {
                    *m += t.data[row[c] + ncells * k];
                }
            }
            mean.iter_mut().for_each(|m| *m /= rows as f64);
        }
        let means = if centred {
            cell_means.clone()
        } else {
            vec![vec![0.0; g]; cells]
        };
        let hosvd = match shared {
            Some(h) if !centred => h.clone(),
            _ => Self::decompose(t, &ids, &means, centred, options, person_mode)?,
        };
        let mut basis = hosvd.core.clone();
        for (n, u) in hosvd.factors.iter().enumerate() {
            if n != mode {
                basis = basis.mode_product(n, u).map_err(tensor_err)?;
            }
        }
        let unf = basis.unfold(mode).map_err(tensor_err)?;
        let r = unf.nrows();
        let blocks = (0..cells)
            .map(|c| DMatrix::from_fn(r, g, |i, k| unf[(i, c + cells * k)]))
            .collect();
        let inner = match gram {
            Some(k) if needs_selection(options) => Some(InnerFolds::new(
                k,
                &ids,
                FoldOptions::from_model(options, mode == person_mode),
            )?),
            _ => None,
        };
        Ok(Direction {
            mode,
            hosvd,
            basis,
            means,
            cell_means,
            blocks,
            inner,
        })
    }

    /// Returns the HOSVD of the data, centred by `means` (per cell, over the solved mode) if asked.
    fn decompose(
        t: &Tensor,
        ids: &[Vec<usize>],
        means: &[Vec<f64>],
        centred: bool,
        options: &ModelOptions,
        person_mode: usize,
    ) -> Result<Hosvd, ModelError> {
        let (ncells, g) = cell_count(t);
        let mut centred_data = t.data.clone();
        if centred {
            for row in ids {
                for (c, &flat) in row.iter().enumerate() {
                    for k in 0..g {
                        centred_data[flat + ncells * k] -= means[c][k];
                    }
                }
            }
        }
        let d = Tensor::new(t.shape.clone(), centred_data).map_err(tensor_err)?;
        let order = t.shape.len();
        let ranks: Vec<usize> = (0..order)
            .map(|n| {
                let full = t.shape[n].min(t.data.len() / t.shape[n]);
                let wanted = if n == order - 1 {
                    options.ranks.features
                } else if n == person_mode {
                    options.ranks.person
                } else {
                    options.ranks.action
                };
                wanted.map_or(full, |r| r.min(full))
            })
            .collect();
        Hosvd::new(
            &d,
            &HosvdOptions {
                ranks: Some(ranks),
                ..HosvdOptions::default()
            },
        )
        .map_err(tensor_err)
    }

    /// Returns the number of cells (other label modes flattened).
    pub fn cells(&self) -> usize {
        self.blocks.len()
    }

    /// Returns the rank of the solved mode (signature length).
    pub fn rank(&self) -> usize {
        self.blocks.first().map_or(0, DMatrix::nrows)
    }

    /// Returns the known rows' own signatures: the rows of the solved mode's factor.
    pub fn known(&self) -> &DMatrix<f64> {
        &self.hosvd.factors[self.mode]
    }

    /// Solves the parameters from observed `(cell, features)` pairs: `pᵀ = dᵀ pinv(B_O)` with
    /// `B_O` the cells' basis matrices side by side (eq. 7 for one cell, eq. 8 for several),
    /// ridge-regularised and with residual transfer as the options say.
    fn solve(
        &self,
        observed: &[(usize, &[f64])],
        options: &ModelOptions,
        gram: Option<&DMatrix<f64>>,
    ) -> Result<Signature, ModelError> {
        let cells: Vec<usize> = observed.iter().map(|(c, _)| *c).collect();
        self.solve_prepared(observed, &self.prepare(&cells, options, gram)?)
    }

    /// Prepares [`Direction::solve`] for observed `cells`: the ridge and transfer chosen for them
    /// and the SVD of their basis matrices (neither depends on the observed values).
    fn prepare(
        &self,
        cells: &[usize],
        options: &ModelOptions,
        gram: Option<&DMatrix<f64>>,
    ) -> Result<SignatureSolver, ModelError> {
        if cells.is_empty() {
            return Err(ModelError::Corpus("no observed motion".into()));
        }
        for (k, c) in cells.iter().enumerate() {
            if *c >= self.cells() {
                return Err(ModelError::Index {
                    what: format!("observed motion {k}: cell"),
                    index: *c,
                    len: self.cells(),
                });
            }
            if cells[..k].contains(c) {
                return Err(ModelError::Corpus(format!("cell {c} observed twice")));
            }
        }
        let selection = match (&self.inner, gram) {
            (Some(inner), Some(k)) => inner.select(k, cells, options.ridge, options.transfer)?,
            _ => {
                let rho = match options.ridge {
                    Ridge::Fixed(r) => r,
                    _ => 0.0,
                };
                let l = match options.transfer {
                    Transfer::Fixed(l) => l,
                    _ => 0.0,
                };
                Selection {
                    rho,
                    lambda: (0..self.cells())
                        .map(|c| if cells.contains(&c) { 0.0 } else { l })
                        .collect(),
                }
            }
        };
        let g = self.means.first().map_or(0, Vec::len);
        let r = self.rank();
        // B_Oᵀ (n·G × r): the cells' basis matrices stacked.
        let mut bt = DMatrix::zeros(cells.len() * g, r);
        for (k, c) in cells.iter().enumerate() {
            let block = &self.blocks[*c];
            for j in 0..g {
                for i in 0..r {
                    bt[(k * g + j, i)] = block[(i, j)];
                }
            }
        }
        Ok(SignatureSolver {
            cells: cells.to_vec(),
            selection,
            svd: crate::linalg::thin_svd(bt),
        })
    }

    /// Solves the signature of observed `(cell, features)` pairs with a solver prepared for
    /// their cells, in the same order.
    fn solve_prepared(
        &self,
        observed: &[(usize, &[f64])],
        solver: &SignatureSolver,
    ) -> Result<Signature, ModelError> {
        let g = self.means.first().map_or(0, Vec::len);
        let cells: Vec<usize> = observed.iter().map(|(c, _)| *c).collect();
        if cells != solver.cells || solver.selection.lambda.len() != self.cells() {
            return Err(ModelError::Corpus(format!(
                "observed cells {cells:?}; the solver was prepared for {:?}",
                solver.cells
            )));
        }
        for (k, (_, d)) in observed.iter().enumerate() {
            if d.len() != g {
                return Err(ModelError::Dimension {
                    what: format!("observed motion {k}"),
                    expected: g,
                    found: d.len(),
                });
            }
            if d.iter().any(|v| !v.is_finite()) {
                return Err(ModelError::Numeric(format!(
                    "observed motion {k} has a non-finite value"
                )));
            }
        }
        let selection = &solver.selection;
        let svd = &solver.svd;
        let r = self.rank();
        let n = observed.len();
        if svd.u.nrows() != n * g || svd.v.nrows() != r {
            return Err(ModelError::Dimension {
                what: "signature solver".into(),
                expected: n * g,
                found: svd.u.nrows(),
            });
        }
        // The centred observations stacked.
        let mut d = DVector::zeros(n * g);
        for (k, (c, obs)) in observed.iter().enumerate() {
            for j in 0..g {
                d[k * g + j] = obs[j] - self.means[*c][j];
            }
        }
        let sigma = &svd.sigma;
        let smax = sigma.first().copied().unwrap_or(0.0);
        let mu = selection.rho * sigma.iter().map(|s| s * s).sum::<f64>() / r.max(1) as f64;
        let ud = svd.u.transpose() * &d;
        let mut p = DVector::zeros(r);
        for (i, &s) in sigma.iter().enumerate() {
            if s > PINV_RCOND * smax && s > 0.0 {
                p += svd.v.column(i) * (ud[i] * s / (s * s + mu));
            }
        }
        let mut residual = vec![0.0; g];
        if selection.lambda.iter().any(|&l| l != 0.0) {
            for (c, obs) in observed {
                let fit = self.blocks[*c].transpose() * &p;
                for j in 0..g {
                    residual[j] += (obs[j] - self.means[*c][j] - fit[j]) / n as f64;
                }
            }
        }
        Ok(Signature {
            p: p.iter().copied().collect(),
            residual,
            transfer: selection.lambda.clone(),
            ridge: selection.rho,
            observed: cells,
        })
    }

    /// Synthesizes every cell: mean + `B_cᵀ p` + transfer × residual (eq. 6).
    fn synthesize(&self, sig: &Signature) -> Result<Vec<Vec<f64>>, ModelError> {
        if sig.p.len() != self.rank() {
            return Err(ModelError::Dimension {
                what: "signature".into(),
                expected: self.rank(),
                found: sig.p.len(),
            });
        }
        let p = DVector::from_column_slice(&sig.p);
        Ok(self
            .blocks
            .iter()
            .enumerate()
            .map(|(c, block)| {
                let fit = block.transpose() * &p;
                let l = sig.transfer.get(c).copied().unwrap_or(0.0);
                fit.iter()
                    .enumerate()
                    .map(|(j, v)| {
                        self.means[c][j] + v + l * sig.residual.get(j).copied().unwrap_or(0.0)
                    })
                    .collect()
            })
            .collect())
    }
}

impl SignatureModel {
    /// Builds the model of a data tensor (label modes, features last) under `options`.
    ///
    /// The person and action modes are looked up by the names in `options`; every other label
    /// mode (e.g. `repeat`, `take`, a style) is a further factor, so the model is N-order.
    pub fn new(data: &DataTensor, options: &ModelOptions) -> Result<SignatureModel, ModelError> {
        options.validate()?;
        data.tensor.validate().map_err(tensor_err)?;
        let shape = &data.tensor.shape;
        let consistent = shape.len() == data.modes.len() + 1
            && data
                .modes
                .iter()
                .zip(shape)
                .all(|(m, &s)| m.levels.len() == s);
        if !consistent {
            return Err(ModelError::Corpus(format!(
                "tensor shape {shape:?} does not fit its modes ({})",
                data.modes
                    .iter()
                    .map(|m| format!("{}: {}", m.name, m.levels.len()))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        let person_mode = data.mode_index(&options.person_mode)?;
        let action_mode = data.mode_index(&options.action_mode)?;
        if person_mode == action_mode {
            return Err(ModelError::Options(format!(
                "person and action modes are both '{}'",
                options.person_mode
            )));
        }
        if let Some(m) = data
            .modes
            .iter()
            .find(|m| m.levels.len() < 2 && m.name != "repeat")
        {
            return Err(ModelError::Corpus(format!(
                "mode '{}' has only {} level(s); a model needs at least two",
                m.name,
                m.levels.len()
            )));
        }
        let gram = needs_selection(options).then(|| cell_gram(&data.tensor));
        let people = Direction::new(data, person_mode, options, person_mode, gram.as_ref(), None)?;
        // Uncentred, both directions decompose the same tensor.
        let actions = Direction::new(
            data,
            action_mode,
            options,
            person_mode,
            gram.as_ref(),
            Some(&people.hosvd),
        )?;
        Ok(SignatureModel {
            data: data.clone(),
            options: options.clone(),
            person_mode,
            action_mode,
            people,
            actions,
            gram,
        })
    }

    /// Builds the person × action tensor of a corpus (repeats as the options say) and its model.
    pub fn from_corpus(
        corpus: &Corpus,
        options: &ModelOptions,
    ) -> Result<SignatureModel, ModelError> {
        let data = corpus.tensor_with(
            &[options.person_mode.as_str(), options.action_mode.as_str()],
            options.repeats,
        )?;
        SignatureModel::new(&data, options)
    }

    /// Returns basis B (eq. 4): `S ×2 A ×3 J` (person mode at its rank).
    pub fn basis_b(&self) -> &Tensor {
        &self.people.basis
    }

    /// Returns basis C (eq. 5): `S ×1 P ×3 J` (action mode at its rank).
    pub fn basis_c(&self) -> &Tensor {
        &self.actions.basis
    }

    /// Solves a new person's signature from observed `(cell, features)` pairs; for a person ×
    /// action tensor the cell is the action index (eq. 7 for one, eq. 8 for several).
    pub fn signature(&self, observed: &[(usize, &[f64])]) -> Result<Signature, ModelError> {
        self.people
            .solve(observed, &self.options, self.gram.as_ref())
    }

    /// Prepares [`SignatureModel::signature`] for observed `cells` (in the order the observed
    /// motions will come): the ridge strength and transfer weights chosen for them and the SVD of
    /// their basis matrices, which depend on which cells are observed, not on the observed
    /// values, so several observations of the same cells share them
    /// ([`SignatureModel::signature_with`]).
    pub fn solver(&self, cells: &[usize]) -> Result<SignatureSolver, ModelError> {
        self.people
            .prepare(cells, &self.options, self.gram.as_ref())
    }

    /// [`SignatureModel::signature`] with a solver of [`SignatureModel::solver`] for the same
    /// cells: the same signature, bit for bit, without preparing it again.
    pub fn signature_with(
        &self,
        observed: &[(usize, &[f64])],
        solver: &SignatureSolver,
    ) -> Result<Signature, ModelError> {
        self.people.solve_prepared(observed, solver)
    }

    /// Returns the signature of known person `h` (row `h` of the person factor, no residual).
    pub fn person_signature(&self, h: usize) -> Result<Signature, ModelError> {
        let known = self.people.known();
        if h >= known.nrows() {
            return Err(ModelError::Index {
                what: "person".into(),
                index: h,
                len: known.nrows(),
            });
        }
        Ok(Signature {
            p: known.row(h).iter().copied().collect(),
            residual: vec![0.0; self.data.feature_len()],
            transfer: vec![0.0; self.people.cells()],
            ridge: 0.0,
            observed: Vec::new(),
        })
    }

    /// Synthesizes every action (every cell) of a signature: `D_p = B ×1 pᵀ` (eq. 6), plus the
    /// means and transfer when the options use them.
    pub fn synthesize(&self, signature: &Signature) -> Result<Vec<Vec<f64>>, ModelError> {
        self.people.synthesize(signature)
    }

    /// Synthesizes a new action for every known person from observed `(person cell, features)`
    /// pairs: `aᵀ = d_pkᵀ pinv(C_pk)`, `D_a = C ×2 aᵀ`. Returns the action parameters and one
    /// motion per cell (per person for a person × action tensor).
    pub fn new_action(
        &self,
        observed: &[(usize, &[f64])],
    ) -> Result<(Signature, Vec<Vec<f64>>), ModelError> {
        let a = self
            .actions
            .solve(observed, &self.options, self.gram.as_ref())?;
        let motions = self.actions.synthesize(&a)?;
        Ok((a, motions))
    }

    /// Recognizes a motion: fits a signature as each action, takes the action with the smallest
    /// relative residual and the known person whose signature is nearest to that fit.
    pub fn recognize(&self, features: &[f64]) -> Result<Recognition, ModelError> {
        let mut best: Option<(usize, f64, Vec<f64>)> = None;
        let mut residuals = Vec::with_capacity(self.people.cells());
        let norm = features
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt()
            .max(f64::MIN_POSITIVE);
        let plain = ModelOptions {
            transfer: Transfer::None,
            ..self.options.clone()
        };
        for c in 0..self.people.cells() {
            let sig = self
                .people
                .solve(&[(c, features)], &plain, self.gram.as_ref())?;
            let p = DVector::from_column_slice(&sig.p);
            let fit = self.people.blocks[c].transpose() * &p;
            let res = features
                .iter()
                .zip(fit.iter().zip(&self.people.means[c]))
                .map(|(d, (f, m))| (d - m - f).powi(2))
                .sum::<f64>()
                .sqrt()
                / norm;
            residuals.push(res);
            if best.as_ref().map_or(true, |(_, r, _)| res < *r) {
                best = Some((c, res, sig.p));
            }
        }
        let Some((action, _, p)) = best else {
            return Err(ModelError::Corpus("the model has no action".into()));
        };
        // Only directions the data span count: known signatures' coordinates along null
        // directions of the person mode are arbitrary (their basis rows are zero).
        let known = self.people.known();
        let sv = &self.people.hosvd.singular_values[self.person_mode];
        let smax = sv.first().copied().unwrap_or(0.0);
        let live: Vec<usize> = (0..known.ncols())
            .filter(|&i| sv.get(i).is_some_and(|&s| s > PINV_RCOND * smax && s > 0.0))
            .collect();
        let distances: Vec<f64> = (0..known.nrows())
            .map(|h| {
                live.iter()
                    .map(|&i| (known[(h, i)] - p[i]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        let person = distances
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map_or(0, |(h, _)| h);
        Ok(Recognition {
            person,
            action,
            distances,
            action_residuals: residuals,
        })
    }
}

/// Returns the Gram matrix of a data tensor's label cells (`K[i, j] = ⟨x_i, x_j⟩`).
pub fn cell_gram(t: &Tensor) -> DMatrix<f64> {
    let (n, g) = cell_count(t);
    // The storage is the mode-(last) unfolding transposed: column-major n × g.
    let x = DMatrix::from_column_slice(n, g, &t.data);
    &x * x.transpose()
}
