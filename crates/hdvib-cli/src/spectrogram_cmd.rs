//! `hdvib spectrogram`: the STFT of a signal, plotted against time and, given the input shaft's
//! speed, against rpm with the drive's order lines drawn over it (a Campbell map).

use std::f64::consts::PI;

use std::path::Path;

use anyhow::{anyhow, bail, Result};
use clap::Args;
use hdvib::analysis::order_lines;
use hdvib::features::{Family, FeatureOptions};
use hdvib::kinematics::FixedPart;
use hdvib::signal::{stft, SignalError, Stft, StftOptions, StftPadding, STFT_MAX_VALUES};
use hdvib_io::manifest::{file, Manifest};
use hdvib_io::write::{write_csv_table, write_json, write_npy};
use serde_json::json;

use crate::analyze_cmd::group;
use crate::args::OutArgs;
use crate::features_cmd::DriveArgs;
use crate::plot::{write_heat_map, HeatLine, HeatMap};
use crate::run_defaults::RunDefaults;
use crate::shaft::ShaftArgs;
use crate::spectrum_cmd::SignalArgs;

/// The dynamic range of the plots, dB below the largest amplitude.
const RANGE_DB: f64 = 80.0;

/// Arguments of `hdvib spectrogram`.
#[derive(Debug, Args)]
pub struct SpectrogramArgs {
    #[command(flatten)]
    pub signal: SignalArgs,
    /// Samples per segment (bins of fs/N Hz; default 4096, or the record if shorter).
    #[arg(long, value_name = "N")]
    pub segment: Option<usize>,
    /// Overlap of consecutive segments, a fraction of the segment in [0, 1).
    #[arg(long, value_name = "F", default_value_t = 0.75)]
    pub overlap: f64,
    #[command(flatten)]
    pub shaft: ShaftArgs,
    #[command(flatten)]
    pub drive: DriveArgs,
    /// Highest even carrier order n whose lines C0, C-, C+ are drawn on the Campbell map.
    #[arg(long, value_name = "N", default_value_t = 6)]
    pub orders: u32,
    /// Highest frequency kept and plotted, Hz (default: half the sample rate).
    #[arg(long, value_name = "HZ")]
    pub max_hz: Option<f64>,
    #[command(flatten)]
    pub out: OutArgs,
}

/// The STFT options of the arguments, checked against a record of `samples` samples.
fn options(
    args: &SpectrogramArgs,
    samples: usize,
    window: hdvib::signal::Window,
) -> Result<StftOptions> {
    let n = args.segment.unwrap_or(samples.min(4096));
    if n == 0 || n > samples {
        bail!(
            "--segment {n}: must be 1 to {samples} samples (the record of {})",
            args.signal.file.display()
        );
    }
    let f = args.overlap;
    if !(f.is_finite() && (0.0..1.0).contains(&f)) {
        bail!("--overlap {f}: must be a fraction of the segment in [0, 1), e.g. 0.75");
    }
    let overlap = ((f * n as f64).round() as usize).min(n - 1);
    Ok(StftOptions {
        overlap,
        window,
        padding: StftPadding::Inside,
        ..StftOptions::new(n)
    })
}

/// Runs `hdvib spectrogram`.
pub fn run(args: &SpectrogramArgs) -> Result<()> {
    let mut run = RunDefaults::of(&args.signal.file)?;
    let teeth = args.drive.teeth(&mut run)?;
    let fixed = args.drive.fixed(&mut run);
    let signal = args.signal.read()?;
    let window = args.signal.window()?;
    let fs = signal.sample_rate;
    let max_hz = args.max_hz.unwrap_or(fs / 2.0);
    if !(max_hz.is_finite() && max_hz > 0.0 && max_hz <= fs / 2.0) {
        bail!(
            "--max-hz {max_hz}: must be above 0 and at most half the sample rate, {} Hz",
            fs / 2.0
        );
    }
    if args.orders > 1000 {
        bail!("--orders {}: must be at most 1000", args.orders);
    }
    let options = options(args, signal.samples.len(), window)?;
    let shaft = if args.shaft.given() {
        Some(args.shaft.angle(&args.signal, &signal)?)
    } else {
        None
    };
    let staging = args.out.staging(&crate::args::given([
        Some(args.signal.file.as_path()),
        args.shaft.tacho.as_deref().map(Path::new),
    ]))?;
    let dir = staging.dir();
    let z = stft(&signal.samples, fs, &options).map_err(|e| match e {
        SignalError::TooLarge { .. } => anyhow!(
            "--segment {} --overlap {}: {e} (at most {STFT_MAX_VALUES})",
            options.segment_length,
            args.overlap
        ),
        other => anyhow!("{}: {other}", args.signal.file.display()),
    })?;
    crate::interrupt::check()?;
    // After the last step that can fail: a failure prints its one line only.
    run.report();
    let bins = ((max_hz / z.frequency_step).floor() as usize + 1).min(z.bins);
    let amplitudes = kept_amplitudes(&z, bins);
    let times = z.times();
    let frequencies: Vec<f64> = (0..bins).map(|k| z.frequency(k)).collect();
    write_npy(&dir.join("spectrogram.npy"), &amplitudes, bins)?;
    write_csv_table(
        &dir.join("frequencies.csv"),
        &["frequency_hz"],
        frequencies.iter().map(|f| [format!("{f}")]),
    )?;
    let rpm = shaft.as_ref().map(|s| segment_rpm(&z, &s.angle));
    match &rpm {
        Some(rpm) => write_csv_table(
            &dir.join("times.csv"),
            &["segment", "time_s", "rpm"],
            times
                .iter()
                .zip(rpm)
                .enumerate()
                .map(|(s, (t, r))| [s.to_string(), format!("{t}"), format!("{r}")]),
        )?,
        None => write_csv_table(
            &dir.join("times.csv"),
            &["segment", "time_s"],
            times
                .iter()
                .enumerate()
                .map(|(s, t)| [s.to_string(), format!("{t}")]),
        )?,
    }
    crate::interrupt::check()?;
    let top = amplitudes.iter().cloned().fold(0.0, f64::max);
    let db: Vec<f64> = amplitudes
        .iter()
        .map(|a| {
            if top > 0.0 && *a > 0.0 {
                (20.0 * (a / top).log10()).max(-RANGE_DB)
            } else {
                -RANGE_DB
            }
        })
        .collect();
    let title = format!(
        "{} ({}): STFT, {} samples per segment, {} window",
        args.signal.file.display(),
        signal.channel,
        options.segment_length,
        window
    );
    let value_label = "amplitude [dB re max]";
    write_heat_map(
        &HeatMap {
            title: &title,
            x_label: "time [s]",
            y_label: "frequency [Hz]",
            value_label,
            columns: &times,
            rows: &frequencies,
            values: &db,
            range: (-RANGE_DB, 0.0),
            lines: &[],
        },
        &dir.join("spectrogram.png"),
        &dir.join("spectrogram.svg"),
    )?;
    let mut files = vec![
        file(
            "spectrogram.npy",
            "amplitude of each segment (rows) and bin (columns), float64, shape (segments, bins): a sinusoid of amplitude A on a bin reads A",
        ),
        file("times.csv", "segment, time_s (its centre), rpm (its mean input speed, with a speed source)"),
        file("frequencies.csv", "frequency_hz of each column of spectrogram.npy"),
        file("spectrogram.png", "the amplitude against time and frequency, dB re its largest"),
        file("spectrogram.svg", "the same as SVG"),
    ];
    if let Some(rpm) = &rpm {
        crate::interrupt::check()?;
        let lines = order_line_set(args, (teeth, fixed), rpm, max_hz);
        write_heat_map(
            &HeatMap {
                title: &format!("{title}, against the input speed"),
                x_label: "input speed [rpm]",
                y_label: "frequency [Hz]",
                value_label,
                columns: rpm,
                rows: &frequencies,
                values: &db,
                range: (-RANGE_DB, 0.0),
                lines: &lines,
            },
            &dir.join("campbell.png"),
            &dir.join("campbell.svg"),
        )?;
        files.push(file(
            "campbell.png",
            "the amplitude against input speed and frequency (each segment at its mean speed), the carriers' order lines f = order × rpm / 60 drawn over it",
        ));
        files.push(file("campbell.svg", "the same as SVG"));
    }
    files.push(file("run.json", "this manifest"));
    let manifest = Manifest::new("spectrogram").extend(json!({
        "input": args.signal.file.display().to_string(),
        "channel": signal.channel,
        "unit": signal.unit,
        "sample_rate": fs,
        "samples": signal.samples.len(),
        "window": window.to_string(),
        "segment": options.segment_length,
        "overlap": options.overlap,
        "segments": z.segments,
        "bins": bins,
        "frequency_step": z.frequency_step,
        "shaft": shaft.as_ref().map(|s| s.source.clone()),
        "teeth": format!("{},{}", teeth.0, teeth.1),
        "files": files,
    }));
    write_json(&dir.join("run.json"), &manifest.into_value())?;
    crate::interrupt::commit(staging)
}

/// The amplitudes of the first `bins` bins of every segment, segment by segment.
fn kept_amplitudes(z: &Stft, bins: usize) -> Vec<f64> {
    (0..z.segments)
        .flat_map(|s| (0..bins).map(move |k| (s, k)))
        .map(|(s, k)| z.amplitude(s, k))
        .collect()
}

/// The mean input speed over each segment, rpm (magnitude), from the angle.
fn segment_rpm(z: &Stft, angle: &[f64]) -> Vec<f64> {
    let n = z.segment_length;
    (0..z.segments)
        .map(|s| {
            let (a, b) = (s * z.hop, s * z.hop + n - 1);
            if b == a {
                return 0.0;
            }
            let seconds = (b - a) as f64 / z.sample_rate;
            60.0 * (angle[b] - angle[a]).abs() / (2.0 * PI * seconds)
        })
        .collect()
}

/// The carriers' order lines `f = order · rpm / 60` over the speeds seen, up to `max_hz`.
fn order_line_set(
    args: &SpectrogramArgs,
    (teeth, fixed): ((u32, u32), FixedPart),
    rpm: &[f64],
    max_hz: f64,
) -> Vec<HeatLine> {
    let lines = order_lines(
        teeth,
        fixed,
        FeatureOptions {
            max_order: args.orders,
            sidebands: 0,
            mesh_harmonics: 0,
        },
    );
    let lo = rpm.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = rpm.iter().cloned().fold(0.0, f64::max);
    lines
        .lines
        .iter()
        .filter(|l| {
            matches!(
                l.family,
                Family::CarrierInput | Family::CarrierMinus | Family::CarrierPlus
            )
        })
        .map(|l| {
            let end = hi.min(max_hz * 60.0 / l.hz);
            HeatLine {
                points: vec![(lo, l.hz * lo / 60.0), (end, l.hz * end / 60.0)],
                label: if l.family == Family::CarrierInput {
                    format!("{}", l.n)
                } else {
                    String::new()
                },
                group: group(l.family),
            }
        })
        .collect()
}
