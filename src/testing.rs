//! Deterministic test values shared by the unit tests.

/// Returns a deterministic pseudo-random value in [-1, 1) for index `i`.
pub(crate) fn value(i: usize) -> f64 {
    let x = (i as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}
