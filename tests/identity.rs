//! How much of a new person the synthesis keeps: the identity control and the cross-data-set
//! benchmark (model on Bandai dataset-1, dataset-2's styles new to it).

mod common;
#[path = "common/transform.rs"]
mod transform;

use std::path::{Path, PathBuf};

use motion_signatures::cycle::CycleOptions;
use motion_signatures::eval::newpeople::{
    align_to_model, bones_by_name, choose_identity, identity_curve, new_people_table, CurvePoint,
    CURVE_POINTS,
};
use motion_signatures::eval::{load_clips, EvalData};
use motion_signatures::model::identity::{additive_offset, keep_tempo, synthesize_with_identity};
use motion_signatures::model::{LabelPattern, Method, SignatureModel};
use motion_signatures::motion::FeatureScales;

fn point(identity: f64, mpjpe_cm: f64, nn_pct: f64) -> CurvePoint {
    CurvePoint {
        identity,
        mpjpe_cm,
        nn_pct,
    }
}

#[test]
fn the_chosen_identity_keeps_most_within_the_slack() {
    let curve = [
        point(0.0, 6.4, 24.0),
        point(0.5, 6.8, 35.0),
        point(0.7, 6.95, 33.0),
        point(1.0, 7.9, 41.0),
    ];
    assert_eq!(choose_identity(&curve), 0.5);
    // A tie in NN keeps the lower identity (less error).
    let tie = [point(0.0, 6.0, 30.0), point(0.5, 6.2, 30.0)];
    assert_eq!(choose_identity(&tie), 0.0);
    assert_eq!(choose_identity(&[]), 0.0);
}

#[test]
fn identity_runs_from_the_model_to_the_additive_offset() {
    let Some((_, data)) = common::locomotion() else {
        return;
    };
    let mut corpus = motion_signatures::model::Corpus::new();
    for (p, person) in data.people.iter().enumerate().skip(1) {
        for (e, action) in data.actions.iter().enumerate() {
            let c = data.clip(p, e).unwrap();
            let labels = [("person", person), ("action", action)]
                .map(|(k, v)| (k.to_string(), v.clone()))
                .into();
            corpus
                .push(&c.name, labels, c.cycles.clone(), c.representative)
                .unwrap();
        }
    }
    let model = SignatureModel::from_corpus(&corpus, &Method::BEST.options()).unwrap();
    let observed = data.clip(0, 0).unwrap().mean();
    let obs = [(0, observed.as_slice())];
    let sig = model.signature(&obs).unwrap();
    let at = |t| synthesize_with_identity(&model, &sig, &obs, t).unwrap();
    let additive = additive_offset(&model, &obs).unwrap();
    let worst = |a: &[Vec<f64>], b: &[Vec<f64>]| {
        a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    assert!(worst(&at(0.0), &model.synthesize(&sig).unwrap()) < 1e-12);
    assert!(worst(&at(1.0), &additive) < 1e-9);
    // The additive end reproduces the observed motion itself.
    assert!(worst(&additive[..1], std::slice::from_ref(&observed)) < 1e-9);
    let half = at(0.5);
    let mid: Vec<Vec<f64>> = at(0.0)
        .iter()
        .zip(&additive)
        .map(|(a, b)| a.iter().zip(b).map(|(x, y)| 0.5 * (x + y)).collect())
        .collect();
    assert!(worst(&half, &mid) < 1e-9);
    assert!(synthesize_with_identity(&model, &sig, &obs, f64::NAN).is_err());

    // The observed tempo: the observed cell gets the observed duration, every cycle's stride
    // (root velocity × duration) stays.
    let layout = motion_signatures::motion::Layout::new(96, FeatureScales::default());
    let before = at(0.0);
    let mut after = before.clone();
    keep_tempo(&layout, &mut after, &obs);
    let d = layout.duration_index();
    assert!((after[0][d] - observed[d]).abs() < 1e-9);
    for (a, b) in before.iter().zip(&after) {
        let v = layout.velocity_index(10, 0);
        assert!((a[v] * a[d] - b[v] * b[d]).abs() < 1e-6 * (a[v] * a[d]).abs().max(1.0));
    }

    // The person's tempo apart from style: the observed cell comes out at its recorded duration,
    // and the same cycle played 1.5× slower makes every cell 1.5× longer, poses unchanged.
    use motion_signatures::model::identity::{retime, synthesize_person, Tempo};
    let own = synthesize_person(&model, &layout, &obs, 0.3, Tempo::Observed).unwrap();
    assert!((own.motions[0][d] / observed[d] - 1.0).abs() < 1e-6);
    let mut slow = observed.clone();
    retime(&layout, &mut slow, 1.5);
    let slower = synthesize_person(&model, &layout, &[(0, &slow)], 0.3, Tempo::Observed).unwrap();
    assert!((slower.tempo_ratio / own.tempo_ratio / 1.5 - 1.0).abs() < 1e-6);
    for (a, b) in own.motions.iter().zip(&slower.motions) {
        assert!((b[d] / a[d] / 1.5 - 1.0).abs() < 1e-6);
        let poses = layout.frames * 21 * 3;
        assert!(worst(&[a[..poses].to_vec()], &[b[..poses].to_vec()]) < 1e-6);
        let v = layout.velocity_index(10, 0);
        assert!((a[v] * a[d] - b[v] * b[d]).abs() < 1e-6 * (a[v] * a[d]).abs().max(1.0));
    }
    let plain = synthesize_person(&model, &layout, &obs, 0.3, Tempo::Model).unwrap();
    assert_eq!(plain.tempo_ratio, 1.0);
    assert!(
        worst(
            &plain.motions,
            &synthesize_with_identity(&model, &sig, &obs, 0.3).unwrap()
        ) < 1e-12
    );
}

#[test]
fn the_identity_curve_starts_at_the_default_methods_table_row() {
    let Some((loaded, data)) = common::locomotion() else {
        return;
    };
    let curve = identity_curve(&data, &loaded.layout, &[0.0, 1.0]).unwrap();
    // Identity 0 is the default method: the leave-one-out table's transfer row in its
    // "1 observed action -> each other" section (450 cases), computed independently there.
    let mut table = motion_signatures::eval::LeaveOneOut::new(&data, &loaded.layout)
        .unwrap()
        .table(&[motion_signatures::eval::Variant::method(Method::BEST)])
        .unwrap();
    let row = table
        .rows
        .drain(..)
        .find(|r| r.section.starts_with("1 observed") && r.method == Method::BEST.name())
        .expect("the transfer row");
    assert!(
        (curve[0].mpjpe_cm - row.mpjpe_cm).abs() < 1e-6,
        "{curve:?} against {row:?}"
    );
    assert!((Some(curve[0].nn_pct) == row.nn_action_pct));
    // Keeping the whole deviation costs error and keeps more identity.
    assert!(curve[1].mpjpe_cm > curve[0].mpjpe_cm);
    assert!(curve[1].nn_pct > curve[0].nn_pct);
}

#[test]
fn dataset_2_people_new_to_a_dataset_1_model() {
    let Some((model, model_data)) = common::locomotion() else {
        return;
    };
    let Some(paths) = common::bvh_files(&["bandai-namco/dataset-2"]) else {
        return;
    };
    let files = common::named_texts(&paths);
    let mut new = load_clips(
        &files,
        &LabelPattern::default(),
        &["walk", "run"],
        "001",
        &CycleOptions::default(),
        FeatureScales::default(),
    )
    .unwrap();
    align_to_model(&mut new, &model).unwrap();
    let data = EvalData::from_corpus(&new.corpus, &["walk", "run"], "001").unwrap();
    assert_eq!(data.people.len(), 7);
    let table = new_people_table(
        &model_data,
        &data,
        &model.layout,
        &new.body,
        &bones_by_name(&new),
    )
    .unwrap();
    println!("{table}");
    assert_eq!(table.actions, ["walk", "run"]);
    // 7 people × 2 observed actions × 1 target; takes 002 and 003 against 001.
    assert!(table.rows.iter().all(|r| r.cases == 14));
    assert_eq!(table.noise_floor.cases, 28);
    assert_eq!(table.rows.len(), 7 + CURVE_POINTS.len());
    let row = |m: &str| table.rows.iter().find(|r| r.method == m).unwrap();
    let (mean, additive, default) = (row("mean"), row("additive offset"), row("transfer"));
    // Every synthesis is further from the truth than a second real take.
    for r in &table.rows {
        assert!(r.mpjpe_cm > table.noise_floor.mpjpe_cm, "{r:?}");
        assert!(r.mpjpe_cm.is_finite() && r.floor_penetration_cm >= 0.0);
    }
    assert!(default.mpjpe_cm < mean.mpjpe_cm);
    // Feet on the floor: after the root correction no synthesized motion has a foot joint more
    // than 1 cm below the floor, and the stance feet slide no more than in the real recordings.
    for r in &table.rows {
        assert!(r.on_floor_worst_cm <= 1.0, "{r:?}");
        assert!(
            r.on_floor_skate_cm_s <= table.real.foot_skate_cm_s,
            "{r:?} against {:?}",
            table.real
        );
    }
    assert_eq!(additive.observed_error_cm, Some(0.0));
    assert!(table.chosen_identity >= 0.0 && table.chosen_identity <= 1.0);
}

/// Runs `mosig synth --data DATA OBSERVED --action walk --identity 0.6 EXTRA… --out OUT` (a
/// fresh folder under the test's temporary one) and returns its summary.
fn synth(data: &Path, observed: &Path, out: &str, extra: &[&str]) -> serde_json::Value {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join(out);
    let _ = std::fs::remove_dir_all(&out);
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_mosig"))
        .args(["synth", "--data"])
        .arg(data)
        .arg(observed)
        .args(["--action", "walk", "--identity", "0.6"])
        .args(extra)
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// Checks every BVH a synth run wrote: the project's parser reads it back, its joints are named
/// `names` (canonical order), its feet are on the floor, and three.js's BVHLoader accepts it
/// (when Node and three are installed).
fn check_written(summary: &serde_json::Value, names: &[String]) {
    use motion_signatures::skeleton::{Canonical, Motion};
    let motions = summary["motions"].as_array().unwrap();
    assert_eq!(motions.len(), 6, "one file per action of the model");
    let mut files = Vec::new();
    for m in motions {
        let file = PathBuf::from(m["file"].as_str().unwrap());
        let bvh = motion_signatures::bvh::parse(&std::fs::read_to_string(&file).unwrap())
            .expect("the project's parser reads the export");
        let written: Vec<&str> = bvh.joints.iter().map(|j| j.name.as_str()).collect();
        assert_eq!(written, names, "{}", file.display());
        let (motion, mapping) = Motion::from_bvh(&bvh).unwrap();
        for c in Canonical::ALL {
            assert_eq!(mapping.source_name(c), Some(names[c.index()].as_str()));
        }
        let lowest = (0..motion.frames)
            .flat_map(|f| {
                [
                    Canonical::LeftAnkle,
                    Canonical::LeftToe,
                    Canonical::RightAnkle,
                    Canonical::RightToe,
                ]
                .map(|j| motion.at(f, j)[1])
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            lowest >= -1.0,
            "{}: a foot {lowest:.2} cm below the floor",
            file.display()
        );
        assert!(m["floor_penetration_cm"].as_f64().unwrap() <= 1.0);
        files.push(file);
    }
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/node/bvhloader_accepts.mjs");
    match std::process::Command::new("node")
        .arg(&script)
        .arg("--joints")
        .arg(names.join(","))
        .args(&files)
        .status()
    {
        Ok(s) => assert!(s.success(), "three.js's BVHLoader rejects an export"),
        Err(e) => eprintln!("skipped: three.js BVHLoader check (node: {e})"),
    }
}

/// The joint names of a file's rig for every canonical joint (all 21 map one to one on Bandai's).
fn rig_names(bvh: &motion_signatures::bvh::Bvh) -> Vec<String> {
    let (_, mapping) = motion_signatures::skeleton::Motion::from_bvh(bvh).unwrap();
    motion_signatures::skeleton::Canonical::ALL
        .iter()
        .map(|&c| mapping.source_name(c).unwrap().to_owned())
        .collect()
}

#[test]
fn mosig_synth_writes_bvh_with_the_feet_on_the_floor() {
    let Some(paths) = common::require_all(&[
        "bandai-namco/dataset-1",
        "bandai-namco/dataset-2/dataset-2_walk_elderly_001.bvh",
    ]) else {
        return;
    };
    let summary = synth(&paths[0], &paths[1], "synth-export", &[]);
    assert_eq!(summary["identity"], 0.6);
    assert_eq!(summary["tempo"], "observed");
    assert_eq!(summary["observed"][0]["action"], "walk");
    let names = rig_names(&motion_signatures::bvh::parse(&common::read(&paths[1])).unwrap());
    assert_eq!(names[0], "Hips");
    assert_eq!(summary["joint_names"], serde_json::json!(names));
    check_written(&summary, &names);
    let motions = summary["motions"].as_array().unwrap();
    assert!(motions[0]["reconstruction_error_cm"].as_f64().unwrap() < 5.0);
    // The observed walk keeps its recorded tempo.
    let recorded = summary["observed"][0]["duration_s"].as_f64().unwrap();
    assert!((motions[0]["duration_s"].as_f64().unwrap() - recorded).abs() < 1e-9);
}

#[test]
fn mosig_synth_names_the_joints_as_the_observed_rig_does() {
    let Some(paths) = common::require_all(&[
        "bandai-namco/dataset-1",
        "bandai-namco/dataset-2/dataset-2_walk_elderly_001.bvh",
    ]) else {
        return;
    };
    let original = motion_signatures::bvh::parse(&common::read(&paths[1])).unwrap();
    let renamed = transform::rename(&original, |n| transform::convention(n, 0));
    let file = Path::new(env!("CARGO_TARGET_TMPDIR")).join("mixamo_walk.bvh");
    std::fs::write(&file, motion_signatures::bvh::write(&renamed)).unwrap();
    let names = rig_names(&renamed);
    assert_eq!(names[0], "mixamorig:Hips");
    assert_eq!(names[13], "mixamorig:LeftUpLeg");
    let summary = synth(&paths[0], &file, "synth-mixamo", &[]);
    assert_eq!(summary["joint_names"], serde_json::json!(names));
    check_written(&summary, &names);
}

#[test]
fn mosig_synth_keeps_the_observed_tempo() {
    let Some(paths) = common::require_all(&[
        "bandai-namco/dataset-1",
        "bandai-namco/dataset-2/dataset-2_walk_elderly_001.bvh",
    ]) else {
        return;
    };
    // The same walk played 1.5 times slower: every frame's time stretched.
    let mut slow = motion_signatures::bvh::parse(&common::read(&paths[1])).unwrap();
    slow.frame_time *= 1.5;
    let file = Path::new(env!("CARGO_TARGET_TMPDIR")).join("slow_walk.bvh");
    std::fs::write(&file, motion_signatures::bvh::write(&slow)).unwrap();
    let durations = |s: &serde_json::Value| -> Vec<(String, f64)> {
        s["motions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| {
                let d = m["duration_s"].as_f64().unwrap();
                (m["action"].as_str().unwrap().to_owned(), d)
            })
            .collect()
    };
    let ratios = |a: &serde_json::Value, b: &serde_json::Value| -> Vec<(String, f64)> {
        durations(a)
            .into_iter()
            .zip(durations(b))
            .map(|((action, x), (_, y))| (action, x / y))
            .collect()
    };
    let normal = synth(&paths[0], &paths[1], "synth-tempo-normal", &[]);
    let slower = synth(&paths[0], &file, "synth-tempo-slow", &[]);
    let observed = |s: &serde_json::Value| s["observed"][0]["duration_s"].as_f64().unwrap();
    assert!((observed(&slower) / observed(&normal) - 1.5).abs() < 0.05);
    for (action, r) in ratios(&slower, &normal) {
        assert!(
            (r / 1.5 - 1.0).abs() < 0.1,
            "{action}: the slow walk's cycle is {r:.3}× the normal one's, not 1.5×"
        );
    }
    check_written(&slower, &rig_names(&slow));
    // The model's own durations do not follow the slower walk uniformly (the test can fail).
    let model_normal = synth(
        &paths[0],
        &paths[1],
        "synth-model-normal",
        &["--model-tempo"],
    );
    let model_slower = synth(&paths[0], &file, "synth-model-slow", &["--model-tempo"]);
    assert_eq!(model_slower["tempo"], "model");
    let worst = ratios(&model_slower, &model_normal)
        .into_iter()
        .map(|(_, r)| (r / 1.5 - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(
        worst > 0.1,
        "the model's durations are within {worst:.3} of 1.5×"
    );
}
