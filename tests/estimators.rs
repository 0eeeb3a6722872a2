//! Tests of the research estimators (kernel transfer, the mirror prior): their
//! algebra on planted data, their errors, and their leave-one-out figures on the real Bandai
//! dataset-1.

mod common;

use common::Rng;

use std::collections::BTreeMap;

use motion_signatures::eval::kernel::{KernelRows, KERNEL_RIDGES, KERNEL_SCALES};
use motion_signatures::eval::{
    mirror_estimates, Estimator, EvalData, LeaveOneOut, Metrics, Variant,
};
use motion_signatures::model::align::shift_phase;
use motion_signatures::model::mirror::mirror_prior;
use motion_signatures::model::{Corpus, Method, Repeats, SignatureModel, TRANSFER_MAX};
use motion_signatures::motion::{FeatureScales, Layout, MotionError};
use motion_signatures::skeleton::Canonical;
use nalgebra::DMatrix;

/// Returns `(X, K = XᵀX)` for `n` random vectors of length `g`.
fn random_gram(n: usize, g: usize, rng: &mut Rng) -> (DMatrix<f64>, DMatrix<f64>) {
    let x = DMatrix::from_fn(g, n, |_, _| rng.next());
    let k = x.transpose() * &x;
    (x, k)
}

/// `ids[t][c] = t * cells + c`.
fn grid_ids(rows: usize, cells: usize) -> Vec<Vec<usize>> {
    (0..rows)
        .map(|t| (0..cells).map(|c| t * cells + c).collect())
        .collect()
}

/// Returns ‖X c‖ for coefficients `c`.
fn norm(x: &DMatrix<f64>, c: &[f64]) -> f64 {
    (x * nalgebra::DVector::from_column_slice(c)).norm()
}

#[test]
fn kernel_transfer_with_a_narrow_kernel_copies_the_matching_training_row() {
    let mut rng = Rng(5);
    let (rows, cells, g) = (6, 3, 40);
    let (x, k) = random_gram(rows * cells, g, &mut rng);
    let kr = KernelRows::new(grid_ids(rows, cells), k.nrows()).unwrap();
    // Observing row 2's cell 0 with a tiny bandwidth and ridge selects row 2 alone.
    let fit = kr.fit(&k, &[(0, 2 * cells)], 1e-3, 1e-9).unwrap();
    for e in 0..cells {
        let mut diff = fit.base[e].clone();
        diff[2 * cells + e] -= 1.0;
        assert!(norm(&x, &diff) < 1e-6, "cell {e}: {}", norm(&x, &diff));
    }
    assert!(norm(&x, &fit.residual) < 1e-6);
    // A wide kernel with a huge ridge falls back to the mean of the rows.
    let fit = kr.fit(&k, &[(0, 2 * cells)], 1e6, 1e9).unwrap();
    let mut diff = fit.base[1].clone();
    for t in 0..rows {
        diff[t * cells + 1] -= 1.0 / rows as f64;
    }
    assert!(norm(&x, &diff) < 1e-6);
}

#[test]
fn kernel_selection_stays_on_its_grid_and_inside_the_transfer_box() {
    let mut rng = Rng(8);
    let (rows, cells, g) = (7, 4, 30);
    let (_, k) = random_gram(rows * cells + 1, g, &mut rng);
    let kr = KernelRows::new(grid_ids(rows, cells), k.nrows()).unwrap();
    for observed in [vec![1], vec![0, 2, 3]] {
        let s = kr.select(&k, &observed).unwrap();
        assert!(KERNEL_SCALES.contains(&s.scale), "{s:?}");
        assert_eq!(s.lambda.len(), cells);
        for (e, l) in s.lambda.iter().enumerate() {
            assert!((0.0..=TRANSFER_MAX).contains(l), "{s:?}");
            if observed.contains(&e) {
                assert_eq!(*l, 0.0);
            }
        }
    }
}

#[test]
fn kernel_transfer_rejects_bad_rows_and_options() {
    let mut rng = Rng(3);
    let (_, k) = random_gram(6, 5, &mut rng);
    assert!(KernelRows::new(vec![vec![0, 1]], 6).is_err());
    assert!(KernelRows::new(vec![vec![0, 1], vec![2]], 6).is_err());
    assert!(KernelRows::new(vec![vec![0, 1], vec![2, 9]], 6).is_err());
    let kr = KernelRows::new(vec![vec![0, 1], vec![2, 3], vec![4, 5]], 6).unwrap();
    assert!(kr.fit(&k, &[], 1.0, 1.0).is_err());
    assert!(kr.fit(&k, &[(2, 0)], 1.0, 1.0).is_err());
    assert!(kr.fit(&k, &[(0, 7)], 1.0, 1.0).is_err());
    assert!(kr.fit(&k, &[(0, 1)], 0.0, 1.0).is_err());
    assert!(kr.fit(&k, &[(0, 1)], 1.0, f64::NAN).is_err());
    let two = KernelRows::new(vec![vec![0, 1], vec![2, 3]], 6).unwrap();
    assert!(two.select(&k, &[0]).is_err(), "inner LOO needs 3 rows");
    let small = DMatrix::<f64>::zeros(3, 3);
    assert!(kr.fit(&small, &[(0, 1)], 1.0, 1.0).is_err());
}

#[test]
fn kernel_transfer_finds_the_cluster_of_a_held_out_row() {
    // Two kinds of people: each person's motions are their kind's prototype plus a little noise.
    // Observing one action, a narrow kernel picks the held-out person's kind; the mean of all
    // training people mixes both kinds.
    let mut rng = Rng(23);
    let (people, actions, g) = (8, 4, 18);
    let prototypes: Vec<Vec<Vec<f64>>> = (0..2)
        .map(|_| {
            (0..actions)
                .map(|_| (0..g).map(|_| 5.0 * rng.next()).collect())
                .collect()
        })
        .collect();
    let mut c = motion_signatures::model::Corpus::new();
    for p in 0..people {
        for (e, proto) in prototypes[p % 2].iter().enumerate() {
            let cycles: Vec<Vec<f64>> = (0..2)
                .map(|_| proto.iter().map(|v| v + 0.01 * rng.next()).collect())
                .collect();
            let labels = BTreeMap::from([
                ("person".to_string(), format!("p{p}")),
                ("action".to_string(), format!("a{e}")),
            ]);
            c.push(&format!("p{p}_a{e}"), labels, cycles, 0).unwrap();
        }
    }
    let data = EvalData::from_corpus(&c, &[], "001").unwrap();
    // Plain L2 distance as the metric of these unstructured vectors.
    struct L2;
    impl motion_signatures::eval::Metrics for L2 {
        fn mpjpe(&self, a: &[f64], b: &[f64]) -> f64 {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                .sqrt()
        }
        fn root_velocity_error(&self, _: &[f64], _: &[f64]) -> f64 {
            0.0
        }
        fn duration_error(&self, _: &[f64], _: &[f64]) -> f64 {
            0.0
        }
    }
    let loo = LeaveOneOut::new(&data, &L2).unwrap();
    let kernel = Variant {
        repeats: Repeats::Mean,
        ..Variant::baseline(Estimator::KernelTransfer)
    };
    let t = loo
        .rows(&[Variant::baseline(Estimator::Mean), kernel])
        .unwrap();
    let find = |section: &str, method: &str| {
        t.iter()
            .find(|r| r.section.starts_with(section) && r.method == method)
            .unwrap()
    };
    for section in ["1 observed", "all other actions"] {
        let (k, m) = (
            find(section, "kernel transfer"),
            find(section, "baseline: mean"),
        );
        assert!(k.mpjpe_cm < 0.1 * m.mpjpe_cm, "{section}: {k:?} vs {m:?}");
        assert_eq!(k.cases, m.cases);
    }
    assert_eq!(
        find("1 observed", "kernel transfer").cases,
        people * actions * (actions - 1)
    );
}

#[test]
fn kernel_transfer_beats_transfer_on_real_data_and_keeps_identity() {
    let Some((loaded, data)) = common::locomotion() else {
        return;
    };
    let loo = LeaveOneOut::new(&data, &loaded.layout).unwrap();
    let mut kernel = Variant::baseline(Estimator::KernelTransfer);
    kernel.repeats = Repeats::Mean;
    let rows = loo
        .rows(&[
            Variant::method(Method::Transfer),
            kernel.clone(),
            Variant::mirrored(kernel),
        ])
        .unwrap();
    let find = |section: &str, method: &str| {
        rows.iter()
            .find(|r| r.section.starts_with(section) && r.method == method)
            .unwrap()
    };
    for section in ["1 observed", "all other actions", "new action (basis C): 1"] {
        let (t, k) = (find(section, "transfer"), find(section, "kernel transfer"));
        assert!(k.mpjpe_cm < t.mpjpe_cm, "{section}: {k:?} vs {t:?}");
    }
    let k = find("1 observed", "kernel transfer");
    assert_eq!(k.cases, 450);
    assert!(k.nn_action_pct.unwrap() > 3.0 * 100.0 / 15.0, "{k:?}");
    // The mirror prior: walk-left ↔ walk-right from the mirrored observation. Measured: 1 → 5
    // 6.21 cm / NN-action 25.8 % (kernel transfer 6.29 / 23.6), eq. 8 5.18 / 51.1 % (5.75 / 35.6).
    for (section, gain) in [("1 observed", 0.05), ("all other actions", 0.4)] {
        let (k, m) = (
            find(section, "kernel transfer"),
            find(section, "kernel transfer + mirror"),
        );
        assert!(m.mpjpe_cm < k.mpjpe_cm - gain, "{section}: {m:?} vs {k:?}");
        assert!(
            m.nn_action_pct > k.nn_action_pct,
            "{section}: {m:?} vs {k:?}"
        );
    }
    for section in ["new action (basis C): 1", "new action (basis C): all"] {
        let (k, m) = (
            find(section, "kernel transfer"),
            find(section, "kernel transfer + mirror"),
        );
        let key =
            |r: &motion_signatures::eval::Row| (r.cases, r.mpjpe_cm, r.nn_all_pct, r.nn_action_pct);
        assert_eq!(key(k), key(m), "{section}");
    }
}

#[test]
fn kernel_selection_equals_brute_force_inner_leave_one_out() {
    let mut rng = Rng(41);
    let (rows, cells, g) = (6, 4, 25);
    let (x, k) = random_gram(rows * cells, g, &mut rng);
    let ids = grid_ids(rows, cells);
    let kr = KernelRows::new(ids.clone(), k.nrows()).unwrap();
    let observed = [0, 2];
    let got = kr.select(&k, &observed).unwrap();
    let targets = [1, 3];
    let mut best: Option<(f64, f64, f64, Vec<f64>)> = None;
    for &s in &KERNEL_SCALES {
        for &r in &KERNEL_RIDGES {
            let mut acc = [(0.0, 0.0, 0.0); 4];
            for u in 0..rows {
                let rest: Vec<Vec<usize>> = (0..rows)
                    .filter(|&t| t != u)
                    .map(|t| ids[t].clone())
                    .collect();
                let inner = KernelRows::new(rest, k.nrows()).unwrap();
                let obs: Vec<(usize, usize)> = observed.iter().map(|&c| (c, ids[u][c])).collect();
                let fit = inner.fit(&k, &obs, s, r).unwrap();
                let v = x.clone() * nalgebra::DVector::from_column_slice(&fit.residual);
                for &e in &targets {
                    let mut err = fit.base[e].clone();
                    err[ids[u][e]] -= 1.0;
                    let uvec = x.clone() * nalgebra::DVector::from_column_slice(&err);
                    acc[e].0 += uvec.norm_squared();
                    acc[e].1 += uvec.dot(&v);
                    acc[e].2 += v.norm_squared();
                }
            }
            let mut total = 0.0;
            let mut lambda = vec![0.0; cells];
            for &e in &targets {
                let (uu, uv, vv) = acc[e];
                let l = (-uv / vv).clamp(0.0, TRANSFER_MAX);
                lambda[e] = l;
                total += uu + 2.0 * l * uv + l * l * vv;
            }
            if best.as_ref().map_or(true, |b| total < b.0) {
                best = Some((total, s, r, lambda));
            }
        }
    }
    let (_, s, r, lambda) = best.unwrap();
    assert_eq!((got.scale, got.ridge), (s, r), "{got:?}");
    for (a, b) in got.lambda.iter().zip(&lambda) {
        assert!((a - b).abs() < 1e-9, "{got:?} vs {lambda:?}");
    }
}

#[test]
fn mirroring_swaps_sides_negates_lateral_values_and_is_an_involution() {
    let layout = Layout::new(4, FeatureScales::default());
    let mut rng = Rng(17);
    let f: Vec<f64> = (0..layout.len()).map(|_| rng.next()).collect();
    let m = layout.mirror(&f).unwrap();
    assert_eq!(
        layout.mirror(&m).unwrap(),
        f,
        "mirroring twice is the identity"
    );
    let slot = |j: Canonical| layout.joints.iter().position(|&x| x == j).unwrap();
    for k in 0..layout.frames {
        for (a, b) in [
            (Canonical::LeftKnee, Canonical::RightKnee),
            (Canonical::RightWrist, Canonical::LeftWrist),
            (Canonical::Head, Canonical::Head),
        ] {
            let (i, j) = (
                layout.position_index(k, slot(a), 0),
                layout.position_index(k, slot(b), 0),
            );
            assert_eq!(m[i], -f[j], "lateral coordinate");
            assert_eq!((m[i + 1], m[i + 2]), (f[j + 1], f[j + 2]), "up and forward");
        }
        let v = layout.velocity_index(k, 0);
        assert_eq!(
            [m[v], m[v + 1], m[v + 2], m[v + 3]],
            [f[v], -f[v + 1], f[v + 2], -f[v + 3]]
        );
    }
    let d = layout.duration_index();
    assert_eq!(m[d], f[d]);
    for j in Canonical::ALL {
        assert_eq!(j.mirror().mirror(), j);
    }
    assert!(matches!(
        layout.mirror(&f[1..]),
        Err(MotionError::Shape { .. })
    ));
    let mut one_sided = layout.clone();
    one_sided.joints.retain(|&j| j != Canonical::RightToe);
    let g: Vec<f64> = vec![0.0; one_sided.len()];
    let e = one_sided.mirror(&g).unwrap_err();
    assert_eq!(
        e,
        MotionError::NoMirror {
            joint: Canonical::LeftToe.name()
        }
    );
}

/// A planted grid of `people` × (walk, walk-left, walk-right) on a real layout of 8 samples: walk
/// and walk-left are a shared random motion plus a small personal one, walk-right is exactly each
/// person's walk-left mirrored and half a cycle on.
fn mirror_grid(people: usize) -> (Layout, EvalData) {
    let layout = Layout::new(8, FeatureScales::default());
    let g = layout.len();
    let mut rng = Rng(23);
    let shared: Vec<Vec<f64>> = (0..2)
        .map(|_| (0..g).map(|_| 10.0 * rng.next()).collect())
        .collect();
    let mut corpus = Corpus::new();
    for p in 0..people {
        let own: Vec<Vec<f64>> = shared
            .iter()
            .map(|s| s.iter().map(|v| v + 0.5 * rng.next()).collect())
            .collect();
        let right = shift_phase(&layout, &layout.mirror(&own[1]).unwrap(), 4);
        for (action, f) in [
            ("walk", &own[0]),
            ("walk-left", &own[1]),
            ("walk-right", &right),
        ] {
            let labels = BTreeMap::from([
                ("person".to_string(), format!("p{p}")),
                ("action".to_string(), action.to_string()),
                ("take".to_string(), "001".to_string()),
            ]);
            corpus
                .push(&format!("p{p}_{action}"), labels, vec![f.clone()], 0)
                .unwrap();
        }
    }
    let data = EvalData::from_corpus(&corpus, &["walk", "walk-left", "walk-right"], "001").unwrap();
    (layout, data)
}

#[test]
fn mirror_estimates_recover_a_planted_mirror_pair_exactly() {
    let (layout, data) = mirror_grid(4);
    let est = mirror_estimates(&data, &layout, |i| data.clips[i].features().to_vec()).unwrap();
    for p in 0..4 {
        assert!(est[3 * p].is_none(), "walk has no partner");
        for e in [1, 2] {
            assert_eq!(
                est[3 * p + e].as_deref(),
                Some(data.clips[3 * p + e].features()),
                "person {p}, action {e}"
            );
        }
    }
}

#[test]
fn the_mirror_prior_makes_planted_mirror_targets_exact_and_leaves_new_actions_alone() {
    let people = 4;
    let (layout, data) = mirror_grid(people);
    let loo = LeaveOneOut::new(&data, &layout).unwrap();
    let mean = Variant::baseline(Estimator::Mean);
    let mirrored = Variant::mirrored(mean.clone());
    assert_eq!(mirrored.name, "baseline: mean + mirror");
    let t = loo.table(&[mean.clone(), mirrored.clone()]).unwrap();
    let row = |section: &str, v: &Variant| t.find(section, &v.name).unwrap().clone();
    // The mean baseline's error on every mirror target, computed here.
    let clip = |p: usize, e: usize| data.clips[3 * p + e].features();
    let mean_error = |p: usize, e: usize| {
        let g = layout.len();
        let m: Vec<f64> = (0..g)
            .map(|i| {
                (0..people)
                    .filter(|&q| q != p)
                    .map(|q| clip(q, e)[i])
                    .sum::<f64>()
                    / (people - 1) as f64
            })
            .collect();
        layout.mpjpe(&m, clip(p, e))
    };
    let on_mirror_targets: f64 = (0..people)
        .map(|p| mean_error(p, 1) + mean_error(p, 2))
        .sum();
    assert!(on_mirror_targets > 1.0);
    for section in ["1 observed", "all other actions"] {
        let (a, b) = (row(section, &mean), row(section, &mirrored));
        assert_eq!(a.cases, b.cases);
        let n = a.cases as f64;
        let expected = a.mpjpe_cm * n - on_mirror_targets;
        assert!(
            (b.mpjpe_cm * n - expected).abs() < 1e-9 * expected.max(1.0),
            "{section}: {} vs {expected}",
            b.mpjpe_cm * n
        );
        // Each mirror target is the person's own motion: nearest of all.
        let hits = b.nn_all_pct.unwrap() * n / 100.0;
        assert!(hits.round() >= (2 * people) as f64, "{section}: {b:?}");
    }
    for section in ["new action (basis C): 1", "new action (basis C): all"] {
        assert_eq!(
            row(section, &mean).mpjpe_cm,
            row(section, &mirrored).mpjpe_cm
        );
    }
    // Alone (without the inner estimator's row to share its motions), the same figures.
    for alone in loo.rows(std::slice::from_ref(&mirrored)).unwrap() {
        let twin = t.find(&alone.section, &alone.method).unwrap();
        assert_eq!(
            (alone.cases, alone.nn_all_pct, alone.nn_action_pct),
            (twin.cases, twin.nn_all_pct, twin.nn_action_pct)
        );
        assert!((alone.mpjpe_cm - twin.mpjpe_cm).abs() < 1e-12 * twin.mpjpe_cm.max(1.0));
    }
    // Without a layout the prior is unavailable, and says so.
    struct NoLayout;
    impl Metrics for NoLayout {
        fn mpjpe(&self, a: &[f64], b: &[f64]) -> f64 {
            a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum()
        }
        fn root_velocity_error(&self, _: &[f64], _: &[f64]) -> f64 {
            0.0
        }
        fn duration_error(&self, _: &[f64], _: &[f64]) -> f64 {
            0.0
        }
    }
    let bare = LeaveOneOut::new(&data, &NoLayout).unwrap();
    let e = bare.rows(&[mirrored]).unwrap_err().to_string();
    assert!(e.contains("mirror prior needs the feature layout"), "{e}");
}

#[test]
fn the_page_synthesis_with_the_mirror_prior_beats_the_model_on_real_mirror_targets() {
    let Some((loaded, data)) = common::locomotion() else {
        return;
    };
    let corpus = loaded.corpus.filter("take", &["001"]);
    let at = |names: &[String], a: &str| names.iter().position(|n| n == a).unwrap();
    let options = Method::Centred.options();
    let (mut model_error, mut mirror_error) = (0.0, 0.0);
    for (h, person) in data.people.iter().enumerate() {
        let others: Vec<&str> = data
            .people
            .iter()
            .filter(|p| *p != person)
            .map(String::as_str)
            .collect();
        let train = corpus.filter("person", &others);
        let m = SignatureModel::from_corpus(&train, &options).unwrap();
        let actions = &m.data.modes[m.action_mode].levels;
        let (left, right) = (at(actions, "walk-left"), at(actions, "walk-right"));
        let clip = |a: &str| data.clip(h, at(&data.actions, a)).unwrap().features();
        let refs = [(left, clip("walk-left"))];
        let mut motions = m.synthesize(&m.signature(&refs).unwrap()).unwrap();
        let truth = clip("walk-right");
        model_error += loaded.layout.mpjpe(&motions[right], truth);
        let templates = &m.people.cell_means;
        let replaced =
            mirror_prior(&mut motions, &refs, actions, templates, &loaded.layout).unwrap();
        assert_eq!(replaced, vec![right], "{person}");
        mirror_error += loaded.layout.mpjpe(&motions[right], truth);
    }
    let n = data.people.len() as f64;
    let (model_error, mirror_error) = (model_error / n, mirror_error / n);
    assert!(
        mirror_error < 4.5 && mirror_error < 0.8 * model_error,
        "walk-right from walk-left: mirror {mirror_error:.2} cm, model {model_error:.2} cm"
    );
}
