//! Running the model: the record plan (settle time, synchronous record length, sample grid), the
//! output channels, the choice of integrator and the initial state, and the sampled [`Response`].

use std::ops::ControlFlow;

use serde::{Deserialize, Serialize};

use crate::dynamics::{
    Coupled, DriveModel, Torsional, Translational, DOF_NAMES, TORSIONAL_DOFS, TRANSLATIONAL_DOFS,
};

use crate::error::{ConfigError, SimulateError};
use crate::integrate::{dopri5, rk4, IntegrationStats, OdeSystem, SampleGrid};
use crate::modal::{averaging_points, AveragedSystem};
use crate::parameters::{Config, Initial, Method};

/// RK4 is stable for an undamped mode while `ω h < 2√2 ≈ 2.83`; the check keeps a margin for the
/// time variation of the stiffnesses about their means.
pub const RK4_STABILITY_LIMIT: f64 = 2.6;

/// What a channel measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Displacement (m) or angle (rad).
    Displacement,
    /// Velocity (m/s) or angular rate (rad/s).
    Velocity,
    /// Acceleration (m/s²) or angular acceleration (rad/s²), from the equations of motion.
    Acceleration,
}

impl Quantity {
    const ALL: [Quantity; 3] = [
        Quantity::Displacement,
        Quantity::Velocity,
        Quantity::Acceleration,
    ];

    /// Suffix in channel names: `disp`, `vel`, `acc`.
    pub fn suffix(self) -> &'static str {
        match self {
            Quantity::Displacement => "disp",
            Quantity::Velocity => "vel",
            Quantity::Acceleration => "acc",
        }
    }
}

/// One output channel: a quantity of one of the nine DoFs, named like `yf.acc`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Channel {
    /// Index of the DoF in [`DOF_NAMES`] order (`xw yw tw xf yf tf xc yc tc`).
    pub dof: usize,
    /// What is measured.
    pub quantity: Quantity,
}

/// A channel's description as written in a run manifest.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ChannelInfo {
    /// Name, e.g. `yf.acc`.
    pub name: String,
    /// `displacement`, `velocity` or `acceleration`.
    pub quantity: Quantity,
    /// SI unit, e.g. `m/s^2` or `rad`.
    pub unit: String,
}

impl Channel {
    /// All 27 channels: for each DoF in order, displacement, velocity, acceleration.
    pub fn all() -> Vec<Channel> {
        (0..9)
            .flat_map(|dof| Quantity::ALL.map(|quantity| Channel { dof, quantity }))
            .collect()
    }

    /// True for x and y DoFs.
    pub fn is_translational(&self) -> bool {
        TRANSLATIONAL_DOFS.contains(&self.dof)
    }

    /// The channel's name, e.g. `yf.acc`.
    pub fn name(&self) -> String {
        format!("{}.{}", DOF_NAMES[self.dof], self.quantity.suffix())
    }

    /// The channel's SI unit.
    pub fn unit(&self) -> &'static str {
        match (self.is_translational(), self.quantity) {
            (true, Quantity::Displacement) => "m",
            (true, Quantity::Velocity) => "m/s",
            (true, Quantity::Acceleration) => "m/s^2",
            (false, Quantity::Displacement) => "rad",
            (false, Quantity::Velocity) => "rad/s",
            (false, Quantity::Acceleration) => "rad/s^2",
        }
    }

    /// The manifest description.
    pub fn info(&self) -> ChannelInfo {
        ChannelInfo {
            name: self.name(),
            quantity: self.quantity,
            unit: self.unit().to_string(),
        }
    }

    /// Parses a name like `yf.acc`; the error says what names are valid.
    pub fn parse(name: &str) -> Result<Channel, String> {
        let valid = || {
            format!(
                "valid channels are DOF.QUANTITY with DOF one of {} and QUANTITY one of disp, vel, acc (e.g. yf.acc)",
                DOF_NAMES.join(", ")
            )
        };
        let (dof, q) = name
            .trim()
            .split_once('.')
            .ok_or_else(|| format!("unknown channel {name:?}: {}", valid()))?;
        let dof = DOF_NAMES.iter().position(|d| *d == dof);
        let quantity = Quantity::ALL.into_iter().find(|x| x.suffix() == q);
        match (dof, quantity) {
            (Some(dof), Some(quantity)) => Ok(Channel { dof, quantity }),
            _ => Err(format!("unknown channel {name:?}: {}", valid())),
        }
    }

    /// Parses a comma-separated list of names; duplicates are an error.
    pub fn parse_list(list: &str) -> Result<Vec<Channel>, String> {
        let mut out: Vec<Channel> = Vec::new();
        for name in list.split(',').filter(|s| !s.trim().is_empty()) {
            let c = Channel::parse(name)?;
            if out.contains(&c) {
                return Err(format!("channel {:?} is listed twice", c.name()));
            }
            out.push(c);
        }
        if out.is_empty() {
            return Err("no channel given: list names like yf.acc,xf.disp".to_string());
        }
        Ok(out)
    }
}

/// When and how often the response is sampled.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RecordPlan {
    /// Sample rate, Hz.
    pub sample_rate: f64,
    /// Index of the first sample on the grid `k / sample_rate` (the settle time, rounded).
    pub first_sample: u64,
    /// Number of samples.
    pub samples: usize,
    /// Time of the first sample, s.
    pub t0: f64,
    /// Record length `samples / sample_rate`, s.
    pub duration: f64,
    /// Period of the steady response, s (MODEL.md §1).
    pub response_period: f64,
    /// True when the record holds a whole number of response periods on whole samples: its
    /// spectrum then has every line exactly on a bin.
    pub synchronous: bool,
}

impl RecordPlan {
    /// The plan of a (valid) config.
    pub fn of(config: &Config) -> Self {
        let s = &config.simulation;
        let fs = s.sample_rate;
        let first_sample = (s.settle * fs).round() as u64;
        let wanted = config.record_duration();
        let exact = wanted * fs;
        let samples = exact.round().max(1.0) as usize;
        let period = config.kinematics().response_period;
        let periods = samples as f64 / fs / period;
        let synchronous = (exact - exact.round()).abs() < 1e-6
            && (periods - periods.round()).abs() < 1e-9 * periods.max(1.0);
        RecordPlan {
            sample_rate: fs,
            first_sample,
            samples,
            t0: first_sample as f64 / fs,
            duration: samples as f64 / fs,
            response_period: period,
            synchronous,
        }
    }

    fn grid(&self) -> SampleGrid {
        SampleGrid {
            sample_rate: self.sample_rate,
            first: self.first_sample,
            samples: self.samples,
        }
    }
}

/// Work done by a simulation.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SimulationStats {
    /// Translational subsystem, if it was integrated (the same counts as `torsional` when both
    /// were integrated together as the coupled system).
    pub translational: Option<IntegrationStats>,
    /// Torsional subsystem, if it was integrated.
    pub torsional: Option<IntegrationStats>,
    /// Natural frequencies of the time-averaged subsystems that were integrated, Hz, ascending.
    pub natural_frequencies_hz: Vec<f64>,
}

/// A sampled response.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// When it was sampled.
    pub plan: RecordPlan,
    /// The channels, in column order.
    pub channels: Vec<Channel>,
    /// Samples, row-major: `data[k * channels.len() + j]` is channel `j` at `t0 + k / sample_rate`.
    pub data: Vec<f64>,
    /// Work done.
    pub stats: SimulationStats,
    /// The config as simulated ([`crate::contact::resolve`]): the derived mesh values and the
    /// fitted roller series in place of what the sources replace.
    pub resolved: Config,
}

impl Response {
    /// Number of samples.
    pub fn samples(&self) -> usize {
        self.plan.samples
    }

    /// The samples of channel `name`, or `None` if it was not recorded.
    pub fn channel(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.channels.iter().position(|c| c.name() == name)?;
        let n = self.channels.len();
        Some(self.data.iter().skip(j).step_by(n).copied().collect())
    }
}

/// Where each output column's value comes from in a subsystem's `(y, ẏ)`.
struct Tap {
    column: usize,
    from_derivative: bool,
    index: usize,
}

/// The taps of `channels` on a system whose displacement and velocity of DoF `dof` sit at the
/// state indices `index(dof)` (or that does not hold it: `None`).
fn taps(channels: &[Channel], index: impl Fn(usize) -> Option<(usize, usize)>) -> Vec<Tap> {
    channels
        .iter()
        .enumerate()
        .filter_map(|(column, c)| {
            let (disp, vel) = index(c.dof)?;
            Some(match c.quantity {
                Quantity::Displacement => Tap {
                    column,
                    from_derivative: false,
                    index: disp,
                },
                Quantity::Velocity => Tap {
                    column,
                    from_derivative: false,
                    index: vel,
                },
                Quantity::Acceleration => Tap {
                    column,
                    from_derivative: true,
                    index: vel,
                },
            })
        })
        .collect()
}

/// State indices of a DoF in a `[q, q̇]` subsystem of DoFs `dofs`.
fn subsystem_index(dofs: &'static [usize]) -> impl Fn(usize) -> Option<(usize, usize)> {
    move |dof| {
        dofs.iter()
            .position(|&d| d == dof)
            .map(|j| (j, dofs.len() + j))
    }
}

/// Progress of a simulation, passed to the caller's callback.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Output samples done (of the subsystem that reports progress when two run in parallel).
    pub done: u64,
    /// Output samples to do.
    pub total: u64,
}

const PROGRESS_EVERY: usize = 4096;

struct Runner<'a> {
    config: &'a Config,
    plan: RecordPlan,
    channels: &'a [Channel],
    data: Vec<f64>,
    progress: &'a mut dyn FnMut(Progress) -> ControlFlow<()>,
    done: u64,
    total: u64,
    stats: SimulationStats,
}

impl Runner<'_> {
    fn run<S: OdeSystem<N>, const N: usize>(
        &mut self,
        system: &S,
        index: impl Fn(usize) -> Option<(usize, usize)>,
        step_key: &str,
    ) -> Result<IntegrationStats, SimulateError> {
        let s = &self.config.simulation;
        let layout: Vec<(usize, usize)> = (0..9).filter_map(&index).collect();
        let averaged = AveragedSystem::of_layout(
            system,
            self.plan.response_period,
            averaging_points(self.config),
            &layout,
        );
        let omegas = averaged.natural_angular_frequencies();
        let omega_max = omegas.last().copied().unwrap_or(0.0);
        self.stats
            .natural_frequencies_hz
            .extend(omegas.iter().map(|w| w / std::f64::consts::TAU));
        if s.method == Method::Rk4 {
            let h = 1.0 / (s.sample_rate * s.substeps as f64);
            if omega_max * h > RK4_STABILITY_LIMIT {
                let needed = (omega_max / (RK4_STABILITY_LIMIT * s.sample_rate)).ceil();
                return Err(ConfigError::invalid(
                    "simulation.substeps",
                    s.substeps,
                    format!(
                        "RK4 with step {h:.3e} s is unstable for the {step_key} mode at {:.0} Hz \
                         (omega h = {:.2} > {RK4_STABILITY_LIMIT}); use substeps >= {needed}",
                        omega_max / std::f64::consts::TAU,
                        omega_max * h
                    ),
                )
                .into());
            }
        }
        let mut y0 = [0.0; N];
        if s.initial == Initial::Static {
            let q = averaged.static_displacement().ok_or_else(|| {
                ConfigError::invalid(
                    "simulation.initial",
                    "\"static\"",
                    "the averaged stiffness is singular; use \"zero\"",
                )
            })?;
            for (&(disp, _), value) in layout.iter().zip(q.iter()) {
                y0[disp] = *value;
            }
        }
        let taps = taps(self.channels, index);
        let width = self.channels.len();
        let data = &mut self.data;
        let progress = &mut self.progress;
        let (base, total) = (self.done, self.total);
        let mut observer = |k: usize, _t: f64, y: &[f64; N], dydt: &[f64; N]| {
            let row = &mut data[k * width..(k + 1) * width];
            for tap in &taps {
                row[tap.column] = if tap.from_derivative {
                    dydt[tap.index]
                } else {
                    y[tap.index]
                };
            }
            if k % PROGRESS_EVERY == 0 {
                return progress(Progress {
                    done: base + k as u64,
                    total,
                });
            }
            ControlFlow::Continue(())
        };
        let grid = self.plan.grid();
        let stats = match s.method {
            Method::Rk4 => rk4::integrate(system, y0, grid, s.substeps, &mut observer)?,
            Method::Dopri5 => {
                let options = dopri5::Options {
                    rtol: s.rtol,
                    atol: s.atol,
                    ..Default::default()
                };
                dopri5::integrate(system, y0, grid, options, &mut observer)?
            }
        };
        self.done += self.plan.samples as u64;
        Ok(stats)
    }
}

/// Integrates translation on this thread (reporting progress) and torsion on a second one, then
/// merges the torsional columns into `runner`'s data. Gives the same numbers as the coupled
/// system (RK4 acts componentwise; a test checks it to the bit).
fn run_both_in_parallel(
    runner: &mut Runner<'_>,
    model: &DriveModel,
) -> Result<(IntegrationStats, IntegrationStats), SimulateError> {
    use std::sync::atomic::{AtomicBool, Ordering};
    let columns: Vec<usize> = (0..runner.channels.len())
        .filter(|&j| !runner.channels[j].is_translational())
        .collect();
    let torsion_channels: Vec<Channel> = columns.iter().map(|&j| runner.channels[j]).collect();
    let (config, plan, total) = (runner.config, runner.plan, runner.total);
    let stop = AtomicBool::new(false);
    let (trans, tors) = std::thread::scope(|scope| {
        let handle = scope.spawn(|| {
            let mut until_stopped = |_: Progress| {
                if stop.load(Ordering::Relaxed) {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            };
            let mut torsion = Runner {
                config,
                plan,
                channels: &torsion_channels,
                data: vec![0.0; plan.samples * torsion_channels.len()],
                progress: &mut until_stopped,
                done: 0,
                total,
                stats: SimulationStats::default(),
            };
            let s = torsion.run(
                &Torsional(model),
                subsystem_index(&TORSIONAL_DOFS),
                "torsional",
            );
            s.map(|s| (s, torsion.data, torsion.stats.natural_frequencies_hz))
        });
        let trans = runner.run(
            &Translational(model),
            subsystem_index(&TRANSLATIONAL_DOFS),
            "translational",
        );
        if trans.is_err() {
            stop.store(true, Ordering::Relaxed);
        }
        let tors = handle
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (trans, tors)
    });
    let trans = trans?;
    let (tors, data, frequencies) = tors?;
    let (width, k) = (runner.channels.len(), columns.len());
    for (row, values) in runner
        .data
        .chunks_exact_mut(width)
        .zip(data.chunks_exact(k))
    {
        for (&j, v) in columns.iter().zip(values) {
            row[j] = *v;
        }
    }
    runner.stats.natural_frequencies_hz.extend(frequencies);
    Ok((trans, tors))
}

/// Simulates `config`, recording `channels` (all 27 if empty) and reporting progress to
/// `progress` (return `ControlFlow::Break` to stop).
///
/// The translational and torsional subsystems are exactly decoupled (MODEL.md §5): each is
/// integrated only if one of its channels is asked for; when both are, they run on two threads
/// (or, with `simulation.threads = 1`, as one coupled system sharing the excitations). All
/// routes give the same numbers to the bit.
pub fn simulate(
    config: &Config,
    channels: &[Channel],
    progress: &mut dyn FnMut(Progress) -> ControlFlow<()>,
) -> Result<Response, SimulateError> {
    let resolved = crate::validate::for_dynamics(config)?;
    let config = &resolved;
    let all;
    let channels = if channels.is_empty() {
        all = Channel::all();
        &all[..]
    } else {
        channels
    };
    let model = DriveModel::new(config);
    let plan = RecordPlan::of(config);
    let need_translation = channels.iter().any(Channel::is_translational);
    let need_torsion = channels.iter().any(|c| !c.is_translational());
    let total = plan.samples as u64;
    let mut runner = Runner {
        config,
        plan,
        channels,
        data: vec![0.0; plan.samples * channels.len()],
        progress,
        done: 0,
        total,
        stats: SimulationStats::default(),
    };
    let parallel = match config.simulation.threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()) >= 2,
        n => n >= 2,
    };
    match (need_translation, need_torsion) {
        (true, true) if parallel => {
            let (trans, tors) = run_both_in_parallel(&mut runner, &model)?;
            runner.stats.translational = Some(trans);
            runner.stats.torsional = Some(tors);
        }
        (true, true) => {
            let s = runner.run(
                &Coupled(&model),
                |d| Some(Coupled::state_index(d)),
                "highest",
            )?;
            runner.stats.translational = Some(s);
            runner.stats.torsional = Some(s);
        }
        (true, false) => {
            let s = runner.run(
                &Translational(&model),
                subsystem_index(&TRANSLATIONAL_DOFS),
                "translational",
            )?;
            runner.stats.translational = Some(s);
        }
        (false, _) => {
            let s = runner.run(
                &Torsional(&model),
                subsystem_index(&TORSIONAL_DOFS),
                "torsional",
            )?;
            runner.stats.torsional = Some(s);
        }
    }
    let _ = (runner.progress)(Progress { done: total, total });
    let mut stats = runner.stats;
    stats.natural_frequencies_hz.sort_by(f64::total_cmp);
    Ok(Response {
        plan,
        channels: channels.to_vec(),
        data: runner.data,
        stats,
        resolved: resolved.clone(),
    })
}
