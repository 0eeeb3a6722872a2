//! What kind of locomotion a clip is, from its cycles.
//!
//! # Classifier
//! Measured over the clip's cycles (medians, so one odd cycle does not decide):
//! - **direction**: the angle of the mean root velocity in the heading frame, 0° forward, +90° to
//!   the body's left, ±180° backward;
//! - **speed**: the mean horizontal root speed, leg lengths per second;
//! - **turn**: the change of facing over one cycle, degrees (positive to the left), and over the
//!   whole stretch of the clip its cycles cover;
//! - **flight**: the fraction of a cycle with neither foot on the ground;
//! - **double support**: the fraction with both feet on the ground;
//! - **cadence**: steps per second (two per cycle).
//!
//! A clip whose feet do not take turns in stance (both feet down for over [`MAX_DOUBLE`] of the
//! time: shuffling) is refused ([`NotLocomotion::FeetDoNotAlternate`]), and so is one that turns
//! on the spot, over [`MAX_SPIN_DEGREES`] per cycle (walks along a curve of the data turn at most
//! 52° per cycle; dances and in-place loops 85° and more): [`NotLocomotion::Spins`]. Otherwise, in
//! this order:
//! 1. `turn` when the facing changes by over [`TURN_DEGREES`] per cycle or [`TURN_TOTAL_DEGREES`]
//!    over the clip;
//! 2. `run` or `dash` when there is a flight phase (over [`RUN_FLIGHT`] of the cycle) or the
//!    speed is over [`RUN_SPEED`] legs/s: `dash` when the pace (speed × cadence) is over
//!    [`DASH_PACE`] (a sprint takes longer steps, faster);
//! 3. otherwise a walk by direction: `walk` within [`FORWARD_DEGREES`] of forward, `walk-back`
//!    beyond [`BACK_DEGREES`], `walk-left` / `walk-right` between (the diagonal walks of the data
//!    face 20–45° away from where they go).
//!
//! The confidence is 0.5 plus half the margin to the nearest boundary the decision crossed, over
//! that boundary's scale, clamped to 0.5..1: near 1 far from every boundary, 0.5 on one.

use super::error::NotLocomotion;
use super::{Cycle, Foot};
use serde::Serialize;

/// A kind of locomotion, named as the data set's contents are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// Walking forward.
    Walk,
    /// Walking backward.
    WalkBack,
    /// Walking diagonally or sideways to the body's left.
    WalkLeft,
    /// Walking diagonally or sideways to the body's right.
    WalkRight,
    /// Walking along a curve: the facing turns steadily.
    Turn,
    /// Running: a flight phase or a high speed.
    Run,
    /// Sprinting: running fast.
    Dash,
}

impl Kind {
    /// Every kind.
    pub const ALL: [Kind; 7] = [
        Kind::Walk,
        Kind::WalkBack,
        Kind::WalkLeft,
        Kind::WalkRight,
        Kind::Turn,
        Kind::Run,
        Kind::Dash,
    ];

    /// The kind's name as the data set's contents spell it: `walk`, `walk-back`, …
    pub fn name(self) -> &'static str {
        match self {
            Kind::Walk => "walk",
            Kind::WalkBack => "walk-back",
            Kind::WalkLeft => "walk-left",
            Kind::WalkRight => "walk-right",
            Kind::Turn => "turn",
            Kind::Run => "run",
            Kind::Dash => "dash",
        }
    }
}

/// The measurements the classifier decides on (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Evidence {
    /// Direction of travel relative to facing, degrees (0 forward, +90 left, ±180 back).
    pub direction_degrees: f64,
    /// Mean horizontal root speed, leg lengths per second.
    pub speed_legs_per_s: f64,
    /// Change of facing per cycle, degrees (positive to the left).
    pub turn_degrees: f64,
    /// Change of facing from the first cycle's start to the last one's end, degrees.
    pub total_turn_degrees: f64,
    /// Fraction of a cycle with neither foot on the ground.
    pub flight: f64,
    /// Fraction of a cycle with both feet on the ground.
    pub double_support: f64,
    /// Steps per second.
    pub cadence: f64,
}

/// The kind of a clip, how sure the classifier is, and what it saw.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ClipKind {
    /// The kind.
    pub kind: Kind,
    /// 0.5 (on a decision boundary) to 1 (far from every boundary).
    pub confidence: f64,
    /// The measurements.
    pub evidence: Evidence,
}

/// Over this fraction of a cycle with both feet down, the feet do not take turns.
pub const MAX_DOUBLE: f64 = 0.6;
/// Facing change per cycle over which a clip turns on the spot rather than walks, degrees.
pub const MAX_SPIN_DEGREES: f64 = 70.0;
/// Facing change per cycle over which a clip is a turn, degrees.
pub const TURN_DEGREES: f64 = 25.0;
/// Facing change over the clip's cycles over which a clip is a turn, degrees.
pub const TURN_TOTAL_DEGREES: f64 = 60.0;
/// Flight fraction over which a clip runs.
pub const RUN_FLIGHT: f64 = 0.05;
/// Speed over which a clip runs, leg lengths per second.
pub const RUN_SPEED: f64 = 2.6;
/// Pace (leg lengths per second × steps per second) over which a run is a dash.
pub const DASH_PACE: f64 = 10.5;
/// A walk within this angle of forward is `walk`, degrees.
pub const FORWARD_DEGREES: f64 = 12.0;
/// A walk beyond this angle from forward is `walk-back`, degrees.
pub const BACK_DEGREES: f64 = 130.0;

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Measures the evidence of `cycles` (`support`: per clip frame, bit 0 left foot down, bit 1 right).
/// `heading`: the facing yaw per clip frame, radians.
pub(crate) fn evidence(cycles: &[Cycle], support: &[u8], heading: &[f64], leg: f64) -> Evidence {
    let mut dir = Vec::new();
    let mut speed = Vec::new();
    let mut turn = Vec::new();
    let mut flight = Vec::new();
    let mut double = Vec::new();
    let mut cadence = Vec::new();
    for c in cycles {
        let v = &c.pose.root_velocity;
        let n = v.len().max(1) as f64;
        let fwd = v.iter().map(|x| x[0]).sum::<f64>() / n;
        let left = v.iter().map(|x| x[1]).sum::<f64>() / n;
        let yaw = v.iter().map(|x| x[3]).sum::<f64>() / n;
        dir.push(left.atan2(fwd).to_degrees());
        speed.push(fwd.hypot(left) / leg);
        turn.push((yaw * c.duration).to_degrees());
        cadence.push(2.0 / c.duration.max(1e-9));
        let (f, d) = support_fractions(c, support);
        flight.push(f);
        double.push(d);
    }
    // Directions near ±180° would average to 0: take the median of the cosine and sine.
    let (cos, sin) = (
        median(dir.iter().map(|d| d.to_radians().cos()).collect()),
        median(dir.iter().map(|d| d.to_radians().sin()).collect()),
    );
    Evidence {
        direction_degrees: sin.atan2(cos).to_degrees(),
        speed_legs_per_s: median(speed),
        turn_degrees: median(turn),
        total_turn_degrees: total_turn(cycles, heading),
        flight: median(flight),
        double_support: median(double),
        cadence: median(cadence),
    }
}

fn total_turn(cycles: &[Cycle], heading: &[f64]) -> f64 {
    let (Some(first), Some(last)) = (cycles.first(), cycles.last()) else {
        return 0.0;
    };
    if heading.is_empty() || first.wrapped {
        return 0.0;
    }
    let at = |t: f64| heading[(t.round().max(0.0) as usize).min(heading.len() - 1)];
    (at(last.span[1]) - at(first.span[0])).to_degrees()
}

/// Fractions of the cycle's span with neither foot and with both feet down.
fn support_fractions(c: &Cycle, support: &[u8]) -> (f64, f64) {
    if c.wrapped {
        // A circular cycle's contacts are the clip's own.
        let frames = (c.end - c.start).round().max(1.0) as usize;
        let mut mask = vec![0u8; frames];
        for k in &c.contacts {
            let bit = if k.foot == Foot::Left { 1 } else { 2 };
            for m in &mut mask[k.start.min(frames)..k.end.min(frames)] {
                *m |= bit;
            }
        }
        return fractions(&mask);
    }
    let a = (c.span[0].ceil().max(0.0) as usize).min(support.len());
    let b = (c.span[1].floor().max(0.0) as usize).min(support.len());
    fractions(&support[a..b.max(a)])
}

fn fractions(mask: &[u8]) -> (f64, f64) {
    if mask.is_empty() {
        return (0.0, 0.0);
    }
    let n = mask.len() as f64;
    (
        mask.iter().filter(|&&m| m == 0).count() as f64 / n,
        mask.iter().filter(|&&m| m == 3).count() as f64 / n,
    )
}

/// Confidence from the margin `m` to a boundary of scale `scale` (see the module docs).
fn confidence(m: f64, scale: f64) -> f64 {
    (0.5 + 0.5 * (m.abs() / scale)).clamp(0.5, 1.0)
}

/// Classifies a clip from its cycles, or refuses it as not locomotion; see the module docs.
pub(crate) fn classify(
    cycles: &[Cycle],
    support: &[u8],
    heading: &[f64],
    leg: f64,
) -> Result<ClipKind, NotLocomotion> {
    let e = evidence(cycles, support, heading, leg);
    if e.double_support > MAX_DOUBLE {
        return Err(NotLocomotion::FeetDoNotAlternate {
            double_support: e.double_support,
            flight: e.flight,
        });
    }
    if e.turn_degrees.abs() > MAX_SPIN_DEGREES {
        return Err(NotLocomotion::Spins {
            degrees_per_cycle: e.turn_degrees,
        });
    }
    let done = |kind, confidence| {
        Ok(ClipKind {
            kind,
            confidence,
            evidence: e,
        })
    };
    let turn = e.turn_degrees.abs();
    let total = e.total_turn_degrees.abs();
    let turn_margin = (TURN_DEGREES - turn).min((TURN_TOTAL_DEGREES - total) * 0.5);
    if turn_margin < 0.0 {
        return done(Kind::Turn, confidence(turn_margin, TURN_DEGREES));
    }
    let running = e.flight > RUN_FLIGHT || e.speed_legs_per_s > RUN_SPEED;
    if running {
        let pace = e.speed_legs_per_s * e.cadence;
        let c = confidence(pace - DASH_PACE, 4.0).min(confidence(turn_margin, TURN_DEGREES));
        let kind = if pace > DASH_PACE {
            Kind::Dash
        } else {
            Kind::Run
        };
        return done(kind, c);
    }
    let run_margin = confidence(
        (RUN_SPEED - e.speed_legs_per_s) / RUN_SPEED + (RUN_FLIGHT - e.flight) / RUN_FLIGHT,
        1.0,
    );
    let d = e.direction_degrees;
    let a = d.abs();
    let (kind, margin) = if a <= FORWARD_DEGREES {
        (Kind::Walk, FORWARD_DEGREES - a)
    } else if a >= BACK_DEGREES {
        (Kind::WalkBack, a - BACK_DEGREES)
    } else {
        let side = if d > 0.0 {
            Kind::WalkLeft
        } else {
            Kind::WalkRight
        };
        (side, (a - FORWARD_DEGREES).min(BACK_DEGREES - a))
    };
    done(
        kind,
        confidence(margin, 10.0)
            .min(confidence(turn_margin, TURN_DEGREES))
            .min(run_margin),
    )
}
