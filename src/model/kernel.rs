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

use nalgebra::DMatrix;

use super::gram::lane_dot;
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

    /// Returns the squared distances between training rows over the cells `cells`, summed in their
    /// order.
    fn row_distances(
        &self,
        k: &DMatrix<f64>,
        cells: impl Iterator<Item = usize> + Clone,
    ) -> DMatrix<f64> {
        let t = self.ids.len();
        DMatrix::from_fn(t, t, |a, b| {
            cells
                .clone()
                .map(|c| squared_distance(k, self.ids[a][c], self.ids[b][c]))
                .sum()
        })
    }

    /// Synthesizes every cell for the observed `(cell, vector)` pairs with bandwidth factor `scale`
    /// and ridge `ridge`.
    // Not inlined (nor is `select`): a caller's loop over cases gains nothing from it, and V8
    // compiles a wasm function past a size limit with a slower register allocator.
    #[inline(never)]
    pub fn fit(
        &self,
        k: &DMatrix<f64>,
        observed: &[(usize, usize)],
        scale: f64,
        ridge: f64,
    ) -> Result<KernelFit, ModelError> {
        self.check(k, observed)?;
        let rows = self.row_distances(k, observed.iter().map(|&(c, _)| c));
        let query = self.ids.iter().map(|r| {
            observed
                .iter()
                .map(|&(c, j)| squared_distance(k, r[c], j))
                .sum()
        });
        let median = SortedDistances::new(&rows).median(&[]);
        let mut kernel = Bandwidth::default();
        kernel.fill(self.ids.len(), |a, b| rows[(a, b)], median, scale)?;
        let mut solver = RidgeSolver::<1>::default();
        solver.factor(&kernel, &[ridge])?;
        let w: Vec<f64> = solver
            .weights(&kernel, query)
            .iter()
            .map(|x| x[0])
            .collect();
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
    /// by leave-one-row-out squared error inside these rows (see `InnerErrors`).
    #[inline(never)]
    pub fn select(
        &self,
        k: &DMatrix<f64>,
        observed: &[usize],
    ) -> Result<KernelSelection, ModelError> {
        let t = self.ids.len();
        let mut inner = self.inner_errors(k, observed, t)?;
        let mut acc = grid_sums(self.cells());
        for u in 0..t {
            inner.add(&[u], &mut [(u, &mut acc)])?;
        }
        choose(&acc, &inner.targets, self.cells())
    }

    /// Returns, for every row `r` that `wanted` accepts, what [`KernelRows::select`] returns for
    /// these rows without row `r` (the same bits), failing if any of them fails; `None` for the
    /// other rows.
    ///
    /// The inner fold leaving out `u` when `r` is held out has the rows of the one leaving out `r`
    /// when `u` is held out: both are solved on one kernel factorisation per bandwidth and ridge
    /// (pairs of rows neither of which is wanted are skipped). Every row's sums still take its inner
    /// folds in row order (pair `(u, r)`, `u < r`, comes before every pair `(r, ·)`).
    #[inline(never)]
    pub fn select_each(
        &self,
        k: &DMatrix<f64>,
        observed: &[usize],
        wanted: impl Fn(usize) -> bool,
    ) -> Result<Vec<Option<KernelSelection>>, ModelError> {
        let rows = self.ids.len();
        let mut inner = self.inner_errors(k, observed, rows.saturating_sub(1))?;
        let mut accs: Vec<_> = (0..rows).map(|_| grid_sums(self.cells())).collect();
        for a in 0..rows {
            let (head, tail) = accs.split_at_mut(a + 1);
            for (b, acc_b) in (a + 1..).zip(tail) {
                if wanted(a) || wanted(b) {
                    inner.add(&[a, b], &mut [(b, &mut head[a]), (a, acc_b)])?;
                }
            }
        }
        accs.iter()
            .enumerate()
            .map(|(r, acc)| {
                wanted(r)
                    .then(|| choose(acc, &inner.targets, self.cells()))
                    .transpose()
            })
            .collect()
    }

    /// Checks a selection on `t` training rows and returns the inner errors over all these rows.
    fn inner_errors(
        &self,
        k: &DMatrix<f64>,
        observed: &[usize],
        t: usize,
    ) -> Result<InnerErrors, ModelError> {
        if t < 3 {
            return Err(ModelError::Options(format!(
                "choosing the kernel by inner leave-one-out needs at least 3 training rows, got {t}"
            )));
        }
        // The Gram matrix and the cells, checked before the tables index them (vector 0 exists).
        self.check(k, &observed.iter().map(|&c| (c, 0)).collect::<Vec<_>>())?;
        let targets: Vec<usize> = (0..self.cells())
            .filter(|e| !observed.contains(e))
            .collect();
        Ok(InnerErrors::new(self, k, observed, &targets))
    }
}

/// Per grid point (scale-major) and cell, a sum over inner folds of `(‖u‖², ⟨u, v⟩, ‖v‖²)`.
type GridSums = Vec<Vec<(f64, f64, f64)>>;

/// Returns zero sums for every grid point and each of `cells` cells.
fn grid_sums(cells: usize) -> GridSums {
    vec![vec![(0.0, 0.0, 0.0); cells]; KERNEL_SCALES.len() * KERNEL_RIDGES.len()]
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

/// The leave-one-row-out errors of kernel selections on some of a set of rows: an inner fold (the
/// rows but a few) is the full problem without those rows and columns, so the distances, their
/// sorted list and the error forms are built once over all rows (see [`FullForms`]) and each fold
/// restricts them.
struct InnerErrors {
    /// Squared distances between all rows over the observed cells (in their order, the sums an
    /// inner fold's distances between its rows and to a left-out row are).
    dist: DMatrix<f64>,
    sorted: SortedDistances,
    forms: FullForms,
    /// The target cells (not observed).
    targets: Vec<usize>,
    /// Number of observed cells.
    n: f64,
    fold: FoldForms<{ KERNEL_RIDGES.len() }>,
    queries: Vec<QueryForms>,
    kernel: Bandwidth,
    solver: RidgeSolver<{ KERNEL_RIDGES.len() }>,
}

impl InnerErrors {
    fn new(
        rows: &KernelRows,
        k: &DMatrix<f64>,
        observed: &[usize],
        targets: &[usize],
    ) -> InnerErrors {
        let dist = rows.row_distances(k, observed.iter().copied());
        InnerErrors {
            sorted: SortedDistances::new(&dist),
            dist,
            forms: FullForms::new(k, &rows.ids, observed, targets),
            targets: targets.to_vec(),
            n: observed.len() as f64,
            fold: FoldForms::default(),
            queries: Vec::new(),
            kernel: Bandwidth::default(),
            solver: RidgeSolver::default(),
        }
    }

    /// Adds the errors of the inner fold on every row but `excluded`, for every grid point: those
    /// of left-out row `u` to `acc` for every `(u, acc)` of `left_out`.
    fn add(
        &mut self,
        excluded: &[usize],
        left_out: &mut [(usize, &mut GridSums)],
    ) -> Result<(), ModelError> {
        let kept: Vec<usize> = (0..self.dist.nrows())
            .filter(|x| !excluded.contains(x))
            .collect();
        self.forms.restrict(&kept, &mut self.fold);
        self.queries
            .resize_with(left_out.len(), QueryForms::default);
        for (q, (u, _)) in self.queries.iter_mut().zip(left_out.iter()) {
            self.forms.query(*u, &kept, q);
        }
        let median = self.sorted.median(excluded);
        let dist = &self.dist;
        for (si, &scale) in KERNEL_SCALES.iter().enumerate() {
            let rows = |a: usize, b: usize| dist[(kept[a], kept[b])];
            self.kernel.fill(kept.len(), rows, median, scale)?;
            self.solver.factor(&self.kernel, &KERNEL_RIDGES)?;
            for (q, (u, acc)) in self.queries.iter().zip(left_out.iter_mut()) {
                let query = kept.iter().map(|&a| dist[(a, *u)]);
                let w = self.solver.weights(&self.kernel, query);
                let vv = self.fold.vv(q, w, self.n);
                for (ti, &e) in self.targets.iter().enumerate() {
                    let (uu, uv) = self.fold.target(q, w, ti, self.n);
                    for ri in 0..KERNEL_RIDGES.len() {
                        let a = &mut acc[si * KERNEL_RIDGES.len() + ri][e];
                        a.0 += uu[ri];
                        a.1 += uv[ri];
                        a.2 += vv[ri];
                    }
                }
            }
        }
        Ok(())
    }
}

/// The positive squared distances between distinct rows, sorted, with the rows they join: the
/// median of the rows without any one row is a filtered walk, not a new sort.
struct SortedDistances {
    /// `(d², a, b)` for every ordered pair `a ≠ b` with `d² > 0`, in non-decreasing `d²`.
    pairs: Vec<(f64, usize, usize)>,
}

impl SortedDistances {
    fn new(rows: &DMatrix<f64>) -> SortedDistances {
        let t = rows.nrows();
        let mut pairs: Vec<(f64, usize, usize)> = (0..t)
            .flat_map(|a| (0..t).filter(move |&b| b != a).map(move |b| (a, b)))
            .map(|(a, b)| (rows[(a, b)], a, b))
            .filter(|p| p.0 > 0.0)
            .collect();
        pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
        SortedDistances { pairs }
    }

    /// Returns the median squared distance between distinct rows other than `without` (1 when
    /// every row coincides: any positive scale then gives the same flat weights).
    fn median(&self, without: &[usize]) -> f64 {
        let kept = || {
            self.pairs
                .iter()
                .filter(move |&&(_, a, b)| !without.contains(&a) && !without.contains(&b))
                .map(|p| p.0)
        };
        let n = kept().count();
        let nth = |i: usize| kept().nth(i).unwrap_or(1.0);
        match n {
            0 => 1.0,
            _ if n % 2 == 1 => nth(n / 2),
            _ => 0.5 * (nth(n / 2 - 1) + nth(n / 2)),
        }
    }
}

/// Returns `‖x_i − x_j‖²` from the Gram matrix `K` (clamped at 0 against rounding).
fn squared_distance(k: &DMatrix<f64>, i: usize, j: usize) -> f64 {
    (k[(i, i)] + k[(j, j)] - 2.0 * k[(i, j)]).max(0.0)
}

/// The Gaussian kernel of one bandwidth between the training rows, `K_σ` (its lower triangle, all
/// the factorisation reads), shared by every ridge strength and left-out row. Its buffer is
/// reused from bandwidth to bandwidth.
#[derive(Default)]
struct Bandwidth {
    n: usize,
    /// `2σ²`.
    width: f64,
    /// Column-major `n × n`; only the lower triangle (with the diagonal) is set.
    gram: Vec<f64>,
}

impl Bandwidth {
    /// Sets the kernel of `n` rows with squared distances `rows(a, b)` (read for `a ≥ b`) for
    /// bandwidth factor `scale` of `median`.
    fn fill(
        &mut self,
        n: usize,
        rows: impl Fn(usize, usize) -> f64,
        median: f64,
        scale: f64,
    ) -> Result<(), ModelError> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(ModelError::Options(format!(
                "kernel bandwidth must be finite and > 0, got {scale}"
            )));
        }
        self.width = 2.0 * scale * median;
        self.n = n;
        self.gram.resize(n * n, 0.0);
        for b in 0..n {
            for a in b..n {
                self.gram[a + b * n] = (-rows(a, b) / self.width).exp();
            }
        }
        Ok(())
    }

    /// Returns the kernel `k_σ` of the squared distance `d`.
    fn of(&self, d: f64) -> f64 {
        (-d / self.width).exp()
    }
}

/// The Cholesky factors of one bandwidth's kernel for `L` ridge strengths at once, one lane each
/// (the lanes' operations are independent, so they run interleaved), and the buffers of solves.
struct RidgeSolver<const L: usize> {
    chol: Vec<[f64; L]>,
    /// The row weights of the last solve, interleaved as the factors.
    w: Vec<[f64; L]>,
}

impl<const L: usize> Default for RidgeSolver<L> {
    fn default() -> Self {
        RidgeSolver {
            chol: Vec::new(),
            w: Vec::new(),
        }
    }
}

impl<const L: usize> RidgeSolver<L> {
    /// Factors `K_σ + μ I` for every ridge strength `μ` of `ridges`.
    fn factor(&mut self, kernel: &Bandwidth, ridges: &[f64; L]) -> Result<(), ModelError> {
        if let Some(bad) = ridges.iter().find(|r| !(r.is_finite() && **r > 0.0)) {
            return Err(ModelError::Options(format!(
                "kernel ridge must be finite and > 0, got {bad}"
            )));
        }
        let n = kernel.n;
        self.chol.clear();
        self.chol.extend(kernel.gram.iter().map(|&g| [g; L]));
        for a in 0..n {
            for (x, r) in self.chol[a + a * n].iter_mut().zip(ridges) {
                *x += r;
            }
        }
        if cholesky_factor(&mut self.chol, n) {
            Ok(())
        } else {
            Err(ModelError::Numeric(
                "kernel matrix is not positive definite".into(),
            ))
        }
    }

    /// Returns the row weights `w_t = a_t + (1 − Σa)/T` with `a = (K_σ + μ I)⁻¹ k_σ(y)` for the
    /// squared distances `query` of the observed vectors to the rows, every ridge strength of the
    /// last [`RidgeSolver::factor`] in its lane: the synthesis of cell `e` is `Σ_t w_t x_{t,e}`
    /// (the mean plus the kernel regression).
    fn weights(&mut self, kernel: &Bandwidth, query: impl Iterator<Item = f64>) -> &[[f64; L]] {
        let n = kernel.n;
        self.w.clear();
        self.w.extend(query.map(|d| [kernel.of(d); L]));
        cholesky_solve(&self.chol, &mut self.w, n);
        let shift: [f64; L] = std::array::from_fn(|l| {
            let sum = self.w.iter().fold(0.0, |s, x| s + x[l]);
            (1.0 - sum) / n as f64
        });
        for x in &mut self.w {
            for (x, s) in x.iter_mut().zip(&shift) {
                *x += s;
            }
        }
        &self.w
    }
}

/// Factors `L` symmetric positive definite matrices `A = L Lᵀ` at once in place (lane `l` of every
/// entry belongs to matrix `l`; column-major `n × n`, only the lower triangle read and overwritten
/// by the factor) with exactly the operations of nalgebra's `Cholesky::new` per lane: the
/// selection compares sums of the solutions, so it keeps their bits. Returns `false` (as
/// `Cholesky::new` returns `None`) when a pivot of any lane is not positive.
fn cholesky_factor<const L: usize>(l: &mut [[f64; L]], n: usize) -> bool {
    for j in 0..n {
        let (left, right) = l.split_at_mut(j * n);
        let col_j = &mut right[j..n];
        for k in 0..j {
            let col_k = &left[k * n..(k + 1) * n];
            let f = col_k[j].map(|x| -x);
            for (y, x) in col_j.iter_mut().zip(&col_k[j..]) {
                for ((y, x), f) in y.iter_mut().zip(x).zip(&f) {
                    *y += f * x;
                }
            }
        }
        if col_j[0].iter().any(|d| d.is_nan() || *d <= 0.0) {
            return false;
        }
        let denom = col_j[0].map(f64::sqrt);
        col_j[0] = denom;
        for v in &mut col_j[1..] {
            for (v, d) in v.iter_mut().zip(&denom) {
                *v /= d;
            }
        }
    }
    true
}

/// Solves `A x = b` in place per lane from the factors of [`cholesky_factor`], with exactly the
/// operations of nalgebra's `Cholesky::solve`.
fn cholesky_solve<const L: usize>(l: &[[f64; L]], b: &mut [[f64; L]], n: usize) {
    for i in 0..n {
        let col = &l[i * n..(i + 1) * n];
        let mut coeff = b[i];
        for (c, d) in coeff.iter_mut().zip(&col[i]) {
            *c /= d;
        }
        b[i] = coeff;
        let f = coeff.map(|c| -c);
        for (y, x) in b[i + 1..].iter_mut().zip(&col[i + 1..]) {
            for ((y, x), f) in y.iter_mut().zip(x).zip(&f) {
                *y += f * x;
            }
        }
    }
    for i in (0..n).rev() {
        let col = &l[i * n..(i + 1) * n];
        let d = lane_dot(&col[i + 1..], &b[i + 1..]);
        for ((bi, d), c) in b[i].iter_mut().zip(&d).zip(&col[i]) {
            *bi = (*bi - d) / c;
        }
    }
}

/// Writes `y = M w` for every matrix `M` of `stack` (the matrices stacked vertically, column-major,
/// `y.len()` rows and `w.len()` columns) and each of the `L` weight vectors of `w` (interleaved as
/// [`RidgeSolver::weights`]) with the operations of nalgebra's column-by-column `gemv` per entry
/// (`y_i = M[i, 0] w_0`, then `+= M[i, j] w_j` in column order), so that [`lane_dot`]`(w, M w)`
/// has the bits of nalgebra's `w.dot(&(M * w))` in every lane. Two rows at a time keep their sums
/// in registers across the columns.
fn stacked_product<const L: usize>(stack: &[f64], w: &[[f64; L]], y: &mut [[f64; L]]) {
    let rows = y.len();
    let mut pairs = y.chunks_exact_mut(2);
    for (b, out) in pairs.by_ref().enumerate() {
        let acc: [[f64; L]; 2] = stacked_rows(stack, rows, 2 * b, w);
        out.copy_from_slice(&acc);
    }
    if let [last] = pairs.into_remainder() {
        [*last] = stacked_rows(stack, rows, rows - 1, w);
    }
}

/// Returns rows `at..at + R` of [`stacked_product`].
fn stacked_rows<const R: usize, const L: usize>(
    stack: &[f64],
    rows: usize,
    at: usize,
    w: &[[f64; L]],
) -> [[f64; L]; R] {
    let mut acc = [[0.0; L]; R];
    let Some((w0, rest)) = w.split_first() else {
        return acc;
    };
    for (a, c) in acc.iter_mut().zip(&stack[at..at + R]) {
        *a = w0.map(|x| c * x);
    }
    for (col, wj) in stack[rows..].chunks_exact(rows).zip(rest) {
        for (a, c) in acc.iter_mut().zip(&col[at..at + R]) {
            for (s, x) in a.iter_mut().zip(wj) {
                *s += c * x;
            }
        }
    }
    acc
}

/// The error forms of the selection over all training rows. With the row weights `w` of an inner
/// fold, `‖v‖²`, `‖u‖²` and `⟨u, v⟩` are quadratic forms `c − 2ᵃ wᵀ l + wᵀ M w` whose parts are
/// entries of these matrices: `M` without the left-out row `u`'s row and column, `l` the column
/// `u` of a linear matrix without row `u`, `c = M[u, u]` (`u` is the synthesis of a target minus
/// the held-out row's vector, `v` the mean residual of its observed vectors).
struct FullForms {
    /// `n² ‖v‖²` first, then per target `‖u‖²` and `−n ⟨u, v⟩`'s matrix.
    quads: Vec<DMatrix<f64>>,
    /// The linear matrices, in the order of `quads`.
    lins: Vec<DMatrix<f64>>,
}

impl FullForms {
    fn new(
        k: &DMatrix<f64>,
        ids: &[Vec<usize>],
        observed: &[usize],
        targets: &[usize],
    ) -> FullForms {
        let t = ids.len();
        // Σ over cell pairs of f(cell, cell') per row pair, added from 0 in the order of `pairs`.
        let sum = |pairs: &[(usize, usize)], f: &dyn Fn(usize, usize, usize, usize) -> f64| {
            DMatrix::from_fn(t, t, |a, b| {
                pairs.iter().fold(0.0, |s, &(c, d)| s + f(a, b, c, d))
            })
        };
        let kk = |a: usize, c: usize, b: usize, d: usize| k[(ids[a][c], ids[b][d])];
        let both = |a, b, c, d| kk(a, c, b, d) + kk(a, d, b, c);
        let obs_pairs: Vec<(usize, usize)> = observed
            .iter()
            .flat_map(|&c| observed.iter().map(move |&d| (c, d)))
            .collect();
        let mut quads = vec![sum(&obs_pairs, &|a, b, c, d| kk(a, c, b, d))];
        let mut lins = vec![sum(&obs_pairs, &both)];
        for &e in targets {
            let with_e: Vec<(usize, usize)> = observed.iter().map(|&c| (e, c)).collect();
            let uu = DMatrix::from_fn(t, t, |a, b| kk(a, e, b, e));
            quads.push(uu.clone());
            lins.push(uu);
            quads.push(sum(&with_e, &|a, b, c, d| kk(a, c, b, d)));
            lins.push(sum(&with_e, &both));
        }
        FullForms { quads, lins }
    }

    /// Sets `fold` to the quadratic forms of the inner fold on the rows `kept`.
    fn restrict<const L: usize>(&self, kept: &[usize], fold: &mut FoldForms<L>) {
        let n = kept.len();
        fold.n = n;
        fold.stack.clear();
        for &b in kept {
            for m in &self.quads {
                fold.stack.extend(kept.iter().map(|&a| m[(a, b)]));
            }
        }
        fold.y.resize(n * self.quads.len(), [0.0; L]);
    }

    /// Sets `query` to the linear vectors and constants of left-out row `u` of the inner fold on
    /// the rows `kept`.
    fn query(&self, u: usize, kept: &[usize], query: &mut QueryForms) {
        query.lins.clear();
        for m in &self.lins {
            query.lins.extend(kept.iter().map(|&a| m[(a, u)]));
        }
        query.consts.clear();
        query.consts.extend(self.quads.iter().map(|m| m[(u, u)]));
    }
}

/// The quadratic forms of one inner fold (see [`FullForms`]) for `L` weight vectors at once, with
/// the buffer of their products.
struct FoldForms<const L: usize> {
    /// Number of rows of the inner fold.
    n: usize,
    /// The quadratic forms' matrices stacked vertically (column-major, `S n × n`).
    stack: Vec<f64>,
    /// `M w` for every stacked matrix and lane, after [`FoldForms::vv`].
    y: Vec<[f64; L]>,
}

impl<const L: usize> Default for FoldForms<L> {
    fn default() -> Self {
        FoldForms {
            n: 0,
            stack: Vec::new(),
            y: Vec::new(),
        }
    }
}

/// The forms of one left-out row of an inner fold (see [`FullForms`]).
#[derive(Default)]
struct QueryForms {
    /// The linear vectors, one after the other (the same in every lane).
    lins: Vec<f64>,
    /// The constants.
    consts: Vec<f64>,
}

impl<const L: usize> FoldForms<L> {
    /// Returns the quadratic and the linear part of form `s` of `q` for weights `w`.
    fn parts(&self, q: &QueryForms, w: &[[f64; L]], s: usize) -> ([f64; L], [f64; L]) {
        let at = s * self.n..(s + 1) * self.n;
        (lane_dot(w, &self.y[at.clone()]), lane_dot(w, &q.lins[at]))
    }

    /// Computes every product for weights `w` and returns `‖v‖²` of `q` (`n` observed vectors).
    fn vv(&mut self, q: &QueryForms, w: &[[f64; L]], n: f64) -> [f64; L] {
        stacked_product(&self.stack, w, &mut self.y);
        let (quad, lin) = self.parts(q, w, 0);
        std::array::from_fn(|l| (q.consts[0] - lin[l] + quad[l]) / (n * n))
    }

    /// Returns `(‖u‖², ⟨u, v⟩)` of target `t` of `q` for the weights of the last
    /// [`FoldForms::vv`].
    fn target(&self, q: &QueryForms, w: &[[f64; L]], t: usize, n: f64) -> ([f64; L], [f64; L]) {
        let (uu_quad, uu_lin) = self.parts(q, w, 1 + 2 * t);
        let (uv_quad, uv_lin) = self.parts(q, w, 2 + 2 * t);
        let (uu0, uv0) = (q.consts[1 + 2 * t], q.consts[2 + 2 * t]);
        (
            std::array::from_fn(|l| uu_quad[l] - 2.0 * uu_lin[l] + uu0),
            std::array::from_fn(|l| (uv_lin[l] - uv_quad[l] - uv0) / n),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::{cholesky_factor, cholesky_solve, lane_dot, stacked_product, KernelRows};
    use nalgebra::{DMatrix, DVector};

    use crate::testing::value;

    #[test]
    fn stacked_products_have_the_bits_of_nalgebras_product_and_dot() {
        for n in 1..=21 {
            let ms: Vec<DMatrix<f64>> = (0..3)
                .map(|s| DMatrix::from_fn(n, n, |i, j| value(i * 31 + j * 7 + n + 1000 * s)))
                .collect();
            let ws: Vec<DVector<f64>> = (0..2)
                .map(|l| DVector::from_fn(n, |i, _| value(5000 + i * 13 + n + 77 * l)))
                .collect();
            let lanes: Vec<[f64; 2]> = (0..n).map(|i| [ws[0][i], ws[1][i]]).collect();
            let mut stack = Vec::new();
            for j in 0..n {
                for m in &ms {
                    stack.extend(m.column(j).iter());
                }
            }
            let mut y = vec![[0.0; 2]; 3 * n];
            stacked_product(&stack, &lanes, &mut y);
            for (s, m) in ms.iter().enumerate() {
                let got = lane_dot(&lanes, &y[s * n..(s + 1) * n]);
                for (l, w) in ws.iter().enumerate() {
                    let want = w.dot(&(m * w));
                    assert_eq!(got[l].to_bits(), want.to_bits(), "n = {n}, matrix {s}");
                }
            }
        }
    }

    #[test]
    fn cholesky_solve_has_the_bits_of_nalgebras_cholesky_in_every_lane() {
        const L: usize = 3;
        for n in 1..=21 {
            let x = DMatrix::from_fn(n, n + 2, |i, j| value(i * 17 + j * 5 + n));
            let a = &x * x.transpose();
            let ridges = [1e-3, 0.1, 10.0];
            let b = DVector::from_fn(n, |i, _| value(900 + i + n));
            // The upper triangle is never read.
            let mut l: Vec<[f64; L]> = (0..n * n)
                .map(|i| ridges.map(|r| a[i] + if i % (n + 1) == 0 { r } else { 0.0 }))
                .collect();
            for j in 1..n {
                for i in 0..j {
                    l[i + j * n] = [f64::NAN; L];
                }
            }
            let mut got: Vec<[f64; L]> = b.iter().map(|&v| [v; L]).collect();
            assert!(cholesky_factor(&mut l, n));
            cholesky_solve(&l, &mut got, n);
            for (lane, r) in ridges.iter().enumerate() {
                let shifted = &a + DMatrix::identity(n, n) * *r;
                let want = shifted.cholesky().unwrap().solve(&b);
                for (g, w) in got.iter().zip(want.iter()) {
                    assert_eq!(g[lane].to_bits(), w.to_bits(), "n = {n}, lane {lane}");
                }
            }
        }
        let mut singular = vec![[1.0]; 4];
        assert!(!cholesky_factor(&mut singular, 2));
        let mut negative = vec![[-1.0]];
        assert!(!cholesky_factor(&mut negative, 1));
    }

    #[test]
    fn select_each_has_the_bits_of_select_without_each_row() {
        let (rows, cells) = (6, 4);
        let x = DMatrix::from_fn(9, rows * cells, |i, j| value(i * 41 + j * 3));
        let k = x.transpose() * &x;
        let ids: Vec<Vec<usize>> = (0..rows)
            .map(|t| (0..cells).map(|c| t * cells + c).collect())
            .collect();
        let all = KernelRows::new(ids.clone(), k.nrows()).unwrap();
        for observed in [vec![1], vec![0, 2, 3]] {
            let each = all.select_each(&k, &observed, |_| true).unwrap();
            // Only some rows: theirs are the same, the others are not computed.
            let some = all.select_each(&k, &observed, |r| r % 3 == 1).unwrap();
            for (r, got) in some.iter().enumerate() {
                assert_eq!(got.as_ref(), each[r].as_ref().filter(|_| r % 3 == 1));
            }
            for (r, got) in each.iter().enumerate() {
                let got = got.as_ref().expect("every row wanted");
                let rest = ids.iter().enumerate().filter(|(t, _)| *t != r);
                let rest = KernelRows::new(rest.map(|(_, v)| v.clone()).collect(), k.nrows());
                assert_eq!(
                    *got,
                    rest.unwrap().select(&k, &observed).unwrap(),
                    "row {r}"
                );
            }
        }
        let three = KernelRows::new(ids[..3].to_vec(), k.nrows()).unwrap();
        assert!(
            three.select_each(&k, &[0], |_| true).is_err(),
            "inner LOO needs 3 rows"
        );
    }
}
