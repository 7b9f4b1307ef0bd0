//! `hdvib speed`: the instantaneous input speed of a record without a tachometer
//! (hdvib::diagnostics::speed_track, docs/model.md §17.3).

use anyhow::{anyhow, Result};
use clap::Args;
use hdvib::diagnostics::speed_track::{
    estimate_speed_profile, SpeedError, SpeedOptions, SpeedProfile,
};
use hdvib::signal::{stft, Detrend, StftOptions};
use hdvib_io::manifest::{file, Manifest};
use hdvib_io::write::{write_csv_table, write_json};
use serde_json::json;

use crate::args::MaybeOutArgs;
use crate::plot::{write_heat_map, HeatLine, HeatMap};
use crate::spectrum_cmd::SignalArgs;

/// The dynamic range of the plot, dB below its largest amplitude.
const RANGE_DB: f64 = 80.0;

/// Arguments of `hdvib speed`.
#[derive(Debug, Args)]
pub struct SpeedArgs {
    #[command(flatten)]
    pub signal: SignalArgs,
    /// The order K of the input frequency to follow (its line is at K × rpm / 60 Hz). Default 2:
    /// the drive's carrier C0 with n = 2.
    #[arg(long, value_name = "K")]
    pub order: Option<f64>,
    /// The frequency near which the order starts, Hz (default: the strongest ridge below
    /// --max-hz).
    #[arg(long, value_name = "HZ")]
    pub near: Option<f64>,
    /// Upper edge of the ridge search, Hz (default 4 × --near, else 1000 Hz).
    #[arg(long, value_name = "HZ")]
    pub max_hz: Option<f64>,
    /// Lower edge of the ridge search, Hz (default --near / 4, else two bins).
    #[arg(long, value_name = "HZ")]
    pub min_hz: Option<f64>,
    /// Samples per STFT segment (default: the largest power of two within 0.2 s).
    #[arg(long, value_name = "N")]
    pub segment: Option<usize>,
    /// Jump penalty of the ridge, nepers per bin² between segments (default 1).
    #[arg(long, value_name = "L")]
    pub penalty: Option<f64>,
    /// Bandwidth of the phase demodulation, Hz, its −6 dB point (default one STFT bin).
    #[arg(long, value_name = "HZ")]
    pub bandwidth: Option<f64>,
    /// The wrong-harmonic guard: a line at 1/2, 1/3 or 1/4 of the ridge at least this fraction
    /// of its amplitude is taken for the order (default 0.01; 0 turns it off).
    #[arg(long, value_name = "R")]
    pub guard: Option<f64>,
    /// Print JSON: {"time_s": [...], "rpm": [...], "order", "order_hz": [...], "amplitude":
    /// [...], "ridge_hz": [...], "prominence_db", "guard_moved", "segment", "hop",
    /// "jump_penalty", "bandwidth_hz", "band_hz"}.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub out: MaybeOutArgs,
}

/// What `--json` prints and speed.json holds: `time_s` and `rpm` first.
fn report(p: &SpeedProfile, unit: Option<&str>) -> serde_json::Value {
    json!({
        "time_s": p.time_s,
        "rpm": p.rpm,
        "order": p.order,
        "order_hz": p.order_hz,
        "amplitude": p.amplitude,
        "amplitude_unit": unit,
        "ridge_hz": p.ridge_hz,
        "prominence_db": p.prominence_db,
        "guard_moved": p.guard_moved,
        "segment": p.segment_length,
        "hop": p.hop,
        "jump_penalty": p.jump_penalty,
        "bandwidth_hz": p.bandwidth_hz,
        "band_hz": p.band_hz,
    })
}

/// Runs `hdvib speed`.
pub fn run(args: &SpeedArgs) -> Result<()> {
    let signal = args.signal.read()?;
    let window = args.signal.window()?;
    let options = SpeedOptions {
        order: args.order,
        near_hz: args.near,
        min_hz: args.min_hz,
        max_hz: args.max_hz,
        segment_length: args.segment,
        jump_penalty: args.penalty,
        bandwidth_hz: args.bandwidth,
        guard_ratio: args.guard,
        window: Some(window),
        ..Default::default()
    };
    let staging = args
        .out
        .staging(&crate::args::given([Some(args.signal.file.as_path())]))?;
    let profile =
        estimate_speed_profile(&signal.samples, signal.sample_rate, &options).map_err(|e| {
            let file = args.signal.file.display();
            match &e {
                SpeedError::Parameter {
                    name,
                    value,
                    expected,
                } => {
                    let flag = match *name {
                        "order" => "--order",
                        "near_hz" => "--near",
                        "segment_length" => "--segment",
                        "jump_penalty" => "--penalty",
                        "bandwidth_hz" => "--bandwidth",
                        _ => "--min-hz/--max-hz",
                    };
                    anyhow!("{file}: {flag} {value}: {expected}")
                }
                _ => anyhow!("{file}: {e}"),
            }
        })?;
    crate::interrupt::check()?;
    if let Some(q) = profile.guard_moved {
        eprintln!(
            "note: the strongest ridge was a harmonic: followed the line at {} of its frequency \
             as order {}",
            fraction(q),
            profile.order
        );
    }
    let value = report(&profile, signal.unit.as_deref());
    if args.json {
        crate::output::print(&format!("{}\n", serde_json::to_string_pretty(&value)?))?;
    } else {
        crate::output::print(&table(&profile))?;
    }
    let Some(staging) = staging else {
        return Ok(());
    };
    let dir = staging.dir();
    write_csv_table(
        &dir.join("speed.csv"),
        &["time_s", "rpm"],
        profile
            .time_s
            .iter()
            .zip(&profile.rpm)
            .map(|(t, r)| [format!("{t}"), format!("{r}")]),
    )?;
    write_json(&dir.join("speed.json"), &value)?;
    crate::interrupt::check()?;
    plot(args, &signal, &profile, window, dir)?;
    let files = vec![
        file(
            "speed.csv",
            "time_s, rpm: the estimated input speed at each STFT segment's centre (the format of operation.speed's table_file and of orders --speed)",
        ),
        file("speed.json", "what --json prints"),
        file(
            "speed.png",
            "the spectrogram (dB re its largest) with the followed order's frequency drawn over it",
        ),
        file("speed.svg", "the same as SVG"),
        file("run.json", "this manifest"),
    ];
    let manifest = Manifest::new("speed").extend(json!({
        "input": args.signal.file.display().to_string(),
        "channel": signal.channel,
        "unit": signal.unit,
        "sample_rate": signal.sample_rate,
        "samples": signal.samples.len(),
        "window": window.to_string(),
        "order": profile.order,
        "near_hz": args.near,
        "segment": profile.segment_length,
        "hop": profile.hop,
        "jump_penalty": profile.jump_penalty,
        "bandwidth_hz": profile.bandwidth_hz,
        "band_hz": profile.band_hz,
        "guard_moved": profile.guard_moved,
        "prominence_db": profile.prominence_db,
        "files": files,
    }));
    write_json(&dir.join("run.json"), &manifest.into_value())?;
    crate::interrupt::commit(staging)
}

/// `1/2`, `1/3`, `1/4`.
fn fraction(q: f64) -> String {
    format!("1/{}", (1.0 / q).round())
}

/// The speed as a table: time, rpm, the order's frequency and amplitude.
fn table(p: &SpeedProfile) -> String {
    use std::fmt::Write;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "order {} followed ({} dB over the floor), {} values every {} s",
        p.order,
        (p.prominence_db * 10.0).round() / 10.0,
        p.time_s.len(),
        p.hop as f64 / p.sample_rate
    );
    let _ = writeln!(
        t,
        "{:>10} {:>10} {:>12} {:>12}",
        "time_s", "rpm", "order_hz", "amplitude"
    );
    for i in 0..p.time_s.len() {
        let _ = writeln!(
            t,
            "{:>10.4} {:>10.2} {:>12.4} {:>12.4e}",
            p.time_s[i], p.rpm[i], p.order_hz[i], p.amplitude[i]
        );
    }
    t
}

/// speed.png/.svg: the spectrogram up to above the followed order, the order's frequency over it.
fn plot(
    args: &SpeedArgs,
    signal: &hdvib_io::read::Signal,
    p: &SpeedProfile,
    window: hdvib::signal::Window,
    dir: &std::path::Path,
) -> Result<()> {
    let fs = signal.sample_rate;
    let options = StftOptions {
        overlap: p.segment_length - p.hop,
        window,
        detrend: Detrend::Mean,
        ..StftOptions::new(p.segment_length)
    };
    let z = stft(&signal.samples, fs, &options)
        .map_err(|e| anyhow!("{}: {e}", args.signal.file.display()))?;
    let top_hz = p.order_hz.iter().cloned().fold(0.0, f64::max);
    let max_hz = (2.0 * top_hz).max(p.band_hz[1]).min(fs / 2.0);
    let bins = ((max_hz / z.frequency_step).floor() as usize + 1).min(z.bins);
    let amplitudes: Vec<f64> = (0..z.segments)
        .flat_map(|s| (0..bins).map(move |k| (s, k)))
        .map(|(s, k)| z.amplitude(s, k))
        .collect();
    let largest = amplitudes.iter().cloned().fold(0.0, f64::max);
    let db: Vec<f64> = amplitudes
        .iter()
        .map(|a| {
            if largest > 0.0 && *a > 0.0 {
                (20.0 * (a / largest).log10()).max(-RANGE_DB)
            } else {
                -RANGE_DB
            }
        })
        .collect();
    let frequencies: Vec<f64> = (0..bins).map(|k| z.frequency(k)).collect();
    let line = HeatLine {
        points: p
            .time_s
            .iter()
            .copied()
            .zip(p.order_hz.iter().copied())
            .collect(),
        label: format!("order {}", p.order),
        group: 0,
    };
    write_heat_map(
        &HeatMap {
            title: &format!(
                "{} ({}): order {} followed, {} to {} rpm",
                args.signal.file.display(),
                signal.channel,
                p.order,
                p.rpm.iter().cloned().fold(f64::INFINITY, f64::min).round(),
                p.rpm.iter().cloned().fold(0.0, f64::max).round()
            ),
            x_label: "time [s]",
            y_label: "frequency [Hz]",
            value_label: "amplitude [dB re max]",
            columns: &z.times(),
            rows: &frequencies,
            values: &db,
            range: (-RANGE_DB, 0.0),
            lines: &[line],
        },
        &dir.join("speed.png"),
        &dir.join("speed.svg"),
    )
}
