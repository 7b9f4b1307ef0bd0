//! The record plan: when and how often the response is sampled.

use serde::{Deserialize, Serialize};

use super::{RecordLength, SimOptions};
use crate::integrate::SampleGrid;
use crate::kinematics::Kinematics;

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
    /// Period of the steady response, s (docs/model.md §1).
    pub response_period: f64,
    /// True when the record holds a whole number of response periods on whole samples: its
    /// spectrum then has every line exactly on a bin.
    pub synchronous: bool,
}

impl RecordPlan {
    /// The plan of `options` for a drive of kinematics `kinematics` (the options unchecked:
    /// [`crate::Model::plan`] checks them).
    pub fn new(options: &SimOptions, kinematics: &Kinematics) -> Self {
        let fs = options.sample_rate;
        let first_sample = (options.settle * fs).round() as u64;
        let period = kinematics.response_period;
        let wanted = match options.length {
            RecordLength::Duration(d) => d,
            RecordLength::Periods(p) => p as f64 * period,
        };
        let exact = wanted * fs;
        let samples = exact.round().max(1.0) as usize;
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

    /// The sample grid of the integrators.
    pub fn grid(&self) -> SampleGrid {
        SampleGrid {
            sample_rate: self.sample_rate,
            first: self.first_sample,
            samples: self.samples,
        }
    }
}
