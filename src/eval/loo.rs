//! The leave-one-out engine: every variant and baseline of the table, on one shared Gram matrix.
//!
//! All real vectors (each clip's representative cycle, then each clip's mean cycle) are stacked
//! once and their Gram matrix `K` computed once. A synthesized motion is a linear combination of
//! them (a coefficient vector), so fitting, inner hyper-parameter selection and nearest-neighbour
//! classification run on `K` alone; only the MPJPE / velocity / duration errors need the motion
//! itself, built on the features the errors read. Every synthesis of a case is a target's base
//! plus `λ ×` a residual that the case's targets share, so each is built once; so is a base that
//! several cases share (a baseline's training mean, a copied recording).

use std::sync::Arc;

use nalgebra::DMatrix;

use crate::model::gram::{needs_selection, Fold, FoldOptions, InnerFolds, Query, Selection};
use crate::model::{Method, ModelOptions, Repeats, Ridge, Transfer};
use crate::tensor::kernels::{matmul, Strided};

use super::kernel::KernelRows;
use super::kernel::KernelSelection;
use super::mirror::{mirror_estimates, mirror_partners};
use super::parts::TablePart;
use super::sums::{Acc, Roles, RowSums};
use super::table::{Row, Table, SECTIONS};
use super::variants::{
    Estimator, Tuning, Variant, DEFAULT_KERNEL_RIDGE, DEFAULT_KERNEL_SCALE, DEFAULT_RIDGE,
    DEFAULT_TRANSFER,
};
use super::{Clip, EvalData, EvalError, Metrics};

/// Which cells are observed in a case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Observe {
    /// One cell observed, every other cell synthesized.
    One,
    /// All cells but one observed, that one synthesized.
    AllButOne,
}

impl Observe {
    /// Returns `(observed cells, target cells)` for every case of a held-out row.
    fn sets(self, cells: usize) -> Vec<(Vec<usize>, Vec<usize>)> {
        (0..cells)
            .map(|c| {
                let others: Vec<usize> = (0..cells).filter(|&d| d != c).collect();
                match self {
                    Observe::One => (vec![c], others),
                    Observe::AllButOne => (others, vec![c]),
                }
            })
            .collect()
    }
}

/// The synthesized motions of one case. Target `e` is `base_e + λ_e · mean_O (y_c − base_c)`:
/// its base plus a share of what the bases miss on the observed cells `c` (their vectors `y_c`),
/// the same residual for every target. Bases are kept in the held-out row's [`Bases`].
struct Case {
    /// Per cell, its base in [`Bases`] (none for the cells the case needs no base of: the
    /// observed cells when no target takes the residual).
    bases: Vec<Option<usize>>,
    /// The data: representative or mean cycles.
    repeats: Repeats,
    /// The observed cells, with their vectors.
    observed: Vec<(usize, usize)>,
    /// The target cells, with their residual weights `λ`.
    targets: Vec<(usize, f64)>,
    /// The row weights `w` when every base is `Σ_t w_t x_{t,e}` over the training rows (in
    /// [`LeaveOneOut::train_ids`] order) with the same weights for every cell.
    weights: Option<Vec<f64>>,
}

impl Case {
    /// Returns whether a target takes the residual.
    fn transfers(&self) -> bool {
        self.targets.iter().any(|&(_, l)| l != 0.0)
    }

    /// Returns the cells whose bases the case needs: its targets, and its observed cells when
    /// the residual is taken.
    fn needs_bases(&self) -> Vec<usize> {
        let targets = self.targets.iter().map(|&(e, _)| e);
        let observed = self.observed.iter().map(|&(c, _)| c);
        if self.transfers() {
            targets.chain(observed).collect()
        } else {
            targets.collect()
        }
    }
}

/// The residual of a case (see [`Case`]): its coefficients `c`, its motion once built, and `K c`
/// with `cᵀ K c` (for distances).
struct Residual {
    coef: Vec<f64>,
    motion: Option<Vec<f64>>,
    kc: Vec<f64>,
    cc: f64,
}

/// A base that several cases of a held-out row share.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shared {
    /// The training mean of a cell on some data (the same whatever is observed).
    Mean(Repeats, usize),
    /// A real recording, copied.
    Recording(usize),
}

/// The bases of one held-out row's cases as coefficient vectors over the stacked vectors, each
/// with its cell; a shared base ([`Shared`]) is kept once, so its motion is built and scored once.
#[derive(Default)]
struct Bases {
    coefs: Vec<(usize, Vec<f64>)>,
    shared: Vec<(Shared, usize)>,
}

impl Bases {
    /// Keeps the base `coef` of `cell`; returns its index.
    fn add(&mut self, cell: usize, coef: Vec<f64>) -> usize {
        self.coefs.push((cell, coef));
        self.coefs.len() - 1
    }

    /// Returns the index of shared base `key` of `cell`, built by `build` the first time.
    fn shared(&mut self, key: Shared, cell: usize, build: impl FnOnce() -> Vec<f64>) -> usize {
        if let Some(&(_, at)) = self.shared.iter().find(|(k, _)| *k == key) {
            return at;
        }
        let at = self.add(cell, build());
        self.shared.push((key, at));
        at
    }
}

/// A model fold on the training rows of one held-out row, with its inner folds once a variant
/// selects hyper-parameters by inner leave-one-out.
struct HeldOutFold {
    repeats: Repeats,
    options: FoldOptions,
    fold: Fold,
    inner: Option<InnerFolds>,
}

/// The model folds of one held-out row: variants on the same data and fold options (differing
/// in the ridge or the transfer rule) share one.
#[derive(Default)]
struct Folds(Vec<HeldOutFold>);

impl Folds {
    /// Returns the fold of `repeats` and `options` for held-out row `r`, built the first time.
    fn get(
        &mut self,
        loo: &LeaveOneOut<'_>,
        roles: Roles,
        r: usize,
        repeats: Repeats,
        options: FoldOptions,
    ) -> Result<&mut HeldOutFold, EvalError> {
        let known = self
            .0
            .iter()
            .position(|f| f.repeats == repeats && f.options == options);
        let at = match known {
            Some(at) => at,
            None => {
                let fold = Fold::new(&loo.k, loo.train_ids(roles, r, repeats), options)?;
                self.0.push(HeldOutFold {
                    repeats,
                    options,
                    fold,
                    inner: None,
                });
                self.0.len() - 1
            }
        };
        Ok(&mut self.0[at])
    }
}

/// Inner folds that two held-out rows share: leaving out row `u` when row `r` is held out trains
/// on the rows (in the same order) that leaving out `r` when `u` is held out does. Such a fold is
/// built once, with the ridge systems of every observed set of the role decomposed ahead, and
/// handed over at the second row; one [`LeaveOneOut::run`] owns the store.
#[derive(Default)]
struct PairFolds(Vec<(PairKey, Arc<Fold>)>);

/// The data, fold options and the two left-out rows (in order) of a shared inner fold.
type PairKey = (Repeats, FoldOptions, usize, usize);

impl PairFolds {
    /// Returns the inner folds of held-out row `r` (one per training row left out).
    fn inner(
        &mut self,
        loo: &LeaveOneOut<'_>,
        roles: Roles,
        r: usize,
        repeats: Repeats,
        options: FoldOptions,
    ) -> Result<InnerFolds, EvalError> {
        let (rows, cells) = loo.shape(roles);
        let ids = loo.train_ids(roles, r, repeats);
        let sets: Vec<Vec<usize>> = [Observe::One, Observe::AllButOne]
            .into_iter()
            .flat_map(|o| o.sets(cells).into_iter().map(|(obs, _)| obs))
            .collect();
        let mut folds = Vec::with_capacity(ids.len());
        for (i, u) in (0..rows).filter(|&u| u != r).enumerate() {
            let key = (repeats, options, r.min(u), r.max(u));
            let fold = match self.0.iter().position(|(k, _)| *k == key) {
                Some(at) => self.0.swap_remove(at).1,
                None => {
                    let others = [&ids[..i], &ids[i + 1..]].concat();
                    let mut fold = Fold::new(&loo.k, others, options)?;
                    fold.prepare(&sets);
                    let fold = Arc::new(fold);
                    self.0.push((key, Arc::clone(&fold)));
                    fold
                }
            };
            folds.push((ids[i].clone(), fold));
        }
        Ok(InnerFolds::from_folds(&loo.k, folds)?)
    }
}

/// Returns the hyper-parameters of options without inner leave-one-out: fixed values as given,
/// and for `Auto` the documented defaults ([`DEFAULT_RIDGE`], [`DEFAULT_TRANSFER`]) used when
/// there are too few training rows to choose them.
fn fixed_selection(options: &ModelOptions, cells: usize) -> Selection {
    Selection {
        rho: match options.ridge {
            Ridge::Fixed(v) => v,
            Ridge::Auto => DEFAULT_RIDGE,
            Ridge::None => 0.0,
        },
        lambda: vec![
            match options.transfer {
                Transfer::Fixed(l) => l,
                Transfer::Auto => DEFAULT_TRANSFER,
                Transfer::None => 0.0,
            };
            cells
        ],
    }
}

/// A real repeat of a recording for the noise floors: its grid cell, its vector, the recording
/// it is compared with, and its row's name (`None` for another cycle of the same clip).
type Repeat<'a> = (usize, &'a [f64], &'a [f64], Option<String>);

/// Returns how a noise-floor row names a take: its label without leading zeros (`002` → `2`),
/// or its position in the cell (from 1) when the files carry no take label.
fn take_name(label: &str, position: usize) -> String {
    let trimmed = label.trim_start_matches('0');
    match (label.is_empty(), label.bytes().all(|b| b.is_ascii_digit())) {
        (true, _) => (position + 1).to_string(),
        (false, true) if trimmed.is_empty() => "0".into(),
        (false, true) => trimmed.into(),
        (false, false) => label.into(),
    }
}

/// Returns `Σ_k w_k x_k` of the terms `(x_k, w_k)`, vectors of length `len`.
fn combine(terms: &[(&[f64], f64)], len: usize) -> Vec<f64> {
    let mut v = vec![0.0; len];
    // A chunk of the sum at a time, so that it stays in cache while every term is added; four
    // terms per pass over it.
    const CHUNK: usize = 512;
    for (at, sum) in v.chunks_mut(CHUNK).enumerate() {
        let (from, to) = (at * CHUNK, at * CHUNK + sum.len());
        let mut quads = terms.chunks_exact(4);
        for q in &mut quads {
            let (a, b) = (&q[0].0[from..to], &q[1].0[from..to]);
            let (c, d) = (&q[2].0[from..to], &q[3].0[from..to]);
            let (wa, wb, wc, wd) = (q[0].1, q[1].1, q[2].1, q[3].1);
            let xs = a.iter().zip(b).zip(c.iter().zip(d));
            for (s, ((a, b), (c, d))) in sum.iter_mut().zip(xs) {
                *s += wa * a + wb * b + wc * c + wd * d;
            }
        }
        for &(x, w) in quads.remainder() {
            let x = &x[from..to];
            sum.iter_mut().zip(x).for_each(|(s, x)| *s += w * x);
        }
    }
    v
}

/// The leave-one-out evaluation of a data grid: shared vectors and Gram matrix.
pub struct LeaveOneOut<'a> {
    /// The data.
    pub data: &'a EvalData,
    metrics: &'a dyn Metrics,
    /// The metrics on the features they read ([`Metrics::compact`]), when not every feature.
    compact: Option<(Vec<usize>, Box<dyn Metrics>)>,
    /// Every vector as a column of `G × 2n`: representative cycles (`0..n`, person-major), then
    /// mean cycles (`n..2n`).
    vectors: DMatrix<f64>,
    /// The vectors on the features that the metrics read: synthesized motions are built there.
    x: DMatrix<f64>,
    /// `K = Xᵀ X` of `vectors`.
    k: DMatrix<f64>,
    n: usize,
    /// Per role and half of the stack, every row's total over its cells, on the features of `x`
    /// (see [`LeaveOneOut::total`]).
    totals: DMatrix<f64>,
}

impl<'a> LeaveOneOut<'a> {
    /// Prepares the evaluation: stacks the vectors and computes their Gram matrix once.
    pub fn new(data: &'a EvalData, metrics: &'a dyn Metrics) -> Result<LeaveOneOut<'a>, EvalError> {
        let n = data.clips.len();
        if n != data.people.len() * data.actions.len()
            || data.people.len() < 2
            || data.actions.len() < 2
        {
            return Err(EvalError::Data(format!(
                "need a full grid of at least 2 people × 2 actions: {} clips for {} people × {} actions",
                n,
                data.people.len(),
                data.actions.len()
            )));
        }
        let g = data.feature_len;
        // Mean cycles pool every take of a cell: other takes are training repeats.
        let means: Vec<Vec<f64>> = (0..n).map(|i| data.cell_mean(i)).collect();
        let columns: Vec<&[f64]> = data
            .clips
            .iter()
            .map(|c| c.features())
            .chain(means.iter().map(Vec::as_slice))
            .collect();
        if let Some(v) = columns.iter().find(|v| v.len() != g) {
            return Err(EvalError::Data(format!(
                "feature vectors of length {} and {g} mixed",
                v.len()
            )));
        }
        let vectors = DMatrix::from_fn(g, 2 * n, |r, c| columns[c][r]);
        // The crate's product: in WebAssembly its f64x2 kernel, not matrixmultiply's scalar one.
        let xs = Strided::of(&vectors);
        let k = matmul(xs.t(), xs);
        let compact = metrics
            .compact()
            .filter(|(index, _)| index.iter().all(|&i| i < g));
        let x = match &compact {
            Some((index, _)) => DMatrix::from_fn(index.len(), 2 * n, |r, c| vectors[(index[r], c)]),
            None => vectors.clone(),
        };
        let mut loo = LeaveOneOut {
            data,
            metrics,
            compact,
            vectors,
            x,
            k,
            n,
            totals: DMatrix::zeros(0, 0),
        };
        let (people, actions) = (loo.people(), loo.actions());
        let mut totals = DMatrix::zeros(loo.x.nrows(), 2 * (people + actions));
        for roles in [Roles::People, Roles::Actions] {
            let (rows, cells) = loo.shape(roles);
            for repeats in [Repeats::Representative, Repeats::Mean] {
                for t in 0..rows {
                    let mut total = totals.column_mut(loo.total(roles, repeats, t));
                    for c in 0..cells {
                        let j = loo.data_id(roles, t, c, repeats);
                        total += loo.x.column(j);
                    }
                }
            }
        }
        loo.totals = totals;
        Ok(loo)
    }

    fn people(&self) -> usize {
        self.data.people.len()
    }

    fn actions(&self) -> usize {
        self.data.actions.len()
    }

    /// Returns (rows, cells) of a role.
    fn shape(&self, roles: Roles) -> (usize, usize) {
        match roles {
            Roles::People => (self.people(), self.actions()),
            Roles::Actions => (self.actions(), self.people()),
        }
    }

    /// Returns the representative-cycle vector index of (row, cell) in a role.
    fn id(&self, roles: Roles, row: usize, cell: usize) -> usize {
        match roles {
            Roles::People => row * self.actions() + cell,
            Roles::Actions => cell * self.actions() + row,
        }
    }

    /// Returns the vector index used as data under `repeats` (mean cycles are stored after).
    fn data_id(&self, roles: Roles, row: usize, cell: usize, repeats: Repeats) -> usize {
        self.id(roles, row, cell) + if repeats == Repeats::Mean { self.n } else { 0 }
    }

    /// Returns the column of [`LeaveOneOut::totals`] holding row `t`'s total under `repeats`.
    fn total(&self, roles: Roles, repeats: Repeats, t: usize) -> usize {
        let half = usize::from(repeats == Repeats::Mean) * (self.people() + self.actions());
        match roles {
            Roles::People => half + t,
            Roles::Actions => half + self.people() + t,
        }
    }

    /// Returns the training rows' data vectors when row `r` is held out: `ids[t][c]`.
    fn train_ids(&self, roles: Roles, r: usize, repeats: Repeats) -> Vec<Vec<usize>> {
        let (rows, cells) = self.shape(roles);
        (0..rows)
            .filter(|&t| t != r)
            .map(|t| {
                (0..cells)
                    .map(|c| self.data_id(roles, t, c, repeats))
                    .collect()
            })
            .collect()
    }

    /// Returns the metrics on the features of `x` and the synthesized motions.
    fn metric_set(&self) -> &dyn Metrics {
        self.compact
            .as_ref()
            .map_or(self.metrics, |(_, m)| m.as_ref())
    }

    /// Returns vector `j` on the features of `x`.
    fn column(&self, j: usize) -> &[f64] {
        let g = self.x.nrows();
        &self.x.as_slice()[j * g..(j + 1) * g]
    }

    /// Returns the motion of a coefficient vector on the features of `x`.
    fn motion(&self, coef: &[f64]) -> Vec<f64> {
        let terms: Vec<(&[f64], f64)> = coef
            .iter()
            .enumerate()
            .filter(|(_, c)| **c != 0.0)
            .map(|(j, &c)| (self.column(j), c))
            .collect();
        combine(&terms, self.x.nrows())
    }

    /// Returns the squared distances of every vector of `vs` (all features) to every real
    /// recording (representative cycle), `‖v‖² − 2 vᵀx_q + ‖x_q‖²`, from one product.
    fn distances(&self, vs: &[&[f64]]) -> Vec<Vec<f64>> {
        let (g, n) = (self.data.feature_len, self.n);
        let v = DMatrix::from_fn(g, vs.len(), |i, c| vs[c][i]);
        let xr = Strided::col_major(&self.vectors.as_slice()[..g * n], g, n);
        let xv = matmul(xr.t(), Strided::of(&v));
        vs.iter()
            .enumerate()
            .map(|(c, vec)| {
                let vv: f64 = vec.iter().map(|x| x * x).sum();
                (0..n)
                    .map(|q| vv - 2.0 * xv[(q, c)] + self.k[(q, q)])
                    .collect()
            })
            .collect()
    }

    /// Returns whether `target` is the nearest of all real recordings and of those of its action,
    /// by the squared distances `dist` to every representative cycle.
    fn nearest(&self, dist: impl Fn(usize) -> f64, target: usize) -> (bool, bool) {
        let e = self.actions();
        let argmin = |it: &mut dyn Iterator<Item = usize>| {
            it.map(|q| (q, dist(q)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(q, _)| q)
        };
        let all = argmin(&mut (0..self.n));
        let same = argmin(&mut (0..self.n).filter(|q| q % e == target % e));
        (all == Some(target), same == Some(target))
    }

    /// Returns the scores of one motion against real recording `target`: its `errors` and
    /// whether it is nearest to `target` by `dist`.
    fn scores(&self, errors: [f64; 3], dist: impl Fn(usize) -> f64, target: usize) -> Acc {
        let mut acc = Acc::default();
        acc.add_errors(errors);
        let (all, action) = self.nearest(dist, target);
        acc.nn_all += usize::from(all);
        acc.nn_action += usize::from(action);
        acc
    }

    /// Scores the synthesized motions of cases of held-out row `r`: per case, one score per
    /// target. Each base is built and, when no residual is added, scored once.
    fn score_cases(&self, roles: Roles, r: usize, cases: &[&Case], bases: &Bases) -> Vec<Vec<Acc>> {
        let m = self.k.nrows();
        // mean_O (y_c − base_c) of the cases whose targets take it (its motion built at its first
        // target: see `LeaveOneOut::residual`).
        let mut residuals: Vec<Option<Residual>> = cases
            .iter()
            .map(|case| {
                case.transfers().then(|| {
                    let f = 1.0 / case.observed.len() as f64;
                    let mut coef = vec![0.0; m];
                    for &(cell, y) in &case.observed {
                        coef[y] += f;
                        if let Some(b) = case.bases[cell] {
                            for (a, x) in coef.iter_mut().zip(&bases.coefs[b].1) {
                                *a -= f * x;
                            }
                        }
                    }
                    let (kc, cc) = self.gram_terms(&coef);
                    Residual {
                        coef,
                        motion: None,
                        kc,
                        cc,
                    }
                })
            })
            .collect();
        // The targets of each base.
        let mut as_target: Vec<Vec<(usize, usize)>> = vec![Vec::new(); bases.coefs.len()];
        for (c, case) in cases.iter().enumerate() {
            for (t, &(cell, _)) in case.targets.iter().enumerate() {
                if let Some(b) = case.bases[cell] {
                    as_target[b].push((c, t));
                }
            }
        }
        let mut out: Vec<Vec<Acc>> = cases
            .iter()
            .map(|c| vec![Acc::default(); c.targets.len()])
            .collect();
        let metrics = self.metric_set();
        for (b, users) in as_target.iter().enumerate().filter(|(_, u)| !u.is_empty()) {
            let (cell, coef) = &bases.coefs[b];
            let base = self.motion(coef);
            let target = self.id(roles, r, *cell);
            let truth = self.column(target);
            // ‖X(b + λ rc) − x_q‖² = bᵀKb + 2λ bᵀK rc + λ² rcᵀK rc − 2(Kb + λ K rc)_q + K_qq.
            let (kb, bb) = self.gram_terms(coef);
            let mut alone = None;
            for &(c, t) in users {
                let lambda = cases[c].targets[t].1;
                out[c][t] = match &mut residuals[c] {
                    Some(res) if lambda != 0.0 => {
                        let motion = match &res.motion {
                            Some(v) => v,
                            None => res
                                .motion
                                .insert(self.residual(roles, r, cases[c], &res.coef, &base)),
                        };
                        let errors = metrics.errors_of_sum(&base, lambda, motion, truth);
                        let br: f64 = coef.iter().zip(&res.kc).map(|(x, k)| x * k).sum();
                        let cc = bb + 2.0 * lambda * br + lambda * lambda * res.cc;
                        let dist =
                            |q: usize| cc - 2.0 * (kb[q] + lambda * res.kc[q]) + self.k[(q, q)];
                        self.scores(errors, dist, target)
                    }
                    _ => alone
                        .get_or_insert_with(|| {
                            let dist = |q: usize| bb - 2.0 * kb[q] + self.k[(q, q)];
                            self.scores(metrics.errors(&base, truth), dist, target)
                        })
                        .clone(),
                };
            }
        }
        out
    }

    /// Returns the motion of the residual (coefficients `coef`) of a case of held-out row `r`,
    /// `base` being the motion of a target's base. With one target cell `e` and row weights `w`
    /// (every base `Σ_t w_t x_{t,c}`), and `S_t` the total of row `t` over its cells,
    /// `|O| · mean_O (y_c − base_c) = (S_r − y_e) − Σ_t w_t S_t + base_e`: a term per training row
    /// rather than one per row and observed cell.
    fn residual(
        &self,
        roles: Roles,
        r: usize,
        case: &Case,
        coef: &[f64],
        base: &[f64],
    ) -> Vec<f64> {
        let (Some(w), [(e, _)]) = (&case.weights, case.targets.as_slice()) else {
            return self.motion(coef);
        };
        let f = 1.0 / case.observed.len() as f64;
        let total = |t: usize| {
            let g = self.totals.nrows();
            let j = self.total(roles, case.repeats, t);
            &self.totals.as_slice()[j * g..(j + 1) * g]
        };
        let training = (0..self.shape(roles).0).filter(|&t| t != r);
        let mut terms: Vec<(&[f64], f64)> =
            training.zip(w).map(|(t, w)| (total(t), -f * w)).collect();
        terms.push((total(r), f));
        terms.push((self.column(self.data_id(roles, r, *e, case.repeats)), -f));
        terms.push((base, f));
        combine(&terms, self.x.nrows())
    }

    /// Returns `K c` and `cᵀ K c` of a coefficient vector (over its non-zero entries).
    fn gram_terms(&self, coef: &[f64]) -> (Vec<f64>, f64) {
        let m = self.k.nrows();
        let mut kc = vec![0.0; m];
        for (j, &c) in coef.iter().enumerate().filter(|(_, c)| **c != 0.0) {
            let col = &self.k.as_slice()[j * m..(j + 1) * m];
            kc.iter_mut().zip(col).for_each(|(s, kq)| *s += c * kq);
        }
        let cc = coef.iter().zip(&kc).map(|(c, k)| c * k).sum();
        (kc, cc)
    }

    /// Evaluates estimators in one role, both observation schemes, on the held-out rows `keep`
    /// accepts; returns each such row's sums per variant.
    ///
    /// Each estimate (an estimator under any mirror prior, on its data) is synthesized and scored
    /// once per case; a variant adds up its estimate's scores, a mirrored one the scores of the
    /// mirror estimates for the targets its prior replaces (see [`Estimator::Mirrored`]).
    fn run(
        &self,
        roles: Roles,
        variants: &[Variant],
        keep: impl Fn(usize) -> bool,
    ) -> Result<Vec<RowSums>, EvalError> {
        if variants.iter().any(|v| v.repeats == Repeats::Mode) {
            return Err(EvalError::Data(
                "the repetition mode is not part of the leave-one-out table (use mean cycles)"
                    .into(),
            ));
        }
        let (rows, cells) = self.shape(roles);
        if !(0..rows).any(&keep) {
            return Ok(Vec::new());
        }
        let mut estimates: Vec<(&Estimator, Repeats)> = Vec::new();
        let of: Vec<usize> = variants
            .iter()
            .map(|v| {
                let key = (v.estimator.base(), v.repeats);
                estimates.iter().position(|e| *e == key).unwrap_or_else(|| {
                    estimates.push(key);
                    estimates.len() - 1
                })
            })
            .collect();
        let mirrored: Vec<bool> = variants
            .iter()
            .map(|v| roles == Roles::People && matches!(v.estimator, Estimator::Mirrored(_)))
            .collect();
        let mirror = self.mirror_scores(variants, &mirrored)?;
        let partners = mirror_partners(&self.data.actions);
        let mut pairs = PairFolds::default();
        let mut out = Vec::new();
        for r in (0..rows).filter(|&r| keep(r)) {
            let (mut folds, mut bases) = (Folds::default(), Bases::default());
            // (estimate, scheme, observed cells, case) of every case of every estimate.
            let mut cases = Vec::new();
            for (e, &(estimator, repeats)) in estimates.iter().enumerate() {
                if matches!(Tuning::of(estimator, rows - 1), Tuning::Unavailable(_)) {
                    continue;
                }
                for (scheme, observe) in [Observe::One, Observe::AllButOne].into_iter().enumerate()
                {
                    for (obs, targets) in observe.sets(cells) {
                        let work = (&mut folds, &mut pairs, &mut bases);
                        let case =
                            self.synthesize(roles, r, estimator, repeats, &obs, &targets, work)?;
                        cases.push((e, scheme, obs, case));
                    }
                }
            }
            let all: Vec<&Case> = cases.iter().map(|c| &c.3).collect();
            let scores = self.score_cases(roles, r, &all, &bases);
            let mut sums = vec![[Acc::default(), Acc::default()]; variants.len()];
            for ((e, scheme, obs, case), scores) in cases.iter().zip(&scores) {
                let repeats = estimates[*e].1;
                for (v, sum) in sums.iter_mut().enumerate().filter(|(v, _)| of[*v] == *e) {
                    for (&(cell, _), score) in case.targets.iter().zip(scores) {
                        // People sections only: the cells are actions.
                        let seen = mirrored[v] && partners[cell].is_some_and(|p| obs.contains(&p));
                        let id = self.data_id(roles, r, cell, repeats);
                        let replaced = if seen { mirror[id].as_ref() } else { None };
                        sum[*scheme].add(replaced.unwrap_or(score));
                    }
                }
            }
            out.push(RowSums {
                roles,
                row: r,
                sums,
            });
        }
        Ok(out)
    }

    /// Returns, by vector index (representative cycles, then mean cycles), the scores of the
    /// mirror estimate ([`mirror_estimates`]) made from that vector's clip data, against the
    /// real recording it stands for; computed for the data of the `mirrored` variants only.
    fn mirror_scores(
        &self,
        variants: &[Variant],
        mirrored: &[bool],
    ) -> Result<Vec<Option<Acc>>, EvalError> {
        let mut out = vec![None; 2 * self.n];
        if !mirrored.contains(&true) {
            return Ok(out);
        }
        let Some(layout) = self.metrics.layout() else {
            return Err(EvalError::Data(
                "the mirror prior needs the feature layout (metrics without one were given)".into(),
            ));
        };
        let (g, n) = (self.data.feature_len, self.n);
        for half in [Repeats::Representative, Repeats::Mean] {
            if !variants
                .iter()
                .zip(mirrored)
                .any(|(v, m)| *m && v.repeats == half)
            {
                continue;
            }
            let at = if half == Repeats::Mean { n } else { 0 };
            let estimates = mirror_estimates(self.data, layout, |i| {
                self.vectors.as_slice()[(at + i) * g..(at + i + 1) * g].to_vec()
            })?;
            let found: Vec<(usize, &[f64])> = estimates
                .iter()
                .enumerate()
                .filter_map(|(i, e)| Some((i, e.as_deref()?)))
                .collect();
            let vs: Vec<&[f64]> = found.iter().map(|(_, v)| *v).collect();
            for ((target, v), dist) in found.iter().zip(self.distances(&vs)) {
                let compact: Vec<f64> = match &self.compact {
                    Some((index, _)) => index.iter().map(|&i| v[i]).collect(),
                    None => v.to_vec(),
                };
                let errors = self.metric_set().errors(&compact, self.column(*target));
                out[at + target] = Some(self.scores(errors, |q| dist[q], *target));
            }
        }
        Ok(out)
    }

    /// Synthesizes the targets of one case of held-out row `r` with an estimator on `repeats`,
    /// keeping its bases in `work.1`.
    #[allow(clippy::too_many_arguments)]
    fn synthesize(
        &self,
        roles: Roles,
        r: usize,
        estimator: &Estimator,
        repeats: Repeats,
        obs: &[usize],
        targets: &[usize],
        work: (&mut Folds, &mut PairFolds, &mut Bases),
    ) -> Result<Case, EvalError> {
        let (folds, pairs, bases) = work;
        let cells = self.shape(roles).1;
        let observed: Vec<(usize, usize)> = obs
            .iter()
            .map(|&c| (c, self.data_id(roles, r, c, repeats)))
            .collect();
        let mut case = Case {
            bases: vec![None; cells],
            repeats,
            observed,
            targets: Vec::new(),
            weights: None,
        };
        match estimator {
            Estimator::Model(options) => {
                let fopts = FoldOptions::from_model(options, roles == Roles::People);
                let held = folds.get(self, roles, r, repeats, fopts)?;
                let training = self.shape(roles).0 - 1;
                let selection = if needs_selection(options) && training >= 2 {
                    let inner = match held.inner.take() {
                        Some(inner) => inner,
                        None => pairs.inner(self, roles, r, repeats, fopts)?,
                    };
                    let s = inner.select(&self.k, obs, options.ridge, options.transfer);
                    held.inner = Some(inner);
                    s?
                } else {
                    fixed_selection(options, cells)
                };
                let fold = &held.fold;
                let queries: Vec<Query> = case
                    .observed
                    .iter()
                    .map(|&(c, y)| fold.query(&self.k, y, c))
                    .collect::<Result<_, _>>()?;
                let queries: Vec<&Query> = queries.iter().collect();
                let sol = fold.solve(&queries, selection.rho)?;
                let lambda = |e: usize| selection.lambda.get(e).copied().unwrap_or(0.0);
                case.targets = targets.iter().map(|&e| (e, lambda(e))).collect();
                case.weights = fold.row_weights(&sol)?;
                for e in case.needs_bases() {
                    case.bases[e] = Some(bases.add(e, fold.base_coefficients(&sol, e)?));
                }
            }
            Estimator::KernelTransfer => {
                let rows = KernelRows::new(self.train_ids(roles, r, repeats), self.k.nrows())?;
                let s = match Tuning::of(estimator, self.shape(roles).0 - 1) {
                    Tuning::Inner => rows.select(&self.k, obs)?,
                    _ => KernelSelection {
                        scale: DEFAULT_KERNEL_SCALE,
                        ridge: DEFAULT_KERNEL_RIDGE,
                        lambda: (0..cells)
                            .map(|e| {
                                if obs.contains(&e) {
                                    0.0
                                } else {
                                    DEFAULT_TRANSFER
                                }
                            })
                            .collect(),
                    },
                };
                let fit = rows.fit(&self.k, &case.observed, s.scale, s.ridge)?;
                case.targets = targets.iter().map(|&e| (e, s.lambda[e])).collect();
                case.weights = Some(fit.weights);
                for (e, coef) in fit.base.into_iter().enumerate() {
                    case.bases[e] = Some(bases.add(e, coef));
                }
            }
            Estimator::Mirrored(inner) => {
                let work = (folds, pairs, bases);
                return self.synthesize(roles, r, inner, repeats, obs, targets, work);
            }
            Estimator::Nearest => {
                let ids = self.train_ids(roles, r, repeats);
                // The training row whose observed vectors are nearest, by ‖x − y‖² from K.
                let d = |row: &Vec<usize>| -> f64 {
                    let k = &self.k;
                    let at =
                        |c: usize, y: usize| k[(row[c], row[c])] - 2.0 * k[(row[c], y)] + k[(y, y)];
                    case.observed.iter().map(|&(c, y)| at(c, y)).sum()
                };
                let nearest = ids.iter().min_by(|a, b| d(a).total_cmp(&d(b)));
                case.targets = targets.iter().map(|&e| (e, 0.0)).collect();
                for &e in targets {
                    if let Some(row) = nearest {
                        let j = row[e];
                        let mut coef = vec![0.0; 2 * self.n];
                        coef[j] = 1.0;
                        case.bases[e] = Some(bases.shared(Shared::Recording(j), e, || coef));
                    }
                }
            }
            Estimator::Mean | Estimator::Additive => {
                let lambda = if *estimator == Estimator::Additive {
                    1.0
                } else {
                    0.0
                };
                case.targets = targets.iter().map(|&e| (e, lambda)).collect();
                let rows = self.shape(roles).0 - 1;
                case.weights = Some(vec![1.0 / rows as f64; rows]);
                for e in case.needs_bases() {
                    let mean = || self.training_mean(roles, r, repeats, e);
                    case.bases[e] = Some(bases.shared(Shared::Mean(repeats, e), e, mean));
                }
            }
        }
        Ok(case)
    }

    /// Returns the mean of cell `e` over the training rows of held-out row `r` as coefficients.
    fn training_mean(&self, roles: Roles, r: usize, repeats: Repeats, e: usize) -> Vec<f64> {
        let ids = self.train_ids(roles, r, repeats);
        let mut coef = vec![0.0; 2 * self.n];
        for row in &ids {
            coef[row[e]] += 1.0 / ids.len() as f64;
        }
        coef
    }

    /// Computes the noise-floor rows: every pair of takes of a cell (per action and take pair),
    /// other cycles of the same clip, and the distance between different people doing the same
    /// action (context).
    pub fn noise_rows(&self) -> Vec<Row> {
        let section = SECTIONS[4];
        let e = self.actions();
        let g = self.data.feature_len;
        // Every take of every cell: the grid's clip first, then the other takes.
        let mut takes: Vec<Vec<&Clip>> = self.data.clips.iter().map(|c| vec![c]).collect();
        for (p, a, clip) in &self.data.second_takes {
            if *p < self.people() && *a < e && clip.features().len() == g {
                takes[p * e + a].push(clip);
            }
        }
        let mut repeats: Vec<Repeat> = Vec::new();
        for (target, cell) in takes.iter().enumerate() {
            for (j, later) in cell.iter().enumerate() {
                for (i, earlier) in cell.iter().enumerate().take(j) {
                    let name = format!(
                        "{} take {} vs take {}",
                        self.data.actions[target % e],
                        take_name(&later.take, j),
                        take_name(&earlier.take, i)
                    );
                    repeats.push((target, later.features(), earlier.features(), Some(name)));
                }
            }
        }
        for (target, clip) in self.data.clips.iter().enumerate() {
            for (k, v) in clip.cycles.iter().enumerate() {
                if k != clip.representative && v.len() == g {
                    repeats.push((target, v, clip.features(), None));
                }
            }
        }
        let vs: Vec<&[f64]> = repeats.iter().map(|r| r.1).collect();
        // Take-pair rows in order of first appearance (action-major as the grid is person-major
        // and sorted below).
        let mut pairs: Vec<(usize, String, Acc)> = Vec::new();
        let mut cycles = Acc::default();
        for ((target, vec, truth, pair), dist) in repeats.iter().zip(self.distances(&vs)) {
            let one = self.scores(self.metrics.errors(vec, truth), |q| dist[q], *target);
            match pair {
                Some(name) => match pairs.iter_mut().find(|(_, n, _)| n == name) {
                    Some((_, _, acc)) => acc.add(&one),
                    None => pairs.push((target % e, name.clone(), one)),
                },
                None => cycles.add(&one),
            }
        }
        pairs.sort_by_key(|(a, _, _)| *a);
        let mut rows = Vec::new();
        for (_, name, acc) in &pairs {
            rows.push(acc.row(
                section,
                name,
                "another real take of the same person and action",
            ));
        }
        if cycles.cases > 0 {
            rows.push(cycles.row(
                section,
                "another cycle of the same clip",
                "every non-representative cycle vs the representative",
            ));
        }
        let mut context = Acc::default();
        let metrics = self.metric_set();
        let people = self.people();
        for a in 0..e {
            for p in 0..people {
                for q in (0..people).filter(|&q| q != p) {
                    let (x, y) = (self.column(p * e + a), self.column(q * e + a));
                    context.add_errors(metrics.errors(x, y));
                }
            }
        }
        let mut row = context.row(
            section,
            "a different person, same action",
            "context: no model at all",
        );
        row.nn_all_pct = None;
        row.nn_action_pct = None;
        rows.push(row);
        if let Ok(acc) = self.oracle() {
            rows.push(acc.row(
                section,
                "oracle: best signature",
                "bound, sees the truth: centred signature fitted to all of the person's actions",
            ));
        }
        rows
    }

    /// Scores the best signature the centred full-rank model can give a held-out person: fitted to
    /// all of their real actions at once (eq. 8 with every action observed, the truth included).
    /// It bounds what any signature solve can reach; it is not a method.
    fn oracle(&self) -> Result<Acc, EvalError> {
        let centred = Estimator::Model(Method::Centred.options());
        let (rows, cells) = self.shape(Roles::People);
        let all: Vec<usize> = (0..cells).collect();
        let mut acc = Acc::default();
        for r in 0..rows {
            let (mut folds, mut bases) = (Folds::default(), Bases::default());
            let work = (&mut folds, &mut PairFolds::default(), &mut bases);
            let repeats = Repeats::Representative;
            let case = self.synthesize(Roles::People, r, &centred, repeats, &all, &all, work)?;
            for one in self
                .score_cases(Roles::People, r, &[&case], &bases)
                .concat()
            {
                acc.add(&one);
            }
        }
        Ok(acc)
    }

    /// Computes the model and baseline rows of the four leave-one-out sections for `variants`.
    pub fn rows(&self, variants: &[Variant]) -> Result<Vec<Row>, EvalError> {
        let part = self.part_without_noise(variants, 0, 1)?;
        Ok(TablePart::merge_rows(&[part], variants)?.0)
    }

    /// Computes part `index` of `count` of the table of `variants` ([`LeaveOneOut::table`]): the
    /// sums of the held-out rows it owns (of both roles, taken in turn: people's rows first), and
    /// the noise floors in the last part. [`TablePart::merge`] adds the parts up into the table
    /// one part of everything gives, so parts can run on separate threads.
    pub fn part(
        &self,
        variants: &[Variant],
        index: usize,
        count: usize,
    ) -> Result<TablePart, EvalError> {
        let mut part = self.part_without_noise(variants, index, count)?;
        if index + 1 == count {
            part.noise = Some(self.noise_rows());
        }
        Ok(part)
    }

    fn part_without_noise(
        &self,
        variants: &[Variant],
        index: usize,
        count: usize,
    ) -> Result<TablePart, EvalError> {
        if index >= count {
            return Err(EvalError::Data(format!(
                "part {index} of {count}: parts are numbered 0 to {}",
                count.saturating_sub(1)
            )));
        }
        let mut rows = Vec::new();
        let mut first = 0;
        for roles in [Roles::People, Roles::Actions] {
            let owned = |r: usize| TablePart::owner(first + r, count) == index;
            rows.extend(self.run(roles, variants, owned)?);
            first += self.shape(roles).0;
        }
        Ok(TablePart {
            index,
            count,
            people: self.data.people.clone(),
            actions: self.data.actions.clone(),
            feature_len: self.data.feature_len,
            variants: variants.iter().map(|v| v.name.clone()).collect(),
            rows,
            noise: None,
        })
    }

    /// Computes the whole table: the rows of `variants` in every section, then the noise floors.
    pub fn table(&self, variants: &[Variant]) -> Result<Table, EvalError> {
        TablePart::merge(&[self.part(variants, 0, 1)?], variants)
    }
}
