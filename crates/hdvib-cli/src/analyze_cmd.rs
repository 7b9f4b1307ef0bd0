//! `hdvib analyze`: a signal's peaks matched to the drive's feature frequencies.

use std::path::Path;

use anyhow::{anyhow, bail, Result};
use clap::Args;
use hdvib::analysis::{
    analyze, natural_frequencies, summarize, Analysis, AnalysisError, AnalyzeOptions, Match,
    NaturalFrequency, Report, Speed, Summary, SummaryOptions, Unmatched, CLOSE_LINES_FACTOR,
};
use hdvib::features::Family;
use hdvib_io::manifest::{file, Manifest};
use hdvib_io::write::write_json;
use serde_json::json;

use crate::args::MaybeOutArgs;
use crate::fault_args::FaultArgs;
use crate::features_cmd::Fixed;
use crate::output;
use crate::plot::{markers_above_floor, Marker};
use crate::run_defaults::RunDefaults;
use crate::spectrum_cmd::{
    files_alongside, plot_both_scales, write_peaks, write_spectrum_files, Decorations, SignalArgs,
};

/// Arguments of `hdvib analyze`.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    #[command(flatten)]
    pub signal: SignalArgs,
    /// Tooth counts of flexspline and circular spline, e.g. 200,202 (default: an hdvib run's,
    /// from its run.json).
    #[arg(long, value_name = "NF,NC")]
    pub teeth: Option<String>,
    /// Which part is fixed (default: an hdvib run's, else flexspline).
    #[arg(long, value_enum)]
    pub fixed: Option<Fixed>,
    /// Input speed, rpm, or --estimate-speed (default: an hdvib run's constant speed).
    #[arg(long, value_name = "R", conflicts_with = "estimate_speed")]
    pub rpm: Option<f64>,
    /// Estimate the input speed from the spectrum (searched within ±2 % of --rpm-near, or over 1..200 Hz).
    #[arg(long)]
    pub estimate_speed: bool,
    /// Nominal speed, rpm, near which to search with --estimate-speed.
    #[arg(long, value_name = "R", requires = "estimate_speed")]
    pub rpm_near: Option<f64>,
    /// Matching tolerance, Hz (default: each peak's own, 4 standard deviations of its frequency
    /// uncertainty; docs/model.md §9.16).
    #[arg(long, value_name = "HZ")]
    pub tolerance: Option<f64>,
    /// Highest order n of fn for the carriers (default: from the analysed band, the even order
    /// that covers the highest detected peak, at least 10, at most 20).
    #[arg(long, value_name = "N")]
    pub orders: Option<u32>,
    /// Sidebands ±k·fc around each carrier (6 covers the lines of the paper's drive).
    #[arg(long, value_name = "K", default_value_t = hdvib::analysis::DEFAULT_SIDEBANDS)]
    pub sidebands: u32,
    /// Print JSON: {"fn", "fc", "speed_estimated", "matched", "unmatched", "energy_share",
    /// "amplitude_unit", "amplitude_convention", "resolution"}, and "clusters", "rejected",
    /// "coincidences", "warnings" when there are any (warnings also printed on stderr).
    #[arg(long)]
    pub json: bool,
    /// Print every matched peak (by frequency) and the ten strongest unmatched, instead of the
    /// summary (per family the count and the strongest lines, the 20 strongest matches, the
    /// strong unmatched peaks with the model's nearest natural frequency).
    #[arg(long)]
    pub all: bool,
    #[command(flatten)]
    pub faults: FaultArgs,
    #[command(flatten)]
    pub out: MaybeOutArgs,
}

/// An analysis error in the terms of the command line (`analyze`, `envelope`).
pub fn in_flags(file: &Path, e: AnalysisError) -> anyhow::Error {
    match e {
        AnalysisError::Option {
            option,
            value,
            expected,
        } => {
            let flag = match option {
                "rpm_near" => "--rpm-near",
                "tolerance_hz" => "--tolerance",
                "teeth" => "--teeth",
                "taper" => "--taper",
                _ => "--rpm",
            };
            anyhow!("{flag} {value}: {expected}")
        }
        AnalysisError::NoCarrier { .. } => anyhow!("--estimate-speed: {e}"),
        AnalysisError::Features(e) => anyhow!("--orders/--sidebands: {e}"),
        AnalysisError::FaultLines(e) => anyhow!("{e}"),
        AnalysisError::Signal(e) => anyhow!("{}: {e}", file.display()),
        e @ AnalysisError::Unresolvable { .. } => anyhow!("{}: {e}", file.display()),
    }
}

/// Runs `hdvib analyze`.
pub fn run(args: &AnalyzeArgs) -> Result<()> {
    let mut run = RunDefaults::of(&args.signal.file)?;
    let Some(teeth) = run.teeth(args.teeth.as_deref())? else {
        bail!("--teeth NF,NC is needed: {}", run.why_not(false));
    };
    let fixed = run.fixed(args.fixed);
    let speed = match (args.rpm, args.estimate_speed) {
        (Some(rpm), _) => Speed::Rpm(rpm),
        (None, true) => Speed::Estimate {
            near_rpm: args.rpm_near,
        },
        (None, false) => match run.rpm(None) {
            Some(rpm) => Speed::Rpm(rpm),
            None => bail!(
                "the input speed is needed: give --rpm R or --estimate-speed ({})",
                run.why_not(true)
            ),
        },
    };
    run.faults(&args.faults);
    let signal = args.signal.read()?;
    let options = AnalyzeOptions {
        teeth,
        fixed,
        speed,
        window: args.signal.window()?,
        tolerance_hz: args.tolerance,
        orders: args.orders,
        sidebands: args.sidebands,
        faults: hdvib::analysis::FaultFamilies {
            channel: hdvib::features::ChannelKind::of_name(&signal.channel),
            ..args
                .faults
                .families(Some(&args.signal.file), teeth, fixed)?
        },
    };
    let staging = args.out.staging(&crate::args::given([
        Some(args.signal.file.as_path()),
        args.faults.faults.as_deref(),
    ]))?;
    let mut analysis = analyze(&signal.samples, signal.sample_rate, &options)
        .map_err(|e| in_flags(&args.signal.file, e))?;
    crate::interrupt::check()?;
    // After the last step that can fail: a failure prints its one line only.
    run.report();
    analysis.report.amplitude_unit = signal.unit.clone();
    let report = &analysis.report;
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(line) = evidence_line(report) {
        eprintln!("{line}");
    }
    let summary = summarize(
        report,
        &model_frequencies(&args.signal.file),
        &SummaryOptions::default(),
    );
    if args.all {
        output::report(args.json, report, table)?;
    } else {
        output::report(args.json, report, |r| summary_table(r, &summary))?;
    }
    if let Some(staging) = staging {
        let dir = staging.dir();
        let title = format!(
            "{} ({}): fn = {:.4} Hz, fc = {:.4} Hz",
            args.signal.file.display(),
            signal.channel,
            report.input_hz,
            report.output_hz
        );
        let mut files = vec![output::report_file(dir, "analysis.json", report)?];
        write_json(&dir.join("summary.json"), &serde_json::to_value(&summary)?)?;
        files.push(file(
            "summary.json",
            "the summary analyze prints: per family the count and the strongest matches, the strongest matches, the strong unmatched peaks with the nearest natural frequency",
        ));
        files.extend(write_outputs(
            dir,
            &title,
            signal.unit.as_deref(),
            &analysis,
            OutputChoice {
                orders: analysis.feature_options.max_order,
                both_scales: true,
                spectrum_csv: true,
            },
        )?);
        files.push(file("run.json", "this manifest"));
        let manifest = Manifest::new("analyze").extend(json!({
            "input": args.signal.file.display().to_string(),
            "channel": signal.channel,
            "unit": signal.unit,
            "sample_rate": signal.sample_rate,
            "samples": signal.samples.len(),
            "window": options.window.to_string(),
            "teeth": format!("{},{}", teeth.0, teeth.1),
            "files": files,
        }));
        write_json(&dir.join("run.json"), &manifest.into_value())?;
        crate::interrupt::commit(staging)?;
    }
    Ok(())
}

/// The natural frequencies of the drive's model when `file` is an hdvib run (from the config it
/// recorded), else none: a measured record's drive is not known.
fn model_frequencies(file: &Path) -> Vec<NaturalFrequency> {
    hdvib_io::read::run_config(file)
        .ok()
        .flatten()
        .and_then(|c| hdvib::Model::new(&c).ok())
        .and_then(|m| m.modes().ok())
        .map(|modes| {
            natural_frequencies(
                modes
                    .iter()
                    .map(|m| (m.natural_hz, m.description.as_str(), m.damping_ratio)),
            )
        })
        .unwrap_or_default()
}

/// One line on how the matches were tested: the tolerance rule, the clusters, the matches
/// without their family's neighbours (`None` for a fixed tolerance without clusters).
pub fn evidence_line(r: &Report) -> Option<String> {
    let sigmas = r.resolution.and_then(|x| x.match_sigmas)?;
    let alone = r
        .matched
        .iter()
        .filter(|m| {
            m.evidence
                .is_some_and(|e| e.neighbours_predicted > 0 && e.neighbours_found == 0)
        })
        .count();
    let mut line = format!(
        "matching: {} peaks within {sigmas} standard deviations of their frequency uncertainty \
         ({alone} without any of their family's neighbouring lines)",
        r.matched.len()
    );
    if !r.clusters.is_empty() {
        line.push_str(&format!(
            "; {} peaks are clusters of unresolved lines: {}",
            r.clusters.len(),
            r.clusters
                .iter()
                .take(3)
                .map(|c| format!("{:.3} Hz = {}", c.measured_hz, c.name))
                .collect::<Vec<_>>()
                .join("; ")
        ));
        if r.clusters.len() > 3 {
            line.push_str("; ...");
        }
    }
    Some(line)
}

/// The first line of both tables: the speed and the counts.
fn headline(t: &mut String, r: &Report) {
    use std::fmt::Write;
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
}

/// The summary `analyze` prints by default.
fn summary_table(r: &Report, s: &Summary) -> String {
    use std::fmt::Write;
    let mut t = String::new();
    headline(&mut t, r);
    let unit = r.amplitude_unit.as_deref();
    let in_unit = unit.map_or(String::new(), |u| format!(" [{u}]"));
    if !s.families.is_empty() {
        let _ = writeln!(
            t,
            "by family: matched peaks, the strongest (line: amplitude{in_unit} at measured Hz)"
        );
    }
    for f in &s.families {
        let lines: Vec<String> = f
            .strongest
            .iter()
            .map(|m| {
                format!(
                    "{}: {:.3e} at {:.4}",
                    line_label(m.family, m.n, m.k),
                    m.amplitude,
                    m.measured_hz
                )
            })
            .collect();
        let _ = writeln!(
            t,
            "  {:<6} {:>5}  {}",
            f.family.name(),
            f.count,
            lines.join(", ")
        );
    }
    if !s.strongest.is_empty() {
        let _ = writeln!(
            t,
            "the {} strongest matches (--all: every match, by frequency):",
            s.strongest.len()
        );
        hz_match_table(&mut t, unit, &s.strongest, &[]);
    }
    if !r.clusters.is_empty() {
        let mut clusters: Vec<&hdvib::analysis::Cluster> = r.clusters.iter().collect();
        clusters.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude));
        let shown = clusters.len().min(10);
        let _ = writeln!(
            t,
            "{} peaks hold lines the record cannot resolve ({} Hz apart or less; the amplitude is \
             their combination); the {shown} strongest:",
            clusters.len(),
            hdvib::error::brief(CLOSE_LINES_FACTOR * clusters[0].resolution_hz)
        );
        let amplitude = format!("amplitude{in_unit}");
        let _ = writeln!(t, "{:>13} {amplitude:>18}  lines", "measured Hz");
        for c in &clusters[..shown] {
            let _ = writeln!(
                t,
                "{:>13.4} {:>18.4e}  {}",
                c.measured_hz, c.amplitude, c.name
            );
        }
    }
    if s.strong_unmatched_count > 0 {
        let _ = writeln!(
            t,
            "{} unmatched peaks within {} dB of the strongest peak (at least {:.3e}{}); the {} strongest{}:",
            s.strong_unmatched_count,
            s.strong_within_db,
            s.strong_threshold,
            unit.map_or(String::new(), |u| format!(" {u}")),
            s.strong_unmatched.len(),
            if s.natural_frequencies.is_empty() {
                String::new()
            } else {
                format!(
                    ", with the model's natural frequency within {} % of it",
                    s.mode_tolerance * 100.0
                )
            }
        );
        let amplitude = format!("amplitude{in_unit}");
        let _ = writeln!(t, "{:>13} {amplitude:>18}  near mode", "measured Hz");
        for u in &s.strong_unmatched {
            let near = u.near_mode.as_ref().map_or("-".to_string(), |m| {
                format!(
                    "{:.1} Hz ({:+.1} %): {} {}",
                    m.hz,
                    100.0 * m.offset_hz / m.hz,
                    mode_numbers(&m.modes),
                    m.description
                )
            });
            let _ = writeln!(t, "{:>13.4} {:>18.4e}  {near}", u.hz, u.amplitude);
        }
        if !s.near_modes.is_empty() {
            let counts: Vec<String> = s
                .near_modes
                .iter()
                .map(|m| format!("{} near {:.1} Hz ({})", m.peaks, m.hz, m.description))
                .collect();
            let _ = writeln!(
                t,
                "of the {}: {}",
                s.strong_unmatched_count,
                counts.join(", ")
            );
        } else if s.natural_frequencies.is_empty() {
            let _ = writeln!(
                t,
                "(the drive's natural frequencies are known for an hdvib run only: `hdvib modes`)"
            );
        }
    }
    energy_lines(&mut t, r);
    t
}

/// `mode 6` or `modes 6, 7`.
fn mode_numbers(modes: &[usize]) -> String {
    let numbers: Vec<String> = modes.iter().map(usize::to_string).collect();
    format!(
        "mode{} {}",
        if modes.len() > 1 { "s" } else { "" },
        numbers.join(", ")
    )
}

/// A line's name as the plots label it: `C-(4)`, `C0(4)+2`.
pub fn line_label(family: Family, n: u32, k: i32) -> String {
    let k = if k == 0 {
        String::new()
    } else {
        format!("{k:+}")
    };
    format!("{}({n}){k}", family.name())
}

/// The full table (`--all`).
fn table(r: &Report) -> String {
    let mut t = String::new();
    headline(&mut t, r);
    hz_match_table(
        &mut t,
        r.amplitude_unit.as_deref(),
        &r.matched,
        &r.unmatched,
    );
    energy_lines(&mut t, r);
    t
}

/// The energy shares and the amplitude convention, the last lines of both tables.
fn energy_lines(t: &mut String, r: &Report) {
    use std::fmt::Write;
    let e = &r.energy_share;
    let _ = writeln!(
        t,
        "energy: carriers {:.4}, odd orders {:.2e}, fc harmonics {:.2e}, mesh band {:.2e}, other {:.2e}",
        e.carriers, e.odd_orders, e.output_harmonics, e.mesh_band, e.other
    );
    let _ = writeln!(t, "amplitudes: {}", r.amplitude_convention);
}

/// [`match_table`] of peaks matched in Hz (`analyze`, `envelope`).
pub fn hz_match_table(
    t: &mut String,
    amplitude_unit: Option<&str>,
    matched: &[Match],
    unmatched: &[Unmatched],
) {
    let rows: Vec<_> = matched
        .iter()
        .map(|m| {
            (
                m.family,
                m.n,
                m.k,
                m.predicted_hz,
                m.measured_hz,
                m.amplitude,
            )
        })
        .collect();
    let unmatched: Vec<_> = unmatched.iter().map(|u| (u.hz, u.amplitude)).collect();
    match_table(t, amplitude_unit, ("Hz", 13, 4), &rows, &unmatched);
}

/// The rows of a peak-matching table (matched: family, n, k, predicted, measured, amplitude;
/// then the ten strongest unmatched: position, amplitude), positions in `unit` (`Hz`, `order`)
/// in columns `width` wide with `decimals` decimals.
pub fn match_table(
    t: &mut String,
    amplitude_unit: Option<&str>,
    (unit, width, decimals): (&str, usize, usize),
    matched: &[(Family, u32, i32, f64, f64, f64)],
    unmatched: &[(f64, f64)],
) {
    use std::fmt::Write;
    let amplitude = match amplitude_unit {
        Some(u) => format!("amplitude [{u}]"),
        None => "amplitude".to_string(),
    };
    let (predicted, measured) = (format!("predicted {unit}"), format!("measured {unit}"));
    let _ = writeln!(
        t,
        "{:<6} {:>3} {:>3} {predicted:>width$} {measured:>width$} {amplitude:>16}",
        "family", "n", "k"
    );
    for (family, n, k, p, m, a) in matched {
        let _ = writeln!(
            t,
            "{:<6} {n:>3} {k:>3} {p:>width$.decimals$} {m:>width$.decimals$} {a:>16.4e}",
            family.name()
        );
    }
    for (x, a) in unmatched.iter().take(10) {
        let _ = writeln!(
            t,
            "{:<6} {:>3} {:>3} {:>width$} {x:>width$.decimals$} {a:>16.4e}",
            "-", "", "", ""
        );
    }
}

const FAMILY_GROUPS: [(Family, usize, &str); 6] = [
    (Family::CarrierInput, 0, "C0 = n fn"),
    (Family::CarrierMinus, 1, "C- = n fn - (n-1) fc"),
    (Family::CarrierPlus, 2, "C+ = n fn - (n+1) fc"),
    (Family::OddOrder, 3, "odd n fn"),
    (Family::OutputHarmonic, 4, "k fc"),
    (Family::Mesh, 5, "mesh"),
];

pub fn group(f: Family) -> usize {
    FAMILY_GROUPS.iter().find(|g| g.0 == f).map_or(0, |g| g.1)
}

/// One marker per distinct frequency, named like the matching does: of coinciding lines the one
/// with the smallest |k| (so `C-(4)` rather than `C0(4)-3`). Labels: `C-(4)`, `C0(4)+2`.
pub fn markers_of<'a>(
    lines: impl Iterator<Item = &'a hdvib::features::FeatureLine>,
) -> Vec<Marker> {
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
        .map(|l| Marker {
            hz: l.hz,
            label: line_label(l.family, l.n, l.k),
            group: group(l.family),
        })
        .collect()
}

/// The legend of the families that `markers` draw (only those).
fn legend_of(markers: &[Marker]) -> Vec<(usize, &'static str)> {
    FAMILY_GROUPS
        .iter()
        .filter(|g| markers.iter().any(|m| m.group == g.1))
        .map(|g| (g.1, g.2))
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
    dir: &Path,
    title: &str,
    unit: Option<&str>,
    analysis: &Analysis,
    choice: OutputChoice,
) -> Result<Vec<serde_json::Value>> {
    let (s, report, features) = (&analysis.spectrum, &analysis.report, &analysis.features);
    let both_scales = choice.both_scales;
    // Over the whole spectrum only C0 = n fn and the odd orders are marked (one line each per
    // fn, so no line hides a peak); the zooms mark every line of their carriers. Only lines
    // that stand above the spectrum's floor are marked (`markers_above_floor`).
    let freqs = s.frequencies();
    let above_floor = |markers: Vec<Marker>| markers_above_floor(&freqs, &s.amplitude, &markers);
    let carriers = above_floor(markers_of(features.lines.iter().filter(|l| {
        l.k == 0 && matches!(l.family, Family::CarrierInput | Family::OddOrder)
    })));
    let mut files = vec![
        file(
            "spectrum.npy",
            "frequency_hz, amplitude: float64, shape (bins, 2)",
        ),
        file("peaks.csv", "detected peaks"),
    ];
    if choice.spectrum_csv {
        files.push(file("spectrum.csv", "the same as CSV"));
    }
    let top = features
        .lines
        .iter()
        .filter(|l| l.family != Family::Mesh)
        .map(|l| l.hz)
        .fold(0.0, f64::max);
    let plots = files_alongside(
        || {
            write_spectrum_files(dir, "spectrum", s, choice.spectrum_csv)?;
            write_peaks(dir, &analysis.peaks)
        },
        || {
            plot_both_scales(
                dir,
                "spectrum",
                title,
                unit,
                s,
                &Decorations {
                    band: Some((0.0, 1.1 * top)),
                    markers: &carriers,
                    legend: &legend_of(&carriers),
                    log_only: !both_scales,
                    ..Default::default()
                },
            )
        },
    )?;
    for f in plots {
        files.push(
            json!({"name": f, "holds": "the spectrum up to the highest carrier, C0 = n fn and the odd orders marked"}),
        );
    }
    for n in [4u32, 8, 10].into_iter().filter(|&n| n <= choice.orders) {
        let all = markers_of(features.lines.iter().filter(|l| {
            l.n == n
                && matches!(
                    l.family,
                    Family::CarrierInput | Family::CarrierMinus | Family::CarrierPlus
                )
        }));
        // The band spans every listed line of the carriers, the marked or not.
        let lo = all.iter().map(|m| m.hz).fold(f64::INFINITY, f64::min) - report.output_hz;
        let hi = all.iter().map(|m| m.hz).fold(0.0, f64::max) + report.output_hz;
        let lines = above_floor(all);
        let stem = format!("zoom_n{n}");
        for f in plot_both_scales(
            dir,
            &stem,
            title,
            unit,
            s,
            &Decorations {
                band: Some((lo, hi)),
                markers: &lines,
                legend: &legend_of(&lines),
                log_only: !both_scales,
                ..Default::default()
            },
        )? {
            files.push(json!({"name": f, "holds": format!("the carriers of n = {n} with their sidebands")}));
        }
    }
    Ok(files)
}
