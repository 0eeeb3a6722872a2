//! Foot contacts and strikes from toe/ankle height and speed.

use super::ground::horizontal_speed;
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
    /// Frames of the longest contact.
    pub longest: usize,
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
    Track {
        low,
        speed: horizontal_speed(motion, joint),
    }
}

/// Finds contact intervals and strikes of both feet of a levelled motion (see [`super::ground`]).
///
/// A foot joint (ankle or toe) is in contact when it is within `contact_height × leg` of its own floor
/// level and moves horizontally slower than `contact_speed × leg` per second; the foot is in contact
/// when either joint is (speeds over 1/30 s, see [`super::ground::speed_window`]). Gaps up to
/// 0.07 s inside a contact are closed and contacts shorter than 0.05 s dropped, except one that
/// reaches the clip's last frame (a foot landing as the clip ends). Two contacts with no swing between (the foot neither rose above the contact band
/// nor moved a quarter leg length: a slide or a hesitation) are one contact. A strike is the start of
/// a contact that follows a swing, of a foot's first contact when it begins within 0.1 s of the
/// clip's start (the foot was seen moving or raised just before), or of a contact at the clip's
/// first frame whose foot is still settling there (see [`lands_at_first_frame`]): the moment the foot comes to rest on the ground, interpolated between frames (see [`onset`]).
/// This is later than the first touch of a heel, but it is one well-defined event for heel, flat and
/// toe landings, walking, running or shuffling, where first-touch heights are not (a heel bounces, a
/// running foot skims the floor before it lands).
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
            if start == 0 && lands_at_first_frame(&tracks, h, v, ft) {
                strikes.push(Strike { foot, frame: 0.0 });
            }
            match merged.last_mut() {
                Some(last) if !swung(last.1, start) => last.1 = end,
                _ => merged.push((start, end)),
            }
        }
        let mut previous_end = 0;
        for (start, end) in merged {
            contacts.push(Contact { foot, start, end });
            // A foot's first contact that begins within 0.1 s of the clip's start, after frames
            // where it was off the ground (moving or raised), lands there.
            let early_landing = previous_end == 0 && start > 0 && start as f64 * ft <= 0.1;
            if start > 0 && (early_landing || swung(previous_end, start)) {
                strikes.push(Strike {
                    foot,
                    frame: onset(&tracks, start, h, v),
                });
            }
            previous_end = end;
        }
    }
    contacts.sort_by_key(|c| (c.start, c.foot == Foot::Right));
    strikes.sort_by(|a, b| a.frame.total_cmp(&b.frame));
    let longest = contacts.iter().map(|c| c.end - c.start).max().unwrap_or(0);
    FootContacts {
        contacts,
        strikes,
        longest,
    }
}

/// Tells whether a foot in contact at frame 0 lands there: a joint in contact at frame 0 still
/// moves at over a third of the contact speed and slows by half within the next 0.1 s, as a foot
/// coming to rest does (a foot standing since before the clip began is already still).
fn lands_at_first_frame(tracks: &[Track], h: f64, v: f64, frame_time: f64) -> bool {
    let ahead = ((0.1 / frame_time).round() as usize).max(1);
    tracks.iter().any(|t| {
        let n = t.speed.len();
        t.low[0] < h
            && t.speed[0] < v
            && t.speed[0] > v / 3.0
            && n > ahead
            && t.speed[1..=ahead].iter().any(|&s| s < 0.5 * t.speed[0])
    })
}

/// Returns when, between frames `start − 1` and `start`, the first foot joint came to rest: for each
/// joint in contact at `start`, the interpolated time both its height and its speed were below their
/// thresholds; the earliest of them.
fn onset(tracks: &[Track], start: usize, h: f64, v: f64) -> f64 {
    let cross = |a: f64, b: f64, limit: f64| {
        if a < limit {
            0.0
        } else if a > b {
            ((a - limit) / (a - b)).clamp(0.0, 1.0)
        } else {
            1.0
        }
    };
    tracks
        .iter()
        .filter(|t| t.low[start] < h && t.speed[start] < v)
        .map(|t| {
            let u = cross(t.low[start - 1], t.low[start], h).max(cross(
                t.speed[start - 1],
                t.speed[start],
                v,
            ));
            (start - 1) as f64 + u
        })
        .fold(start as f64, f64::min)
}

/// Returns the `[start, end)` runs of `true`, after closing gaps of at most `max_gap` frames and
/// dropping runs shorter than `min_len` that end before the clip does.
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
    let n = on.len();
    runs.retain(|&(s, e)| e - s >= min_len || (e == n && e > s));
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
    fn onset_is_when_the_first_joint_is_low_and_slow() {
        // Ankle: low already, speed falls 100 → 20 through 50: 5/8 of the way. Toe: lands later.
        let ankle = Track {
            low: vec![1.0, 1.0],
            speed: vec![100.0, 20.0],
        };
        let toe = Track {
            low: vec![9.0, 1.0],
            speed: vec![10.0, 10.0],
        };
        let t = onset(&[ankle, toe], 1, 4.0, 50.0);
        assert!((t - 0.625).abs() < 1e-12, "{t}");
    }
}
