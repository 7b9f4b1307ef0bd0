//! `hdvib indicators`: RMS, peak, crest factor, kurtosis, skewness, and the sideband ratios of the
//! drive's carriers.

use anyhow::{anyhow, Result};
use clap::Args;
use hdvib::analysis::{condition_indicators, AnalysisError, IndicatorReport};
use hdvib::features::{feature_lines, FeatureOptions, FeatureSet};
use hdvib::signal::SignalError;

use crate::envelope_cmd::MatchArgs;
use crate::output;
use crate::run_defaults::RunDefaults;
use crate::spectrum_cmd::SignalArgs;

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
    /// Print JSON: {"samples", "mean", "rms", "peak", "crest_factor", "kurtosis", "skewness",
    /// "sideband_ratios": [{"family", "n", "carrier_hz", "carrier_amplitude", "sidebands_found",
    /// "amplitude_ratio", "energy_ratio"}], "tolerance_hz", "amplitude_unit"}.
    #[arg(long)]
    pub json: bool,
}

/// Runs `hdvib indicators`.
pub fn run(args: &IndicatorsArgs) -> Result<()> {
    let mut run = RunDefaults::of(&args.signal.file)?;
    let drive = args.drive.drive(&mut run)?;
    let lines = match drive.map(|d| d.kinematics) {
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
    // After the last step that can fail: a failure prints its one line only.
    run.report();
    report.amplitude_unit = signal.unit;
    if let Some(note) = &report.unresolved {
        eprintln!("warning: {note}");
    }
    output::report(args.json, &report, table)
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
