//! Assigning canonical roles to the joints of one chain by names and bone lengths.
//!
//! A chain is the ordered list of points from a base joint out to a limb end (say the pelvis's
//! child down to the toe). Roles (hip, knee, ankle, toe) are given to points in order, each point at
//! most once, optional roles possibly left out. The best assignment maximises, summed over roles:
//! - a name score: the vocabulary strength of the point's name for the role's part, a penalty when
//!   the name clearly denotes another part or a finger / twist bone / end effector;
//! - a length score: `−ln²(d / e) / 2σ²`, d the median distance from the previously assigned point
//!   (or the base), e the role's expected share of body height times a rough height (summed over
//!   left-out roles in between), a heavy penalty when d is nearly zero (a dummy joint on top of
//!   its parent carries nothing);
//! - a caller's extra term per (role, point), which may also forbid the pair.
//!
//! With good names the names decide; with unknown names the lengths (proportions) do.

use super::names::{Name, Part, STRONG};

/// Score for leaving an optional role out.
const SKIP_ROLE: f64 = -1.5;
/// Score for a point that coincides with the previous one.
const COINCIDENT: f64 = -8.0;
/// Distance, as a share of body height, below which two points coincide.
pub(crate) const COINCIDENT_SHARE: f64 = 0.02;
/// Score for a joint whose name marks a finger, twist bone or end effector.
const SKIP_NAME: f64 = -4.0;
/// Score for a joint whose name clearly denotes another part.
const OTHER_PART: f64 = -2.0;

/// One role to fill.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Role {
    /// Part whose names fit the role.
    pub part: Part,
    /// Expected distance from the previous role's point, as a share of body height.
    pub expected: f64,
    /// Spread of `ln(d / e)` tolerated.
    pub sigma: f64,
    /// The role may stay empty (the joint is then derived).
    pub optional: bool,
}

/// One candidate point of a chain.
pub(crate) struct Point<'a> {
    /// Positions at the sample frames (file units).
    pub positions: Vec<[f64; 3]>,
    /// The joint's normalised name (`None` for an End Site point).
    pub name: Option<&'a Name>,
}

/// Returns the median over sample frames of the distance between two position tracks.
pub(crate) fn median_distance(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    let mut d: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(p, q)| {
            ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        })
        .collect();
    median(&mut d)
}

/// Returns the median of the values (0 for none), reordering them.
pub(crate) fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let n = v.len();
    let (below, &mut mid, _) = v.select_nth_unstable_by(n / 2, f64::total_cmp);
    if n % 2 == 1 {
        mid
    } else {
        // The lower middle is the largest of the lower half.
        0.5 * (below.iter().copied().fold(f64::NEG_INFINITY, f64::max) + mid)
    }
}

/// Returns the name term of giving `role` to a point named `name`.
fn name_score(name: Option<&Name>, role: &Role) -> f64 {
    let Some(name) = name else {
        return 0.0;
    };
    if name.skip {
        return SKIP_NAME;
    }
    let s = name.score(role.part);
    if s > 0.0 {
        return s;
    }
    let trunk = |p: Part| matches!(p, Part::Spine | Part::Chest);
    match name.best_part() {
        // Spine naming varies too much between rigs ("Chest" may be the lower spine) to object.
        Some((p, _)) if trunk(p) && trunk(role.part) => 0.0,
        Some((_, strength)) if strength >= STRONG => OTHER_PART,
        _ => 0.0,
    }
}

/// Chooses points for `roles` (see the module docs); returns the point index per role and the score.
///
/// `extra(role, point)` adds to the score or forbids the pair (`None`). Returns `None` when no
/// assignment fills every required role.
pub(crate) fn assign(
    base: &[[f64; 3]],
    points: &[Point<'_>],
    roles: &[Role],
    height: f64,
    extra: impl Fn(usize, usize) -> Option<f64>,
) -> Option<(Vec<Option<usize>>, f64)> {
    let n = points.len();
    // dist[i][k]: i, k in 0..=n, n being the base.
    let track = |i: usize| -> &[[f64; 3]] {
        if i == n {
            base
        } else {
            &points[i].positions
        }
    };
    let dist: Vec<Vec<f64>> = (0..=n)
        .map(|i| {
            (0..=n)
                .map(|k| {
                    if i == k {
                        0.0
                    } else {
                        median_distance(track(i), track(k))
                    }
                })
                .collect()
        })
        .collect();
    let length_score = |from: usize, to: usize, expected: f64, sigma: f64| -> f64 {
        let d = dist[from][to];
        if d < COINCIDENT_SHARE * height {
            return COINCIDENT;
        }
        let e = (expected * height).max(f64::MIN_POSITIVE);
        -(d / e).ln().powi(2) / (2.0 * sigma * sigma)
    };
    let m = roles.len();
    // best[r][i]: best score with role r on point i; back[r][i]: previous (role, point) or None.
    let mut best = vec![vec![f64::NEG_INFINITY; n]; m];
    let mut back: Vec<Vec<Option<(usize, usize)>>> = vec![vec![None; n]; m];
    for r in 0..m {
        for i in 0..n {
            let Some(bonus) = extra(r, i) else {
                continue;
            };
            let own = name_score(points[i].name, &roles[r]) + bonus;
            // From the base: every earlier role left out.
            let mut cand = f64::NEG_INFINITY;
            let mut from = None;
            if roles[..r].iter().all(|q| q.optional) {
                let expected: f64 = roles[..=r].iter().map(|q| q.expected).sum();
                cand = SKIP_ROLE * r as f64 + length_score(n, i, expected, roles[r].sigma);
            }
            for pr in 0..r {
                if !roles[pr + 1..r].iter().all(|q| q.optional) {
                    continue;
                }
                let expected: f64 = roles[pr + 1..=r].iter().map(|q| q.expected).sum();
                let skipped = SKIP_ROLE * (r - pr - 1) as f64;
                for (pi, &prev) in best[pr][..i].iter().enumerate() {
                    if prev == f64::NEG_INFINITY {
                        continue;
                    }
                    let s = prev + skipped + length_score(pi, i, expected, roles[r].sigma);
                    if s > cand {
                        cand = s;
                        from = Some((pr, pi));
                    }
                }
            }
            if cand > f64::NEG_INFINITY {
                best[r][i] = cand + own;
                back[r][i] = from;
            }
        }
    }
    let mut end: Option<(usize, usize, f64)> = None;
    for r in 0..m {
        if !roles[r + 1..].iter().all(|q| q.optional) {
            continue;
        }
        let tail = SKIP_ROLE * (m - r - 1) as f64;
        for (i, &b) in best[r].iter().enumerate() {
            let s = b + tail;
            if s > f64::NEG_INFINITY && end.map_or(true, |(_, _, b)| s > b) {
                end = Some((r, i, s));
            }
        }
    }
    let (mut r, mut i, score) = end?;
    let mut out = vec![None; m];
    loop {
        out[r] = Some(i);
        match back[r][i] {
            Some((pr, pi)) => {
                r = pr;
                i = pi;
            }
            None => break,
        }
    }
    Some((out, score))
}
