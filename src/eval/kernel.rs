//! Kernel transfer: a Gaussian-kernel ridge regression across training rows, plus residual transfer.
//!
//! The centred ridge signature is a *linear* kernel ridge regression from the observed cells of a
//! row to its other cells. On Bandai dataset-1 a Gaussian kernel on the observed cells does better:
//! the synthesis of cell `e` is `m_e + Σ_t a_t (x_{t,e} − m_e)` with
//! `a = (K_σ + μ I)⁻¹ k_σ(y)`, `K_σ[t, u] = exp(−d²(t, u) / 2σ²)` the kernel between training
//! rows over the observed cells, `d²` the summed squared distance of their observed vectors and
//! `σ² = s · median d²`; then `λ_e ×` the mean residual of the observed motions,
//! `mean_O (y_c − m_c − Σ_t a_t (x_{t,c} − m_c))`, is added as in [`crate::model::Transfer::Auto`].
//! The bandwidth factor `s` (from [`KERNEL_SCALES`]), the ridge `μ` (from [`KERNEL_RIDGES`]) and
//! every target's `λ_e` (clamped to `[0, TRANSFER_MAX]`) are chosen by leave-one-row-out squared
//! error inside the training rows, never on the held-out row.
//!
//! Everything runs on the Gram matrix `K` of the vectors: a synthesized motion is a coefficient
//! vector over them (see [`crate::model::gram`]).

use nalgebra::{DMatrix, DVector};

use crate::model::{ModelError, TRANSFER_MAX};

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
    /// The row weights `w`: the base of cell `e` is `Σ_t w_t x_{t,e}`.
    pub weights: Vec<f64>,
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
        let cells: Vec<usize> = observed.iter().map(|&(c, _)| c).collect();
        let dist = row_distances(k, &self.ids, &cells);
        let query: Vec<f64> = self
            .ids
            .iter()
            .map(|r| {
                observed
                    .iter()
                    .map(|&(c, j)| squared_distance(k, r[c], j))
                    .sum()
            })
            .collect();
        if !(scale.is_finite() && scale > 0.0) {
            return Err(ModelError::Options(format!(
                "kernel bandwidth must be finite and > 0, got {scale}"
            )));
        }
        if !(ridge.is_finite() && ridge > 0.0) {
            return Err(ModelError::Options(format!(
                "kernel ridge must be finite and > 0, got {ridge}"
            )));
        }
        let all: Vec<usize> = (0..self.ids.len()).collect();
        let kernel = Kernel::new(&dist, &all, median_distance(&dist, &all), scale);
        let w = kernel.weights(ridge, &query)?;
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
        Ok(KernelFit {
            weights: w,
            base,
            residual,
        })
    }

    /// Chooses the bandwidth, the ridge and every target's transfer weight for the observed cells
    /// by leave-one-row-out squared error inside these rows: with `u` a left-out row's synthesis
    /// of a target minus its truth and `v` the mean residual of its observed vectors, the error of
    /// weight `λ` is `‖u + λ v‖²`, summed over the left-out rows.
    pub fn select(
        &self,
        k: &DMatrix<f64>,
        observed: &[usize],
    ) -> Result<KernelSelection, ModelError> {
        let t = self.ids.len();
        if t < 3 {
            return Err(ModelError::Options(format!(
                "choosing the kernel by inner leave-one-out needs at least 3 training rows, got {t}"
            )));
        }
        // The Gram matrix and the cells, checked before the forms index them (vector 0 exists).
        self.check(k, &observed.iter().map(|&c| (c, 0)).collect::<Vec<_>>())?;
        let targets: Vec<usize> = (0..self.cells())
            .filter(|e| !observed.contains(e))
            .collect();
        let forms = ErrorForms::new(k, &self.ids, observed, &targets);
        let n = observed.len() as f64;
        // acc[grid point][e] = Σ over left-out rows of (‖u‖², ⟨u, v⟩, ‖v‖²), scale-major.
        let grid = KERNEL_SCALES.len() * KERNEL_RIDGES.len();
        let mut acc = vec![vec![(0.0, 0.0, 0.0); self.cells()]; grid];
        for u in 0..t {
            let kept: Vec<usize> = (0..t).filter(|&a| a != u).collect();
            let query: Vec<f64> = kept.iter().map(|&a| forms.dist[(a, u)]).collect();
            let median = median_distance(&forms.dist, &kept);
            let vv = Restricted::new(&forms.vv, &kept, u);
            let targets_u: Vec<(Restricted, Restricted)> = forms
                .targets
                .iter()
                .map(|(ee, es)| (Restricted::new(ee, &kept, u), Restricted::new(es, &kept, u)))
                .collect();
            for (si, &scale) in KERNEL_SCALES.iter().enumerate() {
                let kernel = Kernel::new(&forms.dist, &kept, median, scale);
                for (ri, &ridge) in KERNEL_RIDGES.iter().enumerate() {
                    let w = DVector::from_vec(kernel.weights(ridge, &query)?);
                    let vv = vv.distance(&w) / (n * n);
                    let a = &mut acc[si * KERNEL_RIDGES.len() + ri];
                    for (&e, (ee, es)) in targets.iter().zip(&targets_u) {
                        a[e].0 += ee.distance(&w);
                        a[e].1 += es.cross(&w) / n;
                        a[e].2 += vv;
                    }
                }
            }
        }
        choose(&acc, &targets, self.cells())
    }
}

/// Returns the grid point with the smallest summed squared error, every target's transfer weight
/// chosen in `[0, TRANSFER_MAX]`.
fn choose(
    acc: &[Vec<(f64, f64, f64)>],
    targets: &[usize],
    cells: usize,
) -> Result<KernelSelection, ModelError> {
    let mut best: Option<(f64, KernelSelection)> = None;
    for (g, point) in acc.iter().enumerate() {
        let mut total = 0.0;
        let mut lambda = vec![0.0; cells];
        for &e in targets {
            let (uu, uv, vv) = point[e];
            let l = if vv > 0.0 {
                (-uv / vv).clamp(0.0, TRANSFER_MAX)
            } else {
                0.0
            };
            lambda[e] = l;
            total += uu + 2.0 * l * uv + l * l * vv;
        }
        if best.as_ref().map_or(true, |(b, _)| total < *b) {
            let selection = KernelSelection {
                scale: KERNEL_SCALES[g / KERNEL_RIDGES.len()],
                ridge: KERNEL_RIDGES[g % KERNEL_RIDGES.len()],
                lambda,
            };
            best = Some((total, selection));
        }
    }
    best.map(|(_, s)| s)
        .ok_or_else(|| ModelError::Numeric("no kernel candidate".into()))
}

/// Returns `‖x_i − x_j‖²` from the Gram matrix `K` (clamped at 0 against rounding).
fn squared_distance(k: &DMatrix<f64>, i: usize, j: usize) -> f64 {
    (k[(i, i)] + k[(j, j)] - 2.0 * k[(i, j)]).max(0.0)
}

/// Returns the squared distances between rows over the cells `cells`.
fn row_distances(k: &DMatrix<f64>, ids: &[Vec<usize>], cells: &[usize]) -> DMatrix<f64> {
    let t = ids.len();
    DMatrix::from_fn(t, t, |a, b| {
        cells
            .iter()
            .map(|&c| squared_distance(k, ids[a][c], ids[b][c]))
            .sum()
    })
}

/// Returns the median squared distance between distinct rows of `rows` (the positive ones; 1 when
/// every row coincides: any positive scale then gives the same flat weights).
fn median_distance(dist: &DMatrix<f64>, rows: &[usize]) -> f64 {
    let mut d: Vec<f64> = rows
        .iter()
        .enumerate()
        .flat_map(|(i, &a)| rows[i + 1..].iter().map(move |&b| dist[(a, b)]))
        .filter(|&x| x > 0.0)
        .collect();
    d.sort_by(f64::total_cmp);
    match d.len() {
        0 => 1.0,
        n if n % 2 == 1 => d[n / 2],
        n => 0.5 * (d[n / 2 - 1] + d[n / 2]),
    }
}

/// The Gaussian kernel of one bandwidth between some training rows.
struct Kernel {
    /// `2σ²`.
    width: f64,
    /// `K_σ` between the rows (its lower triangle, all the factorisation reads).
    gram: DMatrix<f64>,
}

impl Kernel {
    /// Returns the kernel between the rows `rows` for bandwidth factor `scale` of `median`.
    fn new(dist: &DMatrix<f64>, rows: &[usize], median: f64, scale: f64) -> Kernel {
        let width = 2.0 * scale * median;
        let t = rows.len();
        let mut gram = DMatrix::zeros(t, t);
        for b in 0..t {
            for a in b..t {
                gram[(a, b)] = (-dist[(rows[a], rows[b])] / width).exp();
            }
        }
        Kernel { width, gram }
    }

    /// Returns the row weights `w_t = a_t + (1 − Σa)/T` with `a = (K_σ + μ I)⁻¹ k_σ(y)`, `query`
    /// holding the observed vectors' squared distances to the rows: the synthesis of cell `e` is
    /// `Σ_t w_t x_{t,e}` (the mean plus the kernel regression).
    fn weights(&self, ridge: f64, query: &[f64]) -> Result<Vec<f64>, ModelError> {
        let t = query.len();
        let shifted = &self.gram + DMatrix::identity(t, t) * ridge;
        let chol = shifted
            .cholesky()
            .ok_or_else(|| ModelError::Numeric("kernel matrix is not positive definite".into()))?;
        let k = DVector::from_iterator(t, query.iter().map(|d| (-d / self.width).exp()));
        let a = chol.solve(&k);
        let shift = (1.0 - a.sum()) / t as f64;
        Ok(a.iter().map(|x| x + shift).collect())
    }
}

/// The error forms of a selection over all training rows, as row × row matrices of inner
/// products: an inner fold (every row but `u`) reads the entries of its rows and of `u`
/// ([`Restricted`]). With `s_a` the sum of row `a`'s observed vectors, `vv[a, b] = ⟨s_a, s_b⟩`;
/// per target `e`, `ee[a, b] = ⟨x_{a,e}, x_{b,e}⟩` and `es[a, b] = ⟨x_{a,e}, s_b⟩`.
struct ErrorForms {
    /// Squared distances between rows over the observed cells.
    dist: DMatrix<f64>,
    vv: DMatrix<f64>,
    /// Per target, `(ee, es)`.
    targets: Vec<(DMatrix<f64>, DMatrix<f64>)>,
}

impl ErrorForms {
    fn new(
        k: &DMatrix<f64>,
        ids: &[Vec<usize>],
        observed: &[usize],
        targets: &[usize],
    ) -> ErrorForms {
        let t = ids.len();
        let kk = |a: usize, c: usize, b: usize, d: usize| k[(ids[a][c], ids[b][d])];
        let vv = DMatrix::from_fn(t, t, |a, b| {
            observed
                .iter()
                .flat_map(|&c| observed.iter().map(move |&d| kk(a, c, b, d)))
                .sum()
        });
        let targets = targets
            .iter()
            .map(|&e| {
                let ee = DMatrix::from_fn(t, t, |a, b| kk(a, e, b, e));
                let es =
                    DMatrix::from_fn(t, t, |a, b| observed.iter().map(|&c| kk(a, e, b, c)).sum());
                (ee, es)
            })
            .collect();
        ErrorForms {
            dist: row_distances(k, ids, observed),
            vv,
            targets,
        }
    }
}

/// A form of [`ErrorForms`] seen from the inner fold that leaves row `u` out: its entries between
/// the kept rows, between them and `u`, and at `u`.
struct Restricted {
    kept: DMatrix<f64>,
    to_u: DVector<f64>,
    from_u: DVector<f64>,
    at_u: f64,
}

impl Restricted {
    fn new(m: &DMatrix<f64>, kept: &[usize], u: usize) -> Restricted {
        let t = kept.len();
        Restricted {
            kept: DMatrix::from_fn(t, t, |a, b| m[(kept[a], kept[b])]),
            to_u: DVector::from_fn(t, |a, _| m[(kept[a], u)]),
            from_u: DVector::from_fn(t, |b, _| m[(u, kept[b])]),
            at_u: m[(u, u)],
        }
    }

    /// Returns `‖Σ_t w_t z_t − z_u‖²` for vectors `z` whose inner products the form holds.
    fn distance(&self, w: &DVector<f64>) -> f64 {
        w.dot(&(&self.kept * w)) - 2.0 * w.dot(&self.to_u) + self.at_u
    }

    /// Returns `⟨Σ_t w_t x_t − x_u, s_u − Σ_t w_t s_t⟩` for the form `⟨x_a, s_b⟩`.
    fn cross(&self, w: &DVector<f64>) -> f64 {
        w.dot(&self.to_u) + w.dot(&self.from_u) - w.dot(&(&self.kept * w)) - self.at_u
    }
}
