//! Kernel transfer: a Gaussian-kernel ridge regression across training rows, plus residual transfer.
//!
//! The centred ridge signature is a *linear* kernel ridge regression from the observed cells of a
//! row to its other cells. On Bandai dataset-1 a Gaussian kernel on the observed cells does better:
//! the synthesis of cell `e` is `m_e + Σ_t a_t (x_{t,e} − m_e)` with
//! `a = (K_σ + μ I)⁻¹ k_σ(y)`, `K_σ[t, u] = exp(−d²(t, u) / 2σ²)` the kernel between training
//! rows over the observed cells, `d²` the summed squared distance of their observed vectors and
//! `σ² = s · median d²`; then `λ_e ×` the mean residual of the observed motions,
//! `mean_O (y_c − m_c − Σ_t a_t (x_{t,c} − m_c))`, is added as in [`super::Transfer::Auto`].
//! The bandwidth factor `s` (from [`KERNEL_SCALES`]), the ridge `μ` (from [`KERNEL_RIDGES`]) and
//! every target's `λ_e` (clamped to `[0, TRANSFER_MAX]`) are chosen by leave-one-row-out squared
//! error inside the training rows, never on the held-out row.
//!
//! Everything runs on the Gram matrix `K` of the vectors: a synthesized motion is a coefficient
//! vector over them (see [`super::gram`]).

use nalgebra::{DMatrix, DVector};

use super::options::TRANSFER_MAX;
use super::ModelError;

/// Bandwidth factors `s` tried: `σ² = s · median` squared distance between training rows.
pub const KERNEL_SCALES: [f64; 6] = [0.125, 0.25, 0.5, 1.0, 2.0, 4.0];

/// Ridge strengths `μ` tried (the kernel's diagonal is 1, so `μ` is relative to it).
pub const KERNEL_RIDGES: [f64; 5] = [0.001, 0.01, 0.1, 1.0, 10.0];

/// Hyper-parameters of kernel transfer chosen by inner leave-one-out.
#[derive(Clone, Debug, PartialEq)]
pub struct KernelSelection {
    /// Bandwidth factor `s`.
    pub scale: f64,
    /// Ridge strength `μ`.
    pub ridge: f64,
    /// Residual-transfer weight per cell (0 for observed cells).
    pub lambda: Vec<f64>,
}

/// A synthesis of kernel transfer for one observed set: coefficient vectors over the vectors of
/// `K` for the base of every cell and for the mean residual.
#[derive(Clone, Debug, PartialEq)]
pub struct KernelFit {
    /// Per cell, `m_e + Σ_t a_t (x_{t,e} − m_e)` as coefficients.
    pub base: Vec<Vec<f64>>,
    /// The mean residual of the observed motions as coefficients.
    pub residual: Vec<f64>,
}

/// Training rows of a kernel-transfer model: `ids[t][c]` is the vector of row `t`, cell `c`.
#[derive(Clone, Debug)]
pub struct KernelRows {
    ids: Vec<Vec<usize>>,
    m: usize,
}

impl KernelRows {
    /// Checks and keeps the training rows of a Gram matrix with `m` vectors.
    pub fn new(ids: Vec<Vec<usize>>, m: usize) -> Result<KernelRows, ModelError> {
        let cells = ids.first().map_or(0, Vec::len);
        if ids.len() < 2 || cells == 0 {
            return Err(ModelError::Corpus(
                "kernel transfer needs at least two training rows and one cell".into(),
            ));
        }
        if ids.iter().any(|r| r.len() != cells) || ids.iter().flatten().any(|&j| j >= m) {
            return Err(ModelError::Corpus(
                "kernel rows do not fit the Gram matrix".into(),
            ));
        }
        Ok(KernelRows { ids, m })
    }

    /// Returns the number of cells.
    pub fn cells(&self) -> usize {
        self.ids[0].len()
    }

    /// Checks that `observed` pairs cells with vectors of `k`.
    fn check(&self, k: &DMatrix<f64>, observed: &[(usize, usize)]) -> Result<(), ModelError> {
        if k.shape() != (self.m, self.m) {
            return Err(ModelError::Corpus(format!(
                "Gram matrix is {}×{}, the rows index {} vectors",
                k.nrows(),
                k.ncols(),
                self.m
            )));
        }
        if observed.is_empty() {
            return Err(ModelError::Corpus(
                "kernel transfer needs an observed cell".into(),
            ));
        }
        for &(c, j) in observed {
            for (what, index, len) in [("observed cell", c, self.cells()), ("vector", j, self.m)] {
                if index >= len {
                    return Err(ModelError::Index {
                        what: what.into(),
                        index,
                        len,
                    });
                }
            }
        }
        Ok(())
    }

    /// Returns the squared distances between training rows over the observed cells and from each
    /// row to the observed vectors (`observed`: `(cell, vector)` pairs), each summed over the cells
    /// in the order of `observed`.
    fn distances(&self, k: &DMatrix<f64>, observed: &[(usize, usize)]) -> (DMatrix<f64>, Vec<f64>) {
        let t = self.ids.len();
        let d2 = |i: usize, j: usize| squared_distance(k, i, j);
        let rows = DMatrix::from_fn(t, t, |a, b| {
            observed
                .iter()
                .map(|&(c, _)| d2(self.ids[a][c], self.ids[b][c]))
                .sum()
        });
        let query = (0..t)
            .map(|a| observed.iter().map(|&(c, j)| d2(self.ids[a][c], j)).sum())
            .collect();
        (rows, query)
    }

    /// Synthesizes every cell for the observed `(cell, vector)` pairs with bandwidth factor `scale`
    /// and ridge `ridge`.
    pub fn fit(
        &self,
        k: &DMatrix<f64>,
        observed: &[(usize, usize)],
        scale: f64,
        ridge: f64,
    ) -> Result<KernelFit, ModelError> {
        self.check(k, observed)?;
        let (rows, query) = self.distances(k, observed);
        self.fit_from(&rows, &query, observed, scale, ridge)
    }

    fn fit_from(
        &self,
        rows: &DMatrix<f64>,
        query: &[f64],
        observed: &[(usize, usize)],
        scale: f64,
        ridge: f64,
    ) -> Result<KernelFit, ModelError> {
        let w = weights(rows, query, median_distance(rows), scale, ridge)?;
        let base = (0..self.cells())
            .map(|e| {
                let mut coef = vec![0.0; self.m];
                for (r, wt) in self.ids.iter().zip(&w) {
                    coef[r[e]] += wt;
                }
                coef
            })
            .collect();
        let mut residual = vec![0.0; self.m];
        let f = 1.0 / observed.len() as f64;
        for &(c, j) in observed {
            residual[j] += f;
            for (r, wt) in self.ids.iter().zip(&w) {
                residual[r[c]] -= f * wt;
            }
        }
        Ok(KernelFit { base, residual })
    }

    /// Chooses the bandwidth, the ridge and every target's transfer weight for the observed cells
    /// by leave-one-row-out squared error inside these rows.
    pub fn select(
        &self,
        k: &DMatrix<f64>,
        observed: &[usize],
    ) -> Result<KernelSelection, ModelError> {
        let t = self.ids.len();
        let cells = self.cells();
        if t < 3 {
            return Err(ModelError::Options(format!(
                "choosing the kernel by inner leave-one-out needs at least 3 training rows, got {t}"
            )));
        }
        let targets: Vec<usize> = (0..cells).filter(|e| !observed.contains(e)).collect();
        // Scale-major, as the accumulation below indexes it.
        let grid: Vec<(f64, f64)> = KERNEL_SCALES
            .iter()
            .flat_map(|&s| KERNEL_RIDGES.iter().map(move |&r| (s, r)))
            .collect();
        // acc[grid point][e] = Σ over inner folds of (‖u‖², ⟨u, v⟩, ‖v‖²).
        let mut acc = vec![vec![(0.0, 0.0, 0.0); cells]; grid.len()];
        let n = observed.len() as f64;
        // The Gram matrix and the cells, checked before the tables index them (vector 0 exists).
        self.check(k, &observed.iter().map(|&c| (c, 0)).collect::<Vec<_>>())?;
        // Squared distances between all training rows per observed cell, computed once: every
        // inner fold's distances are sums of their entries (in the order of `observed`, as in
        // [`KernelRows::distances`]).
        let d2 = |i: usize, j: usize| squared_distance(k, i, j);
        let tables: Vec<DMatrix<f64>> = observed
            .iter()
            .map(|&c| DMatrix::from_fn(t, t, |a, b| d2(self.ids[a][c], self.ids[b][c])))
            .collect();
        let mut mw = vec![0.0; t - 1];
        for u in 0..t {
            let kept: Vec<usize> = (0..t).filter(|&x| x != u).collect();
            let rest = KernelRows {
                ids: kept.iter().map(|&x| self.ids[x].clone()).collect(),
                m: self.m,
            };
            let own = &self.ids[u];
            let obs: Vec<(usize, usize)> = observed.iter().map(|&c| (c, own[c])).collect();
            rest.check(k, &obs)?;
            let rows = DMatrix::from_fn(t - 1, t - 1, |a, b| {
                tables.iter().map(|d| d[(kept[a], kept[b])]).sum()
            });
            let query: Vec<f64> = kept
                .iter()
                .map(|&a| tables.iter().map(|d| d[(a, u)]).sum())
                .collect();
            let median = median_distance(&rows);
            let terms = InnerTerms::new(k, &rest, own, observed, &targets);
            for (si, &scale) in KERNEL_SCALES.iter().enumerate() {
                let kernel = Bandwidth::new(&rows, &query, median, scale)?;
                for (ri, &ridge) in KERNEL_RIDGES.iter().enumerate() {
                    let w = DVector::from_vec(kernel.weights(ridge)?);
                    let mut quad = |m: &DMatrix<f64>| quad_form(m, &w, &mut mw);
                    let vv = (terms.vv.0 - w.dot(&terms.vv.1) + quad(&terms.vv.2)) / (n * n);
                    for (&e, tt) in targets.iter().zip(&terms.targets) {
                        let uu = quad(&tt.uu.2) - 2.0 * w.dot(&tt.uu.1) + tt.uu.0;
                        let uv = (w.dot(&tt.uv.1) - quad(&tt.uv.2) - tt.uv.0) / n;
                        let a = &mut acc[si * KERNEL_RIDGES.len() + ri][e];
                        a.0 += uu;
                        a.1 += uv;
                        a.2 += vv;
                    }
                }
            }
        }
        let mut best: Option<(f64, KernelSelection)> = None;
        for (g, &(scale, ridge)) in grid.iter().enumerate() {
            let mut total = 0.0;
            let mut lambda = vec![0.0; cells];
            for &e in &targets {
                let (uu, uv, vv) = acc[g][e];
                let l = if vv > 0.0 {
                    (-uv / vv).clamp(0.0, TRANSFER_MAX)
                } else {
                    0.0
                };
                lambda[e] = l;
                total += uu + 2.0 * l * uv + l * l * vv;
            }
            if best.as_ref().map_or(true, |(b, _)| total < *b) {
                best = Some((
                    total,
                    KernelSelection {
                        scale,
                        ridge,
                        lambda,
                    },
                ));
            }
        }
        best.map(|(_, s)| s)
            .ok_or_else(|| ModelError::Numeric("no kernel candidate".into()))
    }
}

/// Returns the median squared distance between distinct rows (1 when every row coincides: any
/// positive scale then gives the same flat weights).
fn median_distance(rows: &DMatrix<f64>) -> f64 {
    let t = rows.nrows();
    let mut off: Vec<f64> = (0..t)
        .flat_map(|a| (0..t).filter(move |&b| b != a).map(move |b| (a, b)))
        .map(|(a, b)| rows[(a, b)])
        .filter(|d| *d > 0.0)
        .collect();
    crate::order::sort_by(&mut off, f64::total_cmp);
    let n = off.len();
    match n {
        0 => 1.0,
        _ if n % 2 == 1 => off[n / 2],
        _ => 0.5 * (off[n / 2 - 1] + off[n / 2]),
    }
}

/// Returns the row weights `w_t = a_t + (1 − Σa)/T` with `a = (K_σ + μ I)⁻¹ k_σ(y)`, so that the
/// synthesis of cell `e` is `Σ_t w_t x_{t,e}` (the mean plus the kernel regression).
fn weights(
    rows: &DMatrix<f64>,
    query: &[f64],
    median: f64,
    scale: f64,
    ridge: f64,
) -> Result<Vec<f64>, ModelError> {
    Bandwidth::new(rows, query, median, scale)?.weights(ridge)
}

/// Returns `‖x_i − x_j‖²` from the Gram matrix `K` (clamped at 0 against rounding).
fn squared_distance(k: &DMatrix<f64>, i: usize, j: usize) -> f64 {
    (k[(i, i)] + k[(j, j)] - 2.0 * k[(i, j)]).max(0.0)
}

/// The Gaussian kernel of one bandwidth: `K_σ` between the training rows and `k_σ(y)` to the
/// observed vectors, shared by every ridge strength of that bandwidth.
struct Bandwidth {
    gram: DMatrix<f64>,
    kq: DVector<f64>,
}

impl Bandwidth {
    fn new(
        rows: &DMatrix<f64>,
        query: &[f64],
        median: f64,
        scale: f64,
    ) -> Result<Bandwidth, ModelError> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(ModelError::Options(format!(
                "kernel bandwidth must be finite and > 0, got {scale}"
            )));
        }
        let width = 2.0 * scale * median;
        Ok(Bandwidth {
            gram: rows.map(|d| (-d / width).exp()),
            kq: DVector::from_iterator(query.len(), query.iter().map(|d| (-d / width).exp())),
        })
    }

    /// Returns the row weights for ridge strength `ridge` (see [`weights`]).
    fn weights(&self, ridge: f64) -> Result<Vec<f64>, ModelError> {
        if !(ridge.is_finite() && ridge > 0.0) {
            return Err(ModelError::Options(format!(
                "kernel ridge must be finite and > 0, got {ridge}"
            )));
        }
        let t = self.gram.nrows();
        let mut gram = self.gram.clone();
        for a in 0..t {
            gram[(a, a)] += ridge;
        }
        let a = gram
            .cholesky()
            .map(|c| c.solve(&self.kq))
            .ok_or_else(|| ModelError::Numeric("kernel matrix is not positive definite".into()))?;
        let shift = (1.0 - a.sum()) / t as f64;
        Ok(a.iter().map(|x| x + shift).collect())
    }
}

/// Returns `wᵀ M w` (`M` square, the size of `w`) with exactly the operations of nalgebra's
/// `w.dot(&(M * w))`: its column-by-column `gemv`, then `dot`'s eight-way unrolled sum. The
/// selection is a comparison of such sums, so it keeps its bits; `y` is the product's buffer.
fn quad_form(m: &DMatrix<f64>, w: &DVector<f64>, y: &mut [f64]) -> f64 {
    let (a, w) = (m.as_slice(), w.as_slice());
    let n = w.len();
    if n == 0 {
        return 0.0;
    }
    for (yi, c) in y.iter_mut().zip(&a[..n]) {
        *yi = c * w[0];
    }
    for (col, &x) in a.chunks_exact(n).zip(w).skip(1) {
        for (yi, c) in y.iter_mut().zip(col) {
            *yi += c * x;
        }
    }
    let mut acc = [0.0; 8];
    let mut i = 0;
    while n - i >= 8 {
        for (k, s) in acc.iter_mut().enumerate() {
            *s += w[i + k] * y[i + k];
        }
        i += 8;
    }
    let mut res = 0.0;
    res += acc[0] + acc[4];
    res += acc[1] + acc[5];
    res += acc[2] + acc[6];
    res += acc[3] + acc[7];
    for k in i..n {
        res += w[k] * y[k];
    }
    res
}

/// A quadratic form in the row weights `w`: `(constant, linear, matrix)`.
type Form = (f64, DVector<f64>, DMatrix<f64>);

/// Per target of an inner fold: `‖u‖² = wᵀ M w − 2 wᵀ l + c` and `n ⟨u, v⟩ = wᵀ l − wᵀ M w − c`.
struct TargetForms {
    uu: Form,
    uv: Form,
}

/// The parts of one inner fold's error terms that do not depend on the kernel's weights, so that
/// every grid point costs a few `T × T` products: `u` is the synthesis of a target minus the
/// held-out row's vector, `v` the mean residual of its observed vectors.
struct InnerTerms {
    /// `n² ‖v‖² = c − wᵀ l + wᵀ M w`.
    vv: Form,
    targets: Vec<TargetForms>,
}

impl InnerTerms {
    fn new(
        k: &DMatrix<f64>,
        rest: &KernelRows,
        own: &[usize],
        observed: &[usize],
        targets: &[usize],
    ) -> InnerTerms {
        let t = rest.ids.len();
        let col = |c: usize| -> Vec<usize> { rest.ids.iter().map(|r| r[c]).collect() };
        let block = |a: &[usize], b: &[usize]| DMatrix::from_fn(t, t, |i, j| k[(a[i], b[j])]);
        let cross = |a: &[usize], j: usize| DVector::from_iterator(t, a.iter().map(|&i| k[(i, j)]));
        let obs_cols: Vec<Vec<usize>> = observed.iter().map(|&c| col(c)).collect();
        let mut vv = (0.0, DVector::zeros(t), DMatrix::zeros(t, t));
        for (ca, &c) in obs_cols.iter().zip(observed) {
            for (cb, &d) in obs_cols.iter().zip(observed) {
                vv.0 += k[(own[c], own[d])];
                vv.1 += cross(ca, own[d]) + cross(cb, own[c]);
                vv.2 += block(ca, cb);
            }
        }
        let targets = targets
            .iter()
            .map(|&e| {
                let ce = col(e);
                let mut uv = (0.0, DVector::zeros(t), DMatrix::zeros(t, t));
                for (co, &c) in obs_cols.iter().zip(observed) {
                    uv.0 += k[(own[e], own[c])];
                    uv.1 += cross(&ce, own[c]) + cross(co, own[e]);
                    uv.2 += block(&ce, co);
                }
                TargetForms {
                    uu: (k[(own[e], own[e])], cross(&ce, own[e]), block(&ce, &ce)),
                    uv,
                }
            })
            .collect();
        InnerTerms { vv, targets }
    }
}

#[cfg(test)]
mod tests {
    use super::quad_form;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn quad_form_has_the_bits_of_nalgebras_product_and_dot() {
        let value = |i: usize| {
            let x = (i as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
            (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        for n in 1..=21 {
            let m = DMatrix::from_fn(n, n, |i, j| value(i * 31 + j * 7 + n));
            let w = DVector::from_fn(n, |i, _| value(1000 + i * 13 + n));
            let mut y = vec![0.0; n];
            let want = w.dot(&(&m * &w));
            assert_eq!(
                quad_form(&m, &w, &mut y).to_bits(),
                want.to_bits(),
                "n = {n}"
            );
        }
    }
}
