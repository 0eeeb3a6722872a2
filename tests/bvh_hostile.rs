//! Hostile BVH input: lying headers, very deep nesting, very long lines. Parsing must fail or
//! succeed quickly, never overflow the stack, and allocate in proportion to what the text really
//! holds. A counting allocator (per thread, so parallel tests do not mix) measures the peak.

use motion_signatures::bvh::{self, BvhErrorKind};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn track(delta: isize) {
    let _ = LIVE.try_with(|live| {
        let now = live.get() + delta;
        live.set(now);
        let _ = PEAK.try_with(|peak| peak.set(peak.get().max(now)));
    });
}

// SAFETY: every call is forwarded unchanged to the system allocator; only counters are added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc(layout);
        if !p.is_null() {
            track(layout.size() as isize);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        track(-(layout.size() as isize));
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = System.realloc(ptr, layout, new_size);
        if !p.is_null() {
            track(new_size as isize - layout.size() as isize);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Runs `work` and returns its result with the peak of extra bytes it had allocated at once.
fn peak_bytes<T>(work: impl FnOnce() -> T) -> (T, usize) {
    let base = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(base));
    let out = work();
    let peak = PEAK.with(Cell::get) - base;
    (out, peak.max(0) as usize)
}

const HEADER: &str = "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\n";

#[test]
fn lying_frame_count_allocates_nothing_by_claim() {
    for claim in ["999999999", "18446744073709551615"] {
        let text = format!("{HEADER}Frames: {claim}\nFrame Time: 0.1\n1 2 3\n4 5 6\n");
        let (result, peak) = peak_bytes(|| bvh::parse(&text));
        let e = result.expect_err("must not parse");
        assert_eq!(e.line, 8);
        assert!(
            matches!(e.kind, BvhErrorKind::FrameCount { found: 2, .. }),
            "{e}"
        );
        assert!(
            peak < 4096,
            "allocated {peak} bytes for a {}-byte file",
            text.len()
        );
    }
    // An honest claim may be reserved up front; a file that can hold it is allowed to.
    let rows = "1 2 3\n".repeat(1000);
    let text = format!("{HEADER}Frames: 1000\nFrame Time: 0.1\n{rows}");
    let (b, peak) = peak_bytes(|| bvh::parse(&text).map(|b| b.frame_count()));
    assert_eq!(b, Ok(1000));
    // The counter sees the reservation of 3000 values, and little else.
    assert!((3000 * 8..3000 * 8 + 4096).contains(&peak), "peak {peak}");
}

fn nested(depth: usize, frames: usize) -> String {
    let mut text = String::from("HIERARCHY\n");
    for i in 0..depth {
        let kw = if i == 0 { "ROOT" } else { "JOINT" };
        text += &format!("{kw} j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n");
    }
    text += "End Site\n{\nOFFSET 0 1 0\n}\n";
    text += &"}\n".repeat(depth);
    text += &format!("MOTION\nFrames: {frames}\nFrame Time: 0.1\n");
    for f in 0..frames {
        let v = if f == 0 { "0" } else { "0.01" };
        text += &vec![v; depth].join(" ");
        text.push('\n');
    }
    text
}

/// 10 000 nested joints through parse, FK and write, on the default test-thread stack.
#[test]
fn ten_thousand_deep_nesting() {
    let depth = 10_000;
    let b = bvh::parse(&nested(depth, 2)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(b.joints.len(), depth);
    assert_eq!(b.joints[depth - 1].parent, Some(depth - 2));
    assert_eq!(b.joints[depth - 1].end_site, Some([0.0, 1.0, 0.0]));
    let p = b.world_positions();
    assert_eq!(p.at(0, depth - 1), [0.0, depth as f64, 0.0]);
    // 0.01° per joint bends the chain into an arc of total turn 100°: the tip stays finite and
    // closer to the root than the straight chain.
    let tip = p.at(1, depth - 1);
    assert!(tip.iter().all(|v| v.is_finite()));
    assert!(tip[1] < depth as f64 - 1.0 && tip[0] < -1.0, "{tip:?}");
    let written = bvh::write(&b);
    assert!(
        written.len() < 300 * depth + 2 * 6 * depth,
        "{}",
        written.len()
    );
    let again = bvh::parse(&written).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(again.motion, b.motion);
    assert_eq!(again.world_positions(), p);
    drop((b, again));

    // Unclosed at that depth: a plain located error.
    let text = nested(depth, 1);
    let cut = text.replacen(&"}\n".repeat(depth), &"}\n".repeat(depth - 3), 1);
    let e = bvh::parse(&cut).unwrap_err();
    assert!(
        e.to_string()
            .ends_with("(joint 'j2'): MOTION reached with 3 blocks still open (missing '}')"),
        "{e}"
    );
}

#[test]
fn hundred_thousand_deep_parse_and_fk() {
    let b = bvh::parse(&nested(100_000, 1)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(b.world_positions().at(0, 99_999), [0.0, 100_000.0, 0.0]);
}

/// A 128 MB line of spaces inside a frame row, then the same length of digits as one value.
#[test]
fn very_long_lines() {
    const LONG: usize = 128 << 20;
    let mut text = format!("{HEADER}Frames: 2\nFrame Time: 0.1\n1 2 3\n4");
    text.extend(std::iter::repeat(' ').take(LONG));
    text += "5 6\n";
    let (b, peak) = peak_bytes(|| bvh::parse(&text));
    let b = b.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(b.motion, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    assert!(peak < 64 << 10, "peak {peak} bytes");
    drop(text);

    let mut text = format!("{HEADER}Frames: 1\nFrame Time: 0.1\n1 2 ");
    text.extend(std::iter::repeat('7').take(LONG));
    text.push('\n');
    let (e, peak) = peak_bytes(|| bvh::parse(&text));
    let e = e.unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "line 10, column 5 (joint 'Hips'): value '{}…' is not a finite number",
            "7".repeat(40)
        )
    );
    assert!(peak < 64 << 10, "peak {peak} bytes");
    drop(text);

    // A 16 MB name is kept (it is the text), and an error about it is short.
    let name = "n".repeat(16 << 20);
    let text = format!("HIERARCHY\nROOT {name}\nOFFSET 0 0 0\n");
    let e = bvh::parse(&text).unwrap_err();
    assert!(e.to_string().len() < 200, "{}", e.to_string().len());
}

/// Many channel-less joints times many frames would make FK output far larger than the file.
#[test]
fn joint_frames_beyond_the_file_size_are_refused() {
    let joints = 2000;
    let frames = 2000;
    let mut text = String::from("HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n");
    for i in 0..joints - 1 {
        text += &format!("JOINT j{i}\n{{\nOFFSET 0 0 0\n}}\n");
    }
    text += &format!("}}\nMOTION\nFrames: {frames}\nFrame Time: 0.1\n");
    text += &"0\n".repeat(frames);
    let e = bvh::parse(&text).unwrap_err();
    assert!(
        matches!(
            e.kind,
            BvhErrorKind::TooLarge {
                joints: 2000,
                frames: 2000,
                ..
            }
        ),
        "{e}"
    );
    assert!(e
        .to_string()
        .contains("2000 joints × 2000 frames exceeds the limit of"));
}
