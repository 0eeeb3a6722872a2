//! Dense N-order tensors, unfolding, mode-n products and the N-mode SVD (HOSVD, HOOI).
//!
//! # Conventions (defined once, here)
//!
//! **Storage order: Kolda–Bader / column-major.** A tensor of shape `I_1 × … × I_N` stores entry
//! `(i_1, …, i_N)` (0-based) at `data[i_1 + I_1·(i_2 + I_2·(i_3 + …))]`: the *first* index runs
//! fastest, as in Fortran, MATLAB and the Tensor Toolbox.
//!
//! **Unfolding order: Kolda–Bader (2009, SIAM Review 51(3), §2.4).** The mode-n unfolding `X(n)`
//! is `I_n × Π_{k≠n} I_k`; entry `(i_1, …, i_N)` goes to row `i_n` and column
//! `j = Σ_{k≠n} i_k·J_k` with `J_k = Π_{m<k, m≠n} I_m`, i.e. the remaining indices in increasing mode
//! order, the earliest fastest.
//!
//! Why this one and not De Lathauwer's cyclic order or C order: it is the convention of the paper
//! whose worked example the tests check digit by digit, and it is the one that agrees with
//! nalgebra's column-major [`DMatrix`](nalgebra::DMatrix). With it the mode-1 unfolding *is* the
//! storage, the mode-N unfolding is its transpose, and every other unfolding is a sequence of
//! contiguous `L × I_n` blocks (`L` = product of the earlier modes), so Gram matrices and mode
//! products run on the storage with strided matrix views instead of materialised copies. Code that
//! does not want to depend on the order builds tensors by index with [`Tensor::from_fn`] and reads
//! them with [`Tensor::get`]. The HOSVD itself (factors, core, singular
//! values) does not depend on the column order of the unfoldings; only the unfolding matrices do.
//!
//! **Mode-n product.** `Y = X ×n U` with `U` of shape `J × I_n` gives `Y(n) = U · X(n)`, shape
//! `I_1 × … × J × … × I_N`. Modes are 0-based in the API (`mode_product(0, U)` is the paper's
//! `×1`); error messages print them 0-based as "mode 0" etc.
//!
//! **HOSVD factors and the thin convention.** `U_n` holds the leading left singular vectors of
//! `X(n)` as orthonormal columns. At full rank `U_n` is `I_n × min(I_n, Π_{k≠n} I_k)` (thin): a mode
//! larger than the product of the others, such as the 5761 features of a 15 × 6 × 5761 motion
//! tensor, has at most `Π_{k≠n} I_k` non-zero singular values, and the remaining directions carry no
//! data. Reconstruction is still exact.
//!
//! **Sign rule.** Singular vectors are defined up to sign; every factor column is flipped so that
//! its entry of largest magnitude is positive (the first such entry when several tie within
//! rounding). The matching core slice flips with it, so the decomposition is unchanged and the
//! output is deterministic.
//!
//! **Numerical method.** Each factor comes from the eigen-decomposition of the *smaller* Gram matrix
//! of the unfolding (`X Xᵀ` when `I_n ≤ Π_{k≠n} I_k`, else `Xᵀ X`, mapped back with
//! `U = X V Σ⁻¹`), never from an SVD of the wide side; see [`Hosvd`] for the accuracy trade-off.
//! When one mode is larger than the product of the others (the feature mode), its Gram matrix is
//! formed once and every other mode's Gram is a partial trace of it: one pass over the data.
//! [`ModeFactor`] computes a single factor, [`Hooi`] refines truncated ranks.

mod dense;
mod error;
mod hooi;
mod hosvd;
pub(crate) mod kernels;
mod modesvd;
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod simd;

pub use dense::Tensor;
pub use error::TensorError;
pub use hooi::{Hooi, HooiInit, HooiOptions};
pub use hosvd::{Hosvd, HosvdOptions, ModeFactor};
