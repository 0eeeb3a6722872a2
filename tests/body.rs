//! Body apart from style, metamorphically on real data: each of dataset-2's seven walks (take 001)
//! is written again as real BVH with the legs 10 % longer (the OFFSETs and position channels of
//! knee, ankle and toe, and the root's travel and height) and with the whole body 20 % smaller
//! (every OFFSET and position channel). Observed by a dataset-1 model (transfer, the default),
//! every version must give the same signature within [`TOLERANCE`] and the same nearest-neighbour
//! verdict for the synthesized run among the seven people's real runs. Without the body
//! normalisation the same versions move the signature by far more than the tolerance.

mod common;

use motion_signatures::bvh::{self, Bvh};
use motion_signatures::cycle::CycleOptions;
use motion_signatures::eval::newpeople::{align_to_model, corpus_of};
use motion_signatures::eval::{load_clips, EvalData, Loaded};
use motion_signatures::model::{LabelPattern, Method, SignatureModel};
use motion_signatures::motion::{ClipFeatures, FeatureScales};

/// Largest relative change of the signature's person coefficients, `|p' − p| / |p|`.
const TOLERANCE: f64 = 0.1;

/// Writes `text` again with every joint's OFFSET, end site and position channels times
/// `factor(joint name)`.
fn rescaled(text: &str, factor: &dyn Fn(&str) -> f64) -> String {
    let mut b: Bvh = bvh::parse(text).expect("a dataset-2 file parses");
    let frames = b.frame_count();
    for j in &b.joints {
        let s = factor(&j.name);
        for (k, c) in j.channels.iter().enumerate() {
            if c.is_position() {
                for f in 0..frames {
                    b.motion[f * b.channel_count + j.first_channel + k] *= s;
                }
            }
        }
    }
    for j in &mut b.joints {
        let s = factor(&j.name);
        j.offset = j.offset.map(|v| v * s);
        j.end_site = j.end_site.map(|e| e.map(|v| v * s));
    }
    bvh::write(&b)
}

/// The legs 10 % longer: thigh, shin and foot (the bones ending at knee, ankle and toe), and the
/// root's height and travel with them.
fn longer_legs(name: &str) -> f64 {
    let leg = ["LowerLeg", "Foot", "Toes"]
        .iter()
        .any(|p| name.starts_with(p));
    if leg || name == "Hips" || name == "joint_Root" {
        1.1
    } else {
        1.0
    }
}

/// Loads clips `(name, text)` of walk and run, on the model's body and phase.
fn load(files: &[(String, String)], model: &Loaded) -> Loaded {
    let mut l = load_clips(
        files,
        &LabelPattern::default(),
        &["walk", "run"],
        "001",
        &CycleOptions::default(),
        FeatureScales::default(),
    )
    .expect("dataset-2 clips load");
    align_to_model(&mut l, model).expect("onto the model's body");
    l
}

fn mean(cycles: &[Vec<f64>]) -> Vec<f64> {
    let mut m = vec![0.0; cycles[0].len()];
    for c in cycles {
        for (a, v) in m.iter_mut().zip(c) {
            *a += v / cycles.len() as f64;
        }
    }
    m
}

fn relative_change(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let n: f64 = a.iter().map(|x| x * x).sum();
    (d / n).sqrt()
}

#[test]
fn a_longer_legged_or_smaller_body_is_the_same_style() {
    let Some((model, model_data)) = common::locomotion() else {
        return;
    };
    let Some(paths) = common::bvh_files(&["bandai-namco/dataset-2"]) else {
        return;
    };
    let files = common::named_texts(&paths);
    let new = load(&files, &model);
    let data = EvalData::from_corpus(&new.corpus, &["walk", "run"], "001").unwrap();
    assert_eq!(data.people.len(), 7);
    let everyone: Vec<usize> = (0..model_data.people.len()).collect();
    let corpus = corpus_of(&model_data, &everyone).unwrap();
    let transfer = SignatureModel::from_corpus(&corpus, &Method::BEST.options()).unwrap();
    let (walk, run) = (
        model_data.action("walk").unwrap(),
        model_data.action("run").unwrap(),
    );
    let real_run = data.action("run").unwrap();
    let nearest = |motion: &[f64]| {
        (0..data.people.len())
            .min_by(|&a, &b| {
                let d = |q: usize| {
                    let real = data.clip(q, real_run).unwrap().features();
                    real.iter()
                        .zip(motion)
                        .map(|(x, y)| (x - y) * (x - y))
                        .sum::<f64>()
                };
                d(a).total_cmp(&d(b))
            })
            .unwrap()
    };
    let smaller = |_: &str| 0.8;
    let (mut worst, mut worst_raw) = (0.0f64, f64::INFINITY);
    for person in &data.people {
        let (name, text) = files
            .iter()
            .find(|(n, _)| n == &format!("dataset-2_walk_{person}_001.bvh"))
            .unwrap();
        let signature_of = |text: &str| {
            let loaded = load(&[(name.clone(), text.to_string())], &model);
            let sig = transfer
                .signature(&[(walk, &mean(&loaded.corpus.samples[0].cycles))])
                .unwrap();
            let verdict = nearest(&transfer.synthesize(&sig).unwrap()[run]);
            (sig.p, verdict)
        };
        // The clip's own features, with no body normalisation (what the model saw before it).
        let raw_of = |text: &str| {
            let clip = ClipFeatures::from_bvh(
                &bvh::parse(text).unwrap(),
                &CycleOptions::default(),
                FeatureScales::default(),
            )
            .unwrap();
            let cycles = model
                .alignment
                .align_all(&model.layout, Some("walk"), &clip.cycles);
            transfer.signature(&[(walk, &mean(&cycles))]).unwrap().p
        };
        let (p, verdict) = signature_of(text);
        let raw = raw_of(text);
        for (what, factor) in [
            ("legs 10 % longer", &longer_legs as &dyn Fn(&str) -> f64),
            ("body 20 % smaller", &smaller),
        ] {
            let other = rescaled(text, factor);
            let (q, other_verdict) = signature_of(&other);
            let change = relative_change(&p, &q);
            let raw_change = relative_change(&raw, &raw_of(&other));
            println!("{person}, {what}: signature moves {change:.4} (without normalisation {raw_change:.3})");
            assert!(
                change <= TOLERANCE,
                "{person}, {what}: the signature moves by {change}"
            );
            assert_eq!(
                verdict, other_verdict,
                "{person}, {what}: the nearest-neighbour verdict changes"
            );
            worst = worst.max(change);
            worst_raw = worst_raw.min(raw_change);
        }
    }
    println!("largest change {worst:.4}; smallest without normalisation {worst_raw:.3}");
    // The test can fail: without the normalisation every version moves beyond the tolerance.
    assert!(worst_raw > 2.0 * TOLERANCE, "{worst_raw}");
}
