//! HOOI: higher-order orthogonal iteration refining a truncated HOSVD (TensorLy's `tucker`).

use nalgebra::DMatrix;

use super::dense::Tensor;
use super::error::TensorError;
use super::hosvd::{check_finite, check_ranks, expand, growth, project, Hosvd, HosvdOptions};
use super::kernels::Split;
use super::modesvd::ModeSvd;

/// Where HOOI starts.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum HooiInit {
    /// The truncated HOSVD at the requested ranks (TensorLy's `init='svd'`).
    #[default]
    Svd,
    /// Given factors, one `I_n × R_n` matrix per mode with orthonormal columns.
    Factors(Vec<DMatrix<f64>>),
}

/// Stopping rule and start of [`Hooi`], with TensorLy's parameter names.
#[derive(Debug, Clone, PartialEq)]
pub struct HooiOptions {
    /// Maximum number of sweeps over all modes (default 100).
    pub n_iter_max: usize,
    /// Stop when the relative reconstruction error changes by less than this between two sweeps
    /// (default 1e-6; TensorLy's is 1e-4).
    pub tol: f64,
    /// Starting factors (default: truncated HOSVD).
    pub init: HooiInit,
}

impl Default for HooiOptions {
    fn default() -> Self {
        HooiOptions {
            n_iter_max: 100,
            tol: 1e-6,
            init: HooiInit::Svd,
        }
    }
}

/// Holds a Tucker decomposition at fixed ranks refined by higher-order orthogonal iteration.
///
/// Each sweep replaces `U_n`, mode by mode, with the leading left singular vectors of
/// `(D ×_{m≠n} U_mᵀ)(n)`, which never decreases `‖S‖` and so never increases the error. The result
/// is never worse than the start: if rounding made the final sweep worse, the start is returned.
#[derive(Debug, Clone, PartialEq)]
pub struct Hooi {
    /// Core tensor `S = D ×1 U_1ᵀ … ×N U_Nᵀ`, shape `R_1 × … × R_N`.
    pub core: Tensor,
    /// Factor matrices `U_n` (`I_n × R_n`, orthonormal columns, sign rule of the module docs).
    pub factors: Vec<DMatrix<f64>>,
    /// Number of sweeps run.
    pub iterations: usize,
    /// Whether the `tol` criterion stopped the iteration (rather than `n_iter_max`).
    pub converged: bool,
    /// Relative error `sqrt(|‖D‖² − ‖S‖²|)/‖D‖` of the start and after each sweep (TensorLy's
    /// `rec_errors`; cheap but limited by cancellation to about `1e-8`).
    pub errors: Vec<f64>,
    /// Final `‖D − D̂‖/‖D‖`, measured on the reconstruction.
    pub relative_error: f64,
}

impl Hooi {
    /// Runs HOOI on `t` at the given per-mode `ranks`.
    pub fn new(t: &Tensor, ranks: &[usize], opts: &HooiOptions) -> Result<Hooi, TensorError> {
        check_finite(t)?;
        let ranks = check_ranks(&t.shape, ranks)?;
        if !(opts.tol.is_finite() && opts.tol >= 0.0) {
            return Err(TensorError::BadOption {
                name: "tol",
                value: opts.tol,
            });
        }
        let start = match &opts.init {
            HooiInit::Svd => {
                let h = Hosvd::new(
                    t,
                    &HosvdOptions {
                        ranks: Some(ranks.clone()),
                        tol: None,
                    },
                )?;
                (h.core, h.factors)
            }
            HooiInit::Factors(f) => {
                check_factors(&t.shape, &ranks, f)?;
                (project(t, f, &[])?, f.clone())
            }
        };
        let norm = t.norm();
        let norm2 = norm * norm;
        let rec_error = |core: &Tensor| {
            if norm == 0.0 {
                0.0
            } else {
                (norm2 - core.norm().powi(2)).abs().sqrt() / norm
            }
        };
        let mut errors = vec![rec_error(&start.0)];
        let mut factors = start.1.clone();
        let mut core = start.0.clone();
        let mut iterations = 0;
        let mut converged = false;
        // The most-shrinking mode goes last in each sweep, so its projection is shared by the
        // updates of all the other modes.
        let last = (0..t.order())
            .min_by(|&a, &b| growth(&factors[a]).total_cmp(&growth(&factors[b])))
            .unwrap_or(0);
        let svd_of = |y: &Tensor, n: usize| ModeSvd::new(&y.data, Split::new(&y.shape, n));
        while iterations < opts.n_iter_max {
            let shrunk = t.mode_product_transposed(last, &factors[last])?;
            for n in (0..t.order()).filter(|&n| n != last) {
                let y = project(&shrunk, &factors, &[n, last])?;
                factors[n] = svd_of(&y, n).factor(&y.data, ranks[n]);
            }
            let y = project(t, &factors, &[last])?;
            let svd = svd_of(&y, last);
            factors[last] = svd.factor(&y.data, ranks[last]);
            // ‖S‖² is the energy of the kept singular values of Y(last): no core needed per sweep.
            let kept: f64 = svd.sigma.iter().take(ranks[last]).map(|v| v * v).sum();
            iterations += 1;
            let err = if norm == 0.0 {
                0.0
            } else {
                (norm2 - kept).abs().sqrt() / norm
            };
            let previous = errors.last().copied().unwrap_or(err);
            errors.push(err);
            if (previous - err).abs() < opts.tol {
                converged = true;
                break;
            }
        }
        if iterations > 0 {
            core = project(t, &factors, &[])?;
        }
        let measure = |core: &Tensor, factors: &[DMatrix<f64>]| -> Result<f64, TensorError> {
            t.relative_error(&expand(core, factors)?)
        };
        let mut relative_error = measure(&core, &factors)?;
        if iterations > 0 {
            let start_error = measure(&start.0, &start.1)?;
            if start_error < relative_error {
                (core, factors, relative_error) = (start.0, start.1, start_error);
            }
        }
        Ok(Hooi {
            core,
            factors,
            iterations,
            converged,
            errors,
            relative_error,
        })
    }

    /// Returns the per-mode ranks (the core's shape).
    pub fn ranks(&self) -> &[usize] {
        &self.core.shape
    }

    /// Returns `D̂ = S ×1 U_1 … ×N U_N`; fails only if the public fields were edited inconsistently.
    pub fn reconstruct(&self) -> Result<Tensor, TensorError> {
        expand(&self.core, &self.factors)
    }
}

/// Checks user-given starting factors against the shape and ranks.
fn check_factors(
    shape: &[usize],
    ranks: &[usize],
    factors: &[DMatrix<f64>],
) -> Result<(), TensorError> {
    if factors.len() != shape.len() {
        return Err(TensorError::ModeCount {
            what: "factors",
            order: shape.len(),
            actual: factors.len(),
        });
    }
    for (mode, (u, (&i, &r))) in factors.iter().zip(shape.iter().zip(ranks)).enumerate() {
        if u.shape() != (i, r) {
            return Err(TensorError::MatrixShape {
                operation: "HOOI start factor",
                mode,
                shape: shape.to_vec(),
                expected: (Some(i), Some(r)),
                actual: u.shape(),
            });
        }
        if let Some(v) = u.iter().find(|v| !v.is_finite()) {
            return Err(TensorError::BadOption {
                name: "init factor entry",
                value: *v,
            });
        }
    }
    Ok(())
}
