//! `hdvib orders`: computed order tracking, the order spectrum, and its peaks matched to the
//! drive's families in orders of the input shaft.

use std::path::Path;

use anyhow::{anyhow, bail, Result};
use clap::{ArgGroup, Args};
use hdvib::analysis::{
    analyze_orders, AnalysisError, OrderAnalysis, OrderAnalysisOptions, OrderError, OrderReport,
};
use hdvib::features::Family;
use hdvib::signal::{Direction, OrderOptions, SignalError};
use hdvib_io::manifest::{file, Manifest};
use hdvib_io::write::write_json;
use serde_json::json;

use crate::analyze_cmd::{group, markers_of, match_table};
use crate::args::MaybeOutArgs;
use crate::features_cmd::DriveArgs;
use crate::output;
use crate::run_defaults::RunDefaults;
use crate::shaft::ShaftArgs;
use crate::spectrum_cmd::{
    plot_both_scales, write_peaks_as, write_spectrum_table, Decorations, SignalArgs,
};

/// Arguments of `hdvib orders`.
#[derive(Debug, Args)]
#[command(
    group(ArgGroup::new("shaft").args(["angle_channel", "rpm_channel", "tacho", "rpm", "speed", "estimate_speed"])),
    override_usage = "hdvib orders [OPTIONS] <FILE> <--angle-channel C|--rpm-channel C|--tacho T --ppr N|--rpm R>\n       \
                      hdvib orders [OPTIONS] <FILE> <--speed FILE|--estimate-speed>\n       \
                      hdvib orders [OPTIONS] <RUN> (an hdvib run: its w.angle, w.speed or constant speed)\n       \
                      hdvib orders --vk ORDERS [--bandwidth HZ] [OPTIONS] <FILE> <a speed>"
)]
pub struct OrdersArgs {
    #[command(flatten)]
    pub signal: SignalArgs,
    #[command(flatten)]
    pub shaft: ShaftArgs,
    #[command(flatten)]
    pub drive: DriveArgs,
    /// Highest order analysed, orders of the input shaft; carriers are matched for even n up to
    /// it.
    #[arg(long, value_name = "K", default_value_t = 20.0)]
    pub max_order: f64,
    /// Samples per revolution of the angle grid, above 2·K (default 4·K rounded up).
    #[arg(long, value_name = "N")]
    pub samples_per_rev: Option<usize>,
    /// Matching tolerance, orders (default: two bins of the order spectrum, 2/revolutions).
    #[arg(long, value_name = "ORDERS")]
    pub tolerance: Option<f64>,
    /// Sidebands ±k/i around each carrier.
    #[arg(long, value_name = "K", default_value_t = hdvib::analysis::DEFAULT_SIDEBANDS)]
    pub sidebands: u32,
    /// Least prominence of a peak over the higher of its two flanking minima, dB. A run-up
    /// broadens its lines, and a weak carrier (C+ is 15 times weaker than C− in exp1) three bins
    /// from a strong sideband stands out by 1-3 dB only: try 1.
    #[arg(long, value_name = "DB", default_value_t = 6.0)]
    pub prominence: f64,
    /// Which motion to follow: the whole record (monotone: its angle must turn one way), or
    /// only its forward or reverse strokes (a move with a return stroke), joined end to end in
    /// angle. Joined strokes of A revolutions put every line on a comb 1/A orders apart, so
    /// lines closer than that (C- and C+ when a stroke is shorter than the output's revolution)
    /// cannot be told apart.
    #[arg(long, value_enum, default_value = "monotone")]
    pub direction: DirectionArg,
    /// Refer the amplitudes to the record's top speed: multiply each sample by (top speed /
    /// speed)^P before resampling. A quasi-static line of an acceleration grows with the speed
    /// squared, so a run-up or a move spreads it into its speed profile's sidebands; P = 2 for
    /// an acceleration (1 a velocity) removes that envelope. 0 (the default) analyses the record
    /// as it is; at most 4.
    #[arg(long, value_name = "P", default_value_t = 0.0)]
    pub speed_power: f64,
    /// With --speed-power, leave out the samples slower than this fraction of the top speed
    /// (near standstill the factor would amplify start-up transients without bound).
    #[arg(long, value_name = "FRACTION", default_value_t = 0.05)]
    pub min_speed: f64,
    /// The input speed from a table file of rows time_s,rpm (as operation.speed's table_file),
    /// covering the record; interpolated linearly at each sample and integrated to the angle.
    #[arg(long, value_name = "FILE")]
    pub speed: Option<std::path::PathBuf>,
    /// Track these orders of the input shaft with the Vold-Kalman filter (comma separated, e.g.
    /// 1,2,0.5), all at once: prints each order's amplitude and phase against time instead of
    /// the order spectrum; with --out also the waveforms, envelopes, the rpm-order and
    /// rpm-frequency maps and their plots.
    #[arg(long, value_name = "ORDERS", value_delimiter = ',', num_args = 1..)]
    pub vk: Option<Vec<f64>>,
    /// With --vk: the full -3 dB bandwidth of each order's filter, Hz (a tone half of it from
    /// the order passes at 1/sqrt 2).
    #[arg(long, value_name = "HZ", default_value_t = 1.0, requires = "vk")]
    pub bandwidth: f64,
    /// With --vk: the order of the differences of the filter's structural equation, 1 (the
    /// default, well conditioned at any rate) or 2 (a flatter passband and a steeper roll-off).
    #[arg(long, value_name = "P", default_value_t = 1, requires = "vk")]
    pub differences: u32,
    /// Print JSON: {"ratio", "output_order", "revolutions", "samples_per_rev", "max_order",
    /// "min_rpm", "max_rpm", "tolerance_order", "direction", "speed_power", "matched":
    /// [{"family", "n", "k",
    /// "predicted_order", "measured_order", "amplitude"}], "unmatched": [{"order", "amplitude"}],
    /// "amplitude_unit", "amplitude_convention"}. With --vk: {"orders": [{"order", "time_s":
    /// [...], "amplitude": [...], "phase": [...]}], "bandwidth_hz", "differences", "weighting",
    /// "sample_rate", "samples", "envelope_step", "shaft", "amplitude_unit",
    /// "amplitude_convention"}, the envelopes every envelope_step samples (20 points per Hz of
    /// bandwidth).
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub out: MaybeOutArgs,
}

/// `--direction`: which motion `hdvib orders` follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DirectionArg {
    /// The whole record; its angle must turn one way
    Monotone,
    /// Only where the angle increases
    Forward,
    /// Only where the angle decreases
    Reverse,
}

impl From<DirectionArg> for Direction {
    fn from(d: DirectionArg) -> Self {
        match d {
            DirectionArg::Monotone => Direction::Monotone,
            DirectionArg::Forward => Direction::Forward,
            DirectionArg::Reverse => Direction::Reverse,
        }
    }
}

/// An order-analysis error in the terms of the command line.
fn in_flags(args: &OrdersArgs, source: &str, e: OrderError) -> anyhow::Error {
    let file = args.signal.file.display();
    match e {
        OrderError::Signal(SignalError::Parameter {
            name,
            value,
            expected,
        }) => {
            let flag = match name {
                "samples_per_rev" => "--samples-per-rev".to_string(),
                "max_order" => "--max-order".to_string(),
                "speed_power" => "--speed-power".to_string(),
                "min_speed_fraction" => "--min-speed".to_string(),
                _ => return anyhow!("{source}: {name} = {value}: {expected}"),
            };
            anyhow!("{flag} {value}: {expected}")
        }
        OrderError::Signal(SignalError::AngleNotMonotone { index, time }) => anyhow!(
            "{source}: the shaft angle turns back at sample {index} ({} s): give a monotone \
             angle, or follow one direction of motion (--direction forward or --direction reverse)",
            hdvib::error::brief(time)
        ),
        OrderError::Signal(e) => anyhow!("{file}: {e}"),
        OrderError::Analysis(AnalysisError::Option {
            option,
            value,
            expected,
        }) => {
            let flag = match option {
                "teeth" => "--teeth",
                "tolerance_order" => "--tolerance",
                _ => option,
            };
            anyhow!("{flag} {value}: {expected}")
        }
        OrderError::Analysis(AnalysisError::Features(e)) => anyhow!("--max-order/--sidebands: {e}"),
        other => anyhow!("{file}: {other}"),
    }
}

/// Runs `hdvib orders`.
pub fn run(args: &OrdersArgs) -> Result<()> {
    if let Some(orders) = &args.vk {
        return crate::vk_cmd::run(args, orders);
    }
    let mut run = RunDefaults::of(&args.signal.file)?;
    let teeth = args.drive.teeth(&mut run)?;
    let fixed = args.drive.fixed(&mut run);
    let shaft_args = if args.speed.is_some() {
        args.shaft.clone()
    } else {
        args.shaft.or_run(&mut run)
    };
    let signal = args.signal.read()?;
    let window = args.signal.window()?;
    let shaft = match &args.speed {
        Some(path) => crate::shaft::Shaft {
            angle: crate::vk_cmd::angle_from_speed_file(path, &signal)?,
            source: format!("--speed {}", path.display()),
        },
        None => shaft_args.angle(&args.signal, &signal)?,
    };
    let mut order = OrderOptions::new(args.max_order);
    if let Some(n) = args.samples_per_rev {
        order.samples_per_rev = n;
    }
    order.direction = args.direction.into();
    order.speed_power = args.speed_power;
    order.min_speed_fraction = args.min_speed;
    if !(args.prominence.is_finite() && args.prominence >= 0.0) {
        bail!(
            "--prominence {}: must be a finite number of dB >= 0",
            args.prominence
        );
    }
    let options = OrderAnalysisOptions {
        teeth,
        fixed,
        order,
        window,
        tolerance: args.tolerance,
        sidebands: args.sidebands,
        peaks: hdvib::signal::PeakOptions {
            min_prominence_db: args.prominence,
            ..Default::default()
        },
    };
    let staging = args.out.staging(&crate::args::given([
        Some(args.signal.file.as_path()),
        args.shaft.tacho.as_deref().map(Path::new),
        args.speed.as_deref(),
    ]))?;
    let mut analysis = analyze_orders(&signal.samples, &shaft.angle, signal.sample_rate, &options)
        .map_err(|e| in_flags(args, &shaft.source, e))?;
    crate::interrupt::check()?;
    // After the last step that can fail: a failure prints its one line only.
    run.report();
    analysis.report.amplitude_unit = signal.unit.clone();
    let report = &analysis.report;
    output::report(args.json, report, table)?;
    if let Some(staging) = staging {
        let dir = staging.dir();
        let title = format!(
            "{} ({}): orders of the input shaft, {:.0}..{:.0} rpm",
            args.signal.file.display(),
            signal.channel,
            report.min_rpm,
            report.max_rpm
        );
        let mut files = vec![output::report_file(dir, "orders.json", report)?];
        files.extend(write_outputs(
            dir,
            &title,
            signal.unit.as_deref(),
            &analysis,
        )?);
        files.push(file("run.json", "this manifest"));
        let manifest = Manifest::new("orders").extend(json!({
            "input": args.signal.file.display().to_string(),
            "channel": signal.channel,
            "unit": signal.unit,
            "sample_rate": signal.sample_rate,
            "samples": signal.samples.len(),
            "shaft": shaft.source,
            "window": window.to_string(),
            "teeth": format!("{},{}", teeth.0, teeth.1),
            "max_order": analysis.resampled.max_order,
            "samples_per_rev": analysis.resampled.samples_per_rev,
            "direction": report.direction,
            "speed_power": report.speed_power,
            "resampling": "angle-domain Kaiser-windowed sinc (120 dB), docs/model.md §9.13",
            "files": files,
        }));
        write_json(&dir.join("run.json"), &manifest.into_value())?;
        crate::interrupt::commit(staging)?;
    }
    Ok(())
}

fn table(r: &OrderReport) -> String {
    use std::fmt::Write;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "input shaft {:.1}..{:.1} rpm, {:.2} revolutions at {} samples/rev; ratio {}, output \
         order {:.6}; {} peaks matched, {} unmatched",
        r.min_rpm,
        r.max_rpm,
        r.revolutions,
        r.samples_per_rev,
        r.ratio,
        r.output_order,
        r.matched.len(),
        r.unmatched.len()
    );
    if r.direction != "monotone" {
        let _ = writeln!(
            t,
            "following the {} strokes only, joined in angle",
            r.direction
        );
    }
    if r.speed_power > 0.0 {
        let _ = writeln!(
            t,
            "amplitudes referred to the top speed of {:.1} rpm (speed power {})",
            r.max_rpm, r.speed_power
        );
    }
    let rows: Vec<_> = r
        .matched
        .iter()
        .map(|m| {
            let (p, q) = (m.predicted_order, m.measured_order);
            (m.family, m.n, m.k, p, q, m.amplitude)
        })
        .collect();
    let unmatched: Vec<_> = r.unmatched.iter().map(|u| (u.order, u.amplitude)).collect();
    match_table(
        &mut t,
        r.amplitude_unit.as_deref(),
        ("order", 15, 6),
        &rows,
        &unmatched,
    );
    let _ = writeln!(t, "amplitudes: {}", r.amplitude_convention);
    t
}

/// The families' names in orders, by marker group.
const ORDER_LEGEND: [(Family, &str); 4] = [
    (Family::CarrierInput, "C0 = n"),
    (Family::CarrierMinus, "C- = n - (n-1)/i"),
    (Family::CarrierPlus, "C+ = n - (n+1)/i"),
    (Family::OddOrder, "odd n"),
];

/// Writes the order spectrum (npy, csv), its peaks and its plots with the carriers marked.
fn write_outputs(
    dir: &std::path::Path,
    title: &str,
    unit: Option<&str>,
    analysis: &OrderAnalysis,
) -> Result<Vec<serde_json::Value>> {
    let s = &analysis.spectrum;
    write_spectrum_table(dir, "order_spectrum", s, true, "order")?;
    write_peaks_as(dir, &analysis.peaks, "order")?;
    // The carriers that stand above the order spectrum's floor.
    let markers = markers_of(analysis.lines.lines.iter().filter(|l| {
        l.k == 0
            && matches!(
                l.family,
                Family::CarrierInput | Family::CarrierMinus | Family::CarrierPlus
            )
    }));
    let markers = crate::plot::markers_above_floor(&s.frequencies(), &s.amplitude, &markers);
    let legend: Vec<(usize, &str)> = ORDER_LEGEND
        .iter()
        .filter(|(f, _)| markers.iter().any(|m| m.group == group(*f)))
        .map(|(f, name)| (group(*f), *name))
        .collect();
    let mut files = vec![
        file(
            "order_spectrum.csv",
            "order spectrum: order (of the input shaft), amplitude (an order component of amplitude A reads A)",
        ),
        file("order_spectrum.npy", "the same as float64, shape (bins, 2)"),
        file(
            "peaks.csv",
            "detected peaks: order, amplitude, noise floor, height and prominence in dB",
        ),
    ];
    for f in plot_both_scales(
        dir,
        "order_spectrum",
        title,
        unit,
        s,
        &Decorations {
            markers: &markers,
            legend: &legend,
            x_label: Some("order of the input shaft"),
            ..Default::default()
        },
    )? {
        files.push(
            json!({"name": f, "holds": "the order spectrum, the carriers C0, C-, C+ marked"}),
        );
    }
    Ok(files)
}
