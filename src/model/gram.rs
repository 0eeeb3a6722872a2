//! The signature model computed in the Gram domain, for fast leave-one-out.
//!
//! A data set of `R` rows (the solved-for mode: people for basis B, actions for basis C) × `C`
//! cells (the other label modes) × `G` features is held as vectors `x_j` (any number of them: the
//! model's cells, held-out recordings, repeat cycles) with their Gram matrix `K = Xᵀ X`. Fitting the
//! model on a subset of rows, solving a signature and scoring a synthesized motion then only need
//! inner products, so nothing of size `G` is touched: a fold costs `O(R²C² + R³)`, whatever `G` is.
//!
//! The algebra (it is the HOSVD model of [`super::SignatureModel`], rewritten): with full rank in
//! the feature mode `J Jᵀ` is the identity on the data, so `B = D̄ ×1 Pᵀ ×2 Π` where `D̄` is the
//! (centred) data, `P` the person factor truncated to the person rank and `Π = A_q A_qᵀ` the
//! projection of the action factor truncated to rank `q` (the identity at full rank). `P` and `A`
//! are eigenvectors of the mode Gram matrices, which are sums of blocks of `K`. Synthesized motions
//! are linear combinations of the vectors: [`Fold::coefficients`] returns them.

use std::borrow::Cow;
use std::sync::Arc;

use nalgebra::{DMatrix, DVector};

use crate::linalg::symmetric_eigen;
use crate::tensor::kernels::mul;

use super::options::{PINV_RCOND, RIDGE_GRID, TRANSFER_MAX};
use super::{Centring, ModelError, ModelOptions, Ridge, Transfer};

/// The structural options of a fold (what does not change between signature solves).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FoldOptions {
    /// Subtract every cell's mean over the training rows.
    pub centred: bool,
    /// Rank of the row mode (`None` = all training rows).
    pub row_rank: Option<usize>,
    /// Rank of the cell mode (`None` = all cells).
    pub cell_rank: Option<usize>,
}

impl FoldOptions {
    /// Returns the fold options of a model's options (person rank → row rank, action → cell).
    pub fn from_model(options: &ModelOptions, solved_mode_is_person: bool) -> FoldOptions {
        let (row, cell) = if solved_mode_is_person {
            (options.ranks.person, options.ranks.action)
        } else {
            (options.ranks.action, options.ranks.person)
        };
        FoldOptions {
            centred: options.centring == Centring::Mean,
            row_rank: row,
            cell_rank: cell,
        }
    }
}

/// The model fitted on a set of training rows, in the Gram domain.
#[derive(Clone, Debug)]
pub struct Fold {
    /// `ids[t][c]`: vector index of training row `t`, cell `c`.
    pub ids: Vec<Vec<usize>>,
    /// Number of vectors (`K` is `m × m`).
    m: usize,
    centred: bool,
    /// `mu[c][j] = mean_t K[ids[t][c], j]` (empty when not centred).
    mu: Vec<Vec<f64>>,
    /// `mm[(c, c')] = mean_{t,t'} K[ids[t][c], ids[t'][c']]`.
    mm: DMatrix<f64>,
    /// Row factor `P`, `R × r` (orthonormal columns, eigenvalues non-increasing).
    pub p: DMatrix<f64>,
    /// Cell projection `Π = A_q A_qᵀ` (`C × C`).
    pub pi: DMatrix<f64>,
    /// Whether `Π` is a proper projection (a truncated cell rank), not the identity.
    projected: bool,
    /// `bb[c * C + c'] = ⟨B_c, B_c'⟩` as an `r × r` matrix (rows of `B_c` are basis motions).
    bb: Vec<DMatrix<f64>>,
    /// The ridge systems decomposed ahead ([`Fold::prepare`]), by observed cells.
    systems: Vec<(Vec<usize>, RidgeEigen)>,
}

/// A vector seen from a fold: held-out data centred by the fold's mean of cell `cell`.
#[derive(Clone, Debug)]
pub struct Query {
    /// Vector index.
    pub j: usize,
    /// Cell whose mean is subtracted.
    pub cell: usize,
    /// `by[c] = B_c · ȳ` (`r` values per cell).
    by: Vec<DVector<f64>>,
}

/// A solved signature in a fold.
#[derive(Clone, Debug)]
pub struct Solution {
    /// Signature coefficients `p` (length `r`).
    pub p: DVector<f64>,
    /// The ridge strength `ρ` used.
    pub rho: f64,
}

/// Hyper-parameters chosen by inner leave-one-out.
#[derive(Clone, Debug, PartialEq)]
pub struct Selection {
    /// Relative ridge strength.
    pub rho: f64,
    /// Residual-transfer weight per cell (0 for observed cells).
    pub lambda: Vec<f64>,
}

/// The eigen-decomposition of a ridge system `M = B Bᵀ`: what its solves for any right-hand side
/// and ridge strength share. Directions with eigenvalue `≤ PINV_RCOND² · max` are dropped (the
/// pseudo-inverse's rule, squared because `M`'s eigenvalues are squared singular values).
#[derive(Clone, Debug)]
struct RidgeEigen {
    /// `trace(M)/r`, the unit of the ridge strength.
    trace: f64,
    /// The kept eigenvalues, with the index of their eigenvector.
    kept: Vec<(f64, usize)>,
    /// The eigenvectors as columns.
    vectors: DMatrix<f64>,
}

impl RidgeEigen {
    /// Decomposes `M`.
    fn new(m: &DMatrix<f64>) -> RidgeEigen {
        let r = m.nrows();
        let (values, vectors) = symmetric_eigen(m.clone());
        let max = values.first().copied().unwrap_or(0.0).max(0.0);
        let kept = values
            .iter()
            .enumerate()
            .filter(|(_, &s)| s > PINV_RCOND * PINV_RCOND * max && s > 0.0)
            .map(|(k, &s)| (s, k))
            .collect();
        RidgeEigen {
            trace: m.trace().max(0.0) / r.max(1) as f64,
            kept,
            vectors,
        }
    }

    /// Solves for right-hand side `b` and every `ρ` of `rhos`.
    fn solve_many(&self, b: &DVector<f64>, rhos: &[f64]) -> Vec<DVector<f64>> {
        let projected: Vec<(f64, f64, usize)> = self
            .kept
            .iter()
            .map(|&(s, k)| (s, self.vectors.column(k).dot(b), k))
            .collect();
        rhos.iter()
            .map(|&rho| {
                let mu = rho * self.trace;
                let mut p = DVector::zeros(self.vectors.nrows());
                for &(s, ub, k) in &projected {
                    p.axpy(ub / (s + mu), &self.vectors.column(k), 1.0);
                }
                p
            })
            .collect()
    }
}

impl Fold {
    /// Fits the model on training rows: `ids[t][c]` is the vector of row `t`, cell `c` in `k`.
    pub fn new(
        k: &DMatrix<f64>,
        ids: Vec<Vec<usize>>,
        opts: FoldOptions,
    ) -> Result<Fold, ModelError> {
        let rows = ids.len();
        let cells = ids.first().map_or(0, Vec::len);
        let m = k.nrows();
        if rows == 0 || cells == 0 {
            return Err(ModelError::Corpus(
                "a fold needs at least one row and one cell".into(),
            ));
        }
        if ids.iter().any(|r| r.len() != cells) || ids.iter().flatten().any(|&j| j >= m) {
            return Err(ModelError::Corpus(
                "fold cell indices do not fit the Gram matrix".into(),
            ));
        }
        let inv = 1.0 / rows as f64;
        let (mu, mm) = if opts.centred {
            let mu: Vec<Vec<f64>> = (0..cells)
                .map(|c| {
                    (0..m)
                        .map(|j| ids.iter().map(|r| k[(r[c], j)]).sum::<f64>() * inv)
                        .collect()
                })
                .collect();
            let mm = DMatrix::from_fn(cells, cells, |c, d| {
                ids.iter().map(|r| mu[d][r[c]]).sum::<f64>() * inv
            });
            (mu, mm)
        } else {
            (Vec::new(), DMatrix::zeros(cells, cells))
        };
        let mut fold = Fold {
            ids,
            m,
            centred: opts.centred,
            mu,
            mm,
            p: DMatrix::zeros(0, 0),
            pi: DMatrix::identity(cells, cells),
            projected: false,
            bb: Vec::new(),
            systems: Vec::new(),
        };
        // Centred Gram of the model cells, as blocks kc[c][c'] (rows × rows).
        let kc: Vec<DMatrix<f64>> = (0..cells * cells)
            .map(|cc| fold.centred_block(k, cc / cells, cc % cells))
            .collect();
        let mut gram_rows = DMatrix::zeros(rows, rows);
        for c in 0..cells {
            gram_rows += &kc[c * cells + c];
        }
        let gram_cells = DMatrix::from_fn(cells, cells, |c, d| kc[c * cells + d].trace());
        let r = opts.row_rank.map_or(rows, |r| r.min(rows));
        let (_, pv) = symmetric_eigen(gram_rows);
        fold.p = pv.columns(0, r).into_owned();
        if let Some(q) = opts.cell_rank.filter(|&q| q < cells) {
            let (_, av) = symmetric_eigen(gram_cells);
            let aq = av.columns(0, q);
            fold.pi = mul(&aq.into_owned(), &aq.transpose());
            fold.projected = true;
        }
        // bb[c][c'] = Pᵀ W_{c,c'} P with W_{c,c'} = Σ_{a,b} Π[c,a] Π[c',b] kc[a][b]: project every
        // block to r × r first, then mix the cells one index at a time (separable, in place).
        let pt = fold.p.transpose();
        let kp: Vec<DMatrix<f64>> = kc.iter().map(|m| mul(&mul(&pt, m), &fold.p)).collect();
        fold.bb = if fold.projected {
            let r = fold.p.ncols();
            let mix = |src: &[DMatrix<f64>], first: bool| {
                let mut out = vec![DMatrix::zeros(r, r); cells * cells];
                for c in 0..cells {
                    for d in 0..cells {
                        for a in 0..cells {
                            // First pass mixes the left cell index, the second the right one.
                            let (f, from) = if first {
                                (fold.pi[(c, a)], &src[a * cells + d])
                            } else {
                                (fold.pi[(d, a)], &src[c * cells + a])
                            };
                            if f != 0.0 {
                                let dst = out[c * cells + d].as_mut_slice();
                                for (o, v) in dst.iter_mut().zip(from.as_slice()) {
                                    *o += f * v;
                                }
                            }
                        }
                    }
                }
                out
            };
            mix(&mix(&kp, true), false)
        } else {
            kp
        };
        Ok(fold)
    }

    /// Returns the number of cells.
    pub fn cells(&self) -> usize {
        self.pi.nrows()
    }

    /// Returns the number of training rows.
    pub fn rows(&self) -> usize {
        self.ids.len()
    }

    /// Returns the centred inner products of the training vectors of cells `c` and `d`, entry
    /// `(t, u)` being [`Fold::cip`] of row `t`'s vector of `c` and row `u`'s of `d`.
    fn centred_block(&self, k: &DMatrix<f64>, c: usize, d: usize) -> DMatrix<f64> {
        let rows = self.rows();
        let left: Vec<usize> = self.ids.iter().map(|r| r[c]).collect();
        let mut block = DMatrix::zeros(rows, rows);
        for (col, row) in block.as_mut_slice().chunks_exact_mut(rows).zip(&self.ids) {
            let j = row[d];
            let kj = k.column(j);
            if self.centred {
                let (mu_c, mu_d, mm) = (self.mu[c][j], &self.mu[d], self.mm[(c, d)]);
                for (x, &i) in col.iter_mut().zip(&left) {
                    *x = kj[i] - mu_c - mu_d[i] + mm;
                }
            } else {
                for (x, &i) in col.iter_mut().zip(&left) {
                    *x = kj[i];
                }
            }
        }
        block
    }

    /// Returns the centred inner product `⟨x_i − m_c, x_j − m_d⟩` (plain `K[i, j]` uncentred).
    pub fn cip(&self, k: &DMatrix<f64>, i: usize, c: usize, j: usize, d: usize) -> f64 {
        if self.centred {
            k[(i, j)] - self.mu[c][j] - self.mu[d][i] + self.mm[(c, d)]
        } else {
            k[(i, j)]
        }
    }

    /// Prepares vector `j` as data of cell `cell` (centred by that cell's mean).
    pub fn query(&self, k: &DMatrix<f64>, j: usize, cell: usize) -> Result<Query, ModelError> {
        let (rows, cells) = (self.rows(), self.cells());
        if k.shape() != (self.m, self.m) {
            return Err(ModelError::Corpus(format!(
                "Gram matrix is {}×{}, the fold was built on {}×{}",
                k.nrows(),
                k.ncols(),
                self.m,
                self.m
            )));
        }
        check_index("vector", j, self.m)?;
        check_index("cell", cell, cells)?;
        // q[(t, a)] = ⟨x̄_{t,a}, ȳ⟩, then by[c] = Pᵀ Σ_a Π[c,a] q[:, a].
        let q = DMatrix::from_fn(rows, cells, |t, a| self.cip(k, self.ids[t][a], a, j, cell));
        let qp = if self.projected {
            &q * self.pi.transpose()
        } else {
            q
        };
        let by = (0..cells)
            .map(|c| self.p.transpose() * qp.column(c))
            .collect();
        Ok(Query { j, cell, by })
    }

    /// Checks that queries were prepared by a fold of this shape.
    fn check_queries(&self, observed: &[&Query]) -> Result<(), ModelError> {
        let r = self.p.ncols();
        let cells = self.cells();
        let bad = |q: &&Query| q.by.len() != cells || q.by.iter().any(|b| b.len() != r);
        if observed.iter().any(bad) {
            return Err(ModelError::Corpus(
                "a query was prepared by a fold of another shape".into(),
            ));
        }
        Ok(())
    }

    /// Checks a target cell and a solution against this fold.
    fn check_solution(&self, sol: &Solution, e: usize) -> Result<(), ModelError> {
        check_index("target cell", e, self.cells())?;
        if sol.p.len() != self.p.ncols() {
            return Err(ModelError::Dimension {
                what: "fold signature".into(),
                expected: self.p.ncols(),
                found: sol.p.len(),
            });
        }
        Ok(())
    }

    fn bb(&self, c: usize, d: usize) -> &DMatrix<f64> {
        &self.bb[c * self.cells() + d]
    }

    /// Solves the signature from observed queries (eq. 7 with one, eq. 8 with several).
    pub fn solve(&self, observed: &[&Query], rho: f64) -> Result<Solution, ModelError> {
        self.check_queries(observed)?;
        let p = self
            .system(observed)
            .solve_many(&self.right_hand_side(observed), &[rho])
            .pop()
            .ok_or_else(|| ModelError::Numeric("no solution".into()))?;
        Ok(Solution { p, rho })
    }

    /// Decomposes the ridge systems of the observed cell sets `sets` ahead, for a fold that
    /// solves them many times (an inner fold shared by several selections).
    pub fn prepare(&mut self, sets: &[Vec<usize>]) {
        let systems = sets
            .iter()
            .filter(|cells| cells.iter().all(|&c| c < self.cells()))
            .map(|cells| (cells.clone(), self.decompose(cells)))
            .collect();
        self.systems = systems;
    }

    /// Returns the ridge system `M = Σ_O B_c B_cᵀ` of the observed queries' cells, decomposed.
    fn system(&self, observed: &[&Query]) -> Cow<'_, RidgeEigen> {
        let cells: Vec<usize> = observed.iter().map(|q| q.cell).collect();
        match self.systems.iter().find(|(c, _)| *c == cells) {
            Some((_, system)) => Cow::Borrowed(system),
            None => Cow::Owned(self.decompose(&cells)),
        }
    }

    /// Returns the decomposed ridge system of observed cells `cells` (checked).
    fn decompose(&self, cells: &[usize]) -> RidgeEigen {
        let r = self.p.ncols();
        let mut m = DMatrix::zeros(r, r);
        for &c in cells {
            m += self.bb(c, c);
        }
        RidgeEigen::new(&m)
    }

    /// Returns `b = Σ_O B_c ȳ_c`, the right-hand side of the observed queries' system.
    fn right_hand_side(&self, observed: &[&Query]) -> DVector<f64> {
        let mut b = DVector::zeros(self.p.ncols());
        for q in observed {
            b += &q.by[q.cell];
        }
        b
    }

    /// Returns the synthesized motion for cell `e` as coefficients over the `m` vectors:
    /// mean + `B_eᵀ p` + `λ` × mean residual of the observed motions.
    pub fn coefficients(
        &self,
        observed: &[&Query],
        sol: &Solution,
        e: usize,
        lambda: f64,
    ) -> Result<Vec<f64>, ModelError> {
        let mut coef = self.base_coefficients(sol, e)?;
        if lambda != 0.0 {
            let residual = self.residual_coefficients(observed, sol)?;
            for (c, r) in coef.iter_mut().zip(residual) {
                *c += lambda * r;
            }
        }
        Ok(coef)
    }

    /// Returns mean + `B_eᵀ p` (the synthesized motion without transfer) as coefficients.
    pub fn base_coefficients(&self, sol: &Solution, e: usize) -> Result<Vec<f64>, ModelError> {
        self.check_solution(sol, e)?;
        let mut coef = vec![0.0; self.m];
        let w = &self.p * &sol.p;
        self.add_basis(&mut coef, &w, e, 1.0);
        self.add_mean(&mut coef, e, 1.0);
        Ok(coef)
    }

    /// Returns the row weights `w` of a solution when every cell's synthesis without transfer is
    /// `Σ_t w_t x_{t,e}`, the same weights for every cell `e` (at full cell rank); `None` when
    /// the cell projection mixes cells.
    pub fn row_weights(&self, sol: &Solution) -> Result<Option<Vec<f64>>, ModelError> {
        self.check_solution(sol, 0)?;
        if self.projected {
            return Ok(None);
        }
        let w = &self.p * &sol.p;
        let (wbar, mean) = if self.centred {
            (w.mean(), 1.0 / self.rows() as f64)
        } else {
            (0.0, 0.0)
        };
        Ok(Some(w.iter().map(|x| x - wbar + mean).collect()))
    }

    /// Returns the mean residual of the observed motions, `mean_O (ȳ_c − B_cᵀ p)`, as coefficients.
    pub fn residual_coefficients(
        &self,
        observed: &[&Query],
        sol: &Solution,
    ) -> Result<Vec<f64>, ModelError> {
        self.check_queries(observed)?;
        if sol.p.len() != self.p.ncols() {
            return self.check_solution(sol, 0).map(|_| Vec::new());
        }
        let mut coef = vec![0.0; self.m];
        if observed.is_empty() {
            return Ok(coef);
        }
        let w = &self.p * &sol.p;
        let f = 1.0 / observed.len() as f64;
        for q in observed {
            coef[q.j] += f;
            self.add_mean(&mut coef, q.cell, -f);
            self.add_basis(&mut coef, &w, q.cell, -f);
        }
        Ok(coef)
    }

    /// Adds `f · Σ_t w_t c̃_{t,e}` (the basis part `B_eᵀ p` with `w = P p`).
    fn add_basis(&self, coef: &mut [f64], w: &DVector<f64>, e: usize, f: f64) {
        let wbar = if self.centred { w.mean() } else { 0.0 };
        for a in 0..self.cells() {
            let pa = self.pi[(e, a)];
            if pa == 0.0 {
                continue;
            }
            for (t, r) in self.ids.iter().enumerate() {
                coef[r[a]] += f * pa * (w[t] - wbar);
            }
        }
    }

    /// Adds `f · m_e` (nothing when not centred).
    fn add_mean(&self, coef: &mut [f64], e: usize, f: f64) {
        if self.centred {
            let g = f / self.rows() as f64;
            for r in &self.ids {
                coef[r[e]] += g;
            }
        }
    }
}

/// Returns an index error unless `i < len`.
fn check_index(what: &str, i: usize, len: usize) -> Result<(), ModelError> {
    if i < len {
        Ok(())
    } else {
        Err(ModelError::Index {
            what: what.into(),
            index: i,
            len,
        })
    }
}

/// The parts of the error terms of one observed set that do not depend on the signature (see
/// [`InnerFolds::select`]): with `v` the mean residual over the observed set,
/// `‖v‖² = vv0 − p·vv1 + pᵀ vv2 p`, and per target `‖u‖²` and `⟨u, v⟩` likewise, so that every
/// ridge strength and target costs a few `r × r` forms.
struct CaseTerms<'a> {
    vv: (f64, DVector<f64>, DMatrix<f64>),
    /// Per target: `(uu0, uu1, uu2 = BB[e][e], uv0, uv1, uv2)`.
    targets: Vec<TargetTerms<'a>>,
}

/// The error terms of one target (see [`CaseTerms`]).
type TargetTerms<'a> = (
    f64,
    &'a DVector<f64>,
    &'a DMatrix<f64>,
    f64,
    DVector<f64>,
    DMatrix<f64>,
);

impl<'a> CaseTerms<'a> {
    fn new(
        fold: &'a Fold,
        k: &DMatrix<f64>,
        observed: &[&Query],
        targets: &[(usize, &'a Query)],
    ) -> CaseTerms<'a> {
        let r = fold.p.ncols();
        let n = observed.len().max(1) as f64;
        let mut vv0 = 0.0;
        let mut vv1 = DVector::zeros(r);
        let mut vv2 = DMatrix::zeros(r, r);
        for a in observed {
            for b in observed {
                vv0 += fold.cip(k, a.j, a.cell, b.j, b.cell);
                vv1 += &b.by[a.cell];
                vv1 += &a.by[b.cell];
                vv2 += fold.bb(a.cell, b.cell);
            }
        }
        let f = 1.0 / (n * n);
        let targets = targets
            .iter()
            .map(|&(e, z)| {
                let mut uv0 = 0.0;
                let mut uv1 = DVector::zeros(r);
                let mut uv2 = DMatrix::zeros(r, r);
                for a in observed {
                    uv0 -= fold.cip(k, z.j, e, a.j, a.cell);
                    uv1 += &a.by[e];
                    uv1 += &z.by[a.cell];
                    uv2 -= fold.bb(e, a.cell);
                }
                (
                    fold.cip(k, z.j, e, z.j, e),
                    &z.by[e],
                    fold.bb(e, e),
                    uv0 / n,
                    uv1 / n,
                    uv2 / n,
                )
            })
            .collect();
        CaseTerms {
            vv: (vv0 * f, vv1 * f, vv2 * f),
            targets,
        }
    }

    /// Returns `‖v‖²` for signature `p` (the same for every target).
    fn vv(&self, p: &DVector<f64>) -> f64 {
        let (vv0, vv1, vv2) = &self.vv;
        vv0 - p.dot(vv1) + p.dot(&(vv2 * p))
    }

    /// Returns `(‖u‖², ⟨u, v⟩)` of target `t` for signature `p`.
    fn target(&self, p: &DVector<f64>, t: usize) -> (f64, f64) {
        let (uu0, uu1, uu2, uv0, uv1, uv2) = &self.targets[t];
        (
            p.dot(&(*uu2 * p)) - 2.0 * p.dot(uu1) + uu0,
            uv1.dot(p) + p.dot(&(uv2 * p)) + uv0,
        )
    }
}

/// The ridge strengths to try and how the transfer weight is chosen, from model options.
fn ridge_candidates(ridge: Ridge) -> Vec<f64> {
    match ridge {
        Ridge::None => vec![0.0],
        Ridge::Fixed(r) => vec![r],
        Ridge::Auto => RIDGE_GRID.to_vec(),
    }
}

/// Returns whether the options need inner leave-one-out selection.
pub fn needs_selection(options: &ModelOptions) -> bool {
    options.ridge == Ridge::Auto || options.transfer == Transfer::Auto
}

/// Inner folds over a set of training rows: one fold per left-out row, kept for reuse.
#[derive(Clone, Debug)]
pub struct InnerFolds {
    /// Per left-out row, the fold on the other rows and the left-out row's vectors as queries of
    /// their own cells.
    folds: Vec<(Arc<Fold>, Vec<Query>)>,
}

impl InnerFolds {
    /// Builds one fold per training row left out.
    pub fn new(
        k: &DMatrix<f64>,
        ids: &[Vec<usize>],
        opts: FoldOptions,
    ) -> Result<InnerFolds, ModelError> {
        if ids.len() < 2 {
            return Err(ModelError::Options(format!(
                "choosing ridge or transfer by inner leave-one-out needs at least 2 training rows, got {}",
                ids.len()
            )));
        }
        let folds = (0..ids.len())
            .map(|t| {
                let others = ids
                    .iter()
                    .enumerate()
                    .filter(|(u, _)| *u != t)
                    .map(|(_, r)| r.clone())
                    .collect();
                Ok((ids[t].clone(), Arc::new(Fold::new(k, others, opts)?)))
            })
            .collect::<Result<_, ModelError>>()?;
        InnerFolds::from_folds(k, folds)
    }

    /// Wraps inner folds built elsewhere: per left-out row, its vectors (one per cell) and the
    /// fold on the other rows (which may be shared with other selections).
    pub fn from_folds(
        k: &DMatrix<f64>,
        folds: Vec<(Vec<usize>, Arc<Fold>)>,
    ) -> Result<InnerFolds, ModelError> {
        let folds = folds
            .into_iter()
            .map(|(own, fold)| {
                if own.len() != fold.cells() {
                    return Err(ModelError::Corpus(format!(
                        "a left-out row of {} vectors for a fold of {} cells",
                        own.len(),
                        fold.cells()
                    )));
                }
                let queries = (0..fold.cells())
                    .map(|c| fold.query(k, own[c], c))
                    .collect::<Result<_, _>>()?;
                Ok((fold, queries))
            })
            .collect::<Result<_, ModelError>>()?;
        Ok(InnerFolds { folds })
    }

    /// Chooses `ρ` and the per-target `λ` for an observed set of cells by leave-one-row-out
    /// squared error (the feature-space proxy of MPJPE): with `u` the synthesis of a left-out
    /// target without transfer minus its truth and `v` the mean residual of the observed motions,
    /// the error of transfer weight `λ` is `‖u + λ v‖²`, summed over the inner folds.
    pub fn select(
        &self,
        k: &DMatrix<f64>,
        observed: &[usize],
        ridge: Ridge,
        transfer: Transfer,
    ) -> Result<Selection, ModelError> {
        let cells = self.folds.first().map_or(0, |(f, _)| f.cells());
        let rhos = ridge_candidates(ridge);
        let targets: Vec<usize> = (0..cells).filter(|e| !observed.contains(e)).collect();
        // acc[ρ][e] = Σ over inner folds of (‖u‖², ⟨u, v⟩, ‖v‖²).
        let mut acc = vec![vec![(0.0, 0.0, 0.0); cells]; rhos.len()];
        for (fold, queries) in &self.folds {
            let obs: Vec<&Query> = observed.iter().filter_map(|&c| queries.get(c)).collect();
            fold.check_queries(&obs)?;
            let pairs: Vec<(usize, &Query)> = targets.iter().map(|&e| (e, &queries[e])).collect();
            let terms = CaseTerms::new(fold, k, &obs, &pairs);
            let signatures = fold
                .system(&obs)
                .solve_many(&fold.right_hand_side(&obs), &rhos);
            for (a, p) in acc.iter_mut().zip(&signatures) {
                let vv = terms.vv(p);
                for (t, &e) in targets.iter().enumerate() {
                    let (uu, uv) = terms.target(p, t);
                    a[e].0 += uu;
                    a[e].1 += uv;
                    a[e].2 += vv;
                }
            }
        }
        let mut best: Option<(f64, Selection)> = None;
        for (a, &rho) in acc.iter().zip(&rhos) {
            let mut total = 0.0;
            let mut lambda = vec![0.0; cells];
            for &e in &targets {
                let (uu, uv, vv) = a[e];
                let l = match transfer {
                    Transfer::None => 0.0,
                    Transfer::Fixed(l) => l,
                    Transfer::Auto if vv > 0.0 => (-uv / vv).clamp(0.0, TRANSFER_MAX),
                    Transfer::Auto => 0.0,
                };
                lambda[e] = l;
                total += uu + 2.0 * l * uv + l * l * vv;
            }
            if best.as_ref().map_or(true, |(t, _)| total < *t) {
                best = Some((total, Selection { rho, lambda }));
            }
        }
        Ok(best.map_or(
            Selection {
                rho: 0.0,
                lambda: vec![0.0; cells],
            },
            |(_, s)| s,
        ))
    }
}
