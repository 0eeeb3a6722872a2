//! N-mode SVD (HOSVD): full rank, truncated by per-mode ranks, or by a relative error tolerance.

use nalgebra::DMatrix;

use super::dense::Tensor;
use super::error::TensorError;
use super::kernels::Split;
use super::modesvd::ModeSvd;

/// Chooses the ranks of a [`Hosvd`]; `Default` is the full-rank decomposition.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HosvdOptions {
    /// Per-mode ranks `R_n` (`1 ≤ R_n ≤ min(I_n, Π_{k≠n} I_k)`); `None` keeps every mode at full rank.
    /// With `tol` set they are upper bounds for the ranks the tolerance chooses.
    pub ranks: Option<Vec<usize>>,
    /// Relative error tolerance: keep small ranks with `‖D − D̂‖/‖D‖ ≤ tol`, verified on the actual
    /// reconstruction. `None` does not truncate by error.
    ///
    /// Ranks start from the HOSVD bound (discard the smallest mode singular values while
    /// `Σ discarded σ² ≤ tol²‖D‖²`), grow if the measured error exceeds `tol` (rounding), then
    /// shrink greedily while the exact error, read off the core, stays within `tol`: the result is
    /// locally minimal (lowering any single rank breaks the tolerance). The guarantee holds whenever
    /// full rank within the caps meets `tol`; below rounding level (e.g. `tol = 0`) the caps are
    /// returned and [`Hosvd::relative_error`] reports the error reached.
    pub tol: Option<f64>,
}

/// Holds the N-mode SVD `D ≈ S ×1 U_1 ×2 U_2 … ×N U_N` of a tensor.
///
/// Factors come from the smaller Gram matrix of each unfolding (see the module docs). Trade-off:
/// squaring the singular values means those below about `√ε·σ_1 ≈ 1.5e-8·σ_1` are at rounding
/// level and their vectors are only *some* orthonormal basis of the near-null space. Every factor
/// is nevertheless orthonormal to rounding: left Gram eigenvectors are orthogonal by construction,
/// and vectors mapped back from the right Gram (`U = X V Σ⁻¹`, tall modes) get one Cholesky-QR
/// re-orthonormalisation, with unresolvable directions completed by Gram–Schmidt, so full-rank
/// reconstruction is exact to rounding.
#[derive(Debug, Clone, PartialEq)]
pub struct Hosvd {
    /// Core tensor `S = D ×1 U_1ᵀ … ×N U_Nᵀ`, shape `R_1 × … × R_N`.
    pub core: Tensor,
    /// Factor matrices `U_n` (`I_n × R_n`, orthonormal columns, sign rule of the module docs).
    pub factors: Vec<DMatrix<f64>>,
    /// Per mode, all `min(I_n, Π_{k≠n} I_k)` singular values of `D(n)`, non-increasing (not only the
    /// kept ones).
    pub singular_values: Vec<Vec<f64>>,
    /// HOSVD error bound `sqrt(Σ_n Σ_{k>R_n} σ_{n,k}²) / ‖D‖` (0 at full rank, 0 for a zero tensor).
    pub error_bound: f64,
    /// Measured `‖D − D̂‖/‖D‖` when the decomposition was chosen by tolerance; otherwise `None`.
    pub relative_error: Option<f64>,
}

impl Hosvd {
    /// Computes the HOSVD of `t` with the ranks chosen by `opts`.
    pub fn new(t: &Tensor, opts: &HosvdOptions) -> Result<Hosvd, TensorError> {
        check_finite(t)?;
        let full = full_ranks(&t.shape);
        let caps = match &opts.ranks {
            Some(r) => check_ranks(&t.shape, r)?,
            None => full.clone(),
        };
        let svds = ModeSvd::all_modes(&t.shape, &t.data);
        match opts.tol {
            None => build(t, &svds, &caps),
            Some(tol) if tol.is_finite() && tol >= 0.0 => with_tolerance(t, &svds, &caps, tol),
            Some(tol) => Err(TensorError::BadOption {
                name: "tol",
                value: tol,
            }),
        }
    }

    /// Returns the per-mode ranks `R_n` (the core's shape).
    pub fn ranks(&self) -> &[usize] {
        &self.core.shape
    }

    /// Returns `D̂ = S ×1 U_1 … ×N U_N`; fails only if the public fields were edited inconsistently.
    pub fn reconstruct(&self) -> Result<Tensor, TensorError> {
        expand(&self.core, &self.factors)
    }
}

/// Returns `core ×1 U_1 … ×N U_N`, growing the cheapest modes last.
pub(crate) fn expand(core: &Tensor, factors: &[DMatrix<f64>]) -> Result<Tensor, TensorError> {
    if factors.len() != core.order() {
        return Err(TensorError::ModeCount {
            what: "factors",
            order: core.order(),
            actual: factors.len(),
        });
    }
    let mut order: Vec<usize> = (0..factors.len()).collect();
    order.sort_by(|&a, &b| growth(&factors[b]).total_cmp(&growth(&factors[a])));
    let mut out = core.clone();
    for n in order {
        out = out.mode_product(n, &factors[n])?;
    }
    Ok(out)
}

/// Returns `t ×1 U_1ᵀ … ×N U_Nᵀ` leaving out the modes in `skip`, most-reducing modes first.
pub(crate) fn project(
    t: &Tensor,
    factors: &[DMatrix<f64>],
    skip: &[usize],
) -> Result<Tensor, TensorError> {
    let mut order: Vec<usize> = (0..factors.len()).filter(|m| !skip.contains(m)).collect();
    order.sort_by(|&a, &b| growth(&factors[a]).total_cmp(&growth(&factors[b])));
    let mut out = t.clone();
    for n in order {
        out = out.mode_product_transposed(n, &factors[n])?;
    }
    Ok(out)
}

/// Ratio `R_n / I_n` of a factor: how much its mode grows on expansion.
pub(crate) fn growth(u: &DMatrix<f64>) -> f64 {
    u.ncols() as f64 / u.nrows().max(1) as f64
}

/// Returns `min(I_n, Π_{k≠n} I_k)` for every mode.
pub(crate) fn full_ranks(shape: &[usize]) -> Vec<usize> {
    (0..shape.len())
        .map(|n| {
            let s = Split::new(shape, n);
            s.size.min(s.rest())
        })
        .collect()
}

/// Checks a rank vector against a shape.
pub(crate) fn check_ranks(shape: &[usize], ranks: &[usize]) -> Result<Vec<usize>, TensorError> {
    if ranks.len() != shape.len() {
        return Err(TensorError::ModeCount {
            what: "ranks",
            order: shape.len(),
            actual: ranks.len(),
        });
    }
    for (mode, (&rank, max)) in ranks.iter().zip(full_ranks(shape)).enumerate() {
        if rank == 0 || rank > max {
            return Err(TensorError::Rank { mode, rank, max });
        }
    }
    Ok(ranks.to_vec())
}

/// Validates `t` and rejects NaN and infinities (they would poison every eigen-decomposition).
#[inline(never)]
pub(crate) fn check_finite(t: &Tensor) -> Result<(), TensorError> {
    t.validate()?;
    // One branch-free pass (it vectorises); the position is looked up only on failure.
    if !t.data.iter().fold(false, |bad, v| bad | !v.is_finite()) {
        return Ok(());
    }
    if let Some(pos) = t.data.iter().position(|v| !v.is_finite()) {
        let mut index = Vec::with_capacity(t.order());
        let mut rest = pos;
        for &d in &t.shape {
            index.push(rest % d);
            rest /= d;
        }
        return Err(TensorError::NonFinite {
            index,
            value: t.data[pos],
        });
    }
    Ok(())
}

/// Builds the decomposition at the given ranks from the per-mode SVDs.
fn build(t: &Tensor, svds: &[ModeSvd], ranks: &[usize]) -> Result<Hosvd, TensorError> {
    // A tall mode at full rank hands over its projection `Uᵀ X(n)` from its Gram matrix: the core
    // then needs only the small modes' products on the already reduced tensor.
    let mut tall = None;
    let mut factors = Vec::with_capacity(svds.len());
    for (n, (s, &k)) in svds.iter().zip(ranks).enumerate() {
        let (u, w) = s.factor_and_projection(&t.data, k);
        if let Some(w) = w {
            tall = Some((n, w));
        }
        factors.push(u);
    }
    let core = match tall {
        Some((n, w)) => {
            let mut shape = t.shape.clone();
            shape[n] = w.nrows();
            project(&Tensor::fold(n, &w, &shape)?, &factors, &[n])?
        }
        None => project(t, &factors, &[])?,
    };
    let singular_values: Vec<Vec<f64>> = svds.iter().map(|s| s.sigma.clone()).collect();
    let error_bound = bound(&singular_values, ranks, || t.norm());
    Ok(Hosvd {
        core,
        factors,
        singular_values,
        error_bound,
        relative_error: None,
    })
}

/// Returns the HOSVD bound relative to `norm()`, which is called only when something was discarded
/// (a full-rank decomposition skips that pass over the data).
fn bound(sigma: &[Vec<f64>], ranks: &[usize], norm: impl FnOnce() -> f64) -> f64 {
    let discarded: f64 = sigma
        .iter()
        .zip(ranks)
        .map(|(s, &k)| s.iter().skip(k).map(|v| v * v).sum::<f64>())
        .sum();
    if discarded == 0.0 {
        0.0
    } else {
        discarded.sqrt() / norm()
    }
}

/// Chooses ranks by the HOSVD bound, grows them until the measured error holds, then shrinks them
/// greedily while the exact error (from the core) stays within the tolerance.
fn with_tolerance(
    t: &Tensor,
    svds: &[ModeSvd],
    caps: &[usize],
    tol: f64,
) -> Result<Hosvd, TensorError> {
    let norm = t.norm();
    let budget = (tol * norm).powi(2);
    let sigma = |n: usize, k: usize| svds[n].sigma.get(k).copied().unwrap_or(0.0);
    let mut ranks = caps.to_vec();
    let mut discarded: f64 = (0..ranks.len())
        .map(|n| {
            svds[n]
                .sigma
                .iter()
                .skip(caps[n])
                .map(|v| v * v)
                .sum::<f64>()
        })
        .sum();
    loop {
        let next = (0..ranks.len())
            .filter(|&n| ranks[n] > 1)
            .min_by(|&a, &b| sigma(a, ranks[a] - 1).total_cmp(&sigma(b, ranks[b] - 1)));
        let Some(n) = next else { break };
        let cost = sigma(n, ranks[n] - 1).powi(2);
        if discarded + cost > budget {
            break;
        }
        discarded += cost;
        ranks[n] -= 1;
    }
    let (mut h, mut err) = measured(t, svds, &ranks)?;
    while err > tol * norm {
        let grow = (0..ranks.len())
            .filter(|&n| ranks[n] < caps[n])
            .max_by(|&a, &b| sigma(a, ranks[a]).total_cmp(&sigma(b, ranks[b])));
        let Some(n) = grow else { break };
        ranks[n] += 1;
        (h, err) = measured(t, svds, &ranks)?;
    }
    // The nested-energy identity holds to about 1e-15·‖D‖² (factor orthonormality): if the exact
    // budget fails verification, retry clear of that rounding.
    for margin in [0.0, 1e-14 * norm * norm] {
        let smaller = shrink(&h.core, err * err, budget - margin);
        if smaller == ranks {
            break;
        }
        let candidate = truncate(&h, &smaller)?;
        let cand_err = t.relative_error(&candidate.reconstruct()?)? * norm;
        if cand_err <= tol * norm {
            h = candidate;
            err = cand_err;
            break;
        }
    }
    h.error_bound = bound(&h.singular_values, h.ranks(), || norm);
    h.relative_error = Some(if norm == 0.0 { 0.0 } else { err / norm });
    Ok(h)
}

/// Builds at `ranks` and returns the decomposition with its absolute reconstruction error.
fn measured(t: &Tensor, svds: &[ModeSvd], ranks: &[usize]) -> Result<(Hosvd, f64), TensorError> {
    let h = build(t, svds, ranks)?;
    let err = t.relative_error(&h.reconstruct()?)? * t.norm();
    Ok((h, err))
}

/// Returns the HOSVD truncated to smaller ranks: leading factor columns and the leading core block.
fn truncate(h: &Hosvd, ranks: &[usize]) -> Result<Hosvd, TensorError> {
    let factors = h
        .factors
        .iter()
        .zip(ranks)
        .map(|(u, &k)| u.columns(0, k).into_owned())
        .collect();
    let core = Tensor::from_fn(ranks.to_vec(), |i| h.core.get(i).unwrap_or(0.0))?;
    Ok(Hosvd {
        core,
        factors,
        ..h.clone()
    })
}

/// Greedily removes trailing core slices while `err2 + removed energy ≤ budget`; returns the ranks.
///
/// Because truncated HOSVD is an orthogonal projection and smaller truncations nest, the squared
/// error of a sub-block is the current squared error plus the energy of the core entries left out.
/// Each step drops the slice with the least energy per removed core entry.
fn shrink(core: &Tensor, mut err2: f64, budget: f64) -> Vec<usize> {
    let shape = core.shape.clone();
    let order = shape.len();
    // slice[n][k]: energy of core entries with i_n = k inside the current block.
    let mut slice: Vec<Vec<f64>> = shape.iter().map(|&d| vec![0.0; d]).collect();
    for_each_index(&shape, |idx, off| {
        let e = core.data[off] * core.data[off];
        for (n, &i) in idx.iter().enumerate() {
            slice[n][i] += e;
        }
    });
    let mut block = shape.clone();
    loop {
        let size: usize = block.iter().product();
        let per = |n: usize| slice[n][block[n] - 1] / (size / block[n]) as f64;
        let pick = (0..order)
            .filter(|&n| block[n] > 1 && err2 + slice[n][block[n] - 1] <= budget)
            .min_by(|&a, &b| per(a).total_cmp(&per(b)));
        let Some(n) = pick else { break };
        let energy = slice[n][block[n] - 1];
        err2 += energy;
        let k = block[n] - 1;
        let mut sub = block.clone();
        sub[n] = 1;
        for_each_index(&sub, |idx, _| {
            let mut full = idx.to_vec();
            full[n] = k;
            let off = offset(&shape, &full);
            let e = core.data[off] * core.data[off];
            for (m, &i) in full.iter().enumerate() {
                if m != n {
                    slice[m][i] -= e;
                }
            }
        });
        block[n] = k;
    }
    block
}

/// Calls `f(index, column-major offset in a tensor of that shape)` for every index of `shape`.
fn for_each_index(shape: &[usize], mut f: impl FnMut(&[usize], usize)) {
    let len: usize = shape.iter().product();
    let mut idx = vec![0usize; shape.len()];
    for off in 0..len {
        f(&idx, off);
        for (i, &d) in idx.iter_mut().zip(shape) {
            *i += 1;
            if *i < d {
                break;
            }
            *i = 0;
        }
    }
}

/// Returns the column-major offset of an in-bounds index.
fn offset(shape: &[usize], idx: &[usize]) -> usize {
    let mut off = 0;
    let mut stride = 1;
    for (&i, &d) in idx.iter().zip(shape) {
        off += i * stride;
        stride *= d;
    }
    off
}

/// Holds the leading left singular vectors of one unfolding: a single HOSVD factor on its own.
///
/// Cheap when the mode is small: the people factor of a 15 × 6 × 5761 motion tensor costs one
/// 15 × 15 Gram matrix, against the 90 × 90 Gram, 5761 × 90 map-back and core of a full HOSVD. With
/// it, a basis that keeps the other modes at full rank needs no other factor, e.g. the paper's
/// `B = S ×2 A ×3 J = D ×1 Pᵀ` (full-rank `A Aᵀ` and `J Jᵀ` act as the identity on the data).
#[derive(Debug, Clone, PartialEq)]
pub struct ModeFactor {
    /// `U_n`: `I_n × R` orthonormal columns, same values and sign rule as [`Hosvd::factors`].
    pub factor: DMatrix<f64>,
    /// All `min(I_n, Π_{k≠n} I_k)` singular values of `D(n)`, non-increasing.
    pub singular_values: Vec<f64>,
}

impl ModeFactor {
    /// Computes the leading `rank` (default: full) left singular vectors of the mode-`n` unfolding.
    pub fn new(t: &Tensor, n: usize, rank: Option<usize>) -> Result<ModeFactor, TensorError> {
        check_finite(t)?;
        let s = t.split(n)?;
        let max = s.size.min(s.rest());
        let rank = rank.unwrap_or(max);
        if rank == 0 || rank > max {
            return Err(TensorError::Rank { mode: n, rank, max });
        }
        let svd = ModeSvd::new(&t.data, s);
        Ok(ModeFactor {
            factor: svd.factor(&t.data, rank),
            singular_values: svd.sigma,
        })
    }
}
