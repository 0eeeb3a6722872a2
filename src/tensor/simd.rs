//! A packed f64x2 matrix product for WebAssembly SIMD.
//!
//! `matrixmultiply` has no wasm kernel: its portable 4 × 4 fallback does not vectorise, so in the
//! browser every product ran scalar. This is the same Goto-style scheme with a 4 × 4 register
//! tile of eight `f64x2` accumulators (V8 keeps them and the operands in its 16 vector registers;
//! 4 × 5, 4 × 6, 6 × 4 and 8 × 3 tiles measured slower, as V8 then spills): B is packed in
//! `KC × NR` panels (the tile splats each value as it loads it), A in `MR × KC` panels, and each
//! tile of C is read and written once per `KC` block.
//!
//! Around it: a symmetric rank-k update that computes only the tiles reaching the upper triangle,
//! an in-place product with an upper triangular matrix, and unpacked paths for a single row of A
//! and for rank-one updates. Each gives the bits of the general product: the same products, summed
//! in the same order.

use core::arch::wasm32::{
    f64x2_abs, f64x2_add, f64x2_extract_lane, f64x2_mul, f64x2_pmax, f64x2_replace_lane,
    f64x2_splat, i64x2_shuffle, v128, v128_load, v128_load64_splat, v128_store,
};

const MR: usize = 4;
const NR: usize = 4;
/// Depth of a packed block: an `MR × KC` A panel and a `KC × NR` B panel fit in L1 together.
const KC: usize = 256;
/// Rows of A packed at once (`MC × KC` values stay in L2).
const MC: usize = 128;
/// Columns of B packed at once.
const NC: usize = 512;

/// A strided operand: element `(i, j)` at `data[i * rs + j * cs]`.
#[derive(Clone, Copy)]
pub(crate) struct View<'a> {
    pub data: &'a [f64],
    pub rs: usize,
    pub cs: usize,
}

impl View<'_> {
    /// Returns the transpose (no copy).
    fn t(self) -> Self {
        View {
            rs: self.cs,
            cs: self.rs,
            ..self
        }
    }
}

/// Which tiles of `C` a product computes.
#[derive(Clone, Copy, PartialEq)]
enum Part {
    /// Every tile.
    All,
    /// Only tiles reaching the upper triangle of the square `C`: below the diagonal, only entries
    /// inside diagonal tiles change.
    Upper,
}

/// Computes `C ← α A B + β C` for `A` `m × k`, `B` `k × n`, `C` `m × n` at `c[i * rsc + j * csc]`
/// (C is not read when `β = 0`). The caller checked that every view lies inside its slice.
#[allow(clippy::too_many_arguments)]
pub(crate) fn gemm(
    m: usize,
    k: usize,
    n: usize,
    alpha: f64,
    a: View<'_>,
    b: View<'_>,
    beta: f64,
    c: &mut [f64],
    rsc: usize,
    csc: usize,
) {
    if beta != 1.0 {
        for j in 0..n {
            for i in 0..m {
                let v = &mut c[i * rsc + j * csc];
                *v = if beta == 0.0 { 0.0 } else { beta * *v };
            }
        }
    }
    if k == 0 || alpha == 0.0 {
        return;
    }
    if k == 1 && rsc == 1 && a.rs == 1 {
        rank_one(m, n, alpha, a, b, c, csc);
        return;
    }
    if m == 1 && b.rs == 1 {
        row_times(k, n, alpha, a, b, c, csc);
        return;
    }
    if m < MR && n > m {
        // A thin A would be padded to MR rows, and the large B packed for it alone: compute
        // `Cᵀ = Bᵀ Aᵀ` instead, the same products summed in the same order, hence the same bits.
        product(n, k, m, alpha, b.t(), a.t(), c, (csc, rsc), Part::All);
    } else {
        product(m, k, n, alpha, a, b, c, (rsc, csc), Part::All);
    }
}

/// Adds `α a bᵀ` to C (`a` a contiguous column, C column-major): bit for bit the tile path with
/// `kc = 1`, `c + α (0 + a_i b_j)`, without packing.
#[inline(never)]
fn rank_one(m: usize, n: usize, alpha: f64, a: View<'_>, b: View<'_>, c: &mut [f64], csc: usize) {
    let col = &a.data[..m];
    let zero = f64x2_splat(0.0);
    let al = f64x2_splat(alpha);
    let pairs = m / 2;
    for j in 0..n {
        let bj = b.data[j * b.cs];
        let out = &mut c[j * csc..j * csc + m];
        let s = f64x2_splat(bj);
        for q in 0..pairs {
            // SAFETY: 2q + 1 < m, the length of `col` and `out`.
            unsafe {
                let x = v128_load(col.as_ptr().add(2 * q).cast());
                let o = out.as_mut_ptr().add(2 * q);
                let acc = f64x2_add(zero, f64x2_mul(x, s));
                v128_store(o.cast(), f64x2_add(v128_load(o.cast()), f64x2_mul(al, acc)));
            }
        }
        if m % 2 == 1 {
            out[m - 1] += alpha * (0.0 + col[m - 1] * bj);
        }
    }
}

/// Adds `α a B` to the row `c` (`a` `1 × k`, `B` `k × n` column-major): dot products with columns of
/// B read in place, two columns per `f64x2`. Bit for bit the tile path: per `KC` block each sum
/// starts from zero and runs over `p` in order, then `c + α · sum`.
#[inline(never)]
fn row_times(k: usize, n: usize, alpha: f64, a: View<'_>, b: View<'_>, c: &mut [f64], csc: usize) {
    const PAIRS: usize = 4;
    let zero = f64x2_splat(0.0);
    let av = |p: usize| a.data[p * a.cs];
    for pc in (0..k).step_by(KC) {
        let kc = KC.min(k - pc);
        let mut j0 = 0;
        while j0 < n {
            let w = (2 * PAIRS).min(n - j0) / 2;
            if w == 0 {
                // The last, odd column.
                let col = &b.data[pc + j0 * b.cs..pc + j0 * b.cs + kc];
                let sum = col
                    .iter()
                    .enumerate()
                    .fold(0.0, |s, (p, &v)| s + av(pc + p) * v);
                c[j0 * csc] += alpha * sum;
                break;
            }
            let cols: [&[f64]; 2 * PAIRS] = core::array::from_fn(|t| {
                let j = j0 + t.min(2 * w - 1);
                &b.data[pc + j * b.cs..pc + j * b.cs + kc]
            });
            let mut acc = [zero; PAIRS];
            let mut p = 0;
            while p + 1 < kc {
                let (s0, s1) = (f64x2_splat(av(pc + p)), f64x2_splat(av(pc + p + 1)));
                for (h, acc) in acc.iter_mut().enumerate().take(w) {
                    // SAFETY: p + 1 < kc, the length of every column slice.
                    let (x, y) = unsafe {
                        (
                            v128_load(cols[2 * h].as_ptr().add(p).cast()),
                            v128_load(cols[2 * h + 1].as_ptr().add(p).cast()),
                        )
                    };
                    *acc = f64x2_add(*acc, f64x2_mul(s0, i64x2_shuffle::<0, 2>(x, y)));
                    *acc = f64x2_add(*acc, f64x2_mul(s1, i64x2_shuffle::<1, 3>(x, y)));
                }
                p += 2;
            }
            if p < kc {
                let s0 = f64x2_splat(av(pc + p));
                for (h, acc) in acc.iter_mut().enumerate().take(w) {
                    let x =
                        f64x2_replace_lane::<1>(f64x2_splat(cols[2 * h][p]), cols[2 * h + 1][p]);
                    *acc = f64x2_add(*acc, f64x2_mul(s0, x));
                }
            }
            for (h, acc) in acc.iter().enumerate().take(w) {
                let j = j0 + 2 * h;
                c[j * csc] += alpha * f64x2_extract_lane::<0>(*acc);
                c[(j + 1) * csc] += alpha * f64x2_extract_lane::<1>(*acc);
            }
            j0 += 2 * w;
        }
    }
}

/// Adds `A Aᵀ` (`A` `m × k`) to the tiles of `C` (`m × m`) that reach its upper triangle: every
/// entry `(i, j)` with `i ≤ j` is computed, with the same bits as [`gemm`], at about half its work
/// and one packing of `A`.
pub(crate) fn syrk_upper(m: usize, k: usize, a: View<'_>, c: &mut [f64], rsc: usize, csc: usize) {
    if k > 0 {
        product(m, k, m, 1.0, a, a.t(), c, (rsc, csc), Part::Upper);
    }
}

/// Adds `α A B` into C: the packed loops behind [`gemm`] and [`syrk_upper`].
#[allow(clippy::too_many_arguments)]
fn product(
    m: usize,
    k: usize,
    n: usize,
    alpha: f64,
    a: View<'_>,
    b: View<'_>,
    c: &mut [f64],
    (rsc, csc): (usize, usize),
    part: Part,
) {
    // B = Aᵀ in one block: its panels are A's (same layout), packed once.
    let shared = part == Part::Upper && m <= MC && m <= NC;
    let mut apack = vec![0.0; MC.min(m.div_ceil(MR) * MR) * KC.min(k)];
    let mut bpack = if shared {
        Vec::new()
    } else {
        vec![0.0; NC.min(n.div_ceil(NR) * NR) * KC.min(k)]
    };
    for jc in (0..n).step_by(NC) {
        let nc = NC.min(n - jc);
        for pc in (0..k).step_by(KC) {
            let kc = KC.min(k - pc);
            if !shared {
                pack_b(b, pc, kc, jc, nc, &mut bpack);
            }
            for ic in (0..m).step_by(MC) {
                if part == Part::Upper && ic >= jc + nc {
                    break;
                }
                let mc = MC.min(m - ic);
                pack_a(a, ic, mc, pc, kc, &mut apack);
                let bpanels = if shared { &apack } else { &bpack };
                for jr in (0..nc).step_by(NR) {
                    let bp = &bpanels[jr * kc..(jr + NR) * kc];
                    let (i0, j0) = (ic, jc + jr);
                    // Upper part: the tile rows must start at or above the tile's last column.
                    let rows = match part {
                        Part::All => mc,
                        Part::Upper => mc.min((j0 + NR).saturating_sub(i0)),
                    };
                    for ir in (0..rows).step_by(MR) {
                        let ap = &apack[ir * kc..(ir + MR) * kc];
                        let acc = tile(kc, ap, bp);
                        let i0 = ic + ir;
                        store(
                            &acc,
                            alpha,
                            c,
                            (i0, j0),
                            (MR.min(m - i0), NR.min(n - j0)),
                            (rsc, csc),
                        );
                    }
                }
            }
        }
    }
}

/// Replaces `T` (`rows × k`, column-major in `t`) by `T W` for upper triangular `W` (`k × k`);
/// returns false (and does nothing) when `k > KC`.
///
/// Each block of rows is packed whole before it is overwritten, so no copy of `T` is needed, and
/// the tiles of a column block stop at the last row of `W` they need (rows below the diagonal are
/// zero). Same bits as `T W` through [`gemm`] into a zeroed buffer, up to the sign of zeros.
pub(crate) fn times_upper(t: &mut [f64], rows: usize, k: usize, w: View<'_>) -> bool {
    if k > KC || k > NC {
        return false;
    }
    if k == 0 || rows == 0 {
        return true;
    }
    let mut apack = vec![0.0; MC.min(rows.div_ceil(MR) * MR) * k];
    let mut bpack = vec![0.0; k.div_ceil(NR) * NR * k];
    pack_b(w, 0, k, 0, k, &mut bpack);
    for ic in (0..rows).step_by(MC) {
        let mc = MC.min(rows - ic);
        let tv = View {
            data: t,
            rs: 1,
            cs: rows,
        };
        pack_a(tv, ic, mc, 0, k, &mut apack);
        for j in 0..k {
            t[ic + j * rows..ic + mc + j * rows].fill(0.0);
        }
        for jr in (0..k).step_by(NR) {
            let depth = k.min(jr + NR);
            let bp = &bpack[jr * k..(jr + NR) * k];
            for ir in (0..mc).step_by(MR) {
                let ap = &apack[ir * k..(ir + MR) * k];
                let acc = tile(depth, ap, bp);
                let i0 = ic + ir;
                store(
                    &acc,
                    1.0,
                    t,
                    (i0, jr),
                    (MR.min(rows - i0), NR.min(k - jr)),
                    (1, rows),
                );
            }
        }
    }
    true
}

/// Packs `B[p0..p0+kc, j0..j0+nc]` as consecutive `kc × NR` panels, row by row, zero-padded (the
/// tile splats each value as it loads it).
fn pack_b(b: View<'_>, p0: usize, kc: usize, j0: usize, nc: usize, out: &mut [f64]) {
    pack_a(b.t(), j0, nc, p0, kc, out);
}

/// Packs `A[i0..i0+mc, p0..p0+kc]` as consecutive `MR × kc` panels, column by column, zero-padded.
fn pack_a(a: View<'_>, i0: usize, mc: usize, p0: usize, kc: usize, out: &mut [f64]) {
    for (panel, ip) in (0..mc).step_by(MR).enumerate() {
        let dst = &mut out[panel * MR * kc..(panel + 1) * MR * kc];
        let h = MR.min(mc - ip);
        let first = (i0 + ip) * a.rs + p0 * a.cs;
        if h == MR && a.rs == 1 {
            for (p, d) in dst.chunks_exact_mut(MR).enumerate() {
                let at = first + p * a.cs;
                d.copy_from_slice(&a.data[at..at + MR]);
            }
        } else if h == MR && a.cs == 1 {
            let row = |ii: usize| &a.data[first + ii * a.rs..first + ii * a.rs + kc];
            let (r0, r1, r2, r3) = (row(0), row(1), row(2), row(3));
            let pairs = kc / 2;
            let (head, tail) = dst.split_at_mut(pairs * 2 * MR);
            for (q, d) in head.chunks_exact_mut(2 * MR).enumerate() {
                let p = 2 * q;
                // SAFETY: p + 1 < kc, the length of each row slice; `d` holds 8 values.
                unsafe {
                    let x0 = v128_load(r0.as_ptr().add(p).cast());
                    let x1 = v128_load(r1.as_ptr().add(p).cast());
                    let x2 = v128_load(r2.as_ptr().add(p).cast());
                    let x3 = v128_load(r3.as_ptr().add(p).cast());
                    let o = d.as_mut_ptr();
                    v128_store(o.cast(), i64x2_shuffle::<0, 2>(x0, x1));
                    v128_store(o.add(2).cast(), i64x2_shuffle::<0, 2>(x2, x3));
                    v128_store(o.add(4).cast(), i64x2_shuffle::<1, 3>(x0, x1));
                    v128_store(o.add(6).cast(), i64x2_shuffle::<1, 3>(x2, x3));
                }
            }
            if kc % 2 == 1 {
                let p = kc - 1;
                tail[0] = r0[p];
                tail[1] = r1[p];
                tail[2] = r2[p];
                tail[3] = r3[p];
            }
        } else {
            for p in 0..kc {
                let col = first + p * a.cs;
                for ii in 0..MR {
                    dst[p * MR + ii] = if ii < h { a.data[col + ii * a.rs] } else { 0.0 };
                }
            }
        }
    }
}

/// Returns the 4 × 4 product of an A panel and a B panel: `acc[2j + h]` holds rows `2h, 2h+1` of
/// column `j`.
#[inline(always)]
fn tile(kc: usize, ap: &[f64], bp: &[f64]) -> [v128; 8] {
    assert!(ap.len() >= MR * kc && bp.len() >= NR * kc);
    let zero = f64x2_splat(0.0);
    let mut acc = [zero; 8];
    let (pa, pb) = (ap.as_ptr(), bp.as_ptr());
    for p in 0..kc {
        // SAFETY: p < kc, the A panel holds MR·kc values and the B panel 2·NR·kc (asserted above);
        // v128_load has no alignment requirement.
        unsafe {
            let a0 = v128_load(pa.add(p * MR).cast());
            let a1 = v128_load(pa.add(p * MR + 2).cast());
            for j in 0..NR {
                let s = v128_load64_splat(pb.add(p * NR + j).cast());
                acc[2 * j] = f64x2_add(acc[2 * j], f64x2_mul(a0, s));
                acc[2 * j + 1] = f64x2_add(acc[2 * j + 1], f64x2_mul(a1, s));
            }
        }
    }
    acc
}

/// Adds `α · acc` (its leading `h × w` part) into C at `(i0, j0)`.
#[inline(always)]
fn store(
    acc: &[v128; 8],
    alpha: f64,
    c: &mut [f64],
    (i0, j0): (usize, usize),
    (h, w): (usize, usize),
    (rsc, csc): (usize, usize),
) {
    let al = f64x2_splat(alpha);
    if h == MR && rsc == 1 {
        for j in 0..w {
            let at = i0 + (j0 + j) * csc;
            let col = &mut c[at..at + MR];
            // SAFETY: `col` holds exactly MR = 4 values, two unaligned v128 at offsets 0 and 2.
            unsafe {
                let p = col.as_mut_ptr();
                let lo = f64x2_add(v128_load(p.cast()), f64x2_mul(al, acc[2 * j]));
                let hi = f64x2_add(v128_load(p.add(2).cast()), f64x2_mul(al, acc[2 * j + 1]));
                v128_store(p.cast(), lo);
                v128_store(p.add(2).cast(), hi);
            }
        }
        return;
    }
    for j in 0..w {
        let lanes = [
            f64x2_extract_lane::<0>(acc[2 * j]),
            f64x2_extract_lane::<1>(acc[2 * j]),
            f64x2_extract_lane::<0>(acc[2 * j + 1]),
            f64x2_extract_lane::<1>(acc[2 * j + 1]),
        ];
        for (i, v) in lanes.iter().enumerate().take(h) {
            c[(i0 + i) * rsc + (j0 + j) * csc] += alpha * v;
        }
    }
}

/// Returns the largest magnitude in `x` (0 when empty), ignoring NaN: `f64x2.pmax` is a plain
/// comparison (one `maxpd`), and the maximum does not depend on the order of comparisons.
pub(crate) fn max_abs(x: &[f64]) -> f64 {
    let zero = f64x2_splat(0.0);
    let mut acc = [zero; 4];
    let chunks = x.chunks_exact(8);
    let tail = chunks.remainder();
    for c in chunks {
        // SAFETY: each chunk holds 8 values, four unaligned v128.
        unsafe {
            let p = c.as_ptr();
            for (h, a) in acc.iter_mut().enumerate() {
                // pmax(a, b) = a < b ? b : a: keeps the accumulator when the value is NaN.
                *a = f64x2_pmax(*a, f64x2_abs(v128_load(p.add(2 * h).cast())));
            }
        }
    }
    let m = f64x2_pmax(f64x2_pmax(acc[0], acc[1]), f64x2_pmax(acc[2], acc[3]));
    let larger = |m: f64, v: f64| if v > m { v } else { m };
    let m = larger(f64x2_extract_lane::<0>(m), f64x2_extract_lane::<1>(m));
    tail.iter().fold(m, |m, v| larger(m, v.abs()))
}

#[cfg(test)]
mod tests {
    use super::{gemm, max_abs, product, syrk_upper, times_upper, Part, View};

    use crate::testing::value;

    #[test]
    fn matches_the_naive_product_over_edges_blocks_and_strides() {
        // Sizes straddle MR/NR edges and the KC, MC and NC block boundaries.
        for &(m, k, n) in &[
            (1, 1, 1),
            (1, 300, 9),
            (1, 513, 1),
            (3, 40, 11),
            (9, 1, 6),
            (5, 3, 7),
            (130, 257, 9),
            (7, 600, 515),
            (64, 0, 3),
        ] {
            for &(ta, tb, tc) in &[
                (false, false, false),
                (true, true, true),
                (true, false, true),
            ] {
                let a: Vec<f64> = (0..m * k).map(value).collect();
                let b: Vec<f64> = (0..k * n).map(|i| value(i + 7919)).collect();
                let (ars, acs) = if ta { (k, 1) } else { (1, m) };
                let (brs, bcs) = if tb { (n, 1) } else { (1, k) };
                let (crs, ccs) = if tc { (n, 1) } else { (1, m) };
                let c0: Vec<f64> = (0..m * n).map(|i| value(i + 104_729)).collect();
                for &(alpha, beta) in &[(1.0, 0.0), (-0.5, 1.0), (2.0, 0.25)] {
                    let mut c = c0.clone();
                    let av = View {
                        data: &a,
                        rs: ars,
                        cs: acs,
                    };
                    let bv = View {
                        data: &b,
                        rs: brs,
                        cs: bcs,
                    };
                    gemm(m, k, n, alpha, av, bv, beta, &mut c, crs, ccs);
                    for i in 0..m {
                        for j in 0..n {
                            let dot: f64 = (0..k)
                                .map(|p| a[i * ars + p * acs] * b[p * brs + j * bcs])
                                .sum();
                            let want = alpha * dot + beta * c0[i * crs + j * ccs];
                            let got = c[i * crs + j * ccs];
                            assert!(
                                (got - want).abs() <= 1e-12 * (1.0 + k as f64),
                                "{m}×{k}×{n} ({i},{j}): {got} vs {want}"
                            );
                        }
                    }
                }
            }
        }
    }

    /// Returns `m × n` column-major pseudo-random values.
    fn matrix(m: usize, n: usize, seed: usize) -> Vec<f64> {
        (0..m * n).map(|i| value(i + seed)).collect()
    }

    fn col_major(data: &[f64], rows: usize) -> View<'_> {
        View {
            data,
            rs: 1,
            cs: rows,
        }
    }

    #[test]
    fn shortcuts_give_the_bits_of_the_packed_product() {
        // Row times matrix, thin A (transposed product) and rank one update, each against the
        // general packed loops.
        for &(m, k, n) in &[(1, 600, 9), (1, 7, 1), (3, 300, 10), (2, 5, 3), (37, 1, 6)] {
            let a = matrix(m, k, 1);
            let b = matrix(k, n, 2);
            let c0 = matrix(m, n, 3);
            let mut got = c0.clone();
            gemm(
                m,
                k,
                n,
                -0.5,
                col_major(&a, m),
                col_major(&b, k),
                1.0,
                &mut got,
                1,
                m,
            );
            let mut want = c0.clone();
            let (av, bv) = (col_major(&a, m), col_major(&b, k));
            product(m, k, n, -0.5, av, bv, &mut want, (1, m), Part::All);
            assert!(
                got.iter()
                    .zip(&want)
                    .all(|(x, y)| x.to_bits() == y.to_bits()),
                "{m}×{k}×{n}"
            );
        }
    }

    #[test]
    fn syrk_upper_matches_the_product_above_the_diagonal() {
        for &(m, k) in &[(1, 3), (6, 300), (90, 257), (131, 20)] {
            let a = matrix(m, k, 5);
            let c0 = matrix(m, m, 6);
            let mut got = c0.clone();
            syrk_upper(m, k, col_major(&a, m), &mut got, 1, m);
            let mut want = c0.clone();
            let at = View {
                data: &a,
                rs: m,
                cs: 1,
            };
            gemm(m, k, m, 1.0, col_major(&a, m), at, 1.0, &mut want, 1, m);
            for j in 0..m {
                for i in 0..=j {
                    assert_eq!(
                        got[i + j * m].to_bits(),
                        want[i + j * m].to_bits(),
                        "{m}×{k}"
                    );
                }
            }
        }
    }

    #[test]
    fn times_upper_matches_the_product_in_place() {
        for &(rows, k) in &[(1, 1), (7, 5), (300, 89), (130, 256)] {
            let t0 = matrix(rows, k, 8);
            let mut w = matrix(k, k, 9);
            for j in 0..k {
                for i in j + 1..k {
                    w[i + j * k] = 0.0;
                }
            }
            let mut got = t0.clone();
            assert!(times_upper(&mut got, rows, k, col_major(&w, k)));
            let mut want = vec![0.0; rows * k];
            let (tv, wv) = (col_major(&t0, rows), col_major(&w, k));
            gemm(rows, k, k, 1.0, tv, wv, 0.0, &mut want, 1, rows);
            assert!(got.iter().zip(&want).all(|(x, y)| x == y), "{rows}×{k}");
        }
        let mut t = vec![1.0; 2 * 300];
        let w = vec![0.0; 300 * 300];
        assert!(!times_upper(&mut t, 2, 300, col_major(&w, 300)));
    }

    #[test]
    fn max_abs_ignores_nan_and_order() {
        assert_eq!(max_abs(&[]), 0.0);
        let mut x: Vec<f64> = (0..37).map(value).collect();
        x[11] = -3.0;
        x[20] = f64::NAN;
        x[36] = 2.5;
        assert_eq!(max_abs(&x), 3.0);
        x[11] = 0.0;
        assert_eq!(max_abs(&x), 2.5);
    }
}
