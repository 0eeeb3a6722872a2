//! `mosig bench tensor DIR`: HOSVD / HOOI timings on seeded random tensors.
//!
//! DIR is accepted for symmetry with the other benches and ignored: the real motion tensor is
//! benchmarked by `mosig bench eval`. A 15 × 6 × 5761 tensor stands in for the motion tensor
//! (15 people × 6 actions × 5761 features), and 100 × 20 × 6000 is a large case (100 people × 20 actions).

use std::time::Instant;

use motion_signatures::tensor::{Hooi, HooiOptions, Hosvd, HosvdOptions, Tensor};

/// Returns a tensor with entries uniform in [-1, 1) from a xorshift64* stream (seeded, portable).
fn random_tensor(shape: &[usize], seed: u64) -> Result<Tensor, String> {
    let mut state = seed.wrapping_mul(0x2545_F491_4F6C_DD1D) | 1;
    Tensor::from_fn(shape.to_vec(), |_| {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        let bits = state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        bits as f64 / (1u64 << 52) as f64 - 1.0
    })
    .map_err(|e| e.to_string())
}

/// Wall times of repeated runs: the median, and the minimum (least disturbed on a shared machine).
struct Timing {
    median: f64,
    min: f64,
    repeats: usize,
}

impl std::fmt::Display for Timing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:>10.2} ms median, {:>9.2} ms min of {}",
            self.median, self.min, self.repeats
        )
    }
}

/// Runs `f` `repeats` times and returns the wall-time statistics and the last result.
fn median_ms<T>(
    repeats: usize,
    mut f: impl FnMut() -> Result<T, String>,
) -> Result<(Timing, T), String> {
    let mut times = Vec::with_capacity(repeats);
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        last = Some(f()?);
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    let value = last.ok_or("no repeat ran")?;
    let timing = Timing {
        median: times[times.len() / 2],
        min: times[0],
        repeats: times.len(),
    };
    Ok((timing, value))
}

fn hosvd(t: &Tensor, opts: &HosvdOptions) -> Result<Hosvd, String> {
    Hosvd::new(t, opts).map_err(|e| e.to_string())
}

fn error_of(t: &Tensor, rec: Result<Tensor, impl std::fmt::Display>) -> Result<f64, String> {
    let rec = rec.map_err(|e| e.to_string())?;
    t.relative_error(&rec).map_err(|e| e.to_string())
}

/// Benchmarks one tensor shape: full, truncated, tolerance-chosen HOSVD and HOOI.
fn bench_shape(
    shape: &[usize],
    ranks: &[usize],
    tol: f64,
    repeats: usize,
    seed: u64,
) -> Result<(), String> {
    let t = random_tensor(shape, seed)?;
    let label: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let label = label.join("×");
    let rank_label: Vec<String> = ranks.iter().map(|d| d.to_string()).collect();
    let rank_label = rank_label.join("×");

    let (ms, h) = median_ms(repeats, || hosvd(&t, &HosvdOptions::default()))?;
    let err = error_of(&t, h.reconstruct())?;
    println!(
        "tensor  HOSVD full  {label:>12}  ranks {:<14} {ms}  (rel err {err:.1e})",
        join(h.ranks())
    );

    let opts = HosvdOptions {
        ranks: Some(ranks.to_vec()),
        tol: None,
    };
    let (ms, h) = median_ms(repeats, || hosvd(&t, &opts))?;
    let hosvd_err = error_of(&t, h.reconstruct())?;
    println!(
        "tensor  HOSVD trunc {label:>12}  ranks {rank_label:<14} {ms}  (rel err {hosvd_err:.4})"
    );

    let opts = HosvdOptions {
        ranks: None,
        tol: Some(tol),
    };
    let (ms, h) = median_ms(repeats, || hosvd(&t, &opts))?;
    println!(
        "tensor  HOSVD tol   {label:>12}  tol {tol:<16} {ms}  (ranks {}, rel err {:.4})",
        join(h.ranks()),
        h.relative_error.unwrap_or(f64::NAN)
    );

    let hooi_opts = HooiOptions::default();
    let (ms, h) = median_ms(repeats, || {
        Hooi::new(&t, ranks, &hooi_opts).map_err(|e| e.to_string())
    })?;
    println!(
        "tensor  HOOI        {label:>12}  ranks {rank_label:<14} {ms}  ({} sweeps, rel err {:.4} vs HOSVD {hosvd_err:.4})",
        h.iterations, h.relative_error
    );
    Ok(())
}

/// Times the matrix product at the heart of a full-rank HOSVD of a tall `I × J × F` tensor and
/// prints the floor it sets.
///
/// The feature mode's factor is `X V Σ⁻¹` (`F × IJ` times `IJ × IJ`) after the `IJ × IJ` Gram
/// `Xᵀ X`, so no Gram-based HOSVD does fewer than `2·F·(IJ)² + F·IJ·(IJ + 1)` flops (product plus
/// the symmetric half of the Gram). The projection `Xᵀ U` timed here has the product's shape.
fn bench_product(shape: &[usize], repeats: usize) -> Result<(), String> {
    let t = random_tensor(shape, 3)?;
    let f = shape[shape.len() - 1];
    let k: usize = shape[..shape.len() - 1].iter().product();
    let u = random_tensor(&[f, k], 4)?;
    let u = nalgebra::DMatrix::from_column_slice(f, k, &u.data);
    let (ms, _) = median_ms(repeats, || {
        t.mode_product_transposed(shape.len() - 1, &u)
            .map_err(|e| e.to_string())
    })?;
    let flops = 2.0 * (f * k * k) as f64;
    let floor = flops + (f * k * (k + 1)) as f64;
    println!(
        "tensor  product  {f}×{k} · {k}×{k}  {ms}  ({:.2} GFlop/s; a full HOSVD needs ≥ {:.0} MFlop: ≥ {:.1} ms at that rate)",
        flops / ms.min / 1e6,
        floor / 1e6,
        floor / (flops / ms.min)
    );
    Ok(())
}

fn join(v: &[usize]) -> String {
    let parts: Vec<String> = v.iter().map(|d| d.to_string()).collect();
    parts.join("×")
}

/// Runs the tensor benchmarks; `args` may hold a data directory, which is ignored.
///
/// `--quick` runs only the motion-shaped tensor, with fewer repeats; `--large` only the
/// 100 × 20 × 6000 one.
pub fn run(args: &[String]) -> Result<(), String> {
    let quick = args.iter().any(|a| a == "--quick");
    let large = args.iter().any(|a| a == "--large");
    println!(
        "tensor  seeded uniform random tensors; times are wall clock (min is the least disturbed)"
    );
    if !large {
        bench_shape(
            &[15, 6, 5761],
            &[10, 5, 50],
            0.5,
            if quick { 3 } else { 21 },
            1,
        )?;
        bench_product(&[15, 6, 5761], if quick { 5 } else { 21 })?;
    }
    if !quick {
        // Dominated by the 2000 × 2000 eigen-decomposition of the feature-mode Gram matrix.
        bench_shape(&[100, 20, 6000], &[10, 5, 50], 0.9, 1, 2)?;
    }
    Ok(())
}
