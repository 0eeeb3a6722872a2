//! Evaluation tests: the leave-one-out engine against the explicit model on synthetic grids, exact
//! recovery on planted data, and the real Bandai dataset-1 table.

mod common;

use common::Rng;

use std::collections::BTreeMap;

use motion_signatures::eval::{
    paper_experiment, Estimator, EvalData, LeaveOneOut, Metrics, PaperSetup, Table, TablePart,
    Variant,
};
use motion_signatures::model::{Corpus, Method, Repeats, SignatureModel};

/// Metrics of a synthetic layout: consecutive triples are "joints"; no velocity or duration.
struct Triples;
impl Metrics for Triples {
    fn mpjpe(&self, a: &[f64], b: &[f64]) -> f64 {
        let n = a.len() / 3;
        (0..n)
            .map(|j| {
                (0..3)
                    .map(|c| (a[3 * j + c] - b[3 * j + c]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .sum::<f64>()
            / n as f64
    }
    fn root_velocity_error(&self, _: &[f64], _: &[f64]) -> f64 {
        0.0
    }
    fn duration_error(&self, a: &[f64], b: &[f64]) -> f64 {
        (a[0] - b[0]).abs()
    }
}

/// A grid of `people × actions` clips with two or three cycles each; `f(p, e, k)` gives feature `k`.
fn corpus(
    people: usize,
    actions: usize,
    g: usize,
    mut f: impl FnMut(usize, usize, usize) -> f64,
    rng: &mut Rng,
) -> Corpus {
    let mut c = Corpus::new();
    for p in 0..people {
        for e in 0..actions {
            let base: Vec<f64> = (0..g).map(|k| f(p, e, k)).collect();
            let cycles: Vec<Vec<f64>> = (0..2 + (p + e) % 2)
                .map(|r| {
                    base.iter()
                        .map(|v| if r == 0 { *v } else { v + 0.05 * rng.next() })
                        .collect()
                })
                .collect();
            let labels = BTreeMap::from([
                ("person".to_string(), format!("p{p}")),
                ("action".to_string(), format!("a{e}")),
                ("take".to_string(), "001".to_string()),
            ]);
            c.push(&format!("p{p}_a{e}"), labels, cycles, 0).unwrap();
        }
    }
    c
}

fn section<'a>(t: &'a Table, prefix: &str, method: &str) -> &'a motion_signatures::eval::Row {
    t.find(prefix, method)
        .unwrap_or_else(|| panic!("no row {method} in '{prefix}'"))
}

#[test]
fn planted_data_is_recovered_exactly_by_the_plain_method() {
    // Person rank 3 < 5 training people: every held-out person lies in the span of the others.
    let mut rng = Rng(9);
    let (people, actions, g) = (6, 4, 30);
    let pf: Vec<Vec<f64>> = (0..people)
        .map(|_| (0..3).map(|_| rng.next()).collect())
        .collect();
    let basis: Vec<Vec<Vec<f64>>> = (0..actions)
        .map(|_| {
            (0..3)
                .map(|_| (0..g).map(|_| rng.next()).collect())
                .collect()
        })
        .collect();
    let c = corpus(
        people,
        actions,
        g,
        |p, e, k| (0..3).map(|i| pf[p][i] * basis[e][i][k]).sum(),
        &mut rng,
    );
    let data = EvalData::from_corpus(&c, &[], "001").unwrap();
    let loo = LeaveOneOut::new(&data, &Triples).unwrap();
    let t = loo.table(&[Variant::method(Method::Plain)]).unwrap();
    for prefix in ["1 observed", "all other actions"] {
        let r = section(&t, prefix, "plain");
        assert!(r.mpjpe_cm < 1e-6, "{prefix}: {r:?}");
        assert_eq!(r.nn_all_pct, Some(100.0), "{prefix}");
    }
    assert_eq!(
        section(&t, "1 observed", "plain").cases,
        people * actions * (actions - 1)
    );
}

#[test]
fn leave_one_out_rows_equal_the_explicit_model_case_by_case() {
    let mut rng = Rng(31);
    let (people, actions, g) = (6, 4, 24);
    let c = corpus(people, actions, g, |_, _, _| 0.0, &mut rng);
    // Replace the representative cycles by random data (the repeats stay near zero).
    let mut c2 = Corpus::new();
    for s in &c.samples {
        let mut cycles = s.cycles.clone();
        cycles[0] = (0..g).map(|_| rng.next()).collect();
        c2.push(&s.name, s.labels.clone(), cycles, 0).unwrap();
    }
    let data = EvalData::from_corpus(&c2, &[], "001").unwrap();
    let loo = LeaveOneOut::new(&data, &Triples).unwrap();
    let variants = vec![
        Variant::baseline(Estimator::Mean),
        Variant::baseline(Estimator::Additive),
        Variant::method(Method::Plain),
        Variant::method(Method::CentredRank3),
        Variant::method(Method::CentredRidge),
        Variant::method(Method::Transfer),
    ];
    let table = loo.table(&variants).unwrap();
    let value = |p: usize, e: usize, repeats: Repeats| -> Vec<f64> {
        let clip = data.clip(p, e).unwrap();
        match repeats {
            Repeats::Mean => clip.mean(),
            _ => clip.features().to_vec(),
        }
    };
    for v in &variants {
        let Estimator::Model(options) = &v.estimator else {
            continue;
        };
        // Eq. 7 (one observed action) and basis C (one observed person), explicitly.
        let (mut sum_b, mut n_b, mut sum_c, mut n_c) = (0.0, 0, 0.0, 0);
        for h in 0..people {
            let mut train = Corpus::new();
            for s in &c2.samples {
                if s.labels["person"] != format!("p{h}") {
                    train
                        .push(&s.name, s.labels.clone(), s.cycles.clone(), 0)
                        .unwrap();
                }
            }
            let m = SignatureModel::from_corpus(&train, options).unwrap();
            for a in 0..actions {
                let obs = value(h, a, options.repeats);
                let synth = m.synthesize(&m.signature(&[(a, &obs)]).unwrap()).unwrap();
                for e in (0..actions).filter(|&e| e != a) {
                    sum_b += Triples.mpjpe(&synth[e], data.clip(h, e).unwrap().features());
                    n_b += 1;
                }
            }
        }
        for e in 0..actions {
            let mut train = Corpus::new();
            for s in &c2.samples {
                if s.labels["action"] != format!("a{e}") {
                    train
                        .push(&s.name, s.labels.clone(), s.cycles.clone(), 0)
                        .unwrap();
                }
            }
            let m = SignatureModel::from_corpus(&train, options).unwrap();
            for p0 in 0..people {
                let obs = value(p0, e, options.repeats);
                let (_, motions) = m.new_action(&[(p0, &obs)]).unwrap();
                for q in (0..people).filter(|&q| q != p0) {
                    sum_c += Triples.mpjpe(&motions[q], data.clip(q, e).unwrap().features());
                    n_c += 1;
                }
            }
        }
        let rb = section(&table, "1 observed", &v.name);
        let rc = section(&table, "new action (basis C): 1 person", &v.name);
        assert_eq!((rb.cases, rc.cases), (n_b, n_c));
        let (eb, ec) = (sum_b / n_b as f64, sum_c / n_c as f64);
        assert!(
            (rb.mpjpe_cm - eb).abs() < 1e-9 * eb.max(1.0),
            "{}: eq. 7 {} vs {eb}",
            v.name,
            rb.mpjpe_cm
        );
        assert!(
            (rc.mpjpe_cm - ec).abs() < 1e-9 * ec.max(1.0),
            "{}: basis C {} vs {ec}",
            v.name,
            rc.mpjpe_cm
        );
    }
    // The mean baseline by hand.
    let mut sum = 0.0;
    for h in 0..people {
        for e in 0..actions {
            let mean: Vec<f64> = (0..g)
                .map(|k| {
                    (0..people)
                        .filter(|&t| t != h)
                        .map(|t| data.clip(t, e).unwrap().features()[k])
                        .sum::<f64>()
                        / (people - 1) as f64
                })
                .collect();
            sum += (actions - 1) as f64 * Triples.mpjpe(&mean, data.clip(h, e).unwrap().features());
        }
    }
    let mean_row = section(&table, "1 observed", "baseline: mean");
    assert!((mean_row.mpjpe_cm - sum / mean_row.cases as f64).abs() < 1e-9);
}

#[test]
fn a_table_merged_from_parts_equals_one_table() {
    let mut rng = Rng(17);
    let (people, actions, g) = (7, 4, 18);
    let mut values = Rng(23);
    let c = corpus(people, actions, g, |_, _, _| values.next(), &mut rng);
    let data = EvalData::from_corpus(&c, &[], "001").unwrap();
    let loo = LeaveOneOut::new(&data, &Triples).unwrap();
    let variants = vec![
        Variant::baseline(Estimator::Mean),
        Variant::method(Method::Plain),
        Variant::method(Method::Transfer),
        Variant::baseline(Estimator::KernelTransfer),
    ];
    let whole = loo.table(&variants).unwrap();
    // 7 + 4 held-out rows: 11 parts leave each one row, 13 leave two parts empty.
    for count in [1, 2, 3, 11, 13] {
        let mut parts: Vec<TablePart> = (0..count)
            .map(|i| {
                let bytes = loo.part(&variants, i, count).unwrap().to_bytes();
                TablePart::from_bytes(&bytes).unwrap()
            })
            .collect();
        parts.reverse();
        assert_eq!(
            TablePart::merge(&parts, &variants).unwrap(),
            whole,
            "{count} parts"
        );
    }
    let two: Vec<TablePart> = (0..2).map(|i| loo.part(&variants, i, 2).unwrap()).collect();
    let merge_err = |parts: &[TablePart], variants: &[Variant]| {
        TablePart::merge(parts, variants).unwrap_err().to_string()
    };
    assert!(merge_err(&two[..1], &variants).contains("part 1 of 2 is missing"));
    let twice = [two[0].clone(), two[0].clone()];
    assert!(merge_err(&twice, &variants).contains("part 0 is given twice"));
    assert!(merge_err(&two, &variants[..3]).contains("other variants"));
    let mut lost = two.clone();
    lost[1].people[0] = "someone else".into();
    assert!(merge_err(&lost, &variants).contains("another data grid"));
    assert!(merge_err(&[], &variants).contains("no parts"));
    let e = loo.part(&variants, 2, 2).unwrap_err().to_string();
    assert!(e.contains("part 2 of 2"), "{e}");
    // The last part holds the noise floors: every cut of its bytes is an error, never a panic.
    let bytes = two[1].to_bytes();
    assert_eq!(TablePart::from_bytes(&bytes).unwrap(), two[1]);
    for n in 0..bytes.len() {
        let e = TablePart::from_bytes(&bytes[..n]).unwrap_err().to_string();
        assert!(e.contains("leave-one-out table part"), "{n}: {e}");
    }
}

#[test]
fn evaluation_data_errors_are_clear() {
    let mut rng = Rng(2);
    let c = corpus(1, 3, 6, |_, _, _| 1.0, &mut rng);
    let e = EvalData::from_corpus(&c, &[], "001")
        .unwrap_err()
        .to_string();
    assert!(e.contains("at least 2 people"), "{e}");
    // Two people and two actions are enough.
    let c = corpus(2, 2, 6, |_, _, _| 1.0, &mut rng);
    assert!(EvalData::from_corpus(&c, &[], "001").is_ok());
    // Every missing cell is named at once.
    let c = corpus(4, 3, 6, |_, _, _| 1.0, &mut rng);
    let e = EvalData::from_corpus(&c, &["a0", "jump"], "001")
        .unwrap_err()
        .to_string();
    assert!(e.contains("4 of 8 cells have no clip"), "{e}");
    assert!(e.contains("p0/jump, p1/jump, p2/jump, p3/jump"), "{e}");
}

#[test]
fn real_data_table_matches_the_reference_and_the_best_method_wins() {
    let Some((loaded, data)) = common::locomotion() else {
        return;
    };
    assert_eq!((data.people.len(), data.actions.len()), (15, 6));
    assert!(
        loaded
            .skipped
            .iter()
            .any(|(f, _)| f == "dataset-1_walk_normal_002.bvh"),
        "the 31-frame second take is no noise floor: {:?}",
        loaded.skipped
    );
    assert_eq!(data.second_takes.len(), 14);
    let variants = vec![
        Variant::baseline(Estimator::Mean),
        Variant::baseline(Estimator::Additive),
        Variant::method(Method::Plain),
        Variant::method(Method::BEST),
    ];
    let loo = LeaveOneOut::new(&data, &loaded.layout).unwrap();
    let t = loo.table(&variants).unwrap();
    let one = |m: &str| section(&t, "1 observed", m);
    let plain = one("plain");
    assert_eq!(plain.cases, 450);
    assert!(
        (7.0..12.0).contains(&plain.mpjpe_cm),
        "plain MPJPE {} cm",
        plain.mpjpe_cm
    );
    let mean = one("baseline: mean");
    let best = one(Method::BEST.name());
    assert!(
        best.mpjpe_cm < mean.mpjpe_cm && best.mpjpe_cm < plain.mpjpe_cm,
        "{best:?} vs {mean:?} / {plain:?}"
    );
    assert!(
        best.nn_action_pct.unwrap() > 2.0 * 100.0 / 15.0,
        "identity above chance: {best:?}"
    );
    let additive = one("baseline: additive");
    assert!(additive.nn_action_pct.unwrap() > mean.nn_action_pct.unwrap());
    // Several observed actions help.
    let best8 = section(&t, "all other actions", Method::BEST.name());
    assert!(best8.mpjpe_cm < best.mpjpe_cm);
    let noise = |m: &str| section(&t, "noise floor", m);
    let take2 = noise("walk take 2 vs take 1");
    let repeat = noise("another cycle of the same clip");
    assert_eq!(take2.cases, 14);
    assert!(repeat.mpjpe_cm < take2.mpjpe_cm, "{repeat:?} vs {take2:?}");
    assert!(
        take2.mpjpe_cm < mean.mpjpe_cm,
        "a real take beats every synthesis"
    );
    // The JSON `mosig eval --json` prints: every row, the context row without identity figures.
    let json: serde_json::Value = serde_json::to_value(&t).unwrap();
    let rows = json["rows"].as_array().unwrap();
    assert_eq!(rows.len(), t.rows.len());
    let context = rows
        .iter()
        .find(|r| r["method"] == "a different person, same action")
        .unwrap();
    assert!(context["nn_action_pct"].is_null() && context["mpjpe_cm"].as_f64() > Some(0.0));
    assert_eq!(rows[0]["nn_action_pct"].as_f64(), t.rows[0].nn_action_pct);
    // The paper's own experiment with real ground truth.
    let paper = paper_experiment(
        &data,
        &loaded.layout,
        &PaperSetup::default(),
        &[Method::Plain, Method::BEST],
    )
    .unwrap();
    assert_eq!(paper.cases.len(), 2 * 2 + 2 * 2);
    for c in &paper.cases {
        assert!(
            c.mpjpe_cm.is_finite() && c.mpjpe_cm > 0.0 && c.mpjpe_cm < 30.0,
            "{c:?}"
        );
        assert!(c.target == "run" || c.target == "dash");
    }
}
