//! `hdvib analyze`: a signal's peaks matched to the drive's feature frequencies.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use hdvib::analysis::{
    energy_share, estimate_input_hz, match_peaks, EnergyShare, Match, Unmatched,
};
use hdvib::features::{feature_lines, Family, FeatureOptions};
use hdvib::kinematics::{FixedPart, Kinematics};
use hdvib::signal::{check_resolution, find_peaks, PeakOptions};
use serde::Serialize;
use serde_json::json;

use crate::features_cmd::{parse_teeth, Fixed};
use crate::output::{self, Staging};
use crate::plot::Marker;
use crate::spectrum_cmd::{
    plot_both_scales, spectrum_of, write_peaks, write_spectrum_files, Decorations, SignalArgs,
};

/// Arguments of `hdvib analyze`.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    #[command(flatten)]
    pub signal: SignalArgs,
    /// Tooth counts of flexspline and circular spline, e.g. 200,202.
    #[arg(long, value_name = "NF,NC")]
    pub teeth: String,
    /// Which part is fixed.
    #[arg(long, value_enum, default_value_t = Fixed::Flexspline)]
    pub fixed: Fixed,
    /// Input speed, rpm (or --estimate-speed).
    #[arg(
        long,
        value_name = "R",
        required_unless_present = "estimate_speed",
        conflicts_with = "estimate_speed"
    )]
    pub rpm: Option<f64>,
    /// Estimate the input speed from the spectrum (searched within ±2 % of --rpm-near, or over 1..200 Hz).
    #[arg(long)]
    pub estimate_speed: bool,
    /// Nominal speed, rpm, near which to search with --estimate-speed.
    #[arg(long, value_name = "R", requires = "estimate_speed")]
    pub rpm_near: Option<f64>,
    /// Matching tolerance, Hz (default: two bins of the record).
    #[arg(long, value_name = "HZ")]
    pub tolerance: Option<f64>,
    /// Highest order n of fn for the carriers.
    #[arg(long, value_name = "N", default_value_t = 10)]
    pub orders: u32,
    /// Sidebands ±k·fc around each carrier.
    #[arg(long, value_name = "K", default_value_t = 4)]
    pub sidebands: u32,
    /// Print JSON: {"fn", "fc", "speed_estimated", "matched", "unmatched", "energy_share"}.
    #[arg(long)]
    pub json: bool,
    /// Also write analysis.json, the spectrum, the peaks and plots with the families marked here.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace a non-empty output directory.
    #[arg(long)]
    pub force: bool,
}

/// The result of `hdvib analyze`, as printed by `--json`.
#[derive(Debug, Serialize)]
pub struct Report {
    /// Input frequency used, Hz.
    #[serde(rename = "fn")]
    pub input_hz: f64,
    /// Output frequency, Hz.
    #[serde(rename = "fc")]
    pub output_hz: f64,
    /// Whether fn was estimated from the spectrum.
    pub speed_estimated: bool,
    /// Peaks matched to feature lines.
    pub matched: Vec<Match>,
    /// Peaks matching no feature line, strongest first.
    pub unmatched: Vec<Unmatched>,
    /// Shares of the spectral energy.
    pub energy_share: EnergyShare,
}

fn positive_rpm(flag: &str, rpm: f64) -> Result<f64> {
    if !(rpm.is_finite() && rpm > 0.0) {
        bail!("{flag} {rpm}: must be a positive number of revolutions per minute");
    }
    Ok(rpm)
}

/// Runs `hdvib analyze`.
pub fn run(args: &AnalyzeArgs) -> Result<()> {
    let (nf, nc) = parse_teeth(&args.teeth)?;
    let fixed = FixedPart::from(args.fixed);
    let signal = args.signal.read()?;
    let window = args.signal.window()?;
    let staging = args
        .out
        .as_ref()
        .map(|d| Staging::new(d, args.force))
        .transpose()?;
    let s = spectrum_of(&signal, window, None)?;
    let peaks = find_peaks(&s, &PeakOptions::default());
    // fn: given, or estimated from the carriers.
    let unit = Kinematics::new(nf, nc, fixed, 1.0);
    let input_hz = match args.rpm {
        Some(rpm) => Kinematics::rpm_to_hz(positive_rpm("--rpm", rpm)?),
        None => {
            let range = match args.rpm_near {
                Some(r) => {
                    let f = Kinematics::rpm_to_hz(positive_rpm("--rpm-near", r)?);
                    (0.98 * f, 1.02 * f)
                }
                None => (1.0, 200.0),
            };
            estimate_input_hz(
                &s,
                &peaks,
                unit.ratio,
                unit.output_same_direction,
                range,
                args.orders,
            )
            .ok_or_else(|| {
                anyhow::anyhow!(
                    "--estimate-speed: no carrier found in the spectrum between {:.3} and {:.3} Hz",
                    range.0,
                    range.1
                )
            })?
        }
    };
    let k = Kinematics::new(nf, nc, fixed, input_hz);
    let mut analysis = analyze_spectrum(
        s,
        peaks,
        &signal,
        window,
        &k,
        FeatureOptions {
            max_order: args.orders,
            sidebands: args.sidebands,
            mesh_harmonics: 2,
        },
        args.tolerance,
    )
    .map_err(|e| anyhow::anyhow!("{}: {e:#}", args.signal.file.display()))?;
    analysis.report.speed_estimated = args.rpm.is_none();
    let report = &analysis.report;
    if args.json {
        output::print(&format!("{}\n", serde_json::to_string_pretty(report)?))?;
    } else {
        output::print(&table(report))?;
    }
    if let Some(staging) = staging {
        let title = format!(
            "{} ({}): fn = {:.4} Hz, fc = {:.4} Hz",
            args.signal.file.display(),
            signal.channel,
            report.input_hz,
            report.output_hz
        );
        output::write_json(
            &staging.path("analysis.json"),
            &serde_json::to_value(report)?,
        )?;
        let mut files =
            vec![json!({"name": "analysis.json", "holds": "the report printed by --json"})];
        files.extend(write_outputs(
            &staging,
            &title,
            &signal,
            &analysis,
            OutputChoice {
                orders: args.orders,
                both_scales: true,
                spectrum_csv: true,
            },
        )?);
        files.push(json!({"name": "run.json", "holds": "this manifest"}));
        let manifest = json!({
            "hdvib_version": hdvib::VERSION,
            "command": "analyze",
            "input": args.signal.file.display().to_string(),
            "channel": signal.channel,
            "sample_rate": signal.sample_rate,
            "samples": signal.samples.len(),
            "window": window.to_string(),
            "teeth": args.teeth,
            "files": files,
        });
        output::write_json(&staging.path("run.json"), &manifest)?;
        staging.commit()?;
    }
    Ok(())
}

/// A spectrum, its peaks and their match to a drive's feature lines.
pub struct Analysis {
    /// The report (as `--json` prints it).
    pub report: Report,
    /// The amplitude spectrum.
    pub spectrum: hdvib::signal::Spectrum,
    /// Its peaks.
    pub peaks: Vec<hdvib::signal::Peak>,
    /// The feature lines matched against.
    pub features: hdvib::features::FeatureSet,
    /// Matching tolerance used, Hz.
    pub tolerance: f64,
}

/// Matches the peaks of spectrum `s` of `signal` (windowed by `window`) to the feature lines of
/// kinematics `k`; `tolerance` defaults to two bins. Refuses a record too short to resolve fc.
pub fn analyze_spectrum(
    s: hdvib::signal::Spectrum,
    peaks: Vec<hdvib::signal::Peak>,
    signal: &crate::readers::Signal,
    window: hdvib::signal::Window,
    k: &Kinematics,
    options: FeatureOptions,
    tolerance: Option<f64>,
) -> Result<Analysis> {
    // The fc sidebands must be resolvable.
    check_resolution(
        signal.samples.len(),
        signal.sample_rate,
        window,
        k.output_hz,
    )?;
    let features = feature_lines(k, options);
    let tolerance = tolerance.unwrap_or(2.0 * s.frequency_step);
    if !(tolerance.is_finite() && tolerance > 0.0) {
        bail!("--tolerance {tolerance}: must be a positive number of Hz");
    }
    let (matched, unmatched) = match_peaks(&peaks, &features, tolerance);
    let report = Report {
        input_hz: k.input_hz,
        output_hz: k.output_hz,
        speed_estimated: false,
        matched,
        unmatched,
        energy_share: energy_share(&s, &features, tolerance),
    };
    Ok(Analysis {
        report,
        spectrum: s,
        peaks,
        features,
        tolerance,
    })
}

fn table(r: &Report) -> String {
    use std::fmt::Write;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "fn = {:.5} Hz{}, fc = {:.6} Hz; {} peaks matched, {} unmatched",
        r.input_hz,
        if r.speed_estimated {
            " (estimated)"
        } else {
            ""
        },
        r.output_hz,
        r.matched.len(),
        r.unmatched.len()
    );
    let _ = writeln!(
        t,
        "{:<6} {:>3} {:>3} {:>13} {:>13} {:>12}",
        "family", "n", "k", "predicted Hz", "measured Hz", "amplitude"
    );
    for m in &r.matched {
        let _ = writeln!(
            t,
            "{:<6} {:>3} {:>3} {:>13.4} {:>13.4} {:>12.4e}",
            m.family.name(),
            m.n,
            m.k,
            m.predicted_hz,
            m.measured_hz,
            m.amplitude
        );
    }
    for u in r.unmatched.iter().take(10) {
        let _ = writeln!(
            t,
            "{:<6} {:>3} {:>3} {:>13} {:>13.4} {:>12.4e}",
            "-", "", "", "", u.hz, u.amplitude
        );
    }
    let e = &r.energy_share;
    let _ = writeln!(
        t,
        "energy: carriers {:.4}, odd orders {:.2e}, fc harmonics {:.2e}, mesh band {:.2e}, other {:.2e}",
        e.carriers, e.odd_orders, e.output_harmonics, e.mesh_band, e.other
    );
    t
}

const FAMILY_GROUPS: [(Family, usize, &str); 6] = [
    (Family::CarrierInput, 0, "C0 = n fn"),
    (Family::CarrierMinus, 1, "C- = n fn - (n-1) fc"),
    (Family::CarrierPlus, 2, "C+ = n fn - (n+1) fc"),
    (Family::OddOrder, 3, "odd n fn"),
    (Family::OutputHarmonic, 4, "k fc"),
    (Family::Mesh, 5, "mesh"),
];

fn group(f: Family) -> usize {
    FAMILY_GROUPS.iter().find(|g| g.0 == f).map_or(0, |g| g.1)
}

/// One marker per distinct frequency, named like the matching does: of coinciding lines the one
/// with the smallest |k| (so `C-(4)` rather than `C0(4)-3`). Labels: `C-(4)`, `C0(4)+2`.
fn markers_of<'a>(lines: impl Iterator<Item = &'a hdvib::features::FeatureLine>) -> Vec<Marker> {
    let mut lines: Vec<_> = lines.collect();
    lines.sort_by_key(|l| l.k.unsigned_abs());
    let mut kept: Vec<&hdvib::features::FeatureLine> = Vec::new();
    for l in lines {
        if kept.iter().all(|k| (k.hz - l.hz).abs() >= 1e-9) {
            kept.push(l);
        }
    }
    kept.sort_by(|a, b| a.hz.total_cmp(&b.hz));
    kept.into_iter()
        .map(|l| {
            let k = if l.k == 0 {
                String::new()
            } else {
                format!("{:+}", l.k)
            };
            Marker {
                hz: l.hz,
                label: format!("{}({}){k}", l.family.name(), l.n),
                group: group(l.family),
            }
        })
        .collect()
}

/// What [`write_outputs`] writes.
#[derive(Debug, Clone, Copy)]
pub struct OutputChoice {
    /// Highest order whose zoom is drawn (of n = 4, 8, 10).
    pub orders: u32,
    /// Linear and log plots (else log only).
    pub both_scales: bool,
    /// The spectrum as CSV as well as npy.
    pub spectrum_csv: bool,
}

/// Writes the spectrum, the peaks, the spectrum with the carriers marked and zooms around the
/// carriers of n = 4, 8, 10; returns the manifest entries of the files.
pub fn write_outputs(
    staging: &Staging,
    title: &str,
    signal: &crate::readers::Signal,
    analysis: &Analysis,
    choice: OutputChoice,
) -> Result<Vec<serde_json::Value>> {
    let (s, report, features) = (&analysis.spectrum, &analysis.report, &analysis.features);
    let both_scales = choice.both_scales;
    write_spectrum_files(staging, "spectrum", s, choice.spectrum_csv)?;
    write_peaks(staging, &analysis.peaks)?;
    let legend: Vec<(usize, &str)> = FAMILY_GROUPS.iter().map(|g| (g.1, g.2)).collect();
    // Carriers (k = 0) marked over the whole spectrum; every line in the zooms.
    let carriers = markers_of(
        features
            .lines
            .iter()
            .filter(|l| l.k == 0 && l.family != Family::OutputHarmonic),
    );
    let mut files = vec![
        json!({"name": "spectrum.npy", "holds": "frequency_hz, amplitude: float64, shape (bins, 2)"}),
        json!({"name": "peaks.csv", "holds": "detected peaks"}),
    ];
    if choice.spectrum_csv {
        files.push(json!({"name": "spectrum.csv", "holds": "the same as CSV"}));
    }
    let top = features
        .lines
        .iter()
        .filter(|l| l.family != Family::Mesh)
        .map(|l| l.hz)
        .fold(0.0, f64::max);
    for f in plot_both_scales(
        staging,
        "spectrum",
        title,
        signal,
        s,
        &Decorations {
            band: Some((0.0, 1.1 * top)),
            markers: &carriers,
            legend: &legend,
            log_only: !both_scales,
        },
    )? {
        files.push(
            json!({"name": f, "holds": "the spectrum up to the highest carrier, carriers marked"}),
        );
    }
    for n in [4u32, 8, 10].into_iter().filter(|&n| n <= choice.orders) {
        let lines = markers_of(features.lines.iter().filter(|l| {
            l.n == n
                && matches!(
                    l.family,
                    Family::CarrierInput | Family::CarrierMinus | Family::CarrierPlus
                )
        }));
        let lo = lines.iter().map(|m| m.hz).fold(f64::INFINITY, f64::min) - report.output_hz;
        let hi = lines.iter().map(|m| m.hz).fold(0.0, f64::max) + report.output_hz;
        let stem = format!("zoom_n{n}");
        for f in plot_both_scales(
            staging,
            &stem,
            title,
            signal,
            s,
            &Decorations {
                band: Some((lo, hi)),
                markers: &lines,
                legend: &legend,
                log_only: !both_scales,
            },
        )? {
            files.push(json!({"name": f, "holds": format!("the carriers of n = {n} with their sidebands")}));
        }
    }
    Ok(files)
}
