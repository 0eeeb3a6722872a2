//! An evaluation's data and feature layout as bytes, to hand to another thread or web worker
//! that computes a part of the leave-one-out table ([`super::TablePart`]).
//!
//! The format is little-endian: the magic `MOSIGEV2`; the layout's frames (u32) and its four
//! block scales (f64); the feature length (u32); the people and the actions (a u32 count, then
//! each name as a u32 byte length and UTF-8); the grid's clips, person-major; the second takes
//! (a u32 count, then each take's person and action as u32 and its clip). A clip is its name,
//! its take label, its representative cycle's index (u32), its cycle count (u32) and every
//! cycle's features (f64).
//! Every value keeps its bits, so a table computed from a snapshot equals the original's.

use crate::motion::{FeatureScales, Layout};

use super::bytes::{Reader, Writer};
use super::{Clip, EvalData, EvalError};

const MAGIC: &[u8; 8] = b"MOSIGEV2";

/// Returns `data` and its feature `layout` as snapshot bytes ([`read_snapshot`] reads them).
pub fn write_snapshot(data: &EvalData, layout: &Layout) -> Vec<u8> {
    let cycles: usize = data.clips.iter().map(|c| c.cycles.len()).sum::<usize>()
        + data
            .second_takes
            .iter()
            .map(|t| t.2.cycles.len())
            .sum::<usize>();
    let mut w = Writer(Vec::with_capacity(64 + 8 * cycles * data.feature_len));
    w.0.extend_from_slice(MAGIC);
    w.u32(layout.frames);
    let s = layout.scales;
    for v in [s.position, s.velocity, s.yaw_rate, s.duration] {
        w.f64(v);
    }
    w.u32(data.feature_len);
    w.strings(&data.people);
    w.strings(&data.actions);
    data.clips.iter().for_each(|c| put_clip(&mut w, c));
    w.u32(data.second_takes.len());
    for (p, a, c) in &data.second_takes {
        w.u32(*p);
        w.u32(*a);
        put_clip(&mut w, c);
    }
    w.0
}

/// Reads snapshot bytes written by [`write_snapshot`]; fails, naming the byte offset and what was
/// read there, on bytes that are not a whole snapshot.
pub fn read_snapshot(bytes: &[u8]) -> Result<(EvalData, Layout), EvalError> {
    let mut r = Reader::new(bytes, MAGIC, "an evaluation snapshot")?;
    let frames = r.u32("the frame count")?;
    let mut scale = || r.f64("a block scale");
    let scales = FeatureScales {
        position: scale()?,
        velocity: scale()?,
        yaw_rate: scale()?,
        duration: scale()?,
    };
    scales
        .validate()
        .map_err(|e| EvalError::Data(format!("an evaluation snapshot: {e}")))?;
    if frames < 2 {
        return Err(r.error(&format!("a cycle of {frames} frames")));
    }
    let layout = Layout::new(frames, scales);
    let feature_len = r.u32("the feature length")?;
    if feature_len != layout.len() {
        return Err(r.error(&format!(
            "features of length {feature_len} do not fit {frames} frames ({} features)",
            layout.len()
        )));
    }
    let people = r.strings("a person's name")?;
    let actions = r.strings("an action's name")?;
    // Each clip takes at least 16 bytes.
    let grid = people.len().saturating_mul(actions.len());
    if grid.saturating_mul(16) > r.left() {
        return Err(r.error(&format!("a grid of {grid} clips cannot fit the bytes left")));
    }
    let clips = (0..grid)
        .map(|_| read_clip(&mut r, feature_len))
        .collect::<Result<Vec<_>, _>>()?;
    let takes = r.count("the second takes", 24)?;
    let second_takes = (0..takes)
        .map(|_| {
            let p = r.u32("a second take's person")?;
            let a = r.u32("a second take's action")?;
            if p >= people.len() || a >= actions.len() {
                return Err(r.error(&format!("a second take of cell ({p}, {a}) is off the grid")));
            }
            Ok((p, a, read_clip(&mut r, feature_len)?))
        })
        .collect::<Result<Vec<_>, _>>()?;
    r.finish()?;
    let data = EvalData {
        people,
        actions,
        clips,
        second_takes,
        feature_len,
    };
    Ok((data, layout))
}

fn put_clip(w: &mut Writer, c: &Clip) {
    w.str(&c.name);
    w.str(&c.take);
    w.u32(c.representative);
    w.u32(c.cycles.len());
    c.cycles.iter().flatten().for_each(|&v| w.f64(v));
}

fn read_clip(r: &mut Reader<'_>, feature_len: usize) -> Result<Clip, EvalError> {
    let name = r.string("a clip's name")?;
    let take = r.string("a clip's take")?;
    let representative = r.u32("a clip's representative cycle")?;
    let cycles = r.count("a clip's cycles", 8 * feature_len)?;
    if representative >= cycles {
        return Err(r.error(&format!(
            "clip {name}: representative cycle {representative} of {cycles}"
        )));
    }
    let values = r.take(8 * feature_len * cycles, "a clip's features")?;
    let mut all = values.chunks_exact(8).map(|b| {
        let mut a = [0; 8];
        a.copy_from_slice(b);
        f64::from_le_bytes(a)
    });
    let cycles = (0..cycles)
        .map(|_| all.by_ref().take(feature_len).collect())
        .collect();
    Ok(Clip {
        name,
        cycles,
        representative,
        take,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data() -> (EvalData, Layout) {
        let layout = Layout::new(4, FeatureScales::default());
        let g = layout.len();
        let clip = |name: &str, n: usize, seed: f64| Clip {
            name: name.into(),
            cycles: (0..n)
                .map(|k| {
                    (0..g)
                        .map(|i| seed / 3.0 + (i * (k + 1)) as f64 * 0.1)
                        .collect()
                })
                .collect(),
            take: name.replace(".bvh", ""),
            representative: n - 1,
        };
        let data = EvalData {
            people: vec!["old".into(), "ünïcode".into()],
            actions: vec!["walk".into()],
            clips: vec![clip("a.bvh", 2, 1.0), clip("b.bvh", 1, f64::MIN_POSITIVE)],
            second_takes: vec![(1, 0, clip("b2.bvh", 3, -0.0))],
            feature_len: g,
        };
        (data, layout)
    }

    #[test]
    fn snapshots_round_trip_bit_for_bit() {
        let (data, layout) = data();
        let bytes = write_snapshot(&data, &layout);
        let (back, back_layout) = read_snapshot(&bytes).unwrap();
        assert_eq!(back, data);
        assert_eq!(back_layout, layout);
        let bits = |d: &EvalData| -> Vec<u64> {
            d.clips
                .iter()
                .chain(d.second_takes.iter().map(|t| &t.2))
                .flat_map(|c| c.cycles.iter().flatten().map(|v| v.to_bits()))
                .collect()
        };
        assert_eq!(bits(&back), bits(&data));
    }

    #[test]
    fn cut_or_altered_snapshots_are_errors() {
        let (data, layout) = data();
        let bytes = write_snapshot(&data, &layout);
        for n in 0..bytes.len() {
            let e = read_snapshot(&bytes[..n]).unwrap_err().to_string();
            assert!(e.contains("snapshot"), "{n}: {e}");
        }
        let mut longer = bytes.clone();
        longer.push(0);
        let e = read_snapshot(&longer).unwrap_err().to_string();
        assert!(e.contains("1 bytes follow the end"), "{e}");
        let mut other = bytes.clone();
        other[0] = b'X';
        assert!(read_snapshot(&other)
            .unwrap_err()
            .to_string()
            .contains("not one"));
        // A huge people count.
        let mut huge = bytes.clone();
        let at = 8 + 4 + 32 + 4;
        huge[at..at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = read_snapshot(&huge).unwrap_err().to_string();
        assert!(e.contains("cannot fit"), "{e}");
    }
}
