//! The mirror prior: an action whose name says `left` has a mirror-image partner that says
//! `right` (dataset-1's `walk-left` and `walk-right`), and a person's motion in one is close to
//! their motion in the other mirrored across the sagittal plane ([`Layout::mirror`]) and brought
//! back in phase.
//!
//! On dataset-1 the aligned mirror of a person's walk-left is 3.8 cm MPJPE from their real
//! walk-right (and back), with the right style nearest among the 15 for every person; the mean of
//! the other people is 7.3–7.6 cm away. No estimator fitted across people comes close, so a
//! *mirrored* variant of an estimator synthesizes a target whose partner is observed as that
//! observation mirrored, and every other target as the estimator does.

use crate::model::align::{best_shift, shift_phase};
pub use crate::model::mirror::mirror_partners;
use crate::motion::Layout;

use super::{EvalData, EvalError};

/// Returns, for every clip `(p, e)` of `data` (person-major) whose action has a mirror partner
/// `e'`, the mirror estimate of that clip: `cycle(p, e')` mirrored and phase-aligned
/// ([`best_shift`]) to the mean representative cycle of action `e` over the *other* people (so
/// the person's own clip `(p, e)` never shapes it). `cycle` picks the vector of a clip (its
/// representative or mean cycle).
pub fn mirror_estimates(
    data: &EvalData,
    layout: &Layout,
    cycle: impl Fn(usize) -> Vec<f64>,
) -> Result<Vec<Option<Vec<f64>>>, EvalError> {
    let (people, actions) = (data.people.len(), data.actions.len());
    let partners = mirror_partners(&data.actions);
    let g = layout.len();
    let mut out = vec![None; people * actions];
    for (e, partner) in partners.iter().enumerate() {
        let Some(from) = *partner else {
            continue;
        };
        let total = (0..people).try_fold(vec![0.0; g], |mut acc, q| {
            let v = data.clips[q * actions + e].features();
            if v.len() != g {
                return Err(EvalError::Data(format!(
                    "a feature vector of length {} does not fit the layout ({g})",
                    v.len()
                )));
            }
            acc.iter_mut().zip(v).for_each(|(a, x)| *a += x);
            Ok(acc)
        })?;
        let others = (people - 1).max(1) as f64;
        for p in 0..people {
            let own = data.clips[p * actions + e].features();
            let template: Vec<f64> = total
                .iter()
                .zip(own)
                .map(|(t, x)| (t - x) / others)
                .collect();
            let mirrored = layout
                .mirror(&cycle(p * actions + from))
                .map_err(|e| EvalError::Data(e.to_string()))?;
            let shift = best_shift(layout, &mirrored, &template);
            out[p * actions + e] = Some(shift_phase(layout, &mirrored, shift));
        }
    }
    Ok(out)
}
