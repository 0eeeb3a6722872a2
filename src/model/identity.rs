//! How much of a new person's own motion the synthesized actions keep: a continuous control
//! between the model's error-optimal synthesis and the additive offset.
//!
//! With one observed action, the synthesis that is closest on average to real recordings (the
//! default method: a shrunk signature plus a shrunk residual) pulls every new person towards the
//! training people's mean, which erases much of what tells people apart. The additive offset (the
//! target action's mean plus the observed motion's deviation from its own action's mean) keeps all
//! of the person's deviation, at a higher error. `identity = 0` is the model's synthesis,
//! `identity = 1` the additive offset, values in between mix the two linearly: on Bandai dataset-1
//! the nearest-neighbour identity rises and the error grows along that one curve.

use super::{ModelError, Signature, SignatureModel};
use crate::motion::Layout;

/// Returns the additive offset of every cell of the people direction: the cell's mean over the
/// training people plus the mean deviation of the observed motions from their own cells' means.
pub fn additive_offset(
    model: &SignatureModel,
    observed: &[(usize, &[f64])],
) -> Result<Vec<Vec<f64>>, ModelError> {
    let means = &model.people.cell_means;
    let g = means.first().map_or(0, Vec::len);
    if observed.is_empty() {
        return Err(ModelError::Corpus("no observed motion".into()));
    }
    let mut offset = vec![0.0; g];
    for (k, (c, d)) in observed.iter().enumerate() {
        let mean = means.get(*c).ok_or_else(|| ModelError::Index {
            what: format!("observed motion {k}: cell"),
            index: *c,
            len: means.len(),
        })?;
        if d.len() != g {
            return Err(ModelError::Dimension {
                what: format!("observed motion {k}"),
                expected: g,
                found: d.len(),
            });
        }
        for ((o, v), m) in offset.iter_mut().zip(d.iter()).zip(mean) {
            *o += (v - m) / observed.len() as f64;
        }
    }
    Ok(means
        .iter()
        .map(|m| m.iter().zip(&offset).map(|(a, b)| a + b).collect())
        .collect())
}

/// Synthesizes every cell of `signature` (solved from `observed`) with `identity` of the person's
/// own deviation kept: `(1 − identity) · model + identity · additive offset`.
///
/// `identity` must be finite; values outside `[0, 1]` extrapolate along the same line.
pub fn synthesize_with_identity(
    model: &SignatureModel,
    signature: &Signature,
    observed: &[(usize, &[f64])],
    identity: f64,
) -> Result<Vec<Vec<f64>>, ModelError> {
    if !identity.is_finite() {
        return Err(ModelError::Options(format!(
            "identity must be finite, got {identity}"
        )));
    }
    let synthesized = model.synthesize(signature)?;
    if identity == 0.0 {
        return Ok(synthesized);
    }
    let additive = additive_offset(model, observed)?;
    Ok(mix(&synthesized, &additive, identity))
}

/// Returns `(1 − t) · a + t · b`, cell by cell.
pub fn mix(a: &[Vec<f64>], b: &[Vec<f64>], t: f64) -> Vec<Vec<f64>> {
    a.iter()
        .zip(b)
        .map(|(x, y)| x.iter().zip(y).map(|(u, v)| u + t * (v - u)).collect())
        .collect()
}

/// Gives every synthesized cycle the observed person's tempo: each cycle's duration is scaled by
/// how much longer the observed cycles are than the model's own synthesis of them (geometric mean
/// over the observed cells), so the model predicts only the ratio between actions. Root velocity
/// and yaw rate are scaled inversely, which keeps the stride and the turn per cycle (the poses'
/// footfalls) as synthesized.
///
/// Durations that are not positive and finite leave the motions unchanged.
pub fn keep_tempo(layout: &Layout, motions: &mut [Vec<f64>], observed: &[(usize, &[f64])]) {
    let d = layout.duration_index();
    let mut log_ratio = 0.0;
    let mut count = 0usize;
    for (c, obs) in observed {
        let (Some(real), Some(model)) = (obs.get(d), motions.get(*c).and_then(|m| m.get(d))) else {
            continue;
        };
        if real.is_finite() && model.is_finite() && *real > 0.0 && *model > 0.0 {
            log_ratio += (real / model).ln();
            count += 1;
        }
    }
    if count == 0 {
        return;
    }
    let ratio = (log_ratio / count as f64).exp();
    for m in motions.iter_mut().filter(|m| m.len() == layout.len()) {
        m[d] *= ratio;
        for k in 0..layout.frames {
            for c in 0..4 {
                m[layout.velocity_index(k, c)] /= ratio;
            }
        }
    }
}
