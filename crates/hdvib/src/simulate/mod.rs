//! Running the model in time: the options of a simulation ([`SimOptions`]: the record, the
//! integrator, the initial state, the threads), the record plan ([`RecordPlan`]: settle time,
//! synchronous record length, sample grid), and the sampled [`Response`].
//!
//! ```
//! use hdvib::simulate::SimOptions;
//! use hdvib::{Channel, Model, Preset};
//! let model = Model::new(&Preset::Exp1.config()).unwrap();
//! let options = SimOptions::default().with_duration(0.01).with_settle(0.0);
//! let channels = [Channel::parse("yf.acc").unwrap()];
//! let response = model.simulate(&options, &channels, &mut |_| std::ops::ControlFlow::Continue(())).unwrap();
//! assert_eq!(response.samples(), 512);
//! ```

mod record;
mod repeat;
mod response;
mod runner;

pub use record::RecordPlan;
pub use repeat::RepeatUnit;
pub use response::{Progress, RepeatStats, Response, RunSummary, SimulationStats};

use std::ops::ControlFlow;

use crate::checks;
use crate::dof::Channel;
use crate::error::{OptionError, SimulateError};
use crate::integrate::{Abm6, Dopri5, Eabm6, Integrator, Rk4, Solver};
use crate::model::Model;
use crate::parameters::{Config, Initial, Method, Simulation};

/// How long the record is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RecordLength {
    /// Whole periods of the steady response (docs/model.md §1), at least 1: a synchronous record
    /// whose spectrum has every line on a bin.
    Periods(u32),
    /// A length in seconds, > 0.
    Duration(f64),
}

/// Guards against a run that would not end in reasonable time or memory: checked before it
/// starts ([`Model::plan`], [`Model::simulate`]), from estimates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Most integration steps a run may take, settling included (default 1e10, about half an
    /// hour on a 2-core machine of 2026; exp1's default run takes 1.4e7). RK4 takes `substeps`
    /// per sample, ABM6 and EABM6 their `substeps` or, when they are chosen per subsystem,
    /// [`ABM6_AUTO_STEPS_ESTIMATE`] and [`EABM6_AUTO_STEPS_ESTIMATE`]; Dormand-Prince is
    /// estimated at [`DOPRI5_STEPS_PER_SAMPLE`].
    pub max_steps: f64,
    /// Most bytes a record held in memory may take, `samples × channels × 8` (default 4 GiB;
    /// exp1's default record with all 27 channels takes 224 MB). [`Model::simulate_to`] streams
    /// the record to a sink instead and needs no such memory.
    pub max_memory: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_steps: 1e10,
            max_memory: 4.0 * (1u64 << 30) as f64,
        }
    }
}

/// ABM6 steps per sample that [`Limits::max_steps`] assumes when they are chosen per subsystem
/// (exp1's torsion takes 13 at 51.2 kHz, its translation 3).
pub const ABM6_AUTO_STEPS_ESTIMATE: f64 = 13.0;

/// EABM6 steps per sample that [`Limits::max_steps`] assumes when they are chosen per subsystem
/// (exp1's steady response takes 1 for each subsystem; a transient takes more, 5 and 16).
pub const EABM6_AUTO_STEPS_ESTIMATE: f64 = 2.0;

/// Dormand-Prince steps per 51.2 kHz sample on exp1 (the coupled system, rtol 1e-9: 12.2e6 steps
/// for 1.06e6 samples), the estimate [`Limits::max_steps`] uses for it.
pub const DOPRI5_STEPS_PER_SAMPLE: f64 = 12.0;

/// The options of a simulation: what to record and how to integrate. Separate from the physical
/// [`Model`]; the `[simulation]` section of a config holds them (`SimOptions::from(&config.simulation)`).
///
/// The defaults are the exp1 preset's: 51 200 Hz, 10 response periods after 0.5 s of settling,
/// EABM6 with its steps chosen per subsystem, a zero initial state, threads chosen automatically.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Output sample rate, Hz (51 200: the paper's accelerometer).
    pub sample_rate: f64,
    /// Record length (10 response periods).
    pub length: RecordLength,
    /// Time integrated and discarded before the first sample, s, rounded to the sample grid
    /// (0.5).
    pub settle: f64,
    /// The integrator and its settings (EABM6, steps chosen per subsystem; RK4 with 12 substeps
    /// is the paper's method).
    pub solver: Solver,
    /// Initial state (zero).
    pub initial: Initial,
    /// Threads for the two decoupled subsystems: 0 = two when channels of both are wanted and
    /// the machine has two cores, 1 = one thread integrating the coupled system, 2 = two (0).
    /// Results are identical to the bit either way.
    pub threads: u32,
    /// Integrate the settling and one repeat unit of the steady response (the fewest whole
    /// response periods on whole samples), check that the response is periodic to the given
    /// [`Periodicity`], and repeat the unit over the record (`None`, the default: integrate the
    /// whole record). docs/model.md §9.
    pub repeat_period: Option<Periodicity>,
    /// Pulses per revolution of the wave generator of the `tacho` channel (1).
    pub tacho_ppr: u32,
    /// Guards on the run's work and memory (not part of a config file).
    pub limits: Limits,
}

/// The check of [`SimOptions::repeat_period`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Periodicity {
    /// Largest defect accepted: for every displacement and velocity of the subsystems integrated,
    /// `|x(t0 + unit) − x(t0)| / max |x|` over the unit, in `(0, 1)` (1e-9).
    pub tolerance: f64,
}

impl Default for Periodicity {
    fn default() -> Self {
        Periodicity {
            tolerance: crate::parameters::default_periodicity_tolerance(),
        }
    }
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions::from(&Config::default().simulation)
    }
}

impl From<&Simulation> for SimOptions {
    /// The options that a config's `[simulation]` section holds (unchecked; see
    /// [`SimOptions::validate`]). `duration`, when given, overrides `periods`; the tolerances of
    /// `dopri5`, the substeps of `rk4` and the abm6_substeps / eabm6_substeps of `abm6` / `eabm6`
    /// are read for the method
    /// chosen.
    fn from(s: &Simulation) -> Self {
        SimOptions {
            sample_rate: s.sample_rate,
            length: match s.duration {
                Some(d) => RecordLength::Duration(d),
                None => RecordLength::Periods(s.periods),
            },
            settle: s.settle,
            solver: match s.method {
                Method::Rk4 => Solver::Rk4(Rk4 {
                    substeps: s.substeps,
                }),
                Method::Abm6 => Solver::Abm6(Abm6 {
                    substeps: (s.abm6_substeps > 0).then_some(s.abm6_substeps),
                }),
                Method::Eabm6 => Solver::Eabm6(Eabm6 {
                    substeps: (s.eabm6_substeps > 0).then_some(s.eabm6_substeps),
                }),
                Method::Dopri5 => Solver::Dopri5(Dopri5 {
                    rtol: s.rtol,
                    atol: s.atol,
                    ..Dopri5::default()
                }),
            },
            initial: s.initial,
            threads: s.threads,
            repeat_period: s.repeat_period.then_some(Periodicity {
                tolerance: s.periodicity_tolerance,
            }),
            tacho_ppr: s.tacho_ppr,
            limits: Limits::default(),
        }
    }
}

impl SimOptions {
    /// These options with a record of `periods` response periods.
    pub fn with_periods(mut self, periods: u32) -> Self {
        self.length = RecordLength::Periods(periods);
        self
    }

    /// These options with a record of `duration` seconds.
    pub fn with_duration(mut self, duration: f64) -> Self {
        self.length = RecordLength::Duration(duration);
        self
    }

    /// These options with `settle` seconds of settling before the first sample.
    pub fn with_settle(mut self, settle: f64) -> Self {
        self.settle = settle;
        self
    }

    /// Checks the options' own values (what does not depend on the model): the first problem
    /// found, naming the option, the value and what is valid.
    pub fn validate(&self) -> Result<(), OptionError> {
        checks::positive(self.sample_rate, "Hz").map_err(|e| e.option("sample_rate"))?;
        match self.length {
            RecordLength::Periods(0) => {
                return Err(OptionError::new(
                    "periods",
                    0,
                    "must be >= 1 (or give a duration)",
                ))
            }
            RecordLength::Periods(_) => {}
            RecordLength::Duration(d) => {
                checks::positive(d, "s").map_err(|e| e.option("duration"))?;
            }
        }
        checks::non_negative(self.settle, "s").map_err(|e| e.option("settle"))?;
        if self.tacho_ppr == 0 || self.tacho_ppr > 100_000 {
            return Err(OptionError::new(
                "tacho_ppr",
                self.tacho_ppr,
                "must lie in 1..=100000 pulses per revolution",
            ));
        }
        if self.threads > 2 {
            return Err(OptionError::new(
                "threads",
                self.threads,
                "must be 0 (two when both subsystems are wanted and two cores exist), 1 (one \
                 thread, the coupled system) or 2 (two threads)",
            ));
        }
        if let Some(p) = self.repeat_period {
            if !(p.tolerance > 0.0 && p.tolerance < 1.0) {
                return Err(OptionError::new(
                    "periodicity_tolerance",
                    crate::error::number(p.tolerance),
                    "must lie in (0, 1)",
                ));
            }
        }
        // The solver's settings alone (no mode: its stability is the plan's business).
        self.solver
            .check(0.0, self.sample_rate)
            .map_err(|e| match e {
                crate::error::IntegrationError::Setting {
                    setting,
                    value,
                    expected,
                } => OptionError {
                    option: setting,
                    value,
                    expected,
                },
                other => OptionError::new("solver", self.solver.name(), other.to_string()),
            })
    }
}

/// Receives a simulation's samples as they are computed: consecutive chunks of every recorded
/// channel, in order, from sample 0 to the last ([`Model::simulate_to`]). A writer streams them
/// to a file; [`Model::simulate`] collects them in memory.
pub trait Sink {
    /// Samples `start..start + n` of every recorded channel: `columns[j]` holds channel `j`'s,
    /// all of one length `n`. An error stops the run, which ends with
    /// [`SimulateError::Sink`] carrying it.
    fn write(&mut self, start: usize, columns: &[&[f64]]) -> Result<(), String>;

    /// Offered once, before any sample, by a run whose record repeats one unit
    /// ([`SimOptions::repeat_period`]): sample `k` of channel `j` is
    /// `unit.column(j)[k % unit.samples()]`. A sink that keeps the unit (a clone of it, or its
    /// own form: a file writer its encoded rows) returns `Ok(true)`, and is then sent
    /// [`Sink::write_repeat`] for every chunk instead of [`Sink::write`]. The default declines
    /// (`Ok(false)`): chunks arrive by `write` as in any run.
    fn keep_unit(&mut self, unit: &RepeatUnit) -> Result<bool, String> {
        let _ = unit;
        Ok(false)
    }

    /// After [`Sink::keep_unit`] returned `Ok(true)`: samples `start..start + n` of every
    /// channel are those of the kept unit from its sample `first < U` on, wrapping at its end
    /// (as often as `n` needs). The default, for a sink that keeps no unit, is an error.
    fn write_repeat(&mut self, start: usize, first: usize, n: usize) -> Result<(), String> {
        let _ = first;
        Err(format!(
            "samples {start}..{} sent as a repeat of a unit this sink did not keep (bug)",
            start + n
        ))
    }
}

/// The in-memory record of [`Model::simulate`]: channel by channel.
struct Columns {
    data: Vec<f64>,
    samples: usize,
}

impl Sink for Columns {
    fn write(&mut self, start: usize, columns: &[&[f64]]) -> Result<(), String> {
        for (j, c) in columns.iter().enumerate() {
            let at = j * self.samples + start;
            self.data[at..at + c.len()].copy_from_slice(c);
        }
        Ok(())
    }
}

/// A do-nothing progress callback: never stops the run.
pub fn no_progress(_: Progress) -> ControlFlow<()> {
    ControlFlow::Continue(())
}

impl Model {
    /// The record plan of a simulation of this model with `options`, after checking that they
    /// suit it: valid options, a record of at least two samples, and a sample rate above twice
    /// the highest excitation line ([`crate::excitation::Excitation::highest_line_hz`]).
    pub fn plan(&self, options: &SimOptions) -> Result<RecordPlan, SimulateError> {
        options.validate()?;
        let fs = options.sample_rate;
        let duration = match options.length {
            RecordLength::Duration(d) => d,
            RecordLength::Periods(p) => p as f64 * self.kinematics().response_period,
        };
        let samples = (duration * fs).round();
        // The work, estimated before anything is allocated.
        let per_sample = match options.solver {
            Solver::Rk4(m) => f64::from(m.substeps),
            Solver::Dopri5(_) => DOPRI5_STEPS_PER_SAMPLE,
            Solver::Abm6(m) => m.substeps.map_or(ABM6_AUTO_STEPS_ESTIMATE, f64::from),
            Solver::Eabm6(m) => m.substeps.map_or(EABM6_AUTO_STEPS_ESTIMATE, f64::from),
        };
        let steps = ((options.settle * fs).round() + samples) * per_sample;
        if steps.is_nan() || steps > options.limits.max_steps {
            return Err(SimulateError::Limit(format!(
                "the run would take {} integration steps ({} s of settling and record at {} Hz, {} steps \
                 per sample), more than the limit of {}; shorten it, or raise the limit (hdvib simulate \
                 --max-steps, SimOptions.limits.max_steps)",
                if steps.is_finite() {
                    format!("about {}", crate::error::approx(steps))
                } else {
                    "more than 1e308".to_string()
                },
                crate::error::approx(options.settle + duration),
                crate::error::number(fs),
                per_sample,
                crate::error::number(options.limits.max_steps),
            )));
        }
        let plan = RecordPlan::new(options, self.kinematics());
        if samples < 2.0 {
            return Err(OptionError::new(
                "sample_rate",
                fs,
                format!(
                    "gives {samples} samples in the {} s record; at least 2 are needed \
                     (sample_rate >= {} Hz)",
                    crate::error::number(duration),
                    crate::error::approx(2.0 / duration)
                ),
            )
            .into());
        }
        if let Some(profile) = self.excitation().speed_profile() {
            if let RecordLength::Periods(_) = options.length {
                return Err(OptionError::new(
                    "periods",
                    "a number of response periods",
                    "counts periods of a constant speed; with operation.speed varying, give the \
                     record's duration (simulation.duration)",
                )
                .into());
            }
            let end = options.settle + duration;
            if profile.covers() < end {
                return Err(OptionError::new(
                    "duration",
                    crate::error::number(duration),
                    format!(
                        "the speed profile (operation.speed) ends at {} s, before the record's end \
                         at {} s (settle + duration); shorten the record or lengthen the profile",
                        crate::error::number(profile.covers()),
                        crate::error::number(end)
                    ),
                )
                .into());
            }
        }
        if options.repeat_period.is_some() && !self.excitation().is_periodic() {
            return Err(OptionError::new(
                "repeat_period",
                true,
                "repeats the steady response of a periodic drive; with operation.speed varying \
                 or an operation.load_table, integrate the whole record (repeat_period = false)",
            )
            .into());
        }
        // At the nominal speed, the profile's largest (docs/model.md §1.1).
        let nyquist_needed = 2.0 * self.excitation().highest_line_hz();
        if fs <= nyquist_needed {
            return Err(OptionError::new(
                "sample_rate",
                fs,
                format!(
                    "cannot resolve the model's highest excitation line at {:.1} Hz; use more than {:.1} Hz",
                    nyquist_needed / 2.0,
                    nyquist_needed
                ),
            )
            .into());
        }
        Ok(plan)
    }

    /// Simulates the model with `options`, recording `channels` (all 27 if empty) and
    /// reporting progress to `progress` (return `ControlFlow::Break` to stop; the run then ends
    /// with [`crate::IntegrationError::Stopped`]).
    ///
    /// The translational and torsional subsystems are exactly decoupled (docs/model.md §5): each
    /// is integrated only if one of its channels is asked for; when both are, they run on two
    /// threads (or, with `threads = 1`, as one coupled system sharing the excitations). All routes
    /// give the same numbers to the bit.
    pub fn simulate(
        &self,
        options: &SimOptions,
        channels: &[Channel],
        progress: &mut dyn FnMut(Progress) -> ControlFlow<()>,
    ) -> Result<Response, SimulateError> {
        let plan = self.plan(options)?;
        let width = if channels.is_empty() {
            Channel::all().len()
        } else {
            channels.len()
        };
        let bytes = plan.samples as f64 * width as f64 * 8.0;
        if bytes > options.limits.max_memory {
            return Err(SimulateError::Limit(format!(
                "the record would take {} bytes in memory ({} samples of {width} channels), more \
                 than the limit of {}; record fewer samples or channels, stream it \
                 (Model::simulate_to, as hdvib simulate does), or raise SimOptions.limits.max_memory",
                crate::error::approx(bytes),
                plan.samples,
                crate::error::approx(options.limits.max_memory),
            )));
        }
        let mut record = Columns {
            data: vec![0.0; plan.samples * width],
            samples: plan.samples,
        };
        let (channels, stats) = self.run(options, plan, channels, &mut record, progress)?;
        Ok(Response {
            plan,
            channels,
            data: record.data,
            stats,
        })
    }

    /// As [`Model::simulate`], but the samples go to `sink` as they are computed, in chunks of
    /// 4096, instead of into memory: the memory a run needs does not grow with its length (the
    /// `max_memory` limit does not apply; `max_steps` does). Returns what was recorded, without
    /// the samples. The samples are those of [`Model::simulate`], to the bit.
    pub fn simulate_to(
        &self,
        options: &SimOptions,
        channels: &[Channel],
        sink: &mut dyn Sink,
        progress: &mut dyn FnMut(Progress) -> ControlFlow<()>,
    ) -> Result<RunSummary, SimulateError> {
        let plan = self.plan(options)?;
        let (channels, stats) = self.run(options, plan, channels, sink, progress)?;
        Ok(RunSummary {
            plan,
            channels,
            stats,
        })
    }

    /// Integrates the record of `plan`, or one unit of it that is then repeated.
    fn run(
        &self,
        options: &SimOptions,
        plan: RecordPlan,
        channels: &[Channel],
        sink: &mut dyn Sink,
        progress: &mut dyn FnMut(Progress) -> ControlFlow<()>,
    ) -> Result<(Vec<Channel>, SimulationStats), SimulateError> {
        match options.repeat_period {
            Some(periodicity) => {
                repeat::run(self, options, plan, periodicity, channels, sink, progress)
            }
            None => runner::run(self, options, plan, channels, sink, progress),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parameters::Preset;

    fn plan_error(f: impl FnOnce(&mut SimOptions)) -> String {
        let model = Model::new(&Preset::Exp1.config()).unwrap();
        let mut options = SimOptions::default();
        f(&mut options);
        model.plan(&options).unwrap_err().to_string()
    }

    #[test]
    fn sample_rate_must_resolve_the_record() {
        // Exp. 1's highest first-order line: order 10 of fn + fn + 4 fc = 551.98 Hz.
        let e = plan_error(|o| o.sample_rate = 1000.0);
        assert!(e.starts_with("sample_rate = 1000: cannot resolve"), "{e}");
        assert!(e.contains("551.98") || e.contains("552.0"), "{e}");
        let e = plan_error(|o| {
            o.length = RecordLength::Duration(1e-4);
            o.sample_rate = 2000.0;
        });
        assert!(e.contains("at least 2 are needed"), "{e}");
    }

    #[test]
    fn options_name_the_option_at_fault() {
        assert_eq!(
            plan_error(|o| o.sample_rate = 0.0),
            "sample_rate = 0: must be > 0 (Hz)"
        );
        assert_eq!(
            plan_error(|o| o.solver = Solver::Rk4(Rk4 { substeps: 0 })),
            "substeps = 0: must be >= 1"
        );
        assert_eq!(
            plan_error(|o| o.solver = Solver::Dopri5(Dopri5 {
                rtol: 2.0,
                ..Dopri5::default()
            })),
            "rtol = 2: must lie in [1e-14, 1)"
        );
        // The largest absolute tolerance is accepted, a looser one is refused.
        let dopri5 = |atol| {
            let mut o = SimOptions::from(&Preset::Exp1.config().simulation);
            o.solver = Solver::Dopri5(Dopri5 {
                atol,
                ..Dopri5::default()
            });
            o.length = RecordLength::Periods(1);
            Model::new(&Preset::Exp1.config())
                .unwrap()
                .plan(&o)
                .map(|_| ())
        };
        dopri5(crate::integrate::dopri5::MAX_ATOL).unwrap();
        for (atol, shown) in [
            (1.0000001e-12, "1.0000001e-12"),
            (1e-9, "1e-9"),
            (1e-6, "1e-6"),
        ] {
            let e = dopri5(atol).unwrap_err();
            let expected =
                format!("simulation.atol = {shown}: must lie in (0, 1e-12] (state units");
            assert!(crate::config::explain(&e).starts_with(&expected), "{e}");
        }
        assert_eq!(
            plan_error(|o| o.length = RecordLength::Periods(0)),
            "periods = 0: must be >= 1 (or give a duration)"
        );
    }
}
