//! The BVH writer.

use super::Bvh;
use std::fmt::Write as _;

/// Writes a [`Bvh`] as BVH text that [`parse`](super::parse) reads back to the same values.
///
/// Numbers are written in Rust's shortest round-trip form, so a parse → write → parse cycle is exact.
pub fn write(bvh: &Bvh) -> String {
    let mut out = String::with_capacity(bvh.motion.len() * 10 + bvh.joints.len() * 120);
    out.push_str("HIERARCHY\n");
    // Depth of each joint, and a stack of open joints so blocks close in the right place.
    let mut open: Vec<usize> = Vec::new();
    for (j, joint) in bvh.joints.iter().enumerate() {
        while let Some(&top) = open.last() {
            if Some(top) == joint.parent {
                break;
            }
            close(bvh, &mut out, &mut open);
        }
        let indent = "\t".repeat(open.len());
        let keyword = if joint.parent.is_none() {
            "ROOT"
        } else {
            "JOINT"
        };
        let _ = writeln!(out, "{indent}{keyword} {}", joint.name);
        let _ = writeln!(out, "{indent}{{");
        let [x, y, z] = joint.offset;
        let _ = writeln!(out, "{indent}\tOFFSET {x} {y} {z}");
        if !joint.channels.is_empty() {
            let names: Vec<&str> = joint.channels.iter().map(|c| c.name()).collect();
            let _ = writeln!(
                out,
                "{indent}\tCHANNELS {} {}",
                names.len(),
                names.join(" ")
            );
        }
        open.push(j);
    }
    while !open.is_empty() {
        close(bvh, &mut out, &mut open);
    }
    let _ = writeln!(out, "MOTION\nFrames: {}", bvh.frame_count());
    let _ = writeln!(out, "Frame Time: {}", bvh.frame_time);
    for f in 0..bvh.frame_count() {
        let mut first = true;
        for v in bvh.frame(f) {
            if !first {
                out.push(' ');
            }
            first = false;
            let _ = write!(out, "{v}");
        }
        out.push('\n');
    }
    out
}

/// Closes the innermost open joint, writing its End Site first.
fn close(bvh: &Bvh, out: &mut String, open: &mut Vec<usize>) {
    let Some(j) = open.pop() else { return };
    let indent = "\t".repeat(open.len());
    if let Some([x, y, z]) = bvh.joints[j].end_site {
        let _ = writeln!(
            out,
            "{indent}\tEnd Site\n{indent}\t{{\n{indent}\t\tOFFSET {x} {y} {z}\n{indent}\t}}"
        );
    }
    let _ = writeln!(out, "{indent}}}");
}
