//! The sampled response of a simulation.

use serde::{Deserialize, Serialize};

use super::RecordPlan;
use crate::dof::Channel;
use crate::integrate::IntegrationStats;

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
    /// With [`crate::simulate::SimOptions::repeat_period`]: the unit that was integrated and
    /// repeated (absent when the whole record was integrated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub repeated: Option<RepeatStats>,
    /// With the channel `sensor.acc`: what its measurement chain did (docs/model.md §14).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor: Option<crate::sensor::SensorStats>,
}

/// What [`crate::simulate::SimOptions::repeat_period`] integrated and repeated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RepeatStats {
    /// Samples in the repeat unit.
    pub unit_samples: usize,
    /// Response periods in the repeat unit.
    pub unit_periods: u32,
    /// Samples integrated after the settling (the unit and one more, for the periodicity check).
    pub integrated_samples: usize,
    /// The largest periodicity defect of a displacement or velocity of the subsystems
    /// integrated, `|x(t0 + unit) − x(t0)| / max |x|` over the unit.
    pub periodicity_defect: f64,
    /// The channel with that defect.
    pub worst_channel: String,
}

/// Progress of a simulation, passed to the caller's callback.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Output samples done (of the subsystem that reports progress when two run in parallel).
    pub done: u64,
    /// Output samples to do.
    pub total: u64,
}

/// What a simulation recorded, without its samples ([`crate::Model::simulate_to`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// When it was sampled.
    pub plan: RecordPlan,
    /// The channels, in column order.
    pub channels: Vec<Channel>,
    /// Work done.
    pub stats: SimulationStats,
}

/// A sampled response: one column of samples per channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// When it was sampled.
    pub plan: RecordPlan,
    /// The channels, in column order.
    pub channels: Vec<Channel>,
    /// The samples, channel by channel (column-major): channel `j` at `t0 + k / sample_rate` is
    /// `data[j * samples + k]`, so each channel is a contiguous slice ([`Response::column`]) and
    /// the whole is a `(samples, channels)` array in Fortran order.
    pub data: Vec<f64>,
    /// Work done.
    pub stats: SimulationStats,
}

impl Response {
    /// Number of samples.
    pub fn samples(&self) -> usize {
        self.plan.samples
    }

    /// The samples of column `j` (a view, no copy). Panics if `j >= channels.len()`.
    pub fn column(&self, j: usize) -> &[f64] {
        let n = self.plan.samples;
        &self.data[j * n..(j + 1) * n]
    }

    /// The samples of `channel`, or `None` if it was not recorded.
    pub fn get(&self, channel: Channel) -> Option<&[f64]> {
        let j = self.channels.iter().position(|c| *c == channel)?;
        Some(self.column(j))
    }

    /// The samples of the channel named `name` (e.g. `yf.acc`), or `None` if it was not
    /// recorded (or is no channel).
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.get(Channel::parse(name).ok()?)
    }

    /// Every channel with its samples, in column order.
    pub fn columns(&self) -> impl Iterator<Item = (Channel, &[f64])> {
        self.channels
            .iter()
            .enumerate()
            .map(|(j, c)| (*c, self.column(j)))
    }

    /// Sample `k` of every channel, in column order.
    pub fn row(&self, k: usize) -> impl Iterator<Item = f64> + '_ {
        let n = self.plan.samples;
        (0..self.channels.len()).map(move |j| self.data[j * n + k])
    }
}
