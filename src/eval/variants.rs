//! The rows of the leave-one-out table: how each synthesizes a motion ([`Estimator`]) and on
//! which data ([`Variant`]).

use crate::model::gram::needs_selection;
use crate::model::{Method, ModelOptions, Repeats};

/// How a row of the table synthesizes a motion.
#[derive(Clone, Debug, PartialEq)]
pub enum Estimator {
    /// Mean of the training rows for the target cell.
    Mean,
    /// Additive offset: target mean + mean over observed cells of (observed − training mean).
    Additive,
    /// The training row whose observed cells are nearest, its target cell copied.
    Nearest,
    /// The signature model with these options.
    Model(ModelOptions),
    /// Kernel transfer ([`super::kernel`]): Gaussian-kernel ridge regression from the observed
    /// cells to the targets plus residual transfer, all chosen by inner leave-one-out. On dataset-1
    /// (mean cycles) its MPJPE is below transfer's in all four sections (1 → 5: 6.29 vs 6.45 cm,
    /// NN-action 23.6 vs 24.0 %), its identity a little lower with several observed cells.
    KernelTransfer,
    /// An estimator with the mirror prior ([`super::mirror_estimates`]): in the people sections a
    /// target whose mirror-partner action is observed is synthesized as that observation mirrored
    /// and phase-aligned, every other target (and every case of the new-action sections) as the
    /// inner estimator does. Needs [`super::Metrics::layout`].
    Mirrored(Box<Estimator>),
}

impl Estimator {
    /// Returns the estimator under any mirror prior.
    pub(super) fn base(&self) -> &Estimator {
        match self {
            Estimator::Mirrored(inner) => inner.base(),
            other => other,
        }
    }
}

/// One row kind of the table.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    /// Short name (`plain`, `baseline: mean`, ...).
    pub name: String,
    /// What it is.
    pub description: String,
    /// The estimator.
    pub estimator: Estimator,
    /// Representative cycles or mean cycles as the training data and the observed input (the truth
    /// is always the representative cycle of the real recording); for a model it takes the place
    /// of the options' own repeats.
    pub repeats: Repeats,
}

impl Variant {
    /// Returns the variant of a named method.
    pub fn method(m: Method) -> Variant {
        let options = m.options();
        Variant {
            name: m.name().to_string(),
            description: m.description().to_string(),
            repeats: options.repeats,
            estimator: Estimator::Model(options),
        }
    }

    /// Returns a baseline on representative cycles.
    pub fn baseline(estimator: Estimator) -> Variant {
        let (name, description) = match &estimator {
            Estimator::Mean => ("baseline: mean", "mean of the training rows for the target"),
            Estimator::Additive => ("baseline: additive", "observed + mean(target − observed)"),
            Estimator::Nearest => ("baseline: nearest", "nearest training row's target"),
            Estimator::Model(_) => ("model", "signature model"),
            Estimator::KernelTransfer => (
                "kernel transfer",
                "Gaussian-kernel ridge across people + residual transfer (inner LOO)",
            ),
            Estimator::Mirrored(_) => ("mirrored", "an estimator with the mirror prior"),
        };
        Variant {
            name: name.into(),
            description: description.into(),
            estimator,
            repeats: Repeats::Representative,
        }
    }

    /// Returns `v` with the mirror prior ([`Estimator::Mirrored`]), named `v + mirror`.
    pub fn mirrored(v: Variant) -> Variant {
        Variant {
            name: format!("{} + mirror", v.name),
            description: format!(
                "{}; a target whose left/right partner is observed: that observation mirrored",
                v.description
            ),
            estimator: Estimator::Mirrored(Box::new(v.estimator)),
            repeats: v.repeats,
        }
    }

    /// Returns the table's rows: the three baselines, the paper's plain method, centred + ridge,
    /// transfer (the best method), kernel transfer, and the mirror prior on transfer and on
    /// kernel transfer. Truncated ranks are options ([`Method`]), not rows.
    pub fn standard() -> Vec<Variant> {
        let kernel = Variant {
            repeats: Repeats::Mean,
            ..Variant::baseline(Estimator::KernelTransfer)
        };
        let mut v = Variant::summary();
        v.truncate(4);
        v.extend([
            Variant::method(Method::CentredRidge),
            Variant::method(Method::Transfer),
            kernel.clone(),
            Variant::mirrored(Variant::method(Method::Transfer)),
            Variant::mirrored(kernel),
        ]);
        v
    }

    /// Returns the summary rows the page computes by default: the three baselines, the paper's
    /// plain method, the best method, and the best method with the mirror prior as the page
    /// synthesizes by default (with the noise floors, every section).
    pub fn summary() -> Vec<Variant> {
        vec![
            Variant::baseline(Estimator::Mean),
            Variant::baseline(Estimator::Additive),
            Variant::baseline(Estimator::Nearest),
            Variant::method(Method::Plain),
            Variant::method(Method::BEST),
            Variant::mirrored(Variant::method(Method::BEST)),
        ]
    }
}

/// The ridge `ρ` a model uses instead of inner leave-one-out when there are fewer than two
/// training rows to leave out in turn (a middle value of the ridge grid).
pub const DEFAULT_RIDGE: f64 = 0.1;

/// The residual-transfer weight `λ` used instead of inner leave-one-out when there are too few
/// training rows: the observed residual added in full, the additive baseline's rule.
pub const DEFAULT_TRANSFER: f64 = 1.0;

/// Kernel transfer's bandwidth factor `s` when there are too few training rows (two) to choose
/// it by inner leave-one-out: the median squared distance itself.
pub const DEFAULT_KERNEL_SCALE: f64 = 1.0;

/// Kernel transfer's ridge `μ` when there are too few training rows to choose it.
pub const DEFAULT_KERNEL_RIDGE: f64 = 0.1;

/// How a row's hyper-parameters are set for a given number of training rows.
#[derive(Clone, Debug, PartialEq)]
pub enum Tuning {
    /// The row has no hyper-parameters to choose (baselines, fixed options).
    Fixed,
    /// Chosen by inner leave-one-out inside the training rows.
    Inner,
    /// Too few training rows for inner leave-one-out: the documented defaults, named.
    Defaults(String),
    /// Too few training rows for the estimator at all: the row is skipped, with the reason.
    Unavailable(String),
}

impl Tuning {
    /// Returns the tuning of `estimator` with `training` rows (people or actions other than the
    /// held-out one).
    pub fn of(estimator: &Estimator, training: usize) -> Tuning {
        let rows = |n: usize| if n == 1 { "row" } else { "rows" };
        match estimator {
            Estimator::Mirrored(inner) => Tuning::of(inner, training),
            Estimator::Model(options) if needs_selection(options) => {
                if training >= 2 {
                    Tuning::Inner
                } else {
                    Tuning::Defaults(format!(
                        "defaults ρ = {DEFAULT_RIDGE}, λ = {DEFAULT_TRANSFER}: {training} training {}, inner leave-one-out needs 2",
                        rows(training)
                    ))
                }
            }
            Estimator::KernelTransfer if training >= 3 => Tuning::Inner,
            Estimator::KernelTransfer if training == 2 => Tuning::Defaults(format!(
                "defaults s = {DEFAULT_KERNEL_SCALE}, μ = {DEFAULT_KERNEL_RIDGE}, λ = {DEFAULT_TRANSFER}: 2 training rows, inner leave-one-out needs 3"
            )),
            Estimator::KernelTransfer => Tuning::Unavailable(format!(
                "kernel transfer needs at least 2 training rows, there {} {training}",
                if training == 1 { "is" } else { "are" }
            )),
            _ => Tuning::Fixed,
        }
    }

    /// Returns how the row's hyper-parameters were set, as the table names it.
    pub fn note(&self) -> String {
        match self {
            Tuning::Fixed => "none".into(),
            Tuning::Inner => "inner leave-one-out".into(),
            Tuning::Defaults(d) => d.clone(),
            Tuning::Unavailable(why) => format!("skipped: {why}"),
        }
    }
}
