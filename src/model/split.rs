//! Split residual transfer: the observed residual is divided, per target cell, into the part that
//! the training rows' target vectors can express and the rest, and each part gets its own weight.
//!
//! [`super::Transfer::Auto`] adds `λ_e · v` to the centred ridge synthesis of target cell `e`, `v`
//! being the mean residual of the observed motions (what the signature does not explain). On
//! Bandai dataset-1 the two parts of `v` behave differently: its projection on the span of the
//! training rows' centred cell-`e` vectors (`v∥`: how the person's observed deviation reads in the
//! target action's own variation) carries most of the identity, the orthogonal rest (`v⊥`) mostly
//! error. Split transfer synthesizes `base_e + λ∥_e v∥ + λ⊥_e v⊥`, with the ridge strength and both
//! weights chosen jointly by the same inner leave-one-row-out squared error as
//! [`super::gram::InnerFolds::select`], weights boxed to `[0, TRANSFER_MAX]`.
//!
//! Everything stays in the Gram domain: a motion is a coefficient vector over the vectors of `K`,
//! and the projection needs only the inner products of `v` with the training vectors of cell `e`.

use nalgebra::{DMatrix, DVector};

use super::gram::{ridge_solve_many, Fold, InnerFolds, Query, Solution};
use super::options::{RIDGE_GRID, TRANSFER_MAX};
use super::{ModelError, Ridge};

/// Hyper-parameters of split transfer chosen by inner leave-one-out.
#[derive(Clone, Debug, PartialEq)]
pub struct SplitSelection {
    /// Relative ridge strength of the signature solve.
    pub rho: f64,
    /// Per cell, the weights of `v∥` and `v⊥` (zero for observed cells).
    pub lambda: Vec<[f64; 2]>,
}

/// Returns the non-zero entries of a coefficient vector.
fn sparse(c: &[f64]) -> Vec<(usize, f64)> {
    c.iter()
        .copied()
        .enumerate()
        .filter(|(_, w)| *w != 0.0)
        .collect()
}

/// Returns `⟨Xa, Xb⟩ = aᵀ K b` of two sparse coefficient vectors.
fn kip(k: &DMatrix<f64>, a: &[(usize, f64)], b: &[(usize, f64)]) -> f64 {
    a.iter()
        .map(|&(i, x)| x * b.iter().map(|&(j, y)| y * k[(i, j)]).sum::<f64>())
        .sum()
}

/// Returns the projection of the motion with coefficients `v` on the span of the fold's training
/// vectors of cell `e` minus their mean, as coefficients (least squares, pseudo-inverse rule of
/// [`super::PINV_RCOND`]).
pub fn project_on_cell(
    k: &DMatrix<f64>,
    fold: &Fold,
    v: &[f64],
    e: usize,
) -> Result<Vec<f64>, ModelError> {
    let m = k.nrows();
    if v.len() != m {
        return Err(ModelError::Dimension {
            what: "residual coefficients".into(),
            expected: m,
            found: v.len(),
        });
    }
    if e >= fold.cells() {
        return Err(ModelError::Index {
            what: "target cell".into(),
            index: e,
            len: fold.cells(),
        });
    }
    let members: Vec<usize> = fold.ids.iter().map(|r| r[e]).collect();
    let t = members.len();
    let inv = 1.0 / t as f64;
    // Centred Gram of the members and their centred inner products with v.
    let raw = DMatrix::from_fn(t, t, |a, b| k[(members[a], members[b])]);
    let row_mean: Vec<f64> = (0..t).map(|a| raw.row(a).sum() * inv).collect();
    let all_mean = row_mean.iter().sum::<f64>() * inv;
    let gram = DMatrix::from_fn(t, t, |a, b| {
        raw[(a, b)] - row_mean[a] - row_mean[b] + all_mean
    });
    let nz = sparse(v);
    let kv: Vec<f64> = members
        .iter()
        .map(|&i| nz.iter().map(|&(j, c)| c * k[(i, j)]).sum())
        .collect();
    let kv_mean = kv.iter().sum::<f64>() * inv;
    let b = DVector::from_iterator(t, kv.iter().map(|x| x - kv_mean));
    let a = ridge_solve_many(&gram, &b, &[0.0])
        .pop()
        .unwrap_or_else(|| DVector::zeros(t));
    // Σ a_t (x_t − mean) = Σ (a_t − ā) x_t.
    let a_mean = a.sum() * inv;
    let mut out = vec![0.0; m];
    for (&i, &w) in members.iter().zip(a.iter()) {
        out[i] += w - a_mean;
    }
    Ok(out)
}

/// Returns the synthesized motion of cell `e` as coefficients: the fold's synthesis without transfer
/// plus `lambda[0] · v∥ + lambda[1] · v⊥` of the observed motions' mean residual.
pub fn split_coefficients(
    k: &DMatrix<f64>,
    fold: &Fold,
    observed: &[&Query],
    sol: &Solution,
    e: usize,
    lambda: [f64; 2],
) -> Result<Vec<f64>, ModelError> {
    let mut coef = fold.base_coefficients(sol, e)?;
    if lambda == [0.0, 0.0] {
        return Ok(coef);
    }
    let v = fold.residual_coefficients(observed, sol)?;
    let par = project_on_cell(k, fold, &v, e)?;
    for ((c, vi), pi) in coef.iter_mut().zip(&v).zip(&par) {
        *c += lambda[0] * pi + lambda[1] * (vi - pi);
    }
    Ok(coef)
}

/// Minimises `λᵀ A λ + 2 bᵀ λ` over the box `[0, hi]²` (`A` positive semi-definite); returns the
/// minimiser and the minimum. The optimum is inside or on an edge, where the 1-D problem is a
/// clamped quotient, so checking the interior point and the four edges is exact.
fn box_quadratic(a: [[f64; 2]; 2], b: [f64; 2], hi: f64) -> ([f64; 2], f64) {
    let value = |l: [f64; 2]| {
        a[0][0] * l[0] * l[0]
            + 2.0 * a[0][1] * l[0] * l[1]
            + a[1][1] * l[1] * l[1]
            + 2.0 * (b[0] * l[0] + b[1] * l[1])
    };
    let mut cands: Vec<[f64; 2]> = Vec::with_capacity(5);
    let det = a[0][0] * a[1][1] - a[0][1] * a[0][1];
    if det > 1e-12 * (a[0][0] * a[1][1]).abs().max(f64::MIN_POSITIVE) {
        let l0 = (-b[0] * a[1][1] + b[1] * a[0][1]) / det;
        let l1 = (-b[1] * a[0][0] + b[0] * a[0][1]) / det;
        if (0.0..=hi).contains(&l0) && (0.0..=hi).contains(&l1) {
            cands.push([l0, l1]);
        }
    }
    let clamp = |num: f64, den: f64| {
        if den > 0.0 {
            (num / den).clamp(0.0, hi)
        } else if num > 0.0 {
            hi
        } else {
            0.0
        }
    };
    for fixed in [0.0, hi] {
        cands.push([fixed, clamp(-(b[1] + a[0][1] * fixed), a[1][1])]);
        cands.push([clamp(-(b[0] + a[0][1] * fixed), a[0][0]), fixed]);
    }
    cands
        .into_iter()
        .map(|l| (l, value(l)))
        .min_by(|x, y| x.1.total_cmp(&y.1))
        .unwrap_or(([0.0, 0.0], 0.0))
}

/// Chooses `ρ` and the per-target weights of `v∥` and `v⊥` for an observed set of cells by
/// leave-one-row-out squared error inside the training rows of `inner`.
pub fn select_split(
    k: &DMatrix<f64>,
    inner: &InnerFolds,
    observed: &[usize],
    ridge: Ridge,
) -> Result<SplitSelection, ModelError> {
    let cells = inner.folds.first().map_or(0, |(_, f)| f.cells());
    let rhos: Vec<f64> = match ridge {
        Ridge::None => vec![0.0],
        Ridge::Fixed(r) => vec![r],
        Ridge::Auto => RIDGE_GRID.to_vec(),
    };
    let targets: Vec<usize> = (0..cells).filter(|e| !observed.contains(e)).collect();
    // acc[ρ][e] = (A, b, ‖err‖²) summed over inner folds, components (v∥, v⊥).
    let mut acc = vec![vec![([[0.0; 2]; 2], [0.0; 2], 0.0); cells]; rhos.len()];
    for (own, fold) in &inner.folds {
        let queries: Vec<Query> = observed
            .iter()
            .map(|&c| fold.query(k, own[c], c))
            .collect::<Result<_, _>>()?;
        let qrefs: Vec<&Query> = queries.iter().collect();
        for (ri, sol) in fold.solve_many(&qrefs, &rhos)?.iter().enumerate() {
            let v = fold.residual_coefficients(&qrefs, sol)?;
            for &e in &targets {
                let par = project_on_cell(k, fold, &v, e)?;
                let perp: Vec<f64> = v.iter().zip(&par).map(|(a, b)| a - b).collect();
                let mut err = fold.base_coefficients(sol, e)?;
                err[own[e]] -= 1.0;
                let (ps, qs, es) = (sparse(&par), sparse(&perp), sparse(&err));
                let pp = kip(k, &ps, &ps);
                let qq = kip(k, &qs, &qs);
                let pq = kip(k, &ps, &qs);
                let a = &mut acc[ri][e];
                a.0[0][0] += pp;
                a.0[1][1] += qq;
                a.0[0][1] += pq;
                a.0[1][0] += pq;
                a.1[0] += kip(k, &ps, &es);
                a.1[1] += kip(k, &qs, &es);
                a.2 += kip(k, &es, &es);
            }
        }
    }
    let mut best: Option<(f64, SplitSelection)> = None;
    for (ri, &rho) in rhos.iter().enumerate() {
        let mut total = 0.0;
        let mut lambda = vec![[0.0; 2]; cells];
        for &e in &targets {
            let (a, b, c0) = acc[ri][e];
            let (l, value) = box_quadratic(a, b, TRANSFER_MAX);
            lambda[e] = l;
            total += c0 + value;
        }
        if best.as_ref().map_or(true, |(t, _)| total < *t) {
            best = Some((total, SplitSelection { rho, lambda }));
        }
    }
    Ok(best.map_or(
        SplitSelection {
            rho: 0.0,
            lambda: vec![[0.0; 2]; cells],
        },
        |(_, s)| s,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_quadratic_finds_interior_and_edge_minima() {
        let a = [[2.0, 0.5], [0.5, 1.0]];
        // Interior: A λ = −b at λ = (0.4, 0.6).
        let l = [0.4, 0.6];
        let b = [
            -(a[0][0] * l[0] + a[0][1] * l[1]),
            -(a[1][0] * l[0] + a[1][1] * l[1]),
        ];
        let (got, _) = box_quadratic(a, b, 1.5);
        assert!((got[0] - 0.4).abs() < 1e-12 && (got[1] - 0.6).abs() < 1e-12);
        // A negative unconstrained optimum in the first weight lands on its lower edge.
        let (got, v) = box_quadratic([[1.0, 0.0], [0.0, 1.0]], [1.0, -0.5], 1.5);
        assert_eq!(got, [0.0, 0.5]);
        assert!((v + 0.25).abs() < 1e-12);
        // Too large an optimum is capped.
        let (got, _) = box_quadratic([[1.0, 0.0], [0.0, 1.0]], [-5.0, -5.0], 1.5);
        assert_eq!(got, [1.5, 1.5]);
    }
}
