//! `hdvib spectrum`: the amplitude spectrum of a signal file, its peaks, and plots.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use hdvib::analysis::spectrum_of;
use hdvib::signal::{
    find_peaks, zoom_spectrum, Detrend, Peak, PeakOptions, SignalError, Spectrum, Window,
};
use hdvib_io::manifest::Manifest;
use hdvib_io::read::{read_signal_scaled, Signal};
use hdvib_io::write::{write_csv_floats, write_csv_table, write_json, write_npy, FloatStyle};
use serde_json::json;

use crate::args::OutArgs;
use crate::plot::{write_spectrum_plot, Marker, SpectrumPlot};

/// Which signal to read: a file (an hdvib run directory or run.json, `.npy`, `.csv`, `.wav`),
/// a channel of it, and its sample rate where the file holds none.
#[derive(Debug, Clone, Args)]
pub struct SignalArgs {
    /// Signal file: an hdvib run directory or its run.json, .npy, .csv or .wav.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Channel: a name of an hdvib run (default yf.acc), a CSV column name or index, an npy column
    /// or WAV channel index (default 0).
    #[arg(long, value_name = "C")]
    pub channel: Option<String>,
    /// Sample rate, Hz, for files that hold none (.npy; .csv without a time column).
    #[arg(long, value_name = "HZ")]
    pub fs: Option<f64>,
    /// Window: rectangular, hann, hamming, blackman-harris or flat-top.
    #[arg(long, value_name = "W", default_value = "hann")]
    pub window: String,
    #[command(flatten)]
    pub units: crate::unit_args::UnitArgs,
}

impl SignalArgs {
    /// Reads the signal.
    pub fn read(&self) -> Result<Signal> {
        if let Some(fs) = self.fs {
            if !(fs.is_finite() && fs > 0.0) {
                bail!("--fs {fs}: must be a positive sample rate in Hz");
            }
        }
        let scaling = self.units.scaling()?;
        let signal = read_signal_scaled(&self.file, self.channel.as_deref(), self.fs, &scaling)?;
        for note in &signal.notes {
            eprintln!("note: {}: {note}", self.file.display());
        }
        if signal.clipped_samples > 0 {
            // Not an error, but every analysis of it should know: clipping adds impulses.
            eprintln!(
                "note: {}: {} of {} samples of {} were clipped at the ADC's full scale \
                 (stats.sensor.clipped_samples in run.json); clipping adds impulses of its own: \
                 raise sensor.adc_full_scale",
                self.file.display(),
                signal.clipped_samples,
                signal.samples.len(),
                signal.channel
            );
        }
        Ok(signal)
    }

    /// The window.
    pub fn window(&self) -> Result<Window> {
        self.window
            .parse::<Window>()
            .map_err(|e| anyhow!("--window: {e}"))
    }
}

/// Arguments of `hdvib spectrum`.
#[derive(Debug, Args)]
pub struct SpectrumArgs {
    #[command(flatten)]
    pub signal: SignalArgs,
    /// Welch-average segments of SEG samples (50 % overlap) instead of one spectrum of the record.
    #[arg(long, value_name = "SEG")]
    pub welch: Option<usize>,
    /// Also zoom into the band LO:HI (Hz) on a grid 8 times finer than the record's bins
    /// (repeatable; files zoom_LO_HI.*).
    #[arg(long, value_name = "LO:HI")]
    pub band: Vec<String>,
    #[command(flatten)]
    pub out: OutArgs,
}

/// Parses `LO:HI` and checks it lies in [0, fs/2].
pub fn parse_band(text: &str, sample_rate: f64) -> Result<(f64, f64)> {
    let nyquist = sample_rate / 2.0;
    let bad =
        || format!("--band {text:?}: expected LO:HI in Hz with 0 <= LO < HI <= {nyquist} (fs/2)");
    let (lo, hi) = text.split_once(':').with_context(bad)?;
    let lo: f64 = lo.trim().parse().ok().with_context(bad)?;
    let hi: f64 = hi.trim().parse().ok().with_context(bad)?;
    if !(lo >= 0.0 && hi > lo && hi <= nyquist) {
        bail!(bad());
    }
    Ok((lo, hi))
}

/// Writes the spectrum as npy (shape (n, 2)) and, with `csv`, as CSV (`frequency_hz,amplitude`).
pub fn write_spectrum_files(dir: &Path, name: &str, s: &Spectrum, csv: bool) -> Result<()> {
    write_spectrum_table(dir, name, s, csv, "frequency_hz")
}

/// [`write_spectrum_files`] with the grid's column named `x_name` (e.g. `order`).
pub fn write_spectrum_table(
    dir: &Path,
    name: &str,
    s: &Spectrum,
    csv: bool,
    x_name: &str,
) -> Result<()> {
    // A step of every analysis command: a signal stops it here.
    crate::interrupt::check()?;
    let freqs = s.frequencies();
    let mut data = Vec::with_capacity(2 * s.len());
    for (f, a) in freqs.iter().zip(&s.amplitude) {
        data.extend([*f, *a]);
    }
    write_npy(&dir.join(format!("{name}.npy")), &data, 2)?;
    if csv {
        write_csv_floats(
            &dir.join(format!("{name}.csv")),
            &[x_name, "amplitude"],
            &[
                (&freqs, FloatStyle::Decimal),
                (&s.amplitude, FloatStyle::Exponential),
            ],
        )?;
    }
    Ok(())
}

/// Writes the peak table `frequency_hz,amplitude,floor,above_floor_db,prominence_db`.
pub fn write_peaks(dir: &Path, peaks: &[Peak]) -> Result<()> {
    write_peaks_as(dir, peaks, "frequency_hz")
}

/// [`write_peaks`] with the peaks' position column named `x_name` (e.g. `order`).
pub fn write_peaks_as(dir: &Path, peaks: &[Peak], x_name: &str) -> Result<()> {
    Ok(write_csv_table(
        &dir.join("peaks.csv"),
        &[
            x_name,
            "amplitude",
            "floor",
            "above_floor_db",
            "prominence_db",
        ],
        peaks.iter().map(|p| {
            [
                format!("{}", p.frequency),
                format!("{:e}", p.amplitude),
                format!("{:e}", p.floor),
                format!("{:.2}", p.above_floor_db),
                format!("{:.2}", p.prominence_db),
            ]
        }),
    )?)
}

/// What is drawn over a spectrum: the band shown (default: all), markers and their legend.
#[derive(Default)]
pub struct Decorations<'a> {
    /// Frequency range shown, Hz.
    pub band: Option<(f64, f64)>,
    /// Vertical marker lines.
    pub markers: &'a [Marker],
    /// Legend: marker group and its name.
    pub legend: &'a [(usize, &'a str)],
    /// Draw the log scale only (default: linear and log).
    pub log_only: bool,
    /// The x axis's label (default `frequency [Hz]`).
    pub x_label: Option<&'a str>,
}

/// Runs `files` on a second thread while `plots` runs on this one, so that a long spectrum's
/// CSV (formatted on every core) and its plots overlap; then the first error (the files'
/// first), or the plots' result.
pub fn files_alongside<P>(
    files: impl FnOnce() -> Result<()> + Send,
    plots: impl FnOnce() -> Result<P>,
) -> Result<P> {
    std::thread::scope(|scope| {
        let written = scope.spawn(files);
        let plotted = plots();
        match written.join() {
            Ok(written) => written.and(plotted),
            Err(panic) => std::panic::resume_unwind(panic),
        }
    })
}

/// Plots a spectrum (both scales) into `<stem>_linear` and `<stem>_log` PNG and SVG files.
pub fn plot_both_scales(
    dir: &Path,
    stem: &str,
    title: &str,
    unit: Option<&str>,
    s: &Spectrum,
    decorations: &Decorations<'_>,
) -> Result<Vec<String>> {
    let y_label = match unit {
        Some(u) => format!("amplitude [{u}]"),
        None => "amplitude".to_string(),
    };
    let freqs = s.frequencies();
    let mut files = Vec::new();
    let scales: &[(bool, &str)] = if decorations.log_only {
        &[(true, "log")]
    } else {
        &[(false, "linear"), (true, "log")]
    };
    for &(log_y, scale) in scales {
        // Each plot is a step: a signal stops the command before the next.
        crate::interrupt::check()?;
        let name = format!("{stem}_{scale}");
        let plot = SpectrumPlot {
            title,
            x_label: decorations.x_label.unwrap_or("frequency [Hz]"),
            y_label: &y_label,
            frequencies: &freqs,
            amplitudes: &s.amplitude,
            log_y,
            band: decorations.band,
            markers: decorations.markers,
            legend: decorations.legend,
        };
        write_spectrum_plot(
            &plot,
            &dir.join(format!("{name}.png")),
            &dir.join(format!("{name}.svg")),
        )?;
        files.push(format!("{name}.png"));
        files.push(format!("{name}.svg"));
    }
    Ok(files)
}

/// Runs `hdvib spectrum`.
pub fn run(args: &SpectrumArgs) -> Result<()> {
    let signal = args.signal.read()?;
    let window = args.signal.window()?;
    let bands = args
        .band
        .iter()
        .map(|b| parse_band(b, signal.sample_rate))
        .collect::<Result<Vec<_>>>()?;
    let staging = args.out.staging(&[&args.signal.file])?;
    let dir = staging.dir();
    let s = spectrum_of(&signal.samples, signal.sample_rate, window, args.welch).map_err(|e| {
        match e {
            // The segment is the --welch value.
            SignalError::Parameter {
                name: "segment_length",
                value,
                expected,
            } => anyhow!("--welch {value}: {expected}"),
            SignalError::SegmentTooLong { segment, record } => anyhow!(
                "--welch {segment}: longer than the record of {record} samples in {}",
                args.signal.file.display()
            ),
            other => anyhow!("{}: {other}", args.signal.file.display()),
        }
    })?;
    let title = format!(
        "{} ({}), {} window",
        args.signal.file.display(),
        signal.channel,
        window
    );
    let mut files = vec![
        json!({"name": "spectrum.csv", "holds": "one-sided amplitude spectrum: frequency_hz, amplitude (a sinusoid of amplitude A reads A)"}),
        json!({"name": "spectrum.npy", "holds": "the same as float64, shape (bins, 2)"}),
        json!({"name": "peaks.csv", "holds": "detected peaks (refined frequency and amplitude, noise floor, height and prominence in dB)"}),
    ];
    // The tables need no peaks: they are written while the peaks are found and plotted.
    let (peaks, plots) = files_alongside(
        || write_spectrum_files(dir, "spectrum", &s, true),
        || {
            let peaks = find_peaks(&s, &PeakOptions::default());
            let plots = plot_both_scales(
                dir,
                "spectrum",
                &title,
                signal.unit.as_deref(),
                &s,
                &Decorations::default(),
            )?;
            Ok((peaks, plots))
        },
    )?;
    write_peaks(dir, &peaks)?;
    let wide: Vec<String> = peaks
        .iter()
        .filter(|p| hdvib::signal::wider_than_one_line(&s, p))
        .map(|p| format!("{:.3} Hz", p.frequency))
        .collect();
    if !wide.is_empty() {
        eprintln!(
            "warning: {} peaks are wider than one line of the {window} window (lines the record \
             does not resolve, read as one: their frequency and amplitude are the combination's): {}{}",
            wide.len(),
            wide.iter().take(10).cloned().collect::<Vec<_>>().join(", "),
            if wide.len() > 10 { ", ..." } else { "" }
        );
    }
    for f in plots {
        files.push(json!({"name": f, "holds": "the whole spectrum"}));
    }
    for (lo, hi) in bands {
        // Each zoom is a step (hundreds of them may be asked for): a signal stops here.
        crate::interrupt::check()?;
        let stem = format!("zoom_{lo}_{hi}");
        let points = (((hi - lo) / s.frequency_step) * 8.0)
            .ceil()
            .clamp(16.0, 1.0e6) as usize;
        let zoom = zoom_spectrum(
            &signal.samples,
            signal.sample_rate,
            lo,
            hi,
            points,
            window,
            Detrend::Mean,
        )?;
        write_spectrum_files(dir, &stem, &zoom, true)?;
        files.push(json!({"name": format!("{stem}.csv"), "holds": format!("the spectrum on a grid of {} Hz over {lo}..{hi} Hz (chirp-z)", zoom.frequency_step)}));
        files.push(json!({"name": format!("{stem}.npy"), "holds": "the same as float64, shape (points, 2)"}));
        for f in plot_both_scales(
            dir,
            &stem,
            &title,
            signal.unit.as_deref(),
            &zoom,
            &Decorations {
                band: Some((lo, hi)),
                ..Default::default()
            },
        )? {
            files.push(json!({"name": f, "holds": format!("the zoom of {lo}..{hi} Hz")}));
        }
    }
    files.push(json!({"name": "run.json", "holds": "this manifest"}));
    let manifest = Manifest::new("spectrum").extend(json!({
        "input": args.signal.file.display().to_string(),
        "channel": signal.channel,
        "unit": signal.unit,
        "sample_rate": signal.sample_rate,
        "samples": signal.samples.len(),
        "window": window.to_string(),
        "welch_segment": args.welch,
        "frequency_step": s.frequency_step,
        "peaks": peaks.len(),
        "files": files,
    }));
    write_json(&dir.join("run.json"), &manifest.into_value())?;
    crate::interrupt::commit(staging)
}
