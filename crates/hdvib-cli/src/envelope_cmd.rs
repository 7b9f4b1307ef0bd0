//! `hdvib envelope`: the Hilbert envelope spectrum of a band (given, or the kurtogram's), its peaks
//! and their match to the drive's feature lines.

use std::path::Path;

use anyhow::{anyhow, bail, Result};
use clap::Args;
use hdvib::analysis::{
    analyze_envelope, envelope_features, kurtogram_level_for_faults, AnalysisError,
    EnvelopeAnalysis, EnvelopeBand, EnvelopeOptions, EnvelopeReport, Match,
};
use hdvib::features::FeatureSet;
use hdvib::kinematics::{FixedPart, Kinematics};
use hdvib::signal::{Kurtogram, SignalError, DEFAULT_TAPER};
use hdvib_io::manifest::{file, Manifest};
use hdvib_io::write::{write_csv_table, write_json};
use serde_json::json;

use crate::analyze_cmd::{hz_match_table, markers_of};
use crate::args::MaybeOutArgs;
use crate::fault_args::FaultArgs;
use crate::features_cmd::{positive_rpm, Fixed};
use crate::output;
use crate::plot::{markers_above_floor, write_heat_map, HeatMap};
use crate::run_defaults::RunDefaults;
use crate::spectrum_cmd::{
    parse_band, plot_both_scales, write_peaks, write_spectrum_files, Decorations, SignalArgs,
};

/// The drive whose lines are matched (`envelope`, `indicators`): given both its teeth and its
/// speed (by the flags, or by the analysed run's run.json); without them nothing is matched.
#[derive(Debug, Clone, Args)]
pub struct MatchArgs {
    /// Tooth counts of flexspline and circular spline, e.g. 200,202 (with --rpm; default: an
    /// hdvib run's, from its run.json).
    #[arg(long, value_name = "NF,NC")]
    pub teeth: Option<String>,
    /// Which part is fixed (default: an hdvib run's, else flexspline).
    #[arg(long, value_enum)]
    pub fixed: Option<Fixed>,
    /// Input speed, rpm (with --teeth): the drive's lines are matched (default: an hdvib run's
    /// constant speed).
    #[arg(long, value_name = "R")]
    pub rpm: Option<f64>,
    /// Highest order n of fn of the carriers matched.
    #[arg(long, value_name = "N", default_value_t = 10)]
    pub orders: u32,
    /// Matching tolerance, Hz (default: each peak's own, 4 standard deviations of its frequency
    /// uncertainty; docs/model.md §9.16).
    #[arg(long, value_name = "HZ")]
    pub tolerance: Option<f64>,
}

/// The drive that [`MatchArgs`] resolves to: its kinematics and tooth counts.
pub struct Drive {
    /// Its frequencies at the speed.
    pub kinematics: Kinematics,
    /// `(nf, nc)`.
    pub teeth: (u32, u32),
    /// The input speed, rpm.
    pub rpm: f64,
    /// The fixed part.
    pub fixed: FixedPart,
}

impl MatchArgs {
    /// Whether --teeth or --rpm is given (the drive is asked for, not only the run's).
    pub fn given(&self) -> bool {
        self.teeth.is_some() || self.rpm.is_some()
    }

    /// The drive, given --teeth and --rpm, or the run's (`run`) where they are left out; `None`
    /// if neither gives both.
    pub fn drive(&self, run: &mut RunDefaults) -> Result<Option<Drive>> {
        let rpm = run.rpm(self.rpm);
        if rpm.is_none() && self.teeth.is_none() {
            return Ok(None);
        }
        let teeth = run.teeth(self.teeth.as_deref())?;
        let ((nf, nc), rpm) = match (teeth, rpm) {
            (Some(t), Some(r)) => (t, r),
            (Some(_), None) => bail!("--teeth needs --rpm R: {}", run.why_not(true)),
            (None, _) => bail!("--rpm needs --teeth NF,NC: {}", run.why_not(false)),
        };
        let rpm = positive_rpm("--rpm", rpm)?;
        let fixed = run.fixed(self.fixed);
        Ok(Some(Drive {
            kinematics: Kinematics::new(nf, nc, fixed, Kinematics::rpm_to_hz(rpm)),
            teeth: (nf, nc),
            rpm,
            fixed,
        }))
    }
}

/// The lines an envelope spectrum of the signal `file` is matched against (none without a
/// drive): the drive's families and the faults' (of `--faults`, else of the run `file` itself,
/// if it is one) that an envelope of `channel` shows.
fn envelope_lines(
    args: &MatchArgs,
    drive: Option<&Drive>,
    faults: &FaultArgs,
    file: &Path,
    channel: &str,
) -> Result<Option<FeatureSet>> {
    let Some(d) = drive else {
        return Ok(None);
    };
    let k = &d.kinematics;
    let set = envelope_features(k, args.orders).map_err(|e| anyhow!("--orders: {e}"))?;
    let mut families = faults.families(Some(file), d.teeth, d.fixed)?;
    families.channel = hdvib::features::ChannelKind::of_name(channel);
    Ok(Some(set.with_lines(families.envelope_lines(k.input_hz))))
}

/// The anti-alias cutoff of the sensor (Hz) when `channel` is `sensor.acc` of the run `file`:
/// above it the record holds only the filter's leftovers and the ADC's quantisation.
fn sensor_cutoff(file: &Path, channel: &str) -> Result<Option<f64>> {
    if channel != "sensor.acc" {
        return Ok(None);
    }
    Ok(hdvib_io::read::run_config(file)?.and_then(|c| {
        (c.sensor.antialias_order > 0)
            .then_some(c.sensor.antialias_cutoff * c.simulation.sample_rate)
    }))
}

/// Arguments of `hdvib envelope`.
#[derive(Debug, Args)]
#[command(group = clap::ArgGroup::new("which").required(true).args(["band", "auto"]))]
pub struct EnvelopeArgs {
    #[command(flatten)]
    pub signal: SignalArgs,
    /// Demodulate the band LO:HI, Hz (its -6 dB edges; 0 <= LO < HI <= fs/2).
    #[arg(long, value_name = "LO:HI")]
    pub band: Option<String>,
    /// Demodulate the band of largest spectral kurtosis (the fast kurtogram); with fault lines,
    /// of the most impulsive bands the first whose envelope's strongest line is a fault's. The
    /// envelope's peaks are those below the band's width; when no band fits, a warning says why.
    #[arg(long)]
    pub auto: bool,
    /// Highest level of the kurtogram (default: log2(samples) - 7, at most 10).
    #[arg(long, value_name = "L", requires = "auto")]
    pub levels: Option<u32>,
    /// With --auto: choose among the bands that end at or below HZ (default: for a run's
    /// sensor.acc, its anti-alias cutoff; else the Nyquist frequency).
    #[arg(long, value_name = "HZ", requires = "auto")]
    pub max_hz: Option<f64>,
    /// Width of each raised-cosine edge of the band-pass, a fraction of the band.
    #[arg(long, value_name = "F", default_value_t = DEFAULT_TAPER)]
    pub taper: f64,
    #[command(flatten)]
    pub drive: MatchArgs,
    #[command(flatten)]
    pub faults: FaultArgs,
    /// Print JSON: {"band": [lo, hi], "taper_hz", "auto", "band_kurtosis", "band_warning" (with
    /// --auto: why no band was found, else null), "peaks": [{"hz",
    /// "amplitude"}] (strongest first), "matched", "unmatched", "tolerance_hz", "frequency_step",
    /// "amplitude_unit", "amplitude_convention"}.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub out: MaybeOutArgs,
}

/// An analysis error in the terms of the command line.
fn in_flags(file: &Path, e: AnalysisError) -> anyhow::Error {
    match e {
        AnalysisError::Signal(SignalError::Parameter {
            name: "levels",
            value,
            expected,
        }) => anyhow!("--levels {value}: {expected}"),
        AnalysisError::Signal(e @ SignalError::Band { .. }) => anyhow!("--band: {e}"),
        other => crate::analyze_cmd::in_flags(file, other),
    }
}

/// Runs `hdvib envelope`.
pub fn run(args: &EnvelopeArgs) -> Result<()> {
    let mut run = RunDefaults::of(&args.signal.file)?;
    let drive = args.drive.drive(&mut run)?;
    if drive.is_some() {
        run.faults(&args.faults);
    }
    let signal = args.signal.read()?;
    let mut lines = envelope_lines(
        &args.drive,
        drive.as_ref(),
        &args.faults,
        &args.signal.file,
        &signal.channel,
    )?;
    let options_for = |lines: Option<&FeatureSet>| -> Result<EnvelopeOptions> {
        let band = match &args.band {
            Some(text) => {
                let (low_hz, high_hz) = parse_band(text, signal.sample_rate)?;
                EnvelopeBand::Given { low_hz, high_hz }
            }
            None => EnvelopeBand::Auto {
                max_level: args.levels.or_else(|| {
                    lines.and_then(|set| kurtogram_level_for_faults(set, signal.sample_rate))
                }),
                max_hz: match args.max_hz {
                    Some(f) => Some(f),
                    None => sensor_cutoff(&args.signal.file, &signal.channel)?,
                },
            },
        };
        Ok(EnvelopeOptions {
            taper: args.taper,
            window: args.signal.window()?,
            tolerance_hz: args.drive.tolerance,
            ..EnvelopeOptions::new(band)
        })
    };
    let mut options = options_for(lines.as_ref())?;
    let staging = args.out.staging(&crate::args::given([
        Some(args.signal.file.as_path()),
        args.faults.faults.as_deref(),
    ]))?;
    let analysed = analyze_envelope(
        &signal.samples,
        signal.sample_rate,
        &options,
        lines.as_ref(),
    );
    let mut analysis = match analysed {
        // The run's drive, not asked for, that this record is too short to resolve: the
        // envelope without it, as without a run.
        Err(AnalysisError::Signal(e @ SignalError::TooShort { .. }))
            if lines.is_some() && !args.drive.given() =>
        {
            run.not_matched(&e.to_string());
            lines = None;
            options = options_for(None)?;
            analyze_envelope(&signal.samples, signal.sample_rate, &options, None)
        }
        other => other,
    }
    .map_err(|e| in_flags(&args.signal.file, e))?;
    crate::interrupt::check()?;
    // After the last step that can fail: a failure prints its one line only.
    run.report();
    if let Some(warning) = &analysis.report.band_warning {
        eprintln!("warning: --auto: {warning}");
    }
    analysis.report.amplitude_unit = signal.unit.clone();
    output::report(args.json, &analysis.report, table)?;
    if let Some(staging) = staging {
        let dir = staging.dir();
        let title = format!(
            "{} ({}): envelope of {:.1}..{:.1} Hz",
            args.signal.file.display(),
            signal.channel,
            analysis.report.band[0],
            analysis.report.band[1]
        );
        let mut files = vec![output::report_file(dir, "envelope.json", &analysis.report)?];
        files.extend(write_outputs(
            dir,
            &title,
            signal.unit.as_deref(),
            &analysis,
            lines.as_ref(),
        )?);
        files.push(file("run.json", "this manifest"));
        // The drive whose lines were matched, if any.
        let matched = lines.as_ref().and(drive.as_ref());
        let manifest = Manifest::new("envelope").extend(json!({
            "input": args.signal.file.display().to_string(),
            "channel": signal.channel,
            "unit": signal.unit,
            "sample_rate": signal.sample_rate,
            "samples": signal.samples.len(),
            "window": options.window.to_string(),
            "band": analysis.report.band,
            "auto": analysis.report.auto,
            "taper": args.taper,
            "teeth": matched.map(|d| format!("{},{}", d.teeth.0, d.teeth.1)),
            "rpm": matched.map(|d| d.rpm),
            "files": files,
        }));
        write_json(&dir.join("run.json"), &manifest.into_value())?;
        crate::interrupt::commit(staging)?;
    }
    Ok(())
}

/// Writes the envelope spectrum, its peaks, its plots with the matched lines marked and, with
/// --auto, the kurtogram; returns the manifest entries of the files.
fn write_outputs(
    dir: &Path,
    title: &str,
    unit: Option<&str>,
    analysis: &EnvelopeAnalysis,
    lines: Option<&FeatureSet>,
) -> Result<Vec<serde_json::Value>> {
    let (s, report) = (&analysis.spectrum, &analysis.report);
    write_spectrum_files(dir, "envelope_spectrum", s, true)?;
    write_peaks(dir, &analysis.peaks)?;
    let mut files = vec![
        file(
            "envelope_spectrum.csv",
            "one-sided amplitude spectrum of the band's Hilbert envelope (mean removed): frequency_hz, amplitude (an envelope 1 + m cos 2 pi fm t reads m at fm)",
        ),
        file("envelope_spectrum.npy", "the same as float64, shape (bins, 2)"),
        file("peaks.csv", "the peaks of the envelope spectrum (refined frequency and amplitude, noise floor, height and prominence in dB)"),
    ];
    // Only the matched lines are marked: the envelope holds few, and most listed lines are
    // carriers far above it; and of those only the lines above the envelope spectrum's floor.
    let markers = lines.map_or_else(Vec::new, |set| {
        markers_of(set.lines.iter().filter(|l| {
            report
                .matched
                .iter()
                .any(|m| m.family == l.family && m.n == l.n && m.k == l.k && m.m == l.m)
        }))
    });
    let markers = markers_above_floor(&s.frequencies(), &s.amplitude, &markers);
    // The envelope of a band holds frequencies up to the band's width.
    let top = (report.band[1] - report.band[0] + report.taper_hz).min(s.sample_rate / 2.0);
    for f in plot_both_scales(
        dir,
        "envelope_spectrum",
        title,
        unit,
        s,
        &Decorations {
            band: Some((0.0, top)),
            markers: &markers,
            ..Default::default()
        },
    )? {
        files.push(json!({"name": f, "holds": "the envelope spectrum up to the band's width, the matched lines marked"}));
    }
    if let Some(gram) = &analysis.kurtogram {
        write_json(&dir.join("kurtogram.json"), &serde_json::to_value(gram)?)?;
        write_kurtogram_csv(dir, gram)?;
        plot_kurtogram(dir, title, gram)?;
        files.push(file(
            "kurtogram.json",
            "the kurtogram: every level's bands and spectral kurtosis, and the band chosen",
        ));
        files.push(file(
            "kurtogram.csv",
            "level, bands, band, low_hz, high_hz, kurtosis: one row per band",
        ));
        files.push(file(
            "kurtogram.png",
            "the spectral kurtosis against frequency (columns) and level (rows)",
        ));
        files.push(file("kurtogram.svg", "the same as SVG"));
    }
    Ok(files)
}

/// Writes `kurtogram.csv`, one row per band.
fn write_kurtogram_csv(dir: &Path, gram: &Kurtogram) -> Result<()> {
    let rows = gram.levels.iter().flat_map(|l| {
        l.kurtosis.iter().enumerate().map(move |(i, k)| {
            let low = i as f64 * l.band_width_hz;
            [
                format!("{:.3}", l.level),
                l.bands.to_string(),
                i.to_string(),
                format!("{low}"),
                format!("{}", low + l.band_width_hz),
                format!("{k}"),
            ]
        })
    });
    Ok(write_csv_table(
        &dir.join("kurtogram.csv"),
        &["level", "bands", "band", "low_hz", "high_hz", "kurtosis"],
        rows,
    )?)
}

/// Draws the kurtogram as a heat map: each level's kurtosis on a common grid of the finest
/// level's band width (halved, so the 1/3 levels' bands land on it too).
fn plot_kurtogram(dir: &Path, title: &str, gram: &Kurtogram) -> Result<()> {
    crate::interrupt::check()?;
    let finest = gram.levels.iter().map(|l| l.bands).max().unwrap_or(1);
    let columns_n = 3 * finest;
    let step = gram.sample_rate / 2.0 / columns_n as f64;
    let columns: Vec<f64> = (0..columns_n).map(|c| (c as f64 + 0.5) * step).collect();
    let rows: Vec<f64> = gram.levels.iter().map(|l| l.level).collect();
    let mut values = Vec::with_capacity(columns_n * rows.len());
    for f in &columns {
        for l in &gram.levels {
            let i = ((f / l.band_width_hz) as usize).min(l.bands - 1);
            values.push(l.kurtosis[i]);
        }
    }
    let top = values.iter().copied().fold(0.0, f64::max);
    write_heat_map(
        &HeatMap {
            title: &format!("{title}: kurtogram"),
            x_label: "frequency [Hz]",
            y_label: "level",
            value_label: "spectral kurtosis",
            columns: &columns,
            rows: &rows,
            values: &values,
            range: (0.0, top.max(1e-3)),
            lines: &[],
        },
        &dir.join("kurtogram.png"),
        &dir.join("kurtogram.svg"),
    )
}

fn table(r: &EnvelopeReport) -> String {
    use std::fmt::Write;
    let mut t = String::new();
    let _ = write!(
        t,
        "band {:.3} .. {:.3} Hz{}",
        r.band[0],
        r.band[1],
        if r.auto { " (kurtogram)" } else { "" }
    );
    if let Some(k) = r.band_kurtosis {
        let _ = write!(t, ", spectral kurtosis {k:.3}");
    }
    let _ = writeln!(
        t,
        "; {} peaks, {} matched (strongest first)",
        r.peaks.len(),
        r.matched.len()
    );
    hz_match_table(
        &mut t,
        r.amplitude_unit.as_deref(),
        &strongest_first(&r.matched),
        &r.unmatched,
    );
    let _ = writeln!(t, "amplitudes: {}", r.amplitude_convention);
    t
}

/// `matched` strongest first (of equal amplitudes, the lower frequency first): the order of the
/// envelope's table. The report keeps them by frequency.
fn strongest_first(matched: &[Match]) -> Vec<Match> {
    let mut sorted = matched.to_vec();
    sorted.sort_by(|a, b| {
        b.amplitude
            .total_cmp(&a.amplitude)
            .then(a.measured_hz.total_cmp(&b.measured_hz))
    });
    sorted
}
