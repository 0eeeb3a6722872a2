//! Left singular vectors of one unfolding from the smaller Gram matrix.

use nalgebra::DMatrix;

use super::dense::frobenius;
use super::kernels::{self, Split};

/// Which Gram matrix was decomposed, with its eigenvectors sorted by decreasing eigenvalue.
enum Basis {
    /// `I_n ≤ rest`: eigenvectors of `X Xᵀ` are the left singular vectors.
    Left(DMatrix<f64>),
    /// `I_n > rest`: eigenvectors `V` of `Xᵀ X`; left vectors are `X V Σ⁻¹`.
    Right(DMatrix<f64>),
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
        let (sigma, vectors) = sorted_eigen(gram);
        let basis = if split.size <= split.rest() {
            Basis::Left(vectors)
        } else {
            Basis::Right(vectors)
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
        let k = k.min(self.split.size);
        let mut u = match &self.basis {
            Basis::Left(vectors) => vectors.columns(0, k).into_owned(),
            Basis::Right(vectors) => {
                let v = vectors.columns(0, k.min(vectors.ncols())).into_owned();
                let y = kernels::unfolding_times(data, self.split, &v);
                let y = y.resize_horizontally(k, 0.0);
                orthonormalize(y, self.sigma.first().copied().unwrap_or(0.0))
            }
        };
        apply_sign_rule(&mut u);
        u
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
/// Column `j` of `Y` normalised is orthogonal to the others to about `8ε·(σ_1/σ_j)²` (Gram
/// rounding over the product of the singular values). Columns predicted to be worse than
/// [`ORTHO_LOSS`] (the tail, as singular values decrease) are Gram–Schmidt-ed twice against the good
/// head and then orthonormalised by Cholesky-QR (twice when badly conditioned), whose triangular
/// factor keeps every leading subspace. Untrusted columns (rank deficiency) are replaced by what is
/// left of them after Gram–Schmidt, or by a unit vector when nothing is left.
fn orthonormalize(mut y: DMatrix<f64>, sigma_max: f64) -> DMatrix<f64> {
    let (rows, k) = y.shape();
    let floor = sigma_max * TRUST;
    let mut norms = Vec::with_capacity(k);
    for col in y.as_mut_slice().chunks_exact_mut(rows.max(1)).take(k) {
        let norm = frobenius(col);
        if !(norm > floor && norm > 0.0) {
            break;
        }
        col.iter_mut().for_each(|v| *v /= norm);
        norms.push(norm);
    }
    let trusted = norms.len();
    let loss = |n: f64| 8.0 * f64::EPSILON * (sigma_max / n).powi(2);
    let head = norms.iter().take_while(|&&n| loss(n) <= ORTHO_LOSS).count();
    if trusted > head {
        orthogonalize_against_head(&mut y, head, trusted);
        let passes = if loss(norms[trusted - 1]) > 1e-4 {
            2
        } else {
            1
        };
        for _ in 0..passes {
            if !cholesky_qr(&mut y, head, trusted) {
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
    y
}

/// Removes from columns `head..end` of `y` their components along columns `0..head` (twice).
fn orthogonalize_against_head(y: &mut DMatrix<f64>, head: usize, end: usize) {
    if head == 0 {
        return;
    }
    let rows = y.nrows();
    let (h, rest) = y.as_mut_slice().split_at_mut(rows * head);
    let h = kernels::Strided::col_major(h, rows, head);
    let m = end - head;
    for _ in 0..2 {
        let tail = kernels::Strided::col_major(rest, rows, m);
        let coef = kernels::matmul(h.t(), tail);
        let tail = kernels::StridedMut::col_major(rest, rows, m);
        kernels::gemm(-1.0, h, kernels::Strided::of(&coef), 1.0, tail);
    }
}

/// Orthogonalises the unit vector `c` against columns `0..j` of `y` twice; stores it in column `j`
/// and returns true when a sound direction is left.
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

/// Orthonormalises columns `a..b` of `y` in place (`T ← T R⁻¹` with `TᵀT = RᵀR`); false when the
/// Cholesky factorisation fails (columns too close to dependent).
fn cholesky_qr(y: &mut DMatrix<f64>, a: usize, b: usize) -> bool {
    let rows = y.nrows();
    let k = b - a;
    let block = &mut y.as_mut_slice()[rows * a..rows * b];
    let mut c = DMatrix::zeros(k, k);
    kernels::syrk(&mut c, kernels::Strided::col_major(block, rows, k).t());
    // The tail is often better than predicted: leave it alone when it already is orthonormal.
    let worst = (0..k)
        .flat_map(|j| (0..k).map(move |i| (i, j)))
        .map(|(i, j)| (c[(i, j)] - if i == j { 1.0 } else { 0.0 }).abs())
        .fold(0.0f64, f64::max);
    if worst <= ORTHO_LOSS {
        return true;
    }
    let Some(chol) = nalgebra::Cholesky::new(c) else {
        return false;
    };
    let Some(linv) = chol.l().solve_lower_triangular(&DMatrix::identity(k, k)) else {
        return false;
    };
    if linv.iter().any(|v| !v.is_finite()) {
        return false;
    }
    let rinv = linv.transpose();
    let fixed = kernels::matmul(
        kernels::Strided::col_major(block, rows, k),
        kernels::Strided::of(&rinv),
    );
    block.copy_from_slice(fixed.as_slice());
    true
}

/// Flips each column so that its entry of largest magnitude is positive (first one on near-ties).
pub(crate) fn apply_sign_rule(u: &mut DMatrix<f64>) {
    let rows = u.nrows().max(1);
    for col in u.as_mut_slice().chunks_exact_mut(rows) {
        let max = col.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if let Some(&lead) = col.iter().find(|v| v.abs() >= max * (1.0 - 1e-9)) {
            if lead < 0.0 {
                col.iter_mut().for_each(|v| *v = -*v);
            }
        }
    }
}
