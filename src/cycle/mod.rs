//! Gait cycles: from a canonical [`Motion`] to aligned, fixed-length cycles.
//!
//! # Conventions
//! - **Heading frame.** Every pose is expressed in its frame's heading frame: origin on the ground
//!   directly below the pelvis, `x` to the body's left, `y` up (height above the ground), `z` forward
//!   (the direction the body faces, which differs from the direction of travel in diagonal or backward
//!   walks). Facing comes from the hip and shoulder "across" vectors, unwrapped and Gaussian-smoothed
//!   over [`CycleOptions::heading_smoothing`] seconds. Yaw is measured about +Y, yaw 0 facing world +Z.
//! - **Ground.** The lowest floor level (5 % height quantile) of the four foot joints.
//! - **Body scale.** Contact thresholds are fractions of the median leg length (hip → knee → ankle), so
//!   they hold for any unit the source used once [`Motion`] is in cm, and for small or tall bodies.
//! - **Contacts and strikes.** A foot is on the ground when its ankle or toe is near its floor level
//!   and nearly still (thresholds × leg length, see [`CycleOptions`]); a strike is the moment a foot
//!   that swung comes to rest, interpolated between frames.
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
//! - **Representative.** The medoid of a clip's cycles: the one with the least summed MPJPE to the
//!   others (ties: the one nearest the middle of the clip, farthest from the transients).

mod contacts;
mod error;
mod frame;
mod resample;
pub(crate) mod vec3;
mod walker;

pub use contacts::{Contact, Strike};
pub use error::CycleError;
pub use walker::Walker;

use crate::skeleton::{Canonical, Motion, JOINT_COUNT};
use serde::Serialize;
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
    /// Time of the starting left strike, in fractional frames of the clip.
    pub start: f64,
    /// Time of the next left strike, in fractional frames (beyond the clip's end when wrapped).
    pub end: f64,
    /// `end − start` in seconds.
    pub duration: f64,
    /// Phase (0..1) of the right-foot strike within the cycle.
    pub right_strike: f64,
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
}

/// Every complete cycle of a clip, with the analysis that found them.
///
/// Built by [`Cycles::extract`]; see the module docs for the conventions.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cycles {
    /// The cycles in clip order (at least one).
    pub cycles: Vec<Cycle>,
    /// Index of the representative cycle (the medoid) in `cycles`.
    pub representative: usize,
    /// Seconds per frame of the clip.
    pub frame_time: f64,
    /// Frames in the clip.
    pub frames: usize,
    /// Median leg length, cm: the body scale of the contact thresholds.
    pub leg_length: f64,
    /// Ground height in the motion's coordinates, cm.
    pub ground: f64,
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
struct Analysis {
    leg: f64,
    ground: f64,
    heading: Vec<f64>,
    local: Vec<[f64; 3]>,
    velocity: Vec<[f64; 4]>,
    found: contacts::FootContacts,
}

impl Analysis {
    fn new(motion: &Motion, opts: &CycleOptions) -> Result<Analysis, CycleError> {
        let leg = frame::leg_length(motion);
        if leg.is_nan() || leg <= 1.0 {
            return Err(CycleError::DegenerateSkeleton { leg_length: leg });
        }
        let ground = frame::ground(motion);
        let heading = frame::heading(motion, opts.heading_smoothing / motion.frame_time);
        let local = frame::local_poses(motion, &heading, ground);
        let velocity = frame::root_velocity(motion, &heading);
        let found = contacts::detect(motion, leg, opts);
        Ok(Analysis {
            leg,
            ground,
            heading,
            local,
            velocity,
            found,
        })
    }

    fn cycle(&self, motion: &Motion, span: &Span, opts: &CycleOptions) -> Cycle {
        let pose = resample::resample(
            &self.local,
            &self.velocity,
            span.start,
            span.end,
            opts.frames,
            motion.frame_time,
        );
        Cycle {
            start: span.start,
            end: span.end,
            duration: (span.end - span.start) * motion.frame_time,
            right_strike: (span.right - span.start) / (span.end - span.start),
            contacts: self
                .found
                .contacts
                .iter()
                .filter(|c| (c.end as f64) > span.start && (c.start as f64) < span.end)
                .copied()
                .collect(),
            travel: span.travel,
            closure: resample::pose_gap(&self.local, span.start, span.end),
            wrapped: false,
            pose,
        }
    }
}

impl Cycles {
    /// Finds every complete gait cycle of `motion`, resamples each to `opts.frames` samples and
    /// picks the representative one.
    pub fn extract(motion: &Motion, opts: &CycleOptions) -> Result<Cycles, CycleError> {
        opts.validate()?;
        check_motion(motion)?;
        let ft = motion.frame_time;
        let seconds = motion.frames as f64 * ft;
        let analysis = Analysis::new(motion, opts)?;
        let mut skipped = Vec::new();
        let strikes = alternate(&analysis.found.strikes, &mut skipped);
        let spans = candidate_spans(motion, &analysis, &strikes, opts, &mut skipped);
        let steady = steady_spans(spans, opts, &mut skipped);
        let mut cycles: Vec<Cycle> = steady
            .iter()
            .map(|s| analysis.cycle(motion, s, opts))
            .collect();
        let mut strikes = strikes;
        let mut contacts = analysis.found.contacts;
        if cycles.is_empty() && opts.circular {
            if let Some((c, clip_strikes)) = circular_cycle(motion, &analysis.local, opts)? {
                strikes = clip_strikes;
                contacts = c.contacts.clone();
                cycles.push(c);
            }
        }
        if cycles.is_empty() {
            for foot in [Foot::Left, Foot::Right] {
                if !strikes.iter().any(|s| s.foot == foot) {
                    return Err(CycleError::NoStrikes {
                        foot: foot.name(),
                        contacts: contacts.iter().filter(|c| c.foot == foot).count(),
                        seconds,
                    });
                }
            }
            let count = |foot| strikes.iter().filter(|s| s.foot == foot).count();
            let mut reason = if skipped.is_empty() {
                "the clip holds less than one left-strike to left-strike span".to_string()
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
            return Err(CycleError::NoCompleteCycle {
                left_strikes: count(Foot::Left),
                right_strikes: count(Foot::Right),
                seconds,
                reason,
            });
        }
        let representative = medoid(&cycles, motion.frames as f64 * 0.5);
        Ok(Cycles {
            cycles,
            representative,
            frame_time: ft,
            frames: motion.frames,
            leg_length: analysis.leg,
            ground: analysis.ground,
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
            }),
            _ => kept.push(*s),
        }
    }
    kept
}

/// Largest [`Cycle::closure`] of a gait cycle, × leg length: the pose must come back near where it
/// started (seen on the real data: at most 0.15 for walks, runs and dashes; 0.2–0.3 for dances and
/// sword fights).
const MAX_CLOSURE: f64 = 0.2;

/// A left-to-left span that passed the plausibility checks.
struct Span {
    start: f64,
    end: f64,
    right: f64,
    travel: f64,
}

/// Returns left-strike to left-strike spans that last a plausible time and are not spent standing.
fn candidate_spans(
    motion: &Motion,
    analysis: &Analysis,
    strikes: &[Strike],
    opts: &CycleOptions,
    skipped: &mut Vec<Skipped>,
) -> Vec<Span> {
    let contacts = &analysis.found.contacts;
    let ft = motion.frame_time;
    let mut out = Vec::new();
    for (i, s) in strikes.iter().enumerate() {
        if s.foot != Foot::Left {
            continue;
        }
        let Some(right) = strikes.get(i + 1).filter(|r| r.foot == Foot::Right) else {
            continue;
        };
        let Some(end) = strikes.get(i + 2).filter(|e| e.foot == Foot::Left) else {
            continue;
        };
        let duration = (end.frame - s.frame) * ft;
        let reject = |reason: String, skipped: &mut Vec<Skipped>| {
            skipped.push(Skipped {
                start: s.frame,
                end: end.frame,
                reason,
            })
        };
        if duration < opts.min_cycle || duration > opts.max_cycle {
            reject(
                format!(
                    "lasts {duration:.2} s, outside the plausible {:.2}–{:.2} s",
                    opts.min_cycle, opts.max_cycle
                ),
                skipped,
            );
            continue;
        }
        let standing = double_support(contacts, s.frame, end.frame);
        if standing > 0.6 {
            reject(
                format!(
                    "both feet on the ground for {:.0} % of it (standing)",
                    standing * 100.0
                ),
                skipped,
            );
            continue;
        }
        let gap = resample::pose_gap(&analysis.local, s.frame, end.frame);
        if gap > MAX_CLOSURE * analysis.leg {
            reject(
                format!(
                    "does not repeat: its end pose is {gap:.1} cm from its start pose (not a gait cycle)"
                ),
                skipped,
            );
            continue;
        }
        let a = motion.at(s.frame.round() as usize, Canonical::Pelvis);
        let b = motion.at(
            (end.frame.round() as usize).min(motion.frames - 1),
            Canonical::Pelvis,
        );
        out.push(Span {
            start: s.frame,
            end: end.frame,
            right: right.frame,
            travel: (b[0] - a[0]).hypot(b[2] - a[2]),
        });
    }
    out
}

/// Returns the fraction of frames in `start..end` with both feet in contact.
fn double_support(contacts: &[Contact], start: f64, end: f64) -> f64 {
    let (a, b) = (start.ceil() as usize, end.floor() as usize);
    if b <= a {
        return 0.0;
    }
    let on = |foot: Foot, f: usize| {
        contacts
            .iter()
            .any(|c| c.foot == foot && c.start <= f && f < c.end)
    };
    let both = (a..b)
        .filter(|&f| on(Foot::Left, f) && on(Foot::Right, f))
        .count();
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
        start: left.frame,
        end: left.frame + p,
        right: right.frame,
        travel: shift[0].hypot(shift[2]),
    };
    let mut cycle = analysis.cycle(&unrolled, &span, opts);
    cycle.start -= p;
    cycle.end -= p;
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

/// Returns the medoid cycle by MPJPE; ties go to the cycle nearest `middle` (frames).
fn medoid(cycles: &[Cycle], middle: f64) -> usize {
    let n = cycles.len();
    let mut cost = vec![0.0; n];
    for a in 0..n {
        for b in a + 1..n {
            let d = cycles[a].pose.mpjpe(&cycles[b].pose).unwrap_or(0.0);
            cost[a] += d;
            cost[b] += d;
        }
    }
    let off_middle = |c: &Cycle| (0.5 * (c.start + c.end) - middle).abs();
    (0..n)
        .min_by(|&a, &b| {
            let d = cost[a] - cost[b];
            if d.abs() > 1e-9 * (1.0 + cost[a].abs()) {
                d.total_cmp(&0.0)
            } else {
                off_middle(&cycles[a]).total_cmp(&off_middle(&cycles[b]))
            }
        })
        .unwrap_or(0)
}
