//! Left singular vectors of one unfolding from the smaller Gram matrix.
//!
//! Each pass over the data is its own function (`#[inline(never)]` where LLVM would merge them):
//! V8 compiles and tiers up every wasm function on its own, and one body holding all of them took
//! about 100 ms of optimising compilation, so the second HOSVD still ran in baseline code.

use nalgebra::DMatrix;

use super::dense::frobenius;
use super::kernels::{self, larger, Split};

/// Which Gram matrix was decomposed, with its eigenvectors sorted by decreasing eigenvalue.
enum Basis {
    /// `I_n ≤ rest`: eigenvectors of `X Xᵀ` are the left singular vectors.
    Left(DMatrix<f64>),
    /// `I_n > rest`: eigenvectors `V` of `K = Xᵀ X` (and `K`); left vectors are `X V Σ⁻¹`.
    Right(DMatrix<f64>, DMatrix<f64>),
}

/// The singular values of one unfolding and the means to build its leading left singular vectors.
pub(crate) struct ModeSvd {
    /// All `min(I_n, rest)` singular values, non-increasing.
    pub sigma: Vec<f64>,
    basis: Basis,
    split: Split,
}

/// Columns whose `‖X v‖` is below this multiple of `σ_1` are not trusted as computed directions
/// (the Gram matrix resolves singular values only down to about `√ε·σ_1 ≈ 1.5e-8·σ_1`).
const TRUST: f64 = 1.2e-7;

impl ModeSvd {
    /// Eigen-decomposes the smaller Gram matrix of the mode-n unfolding of `data`.
    pub fn new(data: &[f64], split: Split) -> ModeSvd {
        let gram = if split.size <= split.rest() {
            kernels::row_gram(data, split)
        } else {
            kernels::col_gram(data, split)
        };
        ModeSvd::from_gram(gram, split)
    }

    /// Decomposes an already computed Gram matrix: `X Xᵀ` if `I_n ≤ rest`, else `Xᵀ X`.
    fn from_gram(gram: DMatrix<f64>, split: Split) -> ModeSvd {
        let (sigma, basis) = if split.size <= split.rest() {
            let (sigma, vectors) = sorted_eigen(gram);
            (sigma, Basis::Left(vectors))
        } else {
            let (sigma, vectors) = sorted_eigen(gram.clone());
            (sigma, Basis::Right(vectors, gram))
        };
        ModeSvd {
            sigma,
            basis,
            split,
        }
    }

    /// Returns the per-mode SVDs of a tensor, sharing one pass over the data when a mode is tall.
    ///
    /// If mode `b` is larger than the product of the others (at most one can be), its Gram
    /// `X(b)ᵀ X(b)` is indexed by the other modes' multi-index, and every other mode's Gram is a
    /// partial trace of it, so the data is read once instead of once per mode.
    pub fn all_modes(shape: &[usize], data: &[f64]) -> Vec<ModeSvd> {
        let splits: Vec<Split> = (0..shape.len()).map(|n| Split::new(shape, n)).collect();
        let Some(b) = splits.iter().position(|s| s.size > s.rest()) else {
            return splits.iter().map(|&s| ModeSvd::new(data, s)).collect();
        };
        let big = kernels::col_gram(data, splits[b]);
        let reduced: Vec<usize> = shape
            .iter()
            .enumerate()
            .filter(|&(m, _)| m != b)
            .map(|(_, &d)| d)
            .collect();
        let mut out = Vec::with_capacity(shape.len());
        for (n, &s) in splits.iter().enumerate() {
            if n == b {
                out.push(ModeSvd::from_gram(big.clone(), s));
            } else {
                let sub = Split::new(&reduced, if n < b { n } else { n - 1 });
                out.push(ModeSvd::from_gram(kernels::partial_trace(&big, sub), s));
            }
        }
        out
    }

    /// Returns the leading `k` left singular vectors (`I_n × k`, orthonormal, sign rule applied).
    ///
    /// `k ≤ I_n`; columns beyond the unfolding's rank are an orthonormal completion. `data` must be
    /// the tensor the decomposition was computed from.
    pub fn factor(&self, data: &[f64], k: usize) -> DMatrix<f64> {
        self.factor_and_projection(data, k).0
    }

    /// Returns [`ModeSvd::factor`] and, when it can be had without a pass over the data, the
    /// projection `Uᵀ X(n)` (`k × rest`) for the core.
    ///
    /// That is the case for a tall mode at full rank whose columns were all trusted: there
    /// `X = Y Vᵀ` with `Y = X V` and `V` square orthogonal, and orthonormalisation wrote the
    /// normalised `Y D⁻¹` as `U M` with `M = [[I, 0], [0, R]]`: a head left alone and `R` upper
    /// triangular (the identity when the columns already were orthonormal; after Cholesky-QR the
    /// head is empty). The head rows are `D⁻¹ V_hᵀ K` (exact up to the Gram's rounding, which the
    /// head's `σ_1/σ_j ≤ 8` keeps at the level of a direct product); the other rows are
    /// `R D_t V_tᵀ`. This saves the mode's `rest² · I_n` product, the largest part of the core.
    pub fn factor_and_projection(
        &self,
        data: &[f64],
        k: usize,
    ) -> (DMatrix<f64>, Option<DMatrix<f64>>) {
        let k = k.min(self.split.size);
        let (mut u, mut w) = match &self.basis {
            Basis::Left(vectors) => (vectors.columns(0, k).into_owned(), None),
            Basis::Right(vectors, gram) => {
                let v = vectors.columns(0, k.min(vectors.ncols())).into_owned();
                let y = kernels::unfolding_times(data, self.split, &v);
                let y = y.resize_horizontally(k, 0.0);
                let (u, shape) = orthonormalize(y, self.sigma.first().copied().unwrap_or(0.0));
                let w = shape
                    .filter(|_| k == vectors.ncols())
                    .map(|t| t.projection(vectors, gram));
                (u, w)
            }
        };
        for (j, flipped) in apply_sign_rule(&mut u).into_iter().enumerate() {
            if let (true, Some(w)) = (flipped, w.as_mut()) {
                w.row_mut(j).neg_mut();
            }
        }
        (u, w)
    }
}

/// How [`orthonormalize`] turned `Y` into `U` when every column was trusted: `Y = U M D` with
/// `D = diag(norms)`, `M = [[I, 0], [0, R]]` and `R` (`(k − head)²`, upper triangular) the product
/// of the Cholesky-QR factors (the identity when none was applied).
struct Orthonormalized {
    norms: Vec<f64>,
    head: usize,
    r: DMatrix<f64>,
}

impl Orthonormalized {
    /// Returns `Uᵀ X` for `X = Y Vᵀ` (see [`ModeSvd::factor_and_projection`]).
    #[inline(never)]
    fn projection(&self, v: &DMatrix<f64>, gram: &DMatrix<f64>) -> DMatrix<f64> {
        let k = self.norms.len();
        let h = self.head;
        let vs = kernels::Strided::of(v);
        let mut w = DMatrix::zeros(k, v.nrows());
        // Head rows: D_h⁻¹ V_hᵀ K.
        let mut head = kernels::matmul(vs.t().rows_range(0, h), kernels::Strided::of(gram));
        for (i, &n) in self.norms[..h].iter().enumerate() {
            head.row_mut(i).unscale_mut(n);
        }
        w.rows_mut(0, h).copy_from(&head);
        // Tail rows: R D_t V_tᵀ.
        if k > h {
            let mut rd = self.r.clone();
            for (j, &n) in self.norms[h..].iter().enumerate() {
                rd.column_mut(j).scale_mut(n);
            }
            let tail = kernels::matmul(kernels::Strided::of(&rd), vs.t().rows_range(h, k));
            w.rows_mut(h, k - h).copy_from(&tail);
        }
        w
    }
}

/// Returns `(sqrt of clamped eigenvalues, eigenvectors)` sorted by decreasing eigenvalue.
fn sorted_eigen(gram: DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    let (values, vectors) = crate::linalg::symmetric_eigen(gram);
    (values.iter().map(|v| v.max(0.0).sqrt()).collect(), vectors)
}

/// Predicted loss of orthogonality above which a mapped-back column is re-orthonormalised.
const ORTHO_LOSS: f64 = 1e-13;

/// Turns `Y = X V` into orthonormal columns spanning the same leading subspaces.
///
/// Column `j` of `Y` normalised is orthogonal to the others to about `8ε·(σ_1/σ_j)²` at worst (Gram
/// rounding over the product of the singular values). When any column is predicted worse than
/// [`ORTHO_LOSS`], the actual loss is measured on the Gram of all trusted columns (the prediction is
/// a worst case, and real data usually stay within rounding), and only then is everything
/// orthonormalised by Cholesky-QR (twice when badly conditioned), whose triangular factor keeps every
/// leading subspace. Untrusted columns (rank deficiency) are replaced by what is left of them after
/// Gram–Schmidt, or by a unit vector when nothing is left.
///
/// Also returns how `Y` maps to the result when every column was trusted and Cholesky-QR held.
#[inline(never)]
fn orthonormalize(mut y: DMatrix<f64>, sigma_max: f64) -> (DMatrix<f64>, Option<Orthonormalized>) {
    let (rows, k) = y.shape();
    let norms = normalize_leading(&mut y, sigma_max * TRUST);
    let trusted = norms.len();
    let loss = |n: f64| 8.0 * f64::EPSILON * (sigma_max / n).powi(2);
    let mut head = norms.iter().take_while(|&&n| loss(n) <= ORTHO_LOSS).count();
    let mut r = Some(DMatrix::identity(trusted - head, trusted - head));
    if trusted > head {
        let passes = if loss(norms[trusted - 1]) > 1e-4 {
            2
        } else {
            1
        };
        for _ in 0..passes {
            match cholesky_qr(&mut y, trusted) {
                Pass::Orthonormal => break,
                Pass::Applied(pass) => {
                    // The triangular factor now spans every trusted column.
                    r = r.map(|r| if head > 0 { pass } else { pass * r });
                    head = 0;
                }
                Pass::Failed => {
                    r = None;
                    for j in head..trusted {
                        let c = y.column(j).into_owned();
                        let norm = c.norm();
                        if norm == 0.0 || !place_orthogonal(&mut y, j, &c.unscale(norm)) {
                            y.column_mut(j).fill(0.0);
                        }
                    }
                    break;
                }
            }
        }
    }
    let mut next_unit = 0;
    for j in trusted..k {
        let own = y.column(j).into_owned();
        let own_norm = own.norm();
        let mut accepted = own_norm > 0.0 && place_orthogonal(&mut y, j, &own.unscale(own_norm));
        while !accepted && next_unit < rows {
            let mut e = nalgebra::DVector::zeros(rows);
            e[next_unit] = 1.0;
            next_unit += 1;
            accepted = place_orthogonal(&mut y, j, &e);
        }
    }
    let shape = r
        .filter(|_| trusted == k)
        .map(|r| Orthonormalized { norms, head, r });
    (y, shape)
}

/// Normalises the leading columns of `y` whose norm exceeds `floor` (stopping at the first that
/// does not) and returns their norms.
#[inline(never)]
fn normalize_leading(y: &mut DMatrix<f64>, floor: f64) -> Vec<f64> {
    let (rows, k) = y.shape();
    let mut norms = Vec::with_capacity(k);
    for col in y.as_mut_slice().chunks_exact_mut(rows.max(1)).take(k) {
        let norm = frobenius(col);
        if !(norm > floor && norm > 0.0) {
            break;
        }
        col.iter_mut().for_each(|v| *v /= norm);
        norms.push(norm);
    }
    norms
}

/// Orthogonalises the unit vector `c` against columns `0..j` of `y` twice; stores it in column `j`
/// and returns true when a sound direction is left.
#[inline(never)]
fn place_orthogonal(y: &mut DMatrix<f64>, j: usize, c: &nalgebra::DVector<f64>) -> bool {
    let mut c = c.clone();
    for _ in 0..2 {
        let head = y.columns(0, j);
        let coef = head.tr_mul(&c);
        c -= head * coef;
    }
    let norm = c.norm();
    if norm < 0.5 {
        return false;
    }
    y.set_column(j, &c.unscale(norm));
    true
}

/// The outcome of one Cholesky-QR pass.
enum Pass {
    /// The columns already were orthonormal to [`ORTHO_LOSS`]; nothing changed.
    Orthonormal,
    /// `T ← T R⁻¹` was applied; holds `R`.
    Applied(DMatrix<f64>),
    /// The Cholesky factorisation failed (columns too close to dependent); nothing changed.
    Failed,
}

/// Orthonormalises columns `0..b` of `y` in place (`T ← T R⁻¹` with `TᵀT = RᵀR`) unless they
/// already are orthonormal.
#[inline(never)]
fn cholesky_qr(y: &mut DMatrix<f64>, b: usize) -> Pass {
    let rows = y.nrows();
    let block = &mut y.as_mut_slice()[..rows * b];
    let mut c = DMatrix::zeros(b, b);
    kernels::syrk(&mut c, kernels::Strided::col_major(block, rows, b).t());
    let worst = (0..b)
        .flat_map(|j| (0..b).map(move |i| (i, j)))
        .map(|(i, j)| (c[(i, j)] - if i == j { 1.0 } else { 0.0 }).abs())
        .fold(0.0f64, larger);
    if worst <= ORTHO_LOSS {
        return Pass::Orthonormal;
    }
    let Some(chol) = nalgebra::Cholesky::new(c) else {
        return Pass::Failed;
    };
    let l = chol.l();
    let linv = match l.solve_lower_triangular(&DMatrix::identity(b, b)) {
        Some(m) if m.iter().all(|v| v.is_finite()) => m,
        _ => return Pass::Failed,
    };
    kernels::times_upper(block, rows, &linv.transpose());
    Pass::Applied(l.transpose())
}

/// Flips each column so that its entry of largest magnitude is positive (first one on near-ties);
/// returns which columns were flipped.
#[inline(never)]
pub(crate) fn apply_sign_rule(u: &mut DMatrix<f64>) -> Vec<bool> {
    let rows = u.nrows().max(1);
    let mut flipped = vec![false; u.ncols()];
    for (col, f) in u.as_mut_slice().chunks_exact_mut(rows).zip(&mut flipped) {
        let max = kernels::max_abs(col);
        if let Some(&lead) = col.iter().find(|v| v.abs() >= max * (1.0 - 1e-9)) {
            if lead < 0.0 {
                col.iter_mut().for_each(|v| *v = -*v);
                *f = true;
            }
        }
    }
    flipped
}
