//! Foot contacts and strikes from toe/ankle height and speed.

use super::vec3::quantile;
use super::{CycleOptions, Foot};
use crate::skeleton::{Canonical, Motion};
use serde::Serialize;

/// One interval during which a foot rests on the ground.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Contact {
    /// Which foot.
    pub foot: Foot,
    /// First frame in contact.
    pub start: usize,
    /// One past the last frame in contact.
    pub end: usize,
}

/// A foot strike: the moment a foot lands, in (fractional) frames.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Strike {
    /// Which foot.
    pub foot: Foot,
    /// Time of landing in frames, sub-frame accurate (frame `f` is at `f × frame_time` seconds).
    pub frame: f64,
}

/// Per-foot contact analysis of a whole clip.
pub(crate) struct FootContacts {
    pub contacts: Vec<Contact>,
    pub strikes: Vec<Strike>,
}

/// Heights (above each joint's own floor level) and horizontal speeds of one foot joint.
struct Track {
    low: Vec<f64>,
    speed: Vec<f64>,
}

fn track(motion: &Motion, joint: Canonical) -> Track {
    let n = motion.frames;
    let heights: Vec<f64> = (0..n).map(|f| motion.at(f, joint)[1]).collect();
    // The joint's floor is a low quantile of its height: robust to a few noisy frames.
    let floor = quantile(&heights, 0.05).unwrap_or(0.0);
    let low = heights.iter().map(|h| h - floor).collect();
    let speed = (0..n)
        .map(|f| {
            let a = f.saturating_sub(1);
            let b = (f + 1).min(n - 1);
            let (pa, pb) = (motion.at(a, joint), motion.at(b, joint));
            let dt = (b - a).max(1) as f64 * motion.frame_time;
            (pb[0] - pa[0]).hypot(pb[2] - pa[2]) / dt
        })
        .collect();
    Track { low, speed }
}

/// Finds contact intervals and strikes of both feet.
///
/// A foot joint (ankle or toe) is in contact when it is within `contact_height × leg` of its own floor
/// level and moves horizontally slower than `contact_speed × leg` per second; the foot is in contact
/// when either joint is. Gaps up to 0.07 s inside a contact are closed and contacts shorter than
/// 0.05 s dropped. Two contacts with no swing between (the foot neither rose above the contact band
/// nor moved a quarter leg length: a slide or a hesitation) are one contact. A strike is the start of
/// a contact that follows a swing (a contact at the clip's first frame has no swing seen before it);
/// its time is refined back to where the ankle (or, for a toe landing, the toe) came down through the
/// height threshold, interpolated between frames — or, for a foot that shuffled without rising out
/// of the band, to where its speed fell through the speed threshold.
pub(crate) fn detect(motion: &Motion, leg: f64, opts: &CycleOptions) -> FootContacts {
    let h = opts.contact_height * leg;
    let v = opts.contact_speed * leg;
    let ft = motion.frame_time;
    let max_gap = (0.07 / ft).floor() as usize;
    let min_len = ((0.05 / ft).ceil() as usize).max(1);
    let mut contacts = Vec::new();
    let mut strikes = Vec::new();
    for foot in [Foot::Left, Foot::Right] {
        let (ankle, toe) = match foot {
            Foot::Left => (Canonical::LeftAnkle, Canonical::LeftToe),
            Foot::Right => (Canonical::RightAnkle, Canonical::RightToe),
        };
        let tracks = [track(motion, ankle), track(motion, toe)];
        let on: Vec<bool> = (0..motion.frames)
            .map(|f| tracks.iter().any(|t| t.low[f] < h && t.speed[f] < v))
            .collect();
        let swung = |a: usize, b: usize| {
            let lifted = (a..b).any(|f| tracks.iter().all(|t| t.low[f] >= h));
            let (pa, pb) = (motion.at(a.saturating_sub(1), ankle), motion.at(b, ankle));
            lifted || (pb[0] - pa[0]).hypot(pb[2] - pa[2]) > 0.25 * leg
        };
        let mut merged: Vec<(usize, usize)> = Vec::new();
        for (start, end) in segments(&on, max_gap, min_len) {
            match merged.last_mut() {
                Some(last) if !swung(last.1, start) => last.1 = end,
                _ => merged.push((start, end)),
            }
        }
        let mut previous_end = 0;
        for (start, end) in merged {
            contacts.push(Contact { foot, start, end });
            if start > 0 && swung(previous_end, start) {
                // The ankle shows a heel landing; a toe-first landing (running on the forefoot,
                // walking backwards) has the ankle still high, so the toe times it. A shuffling foot
                // that never rose out of the contact band lands when it stops.
                let timing = tracks
                    .iter()
                    .find(|t| t.low[start] < h)
                    .unwrap_or(&tracks[0]);
                let frame = descent_crossing(&timing.low, start, h, previous_end)
                    .unwrap_or_else(|| speed_crossing(&timing.speed, start, v));
                strikes.push(Strike { foot, frame });
            }
            previous_end = end;
        }
    }
    contacts.sort_by_key(|c| (c.start, c.foot == Foot::Right));
    strikes.sort_by(|a, b| a.frame.total_cmp(&b.frame));
    FootContacts { contacts, strikes }
}

/// Returns the (fractional) frame where `low` last came down through `h` at or before `start`,
/// searching no further back than `limit`; `None` when it stayed below `h` all the way (the foot was
/// already down: no landing seen).
fn descent_crossing(low: &[f64], start: usize, h: f64, limit: usize) -> Option<f64> {
    if low[start] >= h {
        return (start > limit).then_some(start as f64);
    }
    let mut f = start;
    while f > limit && low[f - 1] < h {
        f -= 1;
    }
    if f == limit {
        return None;
    }
    let (a, b) = (low[f - 1], low[f]);
    let u = if a > b { (a - h) / (a - b) } else { 1.0 };
    Some((f - 1) as f64 + u.clamp(0.0, 1.0))
}

/// Returns the (fractional) frame between `start − 1` and `start` where `speed` fell through `v`.
fn speed_crossing(speed: &[f64], start: usize, v: f64) -> f64 {
    let (a, b) = (speed[start - 1], speed[start]);
    let u = if a > b { (a - v) / (a - b) } else { 1.0 };
    (start - 1) as f64 + u.clamp(0.0, 1.0)
}

/// Returns the `[start, end)` runs of `true`, after closing gaps of at most `max_gap` frames and
/// dropping runs shorter than `min_len`.
fn segments(on: &[bool], max_gap: usize, min_len: usize) -> Vec<(usize, usize)> {
    let mut runs: Vec<(usize, usize)> = Vec::new();
    let mut f = 0;
    while f < on.len() {
        if !on[f] {
            f += 1;
            continue;
        }
        let s = f;
        while f < on.len() && on[f] {
            f += 1;
        }
        match runs.last_mut() {
            Some(last) if s - last.1 <= max_gap => last.1 = f,
            _ => runs.push((s, f)),
        }
    }
    runs.retain(|(s, e)| e - s >= min_len);
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_close_gaps_and_drop_blips() {
        let on = [
            true, false, true, true, false, false, false, true, false, false, false, true, true,
            true,
        ];
        assert_eq!(segments(&on, 1, 2), vec![(0, 4), (11, 14)]);
    }

    #[test]
    fn descent_crossing_interpolates() {
        let low = [9.0, 6.0, 2.0, 1.0, 0.0];
        // Crossing h = 4 between frame 1 (6) and 2 (2): halfway.
        let t = descent_crossing(&low, 4, 4.0, 0).unwrap();
        assert!((t - 1.5).abs() < 1e-12);
        assert_eq!(descent_crossing(&low, 1, 4.0, 0), Some(1.0));
        // Already down since the search limit: no landing.
        assert_eq!(descent_crossing(&[1.0, 1.0, 0.5], 2, 4.0, 0), None);
    }
}
