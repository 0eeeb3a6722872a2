//! Small 3-vector helpers shared by the cycle and motion modules.

/// A 3-vector `[x, y, z]`.
pub(crate) type V3 = [f64; 3];

pub(crate) fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub(crate) fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

pub(crate) fn dist(a: V3, b: V3) -> f64 {
    norm(sub(a, b))
}

/// Returns `a / |a|`, or `None` for a (near) zero vector.
pub(crate) fn normalize(a: V3) -> Option<V3> {
    let n = norm(a);
    (n > 1e-12 && n.is_finite()).then(|| scale(a, 1.0 / n))
}

/// Returns the world vector `local` (x left, y up, z forward) of a heading frame with yaw `yaw`.
///
/// Yaw is about +Y; yaw 0 faces world +Z, so the heading's forward is `(sin yaw, 0, cos yaw)` and its
/// left is `(cos yaw, 0, −sin yaw)`.
pub(crate) fn yaw_apply(yaw: f64, local: V3) -> V3 {
    let (s, c) = yaw.sin_cos();
    [
        local[0] * c + local[2] * s,
        local[1],
        -local[0] * s + local[2] * c,
    ]
}

/// Returns the heading-frame coordinates of the world vector `world` (inverse of [`yaw_apply`]).
pub(crate) fn yaw_unapply(yaw: f64, world: V3) -> V3 {
    yaw_apply(-yaw, world)
}

/// Returns the `q`-quantile (0..1, linear between order statistics) of the finite `values`; `None`
/// when there are none. Linear time (selection, not a sort).
pub(crate) fn quantile(values: &[f64], q: f64) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let i = pos.floor() as usize;
    let u = pos - i as f64;
    let (_, &mut lo, upper) = v.select_nth_unstable_by(i, f64::total_cmp);
    let hi = upper.iter().copied().fold(f64::INFINITY, f64::min);
    Some(if u > 0.0 && hi.is_finite() {
        lo * (1.0 - u) + hi * u
    } else {
        lo
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_order_statistics() {
        let v = [5.0, 1.0, f64::NAN, 3.0, 2.0, 4.0];
        assert_eq!(quantile(&v, 0.5), Some(3.0));
        assert_eq!(quantile(&v, 0.0), Some(1.0));
        assert_eq!(quantile(&v, 1.0), Some(5.0));
        assert_eq!(quantile(&v, 0.125), Some(1.5));
        assert_eq!(quantile(&[f64::NAN], 0.5), None);
    }
}
