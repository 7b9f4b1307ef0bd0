//! The integration of one simulation: which subsystems, on which threads, with which initial
//! state, and the taps that copy the state into the recorded columns.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};

use super::{Progress, RecordPlan, Response, SimOptions, SimulationStats};
use crate::dof::{Channel, Dof, Quantity};
use crate::dynamics::{Coupled, Torsional, Translational};
use crate::error::{OptionError, SimulateError};
use crate::integrate::{IntegrationStats, Integrator, OdeSystem};
use crate::modal::AveragedSystem;
use crate::model::Model;
use crate::parameters::Initial;

/// Samples between two progress reports.
const PROGRESS_EVERY: usize = 4096;

/// Where each output column's value comes from in a subsystem's `(y, ẏ)`.
struct Tap {
    column: usize,
    from_derivative: bool,
    index: usize,
}

/// The taps of `channels` on a system whose displacement and velocity of `dof` sit at the state
/// indices `index(dof)` (or that does not hold it: `None`).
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
            })
        })
        .collect()
}

/// State indices of a DoF in a `[q, q̇]` subsystem of DoFs `dofs`.
fn subsystem_index(dofs: &'static [Dof]) -> impl Fn(Dof) -> Option<(usize, usize)> {
    move |dof| {
        dofs.iter()
            .position(|&d| d == dof)
            .map(|j| (j, dofs.len() + j))
    }
}

/// One integration of one (sub)system into some of the recorded columns.
struct Runner<'a> {
    model: &'a Model,
    options: &'a SimOptions,
    plan: RecordPlan,
    /// The columns this runner fills, with their channels.
    columns: Vec<(Channel, &'a mut [f64])>,
    progress: &'a mut dyn FnMut(Progress) -> ControlFlow<()>,
    done: u64,
    total: u64,
    stats: SimulationStats,
}

impl Runner<'_> {
    fn run<S: OdeSystem<N>, const N: usize>(
        &mut self,
        system: &S,
        index: impl Fn(Dof) -> Option<(usize, usize)>,
        subsystem: &'static str,
    ) -> Result<IntegrationStats, SimulateError> {
        let layout: Vec<(usize, usize)> = Dof::ALL.into_iter().filter_map(&index).collect();
        let averaged = AveragedSystem::of_layout(
            system,
            self.plan.response_period,
            self.model.averaging_points(),
            &layout,
        );
        let omegas = averaged.natural_angular_frequencies();
        let omega_max = omegas.last().copied().unwrap_or(0.0);
        self.stats
            .natural_frequencies_hz
            .extend(omegas.iter().map(|w| w / std::f64::consts::TAU));
        let solver = self.options.solver;
        let failed = |error| SimulateError::Integration { subsystem, error };
        solver
            .check(omega_max, self.plan.sample_rate)
            .map_err(failed)?;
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
        let channels: Vec<Channel> = self.columns.iter().map(|(c, _)| *c).collect();
        let taps = taps(&channels, index);
        let columns = &mut self.columns;
        let progress = &mut self.progress;
        let (base, total) = (self.done, self.total);
        let mut observer = |k: usize, _t: f64, y: &[f64; N], dydt: &[f64; N]| {
            for tap in &taps {
                columns[tap.column].1[k] = if tap.from_derivative {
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
        let stats = solver
            .integrate(system, y0, self.plan.grid(), &mut observer)
            .map_err(failed)?;
        self.done += self.plan.samples as u64;
        Ok(stats)
    }
}

/// Integrates `model` over `plan` into the columns of `channels` (all 27 if empty).
pub(super) fn run(
    model: &Model,
    options: &SimOptions,
    plan: RecordPlan,
    channels: &[Channel],
    progress: &mut dyn FnMut(Progress) -> ControlFlow<()>,
) -> Result<Response, SimulateError> {
    let channels = if channels.is_empty() {
        Channel::all()
    } else {
        channels.to_vec()
    };
    let drive = model.drive();
    let need_translation = channels.iter().any(Channel::is_translational);
    let need_torsion = channels.iter().any(|c| !c.is_translational());
    let total = plan.samples as u64;
    let mut data = vec![0.0; plan.samples * channels.len()];
    let columns: Vec<(Channel, &mut [f64])> = channels
        .iter()
        .copied()
        .zip(data.chunks_mut(plan.samples.max(1)))
        .collect();
    let parallel = match options.threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()) >= 2,
        n => n >= 2,
    };
    let mut runner = Runner {
        model,
        options,
        plan,
        columns,
        progress,
        done: 0,
        total,
        stats: SimulationStats::default(),
    };
    match (need_translation, need_torsion) {
        (true, true) if parallel => {
            let (trans, tors) = run_both_in_parallel(runner)?;
            runner = trans.0;
            runner.stats.translational = Some(trans.1);
            runner.stats.torsional = Some(tors.0);
            runner.stats.natural_frequencies_hz.extend(tors.1);
        }
        (true, true) => {
            let s = runner.run(
                &Coupled(drive),
                |d| Some(Coupled::state_index(d)),
                "coupled",
            )?;
            runner.stats.translational = Some(s);
            runner.stats.torsional = Some(s);
        }
        (true, false) => {
            let s = runner.run(
                &Translational(drive),
                subsystem_index(&Dof::TRANSLATIONAL),
                "translational",
            )?;
            runner.stats.translational = Some(s);
        }
        (false, _) => {
            let s = runner.run(
                &Torsional(drive),
                subsystem_index(&Dof::TORSIONAL),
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
        channels,
        data,
        stats,
    })
}

/// What a parallel run gives back: the translation runner (which holds the caller's progress)
/// with its stats, and the torsional stats with the torsional natural frequencies.
type ParallelResult<'a> = ((Runner<'a>, IntegrationStats), (IntegrationStats, Vec<f64>));

/// Integrates translation on this thread (reporting progress) and torsion on a second one, each
/// into its own columns. Gives the same numbers as the coupled system (RK4 acts componentwise; a
/// test checks it to the bit).
fn run_both_in_parallel(runner: Runner<'_>) -> Result<ParallelResult<'_>, SimulateError> {
    let Runner {
        model,
        options,
        plan,
        columns,
        progress,
        done,
        total,
        stats,
    } = runner;
    let (trans_columns, tors_columns): (Vec<_>, Vec<_>) =
        columns.into_iter().partition(|(c, _)| c.is_translational());
    let drive = model.drive();
    let stop = AtomicBool::new(false);
    let mut trans = Runner {
        model,
        options,
        plan,
        columns: trans_columns,
        progress,
        done,
        total,
        stats,
    };
    let (trans_stats, tors) = std::thread::scope(|scope| {
        let handle = scope.spawn(|| {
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
                columns: tors_columns,
                progress: &mut until_stopped,
                done: 0,
                total,
                stats: SimulationStats::default(),
            };
            let s = torsion.run(
                &Torsional(drive),
                subsystem_index(&Dof::TORSIONAL),
                "torsional",
            );
            s.map(|s| (s, torsion.stats.natural_frequencies_hz))
        });
        let s = trans.run(
            &Translational(drive),
            subsystem_index(&Dof::TRANSLATIONAL),
            "translational",
        );
        if s.is_err() {
            stop.store(true, Ordering::Relaxed);
        }
        let tors = handle
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (s, tors)
    });
    let trans_stats = trans_stats?;
    let tors = tors?;
    Ok(((trans, trans_stats), tors))
}
