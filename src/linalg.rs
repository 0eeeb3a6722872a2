//! The two dense decompositions the crate needs, written once for small code size.
//!
//! nalgebra's generic `SymmetricEigen`, `SVD` and their helpers (bidiagonalisation, Householder
//! and permutation machinery) cost tens of KB of WebAssembly; these plain `f64` routines on
//! column-major [`DMatrix`] storage do the same job in a few KB:
//!
//! - [`symmetric_eigen`]: Householder tridiagonalisation, then implicit symmetric QR steps with
//!   Wilkinson shifts (Golub & Van Loan, §8.3), eigenvectors accumulated.
//! - [`thin_svd`]: Householder QR, then one-sided (Hestenes) Jacobi on the triangular factor,
//!   which resolves small singular values to `ε·σ_1` (a Gram's eigenvalues only give `√ε·σ_1`).

use nalgebra::DMatrix;

/// Most QR steps spent per eigenvalue before giving up (convergence takes about two).
const QR_STEPS_PER_VALUE: usize = 30;

/// Most Jacobi sweeps (quadratic convergence needs well under ten at these sizes).
const JACOBI_SWEEPS: usize = 60;

/// Returns the eigenvalues of a symmetric matrix (non-increasing) and the matching orthonormal
/// eigenvectors as columns. Only the lower triangle of `m` is read.
pub(crate) fn symmetric_eigen(mut m: DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    let n = m.nrows().min(m.ncols());
    if n == 0 {
        return (Vec::new(), DMatrix::zeros(0, 0));
    }
    if m.ncols() != n || m.nrows() != n {
        m = m.view((0, 0), (n, n)).into_owned();
    }
    let a = m.as_mut_slice();
    for j in 0..n {
        for i in j + 1..n {
            a[j + i * n] = a[i + j * n];
        }
    }
    let (mut d, mut e, mut z) = tridiagonalize(a, n);
    tridiagonal_qr(&mut d, &mut e, z.as_mut_slice(), n);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&x, &y| d[y].total_cmp(&d[x]));
    let values = order.iter().map(|&k| d[k]).collect();
    let mut vectors = DMatrix::zeros(n, n);
    for (dst, &src) in order.iter().enumerate() {
        vectors.set_column(dst, &z.column(src));
    }
    (values, vectors)
}

/// Reduces the full symmetric `n × n` column-major `a` to tridiagonal form `Qᵀ A Q`; returns the
/// diagonal, the subdiagonal (`n - 1` values) and `Q`. `a` is overwritten.
// Out of line, like the tridiagonal QR: V8 compiles each wasm function on its own, a large merged
// body late (see `tensor::modesvd`).
#[inline(never)]
fn tridiagonalize(a: &mut [f64], n: usize) -> (Vec<f64>, Vec<f64>, DMatrix<f64>) {
    let mut e = vec![0.0; n.saturating_sub(1)];
    // Reflector k (none for a zero column): `β` and where its `v` (length n − k − 1) starts in
    // `vs`, one buffer for all (the eigen-decompositions are many and small).
    let mut vs: Vec<f64> = Vec::with_capacity(n * n / 2);
    let mut reflectors: Vec<Option<(usize, f64)>> = Vec::with_capacity(n.saturating_sub(2));
    let mut p = Vec::with_capacity(n);
    for k in 0..n.saturating_sub(2) {
        let x = &a[k + 1 + k * n..(k + 1) * n];
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            reflectors.push(None);
            continue;
        }
        let alpha = if x[0] > 0.0 { -norm } else { norm };
        let start = vs.len();
        vs.extend_from_slice(x);
        let v = &mut vs[start..];
        v[0] -= alpha;
        let beta = 2.0 / v.iter().map(|t| t * t).sum::<f64>();
        e[k] = alpha;
        // A22 ← H A22 H with H = I − β v vᵀ: p = β A22 v, w = p − (β/2)(pᵀv) v, A22 −= v wᵀ + w vᵀ.
        let m = n - k - 1;
        p.clear();
        p.resize(m, 0.0);
        for (j, &vj) in v.iter().enumerate() {
            let col = &a[k + 1 + (k + 1 + j) * n..(k + 2 + j) * n];
            let f = beta * vj;
            p.iter_mut().zip(col).for_each(|(pi, c)| *pi += f * c);
        }
        let half = 0.5 * beta * p.iter().zip(v.iter()).map(|(x, y)| x * y).sum::<f64>();
        p.iter_mut()
            .zip(v.iter())
            .for_each(|(pi, vi)| *pi -= half * vi);
        for j in 0..m {
            let col = &mut a[k + 1 + (k + 1 + j) * n..(k + 2 + j) * n];
            let (vj, wj) = (v[j], p[j]);
            for ((c, vi), wi) in col.iter_mut().zip(v.iter()).zip(&p) {
                *c -= vi * wj + wi * vj;
            }
        }
        reflectors.push(Some((start, beta)));
    }
    let d: Vec<f64> = (0..n).map(|i| a[i + i * n]).collect();
    if n >= 2 {
        e[n - 2] = a[n - 1 + (n - 2) * n];
    }
    // Q = H_0 H_1 ⋯, accumulated from the last reflector (each touches rows and columns > k).
    let mut q = DMatrix::identity(n, n);
    let qs = q.as_mut_slice();
    for (k, reflector) in reflectors.iter().enumerate().rev() {
        let Some((start, beta)) = *reflector else {
            continue;
        };
        let v = &vs[start..start + n - k - 1];
        for j in k + 1..n {
            let col = &mut qs[k + 1 + j * n..(j + 1) * n];
            let s = beta * col.iter().zip(v).map(|(x, y)| x * y).sum::<f64>();
            col.iter_mut().zip(v).for_each(|(c, vi)| *c -= s * vi);
        }
    }
    (d, e, q)
}

/// Diagonalises the symmetric tridiagonal matrix `(d, e)` in place by implicit QR steps with
/// Wilkinson shifts, applying every rotation to the columns of the `n × n` column-major `z`.
#[inline(never)]
fn tridiagonal_qr(d: &mut [f64], e: &mut [f64], z: &mut [f64], n: usize) {
    let negligible =
        |e: f64, a: f64, b: f64| e == 0.0 || e.abs() <= f64::EPSILON * (a.abs() + b.abs());
    let mut steps_left = QR_STEPS_PER_VALUE * n;
    let mut hi = n - 1;
    while hi > 0 {
        if negligible(e[hi - 1], d[hi - 1], d[hi]) {
            e[hi - 1] = 0.0;
            hi -= 1;
            continue;
        }
        let mut lo = hi - 1;
        while lo > 0 && !negligible(e[lo - 1], d[lo - 1], d[lo]) {
            lo -= 1;
        }
        if lo > 0 {
            e[lo - 1] = 0.0;
        }
        if steps_left == 0 {
            break;
        }
        steps_left -= 1;
        // Wilkinson shift: the eigenvalue of the trailing 2 × 2 block closer to d[hi].
        let half = (d[hi - 1] - d[hi]) / 2.0;
        let off = e[hi - 1];
        let sign = if half >= 0.0 { 1.0 } else { -1.0 };
        let mu = d[hi] - off * (off / (half + sign * half.hypot(off)));
        let mut x = d[lo] - mu;
        let mut bulge = e[lo];
        for k in lo..hi {
            let r = x.hypot(bulge);
            let (c, s) = if r == 0.0 {
                (1.0, 0.0)
            } else {
                (x / r, bulge / r)
            };
            if k > lo {
                e[k - 1] = r;
            }
            let (a, b, dk) = (d[k], e[k], d[k + 1]);
            d[k] = c * c * a + 2.0 * c * s * b + s * s * dk;
            d[k + 1] = s * s * a - 2.0 * c * s * b + c * c * dk;
            e[k] = c * s * (dk - a) + (c * c - s * s) * b;
            if k + 1 < hi {
                bulge = s * e[k + 1];
                e[k + 1] *= c;
                x = e[k];
            }
            let (left, right) = z.split_at_mut((k + 1) * n);
            let zk = &mut left[k * n..];
            let zk1 = &mut right[..n];
            for (p, q) in zk.iter_mut().zip(zk1.iter_mut()) {
                let (u, w) = (*p, *q);
                *p = c * u + s * w;
                *q = c * w - s * u;
            }
        }
    }
}

/// The thin singular value decomposition `A = U diag(σ) Vᵀ` of an `m × n` matrix, `k = min(m, n)`.
#[derive(Clone, Debug)]
pub(crate) struct Svd {
    /// `m × k` left singular vectors (orthonormal where `σ > 0`; zero columns where `σ = 0`).
    pub u: DMatrix<f64>,
    /// The `k` singular values, non-increasing.
    pub sigma: Vec<f64>,
    /// `n × k` right singular vectors (orthonormal).
    pub v: DMatrix<f64>,
}

/// Returns the thin SVD of `a`.
pub(crate) fn thin_svd(a: DMatrix<f64>) -> Svd {
    if a.nrows() < a.ncols() {
        let t = thin_svd(a.transpose());
        return Svd {
            u: t.v,
            sigma: t.sigma,
            v: t.u,
        };
    }
    let (m, n) = a.shape();
    let (r, reflectors) = householder_qr(a);
    let (w, sigma, v) = jacobi_svd(r, n);
    // U = Q [W; 0], with the reflectors applied last to first.
    let mut u = DMatrix::zeros(m, n);
    u.view_mut((0, 0), (n, n)).copy_from(&w);
    let us = u.as_mut_slice();
    for (k, (v, beta)) in reflectors.iter().enumerate().rev() {
        for j in 0..n {
            let col = &mut us[k + j * m..(j + 1) * m];
            let s = beta * col.iter().zip(v).map(|(x, y)| x * y).sum::<f64>();
            col.iter_mut().zip(v).for_each(|(c, vi)| *c -= s * vi);
        }
    }
    Svd { u, sigma, v }
}

/// Factors a tall `m × n` matrix as `Q R`; returns `R` (`n × n`, upper) and the reflectors
/// `(v, β)` of `Q = H_0 ⋯ H_{n−1}`, `H_k = I − β v vᵀ` acting on rows `k..`.
fn householder_qr(mut a: DMatrix<f64>) -> (DMatrix<f64>, Vec<(Vec<f64>, f64)>) {
    let (m, n) = a.shape();
    let s = a.as_mut_slice();
    let mut reflectors = Vec::with_capacity(n);
    for k in 0..n {
        let x = &s[k + k * m..(k + 1) * m];
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            reflectors.push((vec![0.0; m - k], 0.0));
            continue;
        }
        let alpha = if x[0] > 0.0 { -norm } else { norm };
        let mut v = x.to_vec();
        v[0] -= alpha;
        let beta = 2.0 / v.iter().map(|t| t * t).sum::<f64>();
        s[k + k * m] = alpha;
        s[k + 1 + k * m..(k + 1) * m].fill(0.0);
        for j in k + 1..n {
            let col = &mut s[k + j * m..(j + 1) * m];
            let f = beta * col.iter().zip(&v).map(|(x, y)| x * y).sum::<f64>();
            col.iter_mut().zip(&v).for_each(|(c, vi)| *c -= f * vi);
        }
        reflectors.push((v, beta));
    }
    (a.view((0, 0), (n, n)).into_owned(), reflectors)
}

/// One-sided Jacobi SVD of a square `n × n` matrix: returns `U` (columns normalised, zero for a
/// zero singular value), the singular values and `V`, sorted by non-increasing singular value.
fn jacobi_svd(mut w: DMatrix<f64>, n: usize) -> (DMatrix<f64>, Vec<f64>, DMatrix<f64>) {
    let mut v = DMatrix::<f64>::identity(n, n);
    let rotate = |x: &mut [f64], p: usize, q: usize, c: f64, s: f64| {
        let (left, right) = x.split_at_mut(q * n);
        let (xp, xq) = (&mut left[p * n..(p + 1) * n], &mut right[..n]);
        for (a, b) in xp.iter_mut().zip(xq.iter_mut()) {
            let (u, t) = (*a, *b);
            *a = c * u - s * t;
            *b = s * u + c * t;
        }
    };
    for _ in 0..JACOBI_SWEEPS {
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                let ws = w.as_slice();
                let (cp, cq) = (&ws[p * n..(p + 1) * n], &ws[q * n..(q + 1) * n]);
                let alpha: f64 = cp.iter().map(|x| x * x).sum();
                let beta: f64 = cq.iter().map(|x| x * x).sum();
                let gamma: f64 = cp.iter().zip(cq).map(|(x, y)| x * y).sum();
                if gamma == 0.0 || gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() {
                    continue;
                }
                rotated = true;
                // Rotate so that the new columns p and q are orthogonal (smaller angle root).
                let zeta = (beta - alpha) / (2.0 * gamma);
                let sign = if zeta >= 0.0 { 1.0 } else { -1.0 };
                let t = sign / (zeta.abs() + zeta.hypot(1.0));
                let c = 1.0 / t.hypot(1.0);
                let s = c * t;
                rotate(w.as_mut_slice(), p, q, c, s);
                rotate(v.as_mut_slice(), p, q, c, s);
            }
        }
        if !rotated {
            break;
        }
    }
    let norms: Vec<f64> = w.column_iter().map(|c| c.norm()).collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| norms[b].total_cmp(&norms[a]));
    let mut u = DMatrix::zeros(n, n);
    let mut vs = DMatrix::zeros(n, n);
    for (dst, &src) in order.iter().enumerate() {
        if norms[src] > 0.0 {
            u.set_column(dst, &w.column(src).unscale(norms[src]));
        }
        vs.set_column(dst, &v.column(src));
    }
    (u, order.iter().map(|&k| norms[k]).collect(), vs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{SymmetricEigen, SVD};

    /// Returns a seeded matrix of uniform values in [-1, 1).
    fn random(rows: usize, cols: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
        DMatrix::from_fn(rows, cols, |_, _| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
    }

    fn max_abs(m: &DMatrix<f64>) -> f64 {
        m.iter().fold(0.0, |a, v| a.max(v.abs()))
    }

    fn check_eigen(m: &DMatrix<f64>, tol: f64) {
        let n = m.nrows();
        let (values, vectors) = symmetric_eigen(m.clone());
        assert!(values.windows(2).all(|w| w[0] >= w[1]));
        let scale = max_abs(m).max(1e-300);
        let recon = &vectors * DMatrix::from_diagonal(&values.clone().into()) * vectors.transpose();
        assert!(max_abs(&(recon - m)) <= tol * scale, "reconstruction");
        let ortho = vectors.transpose() * &vectors - DMatrix::identity(n, n);
        assert!(max_abs(&ortho) <= tol, "orthogonality");
        let mut reference: Vec<f64> = SymmetricEigen::new(m.clone())
            .eigenvalues
            .iter()
            .copied()
            .collect();
        reference.sort_by(|a, b| b.total_cmp(a));
        for (a, b) in values.iter().zip(&reference) {
            assert!(
                (a - b).abs() <= tol * scale,
                "eigenvalue {a} vs nalgebra {b}"
            );
        }
    }

    #[test]
    fn eigen_matches_nalgebra_on_random_symmetric_matrices() {
        for (n, seed) in [(1, 1), (2, 2), (3, 3), (7, 4), (15, 5), (40, 6), (90, 7)] {
            let r = random(n, n, seed);
            check_eigen(&(&r + r.transpose()), 1e-12);
            check_eigen(&(&r * r.transpose()), 1e-12);
        }
    }

    #[test]
    fn eigen_of_exact_small_cases() {
        let (values, vectors) =
            symmetric_eigen(DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]));
        assert!((values[0] - 3.0).abs() < 1e-15 && (values[1] - 1.0).abs() < 1e-15);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!(
            (vectors[(0, 0)].abs() - h).abs() < 1e-15
                && (vectors[(0, 0)] - vectors[(1, 0)]).abs() < 1e-15
        );
        let (values, _) = symmetric_eigen(DMatrix::from_diagonal(
            &[1.0, 5.0, -2.0, 5.0].to_vec().into(),
        ));
        assert_eq!(values, vec![5.0, 5.0, 1.0, -2.0]);
        let (values, vectors) = symmetric_eigen(DMatrix::zeros(4, 4));
        assert_eq!(values, vec![0.0; 4]);
        assert_eq!(vectors, DMatrix::identity(4, 4));
        assert!(symmetric_eigen(DMatrix::zeros(0, 0)).0.is_empty());
    }

    #[test]
    fn eigen_of_rank_deficient_and_clustered_matrices() {
        // A Gram of rank 3 (like centred data) and a matrix with a repeated eigenvalue.
        let x = random(12, 3, 11);
        check_eigen(&(&x * x.transpose()), 1e-12);
        let q = thin_svd(random(6, 6, 12)).u;
        let d = DMatrix::from_diagonal(&[4.0, 4.0, 4.0, 1.0, 1e-9, 0.0].to_vec().into());
        check_eigen(&(&q * d * q.transpose()), 1e-12);
    }

    #[test]
    fn eigen_of_non_finite_input_returns() {
        let mut m = DMatrix::identity(3, 3);
        m[(1, 0)] = f64::NAN;
        let (values, vectors) = symmetric_eigen(m);
        assert_eq!((values.len(), vectors.shape()), (3, (3, 3)));
    }

    fn check_svd(a: &DMatrix<f64>, tol: f64) {
        let (m, n) = a.shape();
        let k = m.min(n);
        let svd = thin_svd(a.clone());
        assert_eq!(
            (svd.u.shape(), svd.sigma.len(), svd.v.shape()),
            ((m, k), k, (n, k))
        );
        assert!(svd.sigma.windows(2).all(|w| w[0] >= w[1]));
        let scale = svd.sigma.first().copied().unwrap_or(0.0).max(1e-300);
        let recon = &svd.u * DMatrix::from_diagonal(&svd.sigma.clone().into()) * svd.v.transpose();
        assert!(max_abs(&(recon - a)) <= tol * scale, "reconstruction");
        assert!(max_abs(&(svd.v.transpose() * &svd.v - DMatrix::identity(k, k))) <= tol);
        let positive = svd.sigma.iter().filter(|&&s| s > 0.0).count();
        let u = svd.u.columns(0, positive);
        assert!(max_abs(&(u.transpose() * u - DMatrix::identity(positive, positive))) <= tol);
        let reference = SVD::new(a.clone(), false, false).singular_values;
        let mut reference: Vec<f64> = reference.iter().copied().collect();
        reference.sort_by(|a, b| b.total_cmp(a));
        for (s, r) in svd.sigma.iter().zip(&reference) {
            assert!(
                (s - r).abs() <= tol * scale,
                "singular value {s} vs nalgebra {r}"
            );
        }
    }

    #[test]
    fn svd_matches_nalgebra_on_random_matrices() {
        for (m, n, seed) in [
            (1, 1, 1),
            (5, 1, 2),
            (1, 5, 3),
            (6, 6, 4),
            (300, 15, 5),
            (15, 300, 6),
            (500, 40, 7),
        ] {
            check_svd(&random(m, n, seed), 1e-12);
        }
    }

    #[test]
    fn svd_of_exact_and_rank_deficient_cases() {
        let a = DMatrix::from_row_slice(3, 2, &[3.0, 0.0, 0.0, -2.0, 0.0, 0.0]);
        let svd = thin_svd(a.clone());
        assert!((svd.sigma[0] - 3.0).abs() < 1e-15 && (svd.sigma[1] - 2.0).abs() < 1e-15);
        check_svd(&a, 1e-15);
        let x = random(40, 3, 21) * random(3, 8, 22);
        check_svd(&x, 1e-12);
        let svd = thin_svd(x);
        assert!(svd.sigma[3..].iter().all(|&s| s <= 1e-12 * svd.sigma[0]));
        let zero = thin_svd(DMatrix::zeros(4, 2));
        assert_eq!(zero.sigma, vec![0.0, 0.0]);
        assert!(thin_svd(DMatrix::zeros(0, 3)).sigma.is_empty());
    }

    #[test]
    fn svd_resolves_small_singular_values() {
        // Singular values spread over 10 decades: each is found to ~ε·σ_1, where the square root of
        // a Gram's eigenvalue would only give ~√ε·σ_1 ≈ 1e-8.
        let (q1, q2) = (thin_svd(random(30, 8, 31)).u, thin_svd(random(8, 8, 32)).u);
        let sigma: Vec<f64> = (0..8).map(|i| 10f64.powi(-i * 10 / 7)).collect();
        let a = &q1 * DMatrix::from_diagonal(&sigma.clone().into()) * q2.transpose();
        let svd = thin_svd(a);
        for (s, t) in svd.sigma.iter().zip(&sigma) {
            assert!((s - t).abs() <= 1e-14, "{s} vs {t}");
        }
    }
}
