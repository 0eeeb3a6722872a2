//! Tensor algebra, HOSVD and HOOI against the Kolda–Bader example and structural invariants.

use motion_signatures::tensor::{Hosvd, HosvdOptions, Tensor, TensorError};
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
