//! The rows of the leave-one-out table: how each synthesizes a motion ([`Estimator`]) and on
//! which data ([`Variant`]).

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
