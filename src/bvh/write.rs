//! The BVH writer.

use super::Bvh;
use std::fmt::Write as _;

/// Deepest indentation written; deeper joints stay at this depth, so the output stays linear in
/// size however deep the hierarchy is.
const MAX_INDENT: usize = 32;

/// Writes a [`Bvh`] as BVH text that [`parse`](super::parse) reads back to the same values.
///
/// Numbers are written in Rust's shortest round-trip form (plain, or with an exponent below 1e-5
/// and from 1e16 up, so no number takes more than 24 characters), so a parse → write → parse
/// cycle is exact. Joints are written depth first from each root, children in index order; for a parsed
/// file that is its own order. A hand-built [`Bvh`] is written the same way: the frame rows
/// follow the written joint order, a parent index that does not come before its child makes the
/// joint a root, and channel values outside a frame row are written as 0. Names are written as
/// they are, so they should not hold line breaks or start or end with whitespace.
pub fn write(bvh: &Bvh) -> String {
    let order = depth_first(bvh);
    let mut out = String::with_capacity(bvh.motion.len() * 10 + bvh.joints.len() * 120);
    out.push_str("HIERARCHY\n");
    // Joints whose blocks are open, innermost last.
    let mut open: Vec<usize> = Vec::new();
    for &j in &order {
        let joint = &bvh.joints[j];
        let parent = parent_of(bvh, j);
        while let Some(&top) = open.last() {
            if Some(top) == parent {
                break;
            }
            close(bvh, &mut out, &mut open);
        }
        let indent = indent(open.len());
        let keyword = if parent.is_none() { "ROOT" } else { "JOINT" };
        let _ = write!(out, "{indent}{keyword} {}", joint.name);
        // The reader strips one `{` ending a name line, so such a name gets its brace there.
        if joint.name.ends_with('{') {
            out.push_str(" {\n");
        } else {
            let _ = write!(out, "\n{indent}{{\n");
        }
        let _ = write!(out, "{indent}\tOFFSET");
        put_numbers(&mut out, &joint.offset);
        if !joint.channels.is_empty() {
            let _ = write!(out, "{indent}\tCHANNELS {}", joint.channels.len());
            for c in &joint.channels {
                out.push(' ');
                out.push_str(c.name());
            }
            out.push('\n');
        }
        open.push(j);
    }
    while !open.is_empty() {
        close(bvh, &mut out, &mut open);
    }
    let frames = bvh.frame_count();
    let _ = writeln!(out, "MOTION\nFrames: {frames}");
    out.push_str("Frame Time: ");
    put_number(&mut out, bvh.frame_time);
    out.push('\n');
    // Value positions within a row, in written order.
    let columns: Vec<usize> = order
        .iter()
        .flat_map(|&j| {
            let joint = &bvh.joints[j];
            (0..joint.channels.len()).map(move |k| joint.first_channel.saturating_add(k))
        })
        .collect();
    let in_order = columns.iter().enumerate().all(|(i, &c)| i == c);
    for f in 0..frames {
        let row = bvh.frame(f);
        let mut first = true;
        let mut put = |v: f64| {
            if !first {
                out.push(' ');
            }
            first = false;
            put_number(&mut out, v);
        };
        if in_order && columns.len() == row.len() {
            row.iter().for_each(|&v| put(v));
        } else {
            columns
                .iter()
                .for_each(|&c| put(row.get(c).copied().unwrap_or(0.0)));
        }
        out.push('\n');
    }
    out
}

/// Returns the parent of `j` when it is a valid earlier joint.
fn parent_of(bvh: &Bvh, j: usize) -> Option<usize> {
    bvh.joints[j].parent.filter(|&p| p < j)
}

/// Returns the joint indices in depth-first order from each root (children in index order).
fn depth_first(bvh: &Bvh) -> Vec<usize> {
    let n = bvh.joints.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut roots = Vec::new();
    for j in 0..n {
        match parent_of(bvh, j) {
            Some(p) => children[p].push(j),
            None => roots.push(j),
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut stack: Vec<usize> = roots.into_iter().rev().collect();
    while let Some(j) = stack.pop() {
        order.push(j);
        stack.extend(children[j].iter().rev());
    }
    order
}

/// Appends a number in its shortest round-trip form.
fn put_number(out: &mut String, v: f64) {
    let a = v.abs();
    if a == 0.0 || (1e-5..1e16).contains(&a) || !a.is_finite() {
        let _ = write!(out, "{v}");
    } else {
        let _ = write!(out, "{v:e}");
    }
}

/// Appends ` x y z` and a line break.
fn put_numbers(out: &mut String, v: &[f64; 3]) {
    for &x in v {
        out.push(' ');
        put_number(out, x);
    }
    out.push('\n');
}

fn indent(depth: usize) -> String {
    "\t".repeat(depth.min(MAX_INDENT))
}

/// Closes the innermost open joint, writing its End Site first.
fn close(bvh: &Bvh, out: &mut String, open: &mut Vec<usize>) {
    let Some(j) = open.pop() else { return };
    let indent = indent(open.len());
    if let Some(tip) = bvh.joints[j].end_site {
        let _ = write!(out, "{indent}\tEnd Site\n{indent}\t{{\n{indent}\t\tOFFSET");
        put_numbers(out, &tip);
        let _ = writeln!(out, "{indent}\t}}");
    }
    let _ = writeln!(out, "{indent}}}");
}
