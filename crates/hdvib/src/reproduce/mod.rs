//! The paper's simulations and experiments (Sec. 4.3-6, Table 5) next to hdvib's: what
//! `hdvib reproduce` reports, as data.
//!
//! [`reproduce`] runs Exp. 1-4 (simulation, spectrum, feature matching, the periodic solution
//! and the first-order theory, the housing sensor's carrier groups against the body's: Fig.
//! 21-22), the theory line spectra (Fig. 10-11), the contact stiffnesses (Fig. 12), the modal
//! analysis (Fig. 22a) and the carriers' origins, and compares them with the paper. It returns a
//! [`Reproduction`]: the [`Summary`] (plain serde data: every number of the report, what
//! `hdvib reproduce` writes as `summary.json`) and what the report's figures draw. Writing files
//! is the caller's: `hdvib-cli` writes the report.
//!
//! Progress and cancellation go through an [`Observer`]; [`Silent`] reports nothing and never
//! stops. The parts, a file each: [`summary`] (the result types), `experiments` (one experiment
//! and the decoupling check), `housing` (the housing sensor's groups), `origins` (the carriers'
//! sources), `modes` (the modal analysis), `statements` (the disagreements in words) and
//! `compare` (the paper's printed numbers against hdvib's, with tolerances).

mod compare;
mod experiments;
mod housing;
mod modes;
mod origins;
mod statements;
pub mod summary;

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use crate::analysis::Analysis;
use crate::config::KEY_DOCS;
use crate::modal::{LinearModel, Mode};
use crate::model::{stiffness_report, Model, StiffnessReport};
use crate::paper::EXPERIMENTS;
use crate::parameters::{Config, Preset};
use crate::theory::spectra::{TheoryOptions, TheorySpectra};
pub use summary::*;

/// Response periods of each experiment's record in a full run.
pub const PERIODS_FULL: u32 = 10;
/// Response periods of each experiment's record in a quick run.
pub const PERIODS_QUICK: u32 = 4;
/// Feature lines searched: carriers up to this order of fn (the simulated spectra hold visible
/// lines up to here; docs/model.md §6).
pub const ORDERS: u32 = 14;
/// Feature lines searched: this many fc sidebands on each side of a carrier.
pub const SIDEBANDS: u32 = 6;
/// Lines within this range of the largest are compared with the theory, dB.
pub const COMPARE_RANGE_DB: f64 = 60.0;

/// What to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ReproduceOptions {
    /// Shorter records: [`PERIODS_QUICK`] response periods per experiment instead of
    /// [`PERIODS_FULL`]. Default false (a full run).
    pub quick: bool,
}

impl ReproduceOptions {
    /// Response periods of each experiment's record.
    pub fn periods(&self) -> u32 {
        if self.quick {
            PERIODS_QUICK
        } else {
            PERIODS_FULL
        }
    }
}

/// Watches a [`reproduce`] run: its steps and whether to stop. Called from the worker threads
/// of the experiments too, hence `Sync`. Every method has a default that does nothing.
pub trait Observer: Sync {
    /// A step begins: `"experiments"`, `"decoupling"`, `"theory"`, `"stiffness"`, `"modes"`,
    /// `"carrier origins"`, in this order.
    fn step(&self, _name: &str) {}
    /// One of the [`steps`] is done (an experiment, or a step after the experiments).
    fn advance(&self) {}
    /// Whether to stop: asked between steps and during every simulation; `true` ends the run
    /// with [`ReproduceError::Cancelled`] (a simulation under way stops at its next progress
    /// report). Default `false`.
    fn cancelled(&self) -> bool {
        false
    }
}

/// An [`Observer`] that reports nothing and never stops.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Observer for Silent {}

/// How many times a run calls [`Observer::advance`]: once per experiment of
/// [`EXPERIMENTS`], and once for each of the five steps after them.
pub fn steps() -> u64 {
    EXPERIMENTS.len() as u64 + 5
}

/// Why [`reproduce`] did not finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReproduceError {
    /// The observer asked to stop ([`Observer::cancelled`]).
    #[error("stopped by the caller")]
    Cancelled,
    /// A step failed.
    #[error("{step} ({case}): {message}")]
    Step {
        /// The step, as [`Observer::step`] names it (or `"experiment"`, `"parameters"`).
        step: String,
        /// What it was working on: an experiment's preset, or an origin case's name.
        case: String,
        /// The error, in the terms of the config where it has them.
        message: String,
    },
}

impl ReproduceError {
    /// A [`ReproduceError::Step`] of `step` on `case` from the error `e`.
    pub(crate) fn step(step: &str, case: &str, e: &dyn std::fmt::Display) -> Self {
        ReproduceError::Step {
            step: step.to_string(),
            case: case.to_string(),
            message: e.to_string(),
        }
    }
}

/// [`ReproduceError::Cancelled`] if `observer` asks to stop.
fn check(observer: &dyn Observer) -> Result<(), ReproduceError> {
    if observer.cancelled() {
        Err(ReproduceError::Cancelled)
    } else {
        Ok(())
    }
}

/// Lines (Hz, amplitude in m/s²) of one band, simulated and predicted.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BandLines {
    /// The simulated record's lines.
    pub simulated: Vec<(f64, f64)>,
    /// The paper's F1 lines times the averaged model's FRF (first order).
    pub f1_frf: Vec<(f64, f64)>,
    /// The exact periodic solution's lines (harmonic balance).
    pub exact: Vec<(f64, f64)>,
}

/// What the figures of one experiment draw (not in the [`Summary`]).
#[derive(Debug, Clone)]
pub struct ExperimentFigures {
    /// The spectrum of the simulated `yf.acc`, its peaks and their match to the feature lines
    /// (carriers up to [`ORDERS`], [`SIDEBANDS`] sidebands, two mesh harmonics).
    pub analysis: Analysis,
    /// Fig. 17's band around n = 4 (from 6.5 fc below C+(4) to 6.5 fc above C0(4)); `None` when
    /// the feature lines lack either carrier.
    pub n4: Option<BandLines>,
}

/// What the modal figures draw: exp1's time-averaged model, its modes, and its FRF.
#[derive(Debug, Clone)]
pub struct ModalFigures {
    /// The time-averaged model of exp1.
    pub linear: LinearModel,
    /// Its modes.
    pub modes: Vec<Mode>,
    /// The FRF's frequencies, Hz: 0 to 12 kHz in steps of 1 Hz.
    pub frf_hz: Vec<f64>,
    /// |H| of yf acceleration per unit force at yf at those frequencies, (m/s²)/N.
    pub frf: Vec<f64>,
}

/// The result of [`reproduce`]: the summary, and what the report's figures draw.
#[derive(Debug, Clone)]
pub struct Reproduction {
    /// Every number of the report.
    pub summary: Summary,
    /// Exp1's model (its sensor without ADC, `sensor.adc_bits = 0`), which the theory, the
    /// stiffnesses and the modes are of.
    pub exp1: Model,
    /// Per experiment, in the order of [`Summary::experiments`].
    pub experiments: Vec<ExperimentFigures>,
    /// Exp1's theory line spectra (Fig. 10-11), with the default [`TheoryOptions`].
    pub theory: TheorySpectra,
    /// Exp1's contact stiffnesses (Fig. 12).
    pub stiffness: StiffnessReport,
    /// Exp1's modal analysis (Fig. 22a).
    pub modal: ModalFigures,
}

/// Runs the paper's experiments and analyses with hdvib and compares them with the paper (the
/// module docs list what). The experiments run two at a time (each simulation and harmonic
/// balance is single-threaded); a full run takes some 10-20 s, a quick one some 3 s.
///
/// ```no_run
/// use hdvib::reproduce::{reproduce, ReproduceOptions, Silent};
/// let r = reproduce(&ReproduceOptions { quick: true }, &Silent).unwrap();
/// assert_eq!(r.summary.experiments.len(), 4);
/// ```
pub fn reproduce(
    options: &ReproduceOptions,
    observer: &dyn Observer,
) -> Result<Reproduction, ReproduceError> {
    let start = Instant::now();
    let periods = options.periods();

    // Each experiment's model, built once; exp1's serves the theory, stiffness and modes too.
    // Its sensor has no ADC (`sensor.adc_bits = 0`, which changes no other channel): the
    // housing section measures groups that lie under a 24-bit ADC's floor, and marks them.
    let models = EXPERIMENTS
        .iter()
        .map(|e| {
            let mut config = e.preset.config();
            config.sensor.adc_bits = 0;
            Model::new(&config).map_err(|err| ReproduceError::step("model", e.preset.name(), &err))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let exp1 = EXPERIMENTS
        .iter()
        .position(|e| e.preset == Preset::Exp1)
        .map(|i| &models[i])
        .ok_or_else(|| {
            ReproduceError::step("model", "exp1", &"the paper's experiments hold no exp1")
        })?;

    // The experiments, two at a time.
    observer.step("experiments");
    let next = AtomicUsize::new(0);
    type Slot = Option<Result<(ExperimentResult, ExperimentFigures), ReproduceError>>;
    let results: Mutex<Vec<Slot>> = Mutex::new((0..EXPERIMENTS.len()).map(|_| None).collect());
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, 2);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= EXPERIMENTS.len() {
                    break;
                }
                let r = experiments::experiment(&EXPERIMENTS[i], &models[i], periods, observer);
                observer.advance();
                if let Ok(mut slots) = results.lock() {
                    slots[i] = Some(r);
                }
            });
        }
    });
    check(observer)?;
    let mut experiments = Vec::new();
    let mut figures = Vec::new();
    let slots = results
        .into_inner()
        .map_err(|_| ReproduceError::step("experiments", "all", &"an experiment thread failed"))?;
    for (e, r) in EXPERIMENTS.iter().zip(slots) {
        let r = r.ok_or_else(|| {
            ReproduceError::step("experiment", e.preset.name(), &"it was not run")
        })?;
        let (result, figure) = r?;
        experiments.push(result);
        figures.push(figure);
    }

    check(observer)?;
    observer.step("decoupling");
    let decoupling = experiments::decoupling_check(exp1, observer)?;
    observer.advance();
    check(observer)?;
    observer.step("theory");
    let theory = exp1
        .theory(&TheoryOptions::default())
        .map_err(|e| ReproduceError::step("theory", "exp1", &e))?;
    observer.advance();
    check(observer)?;
    observer.step("stiffness");
    let stiffness = stiffness_report(exp1.config())
        .map_err(|e| ReproduceError::step("stiffness", "exp1", &e))?;
    observer.advance();
    check(observer)?;
    observer.step("modes");
    let (modes, modal) = modes::modal_summary(exp1)?;
    observer.advance();
    check(observer)?;
    observer.step("carrier origins");
    let carrier_origins = origins::carrier_origins(exp1, observer)?;
    observer.advance();

    let mut summary = Summary {
        // The crate version, as `VERSION` at the crate root holds it.
        hdvib_version: env!("CARGO_PKG_VERSION").to_string(),
        mode: if options.quick { "quick" } else { "full" }.to_string(),
        wall_time_s: 0.0,
        parameters: parameter_rows(exp1.resolved())?,
        disagreements: Vec::new(),
        experiments,
        decoupling,
        modes,
        roller_orders: statements::roller_orders(exp1),
        carrier_origins,
        paper_comparisons: Vec::new(),
        not_compared: compare::not_compared(),
    };
    summary.disagreements = statements::disagreements(&summary, exp1);
    summary.paper_comparisons = compare::paper_comparisons(&summary);
    summary.wall_time_s = start.elapsed().as_secs_f64();
    Ok(Reproduction {
        summary,
        exp1: exp1.clone(),
        experiments: figures,
        theory,
        stiffness,
        modal,
    })
}

/// Every leaf key of the (resolved) config with its value and source.
fn parameter_rows(config: &Config) -> Result<Vec<ParameterRow>, ReproduceError> {
    let value = toml::Value::try_from(config)
        .map_err(|e| ReproduceError::step("parameters", "exp1", &e))?;
    let mut rows = Vec::new();
    for d in KEY_DOCS {
        let mut v = &value;
        let mut found = true;
        for part in d.key.split('.') {
            match v.get(part) {
                Some(x) => v = x,
                None => {
                    found = false;
                    break;
                }
            }
        }
        if !found || v.is_table() {
            continue;
        }
        // The run sets `sensor.adc_bits = 0` itself (see `reproduce`): no ADC, a choice of the
        // report, not an assumed value of the paper's rig.
        let no_adc = d.key == "sensor.adc_bits" && v.as_integer() == Some(0);
        let source = if no_adc {
            "no ADC: set by hdvib reproduce so that every housing group can be measured (the \
             default, 24 bits, is assumed)"
        } else {
            d.source
        };
        rows.push(ParameterRow {
            key: d.key.to_string(),
            meaning: d.meaning.to_string(),
            value: v.to_string(),
            unit: d.unit.to_string(),
            source: source.to_string(),
            assumed: !no_adc && d.source.to_lowercase().contains("assumed"),
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicUsize, Ordering};

    use super::*;

    /// Counts the steps and advances; asks to stop once `stop_after` advances are done.
    struct Counting {
        steps: AtomicUsize,
        advances: AtomicUsize,
        stop_after: usize,
    }

    impl Observer for Counting {
        fn step(&self, _name: &str) {
            self.steps.fetch_add(1, Ordering::SeqCst);
        }
        fn advance(&self) {
            self.advances.fetch_add(1, Ordering::SeqCst);
        }
        fn cancelled(&self) -> bool {
            self.advances.load(Ordering::SeqCst) >= self.stop_after
        }
    }

    #[test]
    fn a_cancelled_run_stops_at_once() {
        let observer = Counting {
            steps: AtomicUsize::new(0),
            advances: AtomicUsize::new(0),
            stop_after: 0,
        };
        let r = reproduce(&ReproduceOptions { quick: true }, &observer);
        assert_eq!(r.err(), Some(ReproduceError::Cancelled));
        // The experiments began (each simulation stopped at its first report), nothing after.
        assert_eq!(observer.steps.load(Ordering::SeqCst), 1);
        assert_eq!(observer.advances.load(Ordering::SeqCst) as u64, steps() - 5);
    }

    #[test]
    fn options_choose_the_record_length() {
        assert_eq!(ReproduceOptions::default().periods(), PERIODS_FULL);
        assert_eq!(ReproduceOptions { quick: true }.periods(), PERIODS_QUICK);
    }
}
