//! The dense tensor type (storage and unfolding order: see the module docs).

use nalgebra::DMatrix;

use super::error::TensorError;
use super::kernels::{self, Split};

/// Holds a dense N-order tensor of `f64` in column-major (Kolda–Bader) order.
///
/// The fields are public for cheap access; operations re-check that `data.len()` equals the product
/// of `shape` and return [`TensorError`] instead of panicking when they were edited apart.
#[derive(Debug, Clone, PartialEq)]
pub struct Tensor {
    /// Mode sizes `I_1 … I_N` (every one ≥ 1).
    pub shape: Vec<usize>,
    /// Entries, first index fastest: `(i_1, …, i_N)` at `i_1 + I_1·(i_2 + I_2·(…))`.
    pub data: Vec<f64>,
}

/// Returns the number of entries of `shape`, or why it is not a valid shape.
pub(crate) fn checked_len(shape: &[usize]) -> Result<usize, TensorError> {
    if shape.is_empty() {
        return Err(TensorError::NoModes);
    }
    if let Some(mode) = shape.iter().position(|&d| d == 0) {
        return Err(TensorError::EmptyMode {
            mode,
            shape: shape.to_vec(),
        });
    }
    shape
        .iter()
        .try_fold(1usize, |acc, &d| acc.checked_mul(d))
        .ok_or_else(|| TensorError::TooLarge {
            shape: shape.to_vec(),
        })
}

impl Tensor {
    /// Creates a tensor from its shape and column-major data.
    pub fn new(shape: Vec<usize>, data: Vec<f64>) -> Result<Tensor, TensorError> {
        let expected = checked_len(&shape)?;
        if data.len() != expected {
            return Err(TensorError::DataLength {
                shape,
                expected,
                actual: data.len(),
            });
        }
        Ok(Tensor { shape, data })
    }

    /// Creates a tensor of zeros.
    pub fn zeros(shape: Vec<usize>) -> Result<Tensor, TensorError> {
        let len = checked_len(&shape)?;
        Ok(Tensor {
            shape,
            data: vec![0.0; len],
        })
    }

    /// Creates a tensor whose entry at each multi-index is `f(index)`, independent of storage order.
    pub fn from_fn(
        shape: Vec<usize>,
        mut f: impl FnMut(&[usize]) -> f64,
    ) -> Result<Tensor, TensorError> {
        let len = checked_len(&shape)?;
        let mut index = vec![0usize; shape.len()];
        let mut data = Vec::with_capacity(len);
        for _ in 0..len {
            data.push(f(&index));
            for (i, &d) in index.iter_mut().zip(&shape) {
                *i += 1;
                if *i < d {
                    break;
                }
                *i = 0;
            }
        }
        Ok(Tensor { shape, data })
    }

    /// Returns the order (number of modes).
    pub fn order(&self) -> usize {
        self.shape.len()
    }

    /// Returns the storage offset of a multi-index, or `None` when it is out of bounds.
    pub fn offset(&self, index: &[usize]) -> Option<usize> {
        if index.len() != self.shape.len() {
            return None;
        }
        let mut offset = 0usize;
        let mut stride = 1usize;
        for (&i, &d) in index.iter().zip(&self.shape) {
            if i >= d {
                return None;
            }
            offset = offset.checked_add(i.checked_mul(stride)?)?;
            stride = stride.checked_mul(d)?;
        }
        (offset < self.data.len()).then_some(offset)
    }

    /// Returns the entry at a multi-index, or `None` when it is out of bounds.
    pub fn get(&self, index: &[usize]) -> Option<f64> {
        self.offset(index).and_then(|o| self.data.get(o).copied())
    }

    /// Returns a mutable reference to the entry at a multi-index, or `None` when out of bounds.
    pub fn get_mut(&mut self, index: &[usize]) -> Option<&mut f64> {
        self.offset(index).and_then(move |o| self.data.get_mut(o))
    }

    /// Returns the Frobenius norm `sqrt(Σ x²)`.
    pub fn norm(&self) -> f64 {
        frobenius(&self.data)
    }

    /// Returns `‖self − other‖ / ‖self‖` (0 when both are zero, infinite when only `self` is).
    pub fn relative_error(&self, other: &Tensor) -> Result<f64, TensorError> {
        self.validate()?;
        other.validate()?;
        if self.shape != other.shape {
            return Err(TensorError::ShapeMismatch {
                expected: self.shape.clone(),
                actual: other.shape.clone(),
            });
        }
        let diff: Vec<f64> = self
            .data
            .iter()
            .zip(&other.data)
            .map(|(a, b)| a - b)
            .collect();
        let (d, n) = (frobenius(&diff), self.norm());
        Ok(if d == 0.0 { 0.0 } else { d / n })
    }

    /// Checks that the shape is valid and the data length matches it.
    pub fn validate(&self) -> Result<(), TensorError> {
        let expected = checked_len(&self.shape)?;
        if self.data.len() != expected {
            return Err(TensorError::DataLength {
                shape: self.shape.clone(),
                expected,
                actual: self.data.len(),
            });
        }
        Ok(())
    }

    /// Checks the tensor and that `mode` exists; returns the split along it.
    pub(crate) fn split(&self, mode: usize) -> Result<Split, TensorError> {
        self.validate()?;
        if mode >= self.order() {
            return Err(TensorError::ModeOutOfRange {
                mode,
                order: self.order(),
            });
        }
        Ok(Split::new(&self.shape, mode))
    }

    /// Returns the mode-`n` unfolding `X(n)` (`I_n × Π_{k≠n} I_k`, Kolda–Bader column order).
    pub fn unfold(&self, n: usize) -> Result<DMatrix<f64>, TensorError> {
        let s = self.split(n)?;
        Ok(kernels::unfold(&self.data, s))
    }

    /// Creates the tensor of `shape` whose mode-`n` unfolding is `m` (inverse of [`Tensor::unfold`]).
    pub fn fold(n: usize, m: &DMatrix<f64>, shape: &[usize]) -> Result<Tensor, TensorError> {
        checked_len(shape)?;
        if n >= shape.len() {
            return Err(TensorError::ModeOutOfRange {
                mode: n,
                order: shape.len(),
            });
        }
        let s = Split::new(shape, n);
        if m.shape() != (s.size, s.rest()) {
            return Err(TensorError::MatrixShape {
                operation: "fold",
                mode: n,
                shape: shape.to_vec(),
                expected: (Some(s.size), Some(s.rest())),
                actual: m.shape(),
            });
        }
        let mut data = vec![0.0; s.left * s.size * s.right];
        for (r, slab) in data.chunks_exact_mut(s.left * s.size).enumerate() {
            for (i, run) in slab.chunks_exact_mut(s.left).enumerate() {
                for (l, v) in run.iter_mut().enumerate() {
                    *v = m[(i, l + s.left * r)];
                }
            }
        }
        Ok(Tensor {
            shape: shape.to_vec(),
            data,
        })
    }

    /// Returns the mode-`n` product `self ×n u` for `u` of shape `J × I_n`: `Y(n) = u · X(n)`.
    pub fn mode_product(&self, n: usize, u: &DMatrix<f64>) -> Result<Tensor, TensorError> {
        let s = self.split(n)?;
        if u.ncols() != s.size || u.nrows() == 0 {
            return Err(TensorError::MatrixShape {
                operation: "mode product",
                mode: n,
                shape: self.shape.clone(),
                expected: (None, Some(s.size)),
                actual: u.shape(),
            });
        }
        Ok(self.product(n, s, kernels::Strided::of(u)))
    }

    /// Returns `self ×n uᵀ` for `u` of shape `I_n × J` (projection onto `u`'s columns).
    pub fn mode_product_transposed(
        &self,
        n: usize,
        u: &DMatrix<f64>,
    ) -> Result<Tensor, TensorError> {
        let s = self.split(n)?;
        if u.nrows() != s.size || u.ncols() == 0 {
            return Err(TensorError::MatrixShape {
                operation: "transposed mode product",
                mode: n,
                shape: self.shape.clone(),
                expected: (Some(s.size), None),
                actual: u.shape(),
            });
        }
        Ok(self.product(n, s, kernels::Strided::of(u).t()))
    }

    /// Returns `self ×n u` for a checked `J × I_n` strided `u`.
    fn product(&self, n: usize, s: Split, u: kernels::Strided<'_>) -> Tensor {
        let data = kernels::mode_product(&self.data, s, u);
        let mut shape = self.shape.clone();
        shape[n] = data.len() / (s.left * s.right);
        Tensor { shape, data }
    }
}

/// Returns the Euclidean norm of a slice with four accumulators (vectorises, halves rounding drift).
pub(crate) fn frobenius(x: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let chunks = x.chunks_exact(4);
    let tail = chunks.remainder();
    for c in chunks {
        for (a, v) in acc.iter_mut().zip(c) {
            *a += v * v;
        }
    }
    let mut sum = acc.iter().sum::<f64>();
    for v in tail {
        sum += v * v;
    }
    sum.sqrt()
}
