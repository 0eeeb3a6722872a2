//! The floor under a clip: a plane fitted to the feet's stance points, and the clip levelled on it.
//!
//! # Ground fit
//! A foot joint (ankle or toe) that moves horizontally slower than the contact speed is a stance
//! candidate. The floor is the plane `y = a_g + b·x + c·z` through those points, with one offset
//! `a_g` per kind of joint (both ankles share one, both toes another: an ankle rests higher than a
//! toe, a left ankle as high as a right one, which makes a sideways tilt visible even in a straight
//! walk) and one common slope `(b, c)`. It is fitted by least squares on the points centred per
//! group, then refitted twice on the points within 2.5 robust standard deviations (1.4826 × median
//! absolute deviation, at least 1 cm) of their group's median residual: a foot held still in the air
//! (a kick, a bow's lifted heel) or a noisy frame does not tilt the floor. The slope carries a ridge
//! worth 30 cm of horizontal spread: a slope is only believed along a direction the stance points
//! cover well. A straight walk thus shows the tilt along its path (metres of spread) but hardly the
//! tilt across it (the feet are 20 cm apart, and standing clips showed 2–3 cm of left/right height
//! difference from the pose alone, which would read as 8–10° of sideways tilt).
//!
//! The clip is then rotated about the lowest foot joint of its first frame so that the floor's
//! normal is up: a floor tilted by a few degrees, or a capture whose up axis is off, gives
//! the same contacts, heading frames and features as a level one. Reported: the tilt in degrees and
//! the height drift, how much the floor's height varies over the stance points before levelling (a
//! 3 m walk over a 3° slope drifts by 16 cm).

use super::vec3::{add, cross, dot, normalize, quantile, scale, sub, V3};
use crate::skeleton::{Canonical, Motion};
use serde::Serialize;
use std::borrow::Cow;

/// The fitted floor of a clip, before levelling.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GroundFit {
    /// Angle between the floor's normal and the up axis, degrees.
    pub tilt_degrees: f64,
    /// Range of the floor's height over the stance points (max − min), cm.
    pub height_drift: f64,
    /// Stance points the final fit used (over the four foot joints).
    pub stance_points: usize,
    /// Unit normal of the floor in the motion's coordinates (y up).
    pub normal: [f64; 3],
}

impl GroundFit {
    /// A level floor found from no stance point.
    fn level() -> GroundFit {
        GroundFit {
            tilt_degrees: 0.0,
            height_drift: 0.0,
            stance_points: 0,
            normal: [0.0, 1.0, 0.0],
        }
    }
}

/// The four foot joints whose stance points carry the floor.
const FOOT_JOINTS: [Canonical; 4] = [
    Canonical::LeftAnkle,
    Canonical::LeftToe,
    Canonical::RightAnkle,
    Canonical::RightToe,
];

/// Half-width of the window over which a joint's horizontal speed is measured, frames: 1/30 s
/// (one frame at 30 fps, eight at 240 fps), so speed thresholds mean the same at every frame rate.
pub(crate) fn speed_window(frame_time: f64) -> usize {
    ((1.0 / 30.0) / frame_time).round().max(1.0) as usize
}

/// Returns the horizontal speed of `joint` per frame (cm/s), by central differences over
/// [`speed_window`] frames (one-sided at the clip's ends).
pub(crate) fn horizontal_speed(motion: &Motion, joint: Canonical) -> Vec<f64> {
    let n = motion.frames;
    let k = speed_window(motion.frame_time);
    (0..n)
        .map(|f| {
            let a = f.saturating_sub(k);
            let b = (f + k).min(n - 1);
            let (pa, pb) = (motion.at(a, joint), motion.at(b, joint));
            let dt = (b - a).max(1) as f64 * motion.frame_time;
            (pb[0] - pa[0]).hypot(pb[2] - pa[2]) / dt
        })
        .collect()
}

/// Fits the floor to the stance points of `motion` (joints slower than `speed` cm/s); see the module
/// docs.
pub(crate) fn fit(motion: &Motion, speed: f64) -> GroundFit {
    // Points per group (ankles, toes): (x, y, z).
    let mut points: Vec<Vec<V3>> = vec![Vec::new(), Vec::new()];
    for (i, j) in FOOT_JOINTS.into_iter().enumerate() {
        let v = horizontal_speed(motion, j);
        points[i % 2].extend(
            (0..motion.frames)
                .filter(|&f| v[f] < speed)
                .map(|f| motion.at(f, j)),
        );
    }
    let mut keep: Vec<Vec<bool>> = points.iter().map(|p| vec![true; p.len()]).collect();
    let mut slope = [0.0, 0.0];
    let mut used = 0;
    for round in 0..3 {
        let Some((s, n)) = fit_slope(&points, &keep) else {
            return GroundFit::level();
        };
        slope = s;
        used = n;
        if round == 2 {
            break;
        }
        for (pts, kept) in points.iter().zip(keep.iter_mut()) {
            let r: Vec<f64> = pts
                .iter()
                .map(|p| p[1] - slope[0] * p[0] - slope[1] * p[2])
                .collect();
            let Some(med) = quantile(&r, 0.5) else {
                continue;
            };
            let dev: Vec<f64> = r.iter().map(|x| (x - med).abs()).collect();
            let sigma = (1.4826 * quantile(&dev, 0.5).unwrap_or(0.0)).max(1.0);
            for (k, x) in kept.iter_mut().zip(&r) {
                *k = (x - med).abs() <= 2.5 * sigma;
            }
        }
    }
    let normal = normalize([-slope[0], 1.0, -slope[1]]).unwrap_or([0.0, 1.0, 0.0]);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (pts, kept) in points.iter().zip(&keep) {
        for (p, _) in pts.iter().zip(kept).filter(|(_, &k)| k) {
            let h = slope[0] * p[0] + slope[1] * p[2];
            lo = lo.min(h);
            hi = hi.max(h);
        }
    }
    GroundFit {
        tilt_degrees: normal[1].clamp(-1.0, 1.0).acos().to_degrees(),
        height_drift: if hi >= lo { hi - lo } else { 0.0 },
        stance_points: used,
        normal,
    }
}

/// Least-squares slope `(b, c)` of `y = a_g + b·x + c·z` over the kept points (centred per group),
/// with the ridge of the module docs; `None` when no group has two kept points.
fn fit_slope(points: &[Vec<V3>], keep: &[Vec<bool>]) -> Option<([f64; 2], usize)> {
    const RIDGE_CM2: f64 = 900.0;
    let (mut sxx, mut sxz, mut szz, mut sxy, mut szy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut used = 0;
    for (pts, kept) in points.iter().zip(keep) {
        let chosen: Vec<&V3> = pts
            .iter()
            .zip(kept)
            .filter(|(_, &k)| k)
            .map(|(p, _)| p)
            .collect();
        if chosen.len() < 2 {
            continue;
        }
        let n = chosen.len() as f64;
        let mean = chosen
            .iter()
            .fold([0.0; 3], |m, p| add(m, scale(**p, 1.0 / n)));
        for p in chosen {
            let d = sub(*p, mean);
            sxx += d[0] * d[0];
            sxz += d[0] * d[2];
            szz += d[2] * d[2];
            sxy += d[0] * d[1];
            szy += d[2] * d[1];
        }
        used += pts.len();
    }
    if used < 2 {
        return None;
    }
    let ridge = RIDGE_CM2 * used as f64;
    let (a, b, d) = (sxx + ridge, sxz, szz + ridge);
    let det = a * d - b * b;
    if !(det.is_finite() && det > 0.0) {
        return None;
    }
    Some(([(d * sxy - b * szy) / det, (a * szy - b * sxy) / det], used))
}

/// Returns `motion` rotated so that the floor of `fit` is level (its normal up), about the first
/// frame's lowest foot joint; the motion itself when the floor already is level (under 0.01°).
pub(crate) fn level<'a>(motion: &'a Motion, fit: &GroundFit) -> Cow<'a, Motion> {
    if fit.tilt_degrees < 0.01 || motion.frames == 0 {
        return Cow::Borrowed(motion);
    }
    let up = [0.0, 1.0, 0.0];
    let n = fit.normal;
    // Rodrigues' rotation taking n to up: axis n × up, angle between them.
    let Some(axis) = normalize(cross(n, up)) else {
        return Cow::Borrowed(motion);
    };
    let (cos, sin) = (dot(n, up), fit.tilt_degrees.to_radians().sin());
    let pivot = FOOT_JOINTS
        .iter()
        .map(|&j| motion.at(0, j))
        .min_by(|a, b| a[1].total_cmp(&b[1]))
        .unwrap_or([0.0; 3]);
    let rotate = |p: V3| {
        let v = sub(p, pivot);
        let r = add(
            add(scale(v, cos), scale(cross(axis, v), sin)),
            scale(axis, dot(axis, v) * (1.0 - cos)),
        );
        add(r, pivot)
    };
    Cow::Owned(Motion {
        frame_time: motion.frame_time,
        frames: motion.frames,
        positions: motion.positions.iter().map(|&p| rotate(p)).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::Walker;

    fn tilt(motion: &Motion, degrees: f64, axis_yaw: f64) -> Motion {
        let (s, c) = axis_yaw.sin_cos();
        let axis = [c, 0.0, s];
        let (sin, cos) = degrees.to_radians().sin_cos();
        let rot = |v: V3| {
            add(
                add(scale(v, cos), scale(cross(axis, v), sin)),
                scale(axis, dot(axis, v) * (1.0 - cos)),
            )
        };
        Motion {
            positions: motion.positions.iter().map(|&p| rot(p)).collect(),
            ..motion.clone()
        }
    }

    #[test]
    fn a_tilted_walk_is_levelled() {
        let w = Walker::default();
        let m = w.motion(150, 0.0);
        let flat = fit(&m, 50.0);
        assert!(flat.tilt_degrees < 0.05, "{flat:?}");
        // Tilts about axes across the walk (+Z): the slope along the path is what a walk shows.
        for (deg, yaw) in [(1.0, 0.0), (3.0, 0.2), (5.0, -0.3), (4.0, 3.0)] {
            let t = tilt(&m, deg, yaw);
            let g = fit(&t, 50.0);
            let along = (deg.to_radians().sin() * yaw.cos().abs())
                .asin()
                .to_degrees();
            assert!((g.tilt_degrees - along).abs() < 0.15, "{deg}°: {g:?}");
            // The walk covers 5.5 m along +Z; the slope along it is the part across the tilt axis.
            let along = deg.to_radians().sin() * yaw.cos().abs() * 545.0;
            assert!(g.height_drift > 0.8 * along, "{g:?}");
            let back = level(&t, &g);
            let again = fit(&back, 50.0);
            assert!(again.tilt_degrees < 0.25, "{again:?}");
        }
    }

    #[test]
    fn a_clip_in_place_keeps_a_level_floor() {
        let w = Walker {
            stride: 0.0,
            ..Walker::default()
        };
        let g = fit(&w.motion(90, 0.0), 50.0);
        assert!(g.tilt_degrees < 0.5, "{g:?}");
    }
}
