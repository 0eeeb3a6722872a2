//! The leave-one-out engine: every variant and baseline of the table, on one shared Gram matrix.
//!
//! All real vectors (each clip's representative cycle, then each clip's mean cycle) are stacked
//! once and their Gram matrix `K` computed once. A synthesized motion is a linear combination of
//! them, so fitting, inner hyper-parameter selection and nearest-neighbour classification run on
//! `K` alone; only the MPJPE / velocity / duration errors need the explicit vector, which is built
//! as a sparse combination (the residual shared by every target of a case is built once).

use std::collections::HashMap;

use nalgebra::DMatrix;

use crate::model::gram::{
    inner_ids, needs_selection, ridge_candidates, Fold, FoldOptions, InnerErrors, InnerFolds,
    Query, Selection,
};
use crate::model::kernel::{KernelRows, KernelSelection};
use crate::model::{Method, ModelOptions, Repeats, Ridge, Transfer};
use crate::tensor::kernels::{matmul, Strided};

use super::mirror::{mirror_estimates, mirror_partners};
use super::parts::{RowSums, TablePart};
use super::table::{Row, Table};
use super::{EvalData, EvalError, Metrics};

/// How a row of the table synthesizes a motion.
#[derive(Clone, Debug, PartialEq)]
pub enum Estimator {
    /// Mean of the training rows for the target cell.
    Mean,
    /// Additive offset: target mean + mean over observed cells of (observed − training mean).
    Additive,
    /// The training row whose observed cells are nearest, its target cell copied.
    Nearest,
    /// The signature model with these options.
    Model(ModelOptions),
    /// Kernel transfer ([`crate::model::kernel`]): Gaussian-kernel ridge regression from the observed
    /// cells to the targets plus residual transfer, all chosen by inner leave-one-out. On dataset-1
    /// (mean cycles) its MPJPE is below transfer's in all four sections (1 → 5: 6.30 vs 6.45 cm,
    /// NN-action 23.8 vs 22.9 %), its identity a little lower with several observed actions.
    KernelTransfer,
    /// An estimator with the mirror prior ([`crate::eval::mirror_estimates`]): in the people sections a target
    /// whose mirror-partner action is observed is synthesized as that observation mirrored and
    /// phase-aligned, every other target (and every case of the new-action sections) as the inner
    /// estimator does. Needs [`Metrics::layout`].
    Mirrored(Box<Estimator>),
}

impl Estimator {
    /// Returns the estimator under any mirror prior.
    fn base(&self) -> &Estimator {
        match self {
            Estimator::Mirrored(inner) => inner.base(),
            other => other,
        }
    }
}

/// One row kind of the table.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    /// Short name (`plain`, `baseline: mean`, ...).
    pub name: String,
    /// What it is.
    pub description: String,
    /// The estimator.
    pub estimator: Estimator,
    /// Representative cycles or mean cycles as the training data and the observed input (the truth
    /// is always the representative cycle of the real recording).
    pub repeats: Repeats,
}

impl Variant {
    /// Returns the variant of a named method.
    pub fn method(m: Method) -> Variant {
        let options = m.options();
        Variant {
            name: m.name().to_string(),
            description: m.description().to_string(),
            repeats: options.repeats,
            estimator: Estimator::Model(options),
        }
    }

    /// Returns a baseline on representative cycles.
    pub fn baseline(estimator: Estimator) -> Variant {
        let (name, description) = match &estimator {
            Estimator::Mean => ("baseline: mean", "mean of the training rows for the target"),
            Estimator::Additive => ("baseline: additive", "observed + mean(target − observed)"),
            Estimator::Nearest => ("baseline: nearest", "nearest training row's target"),
            Estimator::Model(_) => ("model", "signature model"),
            Estimator::KernelTransfer => (
                "kernel transfer",
                "Gaussian-kernel ridge across people + residual transfer (inner LOO)",
            ),
            Estimator::Mirrored(_) => ("mirrored", "an estimator with the mirror prior"),
        };
        Variant {
            name: name.into(),
            description: description.into(),
            estimator,
            repeats: Repeats::Representative,
        }
    }

    /// Returns `v` with the mirror prior ([`Estimator::Mirrored`]), named `v + mirror`.
    pub fn mirrored(v: Variant) -> Variant {
        Variant {
            name: format!("{} + mirror", v.name),
            description: format!(
                "{}; a target whose left/right partner is observed: that observation mirrored",
                v.description
            ),
            estimator: Estimator::Mirrored(Box::new(v.estimator)),
            repeats: v.repeats,
        }
    }

    /// Returns the table's rows: the three baselines, the paper's plain method, centred + ridge,
    /// transfer (the best method), kernel transfer, and the mirror prior on transfer and on
    /// kernel transfer. Truncated ranks are options ([`Method`]), not rows.
    pub fn standard() -> Vec<Variant> {
        let kernel = Variant {
            repeats: Repeats::Mean,
            ..Variant::baseline(Estimator::KernelTransfer)
        };
        let mut v = Variant::summary();
        v.truncate(4);
        v.extend([
            Variant::method(Method::CentredRidge),
            Variant::method(Method::Transfer),
            kernel.clone(),
            Variant::mirrored(Variant::method(Method::Transfer)),
            Variant::mirrored(kernel),
        ]);
        v
    }

    /// Returns the summary rows the page computes by default: the three baselines, the paper's
    /// plain method, the best method, and the best method with the mirror prior as the page
    /// synthesizes by default (with the noise floors, every section).
    pub fn summary() -> Vec<Variant> {
        vec![
            Variant::baseline(Estimator::Mean),
            Variant::baseline(Estimator::Additive),
            Variant::baseline(Estimator::Nearest),
            Variant::method(Method::Plain),
            Variant::method(Method::BEST),
            Variant::mirrored(Variant::method(Method::BEST)),
        ]
    }
}

/// Which mode is left out: people (signatures, basis B) or actions (new actions, basis C).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Roles {
    People,
    Actions,
}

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

    /// Returns whether case `case` of [`Observe::sets`] observes `cell`.
    fn observes(self, case: usize, cell: usize) -> bool {
        match self {
            Observe::One => cell == case,
            Observe::AllButOne => cell != case,
        }
    }
}

/// Running sums of one row of the table.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Acc {
    pub(super) cases: usize,
    pub(super) mpjpe: f64,
    pub(super) velocity: f64,
    pub(super) duration: f64,
    pub(super) nn_all: usize,
    pub(super) nn_action: usize,
}

impl Acc {
    /// Adds the sums of `other` (one scored motion, or one held-out row's sums).
    pub(super) fn add(&mut self, other: &Acc) {
        self.cases += other.cases;
        self.mpjpe += other.mpjpe;
        self.velocity += other.velocity;
        self.duration += other.duration;
        self.nn_all += other.nn_all;
        self.nn_action += other.nn_action;
    }

    /// Counts one case with its `[mpjpe, velocity, duration]` errors.
    fn add_errors(&mut self, [mpjpe, velocity, duration]: [f64; 3]) {
        self.cases += 1;
        self.mpjpe += mpjpe;
        self.velocity += velocity;
        self.duration += duration;
    }

    pub(super) fn row(&self, section: &str, name: &str, description: &str) -> Row {
        let n = self.cases.max(1) as f64;
        Row {
            section: section.to_string(),
            method: name.to_string(),
            description: description.to_string(),
            cases: self.cases,
            mpjpe_cm: self.mpjpe / n,
            root_velocity_error: self.velocity / n,
            duration_error_s: self.duration / n,
            nn_all_pct: Some(100.0 * self.nn_all as f64 / n),
            nn_action_pct: Some(100.0 * self.nn_action as f64 / n),
        }
    }
}

/// Whose sums a synthesized motion enters: a variant's of one observation scheme, from case `case`
/// of [`Observe::sets`].
#[derive(Clone, Copy)]
struct Slot {
    variant: usize,
    scheme: usize,
    case: usize,
}

/// One synthesized motion waiting for its explicit vector.
struct Pred {
    slot: Slot,
    cell: usize,
    base: Vec<f64>,
    resid: Option<usize>,
    lambda: f64,
}

/// The synthesized motions of one held-out row, of every variant, waiting for their explicit
/// vectors (see [`LeaveOneOut::score_row`]).
#[derive(Default)]
struct RowPreds {
    residuals: Vec<Vec<f64>>,
    preds: Vec<Pred>,
    /// The motions already scored (a projected fold's) with their target cells and scores, for
    /// their variant's mirrored twins (see [`Twins`]).
    scored: Vec<(Slot, usize, Acc)>,
    /// Room for a projected fold's explicit vectors, reused by every case of the row.
    low_rank: Vec<f64>,
}

/// A synthesized motion's explicit vector on the metric features: whole, or a base plus `λ ×` a
/// residual, added where the errors read it.
#[derive(Clone, Copy)]
enum Explicit<'v> {
    Whole(&'v [f64]),
    Sum(&'v [f64], f64, &'v [f64]),
}

/// A mirror estimate ([`super::mirror`]) on the metric features and its squared distance to every
/// real recording.
struct MirrorEstimate {
    /// The estimate's features that the metrics read.
    vector: Vec<f64>,
    /// `‖v − x_q‖²` for every representative cycle `q` (on every feature).
    distances: Vec<f64>,
}

/// The mirrored variants of one role's run. A mirrored variant is never synthesized: its sums are
/// its inner variant's motions with, in the people sections, each target whose mirror partner the
/// case observes scored as that partner's mirror estimate instead (once per held-out row and data
/// vector); in the new-action sections the inner variant's sums exactly.
struct Twins {
    /// Per variant, the mirrored variants computed from its motions, with their data repeats.
    of: Vec<Vec<(usize, Repeats)>>,
    /// Per action, its mirror partner.
    partners: Vec<Option<usize>>,
    /// Per vector, its mirror estimate when a mirrored variant needs it (the people sections).
    estimates: Vec<Option<MirrorEstimate>>,
}

/// The synthesized motions of one case: `base + λ · residual` per target cell.
struct Case {
    residual: Option<Vec<f64>>,
    targets: Vec<(usize, Vec<f64>, f64)>,
    /// For a projected fold, the row weights `u` of the basis term (see [`Fold::basis_weights`]):
    /// the targets' explicit vectors then cost a few products per case (see
    /// [`LeaveOneOut::score_low_rank`]).
    parts: Option<Vec<f64>>,
}

/// Returns the model options a variant fits the signature model with (none for the baselines and
/// kernel transfer).
fn model_options(variant: &Variant) -> Option<ModelOptions> {
    match &variant.estimator {
        Estimator::Model(o) => Some(o.clone()),
        _ => None,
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

/// A model fold on the training rows of one held-out row.
struct SharedFold {
    /// The data the training rows hold (representative or mean cycles).
    repeats: Repeats,
    /// The fold's structural options.
    options: FoldOptions,
    /// The fold on every training row.
    fold: Fold,
    /// Its inner folds, when a variant selects hyper-parameters by inner leave-one-out.
    inner: Option<InnerFolds>,
    /// Every ridge strength those variants try (their inner errors are computed for all at once).
    rhos: Vec<f64>,
    /// The held-out row's vectors (of the data the variants observe) as queries of every cell.
    queries: Vec<(Repeats, Vec<Query>)>,
}

/// The work of one held-out row that variants share: one fold (with its inner folds) per data
/// repeats and fold options, and the inner leave-one-out errors of every observed set met so far,
/// for the ridge strengths of all variants on that fold. Variants that differ only in the ridge or
/// the transfer rule ("centred", "centred-ridge", "transfer, rep. cycles"; "transfer", "shrunk
/// offset", "full transfer") build each once.
struct HeldOut {
    folds: Vec<SharedFold>,
    errors: InnerErrorsMet,
}

/// Returns the index of the shared fold of `repeats` and `options`.
fn fold_index(folds: &[SharedFold], repeats: Repeats, options: FoldOptions) -> Option<usize> {
    folds
        .iter()
        .position(|s| s.repeats == repeats && s.options == options)
}

/// The inner leave-one-out errors of the observed sets met so far, per shared fold.
#[derive(Default)]
struct InnerErrorsMet {
    /// `(fold index, errors)`.
    met: Vec<(usize, InnerErrors)>,
}

impl InnerErrorsMet {
    /// Returns the hyper-parameters `options` choose for observed cells `obs` on shared fold `f`
    /// (inner folds `inner`, ridge strengths `rhos`), computing its errors the first time.
    fn selection(
        &mut self,
        k: &DMatrix<f64>,
        f: usize,
        inner: &InnerFolds,
        rhos: &[f64],
        obs: &[usize],
        options: &ModelOptions,
    ) -> Result<Selection, EvalError> {
        let known = self
            .met
            .iter()
            .find(|(g, e)| *g == f && e.observed() == obs);
        if let Some((_, e)) = known {
            return Ok(e.choose(options.ridge, options.transfer));
        }
        let e = inner.errors(k, obs, rhos)?;
        let selection = e.choose(options.ridge, options.transfer);
        self.met.push((f, e));
        Ok(selection)
    }
}

impl HeldOut {
    /// Builds the folds every model variant needs when row `r` is held out.
    fn new(
        loo: &LeaveOneOut<'_>,
        roles: Roles,
        r: usize,
        variants: &[Variant],
        pairs: &mut PairFolds,
    ) -> Result<HeldOut, EvalError> {
        let mut folds: Vec<SharedFold> = Vec::new();
        for v in variants {
            let Some(o) = model_options(v) else {
                continue;
            };
            let options = FoldOptions::from_model(&o, roles == Roles::People);
            let ids = loo.train_ids(roles, r, v.repeats);
            let at = match fold_index(&folds, v.repeats, options) {
                Some(at) => at,
                None => {
                    folds.push(SharedFold {
                        repeats: v.repeats,
                        options,
                        fold: Fold::new(&loo.k, ids.clone(), options)?,
                        inner: None,
                        rhos: Vec::new(),
                        queries: Vec::new(),
                    });
                    folds.len() - 1
                }
            };
            let shared = &mut folds[at];
            if shared.queries.iter().all(|(rep, _)| *rep != o.repeats) {
                let cells = shared.fold.cells();
                let all: Vec<usize> = (0..cells).collect();
                let queries = loo.queries(&shared.fold, roles, r, &all, o.repeats)?;
                shared.queries.push((o.repeats, queries));
            }
            if needs_selection(&o) {
                if shared.inner.is_none() {
                    shared.inner = Some(pairs.inner(&loo.k, &ids, r, v.repeats, options)?);
                }
                for rho in ridge_candidates(o.ridge) {
                    if !shared.rhos.contains(&rho) {
                        shared.rhos.push(rho);
                    }
                }
            }
        }
        Ok(HeldOut {
            folds,
            errors: InnerErrorsMet::default(),
        })
    }
}

/// Inner folds that two held-out rows share: the fold on every row but `r` and `u` is the inner
/// fold leaving `u` out when `r` is held out and the one leaving `r` out when `u` is held out (the
/// same rows in the same order, hence the same fold). It is built at the first of the two rows and
/// handed over at the second; one [`LeaveOneOut::run`] owns the store.
#[derive(Default)]
struct PairFolds {
    /// `((repeats, options, first row, second row), fold)` waiting for the second row.
    waiting: Vec<((Repeats, FoldOptions, usize, usize), Fold)>,
}

impl PairFolds {
    /// Returns the inner folds of training rows `ids` (every row but `r`), as
    /// [`InnerFolds::new`] builds them.
    fn inner(
        &mut self,
        k: &DMatrix<f64>,
        ids: &[Vec<usize>],
        r: usize,
        repeats: Repeats,
        options: FoldOptions,
    ) -> Result<InnerFolds, EvalError> {
        if ids.len() < 2 {
            return Ok(InnerFolds::new(k, ids, options)?);
        }
        let mut folds = Vec::with_capacity(ids.len());
        for (t, own) in ids.iter().enumerate() {
            let u = if t < r { t } else { t + 1 };
            let key = (repeats, options, u.min(r), u.max(r));
            let fold = match self.waiting.iter().position(|(w, _)| *w == key) {
                Some(at) => self.waiting.swap_remove(at).1,
                None => {
                    let fold = Fold::new(k, inner_ids(ids, t), options)?;
                    self.waiting.push((key, fold.clone()));
                    fold
                }
            };
            folds.push((own.clone(), fold));
        }
        Ok(InnerFolds::from_folds(k, folds)?)
    }
}

/// Kernel-transfer selections of the held-out rows a run computes, by data repeats and observed
/// cells, computed at the first row that needs them ([`KernelRows::select_each`]: the two held-out
/// rows of an inner fold share its factorisations). One [`LeaveOneOut::run`] owns the store.
struct KernelSelections<'k> {
    /// The held-out rows of the run.
    rows: &'k dyn Fn(usize) -> bool,
    /// `((repeats, observed cells), selection per held-out row of the run)`.
    met: Vec<(KernelKey, Vec<Option<KernelSelection>>)>,
}

/// The data repeats and observed cells of kernel-transfer selections.
type KernelKey = (Repeats, Vec<usize>);

impl KernelSelections<'_> {
    /// Returns the selection for held-out row `r` (one of the run's), observed cells `obs` and
    /// `repeats`.
    fn get(
        &mut self,
        loo: &LeaveOneOut<'_>,
        roles: Roles,
        repeats: Repeats,
        obs: &[usize],
        r: usize,
    ) -> Result<&KernelSelection, EvalError> {
        let known = self
            .met
            .iter()
            .position(|((rep, o), _)| *rep == repeats && o == obs);
        let at = match known {
            Some(at) => at,
            None => {
                // Every row: train_ids without a held-out row.
                let all = loo.train_ids(roles, usize::MAX, repeats);
                let kernel = KernelRows::new(all, loo.k.nrows())?;
                let each = kernel.select_each(&loo.k, obs, self.rows)?;
                self.met.push(((repeats, obs.to_vec()), each));
                self.met.len() - 1
            }
        };
        self.met[at].1[r]
            .as_ref()
            .ok_or_else(|| EvalError::Data(format!("no kernel selection for held-out row {r}")))
    }
}

/// A projected fold's explicit vectors of one held-out row (see [`LeaveOneOut::score_low_rank`]).
struct LowRank<'a> {
    /// The kept cell factor `A_q` (`C × q`).
    aq: &'a DMatrix<f64>,
    /// The training means `m_e`, one column per cell.
    means: &'a DMatrix<f64>,
    /// `ξ_{t,k} = Σ_a A[a,k] x_{t,a}`, column `t q + k`.
    xi: &'a DMatrix<f64>,
}

/// The leave-one-out evaluation of a data grid: shared vectors and Gram matrix.
pub struct LeaveOneOut<'a> {
    /// The data.
    pub data: &'a EvalData,
    metrics: &'a dyn Metrics,
    /// The metrics on the features they read ([`Metrics::compact`]), when not every feature.
    compact: Option<Box<dyn Metrics>>,
    /// The features the compact metrics read (see [`Metrics::compact`]).
    index: Option<Vec<usize>>,
    /// Representative cycles (`0..n`, person-major), then mean cycles (`n..2n`).
    vectors: Vec<Vec<f64>>,
    /// The representative cycles' features that the metrics read.
    truths: Vec<Vec<f64>>,
    /// The vectors' features that the metrics read as the columns of `X` (`G' × 2n`): synthesized
    /// motions are only built there.
    x: DMatrix<f64>,
    /// `K = Xᵀ X` of `vectors`.
    k: DMatrix<f64>,
    n: usize,
    /// Per row of either role and either half of the vectors, the indices of its vectors.
    groups: Vec<Vec<usize>>,
    /// The sum of every group's vectors, one column per group (see [`LeaveOneOut::terms`]).
    totals: DMatrix<f64>,
}

/// Section titles, in table order.
pub(crate) const SECTIONS: [&str; 5] = [
    "1 observed action -> each other action (eq. 7)",
    "all other actions observed -> the last (eq. 8)",
    "new action (basis C): 1 person observed -> each other person",
    "new action (basis C): all other people observed -> the last",
    "noise floor and bounds: real recordings (the oracle sees the truth)",
];

/// Sets `dst` to the sum of `terms` `(column, weight)`, in quads (see [`pass`]) and then the last
/// one to three alone, with the bits of one pass per quad and per single term. The first pass
/// stores its sum instead of adding it to a cleared destination: the same value but for the sign
/// of a zero, which no error sees.
fn set_terms<'c>(dst: &mut [f64], terms: &[(usize, f64)], col: &impl Fn(usize) -> &'c [f64]) {
    // Two quads per pass, then the last quad with the leftover terms: `dst` is read and written
    // once per eight terms or fewer (a function per term count, so only these eight).
    let (quads, singles) = (terms.len() / 4, terms.len() % 4);
    let mut store = true;
    let mut done = 0;
    while quads - done / 4 >= 2 {
        pass::<2, 8>(dst, &terms[done..done + 8], col, store);
        (done, store) = (done + 8, false);
    }
    let rest = &terms[done..];
    match (quads - done / 4, singles) {
        (0, 0) if store => dst.fill(0.0),
        (0, 0) => {}
        (0, 1) => pass::<0, 1>(dst, rest, col, store),
        (0, 2) => pass::<0, 2>(dst, rest, col, store),
        (0, _) => pass::<0, 3>(dst, rest, col, store),
        (_, 0) => pass::<1, 4>(dst, rest, col, store),
        (_, 1) => pass::<1, 5>(dst, rest, col, store),
        (_, 2) => pass::<1, 6>(dst, rest, col, store),
        (_, _) => pass::<1, 7>(dst, rest, col, store),
    }
}

/// Adds `N` terms `(column, weight)` of an explicit vector to `dst` (or stores them when `store`):
/// `Q` quads, each summed as `((w₀a + w₁b) + w₂c) + w₃d`, then `N − 4Q` single terms, each added
/// in turn. The sums have the bits of adding each quad and then each single term in a pass of its
/// own (the first pass storing), with `dst` read and written once.
// Not inlined: a function per term count keeps each small (V8 compiles a function past about
// 30 KB of WebAssembly with a slower register allocator); a call covers a chunk of features.
#[inline(never)]
fn pass<'c, const Q: usize, const N: usize>(
    dst: &mut [f64],
    terms: &[(usize, f64)],
    col: &impl Fn(usize) -> &'c [f64],
    store: bool,
) {
    let len = dst.len();
    // Every source is cut to the destination's length, so the indexing below needs no bounds
    // checks and the loop vectorises (f64x2 in wasm).
    let s: [&[f64]; N] = std::array::from_fn(|k| &col(terms[k].0)[..len]);
    let w: [f64; N] = std::array::from_fn(|k| terms[k].1);
    match (store, Q > 0) {
        (false, _) => pass_loop::<Q, N, 0, 0>(dst, &s, &w),
        (true, true) => pass_loop::<Q, N, 1, 0>(dst, &s, &w),
        (true, false) => pass_loop::<Q, N, 0, 1>(dst, &s, &w),
    }
}

/// Runs [`pass`]: the first `Q0` quads (at most one) or `S0` single terms (at most one) start the
/// sum in place of the destination's value.
#[inline(always)]
fn pass_loop<const Q: usize, const N: usize, const Q0: usize, const S0: usize>(
    dst: &mut [f64],
    s: &[&[f64]; N],
    w: &[f64; N],
) {
    let quad = |k: usize, i: usize| {
        w[k] * s[k][i] + w[k + 1] * s[k + 1][i] + w[k + 2] * s[k + 2][i] + w[k + 3] * s[k + 3][i]
    };
    for i in 0..dst.len() {
        let mut acc = if Q0 == 1 {
            quad(0, i)
        } else if S0 == 1 {
            w[4 * Q] * s[4 * Q][i]
        } else {
            dst[i]
        };
        for q in Q0..Q {
            acc += quad(4 * q, i);
        }
        for k in 4 * Q + S0..N {
            acc += w[k] * s[k][i];
        }
        dst[i] = acc;
    }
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
        let mut vectors: Vec<Vec<f64>> = data.clips.iter().map(|c| c.features().to_vec()).collect();
        vectors.extend(data.clips.iter().map(|c| c.mean()));
        if let Some(v) = vectors.iter().find(|v| v.len() != g) {
            return Err(EvalError::Data(format!(
                "feature vectors of length {} and {g} mixed",
                v.len()
            )));
        }
        let x = DMatrix::from_fn(g, 2 * n, |r, c| vectors[c][r]);
        // Through the crate's product: natively the same `matrixmultiply` call as nalgebra's
        // (same bits), in WebAssembly the f64x2 kernel instead of matrixmultiply's scalar one.
        let xs = Strided::of(&x);
        let k = matmul(xs.t(), xs);
        let (x, truths, compact, index) = match metrics.compact() {
            Some((index, compact)) if index.iter().all(|&i| i < g) => {
                let x = DMatrix::from_fn(index.len(), 2 * n, |r, c| x[(index[r], c)]);
                let truths = vectors[..n]
                    .iter()
                    .map(|v| index.iter().map(|&i| v[i]).collect())
                    .collect();
                (x, truths, Some(compact), Some(index))
            }
            _ => (x, vectors[..n].to_vec(), None, None),
        };
        let g = x.nrows();
        let (people, actions) = (data.people.len(), data.actions.len());
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for half in [0, n] {
            groups.extend(
                (0..people).map(|p| (0..actions).map(|a| half + p * actions + a).collect()),
            );
            groups.extend(
                (0..actions).map(|a| (0..people).map(|p| half + p * actions + a).collect()),
            );
        }
        let mut totals = DMatrix::zeros(g, groups.len());
        for (mut col, group) in totals.column_iter_mut().zip(&groups) {
            for &j in group {
                col += x.column(j);
            }
        }
        Ok(LeaveOneOut {
            data,
            metrics,
            compact,
            index,
            vectors,
            truths,
            x,
            k,
            n,
            groups,
            totals,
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

    /// Builds the explicit vectors of several coefficient vectors at once (`G × k`, one column
    /// each), in feature chunks that stay in cache while every coefficient vector is applied.
    /// A repeated coefficient vector (a baseline's target mean, the same in every case) is copied,
    /// not recomputed.
    fn explicit_many(&self, coefs: &[&[f64]]) -> DMatrix<f64> {
        let g = self.x.nrows();
        let mut out = Vec::new();
        let first = self.explicit_into(coefs, &mut out);
        for (p, &q) in first.iter().enumerate().filter(|(p, q)| p != *q) {
            out.copy_within(q * g..(q + 1) * g, p * g);
        }
        DMatrix::from_vec(g, coefs.len(), out)
    }

    /// Builds what [`LeaveOneOut::explicit_many`] returns into the start of `out`, column after
    /// column, growing `out` if needed (a buffer used again is never cleared), but for repeated
    /// coefficient vectors: returns the column that holds each one's explicit vector.
    fn explicit_into(&self, coefs: &[&[f64]], out: &mut Vec<f64>) -> Vec<usize> {
        let g = self.x.nrows();
        if out.len() < g * coefs.len() {
            out.resize(g * coefs.len(), 0.0);
        }
        // By bits (a signed zero only misses a copy), looked up by a cheap fingerprint rather than
        // compared with every earlier vector.
        let same = |p: usize, q: usize| {
            let bits = |c: &f64| c.to_bits();
            coefs[p].iter().map(bits).eq(coefs[q].iter().map(bits))
        };
        let mut seen: HashMap<u64, Vec<usize>> = HashMap::with_capacity(coefs.len());
        let first: Vec<usize> = (0..coefs.len())
            .map(|p| {
                let print = coefs[p].iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, c| {
                    (h ^ c.to_bits()).wrapping_mul(0x0100_0000_01b3)
                });
                let met = seen.entry(print).or_default();
                match met.iter().find(|&&q| same(p, q)) {
                    Some(&q) => q,
                    None => {
                        met.push(p);
                        p
                    }
                }
            })
            .collect();
        let terms: Vec<Vec<(usize, f64)>> = coefs
            .iter()
            .zip(first.iter().enumerate())
            .map(|(c, (p, &q))| if q == p { self.terms(c) } else { Vec::new() })
            .collect();
        let (x, totals) = (self.x.as_slice(), self.totals.as_slice());
        let m = 2 * self.n;
        let o = &mut out[..g * coefs.len()];
        const CHUNK: usize = 512;
        for g0 in (0..g).step_by(CHUNK) {
            let g1 = (g0 + CHUNK).min(g);
            let col = |j: usize| match j.checked_sub(m) {
                Some(t) => &totals[t * g + g0..t * g + g1],
                None => &x[j * g + g0..j * g + g1],
            };
            for (p, t) in terms.iter().enumerate().filter(|&(p, _)| first[p] == p) {
                let dst = &mut o[p * g + g0..p * g + g1];
                set_terms(dst, t, &col);
            }
        }
        first
    }

    /// Returns the terms `(column, weight)` of a coefficient vector's explicit vector: column `j <
    /// 2n` is vector `j`, column `2n + t` the total of group `t`. A group most of whose coefficients
    /// share one value `α` (a residual's training rows: `−(1/T + w_t − w̄)/|O|` on every observed
    /// cell) becomes `α ×` its total plus the few differences, so an all-but-one residual costs a
    /// term per training row instead of one per observed cell. The explicit vector is the same up to
    /// rounding (it only enters the MPJPE, velocity and duration errors).
    fn terms(&self, coef: &[f64]) -> Vec<(usize, f64)> {
        let mut c = coef.to_vec();
        let mut extra = Vec::new();
        for (t, group) in self.groups.iter().enumerate() {
            let nonzero = group.iter().filter(|&&j| c[j] != 0.0).count();
            if 2 * nonzero <= group.len() + 1 {
                continue;
            }
            let (count, alpha) = group
                .iter()
                .map(|&j| (group.iter().filter(|&&i| c[i] == c[j]).count(), c[j]))
                .filter(|(_, v)| *v != 0.0)
                .fold(
                    (0, 0.0),
                    |best, cand| if cand.0 > best.0 { cand } else { best },
                );
            if 2 * count > group.len() + 1 {
                for &j in group {
                    c[j] -= alpha;
                }
                extra.push((2 * self.n + t, alpha));
            }
        }
        c.iter()
            .copied()
            .enumerate()
            .filter(|(_, w)| *w != 0.0)
            .chain(extra)
            .collect()
    }

    /// Scores a synthesized motion (coefficients and explicit vector) against real vector `target`.
    fn score(&self, coef: &[f64], explicit: Explicit<'_>, target: usize, acc: &mut Acc) {
        // ‖Xc − x_q‖² = cᵀKc − 2(Kc)_q + K_qq over the non-zero coefficients only.
        let nz: Vec<(usize, f64)> = coef
            .iter()
            .copied()
            .enumerate()
            .filter(|(_, c)| *c != 0.0)
            .collect();
        // (Kc)_q for every vector at once, column by column: each sum takes its terms in the
        // order and from the start value of an iterator sum, so its bits are those of one.
        // Only the real recordings' entries (the distances) and the coefficients' own (for cᵀKc)
        // are needed: the first `n` for all, the others one by one, each sum in the same order.
        let zero: f64 = std::iter::empty::<f64>().sum();
        let (m, n) = (self.k.nrows(), self.n);
        let mut kc = vec![zero; n];
        for &(j, c) in &nz {
            let col = &self.k.as_slice()[j * m..j * m + n];
            kc.iter_mut().zip(col).for_each(|(s, kq)| *s += c * kq);
        }
        let kc_at = |i: usize| match kc.get(i) {
            Some(&v) => v,
            None => nz.iter().fold(zero, |s, &(j, c)| s + c * self.k[(i, j)]),
        };
        let cc: f64 = nz.iter().map(|&(i, c)| c * kc_at(i)).sum();
        let dist = |q: usize| cc - 2.0 * kc[q] + self.k[(q, q)];
        self.add_scores(explicit, target, dist, acc);
    }

    /// Adds the errors of explicit vector `explicit` against real vector `target`, and whether it
    /// is nearest to it by `dist` (squared distance to every representative cycle), to `acc`.
    fn add_scores(
        &self,
        explicit: Explicit<'_>,
        target: usize,
        dist: impl Fn(usize) -> f64,
        acc: &mut Acc,
    ) {
        let truth = &self.truths[target];
        let metrics = self.metric_set();
        acc.add_errors(match explicit {
            Explicit::Whole(v) => metrics.errors(v, truth),
            Explicit::Sum(base, lambda, residual) => {
                metrics.errors_of_sum(base, lambda, residual, truth)
            }
        });
        let (all, action) = self.nearest(dist, target);
        acc.nn_all += usize::from(all);
        acc.nn_action += usize::from(action);
    }

    /// Returns the metrics on the features that `truths` and the synthesized motions hold.
    fn metric_set(&self) -> &dyn Metrics {
        self.compact.as_deref().unwrap_or(self.metrics)
    }

    /// Returns the representative cycles on every feature as the columns of a `G × n` matrix.
    fn representatives(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.data.feature_len, self.n, |i, c| self.vectors[c][i])
    }

    /// Returns whether `target` is the nearest of all real recordings and of those of its action.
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

    /// Evaluates estimators in one role, both observation schemes, on the held-out rows `keep`
    /// accepts; returns each such row's sums per variant.
    ///
    /// Per held-out row the folds, inner folds and inner errors are built once for every variant
    /// that shares them (see [`HeldOut`]); each variant's sums of a row take its motions in its own
    /// order, so they are the same as when the variant is evaluated alone.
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
        let rows = self.shape(roles).0;
        if !(0..rows).any(&keep) {
            return Ok(Vec::new());
        }
        let shown = variants.len();
        let (variants, twins) = self.twins(roles, variants)?;
        let mut pairs = PairFolds::default();
        let mut kernels = KernelSelections {
            rows: &keep,
            met: Vec::new(),
        };
        let mut scratch = Default::default();
        let mut out = Vec::new();
        for r in (0..rows).filter(|&r| keep(r)) {
            let mut accs = vec![[Acc::default(), Acc::default()]; variants.len()];
            let mut held = HeldOut::new(self, roles, r, &variants, &mut pairs)?;
            let mut pending = RowPreds::default();
            for (v, (variant, acc)) in variants.iter().zip(&mut accs).enumerate() {
                if matches!(variant.estimator, Estimator::Mirrored(_)) {
                    continue;
                }
                let out = (v, &mut pending);
                self.run_row(roles, r, variant, &mut held, &mut kernels, acc, out)?;
            }
            self.score_row(roles, r, pending, &mut accs, &twins, &mut scratch);
            accs.truncate(shown);
            out.push(RowSums {
                roles,
                row: r,
                sums: accs,
            });
        }
        Ok(out)
    }

    /// Returns `variants` followed by the inner variant of each mirrored one that is not among
    /// them (evaluated, not shown), and their [`Twins`] with the mirror estimates the people
    /// sections need.
    #[inline(never)]
    fn twins(
        &self,
        roles: Roles,
        variants: &[Variant],
    ) -> Result<(Vec<Variant>, Twins), EvalError> {
        let mut all = variants.to_vec();
        let mut of = vec![Vec::new(); variants.len()];
        let mut halves = [false; 2];
        for (i, v) in variants.iter().enumerate() {
            if !matches!(v.estimator, Estimator::Mirrored(_)) {
                continue;
            }
            let base = v.estimator.base();
            let twin = all
                .iter()
                .position(|w| w.estimator == *base && w.repeats == v.repeats);
            let twin = twin.unwrap_or_else(|| {
                all.push(Variant {
                    estimator: base.clone(),
                    ..v.clone()
                });
                of.push(Vec::new());
                all.len() - 1
            });
            of[twin].push((i, v.repeats));
            halves[usize::from(v.repeats == Repeats::Mean)] = true;
        }
        let estimates = match roles {
            Roles::People if halves.contains(&true) => self.mirror_estimates(halves)?,
            _ => Vec::new(),
        };
        let twins = Twins {
            of,
            partners: mirror_partners(&self.data.actions),
            estimates,
        };
        Ok((all, twins))
    }

    /// Returns every vector's mirror estimate ([`mirror_estimates`]) in the halves of the vectors
    /// `halves` selects (representative, mean cycles), on the metric features, with its
    /// distances to the real recordings (from one product on every feature).
    fn mirror_estimates(
        &self,
        halves: [bool; 2],
    ) -> Result<Vec<Option<MirrorEstimate>>, EvalError> {
        let Some(layout) = self.metrics.layout() else {
            return Err(EvalError::Data(
                "the mirror prior needs the feature layout (metrics without one were given)".into(),
            ));
        };
        let n = self.n;
        let mut m = Vec::with_capacity(2 * n);
        for (half, &needed) in halves.iter().enumerate() {
            if needed {
                let at = half * n;
                m.extend(mirror_estimates(self.data, layout, |i| {
                    self.vectors[at + i].clone()
                })?);
            } else {
                m.extend((0..n).map(|_| None));
            }
        }
        let g = self.data.feature_len;
        let some: Vec<&Vec<f64>> = m.iter().flatten().collect();
        let v = DMatrix::from_fn(g, some.len(), |i, c| some[c][i]);
        let xr = self.representatives();
        let xr = Strided::col_major(xr.as_slice(), g, n);
        let xv = matmul(xr.t(), Strided::of(&v));
        let mut col = 0;
        let estimates = m
            .into_iter()
            .map(|e| {
                e.map(|vector| {
                    let vv: f64 = vector.iter().map(|a| a * a).sum();
                    let distances = (0..n)
                        .map(|q| vv - 2.0 * xv[(q, col)] + self.k[(q, q)])
                        .collect();
                    col += 1;
                    let vector = match &self.index {
                        Some(index) => index.iter().map(|&i| vector[i]).collect(),
                        None => vector,
                    };
                    MirrorEstimate { vector, distances }
                })
            })
            .collect();
        Ok(estimates)
    }

    /// Adds the scores `one` of a motion of variant `slot.variant` for target cell `cell` to the
    /// sums of its mirrored twins (see [`Twins`]); `met` holds the mirror estimates scored so far
    /// in held-out row `r`, by vector.
    fn add_to_twins(
        &self,
        roles: Roles,
        r: usize,
        (slot, cell, one): (Slot, usize, &Acc),
        twins: &Twins,
        accs: &mut [[Acc; 2]],
        met: &mut Vec<(usize, Acc)>,
    ) {
        let observe = [Observe::One, Observe::AllButOne][slot.scheme];
        let partner = match roles {
            Roles::People => twins.partners[cell],
            Roles::Actions => None,
        };
        let seen = partner.filter(|&p| observe.observes(slot.case, p));
        for &(i, repeats) in &twins.of[slot.variant] {
            let id = self.data_id(roles, r, cell, repeats);
            let estimate = seen.and_then(|_| twins.estimates.get(id)?.as_ref());
            let Some(m) = estimate else {
                accs[i][slot.scheme].add(one);
                continue;
            };
            let at = met.iter().position(|(j, _)| *j == id).unwrap_or_else(|| {
                let mut acc = Acc::default();
                self.score_explicit(m, self.id(roles, r, cell), &mut acc);
                met.push((id, acc));
                met.len() - 1
            });
            accs[i][slot.scheme].add(&met[at].1);
        }
    }

    /// Scores a mirror estimate (not a combination of the stacked vectors) against real vector
    /// `target`.
    fn score_explicit(&self, m: &MirrorEstimate, target: usize, acc: &mut Acc) {
        let v = Explicit::Whole(&m.vector);
        self.add_scores(v, target, |q| m.distances[q], acc);
    }

    /// Synthesizes one variant's cases of held-out row `r`: a projected fold's are scored at once
    /// into `accs`, the others added to `out.1` as variant `out.0` (see [`LeaveOneOut::score_row`]).
    // The case builders and scorers it calls are `#[inline(never)]`: inlined, they took it past
    // 30 KB of WebAssembly, where V8 compiles a function with a slower register allocator.
    #[allow(clippy::too_many_arguments)]
    fn run_row(
        &self,
        roles: Roles,
        r: usize,
        variant: &Variant,
        held: &mut HeldOut,
        kernels: &mut KernelSelections<'_>,
        accs: &mut [Acc; 2],
        out: (usize, &mut RowPreds),
    ) -> Result<(), EvalError> {
        let (variant_index, pending) = out;
        let cells = self.shape(roles).1;
        let repeats = variant.repeats;
        let ids = self.train_ids(roles, r, repeats);
        let options = model_options(variant);
        let HeldOut { folds, errors } = held;
        let model = match &options {
            Some(o) => {
                let fopts = FoldOptions::from_model(o, roles == Roles::People);
                let f = fold_index(folds, repeats, fopts)
                    .ok_or_else(|| EvalError::Data("no fold for a variant".into()))?;
                let inner = if needs_selection(o) {
                    folds[f].inner.as_ref()
                } else {
                    None
                };
                let queries = folds[f]
                    .queries
                    .iter()
                    .find(|(rep, _)| *rep == o.repeats)
                    .map(|(_, q)| q.as_slice())
                    .ok_or_else(|| EvalError::Data("no queries for a variant".into()))?;
                Some((o, f, &folds[f].fold, inner, queries))
            }
            None => None,
        };
        // A projected fold's every base mixes all cells: build the cell means and the training rows
        // along the kept cell factor once per row.
        let low_rank = match &model {
            Some((_, _, fold, _, _)) => self.low_rank_rows(fold, cells),
            None => None,
        };
        for (scheme, observe) in [Observe::One, Observe::AllButOne].into_iter().enumerate() {
            for (case_index, (obs, targets)) in observe.sets(cells).into_iter().enumerate() {
                let slot = Slot {
                    variant: variant_index,
                    scheme,
                    case: case_index,
                };
                let case = match &model {
                    _ if variant.estimator == Estimator::KernelTransfer => {
                        let selection = kernels.get(self, roles, repeats, &obs, r)?;
                        self.kernel_case(roles, r, &ids, &obs, &targets, repeats, selection)?
                    }
                    Some((o, f, fold, inner, queries)) => {
                        let selection = match inner {
                            Some(inner) => {
                                let rhos = &folds[*f].rhos;
                                errors.selection(&self.k, *f, inner, rhos, &obs, o)?
                            }
                            None => fixed_selection(o, cells),
                        };
                        let observed: Vec<&Query> = obs.iter().map(|&c| &queries[c]).collect();
                        self.model_case(&targets, fold, &observed, &selection)?
                    }
                    None => self.baseline_case(
                        roles,
                        r,
                        &ids,
                        &obs,
                        &targets,
                        &variant.estimator,
                        repeats,
                    ),
                };
                if let (Some(u), Some((aq, mx, xi))) = (&case.parts, &low_rank) {
                    let rows = LowRank { aq, means: mx, xi };
                    let out = (slot, &mut *pending);
                    self.score_low_rank(roles, r, &case, u, &rows, &mut accs[scheme], out);
                    continue;
                }
                let resid = case.residual.map(|c| {
                    pending.residuals.push(c);
                    pending.residuals.len() - 1
                });
                for (cell, base, lambda) in case.targets {
                    pending.preds.push(Pred {
                        slot,
                        cell,
                        base,
                        resid,
                        lambda,
                    });
                }
            }
        }
        Ok(())
    }

    /// Returns a projected fold's kept cell factor, cell means and `ξ` rows (see [`LowRank`]).
    #[inline(never)]
    fn low_rank_rows<'f>(
        &self,
        fold: &'f Fold,
        cells: usize,
    ) -> Option<(&'f DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)> {
        let aq = fold.cell_factor()?;
        let means: Vec<Vec<f64>> = (0..cells).map(|e| fold.mean_coefficients(e)).collect();
        let refs: Vec<&[f64]> = means.iter().map(Vec::as_slice).collect();
        let mx = self.explicit_many(&refs);
        let xi: Vec<Vec<f64>> = fold
            .ids
            .iter()
            .flat_map(|row| {
                (0..aq.ncols()).map(move |k| {
                    let mut coef = vec![0.0; 2 * self.n];
                    for (a, &j) in row.iter().enumerate() {
                        coef[j] += aq[(a, k)];
                    }
                    coef
                })
            })
            .collect();
        let refs: Vec<&[f64]> = xi.iter().map(Vec::as_slice).collect();
        Some((aq, mx, self.explicit_many(&refs)))
    }

    /// Scores the synthesized motions of held-out row `r` of every variant into `accs`.
    ///
    /// Every synthesized motion is `base + λ · residual`: the base depends on the target cell only
    /// through that cell's training vectors, the residual is shared by every target of a case. The
    /// residuals are built in one product and the bases in one product per target cell, so the
    /// explicit vectors cost a few dense matrix products instead of many vector sums; a base or
    /// residual that several variants give (the baselines' target means, a ridge two variants both
    /// choose) is built once. Each variant's sums still take its motions in its own order.
    #[inline(never)]
    fn score_row(
        &self,
        roles: Roles,
        r: usize,
        pending: RowPreds,
        accs: &mut [[Acc; 2]],
        twins: &Twins,
        scratch: &mut [Vec<f64>; 2],
    ) {
        let RowPreds {
            residuals,
            preds,
            scored,
            ..
        } = pending;
        let mut mirrored = Vec::new();
        for (slot, cell, one) in &scored {
            self.add_to_twins(roles, r, (*slot, *cell, one), twins, accs, &mut mirrored);
        }
        let [rx, bx] = scratch;
        let rrefs: Vec<&[f64]> = residuals.iter().map(Vec::as_slice).collect();
        let rcols = self.explicit_into(&rrefs, rx);
        let g = self.x.nrows();
        for e in 0..self.shape(roles).1 {
            let target = self.id(roles, r, e);
            let group: Vec<&Pred> = preds.iter().filter(|p| p.cell == e).collect();
            let brefs: Vec<&[f64]> = group.iter().map(|p| p.base.as_slice()).collect();
            let cols = self.explicit_into(&brefs, bx);
            // A motion with the bits of an earlier one (the mean baseline's target mean in every
            // case, a fold and ridge two variants share) has its scores: (base, λ and residual).
            let mut met: HashMap<(usize, Option<(u64, usize)>), Acc> = HashMap::new();
            for (k, p) in group.iter().enumerate() {
                let transfer = p.resid.filter(|_| p.lambda != 0.0);
                let key = (cols[k], transfer.map(|i| (p.lambda.to_bits(), rcols[i])));
                let one = match met.get(&key) {
                    Some(one) => one,
                    None => {
                        let mut coef = p.base.clone();
                        let base = &bx[cols[k] * g..(cols[k] + 1) * g];
                        let v = match transfer {
                            Some(i) => {
                                coef.iter_mut()
                                    .zip(&residuals[i])
                                    .for_each(|(c, x)| *c += p.lambda * x);
                                let rv = &rx[rcols[i] * g..(rcols[i] + 1) * g];
                                Explicit::Sum(base, p.lambda, rv)
                            }
                            None => Explicit::Whole(base),
                        };
                        let mut one = Acc::default();
                        self.score(&coef, v, target, &mut one);
                        met.entry(key).or_insert(one)
                    }
                };
                accs[p.slot.variant][p.slot.scheme].add(one);
                let one = (p.slot, e, one);
                self.add_to_twins(roles, r, one, twins, accs, &mut mirrored);
            }
        }
    }

    /// Scores a projected fold's case from its basis weights `u`: with `ξ_{t,k} = Σ_a A[a,k] x_{t,a}`,
    /// `base_e = m_e + Σ_k A[e,k] ζ_k` where `ζ_k = Σ_t u_t ξ_{t,k}`, so the explicit vectors cost
    /// `q` sums per case and `q` more per target. (The sums run in another order than the base's
    /// coefficients would give: the vectors agree to rounding, the coefficients are exact.)
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn score_low_rank(
        &self,
        roles: Roles,
        r: usize,
        case: &Case,
        u: &[f64],
        rows: &LowRank<'_>,
        acc: &mut Acc,
        (slot, pending): (Slot, &mut RowPreds),
    ) {
        let RowPreds {
            scored,
            low_rank: room,
            ..
        } = pending;
        let g = self.x.nrows();
        let q = rows.aq.ncols();
        let rx = case
            .residual
            .as_ref()
            .map(|c| self.explicit_many(&[c.as_slice()]));
        // Every value is written (a copy of the mean first) before it is read: no zeroing.
        let len = g * case.targets.len();
        if room.len() < len {
            room.resize(len, 0.0);
        }
        let (xi, m, out) = (rows.xi.as_slice(), rows.means.as_slice(), &mut room[..len]);
        // Feature chunks small enough that ζ and the ξ rows stay in cache.
        const CHUNK: usize = 256;
        let mut zeta = vec![0.0; q * CHUNK];
        for g0 in (0..g).step_by(CHUNK) {
            let g1 = (g0 + CHUNK).min(g);
            let len = g1 - g0;
            zeta.iter_mut().for_each(|z| *z = 0.0);
            for (t, &ut) in u.iter().enumerate() {
                for k in 0..q {
                    let src = &xi[(t * q + k) * g + g0..(t * q + k) * g + g1];
                    let dst = &mut zeta[k * CHUNK..k * CHUNK + len];
                    dst.iter_mut().zip(src).for_each(|(d, s)| *d += ut * s);
                }
            }
            for (j, (e, _, lambda)) in case.targets.iter().enumerate() {
                let v = &mut out[j * g + g0..j * g + g1];
                v.copy_from_slice(&m[e * g + g0..e * g + g1]);
                for k in 0..q {
                    let a = rows.aq[(*e, k)];
                    let z = &zeta[k * CHUNK..k * CHUNK + len];
                    v.iter_mut().zip(z).for_each(|(d, s)| *d += a * s);
                }
                if let (Some(rx), true) = (&rx, *lambda != 0.0) {
                    let rv = &rx.as_slice()[g0..g1];
                    v.iter_mut().zip(rv).for_each(|(d, x)| *d += lambda * x);
                }
            }
        }
        for (j, (e, base, lambda)) in case.targets.iter().enumerate() {
            let mut coef = base.clone();
            if let (Some(rc), true) = (&case.residual, *lambda != 0.0) {
                coef.iter_mut().zip(rc).for_each(|(c, x)| *c += lambda * x);
            }
            let v = &room[j * g..(j + 1) * g];
            let mut one = Acc::default();
            self.score(&coef, Explicit::Whole(v), self.id(roles, r, *e), &mut one);
            acc.add(&one);
            scored.push((slot, *e, one));
        }
    }

    /// Returns the fold's queries of row `r`'s observed cells.
    fn queries(
        &self,
        fold: &Fold,
        roles: Roles,
        r: usize,
        obs: &[usize],
        repeats: Repeats,
    ) -> Result<Vec<Query>, EvalError> {
        Ok(obs
            .iter()
            .map(|&c| fold.query(&self.k, self.data_id(roles, r, c, repeats), c))
            .collect::<Result<_, _>>()?)
    }

    /// Synthesizes the targets of one case with the model and chosen hyper-parameters from the
    /// fold's queries of the observed vectors.
    fn model_case(
        &self,
        targets: &[usize],
        fold: &Fold,
        qrefs: &[&Query],
        selection: &Selection,
    ) -> Result<Case, EvalError> {
        let sol = fold.solve(qrefs, selection.rho)?;
        let transfer = targets
            .iter()
            .any(|&e| selection.lambda.get(e).is_some_and(|&l| l != 0.0));
        let residual = if transfer {
            Some(fold.residual_coefficients(qrefs, &sol)?)
        } else {
            None
        };
        let targets = targets
            .iter()
            .map(|&e| {
                let lambda = selection.lambda.get(e).copied().unwrap_or(0.0);
                Ok((e, fold.base_coefficients(&sol, e)?, lambda))
            })
            .collect::<Result<_, EvalError>>()?;
        let parts = if fold.is_projected() {
            Some(fold.basis_weights(&sol)?)
        } else {
            None
        };
        Ok(Case {
            residual,
            targets,
            parts,
        })
    }

    /// Synthesizes the targets of one case with kernel transfer and its `selection`.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn kernel_case(
        &self,
        roles: Roles,
        r: usize,
        ids: &[Vec<usize>],
        obs: &[usize],
        targets: &[usize],
        repeats: Repeats,
        selection: &KernelSelection,
    ) -> Result<Case, EvalError> {
        let rows = KernelRows::new(ids.to_vec(), self.k.nrows())?;
        let observed: Vec<(usize, usize)> = obs
            .iter()
            .map(|&c| (c, self.data_id(roles, r, c, repeats)))
            .collect();
        let fit = rows.fit(&self.k, &observed, selection.scale, selection.ridge)?;
        let targets = targets
            .iter()
            .map(|&e| (e, fit.base[e].clone(), selection.lambda[e]))
            .collect();
        Ok(Case {
            residual: Some(fit.residual),
            targets,
            parts: None,
        })
    }

    /// Synthesizes the targets of one case with a baseline.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn baseline_case(
        &self,
        roles: Roles,
        r: usize,
        ids: &[Vec<usize>],
        obs: &[usize],
        targets: &[usize],
        estimator: &Estimator,
        repeats: Repeats,
    ) -> Case {
        let m = 2 * self.n;
        let t = ids.len() as f64;
        let add_mean = |coef: &mut Vec<f64>, c: usize, f: f64| {
            for row in ids {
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
        let residual = (*estimator == Estimator::Additive).then(|| {
            let mut coef = vec![0.0; m];
            let f = 1.0 / obs.len() as f64;
            for (&c, &y) in obs.iter().zip(&observed) {
                coef[y] += f;
                add_mean(&mut coef, c, -f);
            }
            coef
        });
        let targets = targets
            .iter()
            .map(|&e| {
                let mut coef = vec![0.0; m];
                match (estimator, nearest) {
                    (Estimator::Nearest, Some(row)) => coef[ids[row][e]] = 1.0,
                    _ => add_mean(&mut coef, e, 1.0),
                }
                (e, coef, if residual.is_some() { 1.0 } else { 0.0 })
            })
            .collect();
        Case {
            residual,
            targets,
            parts: None,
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
        // Distances to every representative cycle from one product: ‖v‖² − 2 Xᵀv + ‖x_q‖².
        let v = DMatrix::from_fn(g, repeats.len(), |i, c| repeats[c].1[i]);
        let xr = self.representatives();
        let xr = Strided::col_major(xr.as_slice(), g, self.n);
        let xv = matmul(xr.t(), Strided::of(&v));
        let mut by_action: Vec<Acc> = vec![Acc::default(); e];
        let mut cycles = Acc::default();
        for (c, (target, vec, take)) in repeats.iter().enumerate() {
            let vv: f64 = vec.iter().map(|x| x * x).sum();
            let dist = |q: usize| vv - 2.0 * xv[(q, c)] + self.k[(q, q)];
            let acc = match take {
                Some(a) => &mut by_action[*a],
                None => &mut cycles,
            };
            let truth = &self.vectors[*target];
            acc.add_errors(self.metrics.errors(vec, truth));
            let (all, same) = self.nearest(dist, *target);
            acc.nn_all += usize::from(all);
            acc.nn_action += usize::from(same);
        }
        let mut rows = Vec::new();
        for (a, acc) in by_action
            .iter()
            .enumerate()
            .filter(|(_, acc)| acc.cases > 0)
        {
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
            // Each error of a pair once: they are symmetric (the same bits either way round).
            let mut pairs = vec![[0.0; 3]; people * people];
            for p in 0..people {
                for q in p + 1..people {
                    let (x, y) = (&self.truths[p * e + a], &self.truths[q * e + a]);
                    pairs[p * people + q] = metrics.errors(x, y);
                }
            }
            for p in 0..people {
                for q in (0..people).filter(|&q| q != p) {
                    context.add_errors(pairs[p.min(q) * people + p.max(q)]);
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
        let g = self.x.nrows();
        let mut acc = Acc::default();
        for r in 0..rows {
            let ids: Vec<Vec<usize>> = (0..rows)
                .filter(|&t| t != r)
                .map(|t| (0..cells).map(|c| self.id(Roles::People, t, c)).collect())
                .collect();
            let fold = Fold::new(&self.k, ids, FoldOptions::from_model(&options, true))?;
            let all: Vec<usize> = (0..cells).collect();
            let selection = fixed_selection(&options, cells);
            let queries = self.queries(&fold, Roles::People, r, &all, options.repeats)?;
            let qrefs: Vec<&Query> = queries.iter().collect();
            let case = self.model_case(&all, &fold, &qrefs, &selection)?;
            let bases: Vec<&[f64]> = case.targets.iter().map(|(_, b, _)| b.as_slice()).collect();
            let bx = self.explicit_many(&bases);
            for (k, (e, coef, _)) in case.targets.iter().enumerate() {
                let target = self.id(Roles::People, r, *e);
                let v = Explicit::Whole(&bx.as_slice()[k * g..(k + 1) * g]);
                self.score(coef, v, target, &mut acc);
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
    /// the noise floors in the last part. [`TablePart::merge`] adds the parts up into the table,
    /// with the same bits as one part of everything, so parts can run on separate threads.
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::value;

    #[test]
    fn terms_summed_in_few_passes_have_the_bits_of_one_pass_per_quad_and_term() {
        let len = 37;
        let columns: Vec<Vec<f64>> = (0..31)
            .map(|j| (0..len).map(|i| value(j * 100 + i)).collect())
            .collect();
        let col = |j: usize| columns[j].as_slice();
        for count in 0..=30 {
            let terms: Vec<(usize, f64)> = (0..count)
                .map(|k| ((k * 7) % 31, value(5_000 + k) - 0.5))
                .collect();
            // One pass per quad, then one per remaining term, the first storing.
            let mut want = vec![0.0; len];
            let mut first = true;
            let mut quads = terms.chunks_exact(4);
            for q in quads.by_ref() {
                for (i, d) in want.iter_mut().enumerate() {
                    let s = q[0].1 * col(q[0].0)[i]
                        + q[1].1 * col(q[1].0)[i]
                        + q[2].1 * col(q[2].0)[i]
                        + q[3].1 * col(q[3].0)[i];
                    *d = if first { s } else { *d + s };
                }
                first = false;
            }
            for &(j, w) in quads.remainder() {
                for (i, d) in want.iter_mut().enumerate() {
                    *d = if first {
                        w * col(j)[i]
                    } else {
                        *d + w * col(j)[i]
                    };
                }
                first = false;
            }
            let mut got = vec![f64::NAN; len];
            set_terms(&mut got, &terms, &col);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&want), "{count} terms");
        }
    }
}
