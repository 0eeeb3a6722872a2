//! Gait cycles: from a canonical [`Motion`] to aligned, fixed-length cycles.
//!
//! # Conventions
//! - **Heading frame.** Every pose is expressed in its frame's heading frame: origin on the ground
//!   directly below the pelvis, `x` to the body's left, `y` up (height above the ground), `z` forward
//!   (the direction the body faces, which differs from the direction of travel in diagonal or backward
//!   walks). Facing comes from the hip and shoulder "across" vectors, unwrapped and Gaussian-smoothed
//!   over [`CycleOptions::heading_smoothing`] seconds. Yaw is measured about +Y, yaw 0 facing world +Z.
//! - **Ground.** A plane fitted to the feet's stance points ([`ground`]); the clip is rotated so
//!   that plane is level before anything else is measured, then the ground height is the lowest
//!   floor level (5 % height quantile) of the four foot joints.
//! - **Body scale.** Contact thresholds are fractions of the median leg length (hip → knee → ankle), so
//!   they hold for any unit the source used once [`Motion`] is in cm, and for small or tall bodies.
//! - **Contacts and strikes.** A foot is on the ground when its ankle or toe is near its floor level
//!   and nearly still (thresholds × leg length, see [`CycleOptions`]); a strike is the moment a foot
//!   that swung comes to rest, interpolated between frames.
//! - **Phase convention.** Phase 0 of every cycle is a left-foot strike. A clip holding no usable
//!   left-to-left span (1.5 cycles that start and end on right strikes) gives its right-to-right
//!   spans instead, each read circularly from the left strike inside it ([`Cycle::read_from`]).
//! - **Closure bound.** A span whose end pose is more than [`MAX_CLOSURE`] leg lengths from its
//!   start pose (heading frame, pelvis at the origin: travel does not count) is rejected, and so is
//!   one travelling under [`MIN_TRAVEL`] leg lengths (stepping in place).
//! - **Kind.** Every accepted clip is classified ([`kind`]); clips that spin on the spot or whose
//!   feet do not take turns are refused with [`CycleError::NotLocomotion`].
//! - **Cycle.** From a left-foot strike to the next left-foot strike, with exactly one right-foot strike
//!   between (a second landing of the same foot — a hop — is ignored as a strike). Spans that last
//!   outside [`CycleOptions::min_cycle`]`..`[`CycleOptions::max_cycle`], that are mostly spent standing
//!   on both feet, whose end pose is far from its start pose (not a repeat, see [`Cycle::closure`]),
//!   or whose duration or travel stray from the clip's median cycle by more than
//!   [`CycleOptions::steady_tolerance`] (start and stop transients) are skipped, with the reason kept.
//! - **Short clips.** A clip holding less than one complete cycle (Bandai's `normal` walk-back, run
//!   and dash: 31, 24 and 20 frames) is read circularly from its one left strike when its last frame
//!   flows into its first (the clip is itself a loop); the loop period is the clip's length, or one
//!   frame less when its last frame nearly repeats its first (walk_normal_002: 30 frames). Such a
//!   cycle has [`Cycle::wrapped`] set; a clip that neither holds a cycle nor loops is an error
//!   saying why.
//! - **Resampling.** Each cycle is resampled by phase to [`CycleOptions::frames`] samples at phases
//!   `k / N` (`k = 0..N`, the end excluded: it is the next cycle's start) with Catmull-Rom
//!   interpolation between frames; the residual mismatch between the cycle's end and start is spread
//!   linearly over it (on bone directions, so no bone stretches) so the cycle loops without a jump.
//! - **Long captures.** A clip holding more than [`MAX_CYCLES`] steady cycles keeps that many,
//!   evenly spread from its first to its last ([`Cycles::found`] counts them all): they are repeats
//!   of one motion, and resampling every one of a 45-minute capture's thousands would cost more
//!   memory than the file itself.
//! - **Representative.** The medoid of (at most [`REPRESENTATIVE_SAMPLE`] evenly spread) cycles of
//!   a clip: the one with the least summed MPJPE to the
//!   others (ties: the one nearest the middle of the clip, farthest from the transients).

mod contacts;
mod error;
mod frame;
pub mod ground;
pub mod kind;
mod resample;
pub(crate) mod vec3;
mod walker;

pub use contacts::{Contact, Strike};
pub use error::{CycleError, NotLocomotion};
pub use ground::GroundFit;
pub use kind::{ClipKind, Kind};
pub use walker::Walker;

use crate::skeleton::{Canonical, Motion, JOINT_COUNT};
use serde::Serialize;
use std::borrow::Cow;
use vec3::{dist, quantile};

/// A foot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Foot {
    /// The left foot.
    Left,
    /// The right foot.
    Right,
}

impl Foot {
    /// Returns `"left"` or `"right"`.
    pub fn name(self) -> &'static str {
        match self {
            Foot::Left => "left",
            Foot::Right => "right",
        }
    }
}

/// Options of cycle extraction: how a clip's cycles are found, timed and resampled.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleOptions {
    /// Samples per resampled cycle (the paper's N = 96).
    pub frames: usize,
    /// Standard deviation of the Gaussian that smooths the facing direction, seconds.
    pub heading_smoothing: f64,
    /// A foot joint may be in contact up to this height above its floor level, × leg length.
    pub contact_height: f64,
    /// A foot joint in contact moves horizontally slower than this, × leg length per second.
    pub contact_speed: f64,
    /// Shortest plausible cycle, seconds.
    pub min_cycle: f64,
    /// Longest plausible cycle, seconds.
    pub max_cycle: f64,
    /// Largest relative deviation of a cycle's duration (and shortfall of its travel) from the
    /// clip's median cycle before it counts as a start/stop transient.
    pub steady_tolerance: f64,
    /// Reads a clip shorter than one cycle circularly when it loops (see the module docs).
    pub circular: bool,
}

impl Default for CycleOptions {
    fn default() -> Self {
        CycleOptions {
            frames: 96,
            heading_smoothing: 0.3,
            contact_height: 0.05,
            contact_speed: 0.6,
            min_cycle: 0.3,
            max_cycle: 3.0,
            steady_tolerance: 0.35,
            circular: true,
        }
    }
}

impl CycleOptions {
    /// Checks every option's range.
    pub fn validate(&self) -> Result<(), CycleError> {
        let bad = |option, problem: &str| {
            Err(CycleError::BadOption {
                option,
                problem: problem.to_string(),
            })
        };
        if !(4..=100_000).contains(&self.frames) {
            return bad("frames", "must be between 4 and 100000");
        }
        let positive = [
            ("heading_smoothing", self.heading_smoothing, true),
            ("contact_height", self.contact_height, false),
            ("contact_speed", self.contact_speed, false),
            ("min_cycle", self.min_cycle, false),
            ("max_cycle", self.max_cycle, false),
            ("steady_tolerance", self.steady_tolerance, false),
        ];
        for (name, value, zero_ok) in positive {
            if !value.is_finite() || value < 0.0 || (!zero_ok && value == 0.0) {
                return bad(name, "must be a finite positive number");
            }
        }
        if self.min_cycle >= self.max_cycle {
            return bad("min_cycle", "must be below max_cycle");
        }
        Ok(())
    }
}

/// One cycle resampled to a fixed number of samples, in the heading frame (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CyclePose {
    /// Number of samples `N`.
    pub frames: usize,
    /// Sample-major joint positions, cm: joint `j` of sample `k` is `poses[k * JOINT_COUNT + j]`, in
    /// sample `k`'s heading frame (x left, y up above the ground, z forward; pelvis at x = z = 0).
    pub poses: Vec<[f64; 3]>,
    /// Per sample: root (pelvis) velocity `[forward, left, up]` in cm/s in the heading frame, and the
    /// yaw rate in rad/s (positive turns from forward towards left).
    pub root_velocity: Vec<[f64; 4]>,
    /// Duration of the cycle, seconds (each sample lasts `duration / N`).
    pub duration: f64,
}

impl CyclePose {
    /// Returns the position of canonical joint `j` at sample `k`.
    pub fn at(&self, k: usize, j: Canonical) -> [f64; 3] {
        self.poses[k * JOINT_COUNT + j.index()]
    }

    /// Computes the MPJPE to `other` in cm: the mean over samples and the paper's 19 markers
    /// ([`Canonical::MARKERS_19`]) of the Euclidean distance, in the heading frame. `None` when the
    /// sample counts differ.
    pub fn mpjpe(&self, other: &CyclePose) -> Option<f64> {
        if self.frames != other.frames || self.frames == 0 {
            return None;
        }
        let mut sum = 0.0;
        for k in 0..self.frames {
            for j in Canonical::MARKERS_19 {
                sum += dist(self.at(k, j), other.at(k, j));
            }
        }
        Some(sum / (self.frames * Canonical::MARKERS_19.len()) as f64)
    }
}

/// One gait cycle of a clip.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cycle {
    /// Time of the left strike at phase 0, in fractional frames of the clip.
    pub start: f64,
    /// `start` plus one cycle, fractional frames (beyond the clip's end when wrapped or read from
    /// the right foot).
    pub end: f64,
    /// `end − start` in seconds.
    pub duration: f64,
    /// Phase (0..1) of the right-foot strike within the cycle.
    pub right_strike: f64,
    /// Whose strikes bound the span of frames the cycle was read from: the left foot's, or the
    /// right foot's when the clip holds no usable left-to-left span (phase 0 is then the left
    /// strike inside the span and the cycle is read circularly from there to the span's end and
    /// on from its start).
    pub read_from: Foot,
    /// The span of clip frames the cycle was read from, fractional frames.
    pub span: [f64; 2],
    /// Contacts overlapping the cycle (clip frames; for a wrapped cycle, the clip's contacts).
    pub contacts: Vec<Contact>,
    /// Horizontal root travel over the cycle, cm.
    pub travel: f64,
    /// How far the pose at the cycle's end is from its start (mean over the 19 markers in the
    /// heading frame, cm) before the loop is closed: small for a true repeat.
    pub closure: f64,
    /// The cycle was read circularly from a clip shorter than one cycle.
    pub wrapped: bool,
    /// The resampled cycle.
    pub pose: CyclePose,
}

/// A left-strike span that was not kept as a cycle, and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Skipped {
    /// Start, fractional frames.
    pub start: f64,
    /// End, fractional frames.
    pub end: f64,
    /// Why it was skipped.
    pub reason: String,
    /// The span's root travel (cm) when it was skipped for staying in place.
    pub in_place: Option<f64>,
}

/// Every complete cycle of a clip, with the analysis that found them.
///
/// Built by [`Cycles::extract`]; see the module docs for the conventions.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cycles {
    /// The cycles in clip order (at least one; at most [`MAX_CYCLES`], evenly spread over the
    /// clip, when it holds more).
    pub cycles: Vec<Cycle>,
    /// Steady cycles the clip holds: `cycles.len()`, or more when a long capture kept a sample.
    pub found: usize,
    /// Index of the representative cycle (the medoid) in `cycles`.
    pub representative: usize,
    /// Seconds per frame of the clip.
    pub frame_time: f64,
    /// Frames in the clip.
    pub frames: usize,
    /// Median leg length, cm: the body scale of the contact thresholds.
    pub leg_length: f64,
    /// Ground height in the levelled motion's coordinates, cm.
    pub ground: f64,
    /// The fitted floor (before levelling): tilt and height drift.
    pub ground_fit: GroundFit,
    /// What kind of locomotion the clip is, with a confidence.
    pub kind: ClipKind,
    /// Smoothed facing yaw per frame, radians.
    pub heading: Vec<f64>,
    /// Every foot contact of the clip.
    pub contacts: Vec<Contact>,
    /// Every foot strike of the clip, in time order.
    pub strikes: Vec<Strike>,
    /// Left-strike spans not kept, with reasons.
    pub skipped: Vec<Skipped>,
}

/// Per-frame analysis of a clip that cycles are cut from.
struct Analysis<'a> {
    /// The motion levelled on its fitted floor.
    motion: Cow<'a, Motion>,
    fit: GroundFit,
    leg: f64,
    ground: f64,
    heading: Vec<f64>,
    local: Vec<[f64; 3]>,
    velocity: Vec<[f64; 4]>,
    found: contacts::FootContacts,
    /// Per frame: bit 0 set when the left foot is in contact, bit 1 the right.
    support: Vec<u8>,
}

impl<'a> Analysis<'a> {
    fn new(motion: &'a Motion, opts: &CycleOptions) -> Result<Analysis<'a>, CycleError> {
        let leg = frame::leg_length(motion);
        if leg.is_nan() || leg <= 1.0 {
            return Err(CycleError::DegenerateSkeleton { leg_length: leg });
        }
        let fit = ground::fit(motion, opts.contact_speed * leg);
        let motion = ground::level(motion, &fit);
        let m: &Motion = &motion;
        let ground = frame::ground(m);
        let heading = frame::heading(m, opts.heading_smoothing / m.frame_time);
        let local = frame::local_poses(m, &heading, ground);
        let velocity = frame::root_velocity(m, &heading);
        let found = contacts::detect(m, leg, opts);
        let mut support = vec![0u8; m.frames];
        for c in &found.contacts {
            let bit = if c.foot == Foot::Left { 1 } else { 2 };
            for s in &mut support[c.start.min(m.frames)..c.end.min(m.frames)] {
                *s |= bit;
            }
        }
        Ok(Analysis {
            motion,
            fit,
            leg,
            ground,
            heading,
            local,
            velocity,
            found,
            support,
        })
    }

    /// Returns the contacts overlapping `start..end` (frames); contacts are sorted by start.
    fn contacts_in(&self, start: f64, end: f64) -> Vec<Contact> {
        let contacts = &self.found.contacts;
        // Contacts of one foot do not overlap, so none starting before the span's start minus the
        // longest contact can reach into it; a binary search finds where to begin.
        let first = contacts.partition_point(|c| (c.start as f64) < start - self.longest_contact());
        contacts[first..]
            .iter()
            .take_while(|c| (c.start as f64) < end)
            .filter(|c| (c.end as f64) > start)
            .copied()
            .collect()
    }

    fn longest_contact(&self) -> f64 {
        self.found.longest as f64
    }

    fn cycle(&self, span: &Span, opts: &CycleOptions) -> Cycle {
        let period = span.end - span.start;
        // Phase 0 is a left strike: for a right-to-right span, the left strike inside it.
        let (left, shift, right) = match span.foot {
            Foot::Left => (span.start, 0.0, span.other),
            Foot::Right => (span.other, (span.other - span.start) / period, span.end),
        };
        let pose = resample::resample(
            &self.local,
            &self.velocity,
            span.start,
            span.end,
            shift,
            opts.frames,
            self.motion.frame_time,
        );
        Cycle {
            start: left,
            end: left + period,
            duration: period * self.motion.frame_time,
            right_strike: (right - left) / period,
            read_from: span.foot,
            span: [span.start, span.end],
            contacts: self.contacts_in(span.start, span.end),
            travel: span.travel,
            closure: resample::pose_gap(&self.local, span.start, span.end),
            wrapped: false,
            pose,
        }
    }
}

/// The feet of a clip, whether or not it holds a cycle: the fitted floor, contacts and strikes
/// (what a refusal is explained with).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Footing {
    /// Median leg length, cm.
    pub leg_length: f64,
    /// The fitted floor.
    pub ground_fit: GroundFit,
    /// Every foot contact.
    pub contacts: Vec<Contact>,
    /// Every foot strike, in time order (before dropping repeated landings of one foot).
    pub strikes: Vec<Strike>,
}

impl Footing {
    /// Finds the floor, contacts and strikes of `motion` as [`Cycles::extract`] does.
    pub fn of(motion: &Motion, opts: &CycleOptions) -> Result<Footing, CycleError> {
        opts.validate()?;
        check_motion(motion)?;
        let a = Analysis::new(motion, opts)?;
        Ok(Footing {
            leg_length: a.leg,
            ground_fit: a.fit,
            contacts: a.found.contacts,
            strikes: a.found.strikes,
        })
    }
}

impl Cycles {
    /// Finds every complete gait cycle of `motion`, resamples each to `opts.frames` samples,
    /// picks the representative one and tells what kind of locomotion the clip is; refuses a clip
    /// that is not locomotion ([`CycleError::NotLocomotion`]).
    pub fn extract(motion: &Motion, opts: &CycleOptions) -> Result<Cycles, CycleError> {
        opts.validate()?;
        check_motion(motion)?;
        let ft = motion.frame_time;
        let seconds = motion.frames as f64 * ft;
        let analysis = Analysis::new(motion, opts)?;
        let mut skipped = Vec::new();
        let strikes = alternate(&analysis.found.strikes, &mut skipped);
        let mut cycles = Vec::new();
        let mut found = 0;
        for foot in [Foot::Left, Foot::Right] {
            let spans = candidate_spans(&analysis, &strikes, foot, opts, &mut skipped);
            let steady = steady_spans(spans, opts, &mut skipped);
            found = steady.len();
            cycles = evenly_spread(found, MAX_CYCLES)
                .map(|k| analysis.cycle(&steady[k], opts))
                .collect();
            if !cycles.is_empty() {
                break;
            }
        }
        let mut strikes = strikes;
        let mut contacts = analysis.found.contacts.clone();
        if cycles.is_empty() && opts.circular {
            if let Some((c, clip_strikes)) =
                circular_cycle(&analysis.motion, &analysis.local, opts)?
            {
                strikes = clip_strikes;
                contacts = c.contacts.clone();
                cycles.push(c);
                found = 1;
            }
        }
        if cycles.is_empty() {
            return Err(no_cycle(
                &strikes,
                &contacts,
                &skipped,
                seconds,
                analysis.leg,
                opts,
            ));
        }
        let representative = medoid(&cycles, motion.frames as f64 * 0.5);
        let kind = kind::classify(&cycles, &analysis.support, &analysis.heading, analysis.leg)
            .map_err(|reason| CycleError::NotLocomotion { reason, seconds })?;
        Ok(Cycles {
            cycles,
            found,
            representative,
            frame_time: ft,
            frames: motion.frames,
            leg_length: analysis.leg,
            ground: analysis.ground,
            ground_fit: analysis.fit,
            kind,
            heading: analysis.heading,
            contacts,
            strikes,
            skipped,
        })
    }

    /// Returns the representative cycle.
    pub fn representative_cycle(&self) -> &Cycle {
        &self.cycles[self.representative]
    }
}

/// The error for a clip without a usable cycle: why, from its strikes and skipped spans.
fn no_cycle(
    strikes: &[Strike],
    contacts: &[Contact],
    skipped: &[Skipped],
    seconds: f64,
    leg: f64,
    opts: &CycleOptions,
) -> CycleError {
    for foot in [Foot::Left, Foot::Right] {
        if !strikes.iter().any(|s| s.foot == foot) {
            return CycleError::NoStrikes {
                foot: foot.name(),
                contacts: contacts.iter().filter(|c| c.foot == foot).count(),
                seconds,
            };
        }
    }
    // Every candidate span stayed in place: the feet step, the body does not go anywhere.
    let in_place: Vec<f64> = skipped.iter().filter_map(|s| s.in_place).collect();
    if !in_place.is_empty() && in_place.len() == skipped.len() {
        let travel = in_place.iter().copied().fold(0.0, f64::max);
        return CycleError::NotLocomotion {
            reason: NotLocomotion::InPlace {
                travel,
                leg_length: leg,
            },
            seconds,
        };
    }
    let count = |foot| strikes.iter().filter(|s| s.foot == foot).count();
    let mut reason = if skipped.is_empty() {
        "the clip holds less than one strike-to-strike span of either foot".to_string()
    } else {
        let mut listed: Vec<String> = skipped
            .iter()
            .take(4)
            .map(|s| format!("frames {:.1}–{:.1}: {}", s.start, s.end, s.reason))
            .collect();
        if skipped.len() > 4 {
            listed.push(format!("{} more span(s) skipped", skipped.len() - 4));
        }
        listed.join("; ")
    };
    if opts.circular {
        reason.push_str(
            "; and it cannot be read circularly: its last frame does not flow into its first",
        );
    }
    CycleError::NoCompleteCycle {
        left_strikes: count(Foot::Left),
        right_strikes: count(Foot::Right),
        seconds,
        reason,
    }
}

fn check_motion(motion: &Motion) -> Result<(), CycleError> {
    const NEEDED: usize = 8;
    if !(motion.frame_time > 0.0 && motion.frame_time.is_finite()) {
        return Err(CycleError::Malformed {
            problem: format!("frame time {} s is not positive", motion.frame_time),
        });
    }
    if motion.positions.len() != motion.frames * JOINT_COUNT {
        return Err(CycleError::Malformed {
            problem: format!(
                "{} positions for {} frames × {JOINT_COUNT} joints",
                motion.positions.len(),
                motion.frames
            ),
        });
    }
    if motion.frames < NEEDED {
        return Err(CycleError::TooShort {
            frames: motion.frames,
            needed: NEEDED,
        });
    }
    if let Some(i) = motion
        .positions
        .iter()
        .position(|p| !p.iter().all(|v| v.is_finite()))
    {
        return Err(CycleError::NonFinite {
            frame: i / JOINT_COUNT,
            joint: Canonical::ALL[i % JOINT_COUNT].name(),
        });
    }
    Ok(())
}

/// Keeps strikes that alternate between the feet: a landing of the foot that landed last (a hop, a
/// stumble, a shuffle) is not a new step.
fn alternate(strikes: &[Strike], skipped: &mut Vec<Skipped>) -> Vec<Strike> {
    let mut kept: Vec<Strike> = Vec::with_capacity(strikes.len());
    for s in strikes {
        match kept.last() {
            Some(last) if last.foot == s.foot => skipped.push(Skipped {
                start: last.frame,
                end: s.frame,
                reason: format!(
                    "{} foot landed twice without the other landing between (a hop?)",
                    s.foot.name()
                ),
                in_place: None,
            }),
            _ => kept.push(*s),
        }
    }
    kept
}

/// Largest [`Cycle::closure`] of a gait cycle, × leg length: the pose at the cycle's end must come
/// back near its pose at the start, both in the heading frame with the pelvis at the origin (so the
/// body's travel does not count). Seen on the real data: at most 0.15 for walks, runs and dashes,
/// 0.2–0.3 for dances and sword fights; a span over the bound is skipped, never kept.
pub const MAX_CLOSURE: f64 = 0.2;

/// Least horizontal root travel of a gait cycle, × leg length. Walks of the real data travel 1–2
/// leg lengths per cycle, slow diagonal and backward walks at least 0.5; clips that step without
/// going anywhere (dances, gestures, in-place loops) travel under 0.2.
pub const MIN_TRAVEL: f64 = 0.3;

/// A strike-to-strike span of one foot that passed the plausibility checks.
struct Span {
    /// Which foot's strikes bound the span.
    foot: Foot,
    start: f64,
    end: f64,
    /// The other foot's strike inside the span.
    other: f64,
    travel: f64,
}

/// Returns `foot`-strike to `foot`-strike spans (with one strike of the other foot between) that
/// last a plausible time, are not spent standing, close, and travel.
fn candidate_spans(
    analysis: &Analysis,
    strikes: &[Strike],
    foot: Foot,
    opts: &CycleOptions,
    skipped: &mut Vec<Skipped>,
) -> Vec<Span> {
    let motion: &Motion = &analysis.motion;
    let ft = motion.frame_time;
    let mut out = Vec::new();
    for (i, s) in strikes.iter().enumerate() {
        if s.foot != foot {
            continue;
        }
        let Some(other) = strikes.get(i + 1).filter(|r| r.foot != foot) else {
            continue;
        };
        let Some(end) = strikes.get(i + 2).filter(|e| e.foot == foot) else {
            continue;
        };
        let duration = (end.frame - s.frame) * ft;
        let reject = |reason: String, in_place: Option<f64>, skipped: &mut Vec<Skipped>| {
            skipped.push(Skipped {
                start: s.frame,
                end: end.frame,
                reason,
                in_place,
            })
        };
        if duration < opts.min_cycle || duration > opts.max_cycle {
            reject(
                format!(
                    "lasts {duration:.2} s, outside the plausible {:.2}–{:.2} s",
                    opts.min_cycle, opts.max_cycle
                ),
                None,
                skipped,
            );
            continue;
        }
        let standing = double_support(&analysis.support, s.frame, end.frame);
        if standing > 0.6 {
            reject(
                format!(
                    "both feet on the ground for {:.0} % of it (standing)",
                    standing * 100.0
                ),
                None,
                skipped,
            );
            continue;
        }
        let gap = resample::pose_gap(&analysis.local, s.frame, end.frame);
        if gap > MAX_CLOSURE * analysis.leg {
            reject(
                format!(
                    "does not repeat: its end pose is {gap:.1} cm from its start pose, over the {:.1} cm bound (not a gait cycle)",
                    MAX_CLOSURE * analysis.leg
                ),
                None,
                skipped,
            );
            continue;
        }
        let a = motion.at(
            (s.frame.round() as usize).min(motion.frames - 1),
            Canonical::Pelvis,
        );
        let b = motion.at(
            (end.frame.round() as usize).min(motion.frames - 1),
            Canonical::Pelvis,
        );
        let travel = (b[0] - a[0]).hypot(b[2] - a[2]);
        if travel < MIN_TRAVEL * analysis.leg {
            reject(
                format!(
                    "travels {travel:.0} cm, under {:.0} cm ({MIN_TRAVEL} leg lengths): stepping in place",
                    MIN_TRAVEL * analysis.leg
                ),
                Some(travel),
                skipped,
            );
            continue;
        }
        out.push(Span {
            foot,
            start: s.frame,
            end: end.frame,
            other: other.frame,
            travel,
        });
    }
    out
}

/// Returns the fraction of frames in `start..end` with both feet in contact (`support` bits 1 | 2).
fn double_support(support: &[u8], start: f64, end: f64) -> f64 {
    let (a, b) = (
        start.ceil() as usize,
        (end.floor() as usize).min(support.len()),
    );
    if b <= a {
        return 0.0;
    }
    let both = support[a..b].iter().filter(|&&s| s == 3).count();
    both as f64 / (b - a) as f64
}

/// Drops spans whose duration or travel stray from the median span (start/stop transients).
fn steady_spans(spans: Vec<Span>, opts: &CycleOptions, skipped: &mut Vec<Skipped>) -> Vec<Span> {
    let durations: Vec<f64> = spans.iter().map(|s| s.end - s.start).collect();
    let travels: Vec<f64> = spans.iter().map(|s| s.travel).collect();
    let (Some(med_d), Some(med_t)) = (quantile(&durations, 0.5), quantile(&travels, 0.5)) else {
        return spans;
    };
    let tol = opts.steady_tolerance;
    spans
        .into_iter()
        .filter(|s| {
            let ratio = (s.end - s.start) / med_d;
            let reason = if ratio > 1.0 + tol || ratio < 1.0 / (1.0 + tol) {
                Some(format!(
                    "{:.0} % of the clip's median cycle duration (transient)",
                    ratio * 100.0
                ))
            } else if med_t > 1.0 && s.travel < (1.0 - tol) * med_t {
                Some(format!(
                    "travels {:.0} cm, {:.0} % of the median cycle (start/stop transient)",
                    s.travel,
                    100.0 * s.travel / med_t
                ))
            } else {
                None
            };
            match reason {
                Some(reason) => {
                    skipped.push(Skipped {
                        start: s.start,
                        end: s.end,
                        reason,
                        in_place: None,
                    });
                    false
                }
                None => true,
            }
        })
        .collect()
}

/// Reads a sub-cycle clip circularly from its left strike, when its end flows into its start.
///
/// The clip's loop (its period `P` of frames, see [`loop_period`]) is laid out three times, each copy
/// moved on by the root's travel over one loop, and analysed like any clip; the cycle is the one starting at the
/// first left strike of the middle copy, and its times are reported in the clip's own frames.
fn circular_cycle(
    motion: &Motion,
    local: &[[f64; 3]],
    opts: &CycleOptions,
) -> Result<Option<(Cycle, Vec<Strike>)>, CycleError> {
    let Some((period, r)) = loop_period(local, motion.frames) else {
        return Ok(None);
    };
    let duration = period as f64 * motion.frame_time;
    if duration < opts.min_cycle || duration > opts.max_cycle {
        return Ok(None);
    }
    let root = |f: usize| motion.at(f, Canonical::Pelvis);
    let last = motion.frames - 1;
    // The root moves on across the wrap as far as the poses do: r ordinary steps after the last frame.
    let step = vec3::sub(root(last), root(last - 1));
    let mut shift = vec3::add(vec3::sub(root(last), root(0)), vec3::scale(step, r));
    shift[1] = 0.0;
    let mut positions = Vec::with_capacity(3 * period * JOINT_COUNT);
    for copy in 0..3 {
        let offset = vec3::scale(shift, copy as f64);
        for f in 0..period {
            positions.extend(motion.frame(f).iter().map(|&p| vec3::add(p, offset)));
        }
    }
    let unrolled = Motion {
        frame_time: motion.frame_time,
        frames: 3 * period,
        positions,
    };
    let analysis = Analysis::new(&unrolled, opts)?;
    let p = period as f64;
    let strikes = alternate(&analysis.found.strikes, &mut Vec::new());
    let Some(left) = strikes
        .iter()
        .find(|s| s.foot == Foot::Left && s.frame >= p && s.frame < 2.0 * p)
    else {
        return Ok(None);
    };
    let Some(right) = strikes
        .iter()
        .find(|s| s.foot == Foot::Right && s.frame > left.frame && s.frame < left.frame + p)
    else {
        return Ok(None);
    };
    let span = Span {
        foot: Foot::Left,
        start: left.frame,
        end: left.frame + p,
        other: right.frame,
        travel: shift[0].hypot(shift[2]),
    };
    let mut cycle = analysis.cycle(&span, opts);
    cycle.start -= p;
    cycle.end -= p;
    cycle.span = [cycle.start, cycle.end];
    cycle.wrapped = true;
    cycle.contacts = analysis
        .found
        .contacts
        .iter()
        .filter(|c| c.end > period && c.start < 2 * period)
        .map(|c| Contact {
            foot: c.foot,
            start: c.start.saturating_sub(period),
            end: (c.end - period).min(period),
        })
        .collect();
    let clip_strikes = strikes
        .iter()
        .filter(|s| s.frame >= p && s.frame < 2.0 * p)
        .map(|s| Strike {
            foot: s.foot,
            frame: s.frame - p,
        })
        .collect();
    Ok(Some((cycle, clip_strikes)))
}

/// Mean distance of the 19 markers between two frames of local poses.
fn pose_step(local: &[[f64; 3]], a: usize, b: usize) -> f64 {
    Canonical::MARKERS_19
        .iter()
        .map(|j| {
            dist(
                local[a * JOINT_COUNT + j.index()],
                local[b * JOINT_COUNT + j.index()],
            )
        })
        .sum::<f64>()
        / Canonical::MARKERS_19.len() as f64
}

/// Returns the loop of a clip whose last frame flows into its first: its period in frames and the
/// fraction `r` of an ordinary frame step that the wrap (last → first frame) covers.
///
/// `r` near 1: the clip is a seamless loop of all its frames; `r` near 0: its last frame repeats its
/// first. The period is the nearer of the two (`frames` for `r ≥ 0.5`, else `frames − 1`); a wrap
/// step over twice the neighbouring steps means the clip does not loop.
fn loop_period(local: &[[f64; 3]], frames: usize) -> Option<(usize, f64)> {
    let neighbours = 0.5 * (pose_step(local, frames - 2, frames - 1) + pose_step(local, 0, 1));
    if neighbours.is_nan() || neighbours <= 1e-6 {
        return None;
    }
    let r = pose_step(local, frames - 1, 0) / neighbours;
    if r < 0.5 {
        Some((frames - 1, r))
    } else if r <= 2.0 {
        Some((frames, r))
    } else {
        None
    }
}

/// Most cycles the representative is chosen among (and compared with).
pub const REPRESENTATIVE_SAMPLE: usize = 24;

/// Most cycles a clip keeps (see the module docs on long captures).
pub const MAX_CYCLES: usize = 64;

/// Indices of at most `m` of `n` items, evenly spread from the first to the last, in order (all
/// of them when `n <= m`).
fn evenly_spread(n: usize, m: usize) -> impl Iterator<Item = usize> {
    let m = n.min(m);
    (0..m).map(move |i| {
        if m == n {
            i
        } else {
            i * (n - 1) / (m - 1).max(1)
        }
    })
}

/// Returns the medoid cycle by MPJPE among at most [`REPRESENTATIVE_SAMPLE`] cycles spread evenly
/// over the clip (all of them in a clip holding fewer); ties go to the cycle nearest `middle`
/// (frames). The bounded sample keeps the choice linear in the clip's length.
fn medoid(cycles: &[Cycle], middle: f64) -> usize {
    let n = cycles.len();
    let sample: Vec<usize> = evenly_spread(n, REPRESENTATIVE_SAMPLE).collect();
    let m = sample.len();
    let mut cost = vec![0.0; m];
    for a in 0..m {
        for b in a + 1..m {
            let d = cycles[sample[a]]
                .pose
                .mpjpe(&cycles[sample[b]].pose)
                .unwrap_or(0.0);
            cost[a] += d;
            cost[b] += d;
        }
    }
    let off_middle = |c: &Cycle| (0.5 * (c.start + c.end) - middle).abs();
    let best = (0..m)
        .min_by(|&a, &b| {
            let d = cost[a] - cost[b];
            if d.abs() > 1e-9 * (1.0 + cost[a].abs()) {
                d.total_cmp(&0.0)
            } else {
                off_middle(&cycles[sample[a]]).total_cmp(&off_middle(&cycles[sample[b]]))
            }
        })
        .unwrap_or(0);
    sample.get(best).copied().unwrap_or(0)
}
