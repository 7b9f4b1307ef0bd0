//! A simulation run directory, exactly as `hdvib simulate --out DIR` writes it: the response as
//! `response.npy` (float64, shape `(samples, channels)`, C order) or `response.csv`, optionally
//! one channel as a WAV file, and `run.json`.

use std::path::Path;

use hdvib::{Channel, Model, Response};
use serde_json::{json, Value};

use crate::manifest::{file, Manifest, Provenance};
use crate::write::{check_wav_rate, write_csv_columns, write_json, write_npy_columns, write_wav};
use crate::{Error, Result};

/// The data file's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataFormat {
    /// `response.npy`: float64, shape `(samples, channels)`.
    Npy,
    /// `response.csv`: a header `time,<channels>`, one row per sample.
    Csv,
}

impl DataFormat {
    /// `npy` or `csv`.
    pub fn name(self) -> &'static str {
        match self {
            DataFormat::Npy => "npy",
            DataFormat::Csv => "csv",
        }
    }

    /// The data file's name: `response.npy` or `response.csv`.
    pub fn file_name(self) -> &'static str {
        match self {
            DataFormat::Npy => "response.npy",
            DataFormat::Csv => "response.csv",
        }
    }
}

/// What a run directory holds besides `run.json`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunFiles {
    /// The data file's format.
    pub format: DataFormat,
    /// A channel also written as mono 32-bit float WAV (`<channel>.wav`), unscaled.
    pub wav: Option<Channel>,
}

impl RunFiles {
    /// Checks, before a run, that the files can be written for `channels` at `sample_rate`: the
    /// WAV channel is recorded, and the rate is an integer number of Hz.
    pub fn check(&self, channels: &[Channel], sample_rate: f64) -> Result<()> {
        if let Some(c) = self.wav {
            if !channels.contains(&c) {
                return Err(Error::Write(format!(
                    "--wav {c}: not among the recorded --channels; add it there"
                )));
            }
            check_wav_rate(sample_rate)?;
        }
        Ok(())
    }
}

/// The manifest (`run.json`) of a simulation of `model` that gave `response`, its config from
/// `provenance`, written as `files`, in `wall_time_s` seconds.
pub fn simulation_manifest(
    model: &Model,
    provenance: &Provenance,
    response: &Response,
    files: &RunFiles,
    wall_time_s: f64,
) -> Value {
    let plan = &response.plan;
    let channels = &response.channels;
    let mut listed = vec![match files.format {
        DataFormat::Npy => file("response.npy", &format!(
            "float64 array of shape ({}, {}): row k is the sample at t0 + k/sample_rate, columns are `channels` in order",
            plan.samples, channels.len())),
        DataFormat::Csv => file("response.csv", &format!(
            "{} rows after a header: column `time` (s), then `channels` in order", plan.samples)),
    }];
    let mut wav_entry = Value::Null;
    if let Some(c) = files.wav {
        let name = format!("{c}.wav");
        listed.push(file(
            &name,
            &format!(
                "channel {c} ({}) as mono 32-bit float WAV at {} Hz, unscaled",
                c.unit(),
                plan.sample_rate
            ),
        ));
        wav_entry = json!({"file": name, "channel": c.name(), "sample_format": "float32"});
    }
    listed.push(file("run.json", "this manifest"));
    Manifest::new("simulate")
        .model(provenance, model)
        .extend(json!({
            "sample_rate": plan.sample_rate,
            "t0": plan.t0,
            "samples": plan.samples,
            "duration": plan.duration,
            "response_period": plan.response_period,
            "synchronous": plan.synchronous,
            "kinematics": model.kinematics(),
            "channels": channels.iter().map(Channel::info).collect::<Vec<_>>(),
            "data": files.format.file_name(),
            "format": files.format.name(),
            "wav": wav_entry,
            "files": listed,
            "stats": response.stats,
            "wall_time_s": wall_time_s,
        }))
        .into_value()
}

/// Writes the files of a simulation run into the directory `dir` (which must exist): the data
/// file, the WAV if asked for, and `manifest` as `run.json`.
pub fn write_run(
    dir: &Path,
    response: &Response,
    files: &RunFiles,
    manifest: &Value,
) -> Result<()> {
    files.check(&response.channels, response.plan.sample_rate)?;
    let columns: Vec<&[f64]> = response.columns().map(|(_, c)| c).collect();
    let data = dir.join(files.format.file_name());
    match files.format {
        DataFormat::Npy => write_npy_columns(&data, &columns)?,
        DataFormat::Csv => {
            let names: Vec<String> = response.channels.iter().map(Channel::name).collect();
            write_csv_columns(
                &data,
                &names,
                &columns,
                response.plan.t0,
                response.plan.sample_rate,
            )?
        }
    }
    if let Some(c) = files.wav {
        let samples = response.get(c).unwrap_or_default();
        write_wav(
            &dir.join(format!("{c}.wav")),
            samples.iter().copied(),
            response.plan.sample_rate,
        )?;
    }
    write_json(&dir.join("run.json"), manifest)
}
