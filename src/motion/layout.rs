//! The feature layout of one cycle, its scales, encode/decode and the metrics on feature vectors.

use super::MotionError;
use crate::cycle::vec3::dist;
use crate::cycle::CyclePose;
use crate::skeleton::{Canonical, JOINT_COUNT};
use serde::Serialize;

/// Multipliers that turn each block's physical unit into feature units (see [`Layout`]).
///
/// Feature units are centimetre-like so that no block dominates by its units: a position in cm counts
/// as itself; a velocity counts as the distance it covers in `velocity` seconds; a yaw rate as the
/// arc it sweeps at `yaw_rate` cm·s (1 m lever arm over 0.1 s); the duration as the distance covered
/// at `duration` cm/s. Decoding divides by the same numbers, so the scaling is exactly invertible.
///
/// The defaults make the blocks commensurate per value, not per block: on Bandai dataset-1 the
/// squared feature distance between two styles of the same content is 98.5 % positions, 1.3 % root
/// velocity and 0.2 % duration, because the pose block holds 16 times as many values. Raise
/// `velocity`, `yaw_rate` or `duration` to give timing and travel more weight.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FeatureScales {
    /// Joint positions, feature units per cm.
    pub position: f64,
    /// Root velocity, feature units per cm/s.
    pub velocity: f64,
    /// Yaw rate, feature units per rad/s.
    pub yaw_rate: f64,
    /// Cycle duration, feature units per second.
    pub duration: f64,
}

impl Default for FeatureScales {
    fn default() -> Self {
        FeatureScales {
            position: 1.0,
            velocity: 0.1,
            yaw_rate: 10.0,
            duration: 100.0,
        }
    }
}

impl FeatureScales {
    /// Checks that every scale is finite and positive.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("position", self.position),
            ("velocity", self.velocity),
            ("yaw_rate", self.yaw_rate),
            ("duration", self.duration),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("scale `{name}` = {v} must be finite and positive"));
            }
        }
        Ok(())
    }
}

/// One contiguous block of a feature vector.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Block {
    /// Block name: `positions`, `root_velocity` or `duration`.
    pub name: &'static str,
    /// Index of the block's first value.
    pub offset: usize,
    /// Number of values.
    pub len: usize,
    /// Physical unit of the values before scaling.
    pub unit: &'static str,
    /// Multipliers applied to the physical values, in block order of components.
    pub scale: Vec<f64>,
}

/// The feature layout of one cycle of `N = frames` samples.
///
/// A feature vector is, in this order:
/// 1. **positions** — `N × J × 3` values, sample-major then joint then `x, y, z`: value
///    `(k · J + j) · 3 + c` is coordinate `c` of `joints[j]` at sample `k`, in the heading frame of
///    [`crate::cycle`] (x left, y up above the ground, z forward; the pelvis horizontally at the
///    origin, its height kept), times [`FeatureScales::position`]. `J = 21`: all canonical joints in
///    canonical order (the collars keep the exported skeleton complete; metrics use the paper's 19).
/// 2. **root_velocity** — `N × 4` values at `P + k · 4 + c` (`P = 3 N J`): the pelvis velocity in
///    sample `k`'s heading frame, forward, left and up (cm/s, × [`FeatureScales::velocity`]), then the
///    yaw rate (rad/s, positive towards the left, × [`FeatureScales::yaw_rate`]).
/// 3. **duration** — 1 value at `P + 4 N`: the cycle's duration in seconds × [`FeatureScales::duration`].
///
/// With the defaults (`N = 96`) the vector holds 6048 + 384 + 1 = 6433 values.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Layout {
    /// Samples per cycle, `N`.
    pub frames: usize,
    /// Joints of the position block, in block order.
    pub joints: Vec<Canonical>,
    /// Joints the position metrics average over (the paper's 19 markers).
    pub metric_joints: Vec<Canonical>,
    /// Block scales.
    pub scales: FeatureScales,
    /// The blocks in vector order.
    pub blocks: Vec<Block>,
}

impl Layout {
    /// Builds the layout for `frames` samples with the given block scales.
    pub fn new(frames: usize, scales: FeatureScales) -> Layout {
        let joints = Canonical::ALL.to_vec();
        let p = frames * joints.len() * 3;
        let s = scales;
        let blocks = vec![
            Block {
                name: "positions",
                offset: 0,
                len: p,
                unit: "cm",
                scale: vec![s.position; 3],
            },
            Block {
                name: "root_velocity",
                offset: p,
                len: frames * 4,
                unit: "cm/s (forward, left, up), rad/s (yaw rate)",
                scale: vec![s.velocity, s.velocity, s.velocity, s.yaw_rate],
            },
            Block {
                name: "duration",
                offset: p + frames * 4,
                len: 1,
                unit: "s",
                scale: vec![s.duration],
            },
        ];
        Layout {
            frames,
            joints,
            metric_joints: Canonical::MARKERS_19.to_vec(),
            scales,
            blocks,
        }
    }

    /// Returns the indices of the features the errors read and the layout of vectors holding
    /// only those, in that order (see [`MetricLayout`]): its errors on them have the bits of this
    /// layout's on the whole vectors.
    pub(crate) fn metric_layout(&self) -> (Vec<usize>, MetricLayout) {
        let slots: Vec<usize> = self
            .metric_joints
            .iter()
            .filter_map(|m| self.joints.iter().position(|j| j == m))
            .collect();
        let mut index = Vec::with_capacity(self.frames * (3 * slots.len() + 3) + 1);
        for k in 0..self.frames {
            for c in 0..3 {
                index.extend(slots.iter().map(|&slot| self.position_index(k, slot, c)));
            }
        }
        for k in 0..self.frames {
            index.extend((0..3).map(|c| self.velocity_index(k, c)));
        }
        index.push(self.duration_index());
        let layout = MetricLayout {
            frames: self.frames,
            slots: slots.len(),
            scales: self.scales,
        };
        (index, layout)
    }

    /// Returns the number of values in one feature vector.
    pub fn len(&self) -> usize {
        self.velocity_offset() + self.frames * 4 + 1
    }

    /// Tells whether the layout holds no values (never true for a built layout).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn velocity_offset(&self) -> usize {
        self.frames * self.joints.len() * 3
    }

    /// Returns the index of coordinate `c` of joint slot `j` at sample `k`.
    pub fn position_index(&self, k: usize, j: usize, c: usize) -> usize {
        (k * self.joints.len() + j) * 3 + c
    }

    /// Returns the index of root-velocity component `c` (forward, left, up, yaw rate) at sample `k`.
    pub fn velocity_index(&self, k: usize, c: usize) -> usize {
        self.velocity_offset() + k * 4 + c
    }

    /// Returns the index of the duration value.
    pub fn duration_index(&self) -> usize {
        self.velocity_offset() + self.frames * 4
    }

    fn velocity_scale(&self, c: usize) -> f64 {
        if c == 3 {
            self.scales.yaw_rate
        } else {
            self.scales.velocity
        }
    }

    /// Encodes a resampled cycle as a feature vector.
    pub fn encode(&self, pose: &CyclePose) -> Result<Vec<f64>, MotionError> {
        if pose.frames != self.frames {
            return Err(MotionError::Shape {
                what: "cycle samples",
                expected: self.frames,
                found: pose.frames,
            });
        }
        let mut out = Vec::with_capacity(self.len());
        let sp = self.scales.position;
        for k in 0..self.frames {
            for &j in &self.joints {
                out.extend(pose.at(k, j).iter().map(|v| v * sp));
            }
        }
        for v in &pose.root_velocity {
            out.extend((0..4).map(|c| v[c] * self.velocity_scale(c)));
        }
        out.push(0.0);
        out[self.duration_index()] = pose.duration * self.scales.duration;
        Ok(out)
    }

    /// Decodes a feature vector (real or synthesized) into a resampled cycle in physical units.
    pub fn decode(&self, f: &[f64]) -> Result<CyclePose, MotionError> {
        self.check(f)?;
        let duration = f[self.duration_index()] / self.scales.duration;
        if duration <= 0.0 {
            return Err(MotionError::BadDuration { seconds: duration });
        }
        let mut poses = vec![[0.0; 3]; self.frames * JOINT_COUNT];
        let mut root_velocity = vec![[0.0; 4]; self.frames];
        for k in 0..self.frames {
            for (slot, &j) in self.joints.iter().enumerate() {
                let p = &mut poses[k * JOINT_COUNT + j.index()];
                for (c, v) in p.iter_mut().enumerate() {
                    *v = f[self.position_index(k, slot, c)] / self.scales.position;
                }
            }
            for (c, v) in root_velocity[k].iter_mut().enumerate() {
                *v = f[self.velocity_index(k, c)] / self.velocity_scale(c);
            }
        }
        Ok(CyclePose {
            frames: self.frames,
            poses,
            root_velocity,
            duration,
        })
    }

    /// Checks a vector's length and that every value is finite.
    pub fn check(&self, f: &[f64]) -> Result<(), MotionError> {
        if f.len() != self.len() {
            return Err(MotionError::Shape {
                what: "feature vector",
                expected: self.len(),
                found: f.len(),
            });
        }
        if let Some(i) = f.iter().position(|v| !v.is_finite()) {
            return Err(MotionError::NonFinite { index: i });
        }
        Ok(())
    }

    /// Returns the mirror image of a feature vector across the body's sagittal plane: every joint
    /// slot takes its [`Canonical::mirror`] partner's positions with the lateral coordinate (x,
    /// left) negated, the root velocity's left component and the yaw rate are negated, forward,
    /// up and the duration stay. The result starts at the same instant, i.e. at the other foot's
    /// strike; [`crate::model::align::best_shift`] brings it back in phase. Mirroring twice gives
    /// the vector back exactly.
    pub fn mirror(&self, f: &[f64]) -> Result<Vec<f64>, MotionError> {
        if f.len() != self.len() {
            return Err(MotionError::Shape {
                what: "feature vector",
                expected: self.len(),
                found: f.len(),
            });
        }
        let partner: Vec<usize> = self
            .joints
            .iter()
            .map(|j| {
                self.joints
                    .iter()
                    .position(|m| *m == j.mirror())
                    .ok_or(MotionError::NoMirror { joint: j.name() })
            })
            .collect::<Result<_, _>>()?;
        let mut out = f.to_vec();
        for k in 0..self.frames {
            for (slot, &from) in partner.iter().enumerate() {
                let (dst, src) = (
                    self.position_index(k, slot, 0),
                    self.position_index(k, from, 0),
                );
                out[dst] = -f[src];
                out[dst + 1] = f[src + 1];
                out[dst + 2] = f[src + 2];
            }
            for c in [1, 3] {
                let i = self.velocity_index(k, c);
                out[i] = -f[i];
            }
        }
        Ok(out)
    }

    /// Computes the MPJPE between two feature vectors, cm: the mean over samples and
    /// [`Layout::metric_joints`] of the Euclidean joint distance, both in the heading frame (the
    /// alignment the features carry). Returns NaN when a vector is not [`Layout::len`] long.
    pub fn mpjpe(&self, a: &[f64], b: &[f64]) -> f64 {
        if a.len() != self.len() || b.len() != self.len() {
            return f64::NAN;
        }
        let slots: Vec<usize> = self
            .metric_joints
            .iter()
            .filter_map(|m| self.joints.iter().position(|j| j == m))
            .map(|slot| 3 * slot)
            .collect();
        let width = 3 * self.joints.len();
        let p = self.frames * width;
        // Four partial sums, so that the additions do not wait on each other.
        let mut sums = [0.0; 4];
        for (ra, rb) in a[..p].chunks_exact(width).zip(b[..p].chunks_exact(width)) {
            for (n, &o) in slots.iter().enumerate() {
                let (x, y) = (&ra[o..o + 3], &rb[o..o + 3]);
                sums[n % 4] += dist([x[0], x[1], x[2]], [y[0], y[1], y[2]]);
            }
        }
        let sum = (sums[0] + sums[1]) + (sums[2] + sums[3]);
        sum / (self.frames * slots.len()).max(1) as f64 / self.scales.position
    }

    /// Computes the root velocity error, cm/s: the mean over samples of the Euclidean distance of the
    /// (forward, left, up) root velocities. Returns NaN on a length mismatch.
    pub fn root_velocity_error(&self, a: &[f64], b: &[f64]) -> f64 {
        if a.len() != self.len() || b.len() != self.len() {
            return f64::NAN;
        }
        let mut sum = 0.0;
        for k in 0..self.frames {
            let i = self.velocity_index(k, 0);
            sum += dist([a[i], a[i + 1], a[i + 2]], [b[i], b[i + 1], b[i + 2]]);
        }
        sum / self.frames as f64 / self.scales.velocity
    }

    /// Computes the yaw-rate error, rad/s: the mean absolute difference over samples. NaN on a
    /// length mismatch.
    pub fn yaw_rate_error(&self, a: &[f64], b: &[f64]) -> f64 {
        if a.len() != self.len() || b.len() != self.len() {
            return f64::NAN;
        }
        let sum: f64 = (0..self.frames)
            .map(|k| {
                let i = self.velocity_index(k, 3);
                (a[i] - b[i]).abs()
            })
            .sum();
        sum / self.frames as f64 / self.scales.yaw_rate
    }

    /// Computes the duration error, seconds (absolute difference). NaN on a length mismatch.
    pub fn duration_error(&self, a: &[f64], b: &[f64]) -> f64 {
        if a.len() != self.len() || b.len() != self.len() {
            return f64::NAN;
        }
        let i = self.duration_index();
        (a[i] - b[i]).abs() / self.scales.duration
    }

    /// Computes the foot skating of a feature vector's motion, cm/s (see
    /// [`crate::motion::Playback::foot_skating`]).
    pub fn foot_skating(&self, f: &[f64]) -> Result<f64, MotionError> {
        Ok(super::Playback::from_features(self, f, None)?.foot_skating())
    }
}

/// The features a [`Layout`]'s errors read, in the order its errors read them, coordinate-major
/// within a sample: per sample the metric joints' x, then their y, then their z; then per sample
/// the root velocity (forward, left, up); then the duration. The position error's distances of a
/// sample are independent there, so they vectorise.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct MetricLayout {
    frames: usize,
    /// The metric joints (with repeats) found among the layout's joints.
    slots: usize,
    scales: FeatureScales,
}

impl MetricLayout {
    /// Returns the number of values in one vector.
    pub(crate) fn len(&self) -> usize {
        self.frames * (3 * self.slots + 3) + 1
    }

    /// Computes [`Layout::mpjpe`] on these vectors.
    pub(crate) fn mpjpe(&self, a: &[f64], b: &[f64]) -> f64 {
        if a.len() != self.len() || b.len() != self.len() {
            return f64::NAN;
        }
        self.position_error(a, None, b)
    }

    /// Computes [`Layout::root_velocity_error`] on these vectors.
    pub(crate) fn root_velocity_error(&self, a: &[f64], b: &[f64]) -> f64 {
        if a.len() != self.len() || b.len() != self.len() {
            return f64::NAN;
        }
        self.velocity_error(a, None, b)
    }

    /// Computes the position, root-velocity and duration errors of `a + λ·d` against `b` with the
    /// bits of [`MetricLayout::mpjpe`] and its siblings on the sum, without building the sum: each
    /// sample's values are added where they are read. NaN on a length mismatch.
    pub(crate) fn errors_of_sum(&self, a: &[f64], lambda: f64, d: &[f64], b: &[f64]) -> [f64; 3] {
        let n = self.len();
        if a.len() != n || d.len() != n || b.len() != n {
            return [f64::NAN; 3];
        }
        let duration = (a[n - 1] + lambda * d[n - 1] - b[n - 1]).abs() / self.scales.duration;
        [
            self.position_error(a, Some((lambda, d)), b),
            self.velocity_error(a, Some((lambda, d)), b),
            duration,
        ]
    }

    /// Returns the MPJPE of `a` (plus `λ·d` when given) against `b`, all of [`MetricLayout::len`].
    fn position_error(&self, a: &[f64], sum: Option<(f64, &[f64])>, b: &[f64]) -> f64 {
        let s = self.slots;
        let w = 3 * s;
        let p = self.frames * w;
        fn xyz(r: &[f64], s: usize) -> (&[f64], &[f64], &[f64]) {
            let (x, yz) = r.split_at(s);
            let (y, z) = yz.split_at(s);
            (x, y, z)
        }
        let mut dist_of = vec![0.0; s];
        let mut sums = [0.0; 4];
        for (k, (ra, rb)) in a[..p]
            .chunks_exact(w)
            .zip(b[..p].chunks_exact(w))
            .enumerate()
        {
            let ((ax, ay, az), (bx, by, bz)) = (xyz(ra, s), xyz(rb, s));
            let bs = bx.iter().zip(by.iter().zip(bz));
            match sum {
                None => {
                    let as_ = ax.iter().zip(ay.iter().zip(az));
                    for (o, ((x0, (y0, z0)), (x1, (y1, z1)))) in dist_of.iter_mut().zip(as_.zip(bs))
                    {
                        *o = dist([*x0, *y0, *z0], [*x1, *y1, *z1]);
                    }
                }
                Some((lambda, d)) => {
                    let (dx, dy, dz) = xyz(&d[k * w..(k + 1) * w], s);
                    let xs = ax.iter().zip(dx);
                    let yzs = ay.iter().zip(dy).zip(az.iter().zip(dz));
                    for (o, ((x, ((y, dy), (z, dz))), (x1, (y1, z1)))) in
                        dist_of.iter_mut().zip(xs.zip(yzs).zip(bs))
                    {
                        let a = [x.0 + lambda * x.1, y + lambda * dy, z + lambda * dz];
                        *o = dist(a, [*x1, *y1, *z1]);
                    }
                }
            }
            for (n, v) in dist_of.iter().enumerate() {
                sums[n % 4] += v;
            }
        }
        let sum = (sums[0] + sums[1]) + (sums[2] + sums[3]);
        sum / (self.frames * s).max(1) as f64 / self.scales.position
    }

    /// Returns the root velocity error of `a` (plus `λ·d` when given) against `b`.
    fn velocity_error(&self, a: &[f64], sum: Option<(f64, &[f64])>, b: &[f64]) -> f64 {
        let p = self.frames * 3 * self.slots;
        let mut total = 0.0;
        let (va, vb) = (a[p..].chunks_exact(3), b[p..].chunks_exact(3));
        for (k, (va, vb)) in va.zip(vb).enumerate() {
            let mut v = [va[0], va[1], va[2]];
            if let Some((lambda, d)) = sum {
                let i = p + 3 * k;
                v = [
                    v[0] + lambda * d[i],
                    v[1] + lambda * d[i + 1],
                    v[2] + lambda * d[i + 2],
                ];
            }
            total += dist(v, [vb[0], vb[1], vb[2]]);
        }
        total / self.frames as f64 / self.scales.velocity
    }

    /// Computes [`Layout::duration_error`] on these vectors.
    pub(crate) fn duration_error(&self, a: &[f64], b: &[f64]) -> f64 {
        if a.len() != self.len() || b.len() != self.len() {
            return f64::NAN;
        }
        let i = self.len() - 1;
        (a[i] - b[i]).abs() / self.scales.duration
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::value;

    #[test]
    fn metric_layout_errors_have_the_bits_of_the_whole_vectors() {
        let layout = Layout::new(7, FeatureScales::default());
        let (index, compact) = layout.metric_layout();
        assert_eq!(compact.len(), index.len());
        // The collars are no metric joints, the yaw rate is no error.
        assert_eq!(index.len(), 7 * (19 * 3 + 3) + 1);
        let a: Vec<f64> = (0..layout.len()).map(value).collect();
        let b: Vec<f64> = (0..layout.len()).map(|i| value(i + 10_000)).collect();
        let pick = |v: &[f64]| -> Vec<f64> { index.iter().map(|&i| v[i]).collect() };
        let (ca, cb) = (pick(&a), pick(&b));
        let bits = |x: f64| x.to_bits();
        assert_eq!(bits(compact.mpjpe(&ca, &cb)), bits(layout.mpjpe(&a, &b)));
        let (v, cv) = (
            layout.root_velocity_error(&a, &b),
            compact.root_velocity_error(&ca, &cb),
        );
        assert_eq!(bits(cv), bits(v));
        let (d, cd) = (
            layout.duration_error(&a, &b),
            compact.duration_error(&ca, &cb),
        );
        assert_eq!(bits(cd), bits(d));
    }

    #[test]
    fn errors_of_a_sum_have_the_bits_of_the_built_sum() {
        let (_, compact) = Layout::new(5, FeatureScales::default()).metric_layout();
        let n = compact.len();
        let a: Vec<f64> = (0..n).map(value).collect();
        let d: Vec<f64> = (0..n).map(|i| value(i + 3_000)).collect();
        let b: Vec<f64> = (0..n).map(|i| value(i + 7_000)).collect();
        for lambda in [0.0, -0.37, 1.0, 2.5e3] {
            let sum: Vec<f64> = a.iter().zip(&d).map(|(x, y)| x + lambda * y).collect();
            let built = [
                compact.mpjpe(&sum, &b),
                compact.root_velocity_error(&sum, &b),
                compact.duration_error(&sum, &b),
            ];
            let fused = compact.errors_of_sum(&a, lambda, &d, &b);
            assert_eq!(
                fused.map(f64::to_bits),
                built.map(f64::to_bits),
                "λ = {lambda}"
            );
        }
        let short = compact.errors_of_sum(&a[1..], 1.0, &d, &b);
        assert!(short.iter().all(|e| e.is_nan()));
        assert!(compact.errors_of_sum(&a, 1.0, &d[1..], &b)[0].is_nan());
    }
}
