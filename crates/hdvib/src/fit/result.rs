//! What a fit reports: the `fit.json` document (docs/outputs.md, "fit.json"). Keys are stable.

use serde::{Deserialize, Serialize};

use super::problem::{LineKind, UnresolvedLine};
use super::spec::Scale;

/// The identifiability of a parameter from the records (docs/model.md §16.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Verdict {
    /// Well determined: nearly all of it lies on the well-determined subspace, no strong
    /// correlation.
    #[serde(rename = "identified")]
    Identified,
    /// Determined only in part: on a bound, strongly correlated, or partly off the
    /// well-determined subspace.
    #[serde(rename = "weakly identified")]
    WeaklyIdentified,
    /// The records do not determine it.
    #[serde(rename = "not identifiable from these records")]
    NotIdentifiable,
}

impl Verdict {
    /// The verdict as written in `fit.json`.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Identified => "identified",
            Verdict::WeaklyIdentified => "weakly identified",
            Verdict::NotIdentifiable => "not identifiable from these records",
        }
    }
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamResult {
    /// The config key.
    pub key: String,
    /// The fitted value, the key's unit.
    pub value: f64,
    /// The start value of the first start.
    pub start: f64,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// The search's scale.
    pub scale: Scale,
    /// Standard error from the Jacobian at the optimum and the residual variance, the key's
    /// unit (first order in the scaled parameter); `null` when the records do not bound it.
    pub std_error: Option<f64>,
    /// `std_error / |value|`; `null` with it.
    pub relative_std_error: Option<f64>,
    /// The 95 % interval, `value ± 1.96 std_error` on the search's scale (multiplicative for
    /// `log`); `null` with the standard error.
    pub interval_95: Option<[f64; 2]>,
    /// Whether it sits within 1e-3 of the scaled range of a bound.
    pub on_bound: bool,
    /// The direction cosine of the parameter on the well-determined subspace (Doherty & Hunt
    /// 2009), 0 to 1.
    pub identifiability: f64,
    /// The verdict.
    pub verdict: Verdict,
    /// Why, in words: what determines it or what it moves together with.
    pub reason: String,
}

/// One line of one record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LineResult {
    /// Frequency, Hz.
    pub hz: f64,
    /// The families that name it.
    pub label: String,
    /// Value or bound.
    pub kind: LineKind,
    /// Measured level, dB re 1 unit (the channel's unit).
    pub measured_db: f64,
    /// The noise's standard deviation there, dB re 1 unit.
    pub noise_db: f64,
    /// The level matched: the measured one, or the bound.
    pub target_db: f64,
    /// Standard deviation of the matched level, dB.
    pub sigma_db: f64,
    /// The model's level at the first start, dB.
    pub start_db: f64,
    /// The fitted model's level, dB.
    pub fitted_db: f64,
    /// Weighted residual at the optimum, `(fitted − target)/σ` (for a bound only its excess).
    pub residual: f64,
}

/// One band of one record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BandResult {
    /// Lower edge, Hz.
    pub low_hz: f64,
    /// Upper edge, Hz.
    pub high_hz: f64,
    /// Measured RMS level, dB re 1 unit.
    pub measured_db: f64,
    /// The model's at the first start, dB.
    pub start_db: f64,
    /// The fitted model's, dB.
    pub fitted_db: f64,
    /// Standard deviation, dB.
    pub sigma_db: f64,
    /// Weighted residual at the optimum.
    pub residual: f64,
}

/// One record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordResult {
    /// Position in `[[records]]`.
    pub index: usize,
    /// Path as written.
    pub path: String,
    /// Channel.
    pub channel: String,
    /// Input speed used, rpm.
    pub rpm: f64,
    /// Whether it was estimated from the record.
    pub rpm_estimated: bool,
    /// Sample rate, Hz.
    pub sample_rate: f64,
    /// Samples.
    pub samples: usize,
    /// Response period, s.
    pub period_s: f64,
    /// Points per period of the forward model.
    pub points_per_period: usize,
    /// Highest line frequency considered, Hz.
    pub max_hz: f64,
    /// The lines matched.
    pub lines: Vec<LineResult>,
    /// The lines left out: the record cannot read them apart from their neighbours.
    pub unresolved: Vec<UnresolvedLine>,
    /// The bands matched.
    pub bands: Vec<BandResult>,
}

/// The end of one start of the multi-start search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartResult {
    /// Position, from 0 (0: the spec's start values; then the Latin hypercube).
    pub index: usize,
    /// Its start values, the keys' units, in the order of `params`.
    pub start: Vec<f64>,
    /// Where it ended (its best point).
    pub end: Vec<f64>,
    /// The cost `Σ r²` there.
    pub cost: f64,
    /// Residual evaluations it took.
    pub evaluations: usize,
    /// Why it stopped (the solver's termination, or `interrupted`).
    pub termination: String,
    /// Whether it ran to its end (not interrupted).
    pub completed: bool,
}

/// One point of the cost history: each evaluation at a point the solver tried.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HistoryPoint {
    /// The start.
    pub start: usize,
    /// The evaluation within the start, from 1.
    pub evaluation: usize,
    /// Cost `Σ r²` at the point tried.
    pub cost: f64,
    /// The start's best cost so far.
    pub best_cost: f64,
}

/// What a fit reports (`fit.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitResult {
    /// The parameters, in the spec's order.
    pub params: Vec<ParamResult>,
    /// The correlation matrix of the parameters (`null` where a standard error is).
    pub correlation: Vec<Vec<Option<f64>>>,
    /// The singular values of the weighted Jacobian in the scaled parameters, largest first.
    pub singular_values: Vec<f64>,
    /// The right singular vectors, one per singular value, over the parameters.
    pub singular_vectors: Vec<Vec<f64>>,
    /// The cost `Σ r²` at the optimum.
    pub cost: f64,
    /// The residual variance `cost / degrees_of_freedom` that scales the standard errors (1
    /// when there are no degrees of freedom).
    pub residual_variance: f64,
    /// Residuals that count (values, bands, bounds exceeded) less the parameters.
    pub degrees_of_freedom: i64,
    /// Residuals in all.
    pub residuals: usize,
    /// The records.
    pub records: Vec<RecordResult>,
    /// The best start.
    pub best_start: usize,
    /// Every start's end.
    pub starts: Vec<StartResult>,
    /// The cost history.
    pub history: Vec<HistoryPoint>,
    /// Evaluations of the residuals at points the solver tried (each the forward model of
    /// every record).
    pub evaluations: usize,
    /// Forward evaluations in all: steady states of one record each, for the residuals, the
    /// Jacobians and the statistics (the finite-difference steps of a search's Jacobian, a
    /// parameter and a record each, are counted at one per parameter and record).
    pub forward_evaluations: usize,
    /// Mean wall time of one forward evaluation of one record, s.
    pub forward_evaluation_s: f64,
    /// Whether the fit was interrupted (the best point so far is reported).
    pub interrupted: bool,
}
