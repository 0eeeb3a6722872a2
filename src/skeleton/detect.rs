//! Finding the body in a rig: limb ends, legs / arms / head, chain roles, up axis, sides, units.
//!
//! Steps (all on joint positions from forward kinematics at up to [`MAX_SAMPLES`] frames, so a
//! rest pose that is not a T-pose, or position channels replacing OFFSETs, do not matter):
//! 1. Bone lengths are medians over the sample frames; limb ends are the joints without children
//!    (once subtrees of finger, twist-bone, IK, face or end-effector names are cut off), reaching
//!    out to their End Site.
//! 2. Up to `CANDIDATES` limb ends are picked by farthest-point sampling in the tree metric
//!    (path length along bones): feet, hands and head are far apart along the tree, while
//!    fingertips, twist bones, eyes or heels lie close to one of them.
//! 3. Five of those are labelled (two feet, two hands, head), trying every labelling: topology
//!    rules most out — the two legs must branch apart from each other and from the branch carrying
//!    arms and head, at the pelvis; the arms must branch apart on the way to the head — then the
//!    names along each path (leg / arm / head words), proportions (the head chain is shorter than
//!    either arm; pairs have similar lengths) and spread (the closest two of the five ends are
//!    far apart, which rejects a twist bone or finger for the head) decide.
//! 4. Each chain gets its roles by `chain::assign` (names plus proportions): the legs
//!    first, with a rough height from the leg path length; then arms and spine with the stature
//!    from the legs (step 6). The chest must be at or below where the arms branch and scores for
//!    being there, the head above it; a wrist scores for being where the fingers fan out.
//! 5. Up is the file axis closest to the mean feet→head direction. Facing is the mean ankle→toe
//!    direction (knee bend direction without toes); left is `up × facing`. Sides come from the
//!    names when both members of a pair carry opposite side markers, else from geometry. When
//!    names and geometry disagree, the file is left-handed and is mirrored.
//! 6. Stature is estimated from thigh + shank ≈ 0.491 of body height (Winter's segment table);
//!    the unit is the candidate (mm, cm, inch, CMU unit, m) putting it closest to 170 cm within
//!    100–230 cm, else the body is scaled to 170 cm.
//! 7. The floor is the 5th percentile over frames of the lowest foot joint; it is moved to y = 0.

use super::chain::{self, median_distance, Point, Role, COINCIDENT_SHARE};
use super::error::SkeletonError;
use super::mapping::{
    Derivation, JointSource, Mapping, SideBasis, Sides, Source, UnitKind, Units, UpAxis,
    TOE_FRACTION,
};
use super::names::{normalize, Name, Part, Side};
use super::{Canonical, JOINT_COUNT};
use crate::bvh::{end_site_world, Bvh, Positions};

/// Most frames used for the rig analysis (evenly spread over the clip).
pub const MAX_SAMPLES: usize = 120;
/// Body height the body is scaled to when no unit fits.
pub const DEFAULT_STATURE_CM: f64 = 170.0;
/// Thigh + shank as a share of stature (Winter, Biomechanics and Motor Control of Human Movement).
const LEG_SHARE: f64 = 0.491;
/// Leg path from the pelvis to the limb end as a rough share of stature (for proportions only).
const LEG_PATH_SHARE: f64 = 0.62;
/// Limb ends considered for feet, hands and head (the farthest apart, picked in turn).
const CANDIDATES: usize = 8;
/// Each foot must point away from the head, seen from the pelvis: mean cosine below `−LEGS_AWAY`.
const LEGS_AWAY: f64 = 0.3;
/// Labellings tried, best first, until every chain can be solved.
const LABELLINGS_TRIED: usize = 6;
/// Weight of the spread (closest / farthest distance among the five labelled ends).
const SPREAD_WEIGHT: f64 = 4.0;
/// Score for a wrist at the joint where the fingers fan out.
const HAND_FAN: f64 = 1.5;
/// Unit candidates: kind and centimetres per file unit.
const UNITS: [(UnitKind, f64); 5] = [
    (UnitKind::Centimetre, 1.0),
    (UnitKind::Millimetre, 0.1),
    (UnitKind::Inch, 2.54),
    (UnitKind::CmuUnit, 2.54 / 0.45),
    (UnitKind::Metre, 100.0),
];
/// Stature range (cm) a unit must give to fit.
const STATURE_RANGE: (f64, f64) = (100.0, 230.0);

/// The file's own floor (y = 0) is kept when the lowest foot joint rests this far (shares of
/// stature) from it: a foot joint sits a few centimetres above the sole.
const FLOOR_KEPT: (f64, f64) = (-0.01, 0.06);

/// Nominal place of the spine-chain joints between pelvis (0) and head (1), for derived ones.
const SPINE_SHARES: [(Canonical, f64); 5] = [
    (Canonical::Pelvis, 0.0),
    (Canonical::Spine, 0.25),
    (Canonical::Chest, 0.55),
    (Canonical::Neck, 0.85),
    (Canonical::Head, 1.0),
];

/// A chain point: a joint, or the toe point on the way to a joint's End Site.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Pt {
    Joint(usize),
    End(usize),
}

/// The rig with its sampled geometry.
struct Rig<'a> {
    bvh: &'a Bvh,
    positions: &'a Positions,
    samples: Vec<usize>,
    names: Vec<Name>,
    children: Vec<Vec<usize>>,
    level: Vec<usize>,
    /// End Site length (0 without one).
    tip: Vec<f64>,
    /// Path length from the root.
    depth: Vec<f64>,
    root: usize,
    in_tree: Vec<bool>,
}

impl<'a> Rig<'a> {
    fn new(bvh: &'a Bvh, positions: &'a Positions) -> Result<Rig<'a>, SkeletonError> {
        let n = bvh.joints.len();
        if n == 0 {
            return Err(SkeletonError::Empty);
        }
        let frames = positions.frames;
        let count = frames.min(MAX_SAMPLES);
        let samples: Vec<usize> = (0..count)
            .map(|k| {
                if count > 1 {
                    k * (frames - 1) / (count - 1)
                } else {
                    0
                }
            })
            .collect();
        let names = bvh.joints.iter().map(|j| normalize(&j.name)).collect();
        let mut children = vec![Vec::new(); n];
        let mut level = vec![0; n];
        for (j, joint) in bvh.joints.iter().enumerate() {
            if let Some(p) = joint.parent {
                children[p].push(j);
                level[j] = level[p] + 1;
            }
        }
        // Several ROOTs: the body is the tree with the most joints (others are props).
        let mut size = vec![1usize; n];
        for j in (0..n).rev() {
            if let Some(p) = bvh.joints[j].parent {
                size[p] += size[j];
            }
        }
        let root = (0..n)
            .filter(|&j| bvh.joints[j].parent.is_none())
            .max_by_key(|&j| (size[j], std::cmp::Reverse(j)))
            .unwrap_or(0);
        let mut in_tree = vec![false; n];
        in_tree[root] = true;
        let mut depth = vec![0.0; n];
        let mut tip = vec![0.0; n];
        for j in 0..n {
            let joint = &bvh.joints[j];
            if let Some(p) = joint.parent {
                in_tree[j] = in_tree[p];
                let a: Vec<[f64; 3]> = samples.iter().map(|&f| positions.at(f, j)).collect();
                let b: Vec<[f64; 3]> = samples.iter().map(|&f| positions.at(f, p)).collect();
                depth[j] = depth[p] + median_distance(&a, &b);
            }
            if let Some(e) = joint.end_site {
                tip[j] = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
            }
        }
        Ok(Rig {
            bvh,
            positions,
            samples,
            names,
            children,
            level,
            tip,
            depth,
            root,
            in_tree,
        })
    }

    fn name(&self, j: usize) -> &str {
        &self.bvh.joints[j].name
    }

    fn lca(&self, mut a: usize, mut b: usize) -> usize {
        while self.level[a] > self.level[b] {
            a = self.bvh.joints[a].parent.unwrap_or(a);
        }
        while self.level[b] > self.level[a] {
            b = self.bvh.joints[b].parent.unwrap_or(b);
        }
        while a != b {
            match (self.bvh.joints[a].parent, self.bvh.joints[b].parent) {
                (Some(pa), Some(pb)) => {
                    a = pa;
                    b = pb;
                }
                _ => break,
            }
        }
        a
    }

    /// Path length from the root out to the limb end of `j` (its End Site included).
    fn reach(&self, j: usize) -> f64 {
        self.depth[j] + self.tip[j]
    }

    fn leaf_distance(&self, a: usize, b: usize) -> f64 {
        self.reach(a) + self.reach(b) - 2.0 * self.depth[self.lca(a, b)]
    }

    /// Joints strictly below `top` down to and including `bottom` (top first).
    fn path(&self, top: usize, bottom: usize) -> Vec<usize> {
        let mut out = Vec::new();
        let mut at = bottom;
        while at != top {
            out.push(at);
            match self.bvh.joints[at].parent {
                Some(p) => at = p,
                None => break,
            }
        }
        out.reverse();
        out
    }

    fn track(&self, p: Pt) -> Vec<[f64; 3]> {
        self.samples
            .iter()
            .map(|&f| match p {
                Pt::Joint(j) => self.positions.at(f, j),
                Pt::End(j) => {
                    let at = self.positions.at(f, j);
                    match end_site_world(self.bvh, j, self.bvh.frame(f)) {
                        Some(e) => super::mapping::lerp(at, e, TOE_FRACTION),
                        None => at,
                    }
                }
            })
            .collect()
    }

    /// Mean over sample frames of the cosine between `from → a` and `from → b`.
    fn mean_cosine(&self, from: usize, a: usize, b: usize) -> f64 {
        let mut sum = 0.0;
        for &f in &self.samples {
            let o = self.positions.at(f, from);
            let u = sub(self.positions.at(f, a), o);
            let v = sub(self.positions.at(f, b), o);
            let n = (dot(u, u) * dot(v, v)).sqrt();
            if n > 0.0 {
                sum += dot(u, v) / n;
            }
        }
        sum / self.samples.len().max(1) as f64
    }

    /// Returns the side most names along `path` carry (`None` on a tie or without markers).
    fn named_side(&self, path: &[usize]) -> Option<Side> {
        let (mut l, mut r) = (0, 0);
        for &j in path {
            match self.names[j].side {
                Some(Side::Left) => l += 1,
                Some(Side::Right) => r += 1,
                None => {}
            }
        }
        match l.cmp(&r) {
            std::cmp::Ordering::Greater => Some(Side::Left),
            std::cmp::Ordering::Less => Some(Side::Right),
            std::cmp::Ordering::Equal => None,
        }
    }

    /// Sum of name evidence along `path` for a limb family (leg, arm or head), minus evidence
    /// for the other two.
    fn family_score(&self, path: &[usize], family: fn(Part) -> bool) -> f64 {
        path.iter()
            .filter_map(|&j| self.names[j].best_part())
            .map(|(p, s)| {
                if family(p) {
                    s
                } else if p.is_leg() || p.is_arm() || p.is_head() {
                    -s
                } else {
                    0.0
                }
            })
            .sum()
    }
}

/// The five labelled limb ends.
struct Ends {
    feet: [usize; 2],
    hands: [usize; 2],
    head: usize,
    /// Where the two legs meet (the legs' base).
    legs_base: usize,
    /// The canonical pelvis: `legs_base`, or a pelvis-named ancestor close above it (3ds Max
    /// Biped hangs the thighs from the first spine joint).
    pelvis: usize,
}

/// Returns the joints without children, once subtrees made only of finger, twist-bone, IK,
/// face or end-effector names are cut off (unless fewer than five ends would remain).
fn limb_ends(rig: &Rig<'_>) -> Vec<usize> {
    let n = rig.bvh.joints.len();
    let mut cut = vec![false; n];
    for j in (0..n).rev() {
        cut[j] = rig.names[j].skip && rig.children[j].iter().all(|&c| cut[c]);
    }
    let ends = |cut: &[bool]| -> Vec<usize> {
        (0..n)
            .filter(|&j| {
                rig.in_tree[j]
                    && j != rig.root
                    && !cut[j]
                    && rig.children[j].iter().all(|&c| cut[c])
            })
            .collect()
    };
    let pruned = ends(&cut);
    if pruned.len() >= 5 {
        pruned
    } else {
        ends(&vec![false; n])
    }
}

/// Picks up to [`CANDIDATES`] far-apart limb ends, farthest-point first (step 2 of the module docs).
fn pick_ends(rig: &Rig<'_>) -> Result<Vec<usize>, SkeletonError> {
    let leaves = limb_ends(rig);
    if leaves.len() < 5 {
        return Err(SkeletonError::TooFewLimbEnds {
            root: rig.name(rig.root).to_owned(),
            found: leaves.iter().map(|&j| rig.name(j).to_owned()).collect(),
        });
    }
    let farthest = |from: &[usize]| -> (usize, f64) {
        leaves
            .iter()
            .filter(|l| !from.contains(l))
            .map(|&l| {
                let d = from
                    .iter()
                    .map(|&s| rig.leaf_distance(l, s))
                    .fold(f64::INFINITY, f64::min);
                (l, d)
            })
            .fold((leaves[0], f64::NEG_INFINITY), |b, c| {
                if c.1 > b.1 {
                    c
                } else {
                    b
                }
            })
    };
    let (first, _) = farthest(&[leaves[0]]);
    let mut picked = vec![first];
    while picked.len() < CANDIDATES.min(leaves.len()) {
        let (next, d) = farthest(&picked);
        if picked.len() == 1 && d <= 0.0 {
            return Err(SkeletonError::Degenerate {
                root: rig.name(rig.root).to_owned(),
            });
        }
        picked.push(next);
    }
    Ok(picked)
}

/// Scores one labelling of five limb ends (step 3 of the module docs); `None` when the topology
/// rules it out.
fn label_score(rig: &Rig<'_>, feet: [usize; 2], hands: [usize; 2], head: usize) -> Option<f64> {
    let [fa, fb] = feet;
    let [ha, hb] = hands;
    let pelvis = rig.lca(fa, fb);
    let apart = [ha, hb, head]
        .iter()
        .all(|&x| rig.lca(fa, x) == pelvis && rig.lca(fb, x) == pelvis);
    // The arms branch apart on the way to the head, not inside one arm.
    let hands_meet = rig.lca(ha, hb);
    if !apart || rig.lca(hands_meet, head) != hands_meet {
        return None;
    }
    // Legs point away from the head, whatever the up axis or pose.
    if feet
        .iter()
        .any(|&f| rig.mean_cosine(pelvis, f, head) > -LEGS_AWAY)
    {
        return None;
    }
    let arm_base_a = rig.lca(ha, head);
    let arm_base_b = rig.lca(hb, head);
    let head_base = if rig.level[arm_base_a] >= rig.level[arm_base_b] {
        arm_base_a
    } else {
        arm_base_b
    };
    let len = |end: usize, base: usize| rig.reach(end) - rig.depth[base];
    let (arm_a, arm_b) = (len(ha, arm_base_a), len(hb, arm_base_b));
    let head_len = len(head, head_base);
    let (leg_a, leg_b) = (len(fa, pelvis), len(fb, pelvis));
    let similar = |x: f64, y: f64| -((x + 1e-9) / (y + 1e-9)).ln().abs();
    let mut score = if head_len < arm_a.min(arm_b) {
        2.0
    } else {
        -2.0
    };
    score += similar(arm_a, arm_b) + similar(leg_a, leg_b);
    // Feet, hands and head are the body's far ends: the closest two of them are still far apart.
    let five = [fa, fb, ha, hb, head];
    let (mut near, mut far) = (f64::INFINITY, 0.0f64);
    for (i, &x) in five.iter().enumerate() {
        for &y in &five[i + 1..] {
            let d = rig.leaf_distance(x, y);
            near = near.min(d);
            far = far.max(d);
        }
    }
    if far > 0.0 {
        score += SPREAD_WEIGHT * near / far;
    }
    score += rig.family_score(&rig.path(pelvis, fa), Part::is_leg)
        + rig.family_score(&rig.path(pelvis, fb), Part::is_leg)
        + rig.family_score(&rig.path(arm_base_a, ha), Part::is_arm)
        + rig.family_score(&rig.path(arm_base_b, hb), Part::is_arm)
        + rig.family_score(&rig.path(head_base, head), Part::is_head);
    Some(score)
}

/// Labels five of the candidate limb ends as feet, hands and head (step 3 of the module docs).
fn label_ends(rig: &Rig<'_>, ends: &[usize]) -> Result<Vec<Ends>, SkeletonError> {
    let k = ends.len();
    let mut found: Vec<(f64, Ends)> = Vec::new();
    for h in 0..k {
        for a in 0..k {
            for b in (a + 1)..k {
                for c in 0..k {
                    for d in (c + 1)..k {
                        let distinct = [a, b, c, d].iter().all(|&x| x != h)
                            && ![c, d].iter().any(|&x| x == a || x == b);
                        if !distinct {
                            continue;
                        }
                        let feet = [ends[a], ends[b]];
                        let hands = [ends[c], ends[d]];
                        let Some(score) = label_score(rig, feet, hands, ends[h]) else {
                            continue;
                        };
                        let pelvis = rig.lca(feet[0], feet[1]);
                        found.push((
                            score,
                            Ends {
                                feet,
                                hands,
                                head: ends[h],
                                legs_base: pelvis,
                                pelvis,
                            },
                        ));
                    }
                }
            }
        }
    }
    if found.is_empty() {
        return Err(SkeletonError::NoLegs {
            root: rig.name(rig.root).to_owned(),
            ends: ends.iter().map(|&j| rig.name(j).to_owned()).collect(),
        });
    }
    // Stable: among equal scores the first enumerated stays first.
    found.sort_by(|x, y| y.0.total_cmp(&x.0));
    Ok(found
        .into_iter()
        .take(LABELLINGS_TRIED)
        .map(|(_, e)| e)
        .collect())
}

/// Returns a pelvis-named ancestor of `legs_base` within 0.1 of body height, else `legs_base`.
fn pelvis_above(rig: &Rig<'_>, legs_base: usize, height: f64) -> usize {
    if rig.names[legs_base].score(Part::Pelvis) > 0.0 {
        return legs_base;
    }
    let mut at = legs_base;
    while let Some(p) = rig.bvh.joints[at].parent {
        if rig.depth[legs_base] - rig.depth[p] > 0.1 * height {
            break;
        }
        if rig.names[p].score(Part::Pelvis) >= super::names::STRONG {
            return p;
        }
        at = p;
    }
    legs_base
}

/// Chain points for `joints`, plus the toe point of the last joint's End Site when `end_site`.
fn points<'r>(rig: &'r Rig<'_>, joints: &[usize], end_site: bool) -> (Vec<Pt>, Vec<Point<'r>>) {
    let mut pts: Vec<Pt> = joints.iter().map(|&j| Pt::Joint(j)).collect();
    if end_site {
        if let Some(&last) = joints.last() {
            if rig.tip[last] > 0.0 {
                pts.push(Pt::End(last));
            }
        }
    }
    let cand = pts
        .iter()
        .map(|&p| Point {
            positions: rig.track(p),
            name: match p {
                Pt::Joint(j) => Some(&rig.names[j]),
                Pt::End(_) => None,
            },
        })
        .collect();
    (pts, cand)
}

fn role(part: Part, expected: f64, sigma: f64, optional: bool) -> Role {
    Role {
        part,
        expected,
        sigma,
        optional,
    }
}

/// One chain to solve.
struct Spec<'s> {
    /// Name for messages (`first leg`).
    label: &'s str,
    /// Joint the chain hangs from.
    base: usize,
    /// Joints of the chain, base side first.
    joints: &'s [usize],
    /// Whether the last joint's End Site is a candidate point.
    end_site: bool,
    /// Roles to fill, in order.
    roles: &'s [Role],
    /// What the chain must hold, for messages.
    needs: &'s str,
}

/// Assigns roles along one chain; returns the chosen point per role.
fn solve(
    rig: &Rig<'_>,
    spec: &Spec<'_>,
    height: f64,
    extra: impl Fn(usize, Pt) -> Option<f64>,
) -> Result<Vec<Option<Pt>>, SkeletonError> {
    let (pts, cands) = points(rig, spec.joints, spec.end_site);
    let base_track = rig.track(Pt::Joint(spec.base));
    let found = chain::assign(&base_track, &cands, spec.roles, height, |r, i| {
        extra(r, pts[i])
    });
    match found {
        Some((idx, _)) => Ok(idx.into_iter().map(|o| o.map(|i| pts[i])).collect()),
        None => Err(SkeletonError::ChainTooShort {
            chain: spec.label.to_owned(),
            base: rig.name(spec.base).to_owned(),
            joints: spec
                .joints
                .iter()
                .map(|&j| rig.name(j).to_owned())
                .collect(),
            needs: spec.needs.to_owned(),
        }),
    }
}

/// A chain's result: points for its roles.
struct Limb {
    points: Vec<Option<Pt>>,
    path: Vec<usize>,
}

fn solve_leg(
    rig: &Rig<'_>,
    pelvis: usize,
    foot: usize,
    height: f64,
    label: &str,
) -> Result<Limb, SkeletonError> {
    let path = rig.path(pelvis, foot);
    let roles = [
        role(Part::Thigh, 0.06, 0.7, false),
        role(Part::Shin, 0.245, 0.35, false),
        role(Part::Foot, 0.246, 0.35, false),
        role(Part::Toe, 0.08, 0.6, true),
    ];
    let spec = Spec {
        label,
        base: pelvis,
        joints: &path,
        end_site: true,
        roles: &roles,
        needs: "a hip, knee and ankle",
    };
    let points = solve(rig, &spec, height, |r, p| match p {
        Pt::End(_) if r != 3 => None,
        _ => Some(0.0),
    })?;
    Ok(Limb { points, path })
}

fn solve_arm(
    rig: &Rig<'_>,
    base: usize,
    hand: usize,
    height: f64,
    label: &str,
) -> Result<Limb, SkeletonError> {
    let path = rig.path(base, hand);
    let roles = [
        role(Part::Collar, 0.07, 0.8, true),
        role(Part::UpperArm, 0.1, 0.8, false),
        role(Part::ForeArm, 0.186, 0.35, false),
        role(Part::Hand, 0.146, 0.35, false),
    ];
    let spec = Spec {
        label,
        base,
        joints: &path,
        end_site: false,
        roles: &roles,
        needs: "a shoulder, elbow and wrist",
    };
    // The wrist is where the fingers fan out (or a joint on top of it), when they do.
    let fan = path
        .iter()
        .skip(1)
        .copied()
        .find(|&j| rig.children[j].len() >= 2);
    let near_fan: Vec<bool> = path
        .iter()
        .enumerate()
        .map(|(i, &j)| {
            fan.is_some_and(|f| {
                path.iter().position(|&k| k == f).is_some_and(|fi| i <= fi)
                    && median_distance(&rig.track(Pt::Joint(j)), &rig.track(Pt::Joint(f)))
                        < COINCIDENT_SHARE * height
            })
        })
        .collect();
    let points = solve(rig, &spec, height, |r, p| match p {
        Pt::Joint(j) if r == 3 => {
            let i = path.iter().position(|&k| k == j)?;
            Some(if near_fan[i] { HAND_FAN } else { 0.0 })
        }
        _ => Some(0.0),
    })?;
    Ok(Limb { points, path })
}

fn solve_spine(rig: &Rig<'_>, ends: &Ends, height: f64) -> Result<Limb, SkeletonError> {
    let path = rig.path(ends.pelvis, ends.head);
    let branches = [
        rig.lca(ends.hands[0], ends.head),
        rig.lca(ends.hands[1], ends.head),
    ];
    let index_of = |j: usize| path.iter().position(|&k| k == j);
    let highest_branch = branches.iter().filter_map(|&b| index_of(b)).max();
    let roles = [
        role(Part::Spine, 0.07, 0.6, true),
        role(Part::Chest, 0.11, 0.6, true),
        role(Part::Neck, 0.1, 0.6, true),
        role(Part::Head, 0.05, 0.6, false),
    ];
    let spec = Spec {
        label: "spine and head",
        base: ends.pelvis,
        joints: &path,
        end_site: false,
        roles: &roles,
        needs: "a head above the arms",
    };
    let points = solve(rig, &spec, height, |r, p| {
        let Pt::Joint(j) = p else {
            return None;
        };
        let i = index_of(j)?;
        match (r, highest_branch) {
            // The chest is at or below where the arms branch, the head above it.
            (1, Some(b)) if i > b => None,
            (1, _) if branches.contains(&j) => Some(2.0),
            (3, Some(b)) if i <= b => None,
            _ => Some(0.0),
        }
    })?;
    Ok(Limb { points, path })
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn rotate(r: &[[f64; 3]; 3], p: [f64; 3]) -> [f64; 3] {
    [dot(r[0], p), dot(r[1], p), dot(r[2], p)]
}

/// Mean over samples of `f(sample)`.
fn mean_vec(n: usize, f: impl Fn(usize) -> [f64; 3]) -> [f64; 3] {
    let mut s = [0.0; 3];
    for k in 0..n {
        let v = f(k);
        s = [s[0] + v[0], s[1] + v[1], s[2] + v[2]];
    }
    let d = n.max(1) as f64;
    [s[0] / d, s[1] / d, s[2] / d]
}

fn up_axis(v: [f64; 3]) -> UpAxis {
    let k = (0..3)
        .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
        .unwrap_or(1);
    match (k, v[k] >= 0.0) {
        (0, true) => UpAxis::X,
        (0, false) => UpAxis::NegX,
        (2, true) => UpAxis::Z,
        (2, false) => UpAxis::NegZ,
        (_, true) => UpAxis::Y,
        (_, false) => UpAxis::NegY,
    }
}

/// Picks the unit from a stature in file units (step 6 of the module docs).
fn units_for(stature: f64) -> Units {
    let fits = UNITS
        .iter()
        .filter(|(_, s)| {
            let h = stature * s;
            h >= STATURE_RANGE.0 && h <= STATURE_RANGE.1
        })
        .min_by(|a, b| {
            let da = (stature * a.1 / DEFAULT_STATURE_CM).ln().abs();
            let db = (stature * b.1 / DEFAULT_STATURE_CM).ln().abs();
            da.total_cmp(&db)
        });
    match fits {
        Some(&(kind, scale_to_cm)) => Units { kind, scale_to_cm },
        None => Units {
            kind: UnitKind::ScaledToHeight,
            scale_to_cm: if stature > 0.0 {
                DEFAULT_STATURE_CM / stature
            } else {
                1.0
            },
        },
    }
}

fn source_of(rig: &Rig<'_>, p: Pt) -> Source {
    match p {
        Pt::Joint(j) => Source::Joint {
            index: j,
            name: rig.name(j).to_owned(),
        },
        Pt::End(j) => Source::EndSite {
            index: j,
            name: rig.name(j).to_owned(),
            fraction: TOE_FRACTION,
        },
    }
}

/// Maps a rig whose forward kinematics are `positions` (at least one frame).
pub(crate) fn map_positions(bvh: &Bvh, positions: &Positions) -> Result<Mapping, SkeletonError> {
    let rig = Rig::new(bvh, positions)?;
    let picked = pick_ends(&rig)?;
    let mut first_error = None;
    for ends in label_ends(&rig, &picked)? {
        match map_labelled(&rig, ends) {
            Ok(m) => return Ok(m),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    Err(first_error.unwrap_or(SkeletonError::Degenerate {
        root: rig.name(rig.root).to_owned(),
    }))
}

/// Maps the rig given a labelling of its limb ends.
fn map_labelled(rig: &Rig<'_>, mut ends: Ends) -> Result<Mapping, SkeletonError> {
    use Canonical::*;
    let (bvh, positions) = (rig.bvh, rig.positions);
    let leg_path = |f: usize| rig.reach(f) - rig.depth[ends.legs_base];
    let height0 = 0.5 * (leg_path(ends.feet[0]) + leg_path(ends.feet[1])) / LEG_PATH_SHARE;
    if height0 <= 0.0 {
        return Err(SkeletonError::Degenerate {
            root: rig.name(rig.root).to_owned(),
        });
    }
    ends.pelvis = pelvis_above(rig, ends.legs_base, height0);
    let legs = [
        solve_leg(rig, ends.legs_base, ends.feet[0], height0, "first leg")?,
        solve_leg(rig, ends.legs_base, ends.feet[1], height0, "second leg")?,
    ];
    let n = rig.samples.len();
    let at = |p: Pt, k: usize| -> [f64; 3] {
        match p {
            Pt::Joint(j) => positions.at(rig.samples[k], j),
            Pt::End(j) => {
                let f = rig.samples[k];
                let base = positions.at(f, j);
                end_site_world(bvh, j, bvh.frame(f))
                    .map_or(base, |e| super::mapping::lerp(base, e, TOE_FRACTION))
            }
        }
    };
    let req = |l: &Limb, r: usize| l.points[r].unwrap_or(Pt::Joint(ends.pelvis));
    // Stature from thigh + shank.
    let seg = |a: Pt, b: Pt| {
        let ta: Vec<[f64; 3]> = (0..n).map(|k| at(a, k)).collect();
        let tb: Vec<[f64; 3]> = (0..n).map(|k| at(b, k)).collect();
        median_distance(&ta, &tb)
    };
    let leg_len: f64 = legs
        .iter()
        .map(|l| seg(req(l, 0), req(l, 1)) + seg(req(l, 1), req(l, 2)))
        .sum::<f64>()
        / 2.0;
    let stature = leg_len / LEG_SHARE;
    if stature <= COINCIDENT_SHARE * height0 {
        return Err(SkeletonError::Degenerate {
            root: rig.name(rig.root).to_owned(),
        });
    }
    // Arms and spine are solved with the proportions of the stature found from the legs.
    let arm_base = |h: usize| rig.lca(h, ends.head);
    let arms = [
        solve_arm(
            rig,
            arm_base(ends.hands[0]),
            ends.hands[0],
            stature,
            "first arm",
        )?,
        solve_arm(
            rig,
            arm_base(ends.hands[1]),
            ends.hands[1],
            stature,
            "second arm",
        )?,
    ];
    let spine = solve_spine(rig, &ends, stature)?;
    // Up: mean feet → head direction.
    let head = req(&spine, 3);
    let up_vec = mean_vec(n, |k| {
        let a = at(req(&legs[0], 2), k);
        let b = at(req(&legs[1], 2), k);
        sub(at(head, k), super::mapping::lerp(a, b, 0.5))
    });
    let up = up_axis(up_vec);
    let rot = up.to_y_up();
    // Facing: ankle → toe, else the knees' bend direction.
    let toes_real = legs.iter().all(|l| l.points[3].is_some());
    let facing = |k: usize| -> [f64; 3] {
        let mut s = [0.0; 3];
        if toes_real {
            // The lower foot: in stance it is flat and points forward (a swinging foot may not).
            let height = |l: &Limb| rotate(&rot, at(req(l, 2), k))[1];
            let l = if height(&legs[0]) <= height(&legs[1]) {
                &legs[0]
            } else {
                &legs[1]
            };
            s = rotate(&rot, sub(at(req(l, 3), k), at(req(l, 2), k)));
        } else {
            for l in &legs {
                let mid = super::mapping::lerp(at(req(l, 0), k), at(req(l, 2), k), 0.5);
                let d = rotate(&rot, sub(at(req(l, 1), k), mid));
                s = [s[0] + d[0], 0.0, s[2] + d[2]];
            }
        }
        s[1] = 0.0;
        let len = (s[0] * s[0] + s[2] * s[2]).sqrt();
        if len > 0.0 {
            [s[0] / len, 0.0, s[2] / len]
        } else {
            s
        }
    };
    // Per frame, so that turning during the clip does not average the facing away.
    let lateral = |a: Pt, b: Pt| -> f64 {
        mean_vec(n, |k| {
            let f = facing(k);
            let left = [f[2], 0.0, -f[0]];
            let d = rotate(&rot, sub(at(a, k), at(b, k)));
            [dot(d, left), 0.0, 0.0]
        })[0]
    };
    let geo_leg = lateral(req(&legs[0], 0), req(&legs[1], 0));
    let geo_arm = lateral(req(&arms[0], 1), req(&arms[1], 1));
    let named = |pair: &[Limb; 2]| -> Option<Side> {
        let a = rig.named_side(&pair[0].path)?;
        let b = rig.named_side(&pair[1].path)?;
        (a != b).then_some(a)
    };
    let (leg_names, arm_names) = (named(&legs), named(&arms));
    // Each named pair votes on whether the geometry agrees (first member left ⇔ lateral > 0).
    let eps = 1e-3 * height0;
    let mut vote = 0.0;
    for (side, g) in [(leg_names, geo_leg), (arm_names, geo_arm)] {
        if let Some(s) = side {
            if g.abs() > eps {
                let agrees = (s == Side::Left) == (g > 0.0);
                vote += if agrees { 1.0 } else { -1.0 };
            }
        }
    }
    let mirrored = vote < 0.0;
    let first_is_left = |named: Option<Side>, g: f64| match named {
        Some(s) => s == Side::Left,
        None => (g >= 0.0) != mirrored,
    };
    let basis = |named: Option<Side>| {
        if named.is_some() {
            SideBasis::Names
        } else {
            SideBasis::Geometry
        }
    };
    let sides = Sides {
        legs: basis(leg_names),
        arms: basis(arm_names),
    };
    let (left_leg, right_leg) = if first_is_left(leg_names, geo_leg) {
        (&legs[0], &legs[1])
    } else {
        (&legs[1], &legs[0])
    };
    let (left_arm, right_arm) = if first_is_left(arm_names, geo_arm) {
        (&arms[0], &arms[1])
    } else {
        (&arms[1], &arms[0])
    };
    let units = units_for(stature);
    let stature_cm = stature * units.scale_to_cm;
    let mut sources: Vec<Option<Source>> = vec![None; JOINT_COUNT];
    let mut put = |c: Canonical, p: Option<Pt>| {
        if let Some(p) = p {
            sources[c.index()] = Some(source_of(rig, p));
        }
    };
    put(Pelvis, Some(Pt::Joint(ends.pelvis)));
    for (c, r) in [(Spine, 0), (Chest, 1), (Neck, 2), (Head, 3)] {
        put(c, spine.points[r]);
    }
    for (limb, cs) in [
        (left_arm, [LeftCollar, LeftShoulder, LeftElbow, LeftWrist]),
        (
            right_arm,
            [RightCollar, RightShoulder, RightElbow, RightWrist],
        ),
        (left_leg, [LeftHip, LeftKnee, LeftAnkle, LeftToe]),
        (right_leg, [RightHip, RightKnee, RightAnkle, RightToe]),
    ] {
        for (r, c) in cs.into_iter().enumerate() {
            put(c, limb.points[r]);
        }
    }
    let known: Vec<bool> = sources.iter().map(Option::is_some).collect();
    let derive = |c: Canonical| -> Derivation {
        match c {
            LeftCollar => Derivation::Between {
                from: Neck,
                to: LeftShoulder,
                t: 0.5,
            },
            RightCollar => Derivation::Between {
                from: Neck,
                to: RightShoulder,
                t: 0.5,
            },
            LeftToe | RightToe => Derivation::ForwardOfAnkle {
                ankle: if c == LeftToe { LeftAnkle } else { RightAnkle },
                forward_cm: 0.08 * stature_cm,
                down_cm: 0.03 * stature_cm,
            },
            _ => {
                // Spine chain: between the nearest real neighbours at nominal shares.
                let k = SPINE_SHARES.iter().position(|(s, _)| *s == c).unwrap_or(0);
                let below = SPINE_SHARES[..k]
                    .iter()
                    .rev()
                    .find(|(s, _)| known[s.index()])
                    .copied()
                    .unwrap_or(SPINE_SHARES[0]);
                let above = SPINE_SHARES[k + 1..]
                    .iter()
                    .find(|(s, _)| known[s.index()])
                    .copied()
                    .unwrap_or(SPINE_SHARES[4]);
                let span = (above.1 - below.1).max(f64::MIN_POSITIVE);
                Derivation::Between {
                    from: below.0,
                    to: above.0,
                    t: (SPINE_SHARES[k].1 - below.1) / span,
                }
            }
        }
    };
    let joints: Vec<JointSource> = Canonical::ALL
        .iter()
        .map(|&c| JointSource {
            joint: c,
            source: sources[c.index()]
                .clone()
                .unwrap_or_else(|| Source::Derived(derive(c))),
        })
        .collect();
    let used: Vec<usize> = joints
        .iter()
        .filter_map(|j| match j.source {
            Source::Joint { index, .. } | Source::EndSite { index, .. } => Some(index),
            Source::Derived(_) => None,
        })
        .collect();
    let unused = (0..bvh.joints.len())
        .filter(|j| !used.contains(j))
        .map(|j| rig.name(j).to_owned())
        .collect();
    let mut mapping = Mapping {
        joints,
        units,
        up,
        rotation: rot,
        sides,
        mirrored,
        stature_cm,
        floor_cm: 0.0,
        root: rig.root,
        unused,
    };
    // Floor: low percentile of the lowest foot joint.
    let mut lows: Vec<f64> = rig
        .samples
        .iter()
        .map(|&f| {
            let frame = canonical_frame(&mapping, bvh, positions, f);
            [LeftAnkle, LeftToe, RightAnkle, RightToe]
                .iter()
                .map(|c| frame[c.index()][1])
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    lows.sort_by(f64::total_cmp);
    let lowest = lows.get(lows.len() / 20).copied().unwrap_or(0.0);
    let (below, above) = FLOOR_KEPT;
    if lowest < below * stature_cm || lowest > above * stature_cm {
        mapping.floor_cm = lowest;
    }
    Ok(mapping)
}

/// Returns the canonical joint positions of frame `f` (see [`Mapping::to_canonical`]).
pub(crate) fn canonical_frame(
    mapping: &Mapping,
    bvh: &Bvh,
    positions: &Positions,
    f: usize,
) -> [[f64; 3]; JOINT_COUNT] {
    let mut out = [[0.0; 3]; JOINT_COUNT];
    for js in &mapping.joints {
        let p = match &js.source {
            Source::Joint { index, .. } => positions.at(f, *index),
            Source::EndSite {
                index, fraction, ..
            } => {
                let base = positions.at(f, *index);
                end_site_world(bvh, *index, bvh.frame(f))
                    .map_or(base, |e| super::mapping::lerp(base, e, *fraction))
            }
            Source::Derived(_) => continue,
        };
        out[js.joint.index()] = mapping.to_canonical(p);
    }
    mapping.fill_derived(&mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_follow_the_stature() {
        let kind = |stature: f64| units_for(stature).kind;
        assert_eq!(kind(165.0), UnitKind::Centimetre);
        assert_eq!(kind(1.65), UnitKind::Metre);
        assert_eq!(kind(1650.0), UnitKind::Millimetre);
        assert_eq!(kind(65.0), UnitKind::Inch);
        assert_eq!(kind(29.0), UnitKind::CmuUnit);
        let odd = units_for(8.5);
        assert_eq!(odd.kind, UnitKind::ScaledToHeight);
        assert!((8.5 * odd.scale_to_cm - DEFAULT_STATURE_CM).abs() < 1e-9);
    }

    #[test]
    fn up_axis_is_the_dominant_signed_axis() {
        assert_eq!(up_axis([0.1, 0.9, 0.3]), UpAxis::Y);
        assert_eq!(up_axis([0.1, 0.3, -0.9]), UpAxis::NegZ);
        assert_eq!(up_axis([-0.2, 0.3, 0.9]), UpAxis::Z);
        for up in [
            UpAxis::X,
            UpAxis::Y,
            UpAxis::Z,
            UpAxis::NegX,
            UpAxis::NegY,
            UpAxis::NegZ,
        ] {
            let r = up.to_y_up();
            assert_eq!(rotate(&r, up.vector()), [0.0, 1.0, 0.0], "{up:?}");
            // A proper rotation: determinant +1.
            let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
                - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
                + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
            assert_eq!(det, 1.0, "{up:?}");
        }
    }
}
