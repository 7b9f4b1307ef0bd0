//! The integration of one simulation: which subsystems, on which threads, with which initial
//! state, the taps that copy the state into the recorded channels, and the chunks of samples
//! handed to the [`Sink`] as they are computed.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};

use super::{Progress, RecordPlan, SimOptions, SimulationStats, Sink};
use crate::dof::{Channel, Dof, Quantity};
use crate::dynamics::{Coupled, Torsional, Translational};
use crate::error::{IntegrationError, OptionError, SimulateError};
use crate::excitation::Excitation;
use crate::integrate::{
    integrate_split, jacobian_at, sample_stepper, Eabm6, IntegrationStats, Integrator, Observer,
    OdeSystem, Solver, ABM6_STABILITY_LIMIT, ABM6_TRANSIENT_LIMIT,
};
use crate::modal::AveragedSystem;
use crate::model::Model;
use crate::parameters::Initial;

/// Instants over a revolution and over a response period at which ABM6's step is checked
/// against the frozen system's fastest mode.
const FROZEN_INSTANTS: usize = 64;

/// Time constants of its slowest free mode after which a settled record is taken as the
/// steady response (e^−20 = 2e-9 of the initial transient left), for ABM6's steps.
const SETTLED_TIME_CONSTANTS: f64 = 20.0;

/// Samples in a chunk handed on at once, and between two progress reports.
pub(super) const CHUNK: usize = 4096;

/// Where each recorded column's value comes from in a subsystem's `(y, ẏ)`.
struct Tap {
    column: usize,
    from_derivative: bool,
    index: usize,
}

/// The taps of `channels` on a system whose displacement and velocity of `dof` sit at the state
/// indices `index(dof)` (or that does not hold it: `None`); the kinematic channels have none.
fn taps(channels: &[Channel], index: impl Fn(Dof) -> Option<(usize, usize)>) -> Vec<Tap> {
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
                // Functions of time, recorded by `Kinematic`.
                Quantity::Angle | Quantity::Speed | Quantity::Tacho => return None,
                // Computed from the translational state by `SensorTap`.
                Quantity::Sensor => return None,
            })
        })
        .collect()
}

/// State indices of a DoF in a `[q, q̇]` subsystem of DoFs `dofs`.
fn subsystem_index(dofs: &'static [Dof]) -> impl Fn(Dof) -> Option<(usize, usize)> + Copy {
    move |dof| {
        dofs.iter()
            .position(|&d| d == dof)
            .map(|j| (j, dofs.len() + j))
    }
}

/// The channel `sensor.acc` among a runner's columns: the translational state's indices, and
/// the measurement chain it is fed through (docs/model.md §14).
struct SensorTap {
    column: usize,
    disp: [usize; 6],
    vel: [usize; 6],
    chain: crate::sensor::MeasurementChain,
    stream: crate::sensor::SensorStream,
    /// Samples fed to the chain before the first recorded one.
    preroll: usize,
}

impl SensorTap {
    /// The tap of `sensor.acc` if `channels` hold it and the system (of state indices `index`)
    /// holds the translational DoFs; `preroll` samples come before the record.
    fn of(
        channels: &[Channel],
        model: &Model,
        sample_rate: f64,
        preroll: u64,
        index: impl Fn(Dof) -> Option<(usize, usize)>,
    ) -> Option<SensorTap> {
        let column = channels.iter().position(Channel::is_sensor)?;
        let mut disp = [0; 6];
        let mut vel = [0; 6];
        for (j, d) in Dof::TRANSLATIONAL.into_iter().enumerate() {
            (disp[j], vel[j]) = index(d)?;
        }
        let chain = model.measurement().clone();
        Some(SensorTap {
            column,
            disp,
            vel,
            stream: chain.stream(sample_rate),
            chain,
            preroll: preroll as usize,
        })
    }

    /// The digitised acceleration at state `y`.
    fn value<const N: usize>(&mut self, y: &[f64; N]) -> f64 {
        let q = self.disp.map(|i| y[i]);
        let v = self.vel.map(|i| y[i]);
        self.stream.push(self.chain.support_force(&q, &v))
    }

    fn stats(&self) -> crate::sensor::SensorStats {
        let adc = self.chain.adc();
        crate::sensor::SensorStats {
            preroll_samples: self.preroll as u64,
            clipped_samples: self.stream.clipped(),
            clipped_fraction: self.stream.clipped_fraction(),
            acceleration_per_count: adc.acceleration_per_count(),
            volts_per_count: adc.volts_per_count(),
        }
    }
}

/// A chunk of consecutive samples of some channels: `columns[j]` holds samples
/// `start..start + len` of the runner's channel `j`.
struct Chunk {
    start: usize,
    columns: Vec<Vec<f64>>,
}

/// What a runner does with each full chunk; `Break` stops the integration.
type Emit<'a> = dyn FnMut(&Chunk) -> ControlFlow<()> + 'a;

/// The observer of one integration: copies the taps into chunks, hands each full chunk to
/// `emit`, and reports progress (which may stop the run) at every chunk and while settling.
struct Recorder<'r, 'p, 'e> {
    taps: Vec<Tap>,
    samples: usize,
    chunk: Chunk,
    progress: &'r mut &'p mut dyn FnMut(Progress) -> ControlFlow<()>,
    emit: &'r mut Emit<'e>,
    /// The kinematic channels (column, quantity), computed from the sample's time.
    kinematic: Kinematic<'r>,
    /// The channel `sensor.acc`, if recorded here.
    sensor: Option<SensorTap>,
}

/// The wave generator's channels `w.angle`, `w.speed`, `tacho` among a runner's columns.
struct Kinematic<'a> {
    columns: Vec<(usize, Quantity)>,
    excitation: &'a Excitation,
    tacho_ppr: u32,
}

impl<'a> Kinematic<'a> {
    fn of(channels: &[Channel], excitation: &'a Excitation, tacho_ppr: u32) -> Self {
        Kinematic {
            columns: channels
                .iter()
                .enumerate()
                .filter(|(_, c)| c.is_kinematic())
                .map(|(j, c)| (j, c.quantity))
                .collect(),
            excitation,
            tacho_ppr,
        }
    }

    /// The value of `quantity` at time `t`.
    fn value(&self, quantity: Quantity, t: f64) -> f64 {
        match quantity {
            Quantity::Speed => {
                self.excitation.input_angular_speed(t) * 60.0 / std::f64::consts::TAU
            }
            Quantity::Tacho => {
                let pulses =
                    self.excitation.input_angle(t) * self.tacho_ppr as f64 / std::f64::consts::TAU;
                if pulses - pulses.floor() < 0.5 {
                    1.0
                } else {
                    0.0
                }
            }
            _ => self.excitation.input_angle(t),
        }
    }
}

impl<const N: usize> Observer<N> for Recorder<'_, '_, '_> {
    fn sample(&mut self, k: usize, t: f64, y: &[f64; N], dydt: &[f64; N]) -> ControlFlow<()> {
        let mut k = k;
        let mut sensor_value = None;
        if let Some(s) = &mut self.sensor {
            if k == s.preroll {
                // The clipped count is of the recorded samples.
                s.stream.reset_clipped();
            }
            let v = s.value(y);
            if k < s.preroll {
                return ControlFlow::Continue(());
            }
            k -= s.preroll;
            sensor_value = Some((s.column, v));
        }
        if k.is_multiple_of(CHUNK) {
            (self.progress)(Progress {
                done: k as u64,
                total: self.samples as u64,
            })?;
            self.chunk.start = k;
            for c in &mut self.chunk.columns {
                c.clear();
            }
        }
        for tap in &self.taps {
            self.chunk.columns[tap.column].push(if tap.from_derivative {
                dydt[tap.index]
            } else {
                y[tap.index]
            });
        }
        for &(column, quantity) in &self.kinematic.columns {
            let v = self.kinematic.value(quantity, t);
            self.chunk.columns[column].push(v);
        }
        if let Some((column, v)) = sensor_value {
            self.chunk.columns[column].push(v);
        }
        if (k + 1).is_multiple_of(CHUNK) || k + 1 == self.samples {
            return (self.emit)(&self.chunk);
        }
        ControlFlow::Continue(())
    }

    fn settling(&mut self, _t: f64) -> ControlFlow<()> {
        (self.progress)(Progress {
            done: 0,
            total: self.samples as u64,
        })
    }
}

/// What the integration of a system of `N` states starts from ([`Runner::prepare`]).
struct Prepared<const N: usize> {
    /// The method, with what it leaves to the system chosen.
    solver: Solver,
    /// The initial state.
    y0: [f64; N],
    /// The state matrix of the averaged system in the system's state order: the linear part
    /// an exponential integrator takes exactly.
    linear: [[f64; N]; N],
}

/// One integration of one (sub)system into some of the recorded channels.
struct Runner<'a> {
    model: &'a Model,
    options: &'a SimOptions,
    plan: RecordPlan,
    /// The channels this runner records.
    channels: Vec<Channel>,
    progress: &'a mut dyn FnMut(Progress) -> ControlFlow<()>,
    stats: SimulationStats,
}

impl<'a> Runner<'a> {
    /// Samples before the record that `sensor.acc`'s chain runs through (0 without it).
    fn preroll(&self) -> u64 {
        if !self.channels.iter().any(Channel::is_sensor) {
            return 0;
        }
        self.model
            .measurement()
            .preroll(self.plan.sample_rate, self.plan.first_sample)
    }

    /// The sample grid: the record's, from the pre-roll of `sensor.acc` on.
    fn grid(&self) -> crate::integrate::SampleGrid {
        let mut grid = self.plan.grid();
        let preroll = self.preroll();
        grid.first -= preroll;
        grid.samples += preroll as usize;
        grid
    }

    /// The recorder of this runner's channels through `taps` (of a system whose DoFs sit at
    /// `index`), handing chunks to `emit`.
    fn recorder<'r, 'e>(
        &'r mut self,
        taps: Vec<Tap>,
        index: impl Fn(Dof) -> Option<(usize, usize)>,
        emit: &'r mut Emit<'e>,
    ) -> Recorder<'r, 'a, 'e> {
        let samples = self.plan.samples;
        let sensor = SensorTap::of(
            &self.channels,
            self.model,
            self.plan.sample_rate,
            self.preroll(),
            index,
        );
        Recorder {
            sensor,
            taps,
            samples,
            chunk: Chunk {
                start: 0,
                columns: vec![Vec::with_capacity(CHUNK.min(samples)); self.channels.len()],
            },
            kinematic: Kinematic::of(
                &self.channels,
                self.model.excitation(),
                self.options.tacho_ppr,
            ),
            progress: &mut self.progress,
            emit,
        }
    }

    /// What the integration of `system` (whose DoFs sit at `index`) starts from: its solver,
    /// with what the method leaves to the system chosen and checked against its fastest mode,
    /// its initial state and its averaged linear part. Records the natural frequencies.
    fn prepare<S: OdeSystem<N>, const N: usize>(
        &mut self,
        system: &S,
        index: impl Fn(Dof) -> Option<(usize, usize)>,
        subsystem: &'static str,
    ) -> Result<Prepared<N>, SimulateError> {
        let layout: Vec<(usize, usize)> = Dof::ALL.into_iter().filter_map(&index).collect();
        let averaged = AveragedSystem::of_layout(
            system,
            self.plan.response_period,
            self.model.averaging_points(),
            &layout,
        );
        let omegas =
            averaged
                .natural_angular_frequencies()
                .ok_or_else(|| SimulateError::Model {
                    subsystem,
                    reason: "a parameter is too large or not finite, or the eigenvalue iteration \
                         does not converge"
                        .to_string(),
                })?;
        let mut omega_max = omegas.last().copied().unwrap_or(0.0);
        self.stats
            .natural_frequencies_hz
            .extend(omegas.iter().map(|w| w / std::f64::consts::TAU));
        let mut solver = self.options.solver;
        // The instants at which a fixed-step method's stability is checked on the system frozen
        // there: over a revolution of the wave and over a response period.
        let period = self.plan.response_period;
        let revolution = 1.0 / self.model.kinematics().input_hz;
        let instants = (0..FROZEN_INSTANTS)
            .map(|i| revolution * i as f64 / FROZEN_INSTANTS as f64)
            .chain((0..FROZEN_INSTANTS).map(|i| period * i as f64 / FROZEN_INSTANTS as f64));
        let linear = averaged.state_matrix_in(&layout);
        if matches!(solver, Solver::Abm6(_) | Solver::Eabm6(_)) {
            let instants: Vec<f64> = instants.collect();
            // ABM6's stability margin is narrow, and EABM6 in a transient follows the fastest
            // mode: of the system frozen over a revolution of the wave and over a response
            // period, not of the average.
            let frozen = AveragedSystem::frozen_max_angular_frequency(
                system,
                instants.iter().copied(),
                &layout,
            )
            .ok_or_else(|| SimulateError::Model {
                subsystem,
                reason: "its stiffness at an instant is not finite, or the eigenvalue \
                         iteration does not converge"
                    .to_string(),
            })?;
            omega_max = omega_max.max(frozen);
            // The steady response (a periodic drive and a settling of at least 20 time
            // constants of the slowest free mode) is smooth; else the free vibration is in the
            // record, and the steps are chosen for its accuracy.
            let decay = averaged.slowest_decay_rate().unwrap_or(0.0);
            let steady = self.model.excitation().is_periodic()
                && self.plan.t0 * decay >= SETTLED_TIME_CONSTANTS;
            let fs = self.plan.sample_rate;
            solver = match solver {
                Solver::Abm6(m) => Solver::Abm6(m.within(
                    omega_max,
                    fs,
                    if steady {
                        ABM6_STABILITY_LIMIT
                    } else {
                        ABM6_TRANSIENT_LIMIT
                    },
                )),
                Solver::Eabm6(m) => {
                    // The varying part of the stiffness is explicit: no growth on the system
                    // frozen at each instant.
                    let fewest = if steady {
                        1
                    } else {
                        Eabm6::steps_for_transients(omega_max, fs)
                    };
                    let jacobians: Vec<(f64, [[f64; N]; N])> = instants
                        .iter()
                        .map(|&t| (t, jacobian_at(system, t)))
                        .collect();
                    Solver::Eabm6(
                        m.stable_from(fewest, &linear, &jacobians, fs)
                            .map_err(|error| SimulateError::Integration { subsystem, error })?,
                    )
                }
                other => other,
            };
        }
        solver
            .check(omega_max, self.plan.sample_rate)
            .map_err(|error| SimulateError::Integration { subsystem, error })?;
        let mut y0 = [0.0; N];
        if self.options.initial == Initial::Static {
            let q = averaged.static_displacement().ok_or_else(|| {
                OptionError::new(
                    "initial",
                    "\"static\"",
                    "the averaged stiffness is singular; use \"zero\"",
                )
            })?;
            for (&(disp, _), value) in layout.iter().zip(q.iter()) {
                y0[disp] = *value;
            }
        }
        Ok(Prepared { solver, y0, linear })
    }

    /// Integrates `system`, handing each chunk of its channels to `emit`.
    fn run<S: OdeSystem<N>, const N: usize>(
        &mut self,
        system: &S,
        index: impl Fn(Dof) -> Option<(usize, usize)> + Copy,
        subsystem: &'static str,
        emit: &mut Emit<'_>,
    ) -> Result<IntegrationStats, SimulateError> {
        let Prepared { solver, y0, linear } = self.prepare(system, index, subsystem)?;
        let failed = |error| SimulateError::Integration { subsystem, error };
        let grid = self.grid();
        let mut observer = self.recorder(taps(&self.channels, index), index, emit);
        let result = match solver {
            Solver::Eabm6(m) => m.integrate_about(system, &linear, y0, grid, &mut observer),
            other => other.integrate(system, y0, grid, &mut observer),
        };
        let sensor = observer.sensor.as_ref().map(|s| s.stats());
        let mut stats = result.map_err(failed)?;
        self.stats.sensor = sensor.or(self.stats.sensor);
        stats.steps_per_sample = chosen_steps(solver);
        Ok(stats)
    }

    /// Integrates translation and torsion in lock-step on this thread, each with the fixed
    /// steps chosen for it (the same numbers as on two threads, to the bit), handing each chunk
    /// of the channels to `emit`.
    fn run_split(
        &mut self,
        emit: &mut Emit<'_>,
    ) -> Result<(IntegrationStats, IntegrationStats), SimulateError> {
        let drive = self.model.drive();
        let (trans, tors) = (Translational(drive), Torsional(drive));
        let t = self.prepare(
            &trans,
            subsystem_index(&Dof::TRANSLATIONAL),
            "translational",
        )?;
        let r = self.prepare(&tors, subsystem_index(&Dof::TORSIONAL), "torsional")?;
        let fs = self.plan.sample_rate;
        let failed = |subsystem| move |error| SimulateError::Integration { subsystem, error };
        let mut first = sample_stepper(t.solver, &trans, &t.linear, t.y0, fs)
            .map_err(failed("translational"))?;
        let mut second =
            sample_stepper(r.solver, &tors, &r.linear, r.y0, fs).map_err(failed("torsional"))?;
        let grid = self.grid();
        let index = |d| Some(Coupled::state_index(d));
        let mut observer = self.recorder(taps(&self.channels, index), index, emit);
        let result = integrate_split::<_, _, 12, 6, 18>(
            (first.as_mut(), &trans),
            (second.as_mut(), &tors),
            grid,
            &mut observer,
        );
        let sensor = observer.sensor.as_ref().map(|s| s.stats());
        let (mut st, mut sr) = result.map_err(failed("coupled"))?;
        self.stats.sensor = sensor;
        st.steps_per_sample = chosen_steps(t.solver);
        sr.steps_per_sample = chosen_steps(r.solver);
        Ok((st, sr))
    }
}

/// The fixed steps per sample of a method that chooses them per subsystem (ABM6, EABM6).
fn chosen_steps(solver: Solver) -> Option<u32> {
    match solver {
        Solver::Abm6(m) => m.substeps,
        Solver::Eabm6(m) => m.substeps,
        _ => None,
    }
}

/// Which subsystems `channels` need integrated: `(translation, torsion)`. The kinematic
/// channels need no integration: they go with translation (integrated alone when they are all
/// that is asked for). Both when the drive's meshing zones differ (`coupled`).
pub(super) fn subsystems(channels: &[Channel], coupled: bool) -> (bool, bool) {
    if coupled {
        return (true, true);
    }
    let torsion = channels
        .iter()
        .any(|c| !c.is_translational() && !c.is_kinematic());
    (
        channels.iter().any(Channel::is_translational) || !torsion,
        torsion,
    )
}

/// Integrates `model` over `plan`, handing the samples of `channels` (all 27 if empty) to `sink`
/// in chunks; returns the channels and the work done.
pub(super) fn run(
    model: &Model,
    options: &SimOptions,
    plan: RecordPlan,
    channels: &[Channel],
    sink: &mut dyn Sink,
    progress: &mut dyn FnMut(Progress) -> ControlFlow<()>,
) -> Result<(Vec<Channel>, SimulationStats), SimulateError> {
    let channels = if channels.is_empty() {
        Channel::all()
    } else {
        channels.to_vec()
    };
    let drive = model.drive();
    // Unequal meshing zones couple translation and torsion: only the coupled system is exact.
    let coupled = drive.is_coupled();
    let (need_translation, need_torsion) = subsystems(&channels, coupled);
    let total = plan.samples as u64;
    let parallel = match options.threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()) >= 2,
        n => n >= 2,
    };
    let mut runner = Runner {
        model,
        options,
        plan,
        channels: channels.clone(),
        progress,
        stats: SimulationStats::default(),
    };
    // A failure of the sink stops the integration; it is reported as itself.
    let mut sink_error = None;
    let mut to_sink = |chunk: &Chunk| {
        let columns: Vec<&[f64]> = chunk.columns.iter().map(Vec::as_slice).collect();
        match sink.write(chunk.start, &columns) {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                sink_error = Some(e);
                ControlFlow::Break(())
            }
        }
    };
    let result = match (need_translation, need_torsion) {
        (true, true) if parallel && !coupled => run_both_in_parallel(&mut runner, &mut to_sink)
            .map(|s| {
                runner.stats.translational = Some(s.0);
                runner.stats.torsional = Some(s.1);
            }),
        (true, true)
            if !coupled && matches!(options.solver, Solver::Abm6(_) | Solver::Eabm6(_)) =>
        {
            runner.run_split(&mut to_sink).map(|(t, r)| {
                runner.stats.translational = Some(t);
                runner.stats.torsional = Some(r);
            })
        }
        (true, true) => runner
            .run(
                &Coupled(drive),
                |d| Some(Coupled::state_index(d)),
                "coupled",
                &mut to_sink,
            )
            .map(|s| {
                runner.stats.translational = Some(s);
                runner.stats.torsional = Some(s);
            }),
        (true, false) => runner
            .run(
                &Translational(drive),
                subsystem_index(&Dof::TRANSLATIONAL),
                "translational",
                &mut to_sink,
            )
            .map(|s| runner.stats.translational = Some(s)),
        (false, _) => runner
            .run(
                &Torsional(drive),
                subsystem_index(&Dof::TORSIONAL),
                "torsional",
                &mut to_sink,
            )
            .map(|s| runner.stats.torsional = Some(s)),
    };
    if let Some(e) = sink_error {
        return Err(SimulateError::Sink(e));
    }
    result?;
    let _ = (runner.progress)(Progress { done: total, total });
    let mut stats = runner.stats;
    stats.natural_frequencies_hz.sort_by(f64::total_cmp);
    Ok((channels, stats))
}

/// Integrates translation on this thread (reporting progress and handing the merged chunks to
/// `emit`) and torsion on a second one, whose chunks come over a bounded channel. Gives the same
/// numbers as the coupled system (RK4 acts componentwise; a test checks it to the bit).
fn run_both_in_parallel(
    runner: &mut Runner<'_>,
    emit: &mut Emit<'_>,
) -> Result<(IntegrationStats, IntegrationStats), SimulateError> {
    let (model, options, plan) = (runner.model, runner.options, runner.plan);
    let all = runner.channels.clone();
    let (trans_channels, tors_channels): (Vec<Channel>, Vec<Channel>) = all
        .iter()
        .partition(|c| c.is_translational() || c.is_kinematic());
    // Where each runner's columns go in the channel order.
    let (trans_at, tors_at): (Vec<usize>, Vec<usize>) =
        (0..all.len()).partition(|&j| all[j].is_translational() || all[j].is_kinematic());
    let drive = model.drive();
    let stop = AtomicBool::new(false);
    let (sender, receiver): (SyncSender<Chunk>, Receiver<Chunk>) = sync_channel(2);
    let mut trans = Runner {
        model,
        options,
        plan,
        channels: trans_channels,
        progress: &mut *runner.progress,
        stats: SimulationStats::default(),
    };
    let (trans_stats, tors) = std::thread::scope(|scope| {
        let stop = &stop;
        let handle = scope.spawn(move || {
            let mut until_stopped = |_: Progress| {
                if stop.load(Ordering::Relaxed) {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            };
            let mut torsion = Runner {
                model,
                options,
                plan,
                channels: tors_channels,
                progress: &mut until_stopped,
                stats: SimulationStats::default(),
            };
            let mut send = |chunk: &Chunk| {
                let copy = Chunk {
                    start: chunk.start,
                    columns: chunk.columns.clone(),
                };
                match sender.send(copy) {
                    Ok(()) => ControlFlow::Continue(()),
                    // The receiver is gone: the translation stopped.
                    Err(_) => ControlFlow::Break(()),
                }
            };
            let s = torsion.run(
                &Torsional(drive),
                subsystem_index(&Dof::TORSIONAL),
                "torsional",
                &mut send,
            );
            s.map(|s| (s, torsion.stats.natural_frequencies_hz))
        });
        let mut merged = Chunk {
            start: 0,
            columns: vec![Vec::new(); all.len()],
        };
        let mut torsion_gone = false;
        let mut merge = |chunk: &Chunk| {
            let Ok(other) = receiver.recv() else {
                // The torsion stopped early: its error is reported after the join.
                torsion_gone = true;
                return ControlFlow::Break(());
            };
            debug_assert_eq!(other.start, chunk.start);
            merged.start = chunk.start;
            for (column, &j) in chunk.columns.iter().zip(&trans_at) {
                merged.columns[j].clone_from(column);
            }
            for (column, j) in other.columns.into_iter().zip(&tors_at) {
                merged.columns[*j] = column;
            }
            emit(&merged)
        };
        let s = trans.run(
            &Translational(drive),
            subsystem_index(&Dof::TRANSLATIONAL),
            "translational",
            &mut merge,
        );
        if s.is_err() {
            stop.store(true, Ordering::Relaxed);
        }
        // Unblock a torsion waiting to send, then wait for it.
        drop(receiver);
        let tors = handle
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        let s = match s {
            // The translation stopped only because the torsion did: the torsion's error counts.
            Err(SimulateError::Integration {
                error: IntegrationError::Stopped { .. },
                ..
            }) if torsion_gone && tors.is_err() => Ok(IntegrationStats::default()),
            other => other,
        };
        (s, tors)
    });
    let trans_stats = trans_stats?;
    let (tors_stats, frequencies) = tors?;
    runner.stats.sensor = trans.stats.sensor;
    runner.stats.natural_frequencies_hz = trans.stats.natural_frequencies_hz;
    runner.stats.natural_frequencies_hz.extend(frequencies);
    Ok((trans_stats, tors_stats))
}
