//! `mosig eval --data DIR [--labels PATTERN] [--actions a,b,...] [--method M] [--json]
//! [--export-dir DIR]`: the leave-one-out table of the signature model against real recordings,
//! with baselines and noise floors, and the paper's own experiment with real ground truth.

use std::path::{Path, PathBuf};
use std::time::Instant;

use motion_signatures::cycle::CycleOptions;
use motion_signatures::eval::{
    load_clips, paper_experiment, EvalData, LeaveOneOut, Loaded, PaperExperiment, PaperSetup,
    Table, Variant, LOCOMOTION,
};
use motion_signatures::model::{LabelPattern, Method};
use motion_signatures::motion::{to_bvh, FeatureScales, Playback};
use serde::Serialize;

const USAGE: &str = "usage: mosig eval --data DIR [--labels PATTERN] [--actions a,b,...] \
[--method best|plain|...] [--json] [--export-dir DIR] [--new-people DIR2]
  DIR holds dataset-1 BVH files (or bandai-namco/dataset-1, or dataset-1, inside it)
  --new-people DIR2: the model on DIR, every person of DIR2 new to it (its shared actions)
  default labels: '{*}_{action}_{person}_{take}'; default actions: walk,walk-back,walk-left,walk-right,run,dash";

/// The six locomotion contents of Bandai dataset-1 (other subcommands share this list).
pub use motion_signatures::eval::LOCOMOTION as DEFAULT_ACTIONS;

struct Args {
    data: PathBuf,
    labels: LabelPattern,
    actions: Vec<String>,
    method: Method,
    json: bool,
    export_dir: Option<PathBuf>,
    new_people: Option<PathBuf>,
}

fn value<'a>(it: &mut std::slice::Iter<'a, String>, flag: &str) -> Result<&'a String, String> {
    it.next()
        .ok_or_else(|| format!("{flag} needs a value\n{USAGE}"))
}

fn parse_args(args: &[String]) -> Result<Args, String> {
    let mut data = None;
    let mut labels = LabelPattern::default();
    let mut actions: Vec<String> = LOCOMOTION.iter().map(|a| a.to_string()).collect();
    let mut method = Method::BEST;
    let mut json = false;
    let mut export_dir = None;
    let mut new_people = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--data" => data = Some(PathBuf::from(value(&mut it, a)?)),
            "--labels" => {
                labels = LabelPattern::parse(value(&mut it, a)?).map_err(|e| e.to_string())?
            }
            "--actions" => {
                actions = value(&mut it, a)?
                    .split(',')
                    .map(str::trim)
                    .filter(|s| !s.is_empty())
                    .map(String::from)
                    .collect();
            }
            "--method" => method = Method::parse(value(&mut it, a)?).map_err(|e| e.to_string())?,
            "--json" => json = true,
            "--export-dir" => export_dir = Some(PathBuf::from(value(&mut it, a)?)),
            "--new-people" => new_people = Some(PathBuf::from(value(&mut it, a)?)),
            other => return Err(format!("unknown argument '{other}'\n{USAGE}")),
        }
    }
    let data = data.ok_or_else(|| format!("--data is required\n{USAGE}"))?;
    if !labels.fields().contains(&"person") || !labels.fields().contains(&"action") {
        return Err(format!(
            "the label pattern '{}' needs fields {{person}} and {{action}}",
            labels.source
        ));
    }
    Ok(Args {
        data,
        labels,
        actions,
        method,
        json,
        export_dir,
        new_people,
    })
}

/// Returns the folder holding the BVH files: `DIR/bandai-namco/dataset-1`, `DIR/dataset-1` or `DIR`.
pub fn resolve(dir: &Path) -> PathBuf {
    [
        dir.join("bandai-namco").join("dataset-1"),
        dir.join("dataset-1"),
    ]
    .into_iter()
    .find(|d| d.is_dir())
    .unwrap_or_else(|| dir.to_path_buf())
}

/// Reads every `.bvh` of the data folder, labels and encodes them, and builds the evaluation grid.
pub fn load(
    dir: &Path,
    labels: &LabelPattern,
    actions: &[String],
) -> Result<(Loaded, EvalData), String> {
    let folder = resolve(dir);
    let entries = std::fs::read_dir(&folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("bvh")))
        .collect();
    paths.sort();
    let actions: Vec<&str> = actions.iter().map(String::as_str).collect();
    let mut files = Vec::new();
    for p in &paths {
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        // Only read what the labels select (dataset-1 also holds non-locomotion clips).
        let wanted = labels
            .apply(&name)
            .map(|l| {
                l.get("action")
                    .is_some_and(|a| actions.is_empty() || actions.contains(&a.as_str()))
            })
            .unwrap_or(false);
        if wanted {
            let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
            files.push((name, text));
        }
    }
    if files.is_empty() {
        return Err(format!(
            "no .bvh file in {} matches '{}' with actions {}",
            folder.display(),
            labels.source,
            actions.join(",")
        ));
    }
    let (opts, scales) = (CycleOptions::default(), FeatureScales::default());
    let loaded =
        load_clips(&files, labels, &actions, "001", &opts, scales).map_err(|e| e.to_string())?;
    let data = EvalData::from_corpus(&loaded.corpus, &actions, "001").map_err(|e| e.to_string())?;
    Ok((loaded, data))
}

#[derive(Serialize)]
struct Report<'a> {
    data: String,
    method: &'static str,
    table: &'a Table,
    paper: &'a PaperExperiment,
    skipped: &'a [(String, String)],
    load_ms: f64,
    exported: Vec<String>,
}

/// Runs `mosig eval`.
pub fn run(args: &[String]) -> Result<(), String> {
    let args = parse_args(args)?;
    let start = Instant::now();
    let (loaded, data) = load(&args.data, &args.labels, &args.actions)?;
    let load_ms = start.elapsed().as_secs_f64() * 1e3;
    if let Some(dir) = &args.new_people {
        return crate::new_people::run(&loaded, &data, dir, &args.labels, args.json);
    }
    let layout = &loaded.layout;
    let start = Instant::now();
    let loo = LeaveOneOut::new(&data, layout).map_err(|e| e.to_string())?;
    let mut table = loo.table(&Variant::standard()).map_err(|e| e.to_string())?;
    table.elapsed_ms = Some(start.elapsed().as_secs_f64() * 1e3);
    let setup = PaperSetup::default();
    let mut methods = vec![Method::Plain];
    if args.method != Method::Plain {
        methods.push(args.method);
    }
    let paper = paper_experiment(&data, layout, &setup, &methods).map_err(|e| e.to_string())?;
    let exported = match &args.export_dir {
        Some(dir) => export(dir, &loaded, &data, &paper)?,
        None => Vec::new(),
    };
    if args.json {
        let report = Report {
            data: resolve(&args.data).display().to_string(),
            method: args.method.name(),
            table: &table,
            paper: &paper,
            skipped: &loaded.skipped,
            load_ms,
            exported,
        };
        println!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?
        );
        return Ok(());
    }
    println!(
        "data: {} ({} clips, {:.0} ms to parse and extract cycles); default method: {}",
        resolve(&args.data).display(),
        loaded.corpus.samples.len(),
        load_ms,
        args.method.name()
    );
    for (f, why) in &loaded.skipped {
        println!("skipped {f}: {why}");
    }
    println!("\n{table}");
    println!(
        "\npaper's experiment: train on {}, new person {}, observe {}, synthesize {}",
        setup.train.join(" + "),
        setup.new_person,
        setup.observed,
        setup.targets.join(", ")
    );
    println!(
        "| {:<20} | {:<6} | {:>8} | {:>9} | {:>6} | {:<24} | {:<14} |",
        "method", "target", "MPJPE cm", "root vel.", "dur. s", "nearest of all", "nearest person"
    );
    for c in &paper.cases {
        println!(
            "| {:<20} | {:<6} | {:>8.2} | {:>9.2} | {:>6.3} | {:<24} | {:<14} |",
            c.method,
            c.target,
            c.mpjpe_cm,
            c.root_velocity_error,
            c.duration_error_s,
            c.nearest_all,
            c.nearest_in_action
        );
    }
    for f in &exported {
        println!("wrote {f}");
    }
    Ok(())
}

/// Writes the paper experiment's motions as BVH: the observed and real target clips of the new
/// person and every synthesized target, on the new person's bone lengths.
fn export(
    dir: &Path,
    loaded: &Loaded,
    data: &EvalData,
    paper: &PaperExperiment,
) -> Result<Vec<String>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let setup = &paper.setup;
    let new = data.person(&setup.new_person).map_err(|e| e.to_string())?;
    let observed = data.action(&setup.observed).map_err(|e| e.to_string())?;
    let clip_name = data
        .clip(new, observed)
        .map(|c| c.name.clone())
        .unwrap_or_default();
    let bones = loaded
        .corpus
        .samples
        .iter()
        .position(|s| s.name == clip_name)
        .and_then(|i| loaded.bone_lengths.get(i))
        .map(Vec::as_slice);
    let mut written = Vec::new();
    let mut write = |name: String, features: &[f64]| -> Result<(), String> {
        let playback =
            Playback::from_features(&loaded.layout, features, bones).map_err(|e| e.to_string())?;
        let path = dir.join(name);
        std::fs::write(&path, to_bvh(&playback)).map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path.display().to_string());
        Ok(())
    };
    let mut real = vec![observed];
    real.extend(setup.targets.iter().filter_map(|t| data.action(t).ok()));
    for e in real {
        if let Some(c) = data.clip(new, e) {
            write(
                format!("real_{}_{}.bvh", setup.new_person, data.actions[e]),
                c.features(),
            )?;
        }
    }
    for c in &paper.cases {
        let method = c.method.replace([' ', ':'], "");
        write(
            format!("synth_{}_{}_{}.bvh", setup.new_person, c.target, method),
            &c.features,
        )?;
    }
    Ok(written)
}
