//! `mosig cycles FILE.bvh [--frames N] [--json] [--export OUT.bvh]`: the gait cycles of one clip —
//! strikes, contacts, every complete cycle, the representative one — and its export as BVH.

use motion_signatures::bvh;
use motion_signatures::cycle::{
    ClipKind, Contact, CycleError, CycleOptions, Foot, Footing, GroundFit, Skipped, Strike,
    MAX_CLOSURE, MAX_CYCLES,
};
use motion_signatures::motion::{BvhExport, ClipFeatures, FeatureScales, MotionError, Playback};
use motion_signatures::skeleton::Motion;
use serde::Serialize;

const USAGE: &str = "usage: mosig cycles FILE.bvh [--frames N] [--json] [--export OUT.bvh]";

#[derive(Serialize)]
struct CycleRow<'a> {
    index: usize,
    start_frame: f64,
    end_frame: f64,
    start_s: f64,
    duration_s: f64,
    right_strike_phase: f64,
    read_from: Foot,
    span_frames: [f64; 2],
    travel_cm: f64,
    closure_cm: f64,
    closure_bound_cm: f64,
    wrapped: bool,
    representative: bool,
    mpjpe_to_representative_cm: f64,
    contacts: &'a [Contact],
}

#[derive(Serialize)]
struct ExportReport {
    file: String,
    frames: usize,
    frame_time: f64,
    max_fk_error_cm: f64,
    bone_error_before_cm: f64,
    bone_error_after_cm: f64,
}

#[derive(Serialize)]
struct Report<'a> {
    file: &'a str,
    frames: usize,
    fps: f64,
    duration_s: f64,
    leg_length_cm: f64,
    ground: GroundRow,
    kind: &'a ClipKind,
    samples_per_cycle: usize,
    feature_length: usize,
    representative: usize,
    representative_rule: &'static str,
    /// Steady cycles in the clip; `cycles` holds them all or an evenly spread sample.
    cycles_found: usize,
    cycles: Vec<CycleRow<'a>>,
    strikes: FootStrikes,
    skipped: &'a [Skipped],
    export: Option<ExportReport>,
}

/// The fitted floor as reported.
#[derive(Serialize)]
struct GroundRow {
    tilt_degrees: f64,
    height_drift_cm: f64,
    stance_points: usize,
}

impl From<&GroundFit> for GroundRow {
    fn from(g: &GroundFit) -> GroundRow {
        GroundRow {
            tilt_degrees: g.tilt_degrees,
            height_drift_cm: g.height_drift,
            stance_points: g.stance_points,
        }
    }
}

/// Strike times per foot, fractional frames.
#[derive(Serialize)]
struct FootStrikes {
    left: Vec<f64>,
    right: Vec<f64>,
}

impl FootStrikes {
    fn new(strikes: &[Strike]) -> FootStrikes {
        let of = |foot| {
            strikes
                .iter()
                .filter(|s| s.foot == foot)
                .map(|s| s.frame)
                .collect()
        };
        FootStrikes {
            left: of(Foot::Left),
            right: of(Foot::Right),
        }
    }
}

/// A clip without cycles: why, with what its feet did.
#[derive(Serialize)]
struct Refusal<'a> {
    file: &'a str,
    frames: usize,
    fps: f64,
    duration_s: f64,
    refused: bool,
    not_locomotion: bool,
    reason: String,
    detail: Option<&'a CycleError>,
    leg_length_cm: Option<f64>,
    ground: Option<GroundRow>,
    strikes: Option<FootStrikes>,
    contacts: Option<Vec<Contact>>,
}

struct Args {
    file: String,
    frames: usize,
    json: bool,
    export: Option<String>,
}

fn parse_args(args: &[String]) -> Result<Args, String> {
    let mut file = None;
    let mut frames = CycleOptions::default().frames;
    let mut json = false;
    let mut export = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--json" => json = true,
            "--frames" => {
                let v = it
                    .next()
                    .ok_or_else(|| format!("--frames needs a number\n{USAGE}"))?;
                frames = v
                    .parse()
                    .map_err(|_| format!("--frames: '{v}' is not a whole number\n{USAGE}"))?;
            }
            "--export" => {
                let v = it
                    .next()
                    .ok_or_else(|| format!("--export needs a file name\n{USAGE}"))?;
                export = Some(v.clone());
            }
            s if s.starts_with("--") => return Err(format!("unknown option '{s}'\n{USAGE}")),
            s if file.is_none() => file = Some(s.to_owned()),
            s => return Err(format!("unexpected argument '{s}'\n{USAGE}")),
        }
    }
    Ok(Args {
        file: file.ok_or_else(|| USAGE.to_owned())?,
        frames,
        json,
        export,
    })
}

pub fn run(args: &[String]) -> Result<(), String> {
    let args = parse_args(args)?;
    let file = &args.file;
    let bytes = std::fs::read(file).map_err(|e| format!("{file}: {e}"))?;
    let text = bvh::text_of(&bytes).map_err(|e| e.in_file(file).to_string())?;
    let bvh = bvh::parse(text).map_err(|e| e.in_file(file).to_string())?;
    // Neither the text nor, once mapped, the channels are needed any more: a long clip's peak
    // memory stays at the larger of text + channels and channels + positions.
    drop(bytes);
    let opts = CycleOptions {
        frames: args.frames,
        ..CycleOptions::default()
    };
    let (motion, mapping) = Motion::from_bvh(&bvh).map_err(|e| format!("{file}: {e}"))?;
    drop(bvh);
    let mut features = match ClipFeatures::from_motion(&motion, &opts, FeatureScales::default()) {
        Ok(f) => f,
        Err(e) => return refuse(file, &motion, &opts, &e, args.json),
    };
    features.mapping = Some(mapping);
    let ex = &features.extraction;
    let layout = &features.layout;
    let rep = features.representative_features();
    let cycles = ex
        .cycles
        .iter()
        .enumerate()
        .map(|(i, c)| CycleRow {
            index: i,
            start_frame: c.start,
            end_frame: c.end,
            start_s: c.start * ex.frame_time,
            duration_s: c.duration,
            right_strike_phase: c.right_strike,
            read_from: c.read_from,
            span_frames: c.span,
            travel_cm: c.travel,
            closure_cm: c.closure,
            closure_bound_cm: MAX_CLOSURE * ex.leg_length,
            wrapped: c.wrapped,
            representative: i == ex.representative,
            mpjpe_to_representative_cm: layout.mpjpe(rep, &features.cycles[i]),
            contacts: &c.contacts,
        })
        .collect();
    let export = match &args.export {
        Some(out) => Some(export(&features, out)?),
        None => None,
    };
    let report = Report {
        file,
        frames: ex.frames,
        fps: 1.0 / ex.frame_time,
        duration_s: ex.frames as f64 * ex.frame_time,
        leg_length_cm: ex.leg_length,
        ground: GroundRow::from(&ex.ground_fit),
        kind: &ex.kind,
        samples_per_cycle: layout.frames,
        feature_length: layout.len(),
        representative: ex.representative,
        representative_rule: "medoid: least summed MPJPE to the clip's other cycles",
        cycles_found: ex.found,
        cycles,
        strikes: FootStrikes::new(&ex.strikes),
        skipped: &ex.skipped,
        export,
    };
    if args.json {
        let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
        println!("{text}");
    } else {
        print_text(&report);
    }
    Ok(())
}

/// Reports a clip without cycles: text on failure, or with `--json` the reason and what the feet
/// did, printed, and a failing exit all the same.
fn refuse(
    file: &str,
    motion: &Motion,
    opts: &CycleOptions,
    error: &MotionError,
    json: bool,
) -> Result<(), String> {
    let message = format!("{file}: {error}");
    if !json {
        return Err(message);
    }
    let detail = match error {
        MotionError::Cycle(e) => Some(e),
        _ => None,
    };
    let footing = Footing::of(motion, opts).ok();
    let report = Refusal {
        file,
        frames: motion.frames,
        fps: 1.0 / motion.frame_time,
        duration_s: motion.frames as f64 * motion.frame_time,
        refused: true,
        not_locomotion: detail.is_some_and(CycleError::is_not_locomotion),
        reason: error.to_string(),
        detail,
        leg_length_cm: footing.as_ref().map(|f| f.leg_length),
        ground: footing.as_ref().map(|f| GroundRow::from(&f.ground_fit)),
        strikes: footing.as_ref().map(|f| FootStrikes::new(&f.strikes)),
        contacts: footing.map(|f| f.contacts),
    };
    let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    println!("{text}");
    Err(message)
}

fn export(features: &ClipFeatures, out: &str) -> Result<ExportReport, String> {
    let playback = Playback::from_features(
        &features.layout,
        features.representative_features(),
        Some(&features.bone_lengths),
    )
    .map_err(|e| e.to_string())?;
    let export = BvhExport::new(&playback);
    std::fs::write(out, export.text()).map_err(|e| format!("{out}: {e}"))?;
    Ok(ExportReport {
        file: out.to_owned(),
        frames: playback.frames,
        frame_time: playback.frame_time,
        max_fk_error_cm: export.max_error,
        bone_error_before_cm: playback.bone_error_before,
        bone_error_after_cm: playback.bone_error_after,
    })
}

fn print_text(r: &Report) {
    println!(
        "{}: {} frames at {:.0} fps ({:.2} s), leg {:.1} cm, {} left and {} right strike(s)",
        r.file,
        r.frames,
        r.fps,
        r.duration_s,
        r.leg_length_cm,
        r.strikes.left.len(),
        r.strikes.right.len()
    );
    println!(
        "floor tilted {:.2}°, height drift {:.1} cm; kind {} (confidence {:.2})",
        r.ground.tilt_degrees,
        r.ground.height_drift_cm,
        r.kind.kind.name(),
        r.kind.confidence
    );
    let kept = if r.cycles_found > r.cycles.len() {
        format!(
            "{} of {} cycles (evenly spread; a clip keeps at most {MAX_CYCLES})",
            r.cycles.len(),
            r.cycles_found
        )
    } else {
        format!("{} cycle(s)", r.cycles.len())
    };
    println!(
        "{kept}, resampled to {} samples ({} features); representative #{} ({})",
        r.samples_per_cycle, r.feature_length, r.representative, r.representative_rule
    );
    println!("   #   start      end  duration  R strike   travel  closure  MPJPE to rep  contacts");
    for c in &r.cycles {
        let contacts: Vec<String> = c
            .contacts
            .iter()
            .map(|k| {
                format!(
                    "{}{}–{}",
                    &k.foot.name()[..1].to_uppercase(),
                    k.start,
                    k.end
                )
            })
            .collect();
        println!(
            "{}{:>3} {:7.1}  {:7.1}  {:6.3} s     {:5.2}  {:5.0} cm  {:4.1} cm  {:9.2} cm  {}{}",
            if c.representative { "*" } else { " " },
            c.index,
            c.start_frame,
            c.end_frame,
            c.duration_s,
            c.right_strike_phase,
            c.travel_cm,
            c.closure_cm,
            c.mpjpe_to_representative_cm,
            contacts.join(" "),
            if c.wrapped {
                "  (read circularly)"
            } else if c.read_from == Foot::Right {
                "  (from a right-to-right span)"
            } else {
                ""
            }
        );
    }
    for s in r.skipped {
        println!("skipped frames {:.1}–{:.1}: {}", s.start, s.end, s.reason);
    }
    if let Some(e) = &r.export {
        println!(
            "exported the representative cycle to {}: {} frames at {:.4} s, FK error ≤ {:.3} cm, \
             bone-length error {:.3} → {:.3} cm",
            e.file,
            e.frames,
            e.frame_time,
            e.max_fk_error_cm,
            e.bone_error_before_cm,
            e.bone_error_after_cm
        );
    }
}
