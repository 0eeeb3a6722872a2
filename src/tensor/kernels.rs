//! Storage-level kernels: unfoldings as strided matrices, Gram matrices, mode products.
//!
//! Along mode `n` the column-major storage is a stack of `R = Π_{k>n} I_k` contiguous slabs, each an
//! `L × I_n` column-major block with `L = Π_{k<n} I_k`. The unfolding `X(n)` is a single strided
//! matrix when `L = 1` (it is the storage) or `R = 1` (it is the storage transposed); otherwise it is
//! gathered in cache-sized chunks of whole slabs, never as one big copy.
//!
//! Products go natively straight to `matrixmultiply` (nalgebra's own gemm uses it too, but its
//! fallback for small dimensions mis-handles views whose row stride is not 1, which transposed views
//! need), and in WebAssembly with SIMD to the f64x2 kernel of `super::simd`.

use nalgebra::DMatrix;

/// Target size of a gathered chunk, in values (256 KiB: stays in L2 together with its product).
const CHUNK_VALUES: usize = 32 * 1024;
/// Row-block size for the symmetric rank-k update (32: about two thirds of a 90 × 90 Gram computed).
#[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
const SYRK_BLOCK: usize = 32;

/// The `(L, I_n, R)` split of a shape along mode `n`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Split {
    pub left: usize,
    pub size: usize,
    pub right: usize,
}

impl Split {
    /// Splits `shape` along mode `n` (caller guarantees `n < shape.len()`).
    pub fn new(shape: &[usize], n: usize) -> Split {
        Split {
            left: shape[..n].iter().product(),
            size: shape[n],
            right: shape[n + 1..].iter().product(),
        }
    }

    /// Number of columns of the unfolding.
    pub fn rest(&self) -> usize {
        self.left * self.right
    }
}

/// A read-only strided matrix over a slice; cheap to sub-view and transpose.
#[derive(Clone, Copy)]
pub(crate) struct Strided<'a> {
    data: &'a [f64],
    offset: usize,
    rows: usize,
    cols: usize,
    rs: usize,
    cs: usize,
}

impl<'a> Strided<'a> {
    /// Wraps a column-major `rows × cols` block at the start of `data`.
    pub fn col_major(data: &'a [f64], rows: usize, cols: usize) -> Self {
        Strided {
            data,
            offset: 0,
            rows,
            cols,
            rs: 1,
            cs: rows,
        }
    }

    /// Wraps a dense nalgebra matrix.
    pub fn of(m: &'a DMatrix<f64>) -> Self {
        Strided::col_major(m.as_slice(), m.nrows(), m.ncols())
    }

    /// Returns the transpose (no copy).
    pub fn t(self) -> Self {
        Strided {
            rows: self.cols,
            cols: self.rows,
            rs: self.cs,
            cs: self.rs,
            ..self
        }
    }

    /// Returns rows `a..b`.
    pub fn rows_range(self, a: usize, b: usize) -> Self {
        Strided {
            offset: self.offset + a * self.rs,
            rows: b - a,
            ..self
        }
    }

    /// Returns the number of columns.
    pub fn ncols(&self) -> usize {
        self.cols
    }

    /// Returns whether every element lies inside the slice.
    fn fits(&self) -> bool {
        self.rows == 0
            || self.cols == 0
            || self.offset + (self.rows - 1) * self.rs + (self.cols - 1) * self.cs < self.data.len()
    }
}

/// A mutable strided matrix over a slice.
pub(crate) struct StridedMut<'a> {
    data: &'a mut [f64],
    offset: usize,
    rows: usize,
    cols: usize,
    rs: usize,
    cs: usize,
}

impl<'a> StridedMut<'a> {
    /// Wraps a column-major `rows × cols` block at the start of `data`.
    pub fn col_major(data: &'a mut [f64], rows: usize, cols: usize) -> Self {
        StridedMut {
            data,
            offset: 0,
            rows,
            cols,
            rs: 1,
            cs: rows,
        }
    }

    /// Wraps a dense nalgebra matrix.
    pub fn of(m: &'a mut DMatrix<f64>) -> Self {
        let (rows, cols) = m.shape();
        StridedMut::col_major(m.as_mut_slice(), rows, cols)
    }

    /// Returns the `rows × cols` block at `(r0, c0)`.
    fn block(&mut self, r0: usize, c0: usize, rows: usize, cols: usize) -> StridedMut<'_> {
        StridedMut {
            data: &mut *self.data,
            offset: self.offset + r0 * self.rs + c0 * self.cs,
            rows,
            cols,
            rs: self.rs,
            cs: self.cs,
        }
    }

    fn fits(&self) -> bool {
        self.rows == 0
            || self.cols == 0
            || self.offset + (self.rows - 1) * self.rs + (self.cols - 1) * self.cs < self.data.len()
    }
}

/// Returns the f64x2 kernel's view of a strided matrix.
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
fn view(x: Strided<'_>) -> super::simd::View<'_> {
    super::simd::View {
        data: &x.data[x.offset..],
        rs: x.rs,
        cs: x.cs,
    }
}

/// Computes `C ← α A B + β C` (C is not read when `β = 0`).
///
/// Panics on mismatched shapes or out-of-slice views: those are bugs in this module, never user input.
pub(crate) fn gemm(alpha: f64, a: Strided<'_>, b: Strided<'_>, beta: f64, c: StridedMut<'_>) {
    assert!(
        a.cols == b.rows && a.rows == c.rows && b.cols == c.cols,
        "gemm shape mismatch"
    );
    assert!(
        a.fits() && b.fits() && c.fits(),
        "gemm view outside its slice"
    );
    if c.rows == 0 || c.cols == 0 {
        return;
    }
    if a.cols == 0 {
        for j in 0..c.cols {
            for i in 0..c.rows {
                let v = &mut c.data[c.offset + i * c.rs + j * c.cs];
                *v = if beta == 0.0 { 0.0 } else { beta * *v };
            }
        }
        return;
    }
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    {
        let (rows, cols, rs, cs) = (c.rows, c.cols, c.rs, c.cs);
        let out = &mut c.data[c.offset..];
        super::simd::gemm(
            rows,
            a.cols,
            cols,
            alpha,
            view(a),
            view(b),
            beta,
            out,
            rs,
            cs,
        );
    }
    #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
    // SAFETY: shapes agree and every view was checked to lie inside its slice; `c` is borrowed
    // mutably, so it cannot alias `a` or `b`; strides are element strides as matrixmultiply expects.
    unsafe {
        matrixmultiply::dgemm(
            a.rows,
            a.cols,
            b.cols,
            alpha,
            a.data.as_ptr().add(a.offset),
            a.rs as isize,
            a.cs as isize,
            b.data.as_ptr().add(b.offset),
            b.rs as isize,
            b.cs as isize,
            beta,
            c.data.as_mut_ptr().add(c.offset),
            c.rs as isize,
            c.cs as isize,
        );
    }
}

/// Returns `A B` as a new dense matrix.
pub(crate) fn matmul(a: Strided<'_>, b: Strided<'_>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(a.rows, b.cols);
    gemm(1.0, a, b, 0.0, StridedMut::of(&mut out));
    out
}

/// Returns `A B`, through [`matmul`] wherever nalgebra's own product would call matrixmultiply.
///
/// Natively that is the same call, hence the same bits; in wasm it is the f64x2 kernel instead of
/// matrixmultiply's scalar one. Products with a dimension of at most 5 keep nalgebra's loops.
pub(crate) fn mul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    // nalgebra's threshold for handing a dynamic product to matrixmultiply (blas_uninit.rs).
    const SMALL_DIM: usize = 5;
    if a.nrows() > SMALL_DIM && a.ncols() > SMALL_DIM && b.ncols() > SMALL_DIM {
        matmul(Strided::of(a), Strided::of(b))
    } else {
        a * b
    }
}

/// Returns the larger of `m` and `v`, keeping `m` when `v` is NaN, like `f64::max`; a plain
/// comparison, where wasm's `f64.max` (NaN-propagating) makes `f64::max` a libm call.
#[inline]
pub(crate) fn larger(m: f64, v: f64) -> f64 {
    if v > m {
        v
    } else {
        m
    }
}

/// Returns the largest magnitude in `x` (0 when empty), ignoring NaN.
pub(crate) fn max_abs(x: &[f64]) -> f64 {
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    {
        super::simd::max_abs(x)
    }
    #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
    {
        x.iter().fold(0.0, |m, v| larger(m, v.abs()))
    }
}

/// Returns the mode-n unfolding as a strided matrix when it is one (`L = 1` or `R = 1`).
pub(crate) fn unfolding_view(data: &[f64], s: Split) -> Option<Strided<'_>> {
    if s.left == 1 {
        Some(Strided::col_major(data, s.size, s.right))
    } else if s.right == 1 {
        Some(Strided::col_major(data, s.left, s.size).t())
    } else {
        None
    }
}

/// Copies slabs `r0..r1` of the mode-n unfolding into `buf` as an `I_n × L·(r1−r0)` block.
fn gather(data: &[f64], s: Split, r0: usize, r1: usize, buf: &mut Vec<f64>) {
    let (l, i_n) = (s.left, s.size);
    // Every element is overwritten below: only grow the buffer, never re-zero it.
    buf.resize(i_n * l * (r1 - r0), 0.0);
    for (rr, slab) in data[r0 * l * i_n..r1 * l * i_n]
        .chunks_exact(l * i_n)
        .enumerate()
    {
        let dst = &mut buf[rr * l * i_n..(rr + 1) * l * i_n];
        for (i, run) in slab.chunks_exact(l).enumerate() {
            for (li, &v) in run.iter().enumerate() {
                dst[i + i_n * li] = v;
            }
        }
    }
}

/// Number of slabs per gathered chunk.
fn slabs_per_chunk(s: Split) -> usize {
    (CHUNK_VALUES / (s.left * s.size).max(1)).clamp(1, s.right.max(1))
}

/// Calls `f(first_column, chunk)` over consecutive column blocks of the mode-n unfolding.
pub(crate) fn for_each_chunk(data: &[f64], s: Split, mut f: impl FnMut(usize, Strided<'_>)) {
    if let Some(x) = unfolding_view(data, s) {
        f(0, x);
        return;
    }
    let step = slabs_per_chunk(s);
    let mut buf = Vec::new();
    let mut r0 = 0;
    while r0 < s.right {
        let r1 = (r0 + step).min(s.right);
        gather(data, s, r0, r1, &mut buf);
        f(
            r0 * s.left,
            Strided::col_major(&buf, s.size, s.left * (r1 - r0)),
        );
        r0 = r1;
    }
}

/// Returns the mode-n unfolding as a dense matrix.
pub(crate) fn unfold(data: &[f64], s: Split) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(s.size, s.rest());
    for_each_chunk(data, s, |c0, chunk| {
        let w = chunk.ncols();
        copy(chunk, StridedMut::of(&mut m).block(0, c0, s.size, w));
    });
    m
}

/// Copies `src` into `dst` (same shape).
fn copy(src: Strided<'_>, dst: StridedMut<'_>) {
    for j in 0..src.cols {
        for i in 0..src.rows {
            dst.data[dst.offset + i * dst.rs + j * dst.cs] =
                src.data[src.offset + i * src.rs + j * src.cs];
        }
    }
}

/// Adds `X Xᵀ` to the symmetric `g` (`X` is `m × k`), computing only block upper triangles.
pub(crate) fn syrk(g: &mut DMatrix<f64>, x: Strided<'_>) {
    let m = x.rows;
    assert!(g.shape() == (m, m) && x.fits(), "syrk shape mismatch");
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    {
        // The f64x2 kernel skips the tiles below the diagonal itself: one packing of X, and
        // about half the work of the product.
        super::simd::syrk_upper(m, x.cols, view(x), g.as_mut_slice(), 1, m);
        let a = g.as_mut_slice();
        for j in 0..m {
            for i in 0..j {
                a[j + i * m] = a[i + j * m];
            }
        }
    }
    #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
    syrk_blocks(g, x);
}

/// Adds `X Xᵀ` to the symmetric `m × m` `g` by [`gemm`] on the blocks above the diagonal.
#[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
fn syrk_blocks(g: &mut DMatrix<f64>, x: Strided<'_>) {
    let m = x.rows;
    if m <= SYRK_BLOCK {
        gemm(1.0, x, x.t(), 1.0, StridedMut::of(g));
        return;
    }
    let blocks: Vec<(usize, usize)> = (0..m)
        .step_by(SYRK_BLOCK)
        .map(|a| (a, (a + SYRK_BLOCK).min(m)))
        .collect();
    {
        let mut gv = StridedMut::of(g);
        for (bi, &(a0, a1)) in blocks.iter().enumerate() {
            let xa = x.rows_range(a0, a1);
            for &(b0, b1) in &blocks[bi..] {
                let xb = x.rows_range(b0, b1).t();
                gemm(1.0, xa, xb, 1.0, gv.block(a0, b0, a1 - a0, b1 - b0));
            }
        }
    }
    for j in 0..m {
        for i in (j + 1)..m {
            if i / SYRK_BLOCK != j / SYRK_BLOCK {
                g[(i, j)] = g[(j, i)];
            }
        }
    }
}

/// Column-block width of [`times_upper`]: narrow enough to skip most of the zero triangle.
const TRIANGLE_BLOCK: usize = 16;

/// Replaces `T` (`rows × k`, column-major in `block`) by `T W` for upper triangular `W`: about half
/// the work of a dense product. Column blocks go right to left, so each reads only columns of `T`
/// not yet replaced.
#[inline(never)]
pub(crate) fn times_upper(block: &mut [f64], rows: usize, w: &DMatrix<f64>) {
    let k = w.nrows();
    assert!(
        w.ncols() == k && block.len() >= rows * k,
        "times_upper shape mismatch"
    );
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    if super::simd::times_upper(block, rows, k, view(Strided::of(w))) {
        return;
    }
    let mut tmp = vec![0.0; rows * TRIANGLE_BLOCK.min(k)];
    let mut j1 = k;
    while j1 > 0 {
        let j0 = j1.saturating_sub(TRIANGLE_BLOCK);
        let width = j1 - j0;
        let wb = w.view((0, j0), (j1, width)).into_owned();
        let out = &mut tmp[..rows * width];
        gemm(
            1.0,
            Strided::col_major(block, rows, j1),
            Strided::of(&wb),
            0.0,
            StridedMut::col_major(out, rows, width),
        );
        block[rows * j0..rows * j1].copy_from_slice(out);
        j1 = j0;
    }
}

/// Returns `X(n) X(n)ᵀ` (`I_n × I_n`).
pub(crate) fn row_gram(data: &[f64], s: Split) -> DMatrix<f64> {
    let mut g = DMatrix::zeros(s.size, s.size);
    for_each_chunk(data, s, |_, chunk| syrk(&mut g, chunk));
    g
}

/// Returns `X(n)ᵀ X(n)` (`rest × rest`); used only when `I_n > rest`, so the rest is the small side.
#[inline(never)]
pub(crate) fn col_gram(data: &[f64], s: Split) -> DMatrix<f64> {
    let rest = s.rest();
    let mut g = DMatrix::zeros(rest, rest);
    match unfolding_view(data, s) {
        Some(x) => syrk(&mut g, x.t()),
        None => {
            // A middle mode larger than all others together is rare; one copy keeps this simple.
            let x = unfold(data, s);
            syrk(&mut g, Strided::of(&x).t());
        }
    }
    g
}

/// Returns the partial trace `G_n[i, i'] = Σ_{l,r} G[(l,i,r), (l,i',r)]` of a Gram matrix indexed
/// by the multi-index of a tensor whose split along mode `n` is `s`.
#[inline(never)]
pub(crate) fn partial_trace(g: &DMatrix<f64>, s: Split) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(s.size, s.size);
    for r in 0..s.right {
        for i2 in 0..s.size {
            for i1 in 0..s.size {
                let base1 = s.left * (i1 + s.size * r);
                let base2 = s.left * (i2 + s.size * r);
                let mut acc = 0.0;
                for l in 0..s.left {
                    acc += g[(base1 + l, base2 + l)];
                }
                out[(i1, i2)] += acc;
            }
        }
    }
    out
}

/// Returns `X(n) · V` for `V` of shape `rest × k`.
#[inline(never)]
pub(crate) fn unfolding_times(data: &[f64], s: Split, v: &DMatrix<f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(s.size, v.ncols());
    let vs = Strided::of(v);
    for_each_chunk(data, s, |c0, chunk| {
        let w = chunk.ncols();
        gemm(
            1.0,
            chunk,
            vs.rows_range(c0, c0 + w),
            1.0,
            StridedMut::of(&mut out),
        );
    });
    out
}

/// Returns the storage of `X ×n U` for `U` of shape `J × I_n` (caller checked the shapes).
pub(crate) fn mode_product(data: &[f64], s: Split, us: Strided<'_>) -> Vec<f64> {
    let j = us.rows;
    let mut out = vec![0.0; s.left * j * s.right];
    if s.left == 1 {
        // Y(n) = U X(n), both contiguous (J × R and I × R).
        let x = Strided::col_major(data, s.size, s.right);
        gemm(1.0, us, x, 0.0, StridedMut::col_major(&mut out, j, s.right));
        return out;
    }
    if s.left >= 16 {
        // Each slab: Y_r (L × J) = A_r (L × I) Uᵀ; slabs are big enough for one gemm each.
        for (a, y) in data
            .chunks_exact(s.left * s.size)
            .zip(out.chunks_exact_mut(s.left * j))
        {
            let av = Strided::col_major(a, s.left, s.size);
            gemm(1.0, av, us.t(), 0.0, StridedMut::col_major(y, s.left, j));
        }
        return out;
    }
    // Thin slabs: gather several, multiply once, scatter back.
    let step = slabs_per_chunk(s);
    let mut buf = Vec::new();
    let mut y = Vec::new();
    let mut r0 = 0;
    while r0 < s.right {
        let r1 = (r0 + step).min(s.right);
        gather(data, s, r0, r1, &mut buf);
        let cols = s.left * (r1 - r0);
        y.resize(j * cols, 0.0);
        let x = Strided::col_major(&buf, s.size, cols);
        gemm(1.0, us, x, 0.0, StridedMut::col_major(&mut y, j, cols));
        for (rr, slab) in out[r0 * s.left * j..r1 * s.left * j]
            .chunks_exact_mut(s.left * j)
            .enumerate()
        {
            for (jj, run) in slab.chunks_exact_mut(s.left).enumerate() {
                for (li, v) in run.iter_mut().enumerate() {
                    *v = y[jj + j * (rr * s.left + li)];
                }
            }
        }
        r0 = r1;
    }
    out
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;

    /// Checks that [`mul`] gives nalgebra's product bit for bit natively, on both sides of its
    /// size threshold.
    #[test]
    fn mul_matches_nalgebra_bits() {
        let value = |i: usize| ((i as f64) * 0.618_033_988_75).fract() - 0.5;
        for (m, k, n) in [
            (4, 9, 9),
            (9, 5, 9),
            (9, 9, 3),
            (6, 6, 6),
            (14, 14, 11),
            (20, 7, 13),
        ] {
            let a = DMatrix::from_fn(m, k, |i, j| value(i * 31 + j * 7 + 1));
            let b = DMatrix::from_fn(k, n, |i, j| value(i * 17 + j * 5 + 1000));
            let want = &a * &b;
            assert_eq!(mul(&a, &b).as_slice(), want.as_slice(), "{m}×{k}×{n}");
        }
    }
}
