//! BVH reader, writer and forward kinematics on small hand-written fixtures: every grammar quirk,
//! exact FK values worked out by hand, and every kind of bad input with its located message.

use motion_signatures::bvh::{self, Bvh, BvhErrorKind, Channel};

const RIG: &str = include_str!("fixtures/bvh_rig.bvh");
const RIG_QUIRKS: &str = include_str!("fixtures/bvh_rig_quirks.bvh");

fn parse(text: &str) -> Bvh {
    bvh::parse(text).unwrap_or_else(|e| panic!("{e}"))
}

/// Returns the error message for `text`, which must not parse.
fn error(text: &str) -> String {
    match bvh::parse(text) {
        Ok(_) => panic!("parsed but should not:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Returns `RIG` with `from` replaced once by `to` (which must occur).
fn edit(from: &str, to: &str) -> String {
    assert!(RIG.contains(from), "fixture lacks {from:?}");
    RIG.replacen(from, to, 1)
}

/// Returns the first `n` lines of `RIG`.
fn first_lines(n: usize) -> String {
    RIG.lines().take(n).map(|l| format!("{l}\n")).collect()
}

fn assert_close(got: [f64; 3], want: [f64; 3], what: &str) {
    for k in 0..3 {
        assert!(
            (got[k] - want[k]).abs() < 1e-9,
            "{what}: got {got:?}, want {want:?}"
        );
    }
}

/// Clears the lines joints were declared on, which differ between equivalent texts.
fn without_lines(mut b: Bvh) -> Bvh {
    b.joints.iter_mut().for_each(|j| j.line = 0);
    b
}

#[test]
fn rig_hierarchy_and_channel_layout() {
    let b = parse(RIG);
    let names: Vec<&str> = b.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "mixamorig:Hips",
            "Spine",
            "Neck",
            "Left Arm",
            "Left Hand",
            "Prop",
            "Blade"
        ]
    );
    let parents: Vec<Option<usize>> = b.joints.iter().map(|j| j.parent).collect();
    assert_eq!(
        parents,
        [None, Some(0), Some(1), Some(0), Some(3), None, Some(5)]
    );
    let firsts: Vec<usize> = b.joints.iter().map(|j| j.first_channel).collect();
    assert_eq!(firsts, [0, 6, 9, 15, 18, 19, 21]);
    assert_eq!(b.channel_count, 21);
    use Channel::*;
    assert_eq!(b.joints[1].channels, [Xrotation, Zrotation, Yrotation]);
    assert_eq!(b.joints[3].channels, [Xposition, Yposition, Zposition]);
    assert_eq!(b.joints[5].channels, [Zposition, Xrotation]);
    assert!(b.joints[6].channels.is_empty());
    assert_eq!(b.joints[2].end_site, Some([0.0, 2.0, 0.0]));
    assert_eq!(b.joints[4].end_site, Some([0.0, 0.0, 3.0]));
    assert_eq!(b.joints[1].offset, [0.0, 10.0, 0.0]);
    assert_eq!(b.joints[5].offset, [100.0, 0.0, 0.0]);
    assert_eq!(b.joints[1].line, 6);
    assert_eq!(b.joint_index("Left Hand"), Some(4));
    assert_eq!(b.children(0).collect::<Vec<_>>(), [1, 3]);
    assert_eq!(b.frame_count(), 3);
    assert_eq!(b.frame_time, 0.5);
    assert_eq!(b.fps(), 2.0);
    assert_eq!(b.frame(1)[3], 90.0);
    assert_eq!(b.frame(2)[19], -2.5);
}

/// World positions worked out by hand. Frame 1 turns the first root 90° about Z (x, y, z) →
/// (−y, x, z); frame 2 turns Spine by Xrotation 90 then Zrotation 90 in its file order XZY.
#[test]
fn rig_world_positions_by_hand() {
    let p = parse(RIG).world_positions();
    assert_eq!((p.frames, p.joints), (3, 7));
    let h = std::f64::consts::SQRT_2 * 2.0;
    let want: [[[f64; 3]; 7]; 3] = [
        [
            [0.0, 0.0, 0.0],
            [0.0, 10.0, 0.0],
            // Neck's zero position channels replace its OFFSET (0 5 0).
            [0.0, 10.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [100.0, 0.0, 0.0],
            [100.0, 4.0, 0.0],
        ],
        [
            [1.0, 2.0, 3.0],
            [-9.0, 2.0, 3.0],
            [-14.0, 2.0, 3.0],
            // Left Arm's position (2 0 0) replaces OFFSET (1 0 0) and turns with the root.
            [1.0, 4.0, 3.0],
            [1.0, 4.0, 4.0],
            // The second root: Zposition 7 replaces z, Xrotation 45 turns Blade's (0 4 0).
            [100.0, 0.0, 7.0],
            [100.0, h, 7.0 + h],
        ],
        [
            [0.0, 0.0, 0.0],
            [0.0, 10.0, 0.0],
            // Intrinsic XZY: Rx(90)·Rz(90)·(0 5 0) = Rx(90)·(−5 0 0) = (−5 0 0).
            [-5.0, 10.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [100.0, 0.0, -2.5],
            [100.0, 4.0, -2.5],
        ],
    ];
    for (f, frame) in want.iter().enumerate() {
        for (j, &w) in frame.iter().enumerate() {
            assert_close(p.at(f, j), w, &format!("frame {f} joint {j}"));
        }
        assert_eq!(p.frame(f).len(), 7);
    }
    // Extrinsic composition (Rz(90)·Rx(90)) would put Neck at (0 10 5): make sure it does not.
    let neck = p.at(2, 2);
    assert!((neck[2] - 5.0).abs() > 1.0 && (neck[0] + 5.0).abs() < 1e-9);
}

/// BOM, CRLF, a lone CR, LF, tabs, trailing spaces, lower/upper-case keywords, `{` on the
/// JOINT/ROOT/End Site line and before OFFSET, `}` after OFFSET, `.5`/`5.`/exponent/`+` numbers,
/// no CHANNELS line on Blade, `Frames:3`, `FRAME TIME:`, blank lines in the motion.
#[test]
fn quirks_file_reads_as_the_plain_one() {
    assert!(RIG_QUIRKS.starts_with('\u{feff}') && RIG_QUIRKS.contains("\r\n"));
    assert!(
        RIG_QUIRKS.contains("Neck\r\t\t{"),
        "lone CR lost from fixture"
    );
    assert_eq!(without_lines(parse(RIG_QUIRKS)), without_lines(parse(RIG)));
    assert_eq!(
        parse(RIG_QUIRKS).world_positions(),
        parse(RIG).world_positions()
    );
}

/// Every whitespace variant of the plain rig must read the same.
#[test]
fn whitespace_variants_read_the_same() {
    let plain = without_lines(parse(RIG));
    let variants = [
        RIG.replace('\n', "\r\n"),
        RIG.replace('\n', "\r"),
        format!("\u{feff}{RIG}"),
        RIG.replace('\t', "    "),
        RIG.replace(' ', "\t \t"),
        RIG.replace('\n', "  \t\n"),
        RIG.replace('\n', "\n\n"),
        RIG.replace("0 0", "0\u{a0}0").replace("1 2", "1\u{3000}2"),
        RIG.replace("Frames: 3", "Frames 3")
            .replace("Frame Time: 0.5", "Frame Time:0.5"),
        format!("\n\n  {RIG}\n\n"),
    ];
    for (i, v) in variants.iter().enumerate() {
        match bvh::parse(v) {
            Ok(b) => assert_eq!(without_lines(b), plain, "variant {i}"),
            Err(e) => panic!("variant {i}: {e}"),
        }
    }
}

#[test]
fn numbers_in_every_form() {
    let row = "-1.5 .5 5. 1e-3 +2E+2 -0 1.25e1 0.000001 123456789012345678901234 1e-30 7";
    let text = format!(
        "HIERARCHY\nROOT a\n{{\nOFFSET 0 0 0\nCHANNELS 11 {}\n}}\nMOTION\nFrames: 1\nFrame Time: 1e-2\n{row}\n",
        ["Xrotation"; 11].join(" ")
    );
    let b = parse(&text);
    let want: Vec<f64> = row.split(' ').map(|s| s.parse().unwrap()).collect();
    assert_eq!(b.motion.len(), 11);
    for (g, w) in b.motion.iter().zip(&want) {
        assert_eq!(g.to_bits(), w.to_bits());
    }
    assert!(b.motion[5].is_sign_negative());
    assert_eq!(b.frame_time, 0.01);
}

#[test]
fn zero_frames_is_an_empty_motion() {
    let text = edit("Frames: 3", "Frames: 0");
    let text = &text[..text.find("Frame Time: 0.5").unwrap() + 16];
    let b = parse(text);
    assert_eq!(b.frame_count(), 0);
    assert!(b.motion.is_empty());
    assert_eq!(b.world_positions().data.len(), 0);
}

#[test]
fn write_then_parse_is_exact() {
    for text in [RIG, RIG_QUIRKS] {
        let b = parse(text);
        let again = parse(&bvh::write(&b));
        assert_eq!(without_lines(again.clone()), without_lines(b.clone()));
        assert_eq!(again.world_positions(), b.world_positions());
        // Writing is a fixed point after one round.
        assert_eq!(bvh::write(&again), bvh::write(&b));
    }
}

#[test]
fn extreme_numbers_are_written_short_and_exact() {
    let values = [
        1e300,
        -1e-300,
        5e-324,
        f64::MAX,
        f64::MIN_POSITIVE,
        1e16,
        9_999_999_999_999_998.0,
        1e-5,
        -0.000_012_34,
        0.1 + 0.2,
        -0.0,
    ];
    let names = vec!["Xrotation"; values.len()].join(" ");
    let row: Vec<String> = values.iter().map(|v| format!("{v:e}")).collect();
    let text = format!(
        "HIERARCHY\nROOT a\n{{\nOFFSET 1e300 -1e-300 5e-324\nCHANNELS {} {names}\n}}\nMOTION\n\
         Frames: 1\nFrame Time: 1e-5\n{}\n",
        values.len(),
        row.join(" ")
    );
    let b = parse(&text);
    let written = bvh::write(&b);
    assert!(written.len() < 400, "{written}");
    let again = parse(&written);
    assert_eq!(again.frame_time.to_bits(), 1e-5f64.to_bits());
    assert_eq!(again.joints[0].offset, [1e300, -1e-300, 5e-324]);
    let bits = |m: &[f64]| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&again.motion), bits(&values));
    assert!(written.contains(" 1e16 ") && written.contains(" 0.00001 "));
}

/// Builds an awkward hierarchy in code: children out of DFS order, a name ending in `{`, channel
/// slots not in joint order. The writer must still give a file that reads back to the same motion.
#[test]
fn writer_handles_hand_built_hierarchies() {
    let mut b = parse(RIG);
    // Swap the column blocks of Spine (6..9) and Left Hand (18) by moving Left Hand first.
    let cc = b.channel_count;
    let mut motion = Vec::with_capacity(b.motion.len());
    for f in 0..b.frame_count() {
        let row = b.frame(f);
        let mut r = row.to_vec();
        r.remove(18);
        r.insert(0, row[18]);
        motion.extend(r);
    }
    for j in &mut b.joints {
        if j.name == "Left Hand" {
            j.first_channel = 0;
        } else if j.first_channel < 18 {
            j.first_channel += 1;
        }
    }
    b.motion = motion;
    b.joints[6].name = "Blade {".into();
    let written = bvh::write(&b);
    let again = parse(&written);
    assert_eq!(again.channel_count, cc);
    assert_eq!(again.joints[6].name, "Blade {");
    assert_eq!(again.world_positions(), parse(RIG).world_positions());
}

#[test]
fn deep_hierarchy_is_written_with_bounded_indent() {
    let depth = 200;
    let mut text = String::from("HIERARCHY\n");
    for i in 0..depth {
        let kw = if i == 0 { "ROOT" } else { "JOINT" };
        text += &format!("{kw} j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n");
    }
    text += &"}\n".repeat(depth);
    text += &format!(
        "MOTION\nFrames: 1\nFrame Time: 0.1\n{}\n",
        vec!["0"; depth].join(" ")
    );
    let b = parse(&text);
    let written = bvh::write(&b);
    let hierarchy = &written[..written.find("MOTION").unwrap()];
    assert!(hierarchy.lines().all(|l| l.len() < 60));
    assert!(hierarchy.lines().any(|l| l.starts_with(&"\t".repeat(32))));
    assert_eq!(without_lines(parse(&written)), without_lines(b));
}

// ---- bad input: every error is located and reads well ----

#[test]
fn empty_and_not_bvh() {
    for text in ["", "   \n\t\r\n"] {
        assert_eq!(
            error(text),
            "line 1: the file is empty (a BVH file starts with HIERARCHY)"
        );
    }
    assert_eq!(
        error(&edit("HIERARCHY\n", "")),
        "line 1, column 1: not a BVH file: expected HIERARCHY, found 'ROOT'"
    );
    assert_eq!(
        error("\n  {\"json\": true}"),
        "line 2, column 3: not a BVH file: expected HIERARCHY, found '{\"json\":'"
    );
}

#[test]
fn braces() {
    assert_eq!(
        error(&edit("\tJOINT Spine\n\t{\n", "\tJOINT Spine\n")),
        "line 7, column 3 (joint 'Spine'): expected '{', found 'OFFSET'"
    );
    assert_eq!(
        error(&edit("ROOT Prop", "}\nROOT Prop")),
        "line 35, column 1: unbalanced '}': no joint or End Site block is open"
    );
    assert_eq!(
        error(&edit("}\nMOTION", "MOTION")),
        "line 44, column 1 (joint 'Prop'): MOTION reached with 1 block still open (missing '}')"
    );
    assert_eq!(
        error(&edit("\t\t\tOFFSET 0 5 0", "\t\t{\n\t\t\tOFFSET 0 5 0")),
        "line 12, column 3 (joint 'Neck'): expected JOINT, End Site, OFFSET, CHANNELS or '}', \
         found '{'"
    );
}

#[test]
fn misplaced_keywords() {
    assert_eq!(
        error(&edit("ROOT Prop", "JOINT Prop")),
        "line 35, column 1: expected ROOT or MOTION, found 'JOINT'"
    );
    assert_eq!(
        error(&edit("\tJOINT Spine", "\tROOT Spine")),
        "line 6, column 2 (joint 'mixamorig:Hips'): expected JOINT, End Site, OFFSET, CHANNELS \
         or '}', found 'ROOT'"
    );
    assert_eq!(
        error(&edit("\t\tOFFSET 0 10 0", "\t\tOFSET 0 10 0")),
        "line 8, column 3 (joint 'Spine'): expected JOINT, End Site, OFFSET, CHANNELS or '}', \
         found 'OFSET'"
    );
    assert_eq!(
        error(&edit("\t\t\t\tOFFSET 0 2 0", "\t\t\t\tCHANNELS 1 Xrotation")),
        "line 16, column 5 (joint 'Neck'): expected OFFSET or '}' inside End Site, found 'CHANNELS'"
    );
    assert_eq!(
        error(&edit("\t\t\t\tOFFSET 0 2 0", "\t\t\t\tJOINT x")),
        "line 16, column 5 (joint 'Neck'): expected OFFSET or '}' inside End Site, found 'JOINT'"
    );
    assert_eq!(
        error(&edit("\t\t\tEnd Site\n", "\t\t\tEnd Sight\n")),
        "line 14, column 4 (joint 'Neck'): expected End Site, found 'End'"
    );
    assert_eq!(
        error(&edit("ROOT Prop", "ROOT")),
        "line 35, column 1: joint has no name"
    );
    assert_eq!(
        error(&edit("\tJOINT Spine", "\tJOINT  {")),
        "line 6, column 2: joint has no name"
    );
    assert_eq!(
        error(&edit("MOTION\n", "MOTION\nHIERARCHY\n")),
        "line 46, column 1: expected Frames:, found 'HIERARCHY'"
    );
}

#[test]
fn channels() {
    assert_eq!(
        error(&edit(
            "CHANNELS 3 Xrotation Zrotation",
            "CHANNELS 3 Xrotation Zrotaton"
        )),
        "line 9, column 24 (joint 'Spine'): unknown channel 'Zrotaton' (expected Xposition, \
         Yposition, Zposition, Xrotation, Yrotation or Zrotation)"
    );
    assert_eq!(
        error(&edit("CHANNELS 3 Xrotation", "CHANNELS 2 Xrotation")),
        "line 9, column 12 (joint 'Spine'): CHANNELS declares 2 but lists 3 channel names"
    );
    assert_eq!(
        error(&edit("CHANNELS 3 Xrotation", "CHANNELS 4 Xrotation")),
        "line 9, column 12 (joint 'Spine'): CHANNELS declares 4 but lists 3 channel names"
    );
    assert_eq!(
        error(&edit("CHANNELS 3 Xrotation", "CHANNELS three Xrotation")),
        "line 9, column 12 (joint 'Spine'): not a number: 'three'"
    );
    assert_eq!(
        error(&edit(
            "\t\tCHANNELS 0\n",
            "\t\tCHANNELS 0\n\t\tCHANNELS 1 Xrotation\n"
        )),
        "line 43, column 3 (joint 'Blade'): expected one CHANNELS line per joint, found 'CHANNELS'"
    );
    assert_eq!(
        error(&edit("\t\tCHANNELS 0\n", "\t\tCHANNELS\n")),
        "line 42 (joint 'Blade'): line ends early: expected a channel count after CHANNELS"
    );
    let no_channels =
        "HIERARCHY\nROOT A\n{\n\tOFFSET 0 0 0\n}\nMOTION\nFrames: 0\nFrame Time: 0.1\n";
    assert_eq!(
        error(no_channels),
        "line 6: the hierarchy declares no channels"
    );
}

#[test]
fn offsets_and_numbers() {
    assert_eq!(
        error(&edit("\t\tOFFSET 0 10 0", "\t\tOFFSET 0 1O 0")),
        "line 8, column 12 (joint 'Spine'): not a number: '1O'"
    );
    assert_eq!(
        error(&edit("\t\tOFFSET 0 10 0", "\t\tOFFSET 0 10")),
        "line 8, column 14 (joint 'Spine'): line ends early: expected three numbers after OFFSET"
    );
    assert_eq!(
        error(&edit("\t\tOFFSET 0 10 0", "\t\tOFFSET 0 inf 0")),
        "line 8, column 12 (joint 'Spine'): value 'inf' is not a finite number"
    );
    let row = "0 0 0 0 0 0  0 0 0  0 0 0 0 0 0  0 0 0  0  0 0";
    let bad = |value: &str, index: usize| {
        let mut v: Vec<&str> = row.split_whitespace().collect();
        v[index] = value;
        edit(row, &v.join(" "))
    };
    assert_eq!(
        error(&bad("zero", 19)),
        "line 48, column 39 (joint 'Prop'): not a number: 'zero'"
    );
    assert_eq!(
        error(&bad("nan", 6)),
        "line 48, column 13 (joint 'Spine'): value 'nan' is not a finite number"
    );
    assert_eq!(
        error(&bad("-inf", 0)),
        "line 48, column 1 (joint 'mixamorig:Hips'): value '-inf' is not a finite number"
    );
    assert_eq!(
        error(&bad("1e999", 18)),
        "line 48, column 37 (joint 'Left Hand'): value '1e999' is not a finite number"
    );
    assert_eq!(
        error(&bad("1,5", 20)),
        "line 48, column 41 (joint 'Prop'): not a number: '1,5'"
    );
    let long = "9".repeat(500);
    assert_eq!(
        error(&bad(&format!("x{long}"), 1)),
        format!(
            "line 48, column 3 (joint 'mixamorig:Hips'): not a number: 'x{}…'",
            "9".repeat(39)
        )
    );
}

#[test]
fn motion_header() {
    for (time, shown) in [("0", "0"), ("-0.1", "-0.1"), ("-0", "-0")] {
        assert_eq!(
            error(&edit("Frame Time: 0.5", &format!("Frame Time: {time}"))),
            format!("line 47, column 13: Frame Time must be a positive number of seconds, found {shown}")
        );
    }
    assert_eq!(
        error(&edit("Frame Time: 0.5", "Frame Time: NaN")),
        "line 47, column 13: value 'NaN' is not a finite number"
    );
    assert_eq!(
        error(&edit("Frame Time: 0.5", "Frame Time: fast")),
        "line 47, column 13: not a number: 'fast'"
    );
    assert_eq!(
        error(&edit("Frame Time: 0.5", "Frame Tim: 0.5")),
        "line 47, column 1: expected Frame Time:, found 'Frame'"
    );
    assert_eq!(
        error(&edit("Frame Time: 0.5", "Frame Time:")),
        "line 47, column 12: line ends early: expected a value after Frame Time:"
    );
    assert_eq!(
        error(&edit("Frame Time: 0.5", "Frame Time: 0.5 0.5")),
        "line 47, column 17: expected one value after Frame Time:, found '0.5'"
    );
    assert_eq!(
        error(&edit("Frames: 3", "Frames: three")),
        "line 46, column 9: not a number: 'three'"
    );
    for count in ["-1", "2.5", "1e3"] {
        assert_eq!(
            error(&edit("Frames: 3", &format!("Frames: {count}"))),
            format!("line 46, column 9: Frames: '{count}' is not a frame count (expected a whole number ≥ 0)")
        );
    }
    // Frame times no recording has: refused, naming the line and the range accepted.
    for time in ["1e-310", "1e-6", "1e300", "11"] {
        let e = error(&edit("Frame Time: 0.5", &format!("Frame Time: {time}")));
        assert!(
            e.starts_with("line 47, column 13: Frame Time ")
                && e.contains("is implausible: expected 0.00001 to 10 s"),
            "{e}"
        );
    }
    for time in ["0.00001", "10", "0.008333"] {
        parse(&edit("Frame Time: 0.5", &format!("Frame Time: {time}")));
    }
    assert_eq!(
        error(&edit("Frames: 3", "Framez: 3")),
        "line 46, column 1: expected Frames:, found 'Framez:'"
    );
}

#[test]
fn frame_rows() {
    assert_eq!(
        error(&edit("Frames: 3", "Frames: 4")),
        "line 46, column 9: header says Frames: 4 but the file holds 3 frame rows"
    );
    assert_eq!(
        error(&edit("Frames: 3", "Frames: 2")),
        "line 46, column 9: header says Frames: 2 but the file holds 3 frame rows"
    );
    assert_eq!(
        error(&edit("  90  7 45\n", "  90  7\n")),
        "line 49: frame 2 has 20 values, expected 21 (one per channel)"
    );
    assert_eq!(
        error(&edit("  90  7 45\n", "  90  7 45 0\n")),
        "line 49: frame 2 has 22 values, expected 21 (one per channel)"
    );
    let e = bvh::parse(&edit("Frames: 3", "Frames: 4")).unwrap_err();
    assert_eq!(
        e.kind,
        BvhErrorKind::FrameCount {
            declared: 4,
            found: 3
        }
    );
    assert_eq!(
        e.in_file("walk.bvh").to_string(),
        "walk.bvh: line 46, column 9: header says Frames: 4 but the file holds 3 frame rows"
    );
}

#[test]
fn file_ends_early() {
    assert_eq!(
        error(&first_lines(13)),
        "line 13 (joint 'Neck'): end of file reached with 3 blocks still open (missing '}')"
    );
    assert_eq!(
        error(&first_lines(14)),
        "line 14 (joint 'Neck'): file ends early: expected '{'"
    );
    assert_eq!(
        error(&first_lines(1)),
        "line 1: file ends early: expected ROOT"
    );
    assert_eq!(
        error(&first_lines(44)),
        "line 44: file ends early: expected MOTION"
    );
    assert_eq!(
        error(&first_lines(45)),
        "line 45: file ends early: expected Frames:"
    );
    assert_eq!(
        error(&first_lines(46)),
        "line 46: file ends early: expected Frame Time:"
    );
    assert_eq!(
        error(&first_lines(47)),
        "line 46, column 9: header says Frames: 3 but the file holds 0 frame rows"
    );
    assert_eq!(
        error("HIERARCHY\nMOTION\n"),
        "line 2, column 1: expected ROOT, found 'MOTION'"
    );
}

#[test]
fn the_encoding_of_text_that_is_not_utf8_is_named() {
    assert_eq!(bvh::text_of(RIG.as_bytes()).unwrap(), RIG);
    let le: Vec<u8> = RIG.encode_utf16().flat_map(u16::to_le_bytes).collect();
    let be: Vec<u8> = RIG.encode_utf16().flat_map(u16::to_be_bytes).collect();
    for (bytes, name) in [
        ([&[0xFF, 0xFE][..], &le].concat(), "UTF-16LE"),
        ([&[0xFE, 0xFF][..], &be].concat(), "UTF-16BE"),
        (le.clone(), "UTF-16LE"),
        (be.clone(), "UTF-16BE"),
    ] {
        let e = bvh::text_of(&bytes).unwrap_err();
        assert!(matches!(e.kind, BvhErrorKind::Encoding { .. }), "{e}");
        assert_eq!(
            e.in_file("a.bvh").to_string(),
            format!("a.bvh: line 1: the file is {name} text, not UTF-8 text (save it as UTF-8)")
        );
    }
    let latin1 = [RIG.as_bytes(), b"\n\xe9\n"].concat();
    let e = bvh::text_of(&latin1).unwrap_err().to_string();
    assert!(
        e.contains("not valid UTF-8")
            && e.starts_with(&format!("line {}", RIG.lines().count() + 2)),
        "{e}"
    );
}

#[test]
fn duplicate_joint_names_are_warned_about() {
    assert!(parse(RIG).warnings().is_empty());
    let names: Vec<String> = parse(RIG).joints.iter().map(|j| j.name.clone()).collect();
    let twice = RIG.replacen(
        &format!("JOINT {}", names[2]),
        &format!("JOINT {}", names[1]),
        1,
    );
    let warnings = parse(&twice).warnings();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains(&format!(
            "'{}' is used by 2 joints (indices 1, 2)",
            names[1]
        )),
        "{warnings:?}"
    );
}

#[test]
fn a_name_shared_by_many_joints_is_one_warning_listing_the_first_few() {
    // A chain of a root and 11 joints all named "Same", one frame of zeros.
    let joints = 11;
    let mut same = String::from("HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n");
    for _ in 0..joints {
        same.push_str("JOINT Same\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n");
    }
    same.push_str("End Site\n{\nOFFSET 0 1 0\n}\n");
    same.push_str(&"}\n".repeat(joints + 1));
    same.push_str(&format!(
        "MOTION\nFrames: 1\nFrame Time: 0.04\n{}\n",
        vec!["0"; 6 + 3 * joints].join(" ")
    ));
    let warnings = parse(&same).warnings();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains(&format!(
            "'Same' is used by {joints} joints (indices 1, 2, 3, 4, 5, 6, 7, 8, …)"
        )),
        "{warnings:?}"
    );
}
