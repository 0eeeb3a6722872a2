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

/// Evaluates a uniform Catmull-Rom spline through `p1`, `p2` (neighbours `p0`, `p3`) at `u` in 0..1.
pub(crate) fn catmull_rom(p0: f64, p1: f64, p2: f64, p3: f64, u: f64) -> f64 {
    let u2 = u * u;
    let u3 = u2 * u;
    0.5 * (2.0 * p1
        + (p2 - p0) * u
        + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * u2
        + (3.0 * p1 - p0 - 3.0 * p2 + p3) * u3)
}

/// Returns the `q`-quantile (0..1) of `values` by sorting a copy; `None` when empty.
pub(crate) fn quantile(values: &[f64], q: f64) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let i = pos.floor() as usize;
    let j = (i + 1).min(v.len() - 1);
    let u = pos - i as f64;
    Some(v[i] * (1.0 - u) + v[j] * u)
}
