//! `mosig eval --data DIR [--labels PATTERN] [--actions a,b,...] [--method M] [--paper SPEC]
//! [--json] [--export-dir DIR]`: the leave-one-out table of the signature model against real
//! recordings, with baselines and noise floors, and the paper's own experiment with real ground
//! truth where its people and actions exist.

use std::path::{Path, PathBuf};
use std::time::Instant;

use motion_signatures::bvh;
use motion_signatures::cycle::CycleOptions;
use motion_signatures::eval::{
    load_clips, paper_experiment, EvalData, LeaveOneOut, Loaded, PaperCase, PaperExperiment,
    PaperSetup, Table, Variant, LOCOMOTION,
};
use motion_signatures::model::{LabelPattern, LabelTable, Labeller, Method};
use motion_signatures::motion::body::retarget;
use motion_signatures::motion::{to_bvh, FeatureScales, Playback};
use serde::Serialize;

pub const USAGE: &str = "usage: mosig eval --data DIR [--labels PATTERN | --labels-file FILE] [--actions a,b,...] \
[--method best|plain|...] [--paper SPEC|none] [--json] [--export-dir DIR] [--new-people DIR2]
  DIR holds labelled BVH files (or bandai-namco/dataset-1, or dataset-1, inside it)
  --labels PATTERN: file names to labels, default '{*}_{action}_{person}_{take}'; a width spans
    several '_'/'-'-separated parts: '{person:2}_{action}' reads ann_slow_walk as ann_slow, walk
  --labels-file FILE: labels per file instead, CSV or TSV with a header: file,person,action,take
  --actions: the grid's actions in order (no repeats), default walk,walk-back,walk-left,walk-right,run,dash
  --new-people DIR2: the model on DIR, every person of DIR2 new to it (its shared actions)
  --paper TRAIN_PEOPLE:NEW_PERSON:OBSERVED[:TARGETS]: the paper's experiment, e.g.
    childish,normal:old:walk:run,dash (the default, where dataset-1's names exist; otherwise
    skipped with a note); TARGETS defaults to every other action; 'none' skips it
  any grid of at least 2 people x 2 actions gives a table; rows say how their hyper-parameters
  were set (inner leave-one-out, or documented defaults when there are too few training rows)";

/// The six locomotion contents of Bandai dataset-1 (other subcommands share this list).
pub use motion_signatures::eval::LOCOMOTION as DEFAULT_ACTIONS;

/// Which paper experiment to run.
enum Paper {
    /// Dataset-1's set-up, where its names exist.
    Default,
    /// None (`--paper none`).
    Off,
    /// The given set-up.
    Setup(PaperSetup),
}

struct Args {
    data: PathBuf,
    paper: Paper,
    labels: Box<dyn Labeller>,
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
    let mut labels: Box<dyn Labeller> = Box::new(LabelPattern::default());
    let mut labels_given = false;
    let mut actions: Vec<String> = LOCOMOTION.iter().map(|a| a.to_string()).collect();
    let mut method = Method::BEST;
    let mut json = false;
    let mut export_dir = None;
    let mut paper = Paper::Default;
    let mut new_people = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--data" => data = Some(PathBuf::from(value(&mut it, a)?)),
            "--labels" | "--labels-file" if labels_given => {
                return Err(format!("give one of --labels and --labels-file\n{USAGE}"))
            }
            "--labels" => {
                labels_given = true;
                labels =
                    Box::new(LabelPattern::parse(value(&mut it, a)?).map_err(|e| e.to_string())?)
            }
            "--labels-file" => {
                labels_given = true;
                let path = value(&mut it, a)?;
                let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
                labels = Box::new(LabelTable::parse(&text).map_err(|e| format!("{path}: {e}"))?)
            }
            "--actions" => {
                actions = Vec::new();
                for name in value(&mut it, a)?.split(',').map(str::trim) {
                    if name.is_empty() {
                        continue;
                    }
                    if actions.iter().any(|a| a == name) {
                        return Err(format!(
                            "--actions names '{name}' twice (each action is one column of the grid)"
                        ));
                    }
                    actions.push(name.to_string());
                }
            }
            "--paper" => {
                paper = match value(&mut it, a)?.as_str() {
                    "none" => Paper::Off,
                    spec => Paper::Setup(PaperSetup::parse(spec).map_err(|e| e.to_string())?),
                }
            }
            "--method" => method = Method::parse(value(&mut it, a)?).map_err(|e| e.to_string())?,
            "--json" => json = true,
            "--export-dir" => export_dir = Some(PathBuf::from(value(&mut it, a)?)),
            "--new-people" => new_people = Some(PathBuf::from(value(&mut it, a)?)),
            other => return Err(format!("unknown argument '{other}'\n{USAGE}")),
        }
    }
    let data = data.ok_or_else(|| format!("--data is required\n{USAGE}"))?;
    let names = labels.label_names();
    if !names.contains(&"person") || !names.contains(&"action") {
        return Err(format!(
            "the labels ({}) need a person and an action",
            labels.describe()
        ));
    }
    Ok(Args {
        data,
        paper,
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
    labels: &dyn Labeller,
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
            .labels(&name)
            .map(|l| {
                l.get("action")
                    .is_some_and(|a| actions.is_empty() || actions.contains(&a.as_str()))
            })
            .unwrap_or(false);
        if wanted {
            let bytes = std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()))?;
            let text = bvh::text_of(&bytes)
                .map_err(|e| e.in_file(&p.display().to_string()).to_string())?;
            files.push((name, text.to_string()));
        }
    }
    if files.is_empty() {
        return Err(format!(
            "no .bvh file in {} matches '{}' with actions {}",
            folder.display(),
            labels.describe(),
            actions.join(",")
        ));
    }
    let (opts, scales) = (CycleOptions::default(), FeatureScales::default());
    let loaded =
        load_clips(&files, labels, &actions, "001", &opts, scales).map_err(|e| e.to_string())?;
    let data = EvalData::from_corpus(&loaded.corpus, &actions, "001").map_err(|e| e.to_string())?;
    Ok((loaded, data))
}

/// What ran of the paper experiment, or why it did not.
#[derive(Serialize)]
struct PaperReport<'a> {
    /// Whether it ran.
    ran: bool,
    /// Its set-up, when it ran.
    setup: Option<&'a PaperSetup>,
    /// Its cases (empty when it did not run).
    cases: &'a [PaperCase],
    /// Why it did not run.
    note: Option<&'a str>,
}

#[derive(Serialize)]
struct Report<'a> {
    data: String,
    method: &'static str,
    table: &'a Table,
    paper: PaperReport<'a>,
    skipped: &'a [(String, String)],
    load_ms: f64,
    exported: Vec<String>,
}

/// Returns the set-up to run on `data`, or the note saying why the experiment is skipped; an
/// explicit `--paper` that does not fit the grid is an error (before anything is computed).
fn paper_setup(paper: &Paper, data: &EvalData) -> Result<Result<PaperSetup, String>, String> {
    match paper {
        Paper::Off => Ok(Err("skipped: --paper none".into())),
        Paper::Setup(s) => s.on(data).map(Ok).map_err(|e| format!("--paper: {e}")),
        Paper::Default => {
            let d = PaperSetup::default();
            Ok(d.on(data).map_err(|e| {
                format!(
                    "skipped: dataset-1's set-up ({} + {}, new person {}, observed {}) does not fit this grid: {e}; \
choose one with --paper TRAIN_PEOPLE:NEW_PERSON:OBSERVED",
                    d.train[0], d.train[1], d.new_person, d.observed
                )
            }))
        }
    }
}

/// Runs `mosig eval`.
pub fn run(args: &[String]) -> Result<(), String> {
    let args = parse_args(args)?;
    let start = Instant::now();
    let (loaded, data) = load(&args.data, args.labels.as_ref(), &args.actions)?;
    let load_ms = start.elapsed().as_secs_f64() * 1e3;
    if let Some(dir) = &args.new_people {
        return crate::new_people::run(&loaded, &data, dir, args.labels.as_ref(), args.json);
    }
    let setup = paper_setup(&args.paper, &data)?;
    let layout = &loaded.layout;
    let start = Instant::now();
    let loo = LeaveOneOut::new(&data, layout).map_err(|e| e.to_string())?;
    let mut table = loo.table(&Variant::standard()).map_err(|e| e.to_string())?;
    table.elapsed_ms = Some(start.elapsed().as_secs_f64() * 1e3);
    // From here on nothing fails: what cannot run is reported.
    let mut methods = vec![Method::Plain];
    if args.method != Method::Plain {
        methods.push(args.method);
    }
    let paper = setup.and_then(|s| {
        paper_experiment(&data, layout, &s, &methods)
            .map_err(|e| format!("skipped: the experiment failed: {e}"))
    });
    let mut notes = Vec::new();
    let exported = match (&args.export_dir, &paper) {
        (Some(dir), Ok(paper)) => export(dir, &loaded, &data, paper).unwrap_or_else(|e| {
            notes.push(format!("nothing exported: {e}"));
            Vec::new()
        }),
        (Some(_), Err(_)) => {
            notes.push("nothing exported: the paper experiment did not run".to_string());
            Vec::new()
        }
        (None, _) => Vec::new(),
    };
    if args.json {
        let report = Report {
            data: resolve(&args.data).display().to_string(),
            method: args.method.name(),
            table: &table,
            paper: match &paper {
                Ok(p) => PaperReport {
                    ran: true,
                    setup: Some(&p.setup),
                    cases: &p.cases,
                    note: None,
                },
                Err(note) => PaperReport {
                    ran: false,
                    setup: None,
                    cases: &[],
                    note: Some(note),
                },
            },
            skipped: &loaded.skipped,
            load_ms,
            exported,
        };
        let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
        println!("{text}");
        for n in &notes {
            eprintln!("mosig eval: {n}");
        }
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
    match &paper {
        Ok(paper) => print_paper(paper),
        Err(note) => println!("\npaper's experiment {note}"),
    }
    for f in &exported {
        println!("wrote {f}");
    }
    for n in &notes {
        println!("{n}");
    }
    Ok(())
}

/// Prints the paper experiment's set-up and cases.
fn print_paper(paper: &PaperExperiment) {
    let setup = &paper.setup;
    println!(
        "\npaper's experiment: train on {}, new person {}, observe {}, synthesize {}",
        setup.train.join(" + "),
        setup.new_person,
        setup.observed,
        setup.targets.join(", ")
    );
    println!(
        "| {:<20} | {:<16} | {:>8} | {:>9} | {:>6} | {:<24} | {:<14} |",
        "method", "target", "MPJPE cm", "root vel.", "dur. s", "nearest of all", "nearest person"
    );
    for c in &paper.cases {
        println!(
            "| {:<20} | {:<16} | {:>8.2} | {:>9.2} | {:>6.3} | {:<24} | {:<14} |",
            c.method,
            c.target,
            c.mpjpe_cm,
            c.root_velocity_error,
            c.duration_error_s,
            c.nearest_all,
            c.nearest_in_action
        );
    }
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
        // From the model's body back onto the person's own bones.
        let features = match bones {
            Some(own) => {
                retarget(&loaded.layout, features, &loaded.body, own).map_err(|e| e.to_string())?
            }
            None => features.to_vec(),
        };
        let playback =
            Playback::from_features(&loaded.layout, &features, bones).map_err(|e| e.to_string())?;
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
