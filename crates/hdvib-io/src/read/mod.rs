//! Readers of single-channel sampled signals, for the analysis of recorded or simulated data.
//!
//! [`read_signal`] picks the format from the path: a directory or a `.json` file is an hdvib run
//! (the `run.json` manifest written by `hdvib simulate`, with its `response.npy` or
//! `response.csv` next to it), and otherwise the extension decides: `.npy`, `.csv`, `.wav`.
//! Every error is one line that names the file and what would be valid; nothing panics on bad
//! input.
//!
//! One file a format (`run.rs`: hdvib runs and the configs they record; `npy.rs`, `csv.rs`,
//! `wav.rs`; `speed.rs`: the speed table a config may name); what they share (the error macros,
//! [`Signal`] and its checks, opening a file, picking a channel by index) is in this one.

use std::fs::{self, File};
use std::io;
use std::path::Path;

use crate::Result;

/// A read error: one line naming the file (as `format!`).
macro_rules! read_error {
    ($($t:tt)*) => {
        $crate::Error::Read($crate::read::one_line(&format!($($t)*)))
    };
}

/// `message` on one line: a parser's multi-line report (a source line, a caret under it, a note)
/// keeps its text lines, joined by "; ", and drops the drawing.
fn one_line(message: &str) -> String {
    if !message.contains('\n') {
        return message.to_string();
    }
    let drawing = |l: &str| {
        let t = l
            .trim_start_matches(|c: char| c.is_ascii_digit())
            .trim_start();
        t.starts_with('|') || t.is_empty()
    };
    message
        .lines()
        .filter(|l| !drawing(l))
        .map(|l| l.split_whitespace().collect::<Vec<_>>().join(" "))
        .collect::<Vec<_>>()
        .join("; ")
}

/// Returns a read error (as `format!`).
macro_rules! fail {
    ($($t:tt)*) => {
        return Err(read_error!($($t)*))
    };
}

mod csv;
mod npy;
mod npy_header;
mod run;
mod scale;
mod speed;
mod wav;

use self::csv::read_csv;
use npy::read_npy;
use run::read_run;
use wav::read_wav;

pub use run::{config_of, run_config, run_manifest};
pub use scale::{Scale, Scaling, Sensitivity};
pub use speed::{read_speed_table, resolve_speed_file};

/// A single-channel sampled signal read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    /// The samples, all finite; never empty.
    pub samples: Vec<f64>,
    /// Sample rate in Hz (positive, finite).
    pub sample_rate: f64,
    /// What was read, e.g. `yf.acc` (a run), `column 2` (npy), `b` (a CSV column's name) or
    /// `channel 0` (WAV).
    pub channel: String,
    /// The unit, where the file says it (hdvib runs).
    pub unit: Option<String>,
    /// Samples the ADC clipped at its full scale, where the run says so (`sensor.acc` of an
    /// hdvib run: its `run.json`'s `stats.sensor.clipped_samples`); 0 otherwise.
    pub clipped_samples: u64,
    /// What the reader inferred that the user should know, one line each, without the file's
    /// name (e.g. a sample rate inferred from a CSV time column rounded to few decimals); empty
    /// for most files.
    pub notes: Vec<String>,
}

/// Reads one channel of a sampled signal.
///
/// * hdvib run (`DIR` or `DIR/run.json`): `channel` is a channel name (default `yf.acc` if
///   recorded, else the first); the rate is the run's (`sample_rate`, if given, must agree).
/// * `.npy` (float64, float32 or integer; 1-D, or 2-D with samples in rows; C or Fortran
///   order): `channel` is a 0-based column index (default 0); `sample_rate` is required.
/// * `.csv` with a header row: `channel` is a column name or 0-based index (default: the first
///   column not named `time`/`t`); the rate is `sample_rate`, else inferred from a uniformly
///   spaced `time` (or `t`) column (uniform to within its printed precision: then a note in
///   [`Signal::notes`] says the rate inferred).
/// * `.wav` (8/16/24/32-bit PCM scaled to [-1, 1), 32- and 64-bit float): `channel` is a 0-based
///   index (default 0); the rate is the file's (`sample_rate`, if given, must agree). A WAV
///   that hdvib wrote, with its `run.json` beside it, is read in the channel's unit (integer
///   PCM by the manifest's `wav.acceleration_per_count`), with a note saying so.
pub fn read_signal(path: &Path, channel: Option<&str>, sample_rate: Option<f64>) -> Result<Signal> {
    read_signal_scaled(path, channel, sample_rate, &Scaling::default())
}

/// [`read_signal`] with the record brought into its physical unit by `scaling` (the command
/// line's `--scale`, `--full-scale`, `--sensitivity`, `--unit`): each sample times the scale
/// (per count of integer PCM, per stored value otherwise, or the physical value at a WAV's full
/// scale), divided by the sensitivity. Without a scale, a WAV that hdvib wrote takes its
/// run.json's (to volts, `wav.volts_per_count`, with a sensitivity). A note in
/// [`Signal::notes`] states the factor applied and where it came from.
pub fn read_signal_scaled(
    path: &Path,
    channel: Option<&str>,
    sample_rate: Option<f64>,
    scaling: &Scaling,
) -> Result<Signal> {
    scaling.validate()?;
    let (mut signal, coding) = read_coded(path, channel, sample_rate)?;
    scale::apply(path, &mut signal, coding, scaling)?;
    Ok(signal)
}

/// [`read_signal`] without any scale, and how the samples were coded.
fn read_coded(
    path: &Path,
    channel: Option<&str>,
    sample_rate: Option<f64>,
) -> Result<(Signal, scale::Coding)> {
    use scale::Coding::Stored;
    if let Some(fs) = sample_rate {
        if !(fs.is_finite() && fs > 0.0) {
            fail!("--fs {fs}: the sample rate must be a positive, finite number of Hz");
        }
    }
    let shown = path.display();
    let meta = match fs::metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            fail!("{shown}: no such file or directory")
        }
        Err(e) => fail!("{shown}: cannot read: {e}"),
    };
    if meta.is_dir() {
        let manifest = path.join("run.json");
        if !manifest.is_file() {
            fail!("{shown}: a directory is read as an hdvib run, but it has no run.json");
        }
        return Ok((read_run(&manifest, channel, sample_rate)?, Stored));
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    match ext.as_str() {
        "json" => Ok((read_run(path, channel, sample_rate)?, Stored)),
        "npy" => Ok((read_npy(path, channel, sample_rate)?, Stored)),
        "csv" => Ok((read_csv(path, channel, sample_rate)?, Stored)),
        "wav" | "wave" => read_wav(path, channel, sample_rate),
        _ => fail!(
            "{shown}: unknown file type; expected an hdvib run (its directory or run.json), \
             a .npy, a .csv or a .wav file"
        ),
    }
}

/// Checks the samples and builds the signal.
fn finish(
    path: &Path,
    samples: Vec<f64>,
    sample_rate: f64,
    channel: String,
    unit: Option<String>,
) -> Result<Signal> {
    if samples.is_empty() {
        fail!("{}: {channel} has no samples", path.display());
    }
    if let Some(i) = samples.iter().position(|v| !v.is_finite()) {
        fail!(
            "{}: sample {i} of {channel} is {}; samples must be finite",
            path.display(),
            samples[i]
        );
    }
    Ok(Signal {
        samples,
        sample_rate,
        channel,
        unit,
        clipped_samples: 0,
        notes: Vec::new(),
    })
}

/// Opens a file, refusing an empty one and one that is not a regular file (a FIFO, a device:
/// looked at before opening, which would block on a FIFO); returns it with its length.
fn open_nonempty(path: &Path) -> Result<(File, u64)> {
    let shown = path.display();
    let opened = crate::text::regular_file(path).and_then(|_| File::open(path));
    let file = opened.map_err(|e| match e.kind() {
        io::ErrorKind::NotFound => read_error!("{shown}: no such file"),
        _ => read_error!("{shown}: cannot open: {e}"),
    })?;
    let len = file
        .metadata()
        .map_err(|e| read_error!("{shown}: cannot read: {e}"))?
        .len();
    if len == 0 {
        fail!("{shown}: empty file");
    }
    Ok((file, len))
}

/// The valid 0-based indices below `n`, for an error message.
fn valid_indices(n: usize) -> String {
    match n {
        0 => "none".to_string(),
        1..=16 => (0..n).map(|i| i.to_string()).collect::<Vec<_>>().join(", "),
        _ => format!("0 to {}", n - 1),
    }
}

/// Parses `channel` as a 0-based index below `n` (default 0).
fn pick_index(path: &Path, channel: Option<&str>, n: usize, what: &str) -> Result<usize> {
    let Some(c) = channel else {
        return Ok(0);
    };
    match c.trim().parse::<usize>() {
        Ok(i) if i < n => Ok(i),
        _ => fail!(
            "{}: no {what} '{c}'; valid {what}s (0-based) are: {}",
            path.display(),
            valid_indices(n)
        ),
    }
}

#[cfg(test)]
mod tests;
