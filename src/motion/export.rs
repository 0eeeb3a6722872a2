//! BVH export of a playback on the canonical skeleton, rotations solved from positions.

use super::playback::median_lengths;
use super::rig::{apply, branch_directions, branch_frame, mul, transpose, Mat3, BRANCHES};
use super::{bones, Playback};
use crate::bvh::{self, Bvh, Channel, Joint, Positions};
use crate::cycle::vec3::{cross, dist, dot, normalize, scale, sub, V3};
use crate::skeleton::{Canonical, Mapping, Source, JOINT_COUNT};

/// A playback written as BVH on the canonical skeleton.
///
/// Skeleton: the 21 canonical joints in canonical order, named by [`JointNames`] (by default
/// [`Canonical::name`]; [`JointNames::from_mapping`] gives a rig's own names); the pelvis
/// carries `Xposition Yposition Zposition Zrotation Xrotation Yrotation`, every other joint
/// `Zrotation Xrotation Yrotation` (intrinsic, as the parser reads them). Rest pose (all rotations
/// zero): a T-pose facing +Z with Y up, bones as long as the playback's (median) bones — spine, neck
/// and head along +Y, collars and arms along ±X (left +X), legs along −Y, feet along +Z. The pelvis
/// and chest each carry three bones, so their rest offsets are the mean shape of that branch in the
/// joint's own frame (Y along the spine/neck, X across the hips/collars).
///
/// Rotations: the pelvis and chest take the frame of their branch; every other joint takes the
/// shortest rotation (swing, no twist) that turns its child's rest offset onto the child's direction
/// from the parent's orientation — so FK reproduces every position exactly when the playback is a
/// rigid skeleton (built with bone lengths), and otherwise up to how far its bones stretch and its
/// pelvis and chest bend ([`BvhExport::max_error`] says how far). Angles are unwrapped frame to frame. The file holds one
/// loop (`frames` frames at the playback's frame time); played in a loop it repeats seamlessly,
/// with the root jumping back to where the loop started.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhExport {
    /// The BVH document.
    pub bvh: Bvh,
    /// Largest distance between a joint of the playback and the same joint by FK of `bvh`, cm.
    pub max_error: f64,
}

impl BvhExport {
    /// Solves the rotations of `playback` and builds the BVH document, joints named by
    /// [`Canonical::name`].
    pub fn new(playback: &Playback) -> BvhExport {
        BvhExport::named(playback, &JointNames::canonical())
    }

    /// [`BvhExport::new`] with the joints named by `names`.
    pub fn named(playback: &Playback, names: &JointNames) -> BvhExport {
        let lengths = median_lengths(&playback.positions);
        let rest = rest_offsets(playback, &lengths);
        let joints = skeleton(&rest, names);
        let channel_count = joints.iter().map(|j| j.channels.len()).sum();
        let mut motion = Vec::with_capacity(playback.frames * channel_count);
        let mut previous: Option<Vec<f64>> = None;
        for f in 0..playback.frames {
            let p = &playback.positions[f * JOINT_COUNT..(f + 1) * JOINT_COUNT];
            let mut row = frame_channels(p, &rest);
            if let Some(prev) = &previous {
                for (v, q) in row.iter_mut().zip(prev).skip(3) {
                    *v -= 360.0 * ((*v - q) / 360.0).round();
                }
            }
            motion.extend_from_slice(&row);
            previous = Some(row);
        }
        let bvh = Bvh {
            joints,
            frame_time: playback.frame_time,
            channel_count,
            motion,
        };
        let fk = bvh.world_positions();
        let max_error = max_error(playback, &fk);
        BvhExport { bvh, max_error }
    }

    /// Returns the world joint positions by forward kinematics of the exported document.
    pub fn reconstruct(&self) -> Positions {
        self.bvh.world_positions()
    }

    /// Returns the BVH text.
    pub fn text(&self) -> String {
        bvh::write(&self.bvh)
    }
}

/// Writes a playback as BVH text on the canonical skeleton (see [`BvhExport`]).
pub fn to_bvh(playback: &Playback) -> String {
    BvhExport::new(playback).text()
}

/// Writes a playback as BVH text on the canonical skeleton with the joints named by `names`.
pub fn to_bvh_named(playback: &Playback, names: &JointNames) -> String {
    BvhExport::named(playback, names).text()
}

/// The name of every canonical joint in an export, in canonical order: unique, non-empty, and
/// valid BVH tokens (no whitespace or control characters, no braces), so any BVH reader splits
/// them as one word.
///
/// [`JointNames::from_mapping`] takes a rig's own names: a canonical joint read from a source
/// joint that no other canonical joint is read from keeps that joint's name (when it is a valid
/// token); a derived joint, one placed on an End Site (a toe on the ankle's tip) or one sharing
/// its source joint with another gets its canonical name ([`Canonical::name`]), suffixed `_2`,
/// `_3`, ... when the rig already uses that name for another joint.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JointNames {
    names: Vec<String>,
}

impl Default for JointNames {
    fn default() -> Self {
        JointNames::canonical()
    }
}

impl JointNames {
    /// Returns the canonical names ([`Canonical::name`]).
    pub fn canonical() -> JointNames {
        JointNames {
            names: Canonical::ALL.iter().map(|c| c.name().to_owned()).collect(),
        }
    }

    /// Returns the names of the rig `mapping` was made from where a canonical joint maps one to
    /// one onto a source joint, canonical names elsewhere (see [`JointNames`]).
    pub fn from_mapping(mapping: &Mapping) -> JointNames {
        let index_of = |c: Canonical| match mapping.joints.get(c.index()).map(|j| &j.source) {
            Some(Source::Joint { index, name }) if is_token(name) => Some((*index, name.as_str())),
            _ => None,
        };
        let mut names: Vec<Option<String>> = Canonical::ALL
            .iter()
            .map(|&c| {
                let (index, name) = index_of(c)?;
                let shared = Canonical::ALL
                    .iter()
                    .filter(|&&o| index_of(o).is_some_and(|(i, _)| i == index))
                    .count()
                    > 1;
                (!shared).then(|| name.to_owned())
            })
            .collect();
        // Source names may repeat in a file (the parser keeps duplicates): the first keeps it.
        for k in 0..names.len() {
            if let Some(name) = names[k].clone() {
                if names[..k].iter().flatten().any(|n| *n == name) {
                    names[k] = None;
                }
            }
        }
        for (k, c) in Canonical::ALL.iter().enumerate() {
            if names[k].is_some() {
                continue;
            }
            let base = c.name();
            let taken = |n: &str| names.iter().flatten().any(|m| m == n);
            let mut name = base.to_owned();
            let mut suffix = 2;
            while taken(&name) {
                name = format!("{base}_{suffix}");
                suffix += 1;
            }
            names[k] = Some(name);
        }
        JointNames {
            names: names.into_iter().flatten().collect(),
        }
    }

    /// Returns `names` (one per canonical joint, in canonical order) when they are valid: 21 of
    /// them, unique and valid BVH tokens; otherwise what is wrong.
    pub fn new(names: Vec<String>) -> Result<JointNames, String> {
        if names.len() != JOINT_COUNT {
            return Err(format!(
                "{} joint names; the canonical skeleton has {JOINT_COUNT} joints",
                names.len()
            ));
        }
        for (k, n) in names.iter().enumerate() {
            if !is_token(n) {
                return Err(format!(
                    "joint name {n:?} of {} is not a BVH token (empty, whitespace, control \
                     characters or braces)",
                    Canonical::ALL[k].name()
                ));
            }
            if names[..k].contains(n) {
                return Err(format!("joint name {n:?} is given twice"));
            }
        }
        Ok(JointNames { names })
    }

    /// Returns the name of canonical joint `c`.
    pub fn get(&self, c: Canonical) -> &str {
        &self.names[c.index()]
    }

    /// Returns the names in canonical order.
    pub fn as_slice(&self) -> &[String] {
        &self.names
    }
}

/// Whether `name` is one BVH token: non-empty, no whitespace, control characters or braces.
fn is_token(name: &str) -> bool {
    !name.is_empty()
        && !name
            .chars()
            .any(|c| c.is_whitespace() || c.is_control() || c == '{' || c == '}')
}

fn max_error(playback: &Playback, fk: &Positions) -> f64 {
    let mut worst: f64 = 0.0;
    for f in 0..playback.frames.min(fk.frames) {
        for j in 0..JOINT_COUNT {
            worst = worst.max(dist(playback.positions[f * JOINT_COUNT + j], fk.at(f, j)));
        }
    }
    worst
}

/// Returns the shortest rotation taking unit vector `a` onto unit vector `b`.
fn swing(a: V3, b: V3) -> Mat3 {
    let c = dot(a, b);
    let axis = cross(a, b);
    if c < -1.0 + 1e-12 {
        // Half turn about any axis perpendicular to `a`.
        let helper = if a[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let u = normalize(cross(a, helper)).unwrap_or([0.0, 0.0, 1.0]);
        let mut m = [[0.0; 3]; 3];
        for (r, row) in m.iter_mut().enumerate() {
            for (col, cell) in row.iter_mut().enumerate() {
                *cell = 2.0 * u[r] * u[col] - if r == col { 1.0 } else { 0.0 };
            }
        }
        return m;
    }
    // Rodrigues with k = a × b, |k| = sin θ: R = I + [k]× + [k]×² / (1 + cos θ).
    let k = axis;
    let kx = [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]];
    let kx2 = mul(&kx, &kx);
    let f = 1.0 / (1.0 + c);
    let mut m = [[0.0; 3]; 3];
    for r in 0..3 {
        for col in 0..3 {
            m[r][col] = if r == col { 1.0 } else { 0.0 } + kx[r][col] + kx2[r][col] * f;
        }
    }
    m
}

/// Returns the rest offset of every canonical joint from its parent (pelvis: zero).
fn rest_offsets(playback: &Playback, lengths: &[f64]) -> Vec<V3> {
    use Canonical::*;
    let mut rest = vec![[0.0; 3]; JOINT_COUNT];
    for (&(_, child), &l) in bones().iter().zip(lengths) {
        let axis = match child {
            Spine | Chest | Neck | Head => [0.0, 1.0, 0.0],
            LeftCollar | LeftShoulder | LeftElbow | LeftWrist => [1.0, 0.0, 0.0],
            RightCollar | RightShoulder | RightElbow | RightWrist => [-1.0, 0.0, 0.0],
            LeftKnee | LeftAnkle | RightKnee | RightAnkle => [0.0, -1.0, 0.0],
            LeftToe | RightToe => [0.0, 0.0, 1.0],
            LeftHip => [1.0, 0.0, 0.0],
            RightHip => [-1.0, 0.0, 0.0],
            Pelvis => [0.0, 0.0, 0.0],
        };
        rest[child.index()] = scale(axis, l);
    }
    // Branch side children: their mean direction in the branch frame, at the bone's length.
    for (child, dir) in branch_directions(&playback.positions) {
        rest[child.index()] = scale(dir, crate::cycle::vec3::norm(rest[child.index()]));
    }
    rest
}

/// Returns the canonical hierarchy with the given rest offsets and names.
fn skeleton(rest: &[V3], names: &JointNames) -> Vec<Joint> {
    let rot = vec![Channel::Zrotation, Channel::Xrotation, Channel::Yrotation];
    let mut first = 0;
    Canonical::ALL
        .iter()
        .map(|&j| {
            let channels = if j == Canonical::Pelvis {
                let mut c = vec![Channel::Xposition, Channel::Yposition, Channel::Zposition];
                c.extend_from_slice(&rot);
                c
            } else {
                rot.clone()
            };
            let has_child = Canonical::ALL.iter().any(|c| c.parent() == Some(j));
            let joint = Joint {
                name: names.get(j).to_owned(),
                parent: j.parent().map(Canonical::index),
                offset: rest[j.index()],
                first_channel: first,
                end_site: (!has_child).then_some([0.0, 0.0, 0.0]),
                channels,
                line: 0,
            };
            first += joint.channels.len();
            joint
        })
        .collect()
}

/// Returns one frame's channel values: pelvis position, then ZXY Euler angles (degrees) per joint.
fn frame_channels(p: &[V3], rest: &[V3]) -> Vec<f64> {
    let mut world: Vec<Mat3> =
        vec![[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]; JOINT_COUNT];
    let mut row = Vec::with_capacity(3 + 3 * JOINT_COUNT);
    row.extend_from_slice(&p[Canonical::Pelvis.index()]);
    for &j in &Canonical::ALL {
        let parent = j.parent().map(|q| world[q.index()]).unwrap_or(world[0]);
        let parent = if j == Canonical::Pelvis {
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        } else {
            parent
        };
        let children: Vec<Canonical> = Canonical::ALL
            .iter()
            .copied()
            .filter(|c| c.parent() == Some(j))
            .collect();
        let w = if let Some(branch) = BRANCHES.iter().find(|b| b.0 == j) {
            branch_frame(p, *branch)
        } else if let [child] = children.as_slice() {
            let from = normalize(apply(&parent, rest[child.index()]));
            let to = normalize(sub(p[child.index()], p[j.index()]));
            match (from, to) {
                (Some(a), Some(b)) => mul(&swing(a, b), &parent),
                _ => parent,
            }
        } else {
            parent
        };
        world[j.index()] = w;
        let local = mul(&transpose(&parent), &w);
        row.extend_from_slice(&euler_zxy(&local));
    }
    row
}

/// Decomposes `R = Rz(z) · Rx(x) · Ry(y)` into `[z, x, y]` degrees.
fn euler_zxy(r: &Mat3) -> [f64; 3] {
    let sx = r[2][1].clamp(-1.0, 1.0);
    let x = sx.asin();
    let (z, y) = if sx.abs() < 1.0 - 1e-10 {
        ((-r[0][1]).atan2(r[1][1]), (-r[2][0]).atan2(r[2][2]))
    } else {
        // Gimbal lock: only z ± y is defined; put it all in z.
        (r[1][0].atan2(r[0][0]), 0.0)
    };
    [z.to_degrees(), x.to_degrees(), y.to_degrees()]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn zxy(z: f64, x: f64, y: f64) -> Mat3 {
        let (sz, cz) = z.to_radians().sin_cos();
        let (sx, cx) = x.to_radians().sin_cos();
        let (sy, cy) = y.to_radians().sin_cos();
        let rz = [[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]];
        let rx = [[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]];
        let ry = [[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]];
        mul(&mul(&rz, &rx), &ry)
    }

    fn mapping(sources: Vec<Source>) -> Mapping {
        use crate::skeleton::{JointSource, SideBasis, Sides, UnitKind, Units, UpAxis};
        Mapping {
            joints: Canonical::ALL
                .iter()
                .zip(sources)
                .map(|(&joint, source)| JointSource { joint, source })
                .collect(),
            units: Units {
                kind: UnitKind::Centimetre,
                scale_to_cm: 1.0,
            },
            up: UpAxis::Y,
            rotation: UpAxis::Y.to_y_up(),
            sides: Sides {
                legs: SideBasis::Names,
                arms: SideBasis::Names,
            },
            mirrored: false,
            stature_cm: 170.0,
            floor_cm: 0.0,
            root: 0,
            unused: Vec::new(),
        }
    }

    #[test]
    fn joint_names_follow_the_rig_where_it_maps_one_to_one() {
        use crate::skeleton::Derivation;
        let joint = |index: usize, name: &str| Source::Joint {
            index,
            name: name.to_owned(),
        };
        let mut sources: Vec<Source> = (0..JOINT_COUNT)
            .map(|k| joint(k, &format!("J{k}")))
            .collect();
        use Canonical::*;
        // A derived spine whose canonical name the rig gives to its chest.
        sources[Spine.index()] = Source::Derived(Derivation::Between {
            from: Pelvis,
            to: Neck,
            t: 0.5,
        });
        sources[Chest.index()] = joint(2, "spine");
        // Neck and head read from one joint.
        sources[Head.index()] = joint(Neck.index(), "J3");
        // A toe on the ankle's End Site.
        sources[LeftToe.index()] = Source::EndSite {
            index: LeftAnkle.index(),
            name: "J15".into(),
            fraction: 0.7,
        };
        // Not a BVH token, and a name the file repeats on two joints.
        sources[LeftHip.index()] = joint(LeftHip.index(), "Left Hip");
        sources[RightHip.index()] = joint(RightHip.index(), "J1");
        sources[RightKnee.index()] = joint(RightKnee.index(), "J1");
        let names = JointNames::from_mapping(&mapping(sources));
        assert_eq!(names.get(Pelvis), "J0");
        assert_eq!(names.get(Chest), "spine");
        assert_eq!(names.get(Spine), "spine_2");
        assert_eq!(names.get(Neck), "neck");
        assert_eq!(names.get(Head), "head");
        assert_eq!(names.get(LeftAnkle), "J15");
        assert_eq!(names.get(LeftToe), "left_toe");
        assert_eq!(names.get(LeftHip), "left_hip");
        assert_eq!(names.get(RightHip), "J1");
        assert_eq!(names.get(RightKnee), "right_knee");
        assert_eq!(names.get(RightToe), "J20");
        // Whatever the rig, the names are valid and unique: `new` takes them.
        assert_eq!(JointNames::new(names.as_slice().to_vec()), Ok(names));
    }

    #[test]
    fn joint_names_must_be_unique_tokens() {
        let canonical = JointNames::canonical();
        let mut names = canonical.as_slice().to_vec();
        assert!(JointNames::new(names[1..].to_vec()).is_err());
        names[3] = "has space".into();
        assert!(JointNames::new(names.clone()).unwrap_err().contains("neck"));
        names[3] = "pelvis".into();
        assert!(JointNames::new(names.clone())
            .unwrap_err()
            .contains("twice"));
        names[3] = "{".into();
        assert!(JointNames::new(names).is_err());
        assert_eq!(
            JointNames::new(canonical.as_slice().to_vec()).unwrap(),
            canonical
        );
    }

    #[test]
    fn euler_round_trip() {
        for (z, x, y) in [
            (10.0, 20.0, 30.0),
            (-170.0, 80.0, 95.0),
            (45.0, -89.0, -120.0),
        ] {
            let m = zxy(z, x, y);
            let [a, b, c] = euler_zxy(&m);
            let back = zxy(a, b, c);
            for r in 0..3 {
                for col in 0..3 {
                    assert!((m[r][col] - back[r][col]).abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn swing_maps_a_onto_b() {
        let a = normalize([1.0, 2.0, -0.5]).unwrap();
        for b in [[0.0, -1.0, 0.0], [-a[0], -a[1], -a[2]], a] {
            let m = swing(a, b);
            let got = apply(&m, a);
            assert!(dist(got, b) < 1e-9, "{got:?} vs {b:?}");
        }
    }
}
