//! What a dropped file meets in the page, run on a copy of a workspace that holds the generated
//! corpus and its model (both made once per process): `add_file` (parse → canonical skeleton →
//! cycles → features), synthesis of a new person from the file, playback and BVH export of every
//! synthesized motion, nearest file, comparison, recognition, and — when the file has cycles — a
//! model build with the file in place of the corpus file of its cell. Every success is checked for NaN and infinity, every refusal for
//! a non-empty message; how far each input got is counted per stage.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

use motion_signatures::bvh;
use motion_signatures::motion::Playback;
use motion_signatures::workspace::{
    BuildOptions, FileInfo, Labels, ModelSummary, Workspace, WorkspaceError,
};

use crate::walk;

/// The stages an input can reach, in order.
pub const STAGES: [&str; 8] = [
    "inputs",
    "parsed",
    "mapped",
    "cycles",
    "played",
    "synthesized",
    "recognized",
    "rebuilt",
];

static COUNTS: [AtomicU64; 8] = [const { AtomicU64::new(0) }; 8];

fn reached(stage: usize) {
    COUNTS[stage].fetch_add(1, Ordering::Relaxed);
}

/// Returns how many inputs reached each stage of [`STAGES`].
pub fn counts() -> [u64; 8] {
    std::array::from_fn(|i| COUNTS[i].load(Ordering::Relaxed))
}

/// Formats the stage counts as one line.
pub fn report() -> String {
    let c = counts();
    STAGES
        .iter()
        .zip(c)
        .map(|(s, n)| format!("{s} {n}"))
        .collect::<Vec<_>>()
        .join(" | ")
}

/// The generated corpus as (file name, bytes, labels), written once per process.
fn corpus() -> &'static [(String, Vec<u8>, Labels)] {
    static CORPUS: OnceLock<Vec<(String, Vec<u8>, Labels)>> = OnceLock::new();
    CORPUS.get_or_init(|| {
        walk::corpus()
            .into_iter()
            .map(|f| {
                let labels = labels(f.person, f.action);
                (f.name, f.bvh.into_bytes(), labels)
            })
            .collect()
    })
}

fn labels(person: &str, action: &str) -> Labels {
    [("person", person), ("action", action)]
        .into_iter()
        .map(|(k, v)| (k.to_owned(), v.to_owned()))
        .collect()
}

/// A workspace holding the labelled corpus; returns it with the corpus files' indices.
pub fn corpus_workspace() -> (Workspace, Vec<usize>) {
    let mut ws = Workspace::new();
    let mut files = Vec::new();
    for (name, bytes, labels) in corpus() {
        let info = match ws.add_file(name, bytes) {
            Ok(info) => info,
            Err(e) => panic!("generated corpus file {name} does not load: {e}"),
        };
        assert!(
            info.cycles > 0,
            "generated corpus file {name} has no cycle: {info:?}"
        );
        if let Err(e) = ws.set_labels(info.index, labels.clone()) {
            panic!("labels of {name}: {e}");
        }
        files.push(info.index);
    }
    (ws, files)
}

/// Asserts that a refusal is a typed error with something to say.
fn refused(e: &WorkspaceError) {
    assert!(
        !e.to_string().trim().is_empty(),
        "empty error message: {e:?}"
    );
    assert!(!e.problem().trim().is_empty(), "empty problem: {e:?}");
}

fn finite(what: &str, values: impl IntoIterator<Item = f64>) {
    for (i, v) in values.into_iter().enumerate() {
        assert!(v.is_finite(), "{what}[{i}] is {v}");
    }
}

fn finite_playback(what: &str, p: &Playback) {
    finite(what, p.positions.iter().flatten().copied());
    finite(what, p.loop_shift);
    finite(
        what,
        [
            p.frame_time,
            p.loop_yaw,
            p.bone_error_before,
            p.bone_error_after,
        ],
    );
    assert_eq!(
        p.positions.len(),
        p.frames * 21,
        "{what}: positions per frame"
    );
}

/// The corpus workspace with its model built, and the corpus files' indices.
fn base() -> &'static (Workspace, Vec<usize>) {
    static BASE: OnceLock<(Workspace, Vec<usize>)> = OnceLock::new();
    BASE.get_or_init(|| {
        let (mut ws, files) = corpus_workspace();
        if let Err(e) = ws.build(&BuildOptions::default(), &files) {
            panic!("the generated corpus does not build a model: {e}");
        }
        (ws, files)
    })
}

fn finite_summary(summary: &ModelSummary) {
    for s in &summary.spectra {
        finite("singular values", s.values.iter().copied());
    }
    finite(
        "coordinates",
        summary
            .person_coords
            .iter()
            .chain(&summary.action_coords)
            .flatten()
            .copied(),
    );
}

/// Runs one file through the pipeline (see the module docs); panics on a broken promise.
pub fn run(bytes: &[u8]) {
    reached(0);
    // A file is first read into an empty workspace: refusals end there, without copying the
    // corpus workspace.
    let alone = match Workspace::new().add_file("visitor.bvh", bytes) {
        Ok(info) => info,
        Err(e) => {
            refused(&e);
            if matches!(e, WorkspaceError::Skeleton { .. }) {
                reached(1);
            }
            return;
        }
    };
    let (base, corpus_files) = base();
    let mut ws = base.clone();
    let info = match ws.add_file("visitor.bvh", bytes) {
        Ok(info) => info,
        Err(e) => panic!("a file that loads alone does not load beside the corpus: {e}"),
    };
    assert_eq!(
        FileInfo {
            index: 0,
            ..info.clone()
        },
        alone,
        "the file reads differently beside the corpus"
    );
    reached(1);
    reached(2);
    let visitor = info.index;
    finite("frame time", [info.frame_time]);
    finite("cycle seconds", info.cycle_seconds.iter().copied());
    if let Some(e) = &info.cycle_error {
        assert!(!e.trim().is_empty(), "empty cycle error");
    }
    if info.cycles > 0 {
        reached(3);
    }
    match ws.cycle(visitor) {
        Ok(p) => {
            finite_playback("file cycle", &p);
            reached(4);
        }
        Err(e) => refused(&e),
    }
    // The visitor is labelled as the first corpus file (the first person's first action).
    let ws_labels = labels(walk::PEOPLE[0], walk::ACTIONS[0]);
    ws.set_labels(visitor, ws_labels).expect("the file exists");
    let with_visitor: Vec<usize> = corpus_files.iter().copied().chain([visitor]).collect();
    match ws.synthesize_person(&[visitor], true) {
        Ok(out) => {
            reached(5);
            for m in &out.motions {
                match ws.motion(m.id) {
                    Ok(p) => finite_playback("synthesized motion", &p),
                    Err(e) => refused(&e),
                }
                match ws.export_bvh(m.id) {
                    Ok(text) => match bvh::parse(&text) {
                        Ok(b) => finite("exported motion", b.motion.iter().copied()),
                        Err(e) => panic!("exported BVH does not parse: {e}"),
                    },
                    Err(e) => refused(&e),
                }
                match ws.nearest(m.id, &with_visitor) {
                    Ok(n) => finite("nearest distance", [n.distance]),
                    Err(e) => refused(&e),
                }
                match ws.compare(m.id, visitor) {
                    Ok(c) => finite("comparison", [c.mpjpe, c.root_velocity, c.duration]),
                    Err(e) => refused(&e),
                }
            }
        }
        Err(e) => refused(&e),
    }
    match ws.recognize(visitor) {
        Ok(r) => {
            finite("distances", r.distances.iter().copied());
            finite("residuals", r.residuals.iter().copied());
            reached(6);
        }
        Err(e) => refused(&e),
    }
    if info.cycles > 0 {
        // The file takes the place of the corpus file of the same cell (the first one).
        let replaced: Vec<usize> = with_visitor.iter().copied().skip(1).collect();
        match ws.build(&BuildOptions::default(), &replaced) {
            Ok(summary) => {
                finite_summary(&summary);
                reached(7);
            }
            Err(e) => refused(&e),
        }
    }
}
