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
use std::sync::{Arc, Mutex, OnceLock};

use nalgebra::{DMatrix, DVector};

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
    /// The kept cell factor `A_q` (`C × q`, `Π = A_q A_qᵀ`) when `Π` is a proper projection (a
    /// truncated cell rank), not the identity.
    aq: Option<DMatrix<f64>>,
    /// `bb[c * C + c'] = ⟨B_c, B_c'⟩` as an `r × r` matrix (rows of `B_c` are basis motions).
    bb: Vec<DMatrix<f64>>,
    /// The ridge systems solved so far.
    systems: Systems,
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

/// Sorted (non-increasing) eigen-decomposition of a symmetric matrix.
pub(crate) fn sorted_eigen(m: DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    crate::linalg::symmetric_eigen(m)
}

/// The eigen-decomposition of a ridge system `M = B Bᵀ`: what its solves for any right-hand side
/// and ridge strength share. Directions with eigenvalue `≤ PINV_RCOND² · max` are dropped (the
/// pseudo-inverse's rule, squared because `M`'s eigenvalues are squared singular values).
#[derive(Debug)]
pub(crate) struct RidgeEigen {
    /// `trace(M)/r`, the unit of the ridge strength.
    trace: f64,
    /// The kept eigenvalues, with the index of their eigenvector.
    kept: Vec<(f64, usize)>,
    /// The eigenvectors as columns.
    vectors: DMatrix<f64>,
}

impl RidgeEigen {
    /// Decomposes `M`.
    pub(crate) fn new(m: &DMatrix<f64>) -> RidgeEigen {
        let r = m.nrows();
        let (values, vectors) = sorted_eigen(m.clone());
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
    pub(crate) fn solve_many(&self, b: &DVector<f64>, rhos: &[f64]) -> Vec<DVector<f64>> {
        let projected = self.project(b);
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

    /// Writes the solutions for right-hand side `b` and the `L` strengths `rhos` to `ps`,
    /// interleaved (entry `i` of lane `l` is `p_i` for `rhos[l]`), with the operations of
    /// [`RidgeEigen::solve_many`].
    fn solve_lanes<const L: usize>(
        &self,
        b: &DVector<f64>,
        rhos: &[f64; L],
        ps: &mut Vec<[f64; L]>,
    ) {
        ps.clear();
        ps.resize(self.vectors.nrows(), [0.0; L]);
        for (s, ub, k) in self.project(b) {
            let f = rhos.map(|rho| ub / (s + rho * self.trace));
            for (p, v) in ps.iter_mut().zip(self.vectors.column(k).iter()) {
                for (p, f) in p.iter_mut().zip(&f) {
                    *p += f * v;
                }
            }
        }
    }

    /// Returns `(value, ⟨vector, b⟩, index)` of every kept direction.
    fn project(&self, b: &DVector<f64>) -> Vec<(f64, f64, usize)> {
        self.kept
            .iter()
            .map(|&(s, k)| (s, self.vectors.column(k).dot(b), k))
            .collect()
    }
}

/// Most systems a fold keeps (one per observed set met; a table meets at most one per cell and
/// scheme, an interactive model may meet many).
const SYSTEMS_KEPT: usize = 64;

/// The ridge system of a fold for one observed set of cells, and what of its error terms depends
/// on the cells only: `M = Σ_O B_c B_cᵀ` is not a function of the observed vectors, so every
/// held-out row, ridge strength and model variant solving on the fold shares it.
#[derive(Debug)]
struct System {
    /// The decomposition of `M`.
    eigen: RidgeEigen,
    /// The error terms' matrices, built when inner leave-one-out first needs them.
    forms: OnceLock<CellForms>,
}

/// The signature-independent matrices of the error terms of an observed set of `n` cells `O`
/// (see [`CaseTerms`]): `vv2 = Σ_{a,b ∈ O} BB[a][b] / n²` and, per cell `e` not in `O`,
/// `uv2[e] = −Σ_{a ∈ O} BB[e][a] / n`.
#[derive(Debug)]
struct CellForms {
    vv2: DMatrix<f64>,
    uv2: Vec<Option<DMatrix<f64>>>,
}

impl CellForms {
    fn new(fold: &Fold, cells: &[usize]) -> CellForms {
        let r = fold.p.ncols();
        let mut vv2 = DMatrix::zeros(r, r);
        for &a in cells {
            for &b in cells {
                vv2 += fold.bb(a, b);
            }
        }
        let n = cells.len().max(1) as f64;
        let uv2 = (0..fold.cells())
            .map(|e| (!cells.contains(&e)).then(|| CellForms::target(fold, cells, e)))
            .collect();
        CellForms {
            vv2: vv2 * (1.0 / (n * n)),
            uv2,
        }
    }

    /// Returns `uv2` of target `e` for the observed `cells`.
    fn target(fold: &Fold, cells: &[usize], e: usize) -> DMatrix<f64> {
        let r = fold.p.ncols();
        let mut uv2 = DMatrix::zeros(r, r);
        for &a in cells {
            uv2 -= fold.bb(e, a);
        }
        uv2 / cells.len().max(1) as f64
    }
}

/// The systems a fold has met, by observed cells (in the order they were summed). Clones of a
/// fold share the store: the fold's `bb`, all a system depends on, never changes after
/// [`Fold::new`].
#[derive(Clone, Debug, Default)]
struct Systems(Arc<Mutex<Vec<CellsSystem>>>);

/// A system with the observed cells it is of.
type CellsSystem = (Vec<usize>, Arc<System>);

impl Systems {
    /// Returns the system of `cells`, decomposing `build()` the first time.
    fn get(&self, cells: &[usize], build: impl FnOnce() -> DMatrix<f64>) -> Arc<System> {
        let mut kept = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, e)) = kept.iter().find(|(c, _)| c == cells) {
            return Arc::clone(e);
        }
        let system = Arc::new(System {
            eigen: RidgeEigen::new(&build()),
            forms: OnceLock::new(),
        });
        if kept.len() == SYSTEMS_KEPT {
            kept.remove(0);
        }
        kept.push((cells.to_vec(), Arc::clone(&system)));
        system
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
            aq: None,
            bb: Vec::new(),
            systems: Systems::default(),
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
        let (_, pv) = sorted_eigen(gram_rows);
        fold.p = pv.columns(0, r).into_owned();
        if let Some(q) = opts.cell_rank.filter(|&q| q < cells) {
            let (_, av) = sorted_eigen(gram_cells);
            let aq = av.columns(0, q).into_owned();
            fold.pi = mul(&aq, &aq.transpose());
            fold.aq = Some(aq);
        }
        // bb[c][c'] = Pᵀ W_{c,c'} P with W_{c,c'} = Σ_{a,b} Π[c,a] Π[c',b] kc[a][b]: project every
        // block to r × r first, then mix the cells one index at a time (separable, in place).
        let pt = fold.p.transpose();
        let kp: Vec<DMatrix<f64>> = kc.iter().map(|m| mul(&mul(&pt, m), &fold.p)).collect();
        fold.bb = if fold.is_projected() {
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
        let qp = if self.is_projected() {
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
        self.solve_many(observed, &[rho])?
            .pop()
            .ok_or_else(|| ModelError::Numeric("no solution".into()))
    }

    /// Solves the signature for several ridge strengths at once (one eigen-decomposition).
    pub fn solve_many(
        &self,
        observed: &[&Query],
        rhos: &[f64],
    ) -> Result<Vec<Solution>, ModelError> {
        self.check_queries(observed)?;
        Ok(self.solve_system(&self.system(observed), observed, rhos))
    }

    /// Returns the ridge system of the observed queries' cells (queries checked).
    fn system(&self, observed: &[&Query]) -> Arc<System> {
        let cells: Vec<usize> = observed.iter().map(|q| q.cell).collect();
        self.systems.get(&cells, || {
            let r = self.p.ncols();
            let mut m = DMatrix::zeros(r, r);
            for &c in &cells {
                m += self.bb(c, c);
            }
            m
        })
    }

    /// Solves the system of the observed queries for every ridge strength of `rhos`.
    fn solve_system(&self, system: &System, observed: &[&Query], rhos: &[f64]) -> Vec<Solution> {
        system
            .eigen
            .solve_many(&self.right_hand_side(observed), rhos)
            .into_iter()
            .zip(rhos)
            .map(|(p, &rho)| Solution { p, rho })
            .collect()
    }

    /// Returns `b = Σ_O B_c ȳ_c`, the right-hand side of the observed queries' system.
    fn right_hand_side(&self, observed: &[&Query]) -> DVector<f64> {
        let mut b = DVector::zeros(self.p.ncols());
        for q in observed {
            b += &q.by[q.cell];
        }
        b
    }

    /// Returns the cell forms of a system of the observed queries.
    fn forms<'a>(&self, system: &'a System, observed: &[&Query]) -> &'a CellForms {
        system.forms.get_or_init(|| {
            let cells: Vec<usize> = observed.iter().map(|q| q.cell).collect();
            CellForms::new(self, &cells)
        })
    }

    /// Returns `(‖u‖², ⟨u, v⟩, ‖v‖²)` for target cell `e` with truth `z`: `u` is the synthesized
    /// motion without transfer minus the truth, `v` the mean residual of the observed motions.
    pub fn error_terms(
        &self,
        k: &DMatrix<f64>,
        observed: &[&Query],
        sol: &Solution,
        e: usize,
        z: &Query,
    ) -> Result<(f64, f64, f64), ModelError> {
        self.check_solution(sol, e)?;
        self.check_queries(observed)?;
        self.check_queries(&[z])?;
        let system = self.system(observed);
        let terms = CaseTerms::new(self, self.forms(&system, observed), k, observed, &[(e, z)]);
        let p: Vec<[f64; 1]> = sol.p.iter().map(|&x| [x]).collect();
        let ([uu], [uv]) = terms.target(&p, 0);
        Ok((uu, uv, terms.vv(&p)[0]))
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

    /// Returns whether the cell projection is a proper projection (a truncated cell rank).
    pub fn is_projected(&self) -> bool {
        self.aq.is_some()
    }

    /// Returns the kept cell factor `A_q` (`C × q`, `Π = A_q A_qᵀ`) of a projected fold.
    pub fn cell_factor(&self) -> Option<&DMatrix<f64>> {
        self.aq.as_ref()
    }

    /// Returns the row weights of a solution's basis term, `u_t = w_t − w̄` (`w = P p`, `w̄` its
    /// mean when centred, else 0): `B_eᵀ p = Σ_a Π[e,a] Σ_t u_t x_{t,a}`.
    pub fn basis_weights(&self, sol: &Solution) -> Result<Vec<f64>, ModelError> {
        self.check_solution(sol, 0)?;
        let w = &self.p * &sol.p;
        let wbar = if self.centred { w.mean() } else { 0.0 };
        Ok(w.iter().map(|x| x - wbar).collect())
    }

    /// Returns the training mean `m_e` of cell `e` as coefficients (zero when not centred).
    pub fn mean_coefficients(&self, e: usize) -> Vec<f64> {
        let mut coef = vec![0.0; self.m];
        if e < self.cells() {
            self.add_mean(&mut coef, e, 1.0);
        }
        coef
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

/// Ridge strengths whose error terms are evaluated together, one lane each: their operations are
/// independent, so they run interleaved (an `f64x2` per operation in WebAssembly).
const LANES: usize = 2;

/// Returns `pᵀ M p` for the `L` vectors `p` of `ps` at once (`ps[i][l]`: entry `i` of vector `l`),
/// each summed column by column, `Σ_j (Σ_i M[i, j] p_i) p_j`, from 0 in index order. The inner sums
/// of four columns run side by side (independent chains of additions).
fn quads<const L: usize>(m: &DMatrix<f64>, ps: &[[f64; L]]) -> [f64; L] {
    let (r, a) = (ps.len(), m.as_slice());
    let mut sum = [0.0; L];
    let mut add = |inner: &[f64; L], pj: &[f64; L]| {
        for ((s, i), p) in sum.iter_mut().zip(inner).zip(pj) {
            *s += i * p;
        }
    };
    let mut j = 0;
    while j + 4 <= r {
        let mut inner = [[0.0; L]; 4];
        for (i, pi) in ps.iter().enumerate() {
            for (q, s) in inner.iter_mut().enumerate() {
                let c = a[i + (j + q) * r];
                for (s, p) in s.iter_mut().zip(pi) {
                    *s += c * p;
                }
            }
        }
        for (q, s) in inner.iter().enumerate() {
            add(s, &ps[j + q]);
        }
        j += 4;
    }
    for (col, pj) in a[j * r..].chunks_exact(r.max(1)).zip(&ps[j..]) {
        let mut inner = [0.0; L];
        for (c, pi) in col.iter().zip(ps) {
            for (s, p) in inner.iter_mut().zip(pi) {
                *s += c * p;
            }
        }
        add(&inner, pj);
    }
    sum
}

/// An entry of a vector as every lane of [`lane_dot`] sees it: `[f64; L]` has a value per lane, an
/// `f64` the same for all.
pub(crate) trait LaneEntry<const L: usize> {
    /// Returns the entry in lane `l`.
    fn lane(&self, l: usize) -> f64;
}

impl<const L: usize> LaneEntry<L> for f64 {
    fn lane(&self, _: usize) -> f64 {
        *self
    }
}

impl<const L: usize> LaneEntry<L> for [f64; L] {
    fn lane(&self, l: usize) -> f64 {
        self[l]
    }
}

/// Returns `Σ a_i b_i` per lane, summed as nalgebra's `dot`: eight interleaved partial sums, then
/// the tail.
pub(crate) fn lane_dot<const L: usize, B: LaneEntry<L>>(a: &[[f64; L]], b: &[B]) -> [f64; L] {
    let n = a.len().min(b.len());
    let mut acc = [[0.0; L]; 8];
    let mut i = 0;
    while n - i >= 8 {
        for (k, s) in acc.iter_mut().enumerate() {
            for (l, (s, x)) in s.iter_mut().zip(&a[i + k]).enumerate() {
                *s += x * b[i + k].lane(l);
            }
        }
        i += 8;
    }
    let mut res = [0.0; L];
    for p in 0..4 {
        for ((r, x), y) in res.iter_mut().zip(&acc[p]).zip(&acc[p + 4]) {
            *r += x + y;
        }
    }
    for k in i..n {
        for (l, (r, x)) in res.iter_mut().zip(&a[k]).enumerate() {
            *r += x * b[k].lane(l);
        }
    }
    res
}

/// Per target of a case: `(uu0, uu1, uu2 = BB[e][e], uv0, uv1, uv2)`.
type TargetTerms<'a> = (
    f64,
    &'a DVector<f64>,
    &'a DMatrix<f64>,
    f64,
    DVector<f64>,
    Cow<'a, DMatrix<f64>>,
);

/// The parts of the error terms of one observed set that do not depend on the signature, summed
/// once so that every ridge strength and target costs a few `r × r` forms (see
/// [`Fold::error_terms`]): with `v` the mean residual over the observed set,
/// `‖v‖² = vv0 − p·vv1 + pᵀ vv2 p`, and per target `‖u‖²` and `⟨u, v⟩` likewise. The matrices
/// are the fold's and its system's ([`CellForms`]).
struct CaseTerms<'a> {
    vv: (f64, DVector<f64>, &'a DMatrix<f64>),
    targets: Vec<TargetTerms<'a>>,
}

impl<'a> CaseTerms<'a> {
    fn new(
        fold: &'a Fold,
        forms: &'a CellForms,
        k: &DMatrix<f64>,
        observed: &[&Query],
        targets: &[(usize, &'a Query)],
    ) -> CaseTerms<'a> {
        let r = fold.p.ncols();
        let n = observed.len().max(1) as f64;
        let mut vv0 = 0.0;
        let mut vv1 = DVector::zeros(r);
        for a in observed {
            for b in observed {
                vv0 += fold.cip(k, a.j, a.cell, b.j, b.cell);
                vv1 += &b.by[a.cell];
                vv1 += &a.by[b.cell];
            }
        }
        let f = 1.0 / (n * n);
        let targets = targets
            .iter()
            .map(|&(e, z)| {
                let mut uv0 = 0.0;
                let mut uv1 = DVector::zeros(r);
                for a in observed {
                    uv0 -= fold.cip(k, z.j, e, a.j, a.cell);
                    uv1 += &a.by[e];
                    uv1 += &z.by[a.cell];
                }
                let uv2 = match forms.uv2.get(e) {
                    Some(Some(m)) => Cow::Borrowed(m),
                    _ => {
                        let cells: Vec<usize> = observed.iter().map(|q| q.cell).collect();
                        Cow::Owned(CellForms::target(fold, &cells, e))
                    }
                };
                (
                    fold.cip(k, z.j, e, z.j, e),
                    &z.by[e],
                    fold.bb(e, e),
                    uv0 / n,
                    uv1 / n,
                    uv2,
                )
            })
            .collect();
        CaseTerms {
            vv: (vv0 * f, vv1 * f, &forms.vv2),
            targets,
        }
    }

    /// Returns `‖v‖²` for every signature of `ps` (interleaved, see [`RidgeEigen::solve_lanes`];
    /// the same for every target).
    fn vv<const L: usize>(&self, ps: &[[f64; L]]) -> [f64; L] {
        let (vv0, vv1, vv2) = &self.vv;
        let (lin, quad) = (lane_dot(ps, vv1.as_slice()), quads(vv2, ps));
        std::array::from_fn(|l| vv0 - lin[l] + quad[l])
    }

    /// Returns `(‖u‖², ⟨u, v⟩)` of target `t` for every signature of `ps`.
    fn target<const L: usize>(&self, ps: &[[f64; L]], t: usize) -> ([f64; L], [f64; L]) {
        let (uu0, uu1, uu2, uv0, uv1, uv2) = &self.targets[t];
        let (uu_lin, uu_quad) = (lane_dot(ps, uu1.as_slice()), quads(uu2, ps));
        let (uv_lin, uv_quad) = (lane_dot(ps, uv1.as_slice()), quads(uv2, ps));
        (
            std::array::from_fn(|l| uu_quad[l] - 2.0 * uu_lin[l] + uu0),
            std::array::from_fn(|l| uv_lin[l] + uv_quad[l] + uv0),
        )
    }
}

/// The ridge strengths to try and how the transfer weight is chosen, from model options.
pub(crate) fn ridge_candidates(ridge: Ridge) -> Vec<f64> {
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

/// Returns the training rows of the inner fold that leaves row `t` of `ids` out (in order).
pub fn inner_ids(ids: &[Vec<usize>], t: usize) -> Vec<Vec<usize>> {
    ids.iter()
        .enumerate()
        .filter(|(u, _)| *u != t)
        .map(|(_, r)| r.clone())
        .collect()
}

/// Inner folds over a set of training rows: one fold per left-out row, kept for reuse.
#[derive(Clone, Debug)]
pub struct InnerFolds {
    /// `(left-out row's vectors per cell, fold on the others)`.
    pub folds: Vec<(Vec<usize>, Fold)>,
    /// Per fold, the left-out row's vectors as queries of their own cells.
    queries: Vec<Vec<Query>>,
}

impl InnerFolds {
    /// Builds one fold per training row left out.
    pub fn new(
        k: &DMatrix<f64>,
        ids: &[Vec<usize>],
        opts: FoldOptions,
    ) -> Result<InnerFolds, ModelError> {
        let mut folds = Vec::with_capacity(ids.len());
        if ids.len() < 2 {
            return Err(ModelError::Options(format!(
                "choosing ridge or transfer by inner leave-one-out needs at least 2 training rows, got {}",
                ids.len()
            )));
        }
        for t in 0..ids.len() {
            folds.push((ids[t].clone(), Fold::new(k, inner_ids(ids, t), opts)?));
        }
        InnerFolds::from_folds(k, folds)
    }

    /// Wraps already built inner folds: `folds[t]` is `(row t's vectors, the fold on the others)`,
    /// the fold [`InnerFolds::new`] builds on [`inner_ids`]`(ids, t)`.
    pub fn from_folds(
        k: &DMatrix<f64>,
        folds: Vec<(Vec<usize>, Fold)>,
    ) -> Result<InnerFolds, ModelError> {
        let queries = folds
            .iter()
            .map(|(own, fold)| {
                (0..fold.cells())
                    .map(|c| fold.query(k, own[c], c))
                    .collect::<Result<Vec<_>, _>>()
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(InnerFolds { folds, queries })
    }

    /// Chooses `ρ` and the per-target `λ` for an observed set of cells by leave-one-row-out
    /// squared error (the feature-space proxy of MPJPE).
    pub fn select(
        &self,
        k: &DMatrix<f64>,
        observed: &[usize],
        ridge: Ridge,
        transfer: Transfer,
    ) -> Result<Selection, ModelError> {
        let rhos = ridge_candidates(ridge);
        Ok(self.errors(k, observed, &rhos)?.choose(ridge, transfer))
    }

    /// Returns the leave-one-row-out error terms of an observed set for the ridge strengths
    /// `rhos`, from which [`InnerErrors::choose`] picks `ρ` and `λ` under any ridge rule whose
    /// candidates are among them and any transfer rule (each strength's terms are computed on their
    /// own, so they do not depend on which others are asked for).
    pub fn errors(
        &self,
        k: &DMatrix<f64>,
        observed: &[usize],
        rhos: &[f64],
    ) -> Result<InnerErrors, ModelError> {
        let cells = self.folds.first().map_or(0, |(_, f)| f.cells());
        let rhos = rhos.to_vec();
        let mut acc = vec![vec![(0.0, 0.0, 0.0); cells]; rhos.len()];
        let targets: Vec<usize> = (0..cells).filter(|e| !observed.contains(e)).collect();
        let mut obs: Vec<&Query> = Vec::with_capacity(observed.len());
        let mut ps = Vec::new();
        for ((_, fold), queries) in self.folds.iter().zip(&self.queries) {
            obs.clear();
            obs.extend(observed.iter().filter_map(|&c| queries.get(c)));
            let pairs: Vec<(usize, &Query)> = targets.iter().map(|&e| (e, &queries[e])).collect();
            fold.check_queries(&obs)?;
            let system = fold.system(&obs);
            let terms = CaseTerms::new(fold, fold.forms(&system, &obs), k, &obs, &pairs);
            let b = fold.right_hand_side(&obs);
            for (c, chunk) in rhos.chunks(LANES).enumerate() {
                // A short last chunk repeats its last strength in the spare lanes.
                let lanes: [f64; LANES] = std::array::from_fn(|l| chunk[l.min(chunk.len() - 1)]);
                system.eigen.solve_lanes(&b, &lanes, &mut ps);
                let vv = terms.vv(&ps);
                for (t, &e) in targets.iter().enumerate() {
                    let (uu, uv) = terms.target(&ps, t);
                    for l in 0..chunk.len() {
                        let a = &mut acc[c * LANES + l][e];
                        a.0 += uu[l];
                        a.1 += uv[l];
                        a.2 += vv[l];
                    }
                }
            }
        }
        Ok(InnerErrors {
            observed: observed.to_vec(),
            cells,
            rhos,
            acc,
        })
    }
}

/// The inner leave-one-out error terms of one observed set, summed over the inner folds per ridge
/// strength and target: everything a selection needs except the transfer rule, so that options
/// differing only in [`Transfer`] share them.
#[derive(Clone, Debug, PartialEq)]
pub struct InnerErrors {
    observed: Vec<usize>,
    cells: usize,
    rhos: Vec<f64>,
    /// `acc[ρ][e] = Σ` over inner folds of `(‖u‖², ⟨u, v⟩, ‖v‖²)`.
    acc: Vec<Vec<(f64, f64, f64)>>,
}

impl InnerErrors {
    /// Returns the observed cells these errors are of.
    pub fn observed(&self) -> &[usize] {
        &self.observed
    }

    /// Chooses `ρ` among the candidates of `ridge` and the per-target `λ` under `transfer`: the
    /// smallest summed squared error. Candidates these errors were not computed for are skipped.
    pub fn choose(&self, ridge: Ridge, transfer: Transfer) -> Selection {
        let cells = self.cells;
        let mut best: Option<(f64, Selection)> = None;
        for rho in ridge_candidates(ridge) {
            let Some(ri) = self.rhos.iter().position(|&r| r == rho) else {
                continue;
            };
            let mut total = 0.0;
            let mut lambda = vec![0.0; cells];
            for e in (0..cells).filter(|e| !self.observed.contains(e)) {
                let (uu, uv, vv) = self.acc[ri][e];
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
        best.map_or(
            Selection {
                rho: 0.0,
                lambda: vec![0.0; cells],
            },
            |(_, s)| s,
        )
    }
}
