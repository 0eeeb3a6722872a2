//! Tensor algebra, HOSVD and HOOI against the Kolda–Bader example and structural invariants.

use motion_signatures::tensor::{
    Hooi, HooiInit, HooiOptions, Hosvd, HosvdOptions, ModeFactor, Tensor, TensorError,
};
use nalgebra::DMatrix;

/// Kolda & Bader (2009) 3×4×2 example: X(:,:,1) = [1 4 7 10; 2 5 8 11; 3 6 9 12], X(:,:,2) = 13..24.
fn kolda_bader() -> Tensor {
    Tensor::new(vec![3, 4, 2], (1..=24).map(f64::from).collect()).unwrap()
}

fn matrix(rows: usize, cols: usize, row_major: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(rows, cols, row_major)
}

/// SplitMix64 followed by Box–Muller: a seeded normal generator for reproducible test tensors.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
    fn tensor(&mut self, shape: &[usize]) -> Tensor {
        let len = shape.iter().product();
        Tensor::new(shape.to_vec(), (0..len).map(|_| self.normal()).collect()).unwrap()
    }
    fn matrix(&mut self, rows: usize, cols: usize) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| self.normal())
    }
}

fn max_abs_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).amax()
}

fn assert_orthonormal(u: &DMatrix<f64>, what: &str) {
    let gram = u.transpose() * u;
    let err = max_abs_diff(&gram, &DMatrix::identity(u.ncols(), u.ncols()));
    assert!(err < 1e-12, "{what}: ‖UᵀU − I‖_max = {err:e}");
}

fn assert_hosvd_invariants(t: &Tensor, h: &Hosvd) {
    assert_eq!(h.factors.len(), t.order());
    for (n, (u, s)) in h.factors.iter().zip(&h.singular_values).enumerate() {
        assert_eq!(u.nrows(), t.shape[n], "factor {n} rows");
        assert_eq!(u.ncols(), h.core.shape[n], "factor {n} cols vs core");
        assert_orthonormal(u, &format!("factor {n}"));
        assert!(
            s.windows(2).all(|w| w[0] >= w[1]),
            "mode {n} singular values increase: {s:?}"
        );
        assert!(
            s.iter().all(|v| v.is_finite() && *v >= 0.0),
            "mode {n}: {s:?}"
        );
        for col in u.column_iter() {
            let lead = col
                .iter()
                .copied()
                .fold(0.0f64, |m, v| if v.abs() > m.abs() { v } else { m });
            assert!(lead > 0.0, "mode {n}: sign rule violated ({lead})");
        }
    }
    assert!(h.core.data.iter().all(|v| v.is_finite()));
}

#[test]
fn kolda_bader_unfoldings_match_the_paper() {
    let x = kolda_bader();
    let x1 = matrix(
        3,
        8,
        &[
            1., 4., 7., 10., 13., 16., 19., 22., //
            2., 5., 8., 11., 14., 17., 20., 23., //
            3., 6., 9., 12., 15., 18., 21., 24.,
        ],
    );
    let x2 = matrix(
        4,
        6,
        &[
            1., 2., 3., 13., 14., 15., //
            4., 5., 6., 16., 17., 18., //
            7., 8., 9., 19., 20., 21., //
            10., 11., 12., 22., 23., 24.,
        ],
    );
    let x3 = matrix(2, 12, &(1..=24).map(f64::from).collect::<Vec<_>>());
    assert_eq!(x.unfold(0).unwrap(), x1);
    assert_eq!(x.unfold(1).unwrap(), x2);
    assert_eq!(x.unfold(2).unwrap(), x3);
    for (n, m) in [x1, x2, x3].iter().enumerate() {
        assert_eq!(
            Tensor::fold(n, m, &x.shape).unwrap(),
            x,
            "fold(unfold) mode {n}"
        );
    }
    assert_eq!(x.get(&[2, 3, 1]), Some(24.0));
    assert_eq!(x.get(&[1, 0, 1]), Some(14.0));
    assert_eq!(x.get(&[3, 0, 0]), None);
    assert_eq!(x.get(&[0, 0]), None);
    assert_eq!(x.norm(), 70.0, "sqrt(1² + … + 24²) = 70");
}

#[test]
fn kolda_bader_mode_one_product() {
    let x = kolda_bader();
    let u = matrix(2, 3, &[1., 3., 5., 2., 4., 6.]);
    let y = x.mode_product(0, &u).unwrap();
    assert_eq!(y.shape, vec![2, 4, 2]);
    let expected = Tensor::from_fn(vec![2, 4, 2], |i| {
        let slab1 = [[22., 49., 76., 103.], [28., 64., 100., 136.]];
        let slab2 = [[130., 157., 184., 211.], [172., 208., 244., 280.]];
        if i[2] == 0 {
            slab1[i[0]][i[1]]
        } else {
            slab2[i[0]][i[1]]
        }
    })
    .unwrap();
    assert_eq!(y, expected);
}

#[test]
fn mode_products_agree_with_unfolded_matrix_products() {
    let mut rng = Rng(7);
    for shape in [
        vec![5usize, 7, 3],
        vec![20, 3, 4, 2],
        vec![1, 9, 1],
        vec![17, 40],
        vec![6],
    ] {
        let t = rng.tensor(&shape);
        for n in 0..shape.len() {
            for j in [1usize, 4, 23] {
                let u = rng.matrix(j, shape[n]);
                let y = t.mode_product(n, &u).unwrap();
                let mut ys = shape.clone();
                ys[n] = j;
                let expected = Tensor::fold(n, &(&u * t.unfold(n).unwrap()), &ys).unwrap();
                let err = expected.relative_error(&y).unwrap();
                assert!(err < 1e-13, "shape {shape:?} mode {n} J={j}: {err:e}");
            }
        }
    }
}

#[test]
fn full_rank_hosvd_of_kolda_bader_reconstructs_exactly() {
    let x = kolda_bader();
    let h = Hosvd::new(&x, &HosvdOptions::default()).unwrap();
    assert_eq!(h.ranks(), &[3, 4, 2]);
    assert_hosvd_invariants(&x, &h);
    let err = x.relative_error(&h.reconstruct().unwrap()).unwrap();
    assert!(err <= 1e-10, "relative reconstruction error {err:e}");
    // Entries are affine in the indices, so every unfolding has rank 2.
    for (n, s) in h.singular_values.iter().enumerate() {
        assert!(
            s[1] > 1.0 && s.iter().skip(2).all(|v| *v < 1e-6 * s[0]),
            "mode {n}: {s:?}"
        );
    }
    assert_eq!(h.error_bound, 0.0);
}

#[test]
fn hosvd_singular_values_match_unfolding_svd() {
    let mut rng = Rng(11);
    for shape in [vec![6usize, 5, 4], vec![3, 4, 50], vec![2, 30, 3]] {
        let t = rng.tensor(&shape);
        let h = Hosvd::new(&t, &HosvdOptions::default()).unwrap();
        assert_hosvd_invariants(&t, &h);
        for n in 0..shape.len() {
            let mut sv: Vec<f64> = t
                .unfold(n)
                .unwrap()
                .singular_values()
                .iter()
                .copied()
                .collect();
            sv.sort_by(|a, b| b.total_cmp(a));
            for (a, b) in sv.iter().zip(&h.singular_values[n]) {
                assert!(
                    (a - b).abs() < 1e-9 * sv[0],
                    "shape {shape:?} mode {n}: {a} vs {b}"
                );
            }
            let u = &h.factors[n];
            let x = t.unfold(n).unwrap();
            let projected = u * (u.transpose() * &x);
            assert!(
                max_abs_diff(&projected, &x) < 1e-10,
                "span of U_{n} misses X({n})"
            );
        }
        let err = t.relative_error(&h.reconstruct().unwrap()).unwrap();
        assert!(err <= 1e-10, "shape {shape:?}: {err:e}");
    }
}

#[test]
fn shape_errors_are_typed_and_name_the_mode() {
    let x = kolda_bader();
    let bad = DMatrix::<f64>::zeros(2, 5);
    let err = x.mode_product(1, &bad).unwrap_err();
    assert!(
        matches!(err, TensorError::MatrixShape { mode: 1, .. }),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains("mode 1") && msg.contains("3×4×2") && msg.contains("2×5"),
        "{msg}"
    );
    assert!(matches!(
        x.unfold(3),
        Err(TensorError::ModeOutOfRange { mode: 3, order: 3 })
    ));
    assert!(matches!(
        Tensor::new(vec![3, 4], vec![0.0; 11]),
        Err(TensorError::DataLength {
            expected: 12,
            actual: 11,
            ..
        })
    ));
    assert!(matches!(
        Tensor::zeros(vec![3, 0]),
        Err(TensorError::EmptyMode { mode: 1, .. })
    ));
    assert!(matches!(Tensor::zeros(vec![]), Err(TensorError::NoModes)));
    assert!(matches!(
        Tensor::fold(0, &DMatrix::zeros(3, 7), &[3, 4, 2]),
        Err(TensorError::MatrixShape { mode: 0, .. })
    ));
    let broken = Tensor {
        shape: vec![3, 4, 2],
        data: vec![1.0; 5],
    };
    assert!(broken.unfold(0).is_err() && broken.mode_product(0, &bad).is_err());
    assert!(Hosvd::new(&broken, &HosvdOptions::default()).is_err());
}

/// Returns a random `rows × cols` matrix with orthonormal columns.
fn orthonormal(rng: &mut Rng, rows: usize, cols: usize) -> DMatrix<f64> {
    let q = rng.matrix(rows, cols).qr().q();
    q.columns(0, cols).into_owned()
}

/// Returns `core ×1 U_1 … ×N U_N` with random orthonormal factors: multilinear rank = core shape.
fn planted(rng: &mut Rng, shape: &[usize], ranks: &[usize], decay: f64) -> Tensor {
    let mut core = rng.tensor(ranks);
    let len = core.data.len() as f64;
    for (off, v) in core.data.iter_mut().enumerate() {
        *v *= decay.powf(off as f64 / len);
    }
    let mut t = core;
    for (n, (&i, &r)) in shape.iter().zip(ranks).enumerate() {
        t = t.mode_product(n, &orthonormal(rng, i, r)).unwrap();
    }
    t
}

fn add_noise(rng: &mut Rng, t: &Tensor, level: f64) -> Tensor {
    let scale = level * t.norm() / (t.data.len() as f64).sqrt();
    let data = t.data.iter().map(|v| v + scale * rng.normal()).collect();
    Tensor::new(t.shape.clone(), data).unwrap()
}

#[test]
fn full_core_is_all_orthogonal_with_squared_singular_values() {
    let mut rng = Rng(3);
    for shape in [vec![5usize, 4, 6], vec![3, 2, 2, 4], vec![2, 3, 20]] {
        let t = rng.tensor(&shape);
        let h = Hosvd::new(&t, &HosvdOptions::default()).unwrap();
        for n in 0..shape.len() {
            let s = h.core.unfold(n).unwrap();
            let g = &s * s.transpose();
            for i in 0..g.nrows() {
                let expect = h.singular_values[n][i].powi(2);
                assert!(
                    (g[(i, i)] - expect).abs() < 1e-10 * g.amax(),
                    "mode {n} diag {i}"
                );
                for j in 0..i {
                    assert!(
                        g[(i, j)].abs() < 1e-10 * g.amax(),
                        "mode {n} ({i},{j}) = {}",
                        g[(i, j)]
                    );
                }
            }
        }
    }
}

#[test]
fn all_orders_work() {
    let mut rng = Rng(5);
    // Order 2 is the matrix SVD: the core is diagonal with the singular values.
    let t = rng.tensor(&[7, 4]);
    let h = Hosvd::new(&t, &HosvdOptions::default()).unwrap();
    assert_hosvd_invariants(&t, &h);
    let svd: Vec<f64> = t
        .unfold(0)
        .unwrap()
        .singular_values()
        .iter()
        .copied()
        .collect();
    let mut svd = svd;
    svd.sort_by(|a, b| b.total_cmp(a));
    for (i, s) in svd.iter().enumerate() {
        assert!(
            (h.core.get(&[i, i]).unwrap().abs() - s).abs() < 1e-10,
            "core diagonal {i}"
        );
    }
    for shape in [
        vec![6usize],
        vec![7, 4],
        vec![4, 3, 5],
        vec![3, 4, 2, 5],
        vec![2, 2, 2, 2, 3],
    ] {
        let t = rng.tensor(&shape);
        let h = Hosvd::new(&t, &HosvdOptions::default()).unwrap();
        assert_hosvd_invariants(&t, &h);
        let err = t.relative_error(&h.reconstruct().unwrap()).unwrap();
        assert!(err <= 1e-10, "order {}: {err:e}", shape.len());
        let ranks: Vec<usize> = h.ranks().iter().map(|&r| r.div_ceil(2)).collect();
        let hooi = Hooi::new(&t, &ranks, &HooiOptions::default()).unwrap();
        assert_eq!(hooi.ranks(), &ranks[..]);
        assert!(hooi.relative_error.is_finite());
    }
}

#[test]
fn tolerance_guarantee_holds_over_seeds_and_tolerances() {
    let tolerances = [
        1e-9, 1e-6, 1e-3, 0.01, 0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 0.99,
    ];
    let shapes = [
        vec![6usize, 5, 7],
        vec![4, 3, 40],
        vec![8, 2, 3, 3],
        vec![3, 9],
    ];
    for seed in 0..24u64 {
        let mut rng = Rng(100 + seed);
        let shape = &shapes[seed as usize % shapes.len()];
        let full: Vec<usize> = Hosvd::new(&rng.tensor(shape), &HosvdOptions::default())
            .unwrap()
            .ranks()
            .to_vec();
        let ranks: Vec<usize> = full.iter().map(|&r| (r / 2).max(1)).collect();
        let clean = planted(&mut rng, shape, &ranks, 0.05);
        let t = add_noise(&mut rng, &clean, 1e-3 * seed as f64);
        for &tol in &tolerances {
            let h = Hosvd::new(
                &t,
                &HosvdOptions {
                    ranks: None,
                    tol: Some(tol),
                },
            )
            .unwrap();
            assert_hosvd_invariants(&t, &h);
            let err = t.relative_error(&h.reconstruct().unwrap()).unwrap();
            assert!(
                err <= tol,
                "seed {seed} tol {tol}: error {err} (ranks {:?})",
                h.ranks()
            );
            assert_eq!(h.relative_error, Some(err));
            assert!(
                err <= h.error_bound * (1.0 + 1e-9) + 1e-12,
                "seed {seed} tol {tol}: error {err:e} above the HOSVD bound {:e} ranks {:?}",
                h.error_bound,
                h.ranks()
            );
            // Locally minimal: dropping one more slice in any mode breaks the tolerance.
            for n in 0..shape.len() {
                let mut smaller = h.ranks().to_vec();
                if smaller[n] == 1 {
                    continue;
                }
                smaller[n] -= 1;
                let g = Hosvd::new(
                    &t,
                    &HosvdOptions {
                        ranks: Some(smaller.clone()),
                        tol: None,
                    },
                )
                .unwrap();
                let e = t.relative_error(&g.reconstruct().unwrap()).unwrap();
                assert!(
                    e > tol * (1.0 - 1e-6),
                    "seed {seed} tol {tol}: {smaller:?} also fits ({e})"
                );
            }
        }
    }
}

#[test]
fn tolerance_below_rounding_returns_full_rank() {
    let t = Rng(9).tensor(&[4, 5, 3]);
    let h = Hosvd::new(
        &t,
        &HosvdOptions {
            ranks: None,
            tol: Some(0.0),
        },
    )
    .unwrap();
    assert_eq!(h.ranks(), &[4, 5, 3]);
    assert!(h.relative_error.unwrap() < 1e-14);
}

#[test]
fn planted_low_multilinear_rank_is_recovered() {
    let mut rng = Rng(21);
    let cases = [
        (vec![10usize, 8, 9], vec![3usize, 2, 4]),
        (vec![4, 3, 60], vec![2, 2, 3]),
        (vec![6, 5, 4, 7], vec![2, 3, 2, 2]),
        (vec![15, 6, 300], vec![5, 3, 12]),
    ];
    for (shape, ranks) in cases {
        let t = planted(&mut rng, &shape, &ranks, 0.1);
        let h = Hosvd::new(
            &t,
            &HosvdOptions {
                ranks: Some(ranks.clone()),
                tol: None,
            },
        )
        .unwrap();
        assert_hosvd_invariants(&t, &h);
        let err = t.relative_error(&h.reconstruct().unwrap()).unwrap();
        assert!(err < 1e-12, "{shape:?}: HOSVD at planted ranks {err:e}");
        for (n, s) in h.singular_values.iter().enumerate() {
            assert!(
                s[ranks[n] - 1] > 1e-6 * s[0],
                "mode {n} lost a planted direction"
            );
            assert!(
                s.iter().skip(ranks[n]).all(|v| *v < 1e-7 * s[0]),
                "mode {n} tail {s:?}"
            );
        }
        let by_tol = Hosvd::new(
            &t,
            &HosvdOptions {
                ranks: None,
                tol: Some(1e-9),
            },
        )
        .unwrap();
        assert_eq!(
            by_tol.ranks(),
            &ranks[..],
            "{shape:?}: tolerance should find the planted ranks"
        );
        let hooi = Hooi::new(&t, &ranks, &HooiOptions::default()).unwrap();
        assert!(
            hooi.relative_error < 1e-12,
            "{shape:?}: HOOI {:e}",
            hooi.relative_error
        );
        for (n, u) in hooi.factors.iter().enumerate() {
            assert_orthonormal(u, &format!("HOOI factor {n}"));
            // Same subspace as HOSVD's.
            let p = &h.factors[n].transpose() * u;
            assert!(
                (p.singular_values().min() - 1.0).abs() < 1e-9,
                "mode {n} subspace differs"
            );
        }
    }
}

#[test]
fn hooi_is_never_worse_than_hosvd() {
    for seed in 0..12u64 {
        let mut rng = Rng(500 + seed);
        let shape = [7usize, 6, 5 + seed as usize];
        let clean = planted(&mut rng, &shape, &[3, 3, 3], 0.3);
        let t = add_noise(&mut rng, &clean, 0.5);
        let ranks = [2usize, 3, 2];
        let h = Hosvd::new(
            &t,
            &HosvdOptions {
                ranks: Some(ranks.to_vec()),
                tol: None,
            },
        )
        .unwrap();
        let hosvd_err = t.relative_error(&h.reconstruct().unwrap()).unwrap();
        let opts = HooiOptions {
            n_iter_max: 50,
            tol: 1e-12,
            ..HooiOptions::default()
        };
        let hooi = Hooi::new(&t, &ranks, &opts).unwrap();
        let hooi_err = t.relative_error(&hooi.reconstruct().unwrap()).unwrap();
        assert_eq!(hooi.relative_error, hooi_err);
        assert!(
            hooi_err <= hosvd_err,
            "seed {seed}: HOOI {hooi_err} > HOSVD {hosvd_err}"
        );
        assert!(hooi.iterations >= 1 && hooi.iterations <= 50);
        assert_eq!(hooi.errors.len(), hooi.iterations + 1);
        assert!(
            (hooi.errors[0] - hosvd_err).abs() < 1e-7,
            "errors[0] is the HOSVD start"
        );
        for w in hooi.errors.windows(2) {
            assert!(w[1] <= w[0] + 1e-10, "HOOI error rose: {:?}", hooi.errors);
        }
        let capped = Hooi::new(
            &t,
            &ranks,
            &HooiOptions {
                n_iter_max: 1,
                ..opts
            },
        )
        .unwrap();
        assert_eq!(capped.iterations, 1);
        let restarted = Hooi::new(
            &t,
            &ranks,
            &HooiOptions {
                init: HooiInit::Factors(capped.factors.clone()),
                ..opts
            },
        )
        .unwrap();
        assert!(restarted.relative_error <= capped.relative_error + 1e-15);
    }
}

#[test]
fn zero_rank_deficient_and_unit_modes_give_no_nan() {
    let mut rng = Rng(77);
    let mut cases = vec![
        Tensor::zeros(vec![3, 4, 2]).unwrap(),
        Tensor::zeros(vec![2, 2, 30]).unwrap(),
        Tensor::zeros(vec![1, 1, 1]).unwrap(),
        Tensor::new(vec![1, 1, 1], vec![-3.0]).unwrap(),
        rng.tensor(&[1, 5, 1]),
        rng.tensor(&[7, 1, 3]),
        rng.tensor(&[1, 1, 9]),
        kolda_bader(),
    ];
    // Tall and rank one in every mode: the same fibre repeated, scaled.
    let fibre: Vec<f64> = (0..30).map(|_| rng.normal()).collect();
    cases.push(
        Tensor::from_fn(vec![2, 2, 30], |i| {
            fibre[i[2]] * (1 + i[0] + 2 * i[1]) as f64
        })
        .unwrap(),
    );
    // Tall with a duplicated slab: rank 3 of 4 in the long mode.
    let a = rng.tensor(&[3, 25]);
    cases.push(
        Tensor::from_fn(vec![2, 2, 25], |i| {
            a.get(&[(i[0] + 2 * i[1]).min(2), i[2]]).unwrap()
        })
        .unwrap(),
    );
    for t in &cases {
        let h = Hosvd::new(t, &HosvdOptions::default()).unwrap();
        assert_hosvd_invariants(t, &h);
        let rec = h.reconstruct().unwrap();
        let err = t.relative_error(&rec).unwrap();
        assert!(err <= 1e-10, "{:?}: full-rank error {err:e}", t.shape);
        let ones = vec![1usize; t.order()];
        let low = Hosvd::new(
            t,
            &HosvdOptions {
                ranks: Some(ones.clone()),
                tol: None,
            },
        )
        .unwrap();
        assert_hosvd_invariants(t, &low);
        let by_tol = Hosvd::new(
            t,
            &HosvdOptions {
                ranks: None,
                tol: Some(1e-8),
            },
        )
        .unwrap();
        assert!(by_tol.relative_error.unwrap() <= 1e-8, "{:?}", t.shape);
        assert!(by_tol.core.data.iter().all(|v| v.is_finite()));
        let hooi = Hooi::new(t, &ones, &HooiOptions::default()).unwrap();
        assert!(hooi.relative_error.is_finite());
        assert!(hooi.core.data.iter().all(|v| v.is_finite()));
        hooi.factors
            .iter()
            .for_each(|u| assert_orthonormal(u, "HOOI factor"));
    }
    let zero = Hosvd::new(
        &cases[0],
        &HosvdOptions {
            ranks: None,
            tol: Some(0.1),
        },
    )
    .unwrap();
    assert_eq!(zero.ranks(), &[1, 1, 1], "a zero tensor needs rank 1 only");
    assert_eq!(zero.relative_error, Some(0.0));
    let kb = Hosvd::new(
        &kolda_bader(),
        &HosvdOptions {
            ranks: None,
            tol: Some(1e-10),
        },
    )
    .unwrap();
    assert_eq!(
        kb.ranks(),
        &[2, 2, 2],
        "Kolda–Bader has multilinear rank (2, 2, 2)"
    );
}

#[test]
fn decompositions_are_deterministic() {
    let t = Rng(8).tensor(&[6, 5, 40]);
    let opts = HosvdOptions {
        ranks: Some(vec![3, 3, 10]),
        tol: None,
    };
    assert_eq!(
        Hosvd::new(&t, &opts).unwrap(),
        Hosvd::new(&t, &opts).unwrap()
    );
    // Negating the data negates the core but keeps the sign-normalised factors.
    let neg = Tensor::new(t.shape.clone(), t.data.iter().map(|v| -v).collect()).unwrap();
    let (a, b) = (
        Hosvd::new(&t, &opts).unwrap(),
        Hosvd::new(&neg, &opts).unwrap(),
    );
    for (u, v) in a.factors.iter().zip(&b.factors) {
        assert!(max_abs_diff(u, v) < 1e-10);
    }
}

#[test]
fn option_errors_are_typed() {
    let x = kolda_bader();
    let with =
        |ranks: Option<Vec<usize>>, tol: Option<f64>| Hosvd::new(&x, &HosvdOptions { ranks, tol });
    assert!(matches!(
        with(Some(vec![2, 2]), None),
        Err(TensorError::ModeCount {
            order: 3,
            actual: 2,
            ..
        })
    ));
    let err = with(Some(vec![2, 5, 2]), None).unwrap_err();
    assert!(
        matches!(
            err,
            TensorError::Rank {
                mode: 1,
                rank: 5,
                max: 4
            }
        ),
        "{err:?}"
    );
    assert!(err.to_string().contains("mode 1"), "{err}");
    assert!(matches!(
        with(Some(vec![0, 1, 1]), None),
        Err(TensorError::Rank { mode: 0, .. })
    ));
    assert!(matches!(
        with(None, Some(-0.1)),
        Err(TensorError::BadOption { name: "tol", .. })
    ));
    assert!(matches!(
        with(None, Some(f64::NAN)),
        Err(TensorError::BadOption { .. })
    ));
    let mut nan = x.clone();
    *nan.get_mut(&[1, 2, 1]).unwrap() = f64::NAN;
    let err = Hosvd::new(&nan, &HosvdOptions::default()).unwrap_err();
    assert!(
        matches!(&err, TensorError::NonFinite { index, .. } if index == &vec![1, 2, 1]),
        "{err:?}"
    );
    let bad_init = HooiOptions {
        init: HooiInit::Factors(vec![DMatrix::zeros(3, 2); 3]),
        ..HooiOptions::default()
    };
    let err = Hooi::new(&x, &[2, 2, 2], &bad_init).unwrap_err();
    assert!(
        matches!(err, TensorError::MatrixShape { mode: 1, .. }),
        "{err:?}"
    );
    assert!(Hooi::new(&x, &[2, 2, 3], &HooiOptions::default()).is_err());
}

#[test]
fn rank_caps_bound_the_tolerance_choice() {
    let mut rng = Rng(31);
    let clean = planted(&mut rng, &[8, 7, 30], &[4, 4, 6], 0.2);
    let t = add_noise(&mut rng, &clean, 1e-4);
    let free = Hosvd::new(
        &t,
        &HosvdOptions {
            ranks: None,
            tol: Some(1e-3),
        },
    )
    .unwrap();
    assert_eq!(free.ranks(), &[4, 4, 6]);
    let caps = vec![3usize, 7, 5];
    let capped = Hosvd::new(
        &t,
        &HosvdOptions {
            ranks: Some(caps.clone()),
            tol: Some(1e-3),
        },
    )
    .unwrap();
    assert!(
        capped.ranks().iter().zip(&caps).all(|(r, c)| r <= c),
        "{:?}",
        capped.ranks()
    );
    let err = t.relative_error(&capped.reconstruct().unwrap()).unwrap();
    assert_eq!(capped.relative_error, Some(err));
    assert!(
        err > 1e-3,
        "the caps cut planted directions, so the tolerance cannot hold"
    );
}

#[test]
fn hooi_rank_above_the_other_ranks_product_is_completed() {
    // Mode 2 asks for 3 directions while the other ranks allow only 1·1 = 1 non-zero one.
    let t = Rng(41).tensor(&[2, 2, 5]);
    let hooi = Hooi::new(&t, &[1, 1, 3], &HooiOptions::default()).unwrap();
    assert_eq!(hooi.ranks(), &[1, 1, 3]);
    hooi.factors
        .iter()
        .for_each(|u| assert_orthonormal(u, "completed factor"));
    let h = Hosvd::new(
        &t,
        &HosvdOptions {
            ranks: Some(vec![1, 1, 3]),
            tol: None,
        },
    )
    .unwrap();
    let hosvd_err = t.relative_error(&h.reconstruct().unwrap()).unwrap();
    assert!(hooi.relative_error <= hosvd_err);
}

#[test]
fn mode_factor_matches_the_hosvd_factor() {
    let t = Rng(51).tensor(&[15, 6, 200]);
    let h = Hosvd::new(&t, &HosvdOptions::default()).unwrap();
    for n in 0..3 {
        let m = ModeFactor::new(&t, n, Some(3)).unwrap();
        assert!(max_abs_diff(&m.factor, &h.factors[n].columns(0, 3).into_owned()) < 1e-12);
        // Same values; HOSVD reads the small modes' Grams off the tall mode's, so rounding differs.
        for (a, b) in m.singular_values.iter().zip(&h.singular_values[n]) {
            assert!(
                (a - b).abs() < 1e-12 * h.singular_values[n][0],
                "mode {n}: {a} vs {b}"
            );
        }
    }
    // The paper's basis B = S ×2 A ×3 J equals D ×1 Pᵀ when A and J are full rank.
    let p = ModeFactor::new(&t, 0, None).unwrap().factor;
    let b = t.mode_product_transposed(0, &p).unwrap();
    let from_core = h
        .core
        .mode_product(1, &h.factors[1])
        .unwrap()
        .mode_product(2, &h.factors[2])
        .unwrap();
    assert!(b.relative_error(&from_core).unwrap() < 1e-12);
    assert!(matches!(
        ModeFactor::new(&t, 3, None),
        Err(TensorError::ModeOutOfRange { .. })
    ));
    assert!(matches!(
        ModeFactor::new(&t, 1, Some(7)),
        Err(TensorError::Rank {
            mode: 1,
            rank: 7,
            max: 6
        })
    ));
}

/// A tall tensor like the motion data: every cell vector shares a large mean and the rest decays
/// to `floor`, so the feature factor needs re-orthonormalisation (twice for `floor = 1e-3`, whose
/// smallest singular values are ~1e-6·σ_1: still above the trusted floor).
fn motion_like(rng: &mut Rng, shape: &[usize], floor: f64) -> Tensor {
    let (cells, g) = (shape[0] * shape[1], shape[2]);
    let mean: Vec<f64> = (0..g).map(|_| 10.0 + rng.normal()).collect();
    let basis = orthonormal(rng, g, cells);
    let mut data = vec![0.0; cells * g];
    for c in 0..cells {
        for k in 0..cells {
            let w = rng.normal() * floor.powf(k as f64 / (cells - 1) as f64);
            for f in 0..g {
                data[c + cells * f] += w * basis[(f, k)];
            }
        }
        for f in 0..g {
            data[c + cells * f] += mean[f];
        }
    }
    Tensor::new(shape.to_vec(), data).unwrap()
}

#[test]
fn tall_mode_core_from_the_gram_matches_the_direct_projection() {
    let mut rng = Rng(17);
    for (shape, floor) in [
        (vec![5usize, 3, 200], 1e-2),
        (vec![6, 4, 150], 1e-3),
        (vec![4, 3, 300], 1.0),
    ] {
        let t = motion_like(&mut rng, &shape, floor);
        let h = Hosvd::new(&t, &HosvdOptions::default()).unwrap();
        assert_hosvd_invariants(&t, &h);
        let mut direct = t.clone();
        for (n, u) in h.factors.iter().enumerate() {
            direct = direct.mode_product_transposed(n, u).unwrap();
        }
        let diff = direct
            .data
            .iter()
            .zip(&h.core.data)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            diff <= 1e-13 * t.norm(),
            "shape {shape:?} floor {floor:e}: core differs by {diff:e} (‖D‖ = {:e})",
            t.norm()
        );
        let err = t.relative_error(&h.reconstruct().unwrap()).unwrap();
        assert!(err <= 1e-14, "shape {shape:?} floor {floor:e}: {err:e}");
    }
}
