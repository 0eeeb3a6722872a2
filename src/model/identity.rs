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
//!
//! # Tempo
//! A new person's synthesized cycles keep their own tempo by default ([`Tempo::Observed`]): every
//! cycle lasts what the model predicts for the person's style, scaled by the ratio of the observed
//! cycles' duration to the model's reconstruction of them, the style solved apart from that
//! ratio ([`synthesize_person`]); a person recorded 1.5× slower gets every action 1.5× slower.
//! [`Tempo::Model`] keeps the model's durations. [`synthesize_person`] is the one entry point
//! the command line and the page share.

use serde::Serialize;

use super::{ModelError, Signature, SignatureModel};
use crate::motion::Layout;

/// How long the synthesized cycles of a new person last.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Tempo {
    /// The person's own: the model's durations for their style, scaled by how much longer their
    /// observed cycles are than the model's reconstruction of them ([`synthesize_person`]). The
    /// default.
    #[default]
    Observed,
    /// The model's durations as synthesized (its people's tempo for this signature).
    Model,
}

impl Tempo {
    /// Reads a tempo's name: `observed` or `model` (as it is serialized).
    pub fn parse(name: &str) -> Result<Tempo, ModelError> {
        match name {
            "observed" => Ok(Tempo::Observed),
            "model" => Ok(Tempo::Model),
            _ => Err(ModelError::Options(format!(
                "unknown tempo '{name}': observed or model"
            ))),
        }
    }
}

/// A new person's synthesis: their signature and every cell's motion.
#[derive(Clone, Debug, PartialEq)]
pub struct PersonSynthesis {
    /// The signature, solved from the observed motions at the model's tempo (see
    /// [`synthesize_person`]).
    pub signature: Signature,
    /// Every cell's motion, in the model's cell order.
    pub motions: Vec<Vec<f64>>,
    /// How much longer the person's cycles are than the model's for the same signature: every
    /// duration was multiplied by it (1 with [`Tempo::Model`]).
    pub tempo_ratio: f64,
}

/// Most syntheses [`synthesize_person`]'s tempo estimate runs.
const TEMPO_ROUNDS: usize = 8;

/// Synthesizes every cell for a new person observed in `observed` (cell, features): `identity` of
/// their own deviation kept ([`synthesize_with_identity`]), the durations set by `tempo`.
///
/// With [`Tempo::Observed`] tempo is kept apart from style: the observed motions are retimed by a
/// ratio `r` (durations ÷ r, root velocity and yaw rate × r, the poses as they are), the signature
/// is solved from them and every cell synthesized, and `r` is searched (secant steps, at most
/// eight syntheses) until the retimed observed durations and their synthesis agree (geometric
/// mean over the observed cells); then every synthesized cell is retimed by `r` the other way. So
/// an observed action comes out at its recorded duration, the others at the durations the model
/// predicts for this person's style scaled by the same `r`, and a person recorded 1.5× slower gets
/// every action 1.5× slower. (Solved from the recording as it is, the signature would carry part
/// of the slower tempo into the other actions through the model, and scaling by the ratio would
/// count it again.)
pub fn synthesize_person(
    model: &SignatureModel,
    layout: &Layout,
    observed: &[(usize, &[f64])],
    identity: f64,
    tempo: Tempo,
) -> Result<PersonSynthesis, ModelError> {
    // The ridge, transfer and basis SVD depend on the observed cells only: prepared once.
    let cells: Vec<usize> = observed.iter().map(|(c, _)| *c).collect();
    let solver = model.solver(&cells)?;
    let solve = |observed: &[(usize, &[f64])]| -> Result<(Signature, Vec<Vec<f64>>), ModelError> {
        let signature = model.signature_with(observed, &solver)?;
        let motions = synthesize_with_identity(model, &signature, observed, identity)?;
        Ok((signature, motions))
    };
    if tempo == Tempo::Model {
        let (signature, motions) = solve(observed)?;
        return Ok(PersonSynthesis {
            signature,
            motions,
            tempo_ratio: 1.0,
        });
    }
    // f(x) = ln(observed ÷ synthesized duration) with the observations retimed by r = eˣ: its
    // root by the secant method from x = 0 and the plain step x = f(0) (f is nearly linear: the
    // synthesis is affine in the observation, the retiming smooth in x).
    let evaluate = |x: f64| -> Result<(Signature, Vec<Vec<f64>>, f64), ModelError> {
        let retimed: Vec<(usize, Vec<f64>)> = observed
            .iter()
            .map(|(c, v)| {
                let mut v = v.to_vec();
                retime(layout, &mut v, (-x).exp());
                (*c, v)
            })
            .collect();
        let refs: Vec<(usize, &[f64])> = retimed.iter().map(|(c, v)| (*c, v.as_slice())).collect();
        let (signature, motions) = solve(&refs)?;
        let f = tempo_ratio(layout, &motions, &refs).ln();
        Ok((signature, motions, f))
    };
    let (mut x_prev, mut f_prev) = (0.0, 0.0);
    let mut x = 0.0;
    let (mut signature, mut motions, mut f) = evaluate(x)?;
    for round in 1..TEMPO_ROUNDS {
        if f.abs() < 1e-9 || !f.is_finite() {
            break;
        }
        let next = if round == 1 || f == f_prev {
            x + f
        } else {
            x - f * (x - x_prev) / (f - f_prev)
        };
        if !next.is_finite() {
            break;
        }
        (x_prev, f_prev) = (x, f);
        x = next;
        (signature, motions, f) = evaluate(x)?;
    }
    let ratio = x.exp();
    for m in &mut motions {
        retime(layout, m, ratio);
    }
    Ok(PersonSynthesis {
        signature,
        motions,
        tempo_ratio: ratio,
    })
}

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

/// Returns the observed cycles' duration over the synthesized ones of their cells (geometric
/// mean over the observed cells whose durations are positive and finite; 1 when none is).
pub fn tempo_ratio(layout: &Layout, motions: &[Vec<f64>], observed: &[(usize, &[f64])]) -> f64 {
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
        1.0
    } else {
        (log_ratio / count as f64).exp()
    }
}

/// Plays a cycle's features `factor` times slower: the duration × `factor`, root velocity and
/// yaw rate ÷ `factor` (the stride and the turn per cycle stay); a vector of another length is
/// left as it is.
pub fn retime(layout: &Layout, features: &mut [f64], factor: f64) {
    if features.len() != layout.len() {
        return;
    }
    features[layout.duration_index()] *= factor;
    for k in 0..layout.frames {
        for c in 0..4 {
            features[layout.velocity_index(k, c)] /= factor;
        }
    }
}

/// Gives every synthesized cycle the observed person's tempo as synthesized: each duration scaled
/// by how much longer the observed cycles are than the model's synthesis of them
/// ([`tempo_ratio`]), root velocity and yaw rate inversely ([`retime`]), which keeps the stride and
/// the turn per cycle (the poses' footfalls) as synthesized. [`synthesize_person`] solves the
/// signature apart from tempo first; this scales motions as they are.
///
/// Durations that are not positive and finite leave the motions unchanged.
pub fn keep_tempo(layout: &Layout, motions: &mut [Vec<f64>], observed: &[(usize, &[f64])]) {
    let ratio = tempo_ratio(layout, motions, observed);
    for m in motions.iter_mut() {
        retime(layout, m, ratio);
    }
}
