//! `mosig synth --data DATASET OBSERVED.bvh… [--action A…] [--identity X] [--model-tempo] --out
//! DIR`: a new person's every action from their observed walks, as BVH files on their own bones
//! and joint names, plus a JSON summary.

use std::path::{Path, PathBuf};

use motion_signatures::bvh;
use motion_signatures::cycle::CycleOptions;
use motion_signatures::eval::newpeople::{
    choose_identity, corpus_of, identity_curve, CURVE_POINTS,
};
use motion_signatures::eval::LOCOMOTION;
use motion_signatures::model::identity::{synthesize_person, Tempo};
use motion_signatures::model::{LabelPattern, Method, SignatureModel};
use motion_signatures::motion::body::retarget;
use motion_signatures::motion::{to_bvh_named, ClipFeatures, FeatureScales, JointNames, Playback};
use serde::Serialize;

const USAGE: &str = "usage: mosig synth --data DATASET OBSERVED.bvh... [--action A...] \
[--identity X] [--model-tempo] --out DIR
  DATASET: the model's BVH files (as for mosig eval --data)
  --action: the action of each observed file, in order (default: from the file name, labels
    '{*}_{action}_{person}_{take}')
  --identity X: how much of the person's own deviation to keep, 0 (lowest error) to 1 (additive
    offset); default: chosen on DATASET (highest NN within +0.5 cm of the lowest error)
  --model-tempo: keep the model's cycle durations (default: the person's own tempo, every
    duration scaled by the observed cycles' over the model's reconstruction of them)
  writes DIR/<action>.bvh for every action of the model (on the person's bones, joints named
    as in the first observed file where its rig maps one to one) and DIR/summary.json";

struct Args {
    data: PathBuf,
    observed: Vec<PathBuf>,
    actions: Vec<String>,
    identity: Option<f64>,
    tempo: Tempo,
    out: PathBuf,
}

fn parse_args(args: &[String]) -> Result<Args, String> {
    let (mut data, mut out, mut identity) = (None, None, None);
    let mut tempo = Tempo::Observed;
    let (mut observed, mut actions) = (Vec::new(), Vec::new());
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || {
            it.next()
                .ok_or_else(|| format!("{a} needs a value\n{USAGE}"))
        };
        match a.as_str() {
            "--data" => data = Some(PathBuf::from(value()?)),
            "--out" => out = Some(PathBuf::from(value()?)),
            "--action" => actions.push(value()?.clone()),
            "--model-tempo" => tempo = Tempo::Model,
            "--identity" => {
                let v = value()?;
                let x: f64 = v
                    .parse()
                    .map_err(|_| format!("--identity needs a number, got '{v}'"))?;
                if !x.is_finite() {
                    return Err(format!("--identity must be finite, got {x}"));
                }
                identity = Some(x);
            }
            other if other.starts_with("--") => {
                return Err(format!("unknown argument '{other}'\n{USAGE}"))
            }
            file => observed.push(PathBuf::from(file)),
        }
    }
    let data = data.ok_or_else(|| format!("--data is required\n{USAGE}"))?;
    let out = out.ok_or_else(|| format!("--out is required\n{USAGE}"))?;
    if observed.is_empty() {
        return Err(format!("no observed BVH file given\n{USAGE}"));
    }
    if !actions.is_empty() && actions.len() != observed.len() {
        return Err(format!(
            "{} --action for {} observed files: give one per file or none",
            actions.len(),
            observed.len()
        ));
    }
    Ok(Args {
        data,
        observed,
        actions,
        identity,
        tempo,
        out,
    })
}

#[derive(Serialize)]
struct Observed {
    file: String,
    action: String,
    cycles: usize,
    duration_s: f64,
}

#[derive(Serialize)]
struct Written {
    action: String,
    file: String,
    observed: bool,
    /// MPJPE of the synthesized observed action against its recording, cm.
    reconstruction_error_cm: Option<f64>,
    duration_s: f64,
    floor_penetration_cm: f64,
    foot_skate_cm_s: f64,
}

#[derive(Serialize)]
struct Summary {
    data: String,
    method: &'static str,
    identity: f64,
    identity_chosen_by: &'static str,
    /// `observed`: every duration scaled by the observed cycles' over the model's
    /// reconstruction of them; `model`: the model's durations.
    tempo: Tempo,
    /// Every synthesized duration over the model's for the same signature (1 for `model`).
    tempo_ratio: f64,
    /// The exported joint names, in canonical order.
    joint_names: Vec<String>,
    observed: Vec<Observed>,
    signature: motion_signatures::model::Signature,
    motions: Vec<Written>,
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default()
}

/// Runs `mosig synth`.
pub fn run(args: &[String]) -> Result<(), String> {
    let args = parse_args(args)?;
    let labels = LabelPattern::default();
    let actions: Vec<String> = LOCOMOTION.iter().map(|a| a.to_string()).collect();
    let (loaded, data) = crate::eval::load(&args.data, &labels, &actions)?;
    let layout = &loaded.layout;
    let everyone: Vec<usize> = (0..data.people.len()).collect();
    let corpus = corpus_of(&data, &everyone).map_err(|e| e.to_string())?;
    let model =
        SignatureModel::from_corpus(&corpus, &Method::BEST.options()).map_err(|e| e.to_string())?;
    let (identity, chosen_by) = match args.identity {
        Some(x) => (x, "--identity"),
        None => {
            let curve = identity_curve(&data, layout, &CURVE_POINTS).map_err(|e| e.to_string())?;
            (
                choose_identity(&curve),
                "highest NN within +0.5 cm of the lowest error, leave-one-person-out on the data",
            )
        }
    };
    let mut observed = Vec::new();
    let mut values: Vec<(usize, Vec<f64>, Vec<f64>)> = Vec::new();
    let mut bones = None;
    let mut names = None;
    for (k, path) in args.observed.iter().enumerate() {
        let name = file_name(path);
        let action = match args.actions.get(k) {
            Some(a) => a.clone(),
            None => labels
                .apply(&name)
                .ok()
                .and_then(|l| l.get("action").cloned())
                .filter(|a| data.actions.contains(a))
                .ok_or_else(|| {
                    format!(
                        "{name}: no action of the model ({}) in the file name; give --action",
                        data.actions.join(", ")
                    )
                })?,
        };
        let cell = data.action(&action).map_err(|e| format!("{name}: {e}"))?;
        if values.iter().any(|(c, _, _)| *c == cell) {
            return Err(format!("{name}: action '{action}' observed twice"));
        }
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let clip = bvh::parse(&text)
            .map_err(|e| e.to_string())
            .and_then(|b| {
                ClipFeatures::from_bvh(&b, &CycleOptions::default(), FeatureScales::default())
                    .map_err(|e| e.to_string())
            })
            .map_err(|e| format!("{name}: {e}"))?;
        // On the model's body (motion::body), then in the model's phase.
        let on_body = clip
            .cycles
            .iter()
            .map(|c| retarget(layout, c, &clip.bone_lengths, &loaded.body))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| format!("{name}: {e}"))?;
        let cycles = loaded.alignment.align_all(layout, Some(&action), &on_body);
        let mut mean = vec![0.0; layout.len()];
        for c in &cycles {
            for (m, v) in mean.iter_mut().zip(c) {
                *m += v / cycles.len() as f64;
            }
        }
        let representative = cycles
            .get(clip.representative)
            .cloned()
            .unwrap_or_else(|| mean.clone());
        observed.push(Observed {
            file: path.display().to_string(),
            action: action.clone(),
            cycles: cycles.len(),
            duration_s: mean[layout.duration_index()] / layout.scales.duration,
        });
        bones.get_or_insert(clip.bone_lengths.clone());
        names.get_or_insert_with(|| {
            clip.mapping
                .as_ref()
                .map_or_else(JointNames::canonical, JointNames::from_mapping)
        });
        values.push((cell, mean, representative));
    }
    let refs: Vec<(usize, &[f64])> = values.iter().map(|(c, m, _)| (*c, m.as_slice())).collect();
    let synthesis = synthesize_person(&model, layout, &refs, identity, args.tempo)
        .map_err(|e| e.to_string())?;
    let motions = &synthesis.motions;
    let names = names.unwrap_or_default();
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let mut written = Vec::new();
    for (cell, features) in motions.iter().enumerate() {
        let action = &data.actions[cell];
        // Back from the model's body onto the observed person's own bones.
        let on_own = match bones.as_deref() {
            Some(own) => retarget(layout, features, &loaded.body, own)
                .map_err(|e| format!("{action}: {e}"))?,
            None => features.clone(),
        };
        let playback = Playback::from_features(layout, &on_own, bones.as_deref())
            .map_err(|e| format!("{action}: {e}"))?
            .on_floor();
        let path = args.out.join(format!("{action}.bvh"));
        std::fs::write(&path, to_bvh_named(&playback, &names))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let real = values.iter().find(|(c, _, _)| *c == cell);
        written.push(Written {
            action: action.clone(),
            file: path.display().to_string(),
            observed: real.is_some(),
            reconstruction_error_cm: real.map(|(_, _, r)| layout.mpjpe(features, r)),
            duration_s: features[layout.duration_index()] / layout.scales.duration,
            floor_penetration_cm: playback.floor_penetration(),
            foot_skate_cm_s: playback.foot_skating(),
        });
    }
    let summary = Summary {
        data: crate::eval::resolve(&args.data).display().to_string(),
        method: Method::BEST.name(),
        identity,
        identity_chosen_by: chosen_by,
        tempo: args.tempo,
        tempo_ratio: synthesis.tempo_ratio,
        joint_names: names.as_slice().to_vec(),
        observed,
        signature: synthesis.signature,
        motions: written,
    };
    let json = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    let path = args.out.join("summary.json");
    std::fs::write(&path, &json).map_err(|e| format!("{}: {e}", path.display()))?;
    for w in &summary.motions {
        println!(
            "wrote {} ({:.2} s cycle{})",
            w.file,
            w.duration_s,
            w.reconstruction_error_cm.map_or(String::new(), |e| format!(
                ", observed: {e:.2} cm from the recording"
            ))
        );
    }
    println!("wrote {} (identity {identity:.2})", path.display());
    Ok(())
}
