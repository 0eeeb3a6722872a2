//! `mosig bench eval DIR`: HOSVD of the real person × action × features tensor, the model build,
//! and the whole leave-one-out table (natively; also split into the parts the page's workers
//! compute), printed as medians in ms.

use std::path::PathBuf;
use std::time::Instant;

use motion_signatures::eval::{LeaveOneOut, Variant, LOCOMOTION};
use motion_signatures::model::{LabelPattern, Method, SignatureModel};
use motion_signatures::tensor::{Hosvd, HosvdOptions};

use crate::eval::load;

const USAGE: &str = "usage: mosig bench eval DIR [--runs N]";

/// Returns the median wall time of `runs` calls, ms.
fn median_ms(runs: usize, mut f: impl FnMut() -> Result<(), String>) -> Result<f64, String> {
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs {
        let start = Instant::now();
        f()?;
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}

/// Runs `mosig bench eval`.
pub fn run(args: &[String]) -> Result<(), String> {
    let mut dir = None;
    let mut runs = 5usize;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--runs" => {
                let v = it
                    .next()
                    .ok_or_else(|| format!("--runs needs a number\n{USAGE}"))?;
                runs = v
                    .parse::<usize>()
                    .ok()
                    .filter(|&n| n > 0)
                    .ok_or_else(|| format!("--runs: '{v}' is not a positive whole number"))?;
            }
            other if dir.is_none() && !other.starts_with("--") => dir = Some(PathBuf::from(other)),
            other => return Err(format!("unknown argument '{other}'\n{USAGE}")),
        }
    }
    let dir = dir.ok_or_else(|| format!("the data folder is missing\n{USAGE}"))?;
    let actions: Vec<String> = LOCOMOTION.iter().map(|a| a.to_string()).collect();
    let start = Instant::now();
    let (loaded, data) = load(&dir, &LabelPattern::default(), &actions)?;
    let load_ms = start.elapsed().as_secs_f64() * 1e3;
    let corpus = loaded.corpus.filter("take", &["001"]);
    let tensor = corpus
        .tensor(&["person", "action"])
        .map_err(|e| e.to_string())?;
    let shape = tensor.tensor.shape.clone();
    println!(
        "bench eval: {} clips parsed + cycles in {load_ms:.0} ms (once); tensor {}; median of {runs} runs",
        loaded.corpus.samples.len(),
        shape.iter().map(|s| s.to_string()).collect::<Vec<_>>().join("×")
    );
    let fail = |e: &dyn std::fmt::Display| e.to_string();
    let hosvd = median_ms(runs, || {
        Hosvd::new(&tensor.tensor, &HosvdOptions::default())
            .map(|_| ())
            .map_err(|e| fail(&e))
    })?;
    println!("  HOSVD full rank {:>31.1} ms", hosvd);
    let truncated = median_ms(runs, || {
        let ranks = Some(vec![3, 3, 10]);
        Hosvd::new(
            &tensor.tensor,
            &HosvdOptions {
                ranks,
                ..HosvdOptions::default()
            },
        )
        .map(|_| ())
        .map_err(|e| fail(&e))
    })?;
    println!("  HOSVD ranks 3×3×10 {:>28.1} ms", truncated);
    for method in [Method::Plain, Method::BEST] {
        let ms = median_ms(runs, || {
            SignatureModel::new(&tensor, &method.options())
                .map(|_| ())
                .map_err(|e| fail(&e))
        })?;
        println!("  model build ({:<13}) {:>22.1} ms", method.name(), ms);
    }
    let gram = median_ms(runs, || {
        LeaveOneOut::new(&data, &loaded.layout)
            .map(|_| ())
            .map_err(|e| fail(&e))
    })?;
    println!("  leave-one-out set-up (Gram matrix) {:>12.1} ms", gram);
    let loo = LeaveOneOut::new(&data, &loaded.layout).map_err(|e| fail(&e))?;
    let page = Variant::summary();
    let noise = median_ms(runs, || {
        loo.noise_rows();
        Ok(())
    })?;
    println!("  noise-floor rows {:>30.1} ms", noise);
    let mut total = gram;
    for v in Variant::standard() {
        let ms = median_ms(runs, || {
            loo.rows(std::slice::from_ref(&v))
                .map(|_| ())
                .map_err(|e| fail(&e))
        })?;
        println!("  row set {:<28} {:>10.1} ms", v.name, ms);
    }
    let page_ms = median_ms(runs, || loo.table(&page).map(|_| ()).map_err(|e| fail(&e)))?;
    total += page_ms;
    let all_ms = median_ms(runs.min(3), || {
        loo.table(&Variant::standard())
            .map(|_| ())
            .map_err(|e| fail(&e))
    })?;
    println!(
        "  page table (3 baselines, plain, {0}, {0} + mirror) {1:>6.1} ms (+ set-up: {2:.1} ms)",
        Method::BEST.name(),
        page_ms,
        total
    );
    println!(
        "  whole standard table ({} row sets) {:>11.1} ms",
        Variant::standard().len(),
        all_ms + gram
    );
    // The page's workers each compute one part (`LeaveOneOut::part`); the slowest sets the time.
    let standard = Variant::standard();
    for count in [2, 4] {
        let mut times = Vec::with_capacity(count);
        for index in 0..count {
            times.push(median_ms(runs.min(3), || {
                loo.part(&standard, index, count)
                    .map(|_| ())
                    .map_err(|e| fail(&e))
            })?);
        }
        let slowest = times.iter().copied().fold(0.0, f64::max);
        let each: Vec<String> = times.iter().map(|t| format!("{t:.0}")).collect();
        println!(
            "  whole table in {count} parts: {} ms each; on {count} threads ≈ {:.1} ms",
            each.join(" / "),
            slowest + gram
        );
    }
    Ok(())
}
