//! `mosig inspect FILE.bvh [--json]`: hierarchy, channels, timing, units, up axis and the
//! canonical-joint mapping of one BVH file.

use motion_signatures::bvh::{self, Bvh};
use motion_signatures::skeleton::{self, Canonical, Derivation, Mapping, Source};
use serde::Serialize;

const USAGE: &str = "usage: mosig inspect FILE.bvh [--json]";

/// One joint of the hierarchy, for the JSON report.
#[derive(Serialize)]
struct JointRow<'a> {
    index: usize,
    name: &'a str,
    parent: Option<usize>,
    depth: usize,
    offset: [f64; 3],
    channels: Vec<&'static str>,
    end_site: Option<[f64; 3]>,
}

/// The whole report.
#[derive(Serialize)]
struct Report<'a> {
    file: &'a str,
    frames: usize,
    frame_time: f64,
    fps: f64,
    duration_s: f64,
    channel_count: usize,
    joints: Vec<JointRow<'a>>,
    mapping: &'a Mapping,
    found: Vec<&'static str>,
    derived: Vec<&'static str>,
    missing: Vec<&'static str>,
    /// What is legal but likely wrong (duplicate joint names).
    warnings: Vec<String>,
}

pub fn run(args: &[String]) -> Result<(), String> {
    let mut file = None;
    let mut json = false;
    for a in args {
        match a.as_str() {
            "--json" => json = true,
            s if s.starts_with("--") => return Err(format!("unknown option '{s}'\n{USAGE}")),
            s if file.is_none() => file = Some(s.to_owned()),
            s => return Err(format!("unexpected argument '{s}'\n{USAGE}")),
        }
    }
    let file = file.ok_or_else(|| USAGE.to_owned())?;
    let bytes = std::fs::read(&file).map_err(|e| format!("{file}: {e}"))?;
    let text = bvh::text_of(&bytes).map_err(|e| e.in_file(&file).to_string())?;
    let bvh = bvh::parse(text).map_err(|e| e.in_file(&file).to_string())?;
    let mapping = skeleton::map(&bvh).map_err(|e| format!("{file}: {e}"))?;
    let depth = depths(&bvh);
    let joints = bvh
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| JointRow {
            index: i,
            name: &j.name,
            parent: j.parent,
            depth: depth[i],
            offset: j.offset,
            channels: j.channels.iter().map(|c| c.name()).collect(),
            end_site: j.end_site,
        })
        .collect();
    let frames = bvh.frame_count();
    let is_derived = |c: Canonical| matches!(mapping.source(c), Source::Derived(_));
    let report = Report {
        file: &file,
        frames,
        frame_time: bvh.frame_time,
        fps: bvh.fps(),
        duration_s: frames as f64 * bvh.frame_time,
        channel_count: bvh.channel_count,
        joints,
        mapping: &mapping,
        found: Canonical::ALL
            .iter()
            .filter(|&&c| !is_derived(c))
            .map(|c| c.name())
            .collect(),
        derived: Canonical::ALL
            .iter()
            .filter(|&&c| is_derived(c))
            .map(|c| c.name())
            .collect(),
        // A successful mapping fills every joint; what cannot be found or derived is an error.
        missing: Vec::new(),
        warnings: bvh.warnings(),
    };
    if json {
        let s = serde_json::to_string_pretty(&report).map_err(|e| format!("{file}: {e}"))?;
        println!("{s}");
    } else {
        print_text(&report);
    }
    Ok(())
}

fn depths(bvh: &Bvh) -> Vec<usize> {
    let mut d = vec![0; bvh.joints.len()];
    for (i, j) in bvh.joints.iter().enumerate() {
        if let Some(p) = j.parent {
            d[i] = d[p] + 1;
        }
    }
    d
}

fn print_text(r: &Report<'_>) {
    println!("file: {}", r.file);
    for w in &r.warnings {
        println!("warning: {w}");
    }
    println!(
        "frames: {}  frame time: {} s  fps: {:.3}  duration: {:.3} s  channels per frame: {}",
        r.frames, r.frame_time, r.fps, r.duration_s, r.channel_count
    );
    let m = r.mapping;
    let floor = if m.floor_cm == 0.0 {
        "the file's own y = 0".to_owned()
    } else {
        format!("moved from {:.1} cm to y = 0", m.floor_cm)
    };
    println!(
        "units: {} (× {} to cm)  up axis: {:?}  stature: {:.1} cm  floor: {floor}{}",
        m.units.kind.name(),
        m.units.scale_to_cm,
        m.up,
        m.stature_cm,
        if m.mirrored {
            "  left-handed file, mirrored"
        } else {
            ""
        }
    );
    println!(
        "sides: legs by {:?}, arms by {:?}",
        m.sides.legs, m.sides.arms
    );
    println!("joints ({}):", r.joints.len());
    for j in &r.joints {
        let end = j
            .end_site
            .map(|e| format!("  End Site {:?}", e))
            .unwrap_or_default();
        println!(
            "  {:indent$}{} [{}]{}",
            "",
            j.name,
            j.channels.join(" "),
            end,
            indent = 2 * j.depth
        );
    }
    println!("canonical mapping:");
    for js in &m.joints {
        let how = match &js.source {
            Source::Joint { name, .. } => format!("'{name}'"),
            Source::EndSite { name, fraction, .. } => {
                format!("End Site of '{name}' ({:.0}% of the way)", fraction * 100.0)
            }
            Source::Derived(Derivation::Between { from, to, t }) => format!(
                "derived: {:.2} of the way {} → {}",
                t,
                from.name(),
                to.name()
            ),
            Source::Derived(Derivation::ForwardOfAnkle {
                ankle,
                forward_cm,
                down_cm,
            }) => format!(
                "derived: {forward_cm:.1} cm forward of and {down_cm:.1} cm below {}",
                ankle.name()
            ),
        };
        println!("  {:<15} {}", js.joint.name(), how);
    }
    println!(
        "found: {}  derived: {}  missing: {}",
        r.found.len(),
        if r.derived.is_empty() {
            "none".to_owned()
        } else {
            r.derived.join(", ")
        },
        if r.missing.is_empty() {
            "none".to_owned()
        } else {
            r.missing.join(", ")
        }
    );
    if !m.unused.is_empty() {
        println!("unused source joints: {}", m.unused.join(", "));
    }
}
