//! A packed f64x2 matrix product for WebAssembly SIMD.
//!
//! `matrixmultiply` has no wasm kernel: its portable 4 × 4 fallback does not vectorise, so in the
//! browser every product ran scalar. This is the same Goto-style scheme with a 4 × 4 register
//! tile of eight `f64x2` accumulators (V8 keeps them and the operands in its 16 vector registers):
//! B is packed in `KC × NR` panels, A in `MR × KC` panels, and each tile of C is read and written
//! once per `KC` block.

use core::arch::wasm32::{
    f64x2_add, f64x2_extract_lane, f64x2_mul, f64x2_splat, v128, v128_load, v128_store,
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
    let mut apack = vec![0.0; MC.min(m.div_ceil(MR) * MR) * KC.min(k)];
    let mut bpack = vec![0.0; 2 * NC.min(n.div_ceil(NR) * NR) * KC.min(k)];
    for jc in (0..n).step_by(NC) {
        let nc = NC.min(n - jc);
        for pc in (0..k).step_by(KC) {
            let kc = KC.min(k - pc);
            pack_b(b, pc, kc, jc, nc, &mut bpack);
            for ic in (0..m).step_by(MC) {
                let mc = MC.min(m - ic);
                pack_a(a, ic, mc, pc, kc, &mut apack);
                for jr in (0..nc).step_by(NR) {
                    let bp = &bpack[2 * jr * kc..2 * (jr + NR) * kc];
                    for ir in (0..mc).step_by(MR) {
                        let ap = &apack[ir * kc..(ir + MR) * kc];
                        let acc = tile(kc, ap, bp);
                        let (i0, j0) = (ic + ir, jc + jr);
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

/// Packs `B[p0..p0+kc, j0..j0+nc]` as consecutive `kc × NR` panels, row by row, zero-padded, each
/// value twice (a ready `f64x2` splat: the tile loads it instead of broadcasting a scalar).
fn pack_b(b: View<'_>, p0: usize, kc: usize, j0: usize, nc: usize, out: &mut [f64]) {
    for (panel, jp) in (0..nc).step_by(NR).enumerate() {
        let dst = &mut out[2 * panel * NR * kc..2 * (panel + 1) * NR * kc];
        let w = NR.min(nc - jp);
        for p in 0..kc {
            let row = (p0 + p) * b.rs;
            for jj in 0..NR {
                let v = if jj < w {
                    b.data[row + (j0 + jp + jj) * b.cs]
                } else {
                    0.0
                };
                dst[2 * (p * NR + jj)] = v;
                dst[2 * (p * NR + jj) + 1] = v;
            }
        }
    }
}

/// Packs `A[i0..i0+mc, p0..p0+kc]` as consecutive `MR × kc` panels, column by column, zero-padded.
fn pack_a(a: View<'_>, i0: usize, mc: usize, p0: usize, kc: usize, out: &mut [f64]) {
    for (panel, ip) in (0..mc).step_by(MR).enumerate() {
        let dst = &mut out[panel * MR * kc..(panel + 1) * MR * kc];
        let h = MR.min(mc - ip);
        for p in 0..kc {
            let col = (p0 + p) * a.cs;
            for ii in 0..MR {
                dst[p * MR + ii] = if ii < h {
                    a.data[(i0 + ip + ii) * a.rs + col]
                } else {
                    0.0
                };
            }
        }
    }
}

/// Returns the 4 × 4 product of an A panel and a B panel: `acc[2j + h]` holds rows `2h, 2h+1` of
/// column `j`.
#[inline(always)]
fn tile(kc: usize, ap: &[f64], bp: &[f64]) -> [v128; 8] {
    assert!(ap.len() >= MR * kc && bp.len() >= 2 * NR * kc);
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
                let s = v128_load(pb.add(2 * (p * NR + j)).cast());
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

#[cfg(test)]
mod tests {
    use super::{gemm, View};

    /// Returns a deterministic pseudo-random value in [-1, 1) for index `i`.
    fn value(i: usize) -> f64 {
        let x = (i as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    #[test]
    fn matches_the_naive_product_over_edges_blocks_and_strides() {
        // Sizes straddle MR/NR edges and the KC, MC and NC block boundaries.
        for &(m, k, n) in &[
            (1, 1, 1),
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
}
