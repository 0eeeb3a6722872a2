//! The leave-one-out engine: every variant and baseline of the table, on one shared Gram matrix.
//!
//! All real vectors (each clip's representative cycle, then each clip's mean cycle) are stacked
//! once and their Gram matrix `K` computed once. A synthesized motion is a linear combination of
//! them (a coefficient vector), so fitting, inner hyper-parameter selection and nearest-neighbour
//! classification run on `K` alone; only the MPJPE / velocity / duration errors need the motion
//! itself, built on the features the errors read. Every synthesis of a case is a target's base
//! plus `λ ×` a residual that the case's targets share; a held-out row's motions are built
//! together, by a few products of the vectors with their coefficients.

use nalgebra::DMatrix;

use crate::model::gram::{needs_selection, Fold, FoldOptions, InnerFolds, Query, Selection};
use crate::model::{Method, ModelOptions, Repeats, Ridge, Transfer};
use crate::tensor::kernels::{matmul, Strided};

use super::kernel::KernelRows;
use super::mirror::{mirror_estimates, mirror_partners};
use super::parts::TablePart;
use super::sums::{Acc, Roles, RowSums};
use super::table::{Row, Table, SECTIONS};
use super::variants::{Estimator, Variant};
use super::{EvalData, EvalError, Metrics};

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

/// The synthesized motions of one case, as coefficients over the stacked vectors. Target `e` is
/// `base_e + λ_e · mean_O (y_c − base_c)`: its base plus a share of what the bases miss on the
/// observed cells `c` (their vectors `y_c`), the same residual for every target.
struct Case {
    /// Per cell, the estimator's base for it (empty for the cells it needs no base of: the
    /// observed cells when no target takes the residual).
    bases: Vec<Vec<f64>>,
    /// The observed cells, with their vectors.
    observed: Vec<(usize, usize)>,
    /// The target cells, with their residual weights `λ`.
    targets: Vec<(usize, f64)>,
}

impl Case {
    /// Returns whether a target takes the residual.
    fn transfers(&self) -> bool {
        self.targets.iter().any(|&(_, l)| l != 0.0)
    }
}

/// Evenly spaced columns of the stacked vectors: `count` of them from `first`, `step` apart. The
/// vectors of one cell of one half of the stack are such columns, so are a half and the stack.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Span {
    first: usize,
    count: usize,
    step: usize,
}

impl Span {
    /// Returns the column indices.
    fn columns(self) -> impl Iterator<Item = usize> {
        (0..self.count).map(move |i| self.first + i * self.step)
    }

    /// Returns whether column `j` is one of these.
    fn holds(self, j: usize) -> bool {
        j >= self.first
            && (j - self.first) % self.step == 0
            && (j - self.first) / self.step < self.count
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

/// Returns the fixed hyper-parameters of options that select nothing by inner leave-one-out.
fn fixed_selection(options: &ModelOptions, cells: usize) -> Selection {
    Selection {
        rho: match options.ridge {
            Ridge::Fixed(v) => v,
            _ => 0.0,
        },
        lambda: vec![
            match options.transfer {
                Transfer::Fixed(l) => l,
                _ => 0.0,
            };
            cells
        ],
    }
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
}

impl<'a> LeaveOneOut<'a> {
    /// Prepares the evaluation: stacks the vectors and computes their Gram matrix once.
    pub fn new(data: &'a EvalData, metrics: &'a dyn Metrics) -> Result<LeaveOneOut<'a>, EvalError> {
        let n = data.clips.len();
        if n != data.people.len() * data.actions.len() || data.people.len() < 3 {
            return Err(EvalError::Data(format!(
                "need a full grid of at least 3 people: {} clips for {} people × {} actions",
                n,
                data.people.len(),
                data.actions.len()
            )));
        }
        let g = data.feature_len;
        let means: Vec<Vec<f64>> = data.clips.iter().map(|c| c.mean()).collect();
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
        Ok(LeaveOneOut {
            data,
            metrics,
            compact,
            vectors,
            x,
            k,
            n,
        })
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

    /// Returns the narrowest span that holds every non-zero coefficient of a base of `cell`: the
    /// cell's vectors in one half of the stack (a base at full cell rank), one half, or all.
    fn span(&self, roles: Roles, cell: usize, coef: &[f64]) -> Span {
        let (rows, n) = (self.shape(roles).0, self.n);
        let nonzero = || {
            coef.iter()
                .enumerate()
                .filter(|(_, c)| **c != 0.0)
                .map(|(j, _)| j)
        };
        let half = nonzero().next().map_or(0, |j| j / n) * n;
        let of_cell = match roles {
            Roles::People => Span {
                first: half + cell,
                count: rows,
                step: self.actions(),
            },
            Roles::Actions => Span {
                first: half + cell * self.actions(),
                count: rows,
                step: 1,
            },
        };
        let of_half = Span {
            first: half,
            count: n,
            step: 1,
        };
        [of_cell, of_half]
            .into_iter()
            .find(|s| nonzero().all(|j| s.holds(j)))
            .unwrap_or(Span {
                first: 0,
                count: 2 * n,
                step: 1,
            })
    }

    /// Returns the columns of a span of `x` as a matrix view (no copy).
    fn view(&self, span: Span) -> Strided<'_> {
        let g = self.x.nrows();
        let data = &self.x.as_slice()[span.first * g..];
        Strided::col_major(data, span.step * g, span.count).rows_range(0, g)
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

    /// Builds the motions of the bases `members` (`(case, cell)`) of `cases` and hands each to
    /// `f` with its index in `members`: one product per span of the stack the bases combine
    /// (mostly a cell's vectors: see [`LeaveOneOut::span`]).
    fn motions(
        &self,
        roles: Roles,
        cases: &[&Case],
        members: &[(usize, usize)],
        mut f: impl FnMut(usize, &[f64]),
    ) {
        let mut groups: Vec<(Span, Vec<usize>)> = Vec::new();
        for (k, &(c, cell)) in members.iter().enumerate() {
            let span = self.span(roles, cell, &cases[c].bases[cell]);
            match groups.iter_mut().find(|(s, _)| *s == span) {
                Some((_, group)) => group.push(k),
                None => groups.push((span, vec![k])),
            }
        }
        let g = self.x.nrows();
        for (span, group) in groups {
            let ids: Vec<usize> = span.columns().collect();
            let coefs = DMatrix::from_fn(ids.len(), group.len(), |i, k| {
                let (c, cell) = members[group[k]];
                cases[c].bases[cell][ids[i]]
            });
            let motions = matmul(self.view(span), Strided::of(&coefs));
            for (k, v) in group.iter().zip(motions.as_slice().chunks_exact(g)) {
                f(*k, v);
            }
        }
    }

    /// Scores the synthesized motions of cases of held-out row `r`: per case, one score per
    /// target.
    fn score_cases(&self, roles: Roles, r: usize, cases: &[&Case]) -> Vec<Vec<Acc>> {
        // mean_O (y_c − base_c) of the cases whose targets take it, as coefficients and motions.
        let mut residuals: Vec<Option<(Vec<f64>, Vec<f64>)>> = cases
            .iter()
            .map(|case| {
                case.transfers().then(|| {
                    let f = 1.0 / case.observed.len() as f64;
                    let mut coef = vec![0.0; 2 * self.n];
                    let mut v = vec![0.0; self.x.nrows()];
                    for &(cell, y) in &case.observed {
                        coef[y] += f;
                        for (a, b) in coef.iter_mut().zip(&case.bases[cell]) {
                            *a -= f * b;
                        }
                        for (a, x) in v.iter_mut().zip(self.column(y)) {
                            *a += f * x;
                        }
                    }
                    (coef, v)
                })
            })
            .collect();
        let observed: Vec<(usize, usize)> = (0..cases.len())
            .filter(|&c| residuals[c].is_some())
            .flat_map(|c| cases[c].observed.iter().map(move |&(cell, _)| (c, cell)))
            .collect();
        self.motions(roles, cases, &observed, |k, base| {
            let c = observed[k].0;
            if let Some((_, v)) = &mut residuals[c] {
                let f = 1.0 / cases[c].observed.len() as f64;
                v.iter_mut().zip(base).for_each(|(a, b)| *a -= f * b);
            }
        });
        let mut out: Vec<Vec<Acc>> = cases
            .iter()
            .map(|c| vec![Acc::default(); c.targets.len()])
            .collect();
        let targets: Vec<(usize, usize, usize)> = cases
            .iter()
            .enumerate()
            .flat_map(|(c, case)| {
                let all = case.targets.iter().enumerate();
                all.map(move |(t, &(cell, _))| (c, cell, t))
            })
            .collect();
        let members: Vec<(usize, usize)> = targets.iter().map(|&(c, cell, _)| (c, cell)).collect();
        let metrics = self.metric_set();
        self.motions(roles, cases, &members, |k, base| {
            let (c, cell, t) = targets[k];
            let lambda = cases[c].targets[t].1;
            let target = self.id(roles, r, cell);
            let truth = self.column(target);
            let mut coef = cases[c].bases[cell].clone();
            let errors = match &residuals[c] {
                Some((rc, rv)) if lambda != 0.0 => {
                    for (a, x) in coef.iter_mut().zip(rc) {
                        *a += lambda * x;
                    }
                    metrics.errors_of_sum(base, lambda, rv, truth)
                }
                _ => metrics.errors(base, truth),
            };
            out[c][t] = self.score(&coef, errors, target);
        });
        out
    }

    /// Returns the scores of a synthesized motion with coefficients `coef` and `errors` against
    /// real recording `target`.
    fn score(&self, coef: &[f64], errors: [f64; 3], target: usize) -> Acc {
        // ‖Xc − x_q‖² = cᵀKc − 2(Kc)_q + K_qq over the non-zero coefficients.
        let m = self.k.nrows();
        let mut kc = vec![0.0; m];
        for (j, &c) in coef.iter().enumerate().filter(|(_, c)| **c != 0.0) {
            let col = &self.k.as_slice()[j * m..(j + 1) * m];
            kc.iter_mut().zip(col).for_each(|(s, kq)| *s += c * kq);
        }
        let cc: f64 = coef.iter().zip(&kc).map(|(c, k)| c * k).sum();
        self.scores(errors, |q| cc - 2.0 * kc[q] + self.k[(q, q)], target)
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
        let mut out = Vec::new();
        for r in (0..rows).filter(|&r| keep(r)) {
            let mut folds = Folds::default();
            // (estimate, scheme, observed cells, case) of every case of every estimate.
            let mut cases = Vec::new();
            for (e, &(estimator, repeats)) in estimates.iter().enumerate() {
                for (scheme, observe) in [Observe::One, Observe::AllButOne].into_iter().enumerate()
                {
                    for (obs, targets) in observe.sets(cells) {
                        let case = self
                            .synthesize(roles, r, estimator, repeats, &obs, &targets, &mut folds)?;
                        cases.push((e, scheme, obs, case));
                    }
                }
            }
            let all: Vec<&Case> = cases.iter().map(|c| &c.3).collect();
            let scores = self.score_cases(roles, r, &all);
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

    /// Synthesizes the targets of one case of held-out row `r` with an estimator on `repeats`.
    #[allow(clippy::too_many_arguments)]
    fn synthesize(
        &self,
        roles: Roles,
        r: usize,
        estimator: &Estimator,
        repeats: Repeats,
        obs: &[usize],
        targets: &[usize],
        folds: &mut Folds,
    ) -> Result<Case, EvalError> {
        match estimator {
            Estimator::Model(options) => {
                let cells = self.shape(roles).1;
                let fopts = FoldOptions::from_model(options, roles == Roles::People);
                let held = folds.get(self, roles, r, repeats, fopts)?;
                let selection = if needs_selection(options) {
                    let inner = match held.inner.take() {
                        Some(inner) => inner,
                        None => InnerFolds::new(&self.k, &held.fold.ids, fopts)?,
                    };
                    let s = inner.select(&self.k, obs, options.ridge, options.transfer);
                    held.inner = Some(inner);
                    s?
                } else {
                    fixed_selection(options, cells)
                };
                self.model_case(&held.fold, roles, r, repeats, obs, targets, &selection)
            }
            Estimator::KernelTransfer => {
                let rows = KernelRows::new(self.train_ids(roles, r, repeats), self.k.nrows())?;
                let s = rows.select(&self.k, obs)?;
                let observed: Vec<(usize, usize)> = obs
                    .iter()
                    .map(|&c| (c, self.data_id(roles, r, c, repeats)))
                    .collect();
                let fit = rows.fit(&self.k, &observed, s.scale, s.ridge)?;
                let targets = targets.iter().map(|&e| (e, s.lambda[e])).collect();
                Ok(Case {
                    bases: fit.base,
                    observed,
                    targets,
                })
            }
            Estimator::Mirrored(inner) => {
                self.synthesize(roles, r, inner, repeats, obs, targets, folds)
            }
            baseline => Ok(self.baseline_case(roles, r, baseline, repeats, obs, targets)),
        }
    }

    /// Synthesizes the targets of one case with a model fold and chosen hyper-parameters from
    /// the observed vectors of held-out row `r`.
    #[allow(clippy::too_many_arguments)]
    fn model_case(
        &self,
        fold: &Fold,
        roles: Roles,
        r: usize,
        repeats: Repeats,
        obs: &[usize],
        targets: &[usize],
        selection: &Selection,
    ) -> Result<Case, EvalError> {
        let queries: Vec<Query> = obs
            .iter()
            .map(|&c| fold.query(&self.k, self.data_id(roles, r, c, repeats), c))
            .collect::<Result<_, _>>()?;
        let observed: Vec<&Query> = queries.iter().collect();
        let sol = fold.solve(&observed, selection.rho)?;
        let lambda = |e: usize| selection.lambda.get(e).copied().unwrap_or(0.0);
        let mut case = Case {
            bases: vec![Vec::new(); fold.cells()],
            observed: queries.iter().map(|q| (q.cell, q.j)).collect(),
            targets: targets.iter().map(|&e| (e, lambda(e))).collect(),
        };
        // The observed cells' bases make the residual.
        let needed = if case.transfers() {
            [targets, obs].concat()
        } else {
            targets.to_vec()
        };
        for e in needed {
            case.bases[e] = fold.base_coefficients(&sol, e)?;
        }
        Ok(case)
    }

    /// Synthesizes the targets of one case with a baseline.
    fn baseline_case(
        &self,
        roles: Roles,
        r: usize,
        estimator: &Estimator,
        repeats: Repeats,
        obs: &[usize],
        targets: &[usize],
    ) -> Case {
        let ids = self.train_ids(roles, r, repeats);
        let m = 2 * self.n;
        let t = ids.len() as f64;
        let add_mean = |coef: &mut Vec<f64>, c: usize, f: f64| {
            for row in &ids {
                coef[row[c]] += f / t;
            }
        };
        let observed: Vec<usize> = obs
            .iter()
            .map(|&c| self.data_id(roles, r, c, repeats))
            .collect();
        let nearest = (0..ids.len()).min_by(|&a, &b| {
            let d = |row: &Vec<usize>| -> f64 {
                obs.iter()
                    .zip(&observed)
                    .map(|(&c, &y)| {
                        self.k[(row[c], row[c])] - 2.0 * self.k[(row[c], y)] + self.k[(y, y)]
                    })
                    .sum()
            };
            d(&ids[a]).total_cmp(&d(&ids[b]))
        });
        let additive = *estimator == Estimator::Additive;
        let mut bases = vec![Vec::new(); self.shape(roles).1];
        let needed = if additive {
            [targets, obs].concat()
        } else {
            targets.to_vec()
        };
        for e in needed {
            let mut coef = vec![0.0; m];
            match (estimator, nearest) {
                (Estimator::Nearest, Some(row)) => coef[ids[row][e]] = 1.0,
                _ => add_mean(&mut coef, e, 1.0),
            }
            bases[e] = coef;
        }
        Case {
            bases,
            observed: obs.iter().copied().zip(observed).collect(),
            targets: targets
                .iter()
                .map(|&e| (e, if additive { 1.0 } else { 0.0 }))
                .collect(),
        }
    }

    /// Computes the noise-floor rows: second takes, other cycles of the same clip, and the
    /// distance between different people doing the same action (context).
    pub fn noise_rows(&self) -> Vec<Row> {
        let section = SECTIONS[4];
        let e = self.actions();
        let g = self.data.feature_len;
        // Every real repeat: (target clip, vector, second take's action or None for a cycle).
        let mut repeats: Vec<(usize, &[f64], Option<usize>)> = Vec::new();
        for (p, a, clip) in &self.data.second_takes {
            if *p < self.people() && *a < e && clip.features().len() == g {
                repeats.push((p * e + a, clip.features(), Some(*a)));
            }
        }
        for (target, clip) in self.data.clips.iter().enumerate() {
            for (k, v) in clip.cycles.iter().enumerate() {
                if k != clip.representative && v.len() == g {
                    repeats.push((target, v, None));
                }
            }
        }
        let vs: Vec<&[f64]> = repeats.iter().map(|r| r.1).collect();
        let mut by_action: Vec<Acc> = vec![Acc::default(); e];
        let mut cycles = Acc::default();
        for ((target, vec, take), dist) in repeats.iter().zip(self.distances(&vs)) {
            let truth = &self.vectors.as_slice()[target * g..(target + 1) * g];
            let one = self.scores(self.metrics.errors(vec, truth), |q| dist[q], *target);
            match take {
                Some(a) => by_action[*a].add(&one),
                None => cycles.add(&one),
            }
        }
        let mut rows = Vec::new();
        for (a, acc) in by_action.iter().enumerate().filter(|(_, a)| a.cases > 0) {
            rows.push(acc.row(
                section,
                &format!("{} take 2 vs take 1", self.data.actions[a]),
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
        let options = Method::Centred.options();
        let (rows, cells) = self.shape(Roles::People);
        let fopts = FoldOptions::from_model(&options, true);
        let all: Vec<usize> = (0..cells).collect();
        let selection = fixed_selection(&options, cells);
        let mut acc = Acc::default();
        for r in 0..rows {
            let ids = self.train_ids(Roles::People, r, options.repeats);
            let fold = Fold::new(&self.k, ids, fopts)?;
            let roles = Roles::People;
            let case = self.model_case(&fold, roles, r, options.repeats, &all, &all, &selection)?;
            for one in self.score_cases(roles, r, &[&case]).concat() {
                acc.add(&one);
            }
        }
        Ok(acc)
    }

    /// Computes the model and baseline rows of the four leave-one-out sections for `variants`.
    pub fn rows(&self, variants: &[Variant]) -> Result<Vec<Row>, EvalError> {
        let part = self.part_without_noise(variants, 0, 1)?;
        TablePart::merge_rows(&[part], variants)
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
