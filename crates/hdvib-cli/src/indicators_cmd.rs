//! `hdvib indicators`: RMS, peak, crest factor, kurtosis, skewness, and the sideband ratios of the
//! drive's carriers; with `--shaft`, the gear condition indicators of the shaft's TSA
//! (docs/model.md §17.2).

use std::path::PathBuf;

use anyhow::{anyhow, Result};
use clap::Args;
use hdvib::analysis::{condition_indicators, AnalysisError, IndicatorReport};
use hdvib::features::{feature_lines, FeatureOptions, FeatureSet};
use hdvib::signal::SignalError;

use hdvib::diagnostics::gear_metrics::{gear_metrics, GearMetrics, GearMetricsOptions};
use hdvib::diagnostics::tsa::ShaftTsa;

use crate::envelope_cmd::MatchArgs;
use crate::output;
use crate::run_defaults::RunDefaults;
use crate::shaft::ShaftArgs;
use crate::spectrum_cmd::SignalArgs;
use crate::tsa_cmd::{AverageArgs, ShaftArg};

/// Arguments of `hdvib indicators`.
#[derive(Debug, Args)]
pub struct IndicatorsArgs {
    #[command(flatten)]
    pub signal: SignalArgs,
    #[command(flatten)]
    pub drive: MatchArgs,
    /// Sidebands ±k·fc of each carrier summed in its ratio.
    #[arg(long, value_name = "K", default_value_t = hdvib::analysis::DEFAULT_SIDEBANDS)]
    pub sidebands: u32,
    /// Also the gear metrics of this shaft's time-synchronous average (as `hdvib tsa`; the
    /// input angle from --angle-channel, --tacho/--ppr, --rpm, or an hdvib run's w.angle).
    #[arg(long = "shaft", value_enum, value_name = "SHAFT")]
    pub which: Option<ShaftArg>,
    /// Channel of FILE holding the input shaft's angle, rad, unwrapped (with --shaft).
    #[arg(long, value_name = "C", requires = "which", conflicts_with = "tacho")]
    pub angle_channel: Option<String>,
    /// Tacho pulse train of the input shaft: a channel of FILE or a file of its own (with
    /// --shaft and --ppr).
    #[arg(long, value_name = "FILE_OR_CHANNEL", requires_all = ["which", "ppr"])]
    pub tacho: Option<String>,
    /// Tacho pulses per revolution of the input shaft.
    #[arg(long, value_name = "N", requires = "tacho")]
    pub ppr: Option<u32>,
    /// Without a tachometer: the input speed estimated from the record itself (as `hdvib
    /// speed`), with --shaft.
    #[arg(long, requires = "which", conflicts_with_all = ["angle_channel", "tacho"])]
    pub estimate_speed: bool,
    #[command(flatten)]
    pub average: AverageArgs,
    /// An earlier record of the same run, for NA4's and NB4's run-ensemble normalisation: the
    /// directory `hdvib tsa --out DIR` wrote for it (its tsa.json; same shaft and points per
    /// revolution), or that tsa.json. Repeatable, oldest first; the record FILE is the newest.
    #[arg(long, value_name = "DIR", requires = "which")]
    pub history: Vec<PathBuf>,
    /// Print JSON: {"samples", "mean", "rms", "peak", "crest_factor", "kurtosis", "skewness",
    /// "sideband_ratios": [{"family", "n", "carrier_hz", "carrier_amplitude", "sidebands_found",
    /// "amplitude_ratio", "energy_ratio"}], "tolerance_hz", "amplitude_unit"}; with --shaft also
    /// "fm0", "fm4", "m6a", "m8a", "na4", "nb4", "er", "sideband_index",
    /// "sideband_level_factor" (null where undefined) and "tsa": {"shaft", "revolutions",
    /// "points_per_rev", "rms", "kurtosis", "crest_factor", "peak", "peak_to_peak",
    /// "sideband_order", "nb4_band", "records", "notes"}.
    #[arg(long)]
    pub json: bool,
}

/// The TSAs of the earlier records of `--history`.
fn history(paths: &[PathBuf]) -> Result<Vec<Vec<f64>>> {
    paths
        .iter()
        .map(|p| {
            let file = if p.is_dir() {
                p.join("tsa.json")
            } else {
                p.clone()
            };
            let text = hdvib_io::text::read_text(&file, hdvib_io::text::TABLE_TEXT_LIMIT)
                .map_err(|e| anyhow!("--history {}: {e}", file.display()))?;
            let v: serde_json::Value = serde_json::from_str(&text)
                .map_err(|e| anyhow!("--history {}: not JSON: {e}", file.display()))?;
            v.get("tsa")
                .and_then(|t| t.as_array())
                .and_then(|a| a.iter().map(|x| x.as_f64()).collect::<Option<Vec<f64>>>())
                .ok_or_else(|| {
                    anyhow!(
                        "--history {}: no \"tsa\" array of numbers: give the tsa.json (or its \
                         directory) that `hdvib tsa --out` wrote",
                        file.display()
                    )
                })
        })
        .collect()
}

/// Runs `hdvib indicators`.
pub fn run(args: &IndicatorsArgs) -> Result<()> {
    let mut run = RunDefaults::of(&args.signal.file)?;
    let drive = match args.drive.drive(&mut run) {
        // With --shaft, --rpm alone gives the shaft's speed (the drive's teeth default to the
        // built-in 200,202, as `hdvib tsa`'s): no carriers to match.
        Err(_) if args.which.is_some() && args.drive.teeth.is_none() => None,
        other => other?,
    };
    let lines = match drive.as_ref().map(|d| d.kinematics) {
        Some(k) => {
            let options = FeatureOptions {
                max_order: args.drive.orders,
                sidebands: args.sidebands,
                mesh_harmonics: 2,
            };
            options
                .validate()
                .map_err(|e| anyhow!("--orders/--sidebands: {e}"))?;
            Some(feature_lines(&k, options))
        }
        None => None,
    };
    let signal = args.signal.read()?;
    let window = args.signal.window()?;
    let indicators = |lines: Option<&FeatureSet>| {
        condition_indicators(
            &signal.samples,
            lines.map(|l| (signal.sample_rate, l)),
            window,
            args.drive.tolerance,
        )
    };
    let mut report = match indicators(lines.as_ref()) {
        // The run's drive, not asked for, that this record is too short to resolve: the
        // indicators without its sideband ratios, as without a run.
        Err(AnalysisError::Signal(e @ SignalError::TooShort { .. }))
            if lines.is_some() && !args.drive.given() =>
        {
            run.not_matched(&e.to_string());
            indicators(None)
        }
        other => other,
    }
    .map_err(|e| match e {
        AnalysisError::Option {
            value, expected, ..
        } => anyhow!("--tolerance {value}: {expected}"),
        other => anyhow!("{}: {other}", args.signal.file.display()),
    })?;
    let gear = match args.which {
        Some(which) => {
            let teeth = match drive.as_ref() {
                Some(d) => d.teeth,
                None => run
                    .teeth(args.drive.teeth.as_deref())?
                    .unwrap_or((200, 202)),
            };
            let fixed = match drive.as_ref() {
                Some(d) => d.fixed,
                None => run.fixed(args.drive.fixed),
            };
            let shaft_args = ShaftArgs {
                angle_channel: args.angle_channel.clone(),
                rpm_channel: None,
                tacho: args.tacho.clone(),
                ppr: args.ppr,
                rpm: args.drive.rpm,
                estimate_speed: args.estimate_speed,
            }
            .or_run(&mut run);
            let (a, _) = crate::tsa_cmd::average(
                &args.signal,
                &signal,
                &shaft_args,
                (teeth, fixed),
                which.into(),
                &args.average,
            )?;
            let earlier = history(&args.history)?;
            let refs: Vec<&[f64]> = earlier.iter().map(Vec::as_slice).collect();
            let m = gear_metrics(
                &a.tsa.average,
                &a.orders,
                &refs,
                &GearMetricsOptions::default(),
            )
            .map_err(|e| anyhow!("--history: {e}"))?;
            Some((a, m))
        }
        None => None,
    };
    // After the last step that can fail: a failure prints its one line only.
    run.report();
    report.amplitude_unit = signal.unit;
    if let Some(note) = &report.unresolved {
        eprintln!("warning: {note}");
    }
    match gear {
        None => output::report(args.json, &report, table),
        Some((a, m)) => {
            let value = hdvib_io::report::gear_indicators(&report, &a, &m);
            output::report(args.json, &value, |_| {
                let mut t = table(&report);
                t.push_str(&gear_table(&a, &m));
                t
            })
        }
    }
}

fn gear_table(a: &ShaftTsa, m: &GearMetrics) -> String {
    use std::fmt::Write;
    let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
    let mut t = String::new();
    let _ = writeln!(
        t,
        "TSA of the {} ({} revolutions, {} points): rms {:.6e}, kurtosis {:.4}, crest factor {:.4}",
        a.shaft, a.tsa.revolutions, a.tsa.points_per_rev, m.rms, m.kurtosis, m.crest_factor
    );
    let _ = writeln!(
        t,
        "FM0 {}  FM4 {}  M6A {}  M8A {}  NA4 {}  NB4 {}  ER {}  SI {}  SLF {} (Gaussian noise: \
         FM4 3, M6A 15, M8A 105; over {} records)",
        f(m.fm0),
        f(m.fm4),
        f(m.m6a),
        f(m.m8a),
        f(m.na4),
        f(m.nb4),
        f(m.er),
        f(m.sideband_index),
        f(m.sideband_level_factor),
        m.records
    );
    for n in &m.notes {
        let _ = writeln!(t, "note: {n}");
    }
    t
}

fn table(r: &IndicatorReport) -> String {
    use std::fmt::Write;
    let i = &r.indicators;
    let unit = r
        .amplitude_unit
        .as_deref()
        .map_or(String::new(), |u| format!(" {u}"));
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{} samples: rms {:.6e}{unit}, peak {:.6e}{unit}, crest factor {:.4}, kurtosis {:.4} \
         (3 for Gaussian noise), skewness {:.4}",
        i.samples, i.rms, i.peak, i.crest_factor, i.kurtosis, i.skewness
    );
    if !r.sideband_ratios.is_empty() {
        let _ = writeln!(
            t,
            "{:<6} {:>3} {:>13} {:>16} {:>5} {:>10} {:>10}",
            "family", "n", "carrier Hz", "amplitude", "found", "sum A/A0", "sum E/E0"
        );
        for s in &r.sideband_ratios {
            let _ = writeln!(
                t,
                "{:<6} {:>3} {:>13.4} {:>16.4e} {:>5} {:>10.4} {:>10.4}",
                s.family.name(),
                s.n,
                s.carrier_hz,
                s.carrier_amplitude,
                s.sidebands_found,
                s.amplitude_ratio,
                s.energy_ratio
            );
        }
    }
    t
}
