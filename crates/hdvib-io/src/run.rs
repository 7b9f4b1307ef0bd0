//! A simulation run directory, exactly as `hdvib simulate --out DIR` writes it: the response as
//! `response.npy` (float64, shape `(samples, channels)`, C order) or `response.csv`, optionally
//! one channel as a WAV file, and `run.json`.
//!
//! [`RunWriter`] writes the data files as the samples arrive (it is a
//! [`hdvib::simulate::Sink`] for [`hdvib::Model::simulate_to`]), so a run of any length needs no
//! more memory than a chunk; [`write_run`] writes a response held in memory through the same
//! writer.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use std::ops::ControlFlow;

use hdvib::sensor::Adc;
use hdvib::simulate::{Progress, RecordPlan, RepeatUnit, RunSummary, Sink};
use hdvib::{Channel, Model, Response, SimOptions, SimulateError};
use serde_json::{json, Value};

use crate::background::Background;
use crate::manifest::{file, Manifest, Provenance};
use crate::write::{check_wav_rate, npy_header_of, write_json};
use crate::{write_error, Error, Result};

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

/// The precision of the data file's numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Dtype {
    /// float64: every sample as computed (the default).
    #[default]
    F64,
    /// float32: each sample rounded to the nearest float (relative error below 6e-8), half the
    /// bytes of a `.npy`; in a CSV, the float's shortest decimal form.
    F32,
}

impl Dtype {
    /// `float64` or `float32`, as the manifest names it.
    pub fn name(self) -> &'static str {
        match self {
            Dtype::F64 => "float64",
            Dtype::F32 => "float32",
        }
    }
}

/// What a run directory holds besides `run.json`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunFiles {
    /// The data file's format.
    pub format: DataFormat,
    /// A channel also written as mono WAV (`<channel>.wav`): 32-bit float, unscaled; for
    /// `sensor.acc` the ADC's codes as integer PCM (int16 or int24), ± full scale at ± the
    /// largest code, as a DAQ writes it (docs/model.md §14.5).
    pub wav: Option<Channel>,
    /// The precision of the data file (default float64; the WAV is float32 either way).
    pub dtype: Dtype,
    /// The ADC of `sensor.acc` (`Model::measurement().adc()`), which a WAV of `sensor.acc`
    /// needs ([`RunFiles::with_adc_of`] sets it).
    pub adc: Option<Adc>,
}

/// The integer PCM of a WAV of `sensor.acc`: its sample format and scales, for `run.json`.
fn pcm_entry(adc: &Adc) -> Value {
    json!({
        "sample_format": format!("int{}", adc.bits),
        "acceleration_per_count": adc.acceleration_per_count(),
        "volts_per_count": adc.volts_per_count(),
        "full_scale_v": adc.full_scale,
        "sensitivity_v_per_m_s2": adc.sensitivity,
    })
}

impl RunFiles {
    /// These files with the ADC of `model`'s `sensor.acc` when the WAV is of it.
    pub fn with_adc_of(mut self, model: &Model) -> Self {
        if self.wav.is_some_and(|c| c.is_sensor()) {
            self.adc = Some(model.measurement().adc());
        }
        self
    }

    /// The ADC whose codes the WAV holds, if it is of `sensor.acc` and there is an ADC (without
    /// one, the WAV is float32 as for any channel).
    fn pcm(&self) -> Option<Adc> {
        self.wav
            .filter(Channel::is_sensor)
            .and(self.adc)
            .filter(|a| !a.is_ideal())
    }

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
            if c.is_sensor() && self.adc.is_none() {
                return Err(Error::Write(
                    "--wav sensor.acc: the ADC's scale is not known (bug: RunFiles::with_adc_of)"
                        .to_string(),
                ));
            }
        }
        Ok(())
    }
}

/// The manifest (`run.json`) of a simulation of `model` that recorded `run`, its config from
/// `provenance`, written as `files`, in `wall_time_s` seconds.
pub fn simulation_manifest(
    model: &Model,
    provenance: &Provenance,
    run: &RunSummary,
    files: &RunFiles,
    wall_time_s: f64,
) -> Value {
    let files = &files.with_adc_of(model);
    let plan = &run.plan;
    let channels = &run.channels;
    let mut listed = vec![match files.format {
        DataFormat::Npy => file("response.npy", &format!(
            "{} array of shape ({}, {}): row k is the sample at t0 + k/sample_rate, columns are `channels` in order",
            files.dtype.name(), plan.samples, channels.len())),
        DataFormat::Csv => file("response.csv", &format!(
            "{} rows after a header: column `time` (s), then `channels` in order", plan.samples)),
    }];
    let mut wav_entry = Value::Null;
    if let Some(c) = files.wav {
        let name = format!("{c}.wav");
        let pcm = files.pcm();
        listed.push(file(
            &name,
            &match pcm {
                Some(adc) => format!(
                    "channel {c} as mono {}-bit integer PCM WAV at {} Hz: the ADC's codes, {} {} per count ({} V per count)",
                    adc.bits,
                    plan.sample_rate,
                    adc.acceleration_per_count(),
                    c.unit(),
                    adc.volts_per_count()
                ),
                None => format!(
                    "channel {c} ({}) as mono 32-bit float WAV at {} Hz, unscaled",
                    c.unit(),
                    plan.sample_rate
                ),
            },
        ));
        wav_entry = json!({"file": name, "channel": c.name(), "sample_format": "float32"});
        if let (Some(adc), Value::Object(entry)) = (pcm, &mut wav_entry) {
            if let Value::Object(more) = pcm_entry(&adc) {
                entry.extend(more);
            }
        }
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
            "dtype": files.dtype.name(),
            "wav": wav_entry,
            "files": listed,
            "stats": run.stats,
            "natural_frequencies": "stats.natural_frequencies_hz are the undamped sqrt(|eig A|)/(2 pi) of the time-averaged subsystems integrated; hdvib modes reports the damped |lambda|/(2 pi), which differ from them by the non-proportional damping (up to 5e-6 relative for exp1)",
            "wall_time_s": wall_time_s,
        }))
        .into_value()
}

/// The data file being written.
enum Data {
    Npy(BufWriter<File>),
    Csv {
        writer: Box<csv::Writer<BufWriter<File>>>,
        /// Grid index of the first sample: time `(first + k) / sample_rate`.
        first: f64,
        sample_rate: f64,
        row: Vec<String>,
    },
}

/// A WAV being written: the writer, the column it holds, its path, and the ADC when it holds
/// `sensor.acc`'s codes.
type WavOut = (
    hound::WavWriter<BufWriter<File>>,
    usize,
    PathBuf,
    Option<Adc>,
);

/// Writes a run's data files as the samples arrive; [`RunWriter::finish`] completes them.
pub struct RunWriter {
    data: Data,
    data_path: PathBuf,
    /// The WAV being written.
    wav: Option<WavOut>,
    columns: usize,
    samples: usize,
    written: usize,
    bytes: Vec<u8>,
    dtype: Dtype,
    /// The repeat unit, kept by [`Sink::keep_unit`].
    unit: Option<KeptUnit>,
}

/// A repeat unit as [`RunWriter`] keeps it: its rows encoded as the data file holds them, and
/// the WAV's channel.
struct KeptUnit {
    /// Samples in the unit.
    samples: usize,
    /// Its rows, encoded (npy).
    rows: Vec<u8>,
    /// The WAV's channel, if one is written.
    wav: Option<Vec<f64>>,
}

fn create(path: &Path) -> Result<BufWriter<File>> {
    Ok(BufWriter::with_capacity(
        1 << 20,
        File::create(path)
            .map_err(|e| Error::Write(format!("cannot create {}: {e}", path.display())))?,
    ))
}

impl RunWriter {
    /// Starts the files of a run of `channels` sampled by `plan` in the existing directory `dir`.
    pub fn create(
        dir: &Path,
        files: &RunFiles,
        channels: &[Channel],
        plan: &RecordPlan,
    ) -> Result<Self> {
        files.check(channels, plan.sample_rate)?;
        let data_path = dir.join(files.format.file_name());
        let mut out = create(&data_path)?;
        let data = match files.format {
            DataFormat::Npy => {
                let descr = match files.dtype {
                    Dtype::F64 => "<f8",
                    Dtype::F32 => "<f4",
                };
                out.write_all(&npy_header_of(descr, &[plan.samples, channels.len()]))
                    .map_err(|e| write_error(&data_path, e))?;
                Data::Npy(out)
            }
            DataFormat::Csv => {
                let mut writer = csv::Writer::from_writer(out);
                let mut header = vec!["time".to_string()];
                header.extend(channels.iter().map(Channel::name));
                writer
                    .write_record(&header)
                    .map_err(|e| write_error(&data_path, e))?;
                Data::Csv {
                    writer: Box::new(writer),
                    first: (plan.t0 * plan.sample_rate).round(),
                    sample_rate: plan.sample_rate,
                    row: Vec::with_capacity(channels.len() + 1),
                }
            }
        };
        let wav = match files.wav {
            Some(c) => {
                let path = dir.join(format!("{c}.wav"));
                let pcm = files.pcm();
                let spec = hound::WavSpec {
                    channels: 1,
                    sample_rate: plan.sample_rate as u32,
                    bits_per_sample: pcm.map_or(32, |a| a.bits as u16),
                    sample_format: match pcm {
                        Some(_) => hound::SampleFormat::Int,
                        None => hound::SampleFormat::Float,
                    },
                };
                let w = hound::WavWriter::new(create(&path)?, spec)
                    .map_err(|e| write_error(&path, e))?;
                let j = channels.iter().position(|x| *x == c).unwrap_or(0);
                Some((w, j, path, pcm))
            }
            None => None,
        };
        Ok(RunWriter {
            data,
            data_path,
            wav,
            columns: channels.len(),
            samples: plan.samples,
            written: 0,
            bytes: Vec::new(),
            dtype: files.dtype,
            unit: None,
        })
    }

    /// Refuses samples `start..start + n` of `columns` channels unless they are the next ones.
    fn check_order(&self, start: usize, n: usize, columns: usize) -> Result<()> {
        if start != self.written || columns != self.columns || start + n > self.samples {
            return Err(Error::Write(format!(
                "{}: samples {start}..{} of {columns} columns arrived out of order (bug)",
                self.data_path.display(),
                start + n,
            )));
        }
        Ok(())
    }

    fn write_chunk(&mut self, start: usize, columns: &[&[f64]]) -> Result<()> {
        let n = columns.first().map_or(0, |c| c.len());
        self.check_order(start, n, columns.len())?;
        if columns.iter().any(|c| c.len() != n) {
            return Err(Error::Write(format!(
                "{}: samples {start}..{} of columns of unequal lengths (bug)",
                self.data_path.display(),
                start + n,
            )));
        }
        let path = &self.data_path;
        match &mut self.data {
            Data::Npy(out) => {
                encode_rows(columns, self.dtype, &mut self.bytes);
                out.write_all(&self.bytes)
                    .map_err(|e| write_error(path, e))?;
            }
            Data::Csv {
                writer,
                first,
                sample_rate,
                row,
            } => {
                for k in 0..n {
                    row.clear();
                    row.push(format!("{}", (*first + (start + k) as f64) / *sample_rate));
                    match self.dtype {
                        Dtype::F64 => row.extend(columns.iter().map(|c| format!("{:e}", c[k]))),
                        Dtype::F32 => {
                            row.extend(columns.iter().map(|c| format!("{:e}", c[k] as f32)))
                        }
                    }
                    writer
                        .write_record(&*row)
                        .map_err(|e| write_error(path, e))?;
                }
            }
        }
        if let Some(j) = self.wav.as_ref().map(|w| w.1) {
            self.write_wav(columns[j])?;
        }
        self.written += n;
        Ok(())
    }

    /// Appends `samples` to the WAV being written.
    fn write_wav(&mut self, samples: &[f64]) -> Result<()> {
        if let Some((w, _, path, pcm)) = &mut self.wav {
            for &s in samples {
                match pcm {
                    // sensor.acc is a whole number of steps: the code back, exactly.
                    Some(adc) => w.write_sample((s / adc.acceleration_per_count()).round() as i32),
                    None => w.write_sample(s as f32),
                }
                .map_err(|e| write_error(path, e))?;
            }
        }
        Ok(())
    }

    /// Keeps `unit` (see [`Sink::keep_unit`]): an npy file's rows encoded once, so that each
    /// repeat is written from them; a CSV file keeps none.
    fn keep(&mut self, unit: &RepeatUnit) -> Result<bool> {
        let samples = unit.samples();
        if !matches!(self.data, Data::Npy(_)) || samples == 0 || unit.channels() != self.columns {
            return Ok(false);
        }
        let mut rows = Vec::new();
        encode_rows(&unit.columns(), self.dtype, &mut rows);
        let wav = self.wav.as_ref().map(|w| unit.column(w.1).to_vec());
        self.unit = Some(KeptUnit { samples, rows, wav });
        Ok(true)
    }

    /// Writes samples `start..start + n` from the kept unit, from its sample `first` on.
    fn write_from_unit(&mut self, start: usize, first: usize, n: usize) -> Result<()> {
        self.check_order(start, n, self.columns)?;
        let Some(unit) = self.unit.take() else {
            return Err(Error::Write(format!(
                "{}: samples {start}..{} sent as a repeat of no unit (bug)",
                self.data_path.display(),
                start + n
            )));
        };
        let width = unit.rows.len() / unit.samples;
        let mut written = Ok(());
        let (mut k, mut left) = (first % unit.samples, n);
        while left > 0 && written.is_ok() {
            let take = left.min(unit.samples - k);
            if let Data::Npy(out) = &mut self.data {
                // Straight to the file, past the buffer: the rows are already in memory.
                written = out
                    .flush()
                    .and_then(|()| {
                        out.get_mut()
                            .write_all(&unit.rows[k * width..(k + take) * width])
                    })
                    .map_err(|e| write_error(&self.data_path, e));
            }
            if let (Some(samples), true) = (&unit.wav, written.is_ok()) {
                written = self.write_wav(&samples[k..k + take]);
            }
            left -= take;
            k = 0;
        }
        self.unit = Some(unit);
        written?;
        self.written += n;
        Ok(())
    }

    /// Completes the files (all samples must have arrived).
    pub fn finish(self) -> Result<()> {
        let path = &self.data_path;
        if self.written != self.samples {
            return Err(Error::Write(format!(
                "{}: {} of {} samples written",
                path.display(),
                self.written,
                self.samples
            )));
        }
        match self.data {
            Data::Npy(mut out) => out.flush().map_err(|e| write_error(path, e))?,
            Data::Csv { mut writer, .. } => writer.flush().map_err(|e| write_error(path, e))?,
        }
        if let Some((w, _, path, _)) = self.wav {
            w.finalize().map_err(|e| write_error(&path, e))?;
        }
        Ok(())
    }
}

/// Encodes `columns` (all of one length) as the rows of a C-order little-endian array of
/// `dtype` into `bytes`, which it resizes (zeroing only when the size changes: every byte is
/// overwritten).
fn encode_rows(columns: &[&[f64]], dtype: Dtype, bytes: &mut Vec<u8>) {
    let n = columns.first().map_or(0, |c| c.len());
    let size = match dtype {
        Dtype::F64 => 8,
        Dtype::F32 => 4,
    };
    let width = columns.len() * size;
    bytes.resize(n * width, 0);
    if width == 0 {
        return;
    }
    let rows = bytes.chunks_exact_mut(width).enumerate();
    match dtype {
        Dtype::F64 => {
            for (k, row) in rows {
                for (c, cell) in columns.iter().zip(row.chunks_exact_mut(8)) {
                    cell.copy_from_slice(&c[k].to_le_bytes());
                }
            }
        }
        Dtype::F32 => {
            for (k, row) in rows {
                for (c, cell) in columns.iter().zip(row.chunks_exact_mut(4)) {
                    cell.copy_from_slice(&(c[k] as f32).to_le_bytes());
                }
            }
        }
    }
}

impl Sink for RunWriter {
    fn write(&mut self, start: usize, columns: &[&[f64]]) -> std::result::Result<(), String> {
        self.write_chunk(start, columns).map_err(|e| e.to_string())
    }

    fn keep_unit(&mut self, unit: &RepeatUnit) -> std::result::Result<bool, String> {
        self.keep(unit).map_err(|e| e.to_string())
    }

    fn write_repeat(
        &mut self,
        start: usize,
        first: usize,
        n: usize,
    ) -> std::result::Result<(), String> {
        self.write_from_unit(start, first, n)
            .map_err(|e| e.to_string())
    }
}

/// Why [`simulate_run`] failed: the simulation (in the library's terms; `hdvib::config::explain`
/// puts them in the config's), or a file.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The simulation could not be planned or failed (or was stopped by its progress callback).
    #[error("{0}")]
    Simulate(SimulateError),
    /// A file could not be written.
    #[error(transparent)]
    Io(#[from] Error),
}

impl RunError {
    /// The error as one line, a simulation's in the terms of the config that set it up
    /// (`hdvib::config::explain`).
    pub fn explain(&self) -> String {
        match self {
            RunError::Simulate(e) => hdvib::config::explain(e),
            RunError::Io(e) => e.to_string(),
        }
    }
}

/// Passes every chunk to two sinks.
struct Tee<'a, 'b> {
    first: &'a mut dyn Sink,
    second: Option<&'a mut (dyn Sink + 'b)>,
}

impl Sink for Tee<'_, '_> {
    fn write(&mut self, start: usize, columns: &[&[f64]]) -> std::result::Result<(), String> {
        self.first.write(start, columns)?;
        match &mut self.second {
            Some(s) => s.write(start, columns),
            None => Ok(()),
        }
    }

    /// Kept only without a second sink (both would have to keep it).
    fn keep_unit(&mut self, unit: &RepeatUnit) -> std::result::Result<bool, String> {
        match self.second {
            Some(_) => Ok(false),
            None => self.first.keep_unit(unit),
        }
    }

    fn write_repeat(
        &mut self,
        start: usize,
        first: usize,
        n: usize,
    ) -> std::result::Result<(), String> {
        self.first.write_repeat(start, first, n)
    }
}

/// Simulates `model` with `options` into the existing directory `dir` exactly as `hdvib
/// simulate --out DIR` does: the data files of `files`, written as the samples arrive (so the
/// run needs no memory for its record; on a thread of their own, so that writing overlaps the
/// integration), then `run.json` (the config from `provenance`). `also`,
/// if given, receives every chunk too (a summary, say). `progress` is called as the run goes;
/// breaking stops it. Returns what was recorded.
#[allow(clippy::too_many_arguments)]
pub fn simulate_run(
    dir: &Path,
    model: &Model,
    provenance: &Provenance,
    options: &SimOptions,
    channels: &[Channel],
    files: &RunFiles,
    also: Option<&mut dyn Sink>,
    progress: &mut dyn FnMut(Progress) -> ControlFlow<()>,
) -> std::result::Result<RunSummary, RunError> {
    let started = std::time::Instant::now();
    let files = &files.with_adc_of(model);
    files.check(channels, options.sample_rate)?;
    let plan = model.plan(options).map_err(RunError::Simulate)?;
    // The files are written on a thread of their own, overlapping the integration.
    let mut writer = Background::new(RunWriter::create(dir, files, channels, &plan)?);
    let run = {
        let mut tee = Tee {
            first: &mut writer,
            second: also.map(|s| &mut *s),
        };
        model
            .simulate_to(options, channels, &mut tee, progress)
            .map_err(RunError::Simulate)?
    };
    writer.finish().map_err(Error::Write)?.finish()?;
    let wall = started.elapsed().as_secs_f64();
    let manifest = simulation_manifest(model, provenance, &run, files, wall);
    write_json(&dir.join("run.json"), &manifest)?;
    Ok(run)
}

/// Writes the files of a simulation run held in memory into the existing directory `dir`: the
/// data file, the WAV if asked for, and `manifest` as `run.json` (what [`RunWriter`] and
/// `hdvib simulate` write).
pub fn write_run(
    dir: &Path,
    response: &Response,
    files: &RunFiles,
    manifest: &Value,
) -> Result<()> {
    let mut writer = RunWriter::create(dir, files, &response.channels, &response.plan)?;
    let columns: Vec<&[f64]> = response.columns().map(|(_, c)| c).collect();
    writer.write_chunk(0, &columns)?;
    writer.finish()?;
    write_json(&dir.join("run.json"), manifest)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::write::write_npy;

    /// The files of a run without an ADC.
    fn run_files(format: DataFormat, wav: Option<Channel>, dtype: Dtype) -> RunFiles {
        RunFiles {
            format,
            wav,
            dtype,
            adc: None,
        }
    }

    fn plan(samples: usize) -> RecordPlan {
        RecordPlan {
            sample_rate: 512.0,
            first_sample: 256,
            samples,
            t0: 0.5,
            duration: samples as f64 / 512.0,
            response_period: 1.0,
            synchronous: false,
        }
    }

    #[test]
    fn a_kept_unit_writes_the_files_its_repeats_would() {
        // A unit of 700 samples repeated over 2500: chunks of 600 that wrap, one of 1500 that
        // wraps twice; float64 and float32, with a WAV; directly and through Background.
        let channels = Channel::parse_list("xf.acc,yf.acc,yf.disp").unwrap();
        let (unit_len, n) = (700, 2500);
        let unit: Vec<Vec<f64>> = (0..3)
            .map(|j| {
                (0..unit_len)
                    .map(|k| (k * 3 + j) as f64 * 0.1 - 7.0)
                    .collect()
            })
            .collect();
        let units = RepeatUnit::from_columns(&unit.iter().map(Vec::as_slice).collect::<Vec<_>>());
        let pieces = [(0, 600), (600, 600), (1200, 1500)].map(|(s, l)| (s, l.min(n - s)));
        let dir = tempfile::tempdir().unwrap();
        for (dtype, background) in [(Dtype::F64, false), (Dtype::F32, false), (Dtype::F64, true)] {
            let files = run_files(DataFormat::Npy, Some(channels[1]), dtype);
            let (sent, kept) = (dir.path().join("sent"), dir.path().join("kept"));
            for d in [&sent, &kept] {
                let _ = std::fs::remove_dir_all(d);
                std::fs::create_dir_all(d).unwrap();
            }
            let mut w = RunWriter::create(&sent, &files, &channels, &plan(n)).unwrap();
            for &(start, len) in &pieces {
                let part: Vec<Vec<f64>> = unit
                    .iter()
                    .map(|c| (start..start + len).map(|k| c[k % unit_len]).collect())
                    .collect();
                let part: Vec<&[f64]> = part.iter().map(Vec::as_slice).collect();
                w.write(start, &part).unwrap();
            }
            w.finish().unwrap();
            let w = RunWriter::create(&kept, &files, &channels, &plan(n)).unwrap();
            let repeat = |sink: &mut dyn Sink| {
                assert_eq!(sink.keep_unit(&units), Ok(true));
                for &(start, len) in &pieces {
                    sink.write_repeat(start, start % unit_len, len).unwrap();
                }
            };
            if background {
                let mut b = Background::new(w);
                repeat(&mut b);
                b.finish().unwrap().finish().unwrap();
            } else {
                let mut w = w;
                repeat(&mut w);
                w.finish().unwrap();
            }
            for f in ["response.npy", "yf.acc.wav"] {
                let read = |d: &Path| std::fs::read(d.join(f)).unwrap();
                assert_eq!(read(&sent), read(&kept), "{f}, {dtype:?}");
            }
        }
        // A CSV keeps no unit: its chunks come by write.
        let files = run_files(DataFormat::Csv, None, Dtype::F64);
        let mut w = RunWriter::create(dir.path(), &files, &channels, &plan(n)).unwrap();
        assert_eq!(w.keep_unit(&units), Ok(false));
        assert!(w.write_repeat(0, 0, 10).unwrap_err().contains("(bug)"));
    }

    #[test]
    fn chunks_stream_into_the_same_files_as_one_write() {
        let channels = Channel::parse_list("xf.acc,yf.acc,yf.disp").unwrap();
        let n = 1000;
        let columns: Vec<Vec<f64>> = (0..3)
            .map(|j| (0..n).map(|k| (100 * j + k) as f64 + 0.25).collect())
            .collect();
        let dir = tempfile::tempdir().unwrap();
        for (format, wav) in [
            (DataFormat::Npy, None),
            (DataFormat::Csv, Some(channels[1])),
        ] {
            let files = run_files(format, wav, Dtype::F64);
            let (one, many) = (dir.path().join("one"), dir.path().join("many"));
            for d in [&one, &many] {
                std::fs::create_dir_all(d).unwrap();
            }
            let all: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
            let mut w = RunWriter::create(&one, &files, &channels, &plan(n)).unwrap();
            w.write(0, &all).unwrap();
            w.finish().unwrap();
            let mut w = RunWriter::create(&many, &files, &channels, &plan(n)).unwrap();
            for start in (0..n).step_by(300) {
                let end = (start + 300).min(n);
                let part: Vec<&[f64]> = columns.iter().map(|c| &c[start..end]).collect();
                w.write(start, &part).unwrap();
            }
            w.finish().unwrap();
            let name = format.file_name();
            let read = |d: &Path, f: &str| std::fs::read(d.join(f)).unwrap();
            assert_eq!(read(&one, name), read(&many, name));
            if let Some(c) = wav {
                let f = format!("{c}.wav");
                assert_eq!(read(&one, &f), read(&many, &f));
            }
        }
        // The npy is the C-order array of rows.
        let rows: Vec<f64> = (0..n)
            .flat_map(|k| columns.iter().map(move |c| c[k]))
            .collect();
        write_npy(&dir.path().join("rows.npy"), &rows, 3).unwrap();
        assert_eq!(
            std::fs::read(dir.path().join("rows.npy")).unwrap(),
            std::fs::read(dir.path().join("one/response.npy")).unwrap()
        );
        // float32: the same rows, each value rounded to f32; the header says '<f4'.
        let f32_files = run_files(DataFormat::Npy, None, Dtype::F32);
        let f32_dir = dir.path().join("f32");
        std::fs::create_dir_all(&f32_dir).unwrap();
        let all: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
        let mut w = RunWriter::create(&f32_dir, &f32_files, &channels, &plan(n)).unwrap();
        w.write(0, &all).unwrap();
        w.finish().unwrap();
        let bytes = std::fs::read(f32_dir.join("response.npy")).unwrap();
        let header = crate::write::npy_header_of("<f4", &[n, 3]);
        assert_eq!(bytes[..header.len()], header[..]);
        let expected: Vec<u8> = rows
            .iter()
            .flat_map(|v| (*v as f32).to_le_bytes())
            .collect();
        assert_eq!(bytes[header.len()..], expected[..]);
        let back = crate::read::read_signal(&f32_dir.join("response.npy"), Some("1"), Some(512.0))
            .unwrap()
            .samples;
        assert!(back
            .iter()
            .zip(&columns[1])
            .all(|(b, c)| *b == f64::from(*c as f32)));
        // Out of order, or short, is an error rather than a wrong file.
        let files = run_files(DataFormat::Npy, None, Dtype::F64);
        let mut w = RunWriter::create(dir.path(), &files, &channels, &plan(n)).unwrap();
        let part: Vec<&[f64]> = columns.iter().map(|c| &c[10..20]).collect();
        assert!(w.write(10, &part).is_err());
        assert!(w.finish().is_err());
    }
}
