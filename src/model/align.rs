//! Phase alignment of cycles: where in the gait a cycle starts.
//!
//! A cycle runs from one left-foot strike to the next, but strikes are detected a few frames early
//! or late, and styles differ in where the body is at the strike. Since a cycle is periodic, any
//! circular shift of its samples is the same motion started at another phase. Aligning every cycle
//! to its action's template (the mean cycle of the *other* people doing that action) removes that
//! nuisance before the tensor is built, lowering both the synthesis error and the noise floor
//! (reference-findings: "better alignment lowers the noise floor too").

use std::collections::BTreeMap;

use crate::motion::Layout;

use super::Corpus;

/// Rounds of "template from aligned data, then re-align" (converges in two or three).
const ROUNDS: usize = 3;

/// Returns a copy of `f` whose per-sample blocks (positions, root velocity) are shifted circularly
/// so that sample `k` of the result is sample `k + shift` (mod frames) of `f`; the duration stays.
pub fn shift_phase(layout: &Layout, f: &[f64], shift: isize) -> Vec<f64> {
    let n = layout.frames;
    if n == 0 || f.len() != layout.len() {
        return f.to_vec();
    }
    let s = shift.rem_euclid(n as isize) as usize;
    let mut out = f.to_vec();
    let pos_width = layout.joints.len() * 3;
    for k in 0..n {
        let from = (k + s) % n;
        let dst = layout.position_index(k, 0, 0);
        let src = layout.position_index(from, 0, 0);
        out[dst..dst + pos_width].copy_from_slice(&f[src..src + pos_width]);
        let dst = layout.velocity_index(k, 0);
        let src = layout.velocity_index(from, 0);
        out[dst..dst + 4].copy_from_slice(&f[src..src + 4]);
    }
    out
}

/// Returns the shift that brings `f`'s joint positions closest (least squares) to `template`'s.
///
/// A coarse search every fourth sample, then the neighbours of the best coarse shift.
pub fn best_shift(layout: &Layout, f: &[f64], template: &[f64]) -> isize {
    let n = layout.frames;
    if n == 0 || f.len() != layout.len() || template.len() != layout.len() {
        return 0;
    }
    let width = layout.joints.len() * 3;
    let cost = |s: usize, step: usize| -> f64 {
        // Four partial sums over slices: the loop vectorises and its additions overlap.
        let mut lanes = [0.0; 4];
        for k in (0..n).step_by(step) {
            let a = layout.position_index((k + s) % n, 0, 0);
            let b = layout.position_index(k, 0, 0);
            let (x, y) = (&f[a..a + width], &template[b..b + width]);
            let (xs, ys) = (x.chunks_exact(4), y.chunks_exact(4));
            for (p, q) in xs.clone().zip(ys.clone()) {
                for ((l, u), v) in lanes.iter_mut().zip(p).zip(q) {
                    *l += (u - v) * (u - v);
                }
            }
            for ((l, u), v) in lanes.iter_mut().zip(xs.remainder()).zip(ys.remainder()) {
                *l += (u - v) * (u - v);
            }
        }
        (lanes[0] + lanes[1]) + (lanes[2] + lanes[3])
    };
    let coarse = 4.min(n);
    let mut best = (f64::INFINITY, 0usize);
    for s in (0..n).step_by(coarse) {
        let c = cost(s, 2);
        if c < best.0 {
            best = (c, s);
        }
    }
    let around = best.1;
    let mut best = (f64::INFINITY, around);
    for d in 0..(2 * coarse + 1) {
        let s = (around + n * 2 + d - coarse) % n;
        let c = cost(s, 1);
        if c < best.0 {
            best = (c, s);
        }
    }
    // Report the shift as the smallest signed offset.
    let s = best.1 as isize;
    if s > n as isize / 2 {
        s - n as isize
    } else {
        s
    }
}

/// The phase alignment of a corpus: per-action templates and the shift applied to every cycle.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseAlignment {
    /// Label field that picks the template (normally `action`).
    pub field: String,
    /// Per level of `field`: the mean aligned representative cycle over every person.
    pub templates: BTreeMap<String, Vec<f64>>,
    /// Per corpus sample, per cycle: the shift applied (see [`shift_phase`]).
    pub shifts: Vec<Vec<isize>>,
}

impl PhaseAlignment {
    /// Aligns every cycle of `corpus` in place to its `field` level's template.
    ///
    /// The template a sample is aligned to is the mean representative cycle of the samples of the
    /// same level whose `person` label differs (all samples of the level when there is no `person`
    /// field), so no person's own data shape their alignment and the noise floors stay honest.
    pub fn fit(corpus: &mut Corpus, layout: &Layout, field: &str) -> PhaseAlignment {
        let original: Vec<Vec<Vec<f64>>> =
            corpus.samples.iter().map(|s| s.cycles.clone()).collect();
        let mut shifts: Vec<Vec<isize>> = original.iter().map(|c| vec![0; c.len()]).collect();
        let level_of = |i: usize, c: &Corpus| c.samples[i].labels.get(field).cloned();
        for _ in 0..ROUNDS {
            // Templates come from the previous round's alignment of every sample, so the result
            // does not depend on the order of the samples.
            let previous: Vec<Vec<f64>> = corpus
                .samples
                .iter()
                .map(|s| s.features().to_vec())
                .collect();
            for i in 0..corpus.samples.len() {
                let Some(level) = level_of(i, corpus) else {
                    continue;
                };
                let person = corpus.samples[i].labels.get("person").cloned();
                let others: Vec<&[f64]> = corpus
                    .samples
                    .iter()
                    .zip(&previous)
                    .enumerate()
                    .filter(|(k, (s, _))| {
                        *k != i
                            && s.labels.get(field) == Some(&level)
                            && (person.is_none() || s.labels.get("person") != person.as_ref())
                    })
                    .map(|(_, (_, f))| f.as_slice())
                    .collect();
                let Some(template) = mean(&others) else {
                    continue;
                };
                for (k, cycle) in original[i].iter().enumerate() {
                    let s = best_shift(layout, cycle, &template);
                    shifts[i][k] = s;
                    corpus.samples[i].cycles[k] = shift_phase(layout, cycle, s);
                }
            }
        }
        let mut templates = BTreeMap::new();
        for level in corpus.levels(field) {
            let members: Vec<&[f64]> = corpus
                .samples
                .iter()
                .filter(|s| s.labels.get(field) == Some(&level))
                .map(|s| s.features())
                .collect();
            if let Some(t) = mean(&members) {
                templates.insert(level, t);
            }
        }
        PhaseAlignment {
            field: field.to_owned(),
            templates,
            shifts,
        }
    }

    /// Aligns a new cycle to the template of `level`; returns it unchanged for an unknown level.
    pub fn align(&self, layout: &Layout, level: &str, cycle: &[f64]) -> Vec<f64> {
        match self.templates.get(level) {
            Some(t) => shift_phase(layout, cycle, best_shift(layout, cycle, t)),
            None => cycle.to_vec(),
        }
    }

    /// Aligns every cycle of a clip whose `field` label is `level` (see [`PhaseAlignment::align`]);
    /// with no level (an unlabelled clip) the cycles stay as they are.
    pub fn align_all(
        &self,
        layout: &Layout,
        level: Option<&str>,
        cycles: &[Vec<f64>],
    ) -> Vec<Vec<f64>> {
        match level {
            Some(level) => cycles
                .iter()
                .map(|c| self.align(layout, level, c))
                .collect(),
            None => cycles.to_vec(),
        }
    }
}

fn mean(vectors: &[&[f64]]) -> Option<Vec<f64>> {
    let first = vectors.first()?;
    let mut m = vec![0.0; first.len()];
    for v in vectors {
        for (a, x) in m.iter_mut().zip(v.iter()) {
            *a += x;
        }
    }
    let n = vectors.len() as f64;
    m.iter_mut().for_each(|a| *a /= n);
    Some(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::FeatureScales;

    fn layout() -> Layout {
        Layout::new(16, FeatureScales::default())
    }

    fn wave(layout: &Layout, phase: usize) -> Vec<f64> {
        let mut f = vec![0.0; layout.len()];
        let n = layout.frames;
        for k in 0..n {
            let t = ((k + phase) % n) as f64 / n as f64 * std::f64::consts::TAU;
            for j in 0..layout.joints.len() {
                for c in 0..3 {
                    f[layout.position_index(k, j, c)] = (t + j as f64 * 0.3 + c as f64).sin();
                }
            }
            f[layout.velocity_index(k, 0)] = t.cos();
        }
        f[layout.duration_index()] = 1.0;
        f
    }

    #[test]
    fn shift_is_circular_and_invertible() {
        let l = layout();
        let f = wave(&l, 0);
        let g = shift_phase(&l, &f, 5);
        assert_eq!(g, wave(&l, 5));
        assert_eq!(shift_phase(&l, &g, -5), f);
        assert_eq!(shift_phase(&l, &f, 16), f);
        assert_eq!(g[l.duration_index()], 1.0);
    }

    #[test]
    fn fit_does_not_depend_on_sample_order() {
        let l = layout();
        let mut samples = Vec::new();
        for person in 0..4 {
            for action in 0..2 {
                let mut f = wave(&l, (person * 5 + action * 3) % 16);
                // A person-specific wobble so the templates differ from every sample.
                for (k, v) in f.iter_mut().enumerate() {
                    *v += 0.05 * ((k * (person + 2)) as f64).sin();
                }
                samples.push((format!("p{person}_a{action}"), person, action, f));
            }
        }
        let fit = |order: &[usize]| {
            let mut corpus = Corpus::new();
            for &i in order {
                let (name, person, action, f) = &samples[i];
                let labels = BTreeMap::from([
                    ("person".to_string(), format!("p{person}")),
                    ("action".to_string(), format!("a{action}")),
                ]);
                corpus.push(name, labels, vec![f.clone()], 0).unwrap();
            }
            let a = PhaseAlignment::fit(&mut corpus, &l, "action");
            let mut by_name: Vec<(String, isize)> = corpus
                .samples
                .iter()
                .zip(&a.shifts)
                .map(|(s, k)| (s.name.clone(), k[0]))
                .collect();
            by_name.sort();
            (by_name, a.templates)
        };
        let forward: Vec<usize> = (0..samples.len()).collect();
        let backward: Vec<usize> = forward.iter().rev().copied().collect();
        let (a, ta) = fit(&forward);
        let (b, tb) = fit(&backward);
        assert_eq!(a, b);
        assert_eq!(ta.keys().collect::<Vec<_>>(), tb.keys().collect::<Vec<_>>());
        for (x, y) in ta.values().zip(tb.values()) {
            let worst = x
                .iter()
                .zip(y)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
            assert!(
                worst < 1e-12,
                "templates differ by {worst} (summation order only)"
            );
        }
        assert!(
            a.iter().any(|(_, k)| *k != 0),
            "the phases were aligned: {a:?}"
        );
    }

    #[test]
    fn best_shift_recovers_a_known_phase() {
        let l = layout();
        let template = wave(&l, 0);
        for phase in 0..16 {
            let f = wave(&l, phase);
            let s = best_shift(&l, &f, &template);
            assert_eq!(shift_phase(&l, &f, s), template, "phase {phase}: shift {s}");
        }
    }
}
