//! Model tests: label patterns, corpus → tensor, and exact recovery on planted multilinear tensors
//! (eq. 6/7/8, basis C, recognition), plus the Gram-domain engine against the explicit model.
// Index loops mirror the planted equations.
#![allow(clippy::needless_range_loop)]

mod common;

use std::collections::BTreeMap;

use common::Rng;

use motion_signatures::model::gram::{Fold, FoldOptions};
use motion_signatures::model::{
    cell_gram, Centring, Corpus, LabelPattern, Method, ModelError, ModelOptions, Ranks, Repeats,
    Ridge, SignatureModel, Transfer,
};
use motion_signatures::tensor::Tensor;
use nalgebra::{DMatrix, DVector};

/// A matrix of numbers from `rng`, filled column by column.
fn matrix(rng: &mut Rng, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| rng.next())
}

/// A planted model: core (rp × ra × rj), factors P (people × rp), A (actions × ra), J (g × rj).
struct Planted {
    core: Tensor,
    a: DMatrix<f64>,
    j: DMatrix<f64>,
    p: DMatrix<f64>,
}

impl Planted {
    fn new(rng: &mut Rng, people: usize, actions: usize, g: usize, r: [usize; 3]) -> Planted {
        let core = Tensor::from_fn(r.to_vec(), |_| rng.next()).unwrap();
        Planted {
            core,
            p: matrix(rng, people, r[0]),
            a: matrix(rng, actions, r[1]),
            j: matrix(rng, g, r[2]),
        }
    }

    /// Returns the motion of a person with parameters `p` (rp) doing an action with parameters `a`.
    fn motion(&self, p: &[f64], a: &[f64]) -> Vec<f64> {
        let s = &self.core.shape;
        let mut z = DVector::zeros(s[2]);
        for i in 0..s[0] {
            for k in 0..s[1] {
                for l in 0..s[2] {
                    z[l] += self.core.get(&[i, k, l]).unwrap() * p[i] * a[k];
                }
            }
        }
        (&self.j * z).iter().copied().collect()
    }

    fn person(&self, h: usize) -> Vec<f64> {
        self.p.row(h).iter().copied().collect()
    }

    fn action(&self, e: usize) -> Vec<f64> {
        self.a.row(e).iter().copied().collect()
    }

    /// Builds a corpus of every person × action (one cycle each).
    fn corpus(&self) -> Corpus {
        let mut c = Corpus::new();
        for h in 0..self.p.nrows() {
            for e in 0..self.a.nrows() {
                let labels = BTreeMap::from([
                    ("person".to_string(), format!("p{h}")),
                    ("action".to_string(), format!("a{e}")),
                ]);
                c.push(
                    &format!("p{h}_a{e}"),
                    labels,
                    vec![self.motion(&self.person(h), &self.action(e))],
                    0,
                )
                .unwrap();
            }
        }
        c
    }
}

fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().map(|v| v.abs()).fold(1e-300, f64::max);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

fn model(planted: &Planted, options: &ModelOptions) -> SignatureModel {
    SignatureModel::from_corpus(&planted.corpus(), options).unwrap()
}

#[test]
fn eq7_one_observed_action_reproduces_every_action_of_a_new_person() {
    let mut rng = Rng(7);
    let planted = Planted::new(&mut rng, 6, 4, 40, [3, 4, 12]);
    let new_p = [0.3, -0.8, 0.5];
    let truth: Vec<Vec<f64>> = (0..4)
        .map(|e| planted.motion(&new_p, &planted.action(e)))
        .collect();
    for method in [
        Method::Plain,
        Method::Centred,
        Method::PlainRank3,
        Method::CentredRank3,
    ] {
        let m = model(&planted, &method.options());
        for a in 0..4 {
            let sig = m.signature(&[(a, &truth[a])]).unwrap();
            let synth = m.synthesize(&sig).unwrap();
            for e in 0..4 {
                let err = max_rel_diff(&synth[e], &truth[e]);
                assert!(
                    err < 1e-8,
                    "{method:?}: observed {a}, action {e}: rel err {err}"
                );
            }
        }
    }
}

#[test]
fn eq8_several_observed_actions_determine_a_signature_one_cannot() {
    // Two features per motion and person rank 3: one action gives 2 equations for 3 unknowns.
    let mut rng = Rng(11);
    let planted = Planted::new(&mut rng, 6, 4, 2, [3, 4, 2]);
    let new_p = [0.9, 0.2, -0.6];
    let truth: Vec<Vec<f64>> = (0..4)
        .map(|e| planted.motion(&new_p, &planted.action(e)))
        .collect();
    let m = model(&planted, &Method::Plain.options());
    let one = m
        .synthesize(&m.signature(&[(0, &truth[0])]).unwrap())
        .unwrap();
    assert!(
        max_rel_diff(&one[0], &truth[0]) < 1e-8,
        "eq. 7 must fit the observed action"
    );
    let others_err = (1..4)
        .map(|e| max_rel_diff(&one[e], &truth[e]))
        .fold(0.0, f64::max);
    assert!(
        others_err > 1e-3,
        "one action should not determine the signature ({others_err})"
    );
    let two = m
        .synthesize(&m.signature(&[(0, &truth[0]), (2, &truth[2])]).unwrap())
        .unwrap();
    for e in 0..4 {
        let err = max_rel_diff(&two[e], &truth[e]);
        assert!(err < 1e-7, "eq. 8, action {e}: rel err {err}");
    }
}

#[test]
fn basis_c_synthesizes_a_new_action_for_every_known_person() {
    let mut rng = Rng(23);
    let planted = Planted::new(&mut rng, 6, 5, 30, [4, 2, 10]);
    let new_a = [0.7, -0.4];
    let truth: Vec<Vec<f64>> = (0..6)
        .map(|h| planted.motion(&planted.person(h), &new_a))
        .collect();
    for method in [Method::Plain, Method::Centred] {
        let m = model(&planted, &method.options());
        assert_eq!(
            m.basis_c().shape,
            vec![6, 5, 30],
            "{method:?}: full action rank"
        );
        let (_, motions) = m.new_action(&[(3, &truth[3])]).unwrap();
        for h in 0..6 {
            let err = max_rel_diff(&motions[h], &truth[h]);
            assert!(err < 1e-8, "{method:?}, person {h}: rel err {err}");
        }
        let (_, several) = m.new_action(&[(1, &truth[1]), (4, &truth[4])]).unwrap();
        assert!(max_rel_diff(&several[0], &truth[0]) < 1e-8);
    }
}

#[test]
fn basis_b_has_the_person_rank_and_reconstructs_the_training_data() {
    let mut rng = Rng(5);
    let planted = Planted::new(&mut rng, 5, 3, 20, [2, 3, 6]);
    let m = model(&planted, &Method::Plain.options());
    // Full rank keeps min(5, 3·20) person directions; the data span only 2 of them.
    assert_eq!(m.basis_b().shape, vec![5, 3, 20]);
    let sv = &m.people.hosvd.singular_values[0];
    assert!(sv[2] < 1e-6 * sv[0], "planted person rank 2: {sv:?}");
    for h in 0..5 {
        let synth = m.synthesize(&m.person_signature(h).unwrap()).unwrap();
        for e in 0..3 {
            let truth = planted.motion(&planted.person(h), &planted.action(e));
            assert!(max_rel_diff(&synth[e], &truth) < 1e-9);
        }
    }
}

#[test]
fn recognition_names_the_person_and_action_of_a_training_motion() {
    let mut rng = Rng(99);
    let planted = Planted::new(&mut rng, 6, 4, 50, [4, 4, 12]);
    let m = model(&planted, &Method::Plain.options());
    for h in 0..6 {
        for e in 0..4 {
            let x = planted.motion(&planted.person(h), &planted.action(e));
            let r = m.recognize(&x).unwrap();
            assert_eq!((r.person, r.action), (h, e), "person {h} action {e}: {r:?}");
            assert!(r.distances[h] < 1e-8 && r.action_residuals[e] < 1e-8);
        }
    }
}

#[test]
fn auto_transfer_recovers_an_additive_person_offset() {
    // x_{t,e} = μ_e + δ_t: each person is an offset outside the others' span, the same in every
    // action. The signature explains only the part inside the span; the transfer carries the rest.
    let mut rng = Rng(3);
    let (people, actions, g) = (8, 3, 60);
    let mu: Vec<Vec<f64>> = (0..actions)
        .map(|_| (0..g).map(|_| 5.0 * rng.next()).collect())
        .collect();
    let delta: Vec<Vec<f64>> = (0..=people)
        .map(|_| (0..g).map(|_| rng.next()).collect())
        .collect();
    let mut corpus = Corpus::new();
    for t in 0..people {
        for e in 0..actions {
            let x: Vec<f64> = (0..g).map(|k| mu[e][k] + delta[t][k]).collect();
            let labels = BTreeMap::from([
                ("person".to_string(), format!("p{t}")),
                ("action".to_string(), format!("a{e}")),
            ]);
            corpus
                .push(&format!("p{t}a{e}"), labels, vec![x], 0)
                .unwrap();
        }
    }
    let options = ModelOptions {
        centring: Centring::Mean,
        transfer: Transfer::Auto,
        ..ModelOptions::default()
    };
    let m = SignatureModel::from_corpus(&corpus, &options).unwrap();
    let new: Vec<Vec<f64>> = (0..actions)
        .map(|e| (0..g).map(|k| mu[e][k] + delta[people][k]).collect())
        .collect();
    let sig = m.signature(&[(0, &new[0])]).unwrap();
    assert!(
        (sig.transfer[1] - 1.0).abs() < 1e-6,
        "transfer weights {:?}",
        sig.transfer
    );
    let synth = m.synthesize(&sig).unwrap();
    for e in 1..actions {
        assert!(max_rel_diff(&synth[e], &new[e]) < 1e-6, "action {e}");
    }
    // Without the transfer the person's own offset is lost.
    let plain = SignatureModel::from_corpus(&corpus, &Method::Centred.options()).unwrap();
    let lost = plain
        .synthesize(&plain.signature(&[(0, &new[0])]).unwrap())
        .unwrap();
    assert!(max_rel_diff(&lost[1], &new[1]) > 1e-2);
}

#[test]
fn ridge_shrinks_the_signature_and_zero_ridge_is_the_pseudo_inverse() {
    let mut rng = Rng(17);
    let planted = Planted::new(&mut rng, 6, 4, 30, [3, 4, 10]);
    let d = planted.motion(&[1.0, 2.0, -1.0], &planted.action(1));
    let norm = |s: &[f64]| s.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut last = f64::INFINITY;
    for rho in [0.0, 0.1, 1.0, 10.0] {
        let o = ModelOptions {
            ridge: Ridge::Fixed(rho),
            ..Method::Centred.options()
        };
        let m = model(&planted, &o);
        let n = norm(&m.signature(&[(1, &d)]).unwrap().p);
        assert!(n < last || rho == 0.0, "ρ={rho}: |p|={n} not below {last}");
        last = n;
    }
}

#[test]
fn gram_engine_matches_the_explicit_model() {
    // Random data (not low rank): the leave-one-out engine must give the same synthesized motions
    // as the explicit HOSVD model trained without the held-out person.
    let mut rng = Rng(42);
    let (people, actions, g) = (7, 4, 25);
    let x: Vec<Vec<Vec<f64>>> = (0..people)
        .map(|_| {
            (0..actions)
                .map(|_| (0..g).map(|_| rng.next()).collect())
                .collect()
        })
        .collect();
    let held = 2;
    let mut corpus = Corpus::new();
    for (t, row) in x.iter().enumerate().filter(|(t, _)| *t != held) {
        for (e, v) in row.iter().enumerate() {
            let labels = BTreeMap::from([
                ("person".to_string(), format!("p{t}")),
                ("action".to_string(), format!("a{e}")),
            ]);
            corpus
                .push(&format!("p{t}a{e}"), labels, vec![v.clone()], 0)
                .unwrap();
        }
    }
    // All vectors (held-out included), person-major: index t * actions + e.
    let all = Tensor::from_fn(vec![people * actions, g], |i| {
        x[i[0] / actions][i[0] % actions][i[1]]
    })
    .unwrap();
    let k = cell_gram(&all);
    let ids: Vec<Vec<usize>> = (0..people)
        .filter(|&t| t != held)
        .map(|t| (0..actions).map(|e| t * actions + e).collect())
        .collect();
    let variants = [
        Method::Plain.options(),
        Method::Centred.options(),
        Method::CentredRank3.options(),
        ModelOptions {
            ranks: Ranks {
                person: Some(4),
                action: Some(2),
                features: None,
            },
            ..Method::Centred.options()
        },
        ModelOptions {
            ridge: Ridge::Fixed(0.3),
            transfer: Transfer::Fixed(0.6),
            ..Method::Centred.options()
        },
        ModelOptions {
            ridge: Ridge::Auto,
            transfer: Transfer::Auto,
            ..Method::Centred.options()
        },
    ];
    for options in variants {
        let m = SignatureModel::from_corpus(&corpus, &options).unwrap();
        let fold = Fold::new(&k, ids.clone(), FoldOptions::from_model(&options, true)).unwrap();
        for observed in [vec![1usize], vec![0, 3]] {
            let obs: Vec<(usize, &[f64])> = observed
                .iter()
                .map(|&a| (a, x[held][a].as_slice()))
                .collect();
            let sig = m.signature(&obs).unwrap();
            let synth = m.synthesize(&sig).unwrap();
            let queries: Vec<_> = observed
                .iter()
                .map(|&a| fold.query(&k, held * actions + a, a).unwrap())
                .collect();
            let qref: Vec<_> = queries.iter().collect();
            let sol = fold.solve(&qref, sig.ridge).unwrap();
            for e in 0..actions {
                let coef = fold.coefficients(&qref, &sol, e, sig.transfer[e]).unwrap();
                let fast: Vec<f64> = (0..g)
                    .map(|f| {
                        coef.iter()
                            .enumerate()
                            .map(|(j, c)| c * x[j / actions][j % actions][f])
                            .sum()
                    })
                    .collect();
                let err = max_rel_diff(&fast, &synth[e]);
                assert!(
                    err < 1e-7,
                    "{options:?} observed {observed:?} action {e}: {err}"
                );
            }
        }
    }
}

#[test]
fn gram_engine_rejects_bad_indices_without_panicking() {
    let k = DMatrix::identity(6, 6);
    let ids = vec![vec![0, 1], vec![2, 3], vec![4, 5]];
    let fold = Fold::new(
        &k,
        ids.clone(),
        FoldOptions {
            centred: true,
            row_rank: None,
            cell_rank: None,
        },
    )
    .unwrap();
    assert!(matches!(
        fold.query(&k, 6, 0),
        Err(ModelError::Index {
            index: 6,
            len: 6,
            ..
        })
    ));
    assert!(matches!(
        fold.query(&k, 0, 2),
        Err(ModelError::Index {
            index: 2,
            len: 2,
            ..
        })
    ));
    assert!(fold.query(&DMatrix::identity(5, 5), 0, 0).is_err());
    let q = fold.query(&k, 0, 0).unwrap();
    let sol = fold.solve(&[&q], 0.0).unwrap();
    assert!(fold.base_coefficients(&sol, 2).is_err());
    assert_eq!(fold.base_coefficients(&sol, 1).unwrap().len(), 6);
    let other = Fold::new(
        &k,
        ids[..2].to_vec(),
        FoldOptions {
            centred: false,
            row_rank: Some(1),
            cell_rank: None,
        },
    )
    .unwrap();
    let foreign = other.query(&k, 4, 0).unwrap();
    assert!(
        fold.solve(&[&foreign], 0.0).is_err(),
        "a query of another fold is refused"
    );
    assert!(Fold::new(
        &k,
        vec![vec![0, 9]],
        FoldOptions {
            centred: false,
            row_rank: None,
            cell_rank: None
        }
    )
    .is_err());
}

#[test]
fn repeats_enter_as_mean_or_as_a_repetition_mode() {
    let mut corpus = Corpus::new();
    for (t, e) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
        let labels = BTreeMap::from([
            ("person".to_string(), format!("p{t}")),
            ("action".to_string(), format!("a{e}")),
        ]);
        let base = (t * 2 + e) as f64;
        let cycles = if t == 0 {
            vec![
                vec![base, 1.0],
                vec![base + 2.0, 3.0],
                vec![base + 4.0, 5.0],
            ]
        } else {
            vec![vec![base, 0.0]]
        };
        let rep = if t == 0 { 1 } else { 0 };
        corpus
            .push(&format!("p{t}a{e}"), labels, cycles, rep)
            .unwrap();
    }
    let rep = corpus.tensor(&["person", "action"]).unwrap();
    assert_eq!(rep.tensor.shape, vec![2, 2, 2]);
    assert_eq!(
        rep.tensor.get(&[0, 1, 0]),
        Some(3.0),
        "representative is cycle 1"
    );
    let mean = corpus
        .tensor_with(&["person", "action"], Repeats::Mean)
        .unwrap();
    assert_eq!(mean.tensor.get(&[0, 0, 0]), Some(2.0));
    let mode = corpus
        .tensor_with(&["person", "action"], Repeats::Mode)
        .unwrap();
    assert_eq!(mode.tensor.shape, vec![2, 2, 3, 2]);
    assert_eq!(mode.modes[2].name, "repeat");
    assert_eq!(
        mode.tensor.get(&[0, 0, 0, 0]),
        Some(2.0),
        "representative first"
    );
    assert_eq!(mode.tensor.get(&[0, 0, 1, 0]), Some(0.0));
    assert_eq!(
        mode.tensor.get(&[1, 1, 2, 0]),
        Some(3.0),
        "a single cycle repeats"
    );
    let m = SignatureModel::new(&mode, &Method::Plain.options()).unwrap();
    assert_eq!(m.people.cells(), 6, "cells = action × repeat");
}

#[test]
fn corpus_errors_name_missing_and_doubled_cells() {
    let mut corpus = Corpus::new();
    let lab = |p: &str, a: &str| {
        BTreeMap::from([
            ("person".to_string(), p.to_string()),
            ("action".to_string(), a.to_string()),
        ])
    };
    corpus
        .push("x.bvh", lab("p0", "walk"), vec![vec![1.0]], 0)
        .unwrap();
    corpus
        .push("y.bvh", lab("p1", "run"), vec![vec![1.0]], 0)
        .unwrap();
    let e = corpus
        .tensor(&["person", "action"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("no sample for person=p1, action=walk"), "{e}");
    corpus
        .push("z.bvh", lab("p0", "walk"), vec![vec![2.0]], 0)
        .unwrap();
    let e = corpus
        .tensor(&["person", "action"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("x.bvh and z.bvh fill the same cell"), "{e}");
    let e = corpus
        .push("w.bvh", lab("p2", "walk"), vec![vec![1.0, 2.0]], 0)
        .unwrap_err();
    assert!(
        matches!(
            e,
            ModelError::Dimension {
                expected: 1,
                found: 2,
                ..
            }
        ),
        "{e}"
    );
    let e = corpus.tensor(&["person", "style"]).unwrap_err().to_string();
    assert!(e.contains("no label 'style'"), "{e}");
    let e = corpus
        .push("n.bvh", lab("p2", "walk"), vec![vec![f64::NAN]], 0)
        .unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
}

#[test]
fn model_rejects_bad_observations_with_clear_errors() {
    let mut rng = Rng(1);
    let planted = Planted::new(&mut rng, 4, 3, 10, [2, 3, 5]);
    let m = model(&planted, &Method::Plain.options());
    let short = vec![0.0; 9];
    let e = m.signature(&[(0, &short)]).unwrap_err().to_string();
    assert!(e.contains("expected 10 feature values, found 9"), "{e}");
    let ok = vec![0.0; 10];
    let e = m.signature(&[(3, &ok)]).unwrap_err().to_string();
    assert!(e.contains("index 3 out of range (0..3)"), "{e}");
    assert!(m.signature(&[]).is_err());
    let e = SignatureModel::from_corpus(
        &planted.corpus(),
        &ModelOptions {
            ranks: Ranks {
                person: Some(0),
                ..Ranks::default()
            },
            ..ModelOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("rank must be at least 1"), "{e}");
    assert!(Method::parse("nope")
        .unwrap_err()
        .to_string()
        .contains("plain"));
    assert_eq!(Method::parse("best").unwrap(), Method::BEST);
}

#[test]
fn label_patterns_parse_and_apply() {
    let p = LabelPattern::default();
    let l = p
        .apply("/data/bandai/dataset-1_walk-back_not-confident_001.bvh")
        .unwrap();
    assert_eq!(l["action"], "walk-back");
    assert_eq!(l["person"], "not-confident");
    assert_eq!(l["take"], "001");
    assert!(!l.contains_key("*"));
    let p = LabelPattern::parse("{person}_{action}_{take}").unwrap();
    assert_eq!(p.fields(), vec!["person", "action", "take"]);
    let l = p.apply("old_run_002.BVH").unwrap();
    assert_eq!(
        (
            l["person"].as_str(),
            l["action"].as_str(),
            l["take"].as_str()
        ),
        ("old", "run", "002")
    );
    // Backtracking: an underscore inside the last field.
    let l = LabelPattern::parse("{person}-{action}")
        .unwrap()
        .apply("a-b-c.bvh")
        .unwrap();
    assert_eq!((l["person"].as_str(), l["action"].as_str()), ("a", "b-c"));
    let l = LabelPattern::parse("{{x}}{name}.bvh")
        .unwrap()
        .apply("{x}walk.bvh")
        .unwrap();
    assert_eq!(l["name"], "walk");
}

#[test]
fn bad_label_patterns_and_names_give_clear_errors() {
    let cases = [
        ("", "no named field"),
        ("{person", "never closed"),
        ("person}", "without an opening"),
        ("{}_{action}", "empty field"),
        ("{per son}", "contains ' '"),
        ("{a}_{a}", "appears twice"),
        ("{person}{action}", "cannot be told apart"),
        ("walk_{*}", "no named field"),
    ];
    for (pattern, want) in cases {
        let e = LabelPattern::parse(pattern).unwrap_err();
        assert!(matches!(e, ModelError::Pattern { .. }), "{pattern}");
        assert!(e.to_string().contains(want), "{pattern}: {e}");
    }
    let e = LabelPattern::parse("{person}_{action}_{take}")
        .unwrap()
        .apply("walk-only.bvh")
        .unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("walk-only.bvh") && msg.contains("expected '_'"),
        "{msg}"
    );
    let e = LabelPattern::parse("x_{a}")
        .unwrap()
        .apply("y_b")
        .unwrap_err()
        .to_string();
    assert!(e.contains("expected 'x_' at the start"), "{e}");
    let e = LabelPattern::parse("{a}_")
        .unwrap()
        .apply("b_c")
        .unwrap_err()
        .to_string();
    assert!(e.contains("does not match"), "{e}");
}

#[test]
fn a_fourth_label_mode_makes_an_n_order_model_person_gait_style() {
    // D = S ×1 P ×2 G ×3 T ×4 J, planted at ranks 3 × 2 × 2 × 12: a new person seen in one
    // (gait, style) cell is synthesized exactly in every other cell.
    let mut rng = Rng(23);
    let (people, gaits, styles, g) = (5, 2, 3, 30);
    let core = Tensor::from_fn(vec![3, 2, 2, 12], |_| rng.next()).unwrap();
    let p = matrix(&mut rng, people, 3);
    let gm = matrix(&mut rng, gaits, 2);
    let tm = matrix(&mut rng, styles, 2);
    let j = matrix(&mut rng, g, 12);
    let motion = |pv: &[f64], gi: usize, si: usize| -> Vec<f64> {
        let mut z = DVector::zeros(12);
        for a in 0..3 {
            for b in 0..2 {
                for c in 0..2 {
                    let w = pv[a] * gm[(gi, b)] * tm[(si, c)];
                    for l in 0..12 {
                        z[l] += core.get(&[a, b, c, l]).unwrap() * w;
                    }
                }
            }
        }
        (&j * z).iter().copied().collect()
    };
    let mut corpus = Corpus::new();
    for h in 0..people {
        let pv: Vec<f64> = p.row(h).iter().copied().collect();
        for gi in 0..gaits {
            for si in 0..styles {
                let labels = BTreeMap::from([
                    ("person".to_string(), format!("p{h}")),
                    ("gait".to_string(), format!("g{gi}")),
                    ("style".to_string(), format!("s{si}")),
                ]);
                let name = format!("p{h}_g{gi}_s{si}");
                corpus
                    .push(&name, labels, vec![motion(&pv, gi, si)], 0)
                    .unwrap();
            }
        }
    }
    let data = corpus.tensor(&["person", "gait", "style"]).unwrap();
    assert_eq!(data.tensor.shape, vec![people, gaits, styles, g]);
    let options = ModelOptions {
        action_mode: "gait".into(),
        ..Method::Plain.options()
    };
    let m = SignatureModel::new(&data, &options).unwrap();
    assert_eq!(m.people.cells(), gaits * styles, "cells = gait × style");
    let new_p = [0.4, -0.7, 0.2];
    // Cells flatten the non-person modes first index fastest: cell = gait + gaits · style.
    let truth: Vec<Vec<f64>> = (0..gaits * styles)
        .map(|c| motion(&new_p, c % gaits, c / gaits))
        .collect();
    let observed = 1 + gaits; // gait 1, style 1
    let sig = m.signature(&[(observed, &truth[observed])]).unwrap();
    let synth = m.synthesize(&sig).unwrap();
    assert_eq!(synth.len(), gaits * styles);
    for (c, (s, t)) in synth.iter().zip(&truth).enumerate() {
        let err = max_rel_diff(s, t);
        assert!(
            err < 1e-8,
            "cell {c} (gait {}, style {}): rel err {err}",
            c % gaits,
            c / gaits
        );
    }
}
