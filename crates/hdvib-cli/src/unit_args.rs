//! `--scale`, `--full-scale`, `--sensitivity` and `--unit`: a record's stored values in its
//! physical unit, for every command that reads a signal (flattened into
//! [`SignalArgs`](crate::spectrum_cmd::SignalArgs)).

use anyhow::Result;
use clap::Args;
use hdvib_io::read::{Scale, Scaling, Sensitivity};

/// The record's scale and unit.
#[derive(Debug, Clone, Default, Args)]
pub struct UnitArgs {
    /// Physical units per count: per code of an integer PCM WAV, per stored value of any other
    /// file (e.g. 9.80665 reads a record in g as m/s^2, with --unit m/s^2). Default: 1, or for a
    /// WAV that hdvib wrote, the scale its run.json beside it gives.
    #[arg(
        long,
        value_name = "X",
        allow_negative_numbers = true,
        conflicts_with = "full_scale"
    )]
    pub scale: Option<f64>,
    /// The physical value at a WAV's full scale (2^(bits-1) counts of integer PCM, 1.0 of
    /// float), e.g. 10 for a DAQ's ±10 V range (with --unit V, or with --sensitivity).
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub full_scale: Option<f64>,
    /// The sensor's sensitivity, volts per physical unit: the record (after --scale or
    /// --full-scale) is in volts and is divided by it, e.g. 100mV/g, 1.02V/(m/s^2) or 0.1.
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub sensitivity: Option<String>,
    /// The physical unit's name (e.g. m/s^2, g, V), shown on plots, tables and in the JSON.
    /// Default: the --sensitivity's, else the file's (an hdvib run's channel) unless a scale
    /// is given.
    #[arg(long, value_name = "U")]
    pub unit: Option<String>,
}

impl UnitArgs {
    /// The scaling these flags ask for, checked.
    pub fn scaling(&self) -> Result<Scaling> {
        let scaling = Scaling {
            scale: match (self.scale, self.full_scale) {
                (Some(x), _) => Some(Scale::PerCount(x)),
                (None, Some(x)) => Some(Scale::FullScale(x)),
                (None, None) => None,
            },
            sensitivity: self
                .sensitivity
                .as_deref()
                .map(Sensitivity::parse)
                .transpose()?,
            unit: self.unit.clone(),
        };
        scaling.validate()?;
        Ok(scaling)
    }
}
