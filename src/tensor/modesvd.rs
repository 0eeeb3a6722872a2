//! Left singular vectors of one unfolding from the smaller Gram matrix.

use nalgebra::{DMatrix, SymmetricEigen};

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
        let left = split.size <= split.rest();
        let gram = if left {
            kernels::row_gram(data, split)
        } else {
            kernels::col_gram(data, split)
        };
        let (sigma, vectors) = sorted_eigen(gram);
        let basis = if left {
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

    /// Returns the leading `k` left singular vectors (`I_n × k`, orthonormal, sign rule applied).
    ///
    /// `k ≤ I_n`; columns beyond the unfolding's rank are an orthonormal completion. `data` must be
    /// the tensor passed to [`ModeSvd::new`].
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
    let n = gram.nrows();
    let eig = SymmetricEigen::new(gram);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let sigma = order
        .iter()
        .map(|&i| eig.eigenvalues[i].max(0.0).sqrt())
        .collect();
    let mut vectors = DMatrix::zeros(n, n);
    for (dst, &src) in order.iter().enumerate() {
        vectors.set_column(dst, &eig.eigenvectors.column(src));
    }
    (sigma, vectors)
}

/// Turns `Y = X V` into orthonormal columns spanning the same leading subspaces.
///
/// Trusted columns are normalised and then made orthonormal by one Cholesky-QR step (they are
/// already orthogonal to about `ε·(σ_1/σ_k)²`, so Cholesky is safe and one step reaches `ε`, while
/// the triangular factor keeps every leading subspace). Untrusted columns (rank deficiency) are
/// replaced by what is left of them after Gram–Schmidt, or by a unit vector when nothing is left.
fn orthonormalize(mut y: DMatrix<f64>, sigma_max: f64) -> DMatrix<f64> {
    let (rows, k) = y.shape();
    let floor = sigma_max * TRUST;
    let mut trusted = 0;
    for j in 0..k {
        let norm = y.column(j).norm();
        if !(norm > floor && norm > 0.0) {
            break;
        }
        y.column_mut(j).unscale_mut(norm);
        trusted += 1;
    }
    if trusted > 1 {
        cholesky_qr(&mut y, trusted);
    }
    let mut next_unit = 0;
    for j in trusted..k {
        let own = y.column(j).into_owned();
        let mut accepted = false;
        let own_norm = own.norm();
        if own_norm > 0.0 {
            accepted = place_orthogonal(&mut y, j, &own.unscale(own_norm));
        }
        while !accepted && next_unit < rows {
            let mut e = nalgebra::DVector::zeros(rows);
            e[next_unit] = 1.0;
            next_unit += 1;
            accepted = place_orthogonal(&mut y, j, &e);
        }
    }
    y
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

/// Orthonormalises the first `k` columns of `y` in place: `Y ← Y R⁻¹` with `YᵀY = RᵀR`.
fn cholesky_qr(y: &mut DMatrix<f64>, k: usize) {
    let rows = y.nrows();
    let mut c = DMatrix::zeros(k, k);
    kernels::syrk(
        &mut c,
        kernels::Strided::col_major(head_slice(y, k), rows, k).t(),
    );
    let Some(chol) = nalgebra::Cholesky::new(c) else {
        return;
    };
    // R = Lᵀ; R⁻¹ is upper triangular.
    let l = chol.l();
    let identity = DMatrix::<f64>::identity(k, k);
    let Some(linv) = l.solve_lower_triangular(&identity) else {
        return;
    };
    let rinv = linv.transpose();
    let fixed = kernels::matmul(
        kernels::Strided::col_major(head_slice(y, k), rows, k),
        kernels::Strided::of(&rinv),
    );
    y.columns_mut(0, k).copy_from(&fixed);
}

/// Returns the storage of the first `k` columns of a column-major matrix.
fn head_slice(y: &DMatrix<f64>, k: usize) -> &[f64] {
    &y.as_slice()[..y.nrows() * k]
}

/// Flips each column so that its entry of largest magnitude is positive (first one on near-ties).
pub(crate) fn apply_sign_rule(u: &mut DMatrix<f64>) {
    for mut col in u.column_iter_mut() {
        let max = col.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if let Some(&lead) = col.iter().find(|v| v.abs() >= max * (1.0 - 1e-9)) {
            if lead < 0.0 {
                col.neg_mut();
            }
        }
    }
}
