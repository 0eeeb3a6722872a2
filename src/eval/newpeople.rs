//! New people from another data set: the model is built on one data set and every person of a
//! second one is new to it.
//!
//! Each case observes one action a new person shares with the model and synthesizes their other
//! shared actions, scored against their real recordings: MPJPE (cm), root-velocity and duration
//! errors, the observed action's reconstruction error, the nearest-neighbour identity among the
//! second data set's people for the target action (`NN`: the nearest real motion is the person's
//! own), and on the playback of each synthesized motion on the person's own bones the foot skate
//! (cm/s, [`Playback::foot_skating`]) and the floor penetration ([`Playback::floor_penetration`]: how far the lowest foot joint
//! goes below the floor, cm). The second data set's further takes give the noise floor (a second
//! real take against the first) and its recordings the real feet figures.
//!
//! The same cases run as a leave-one-person-out on the model's own data ([`identity_curve`]):
//! that measures the error/identity curve of [`crate::model::identity`] on training data only,
//! and picks the identity a new person gets by default ([`choose_identity`]).

use std::collections::BTreeMap;

use serde::Serialize;

use crate::model::align::PhaseAlignment;
use crate::model::identity::{additive_offset, mix, synthesize_person, Tempo};
use crate::model::{Corpus, Method, SignatureModel};
use crate::motion::body::retarget;
use crate::motion::{Layout, Playback};

use super::{EvalData, EvalError, Loaded};

/// The identities at which the error/identity curve is measured.
pub const CURVE_POINTS: [f64; 6] = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];

/// How much more error (cm) the default identity may cost over the curve's lowest error.
pub const IDENTITY_SLACK_CM: f64 = 0.5;

/// A foot joint more than this far below the floor (cm) counts as penetrating.
pub const FLOOR_TOLERANCE_CM: f64 = 1.0;

/// One row of the benchmark: a method averaged over its cases.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct NewPeopleRow {
    /// Method name.
    pub method: String,
    /// What it does.
    pub description: String,
    /// The identity setting, for the rows on the curve.
    pub identity: Option<f64>,
    /// Synthesized (or compared) motions.
    pub cases: usize,
    /// Mean per-joint position error, cm.
    pub mpjpe_cm: f64,
    /// Mean root-velocity error, cm/s.
    pub root_velocity_error: f64,
    /// Mean absolute cycle-duration error, s.
    pub duration_error_s: f64,
    /// Mean error of the observed action as the method reconstructs it, cm (`None` for rows that
    /// observe nothing).
    pub observed_error_cm: Option<f64>,
    /// Motions whose nearest real motion of the target action is the person's own.
    pub nn_hits: usize,
    /// `nn_hits` in % of `cases`.
    pub nn_pct: f64,
    /// Mean foot skate during stance, cm/s.
    pub foot_skate_cm_s: f64,
    /// Mean over motions of the deepest foot joint below the floor, cm (0 when above).
    pub floor_penetration_cm: f64,
    /// The deepest foot joint below the floor over every motion, cm.
    pub worst_penetration_cm: f64,
    /// Motions with a foot joint more than [`FLOOR_TOLERANCE_CM`] below the floor.
    pub below_floor: usize,
    /// Mean foot skate after [`Playback::on_floor`], cm/s (what the page and exports show).
    pub on_floor_skate_cm_s: f64,
    /// The deepest foot joint below the floor after [`Playback::on_floor`], cm.
    pub on_floor_worst_cm: f64,
}

/// One point of the error/identity curve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CurvePoint {
    /// The identity setting.
    pub identity: f64,
    /// Mean MPJPE, cm.
    pub mpjpe_cm: f64,
    /// Nearest-neighbour identity, %.
    pub nn_pct: f64,
}

/// The cross-data-set benchmark.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NewPeopleTable {
    /// The model's people.
    pub model_people: Vec<String>,
    /// The new people.
    pub new_people: Vec<String>,
    /// The actions both data sets share (observed and synthesized).
    pub actions: Vec<String>,
    /// The error/identity curve measured by leave-one-person-out on the model's data.
    pub training_curve: Vec<CurvePoint>,
    /// The identity chosen on that curve (see [`choose_identity`]).
    pub chosen_identity: f64,
    /// The rows: baselines, the paper's method, the default, the chosen identity, then the curve.
    pub rows: Vec<NewPeopleRow>,
    /// A second real take of the same action against the first (noise floor).
    pub noise_floor: NewPeopleRow,
    /// The new people's real recordings of the shared actions (feet figures only).
    pub real: NewPeopleRow,
}

/// Per-motion figures, summed into a row.
#[derive(Clone, Debug, Default)]
struct Sums {
    cases: usize,
    errors: [f64; 3],
    observed: Option<(f64, usize)>,
    hits: usize,
    skate: f64,
    penetration: f64,
    worst: f64,
    below: usize,
    fixed_skate: f64,
    fixed_worst: f64,
}

impl Sums {
    fn add_feet(&mut self, feet: Feet) {
        self.skate += feet.skate;
        self.penetration += feet.penetration;
        self.worst = self.worst.max(feet.penetration);
        self.below += usize::from(feet.penetration > FLOOR_TOLERANCE_CM);
        self.fixed_skate += feet.fixed_skate;
        self.fixed_worst = self.fixed_worst.max(feet.fixed_penetration);
    }

    fn add_observed(&mut self, e: f64) {
        let (s, n) = self.observed.get_or_insert((0.0, 0));
        *s += e;
        *n += 1;
    }

    fn row(&self, method: &str, description: &str, identity: Option<f64>) -> NewPeopleRow {
        let n = self.cases.max(1) as f64;
        NewPeopleRow {
            method: method.into(),
            description: description.into(),
            identity,
            cases: self.cases,
            mpjpe_cm: self.errors[0] / n,
            root_velocity_error: self.errors[1] / n,
            duration_error_s: self.errors[2] / n,
            observed_error_cm: self.observed.map(|(s, k)| s / k.max(1) as f64),
            nn_hits: self.hits,
            nn_pct: 100.0 * self.hits as f64 / n,
            foot_skate_cm_s: self.skate / n,
            floor_penetration_cm: self.penetration / n,
            worst_penetration_cm: self.worst,
            below_floor: self.below,
            on_floor_skate_cm_s: self.fixed_skate / n,
            on_floor_worst_cm: self.fixed_worst,
        }
    }
}

/// The feet of one motion's playback.
#[derive(Clone, Copy, Debug)]
struct Feet {
    skate: f64,
    penetration: f64,
    fixed_skate: f64,
    fixed_penetration: f64,
}

/// The feet of a motion (on body `body`) played on the person's own bones `own`.
fn feet(
    layout: &Layout,
    features: &[f64],
    body: &[f64],
    own: Option<&[f64]>,
) -> Result<Feet, EvalError> {
    let bad = |e: crate::motion::MotionError| {
        EvalError::Data(format!("playback of a synthesized motion: {e}"))
    };
    let features = match own {
        Some(own) => retarget(layout, features, body, own).map_err(bad)?,
        None => features.to_vec(),
    };
    let playback = Playback::from_features(layout, &features, own).map_err(bad)?;
    let fixed = playback.on_floor();
    Ok(Feet {
        skate: playback.foot_skating(),
        penetration: playback.floor_penetration(),
        fixed_skate: fixed.foot_skating(),
        fixed_penetration: fixed.floor_penetration(),
    })
}

/// The rows' accumulators, in [`NewPeopleTable::rows`] order.
struct Rows {
    mean: Sums,
    additive: Sums,
    plain: Sums,
    transfer: Sums,
    chosen: Option<(f64, Sums)>,
    chosen_tempo: Option<(f64, Sums)>,
    transfer_tempo: Sums,
    curve: Vec<(f64, Sums)>,
}

/// Clip bone lengths by clip name (the person's own skeleton, for playback).
pub fn bones_by_name(loaded: &Loaded) -> BTreeMap<String, Vec<f64>> {
    loaded
        .corpus
        .samples
        .iter()
        .zip(&loaded.bone_lengths)
        .map(|(s, b)| (s.name.clone(), b.clone()))
        .collect()
}

/// Puts every cycle of a second data set on the model's body ([`Loaded::retarget_body`]) and
/// aligns it to the model data's action templates (instead of the templates of its own people), so
/// both are on one body and in one phase.
pub fn align_to_model(new: &mut Loaded, model: &Loaded) -> Result<(), EvalError> {
    new.retarget_body(&model.body)?;
    let layout = new.layout.clone();
    let alignment: &PhaseAlignment = &model.alignment;
    for s in &mut new.corpus.samples {
        let level = s.labels.get(&alignment.field).cloned();
        s.cycles = alignment.align_all(&layout, level.as_deref(), &s.cycles);
    }
    Ok(())
}

/// The people of `data` as a person × action corpus (one sample per cell holding the cycles of
/// every take), to build a model on.
pub fn corpus_of(data: &EvalData, people: &[usize]) -> Result<Corpus, EvalError> {
    let mut corpus = Corpus::new();
    for &p in people {
        for (e, action) in data.actions.iter().enumerate() {
            let clip = data.clip(p, e).ok_or_else(|| {
                EvalError::Data(format!("no clip for {} / {action}", data.people[p]))
            })?;
            let labels = BTreeMap::from([
                ("person".to_string(), data.people[p].clone()),
                ("action".to_string(), action.clone()),
            ]);
            // Other takes of the cell are training repeats, as in the leave-one-out table.
            let cycles = data
                .cell_cycles(p * data.actions.len() + e)
                .cloned()
                .collect();
            corpus.push(&clip.name, labels, cycles, clip.representative)?;
        }
    }
    Ok(corpus)
}

/// Returns whether the nearest of `test`'s people's real recordings of action `e` to `motion` is
/// person `p`'s.
fn nearest_is(test: &EvalData, e: usize, p: usize, motion: &[f64]) -> bool {
    let dist = |q: usize| {
        test.clip(q, e).map_or(f64::INFINITY, |c| {
            c.features()
                .iter()
                .zip(motion)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
        })
    };
    (0..test.people.len())
        .min_by(|&a, &b| dist(a).total_cmp(&dist(b)))
        .is_some_and(|q| q == p)
}

/// Runs every case of `test_people` of `test` on a model of `train_people` of `train`.
#[allow(clippy::too_many_arguments)]
fn run_cases(
    train: &EvalData,
    train_people: &[usize],
    test: &EvalData,
    test_people: &[usize],
    layout: &Layout,
    bones: &BTreeMap<String, Vec<f64>>,
    feet_on: Option<&[f64]>,
    rows: &mut Rows,
) -> Result<(), EvalError> {
    let corpus = corpus_of(train, train_people)?;
    let plain = SignatureModel::from_corpus(&corpus, &Method::Plain.options())?;
    let transfer = SignatureModel::from_corpus(&corpus, &Method::BEST.options())?;
    // (test action index, model cell) of every shared action.
    let shared: Vec<(usize, usize)> = test
        .actions
        .iter()
        .enumerate()
        .filter_map(|(e, a)| train.action(a).ok().map(|c| (e, c)))
        .collect();
    for &p in test_people {
        for &(o, oc) in &shared {
            let Some(obs_clip) = test.clip(p, o) else {
                continue;
            };
            let obs = obs_clip.features();
            // The observed action's every take, pooled as the table pools them.
            let obs_mean = test.cell_mean(p * test.actions.len() + o);
            let own = bones.get(&obs_clip.name).map(Vec::as_slice);
            let plain_sig = plain.signature(&[(oc, obs)])?;
            let plain_all = plain.synthesize(&plain_sig)?;
            let observed_mean = [(oc, obs_mean.as_slice())];
            let transfer_sig = transfer.signature(&observed_mean)?;
            let transfer_all = transfer.synthesize(&transfer_sig)?;
            let additive_all = additive_offset(&transfer, &observed_mean)?;
            let means = &plain.people.cell_means;
            let score = |sums: &mut Sums, motion: &[f64], e: usize| -> Result<(), EvalError> {
                let real = test.clip(p, e).map(|c| c.features()).unwrap_or_default();
                let err = [
                    layout.mpjpe(motion, real),
                    layout.root_velocity_error(motion, real),
                    layout.duration_error(motion, real),
                ];
                sums.cases += 1;
                for (s, v) in sums.errors.iter_mut().zip(err) {
                    *s += v;
                }
                sums.hits += usize::from(nearest_is(test, e, p, motion));
                if let Some(body) = feet_on {
                    sums.add_feet(feet(layout, motion, body, own)?);
                }
                Ok(())
            };
            let additive_of = |c: usize| -> Vec<f64> {
                means[c]
                    .iter()
                    .zip(obs.iter().zip(&means[oc]))
                    .map(|(m, (v, mo))| m + v - mo)
                    .collect()
            };
            rows.mean.add_observed(layout.mpjpe(&means[oc], obs));
            rows.additive.add_observed(0.0);
            rows.plain.add_observed(layout.mpjpe(&plain_all[oc], obs));
            rows.transfer
                .add_observed(layout.mpjpe(&transfer_all[oc], obs));
            let curve: Vec<Vec<Vec<f64>>> = rows
                .curve
                .iter()
                .map(|(t, _)| mix(&transfer_all, &additive_all, *t))
                .collect();
            for ((_, sums), motions) in rows.curve.iter_mut().zip(&curve) {
                sums.add_observed(layout.mpjpe(&motions[oc], obs));
            }
            let chosen = rows
                .chosen
                .as_ref()
                .map(|(t, _)| mix(&transfer_all, &additive_all, *t));
            if let (Some((_, sums)), Some(motions)) = (rows.chosen.as_mut(), &chosen) {
                sums.add_observed(layout.mpjpe(&motions[oc], obs));
            }
            // The person's own tempo as the page and `mosig synth` keep it by default.
            let tempo = |identity: f64| {
                synthesize_person(&transfer, layout, &observed_mean, identity, Tempo::Observed)
                    .map(|s| s.motions)
            };
            let transfer_tempo = tempo(0.0)?;
            rows.transfer_tempo
                .add_observed(layout.mpjpe(&transfer_tempo[oc], obs));
            let chosen_tempo = rows.chosen.as_ref().map(|(t, _)| tempo(*t)).transpose()?;
            if let (Some((_, sums)), Some(motions)) = (rows.chosen_tempo.as_mut(), &chosen_tempo) {
                sums.add_observed(layout.mpjpe(&motions[oc], obs));
            }
            for &(e, c) in shared.iter().filter(|&&(e, _)| e != o) {
                score(&mut rows.mean, &means[c], e)?;
                score(&mut rows.additive, &additive_of(c), e)?;
                score(&mut rows.plain, &plain_all[c], e)?;
                score(&mut rows.transfer, &transfer_all[c], e)?;
                for ((_, sums), motions) in rows.curve.iter_mut().zip(&curve) {
                    score(sums, &motions[c], e)?;
                }
                if let (Some((_, sums)), Some(motions)) = (rows.chosen.as_mut(), &chosen) {
                    score(sums, &motions[c], e)?;
                }
                score(&mut rows.transfer_tempo, &transfer_tempo[c], e)?;
                if let (Some((_, sums)), Some(motions)) =
                    (rows.chosen_tempo.as_mut(), &chosen_tempo)
                {
                    score(sums, &motions[c], e)?;
                }
            }
        }
    }
    Ok(())
}

fn new_rows(points: &[f64], chosen: Option<f64>) -> Rows {
    Rows {
        mean: Sums::default(),
        additive: Sums::default(),
        plain: Sums::default(),
        transfer: Sums::default(),
        chosen: chosen.map(|t| (t, Sums::default())),
        chosen_tempo: chosen.map(|t| (t, Sums::default())),
        transfer_tempo: Sums::default(),
        curve: points.iter().map(|&t| (t, Sums::default())).collect(),
    }
}

fn curve_of(rows: &Rows) -> Vec<CurvePoint> {
    rows.curve
        .iter()
        .map(|(t, s)| {
            let r = s.row("", "", Some(*t));
            CurvePoint {
                identity: *t,
                mpjpe_cm: r.mpjpe_cm,
                nn_pct: r.nn_pct,
            }
        })
        .collect()
}

/// Measures the error/identity curve at `points` by leave-one-person-out on `data`: each person in
/// turn is new to a model of the others, observes one action and gets every other one
/// synthesized; NN is among all of `data`'s people.
pub fn identity_curve(
    data: &EvalData,
    layout: &Layout,
    points: &[f64],
) -> Result<Vec<CurvePoint>, EvalError> {
    let mut curve = IdentityCurve::new(points);
    while !curve.step(data, layout)? {}
    Ok(curve.points())
}

/// The error/identity curve of [`identity_curve`] measured one held-out person at a time, so
/// that a caller can stop between people (a page's worker pauses there and goes on later).
pub struct IdentityCurve {
    /// The sums so far at each identity point.
    rows: Rows,
    /// The next person to hold out.
    next: usize,
}

impl IdentityCurve {
    /// Starts a curve at identities `points`, no person measured yet.
    pub fn new(points: &[f64]) -> IdentityCurve {
        IdentityCurve {
            rows: new_rows(points, None),
            next: 0,
        }
    }

    /// Measures the next person of `data` as new to a model of the others (two model builds: the
    /// plain and the default method); returns whether every person is measured. `data` and
    /// `layout` are the same at every step.
    pub fn step(&mut self, data: &EvalData, layout: &Layout) -> Result<bool, EvalError> {
        let h = self.next;
        if h < data.people.len() {
            let train: Vec<usize> = (0..data.people.len()).filter(|&p| p != h).collect();
            run_cases(
                data,
                &train,
                data,
                &[h],
                layout,
                &BTreeMap::new(),
                None,
                &mut self.rows,
            )?;
            self.next += 1;
        }
        Ok(self.next >= data.people.len())
    }

    /// Returns the curve over the people measured so far.
    pub fn points(&self) -> Vec<CurvePoint> {
        curve_of(&self.rows)
    }
}

/// Picks the identity that keeps the most: the highest NN among the points whose MPJPE is within
/// [`IDENTITY_SLACK_CM`] of the lowest (the lower identity on a tie); 0 for an empty curve.
pub fn choose_identity(curve: &[CurvePoint]) -> f64 {
    let lowest = curve
        .iter()
        .map(|p| p.mpjpe_cm)
        .fold(f64::INFINITY, f64::min);
    curve
        .iter()
        .filter(|p| p.mpjpe_cm <= lowest + IDENTITY_SLACK_CM)
        .fold(None::<CurvePoint>, |best, p| match best {
            Some(b) if b.nn_pct >= p.nn_pct => Some(b),
            _ => Some(*p),
        })
        .map_or(0.0, |p| p.identity)
}

/// Runs the benchmark: the model on every person of `train`, every person of `test` new to it
/// (their cycles already on the model's body `body` and aligned to `train`'s templates, see
/// [`align_to_model`]), `bones` their clips' own bone lengths by clip name (the feet are measured
/// on them).
pub fn new_people_table(
    train: &EvalData,
    test: &EvalData,
    layout: &Layout,
    body: &[f64],
    bones: &BTreeMap<String, Vec<f64>>,
) -> Result<NewPeopleTable, EvalError> {
    let training_curve = identity_curve(train, layout, &CURVE_POINTS)?;
    let chosen_identity = choose_identity(&training_curve);
    let mut rows = new_rows(&CURVE_POINTS, Some(chosen_identity));
    let train_people: Vec<usize> = (0..train.people.len()).collect();
    let test_people: Vec<usize> = (0..test.people.len()).collect();
    run_cases(
        train,
        &train_people,
        test,
        &test_people,
        layout,
        bones,
        Some(body),
        &mut rows,
    )?;
    let actions: Vec<String> = test
        .actions
        .iter()
        .filter(|a| train.actions.contains(a))
        .cloned()
        .collect();
    if actions.len() < 2 {
        return Err(EvalError::Data(format!(
            "the new people share {} action(s) with the model ({}); a case needs one observed and one to synthesize",
            actions.len(),
            actions.join(", ")
        )));
    }
    let mut table_rows = vec![
        rows.mean.row(
            "mean",
            "the model's people's mean of the target action",
            None,
        ),
        rows.additive.row(
            "additive offset",
            "target mean + (observed − its action's mean)",
            None,
        ),
        rows.plain
            .row(Method::Plain.name(), Method::Plain.description(), None),
        rows.transfer.row(
            Method::BEST.name(),
            "the default: centred + ridge + residual transfer (identity 0)",
            Some(0.0),
        ),
    ];
    if let Some((t, s)) = &rows.chosen {
        table_rows.push(s.row(
            "identity (chosen)",
            "the default mixed with the additive offset at the identity chosen on the model's data",
            Some(*t),
        ));
    }
    table_rows.push(rows.transfer_tempo.row(
        "transfer, tempo",
        "the default at the person's own tempo (model::identity::synthesize_person)",
        Some(0.0),
    ));
    if let Some((t, s)) = &rows.chosen_tempo {
        table_rows.push(s.row(
            "chosen, tempo",
            "the chosen identity at the person's own tempo",
            Some(*t),
        ));
    }
    for (t, s) in &rows.curve {
        table_rows.push(s.row(
            &format!("identity {t:.1}"),
            "the default mixed with the additive offset",
            Some(*t),
        ));
    }
    // Noise floor: each further take of a shared action against the first take.
    let mut floor = Sums::default();
    for (p, e, clip) in &test.second_takes {
        if !actions.contains(&test.actions[*e]) {
            continue;
        }
        let (Some(first), motion) = (test.clip(*p, *e), clip.features()) else {
            continue;
        };
        let real = first.features();
        floor.cases += 1;
        floor.errors[0] += layout.mpjpe(motion, real);
        floor.errors[1] += layout.root_velocity_error(motion, real);
        floor.errors[2] += layout.duration_error(motion, real);
        floor.hits += usize::from(nearest_is(test, *e, *p, motion));
        floor.add_feet(feet(
            layout,
            motion,
            body,
            bones.get(&clip.name).map(Vec::as_slice),
        )?);
    }
    let mut real = Sums::default();
    for p in 0..test.people.len() {
        for (e, a) in test.actions.iter().enumerate() {
            if let (true, Some(c)) = (actions.contains(a), test.clip(p, e)) {
                real.cases += 1;
                real.hits += 1;
                real.add_feet(feet(
                    layout,
                    c.features(),
                    body,
                    bones.get(&c.name).map(Vec::as_slice),
                )?);
            }
        }
    }
    Ok(NewPeopleTable {
        model_people: train.people.clone(),
        new_people: test.people.clone(),
        actions,
        training_curve,
        chosen_identity,
        rows: table_rows,
        noise_floor: floor.row(
            "noise floor",
            "a further real take against the first take",
            None,
        ),
        real: real.row("real", "the new people's own recordings", None),
    })
}

impl std::fmt::Display for NewPeopleTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "model on {} people; {} new people ({}); shared actions {}; chance NN {:.1} %",
            self.model_people.len(),
            self.new_people.len(),
            self.new_people.join(", "),
            self.actions.join(", "),
            100.0 / self.new_people.len().max(1) as f64
        )?;
        writeln!(
            f,
            "identity curve on the model's data (leave-one-person-out): {}",
            self.training_curve
                .iter()
                .map(|p| format!(
                    "{:.1}: {:.2} cm / {:.1} %",
                    p.identity, p.mpjpe_cm, p.nn_pct
                ))
                .collect::<Vec<_>>()
                .join(", ")
        )?;
        writeln!(
            f,
            "chosen identity {:.1} (highest NN within +{IDENTITY_SLACK_CM} cm of the lowest error)",
            self.chosen_identity
        )?;
        writeln!(
            f,
            "| {:<18} | {:>5} | {:>8} | {:>9} | {:>6} | {:>8} | {:>6} | {:>8} | {:>8} | {:>8} | {:>7} | {:>8} | {:>8} |",
            "method", "cases", "MPJPE cm", "root vel.", "dur. s", "obs. cm", "NN %", "skate", "floor cm", "worst cm", "> 1 cm", "skate'", "worst'"
        )?;
        for r in self.rows.iter().chain([&self.noise_floor, &self.real]) {
            writeln!(
                f,
                "| {:<18} | {:>5} | {:>8.2} | {:>9.2} | {:>6.3} | {:>8} | {:>6.1} | {:>8.2} | {:>8.2} | {:>8.2} | {:>7} | {:>8.2} | {:>8.2} |",
                r.method,
                r.cases,
                r.mpjpe_cm,
                r.root_velocity_error,
                r.duration_error_s,
                r.observed_error_cm
                    .map_or("—".to_string(), |v| format!("{v:.2}")),
                r.nn_pct,
                r.foot_skate_cm_s,
                r.floor_penetration_cm,
                r.worst_penetration_cm,
                r.below_floor,
                r.on_floor_skate_cm_s,
                r.on_floor_worst_cm
            )?;
        }
        Ok(())
    }
}
