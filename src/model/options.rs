//! Model options and the named methods (presets) the CLI and the page offer.

use serde::Serialize;

use super::{ModelError, Repeats};

/// How the data are centred before the decomposition.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub enum Centring {
    /// No centring: the paper's method decomposes the raw data.
    #[default]
    None,
    /// Subtract the mean over the solved-for mode: for signatures (basis B) every action's mean
    /// over people, for new actions (basis C) every person's mean over actions. The means are added
    /// back when synthesizing.
    Mean,
}

/// Per-mode ranks kept by the decomposition (`None` = full rank).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Ranks {
    /// Rank of the person mode (the length of a signature).
    pub person: Option<usize>,
    /// Rank of the action mode (and of every other label mode).
    pub action: Option<usize>,
    /// Rank of the feature mode.
    pub features: Option<usize>,
}

/// The ridge term of the signature solve `min ‖d − Bᵀp‖² + μ‖p‖²`.
///
/// The strength is relative: `μ = ρ · trace(B Bᵀ) / rank`, so `ρ` does not depend on units.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub enum Ridge {
    /// No ridge: the Moore–Penrose pseudo-inverse (paper, eq. 7 and 8).
    #[default]
    None,
    /// A fixed relative strength `ρ ≥ 0`.
    Fixed(f64),
    /// `ρ` chosen from [`RIDGE_GRID`] by leave-one-person-out inside the training people.
    Auto,
}

/// Residual transfer: the part of the observed motion the signature does not explain (the person's
/// own component outside the span of the training people), added to every synthesized action with
/// weight `λ`. `λ = 0` is the model alone; with centring and `λ = 1` and no signature this is the
/// additive-offset baseline.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub enum Transfer {
    /// No transfer (the paper).
    #[default]
    None,
    /// A fixed weight for every target.
    Fixed(f64),
    /// A weight per (observed set, target) chosen by leave-one-person-out inside the training
    /// people (least squares, clamped to `[0, TRANSFER_MAX]`).
    Auto,
}

/// Relative ridge strengths tried by [`Ridge::Auto`] (0 means the pseudo-inverse).
pub const RIDGE_GRID: [f64; 10] = [0.0, 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0];

/// Largest residual-transfer weight [`Transfer::Auto`] may choose.
pub const TRANSFER_MAX: f64 = 1.5;

/// Singular values of a basis below `PINV_RCOND × σ_max` count as zero in the pseudo-inverse.
///
/// Chosen well above the ~1e-8 relative noise that Gram-based factors leave in the null
/// directions of centred data, and far below any structure present in motion data.
pub const PINV_RCOND: f64 = 1e-6;

/// Everything that shapes a signature model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModelOptions {
    /// Centring before the decomposition.
    pub centring: Centring,
    /// Ranks kept per mode.
    pub ranks: Ranks,
    /// Ridge term of the signature solve.
    pub ridge: Ridge,
    /// Residual transfer to the synthesized actions.
    pub transfer: Transfer,
    /// How repeat cycles enter the data (used where the corpus is turned into a tensor).
    pub repeats: Repeats,
    /// Name of the person mode (default `person`).
    pub person_mode: String,
    /// Name of the action mode (default `action`).
    pub action_mode: String,
}

impl Default for ModelOptions {
    fn default() -> Self {
        Method::Plain.options()
    }
}

impl ModelOptions {
    /// Checks the values that do not depend on the data.
    pub fn validate(&self) -> Result<(), ModelError> {
        for (name, r) in [
            ("person", self.ranks.person),
            ("action", self.ranks.action),
            ("features", self.ranks.features),
        ] {
            if r == Some(0) {
                return Err(ModelError::Options(format!(
                    "{name} rank must be at least 1"
                )));
            }
        }
        if let Ridge::Fixed(r) = self.ridge {
            if !(r.is_finite() && r >= 0.0) {
                return Err(ModelError::Options(format!(
                    "ridge strength must be finite and ≥ 0, got {r}"
                )));
            }
        }
        if let Transfer::Fixed(l) = self.transfer {
            if !l.is_finite() {
                return Err(ModelError::Options(format!(
                    "transfer weight must be finite, got {l}"
                )));
            }
        }
        Ok(())
    }
}

/// The named methods: presets of [`ModelOptions`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Method {
    /// The paper: raw data, full-rank HOSVD, pseudo-inverse signature.
    Plain,
    /// Raw data, person rank 3.
    PlainRank3,
    /// Centred data, full rank.
    Centred,
    /// Centred data, person rank 3.
    CentredRank3,
    /// Centred data, ridge strength chosen by inner leave-one-out.
    CentredRidge,
    /// Centred data, ridge and residual transfer both chosen by inner leave-one-out, mean cycles.
    Transfer,
}

impl Method {
    /// Every method, in table order.
    pub const ALL: [Method; 6] = [
        Method::Plain,
        Method::PlainRank3,
        Method::Centred,
        Method::CentredRank3,
        Method::CentredRidge,
        Method::Transfer,
    ];

    /// The method the CLI and page use unless told otherwise (best on the evaluation).
    pub const BEST: Method = Method::Transfer;

    /// Returns the CLI name (`plain`, `centred-rank3`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Method::Plain => "plain",
            Method::PlainRank3 => "plain-rank3",
            Method::Centred => "centred",
            Method::CentredRank3 => "centred-rank3",
            Method::CentredRidge => "centred-ridge",
            Method::Transfer => "transfer",
        }
    }

    /// Returns a one-line description for tables and help.
    pub fn description(self) -> &'static str {
        match self {
            Method::Plain => "paper: full-rank HOSVD, pseudo-inverse (eq. 7/8)",
            Method::PlainRank3 => "paper, people rank 3",
            Method::Centred => "centred per action, full rank",
            Method::CentredRank3 => "centred, people rank 3",
            Method::CentredRidge => "centred + ridge (inner LOO)",
            Method::Transfer => "centred + ridge + residual transfer (inner LOO), mean cycles",
        }
    }

    /// Parses a CLI name (`best` is [`Method::BEST`]).
    pub fn parse(name: &str) -> Result<Method, ModelError> {
        if name == "best" {
            return Ok(Method::BEST);
        }
        Method::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                ModelError::Options(format!(
                    "unknown method '{name}' (choose from best, {})",
                    Method::ALL.map(|m| m.name()).join(", ")
                ))
            })
    }

    /// Returns the options this method stands for.
    pub fn options(self) -> ModelOptions {
        let rank3 = Ranks {
            person: Some(3),
            ..Ranks::default()
        };
        let (centring, ranks, ridge, transfer, repeats) = match self {
            Method::Plain => (
                Centring::None,
                Ranks::default(),
                Ridge::None,
                Transfer::None,
                Repeats::Representative,
            ),
            Method::PlainRank3 => (
                Centring::None,
                rank3,
                Ridge::None,
                Transfer::None,
                Repeats::Representative,
            ),
            Method::Centred => (
                Centring::Mean,
                Ranks::default(),
                Ridge::None,
                Transfer::None,
                Repeats::Representative,
            ),
            Method::CentredRank3 => (
                Centring::Mean,
                rank3,
                Ridge::None,
                Transfer::None,
                Repeats::Representative,
            ),
            Method::CentredRidge => (
                Centring::Mean,
                Ranks::default(),
                Ridge::Auto,
                Transfer::None,
                Repeats::Representative,
            ),
            Method::Transfer => (
                Centring::Mean,
                Ranks::default(),
                Ridge::Auto,
                Transfer::Auto,
                Repeats::Mean,
            ),
        };
        ModelOptions {
            centring,
            ranks,
            ridge,
            transfer,
            repeats,
            person_mode: "person".into(),
            action_mode: "action".into(),
        }
    }
}
