//! [`SimOptions::repeat_period`]: integrate one repeat unit of the settled response and repeat it
//! over the record (docs/model.md §9).
//!
//! The constant-speed model is linear with coefficients and loads periodic in the response period
//! `T = p/fn` (docs/model.md §1), so once its free response has decayed its state repeats after
//! every `T`. On the sample grid `k/fs` the record repeats after `M` samples when `M = m·T·fs` is
//! a whole number; the unit is the smallest such `m` (1 for exp1-exp4: `T·fs = 103 424`). The
//! settling and `M + 1` samples are integrated; the last sample, one unit after the first, gives
//! the periodicity defect of every recorded channel, `|x(t0 + mT) − x(t0)| / max |x|`. It bounds
//! what repeating changes against integrating the whole record (the free response left at `t0`,
//! which integration would keep decaying), and a defect above the tolerance refuses the run
//! rather than repeat a transient.

use std::ops::ControlFlow;
use std::sync::Arc;

use super::runner::{self, CHUNK};
use super::{
    Columns, Periodicity, Progress, RecordPlan, RepeatStats, SimOptions, SimulationStats, Sink,
};
use crate::dof::{Channel, Quantity};
use crate::error::{OptionError, SimulateError};
use crate::model::Model;

/// The repeat unit of a periodic record, as [`Sink::keep_unit`] is offered it: every recorded
/// channel's samples over one unit, shared (cloning it copies no samples).
#[derive(Debug, Clone)]
pub struct RepeatUnit {
    /// Channel `j`'s samples at `j * stride ..`, the unit's the first `samples` of them.
    data: Arc<Vec<f64>>,
    stride: usize,
    samples: usize,
    channels: usize,
}

impl RepeatUnit {
    /// A unit of the given columns (channel `j`'s samples in `columns[j]`, all of one length),
    /// copied.
    pub fn from_columns(columns: &[&[f64]]) -> Self {
        let samples = columns.first().map_or(0, |c| c.len());
        let data: Vec<f64> = columns
            .iter()
            .flat_map(|c| c[..samples.min(c.len())].iter().copied())
            .collect();
        RepeatUnit {
            channels: data.len().checked_div(samples).unwrap_or(0),
            data: Arc::new(data),
            stride: samples,
            samples,
        }
    }

    /// Samples in the unit.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Channels in the unit, in the order of the run's columns.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Channel `j`'s samples over the unit (`j < channels()`).
    pub fn column(&self, j: usize) -> &[f64] {
        &self.data[j * self.stride..j * self.stride + self.samples]
    }

    /// Every channel's samples, as [`Sink::write`] would be sent them.
    pub fn columns(&self) -> Vec<&[f64]> {
        (0..self.channels).map(|j| self.column(j)).collect()
    }
}

/// How close to a whole number of samples `m·T·fs` must be for `m` periods to make a unit.
const WHOLE_SAMPLES: f64 = 1e-9;

/// The repeat unit of `plan`: `(samples, periods)`, the fewest whole periods on whole samples,
/// searched up to the record's length (`None` if no unit fits in it).
pub(super) fn unit(plan: &RecordPlan) -> Option<(usize, u32)> {
    let per_period = plan.response_period * plan.sample_rate;
    let most = (plan.samples as f64 / per_period)
        .ceil()
        .min(u32::MAX as f64) as u32;
    (1..=most.max(1)).find_map(|m| {
        let exact = m as f64 * per_period;
        let whole = exact.round();
        ((exact - whole).abs() < WHOLE_SAMPLES * exact.max(1.0) && whole >= 1.0)
            .then_some((whole as usize, m))
    })
}

/// Integrates the settling and one unit (and a sample) into memory, checks the periodicity, and
/// hands the record to `sink` in chunks, each sample `k` being the unit's sample `k mod M`.
pub(super) fn run(
    model: &Model,
    options: &SimOptions,
    plan: RecordPlan,
    periodicity: Periodicity,
    channels: &[Channel],
    sink: &mut dyn Sink,
    progress: &mut dyn FnMut(Progress) -> ControlFlow<()>,
) -> Result<(Vec<Channel>, SimulationStats), SimulateError> {
    let Some((unit_samples, unit_periods)) = unit(&plan) else {
        return Err(OptionError::new(
            "repeat_period",
            true,
            format!(
                "needs a whole number of samples in some whole number of response periods \
                 within the record, but one period is {} samples at {} Hz; integrate the whole \
                 record (repeat_period = false), or choose a sample rate that makes it whole",
                crate::error::number(plan.response_period * plan.sample_rate),
                crate::error::number(plan.sample_rate),
            ),
        )
        .into());
    };
    let integrated = unit_samples + 1;
    if integrated >= plan.samples {
        // The record is no longer than a unit: nothing to repeat.
        return runner::run(model, options, plan, channels, sink, progress);
    }
    let wanted = if channels.is_empty() {
        Channel::all()
    } else {
        channels.to_vec()
    };
    // The state of every subsystem integrated: the displacements and velocities decide the
    // response after the unit, and their defect is the check (an acceleration adds the rounding
    // noise of the excitation's phases, which it weighs by ω², to any transient).
    if wanted.iter().any(|c| c.quantity == Quantity::Angle) {
        return Err(OptionError::new(
            "repeat_period",
            true,
            "cannot repeat w.angle, which grows without repeating; record w.speed or tacho, or \
             integrate the whole record (repeat_period = false)",
        )
        .into());
    }
    if wanted.iter().any(Channel::is_sensor) {
        return Err(OptionError::new(
            "repeat_period",
            true,
            "cannot repeat sensor.acc, whose housing filter and noise run over the whole record; \
             integrate the whole record (repeat_period = false)",
        )
        .into());
    }
    let (translation, torsion) = runner::subsystems(&wanted, model.drive().is_coupled());
    let state: Vec<Channel> = Channel::all()
        .into_iter()
        .filter(|c| c.quantity != Quantity::Acceleration)
        .filter(|c| {
            if c.is_translational() {
                translation
            } else {
                torsion
            }
        })
        .collect();
    let mut recorded = wanted.clone();
    recorded.extend(state.iter().filter(|c| !wanted.contains(c)));
    let width = recorded.len();
    let bytes = integrated as f64 * width as f64 * 8.0;
    if bytes > options.limits.max_memory {
        return Err(SimulateError::Limit(format!(
            "the repeat unit would take {} bytes in memory ({integrated} samples of {width} \
             channels), more than the limit of {}; record fewer channels, integrate the whole \
             record (repeat_period = false), or raise SimOptions.limits.max_memory",
            crate::error::approx(bytes),
            crate::error::approx(options.limits.max_memory),
        )));
    }
    let mut unit = Columns {
        data: vec![0.0; integrated * width],
        samples: integrated,
    };
    let unit_plan = RecordPlan {
        samples: integrated,
        duration: integrated as f64 / plan.sample_rate,
        synchronous: false,
        ..plan
    };
    let total = plan.samples as u64;
    // The integration's progress, on the scale of the whole record.
    let mut integrating = |p: Progress| {
        progress(Progress {
            done: p.done,
            total,
        })
    };
    let (_, mut stats) = runner::run(
        model,
        options,
        unit_plan,
        &recorded,
        &mut unit,
        &mut integrating,
    )?;

    let data = Arc::new(std::mem::take(&mut unit.data));
    let column = |j: usize| &data[j * integrated..(j + 1) * integrated];
    let (mut worst, mut worst_channel) = (0.0f64, state[0]);
    for c in &state {
        let j = recorded.iter().position(|r| r == c).unwrap_or(0);
        let x = column(j);
        let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let change = (x[unit_samples] - x[0]).abs();
        let defect = if change == 0.0 { 0.0 } else { change / peak };
        // NaN (a non-finite sample) counts as the worst.
        if defect.is_nan() || defect > worst {
            worst = defect;
            worst_channel = *c;
        }
    }
    if worst.is_nan() || worst > periodicity.tolerance {
        return Err(SimulateError::NotPeriodic {
            channel: worst_channel.name(),
            defect: worst,
            tolerance: periodicity.tolerance,
            settle: plan.t0,
            unit_s: unit_samples as f64 / plan.sample_rate,
        });
    }
    stats.repeated = Some(RepeatStats {
        unit_samples,
        unit_periods,
        integrated_samples: integrated,
        periodicity_defect: worst,
        worst_channel: worst_channel.name(),
    });
    let channels = wanted;
    let kept = sink
        .keep_unit(&RepeatUnit {
            data: Arc::clone(&data),
            stride: integrated,
            samples: unit_samples,
            channels: channels.len(),
        })
        .map_err(SimulateError::Sink)?;

    let mut buffers = vec![Vec::with_capacity(CHUNK); channels.len()];
    for start in (0..plan.samples).step_by(CHUNK) {
        let n = CHUNK.min(plan.samples - start);
        let stopped = start >= integrated
            && progress(Progress {
                done: start as u64,
                total,
            })
            .is_break();
        if stopped {
            return Err(SimulateError::Integration {
                subsystem: "repeated",
                error: crate::error::IntegrationError::Stopped {
                    time: plan.t0 + start as f64 / plan.sample_rate,
                },
            });
        }
        let first = start % unit_samples;
        if kept {
            sink.write_repeat(start, first, n)
                .map_err(SimulateError::Sink)?;
            continue;
        }
        if first + n <= unit_samples {
            // Within one repeat of the unit: handed on from it, without a copy.
            let views: Vec<&[f64]> = (0..channels.len())
                .map(|j| &column(j)[first..first + n])
                .collect();
            sink.write(start, &views).map_err(SimulateError::Sink)?;
            continue;
        }
        for (j, b) in buffers.iter_mut().enumerate() {
            let x = &column(j)[..unit_samples];
            b.clear();
            let mut k = first;
            while b.len() < n {
                let take = (n - b.len()).min(unit_samples - k);
                b.extend_from_slice(&x[k..k + take]);
                k = 0;
            }
        }
        let views: Vec<&[f64]> = buffers.iter().map(Vec::as_slice).collect();
        sink.write(start, &views).map_err(SimulateError::Sink)?;
    }
    let _ = progress(Progress { done: total, total });
    Ok((channels, stats))
}
