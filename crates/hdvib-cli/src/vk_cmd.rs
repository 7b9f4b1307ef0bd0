//! `hdvib orders --vk ORDERS`: Vold-Kalman order tracking (the waveform, amplitude and phase of
//! each order at every sample), and the record's rpm-order and rpm-frequency maps.

use std::f64::consts::PI;
use std::path::Path;

use anyhow::{anyhow, bail, Result};
use hdvib::diagnostics::order_maps::{rpm_frequency_map, rpm_order_map, RpmMap, RpmOrderOptions};
use hdvib::diagnostics::vold_kalman::{vold_kalman, VkOptions, VoldKalman};
use hdvib::error::brief;
use hdvib::signal::{angle_from_speed, SignalError, StftOptions, Window};
use hdvib_io::manifest::{file, Manifest};
use hdvib_io::read::{read_speed_table, Signal};
use hdvib_io::write::{write_csv_table, write_json, write_npy};
use serde::Serialize;
use serde_json::json;

use crate::orders_cmd::OrdersArgs;
use crate::plot::{write_heat_map, write_spectrum_plot, HeatMap, SpectrumPlot};
use crate::run_defaults::RunDefaults;

/// The dynamic range of the maps' pictures, dB below their largest amplitude.
const RANGE_DB: f64 = 80.0;

/// The envelopes are reported (JSON, CSV, plots) at this many points per Hz of bandwidth: the
/// envelope holds nothing above about half the bandwidth, so 20 points per Hz sample it ten
/// times faster than that (every sample of a record sampled slower).
const ENVELOPE_POINTS_PER_HZ: f64 = 20.0;

/// One tracked order as `--json` prints it.
#[derive(Debug, Serialize)]
struct OrderEnvelope {
    order: f64,
    time_s: Vec<f64>,
    amplitude: Vec<f64>,
    phase: Vec<f64>,
}

/// What `--json` prints.
#[derive(Debug, Serialize)]
struct VkReport {
    orders: Vec<OrderEnvelope>,
    bandwidth_hz: f64,
    differences: u32,
    weighting: f64,
    sample_rate: f64,
    samples: usize,
    /// Every this many samples the envelopes are given.
    envelope_step: usize,
    shaft: String,
    amplitude_unit: Option<String>,
    amplitude_convention: &'static str,
}

/// The shaft angle at every sample of `signal` from a speed table file (`time_s,rpm`, as
/// `operation.speed`'s `table_file`): the speed linearly interpolated at each sample time
/// (`j / fs`), integrated to the angle (trapezoid).
pub fn angle_from_speed_file(path: &Path, signal: &Signal) -> Result<Vec<f64>> {
    let name = path.display().to_string();
    let table = read_speed_table(&name, "--speed: cannot read").map_err(|e| anyhow!("{e}"))?;
    if table.len() < 2 {
        bail!(
            "--speed {name}: {} row(s): give at least 2 rows time_s,rpm",
            table.len()
        );
    }
    for (i, w) in table.windows(2).enumerate() {
        if !(w[0][0].is_finite() && w[1][0] > w[0][0]) {
            bail!(
                "--speed {name}: row {}: time {} s after {} s: the times must be finite and \
                 increasing",
                i + 2,
                brief(w[1][0]),
                brief(w[0][0])
            );
        }
    }
    if let Some((i, row)) = table.iter().enumerate().find(|(_, r)| !r[1].is_finite()) {
        bail!(
            "--speed {name}: row {}: rpm {}: every speed must be a finite number",
            i + 1,
            row[1]
        );
    }
    let fs = signal.sample_rate;
    let n = signal.samples.len();
    let end = (n - 1) as f64 / fs;
    let (first, last) = (table[0][0], table[table.len() - 1][0]);
    let slack = 0.5 / fs;
    if first > slack || last < end - slack {
        bail!(
            "--speed {name}: the table covers {} to {} s, but the record lasts from 0 to {} s: \
             give the speed over the whole record",
            brief(first),
            brief(last),
            brief(end)
        );
    }
    let mut i = 0;
    let rpm: Vec<f64> = (0..n)
        .map(|j| {
            let t = j as f64 / fs;
            while i + 2 < table.len() && table[i + 1][0] < t {
                i += 1;
            }
            let (a, b) = (table[i], table[i + 1]);
            let f = ((t - a[0]) / (b[0] - a[0])).clamp(0.0, 1.0);
            a[1] + f * (b[1] - a[1])
        })
        .collect();
    angle_from_speed(&rpm, fs).map_err(|e| anyhow!("--speed {name}: {e}"))
}

/// A Vold-Kalman error in the terms of the command line.
fn in_flags(args: &OrdersArgs, e: SignalError) -> anyhow::Error {
    match e {
        SignalError::Parameter {
            name,
            value,
            expected,
        } => {
            let flag = match name {
                "orders" => "--vk",
                "bandwidth_hz" => "--bandwidth",
                "differences" => "--differences",
                "max_order" => "--max-order",
                "samples_per_rev" => "--samples-per-rev",
                _ => {
                    return anyhow!(
                        "{}: {name} = {value}: {expected}",
                        args.signal.file.display()
                    )
                }
            };
            anyhow!("{flag} {value}: {expected}")
        }
        other => anyhow!("{}: {other}", args.signal.file.display()),
    }
}

/// The top shaft speed of an angle sampled at `fs`, rev/s.
fn top_speed(angle: &[f64], fs: f64) -> f64 {
    let step = angle
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    step * fs / (2.0 * PI)
}

/// Runs `hdvib orders --vk ORDERS`.
pub fn run(args: &OrdersArgs, orders: &[f64]) -> Result<()> {
    let mut run = RunDefaults::of(&args.signal.file)?;
    let signal = args.signal.read()?;
    let fs = signal.sample_rate;
    if orders.is_empty() {
        bail!("--vk: give the orders to track, e.g. --vk 1,2,0.5");
    }
    if let Some(k) = orders.iter().find(|k| !(k.is_finite() && **k > 0.0)) {
        bail!(
            "--vk {}: every order must be a number > 0 (cycles per revolution of the input shaft)",
            brief(*k)
        );
    }
    if !(args.bandwidth.is_finite() && args.bandwidth > 0.0) {
        bail!(
            "--bandwidth {}: must be a number of Hz > 0 (the full -3 dB width of each order's band)",
            brief(args.bandwidth)
        );
    }
    let (angle, source) = if let Some(path) = &args.speed {
        (
            angle_from_speed_file(path, &signal)?,
            format!("--speed {}", path.display()),
        )
    } else {
        let shaft_args = args.shaft.or_run(&mut run);
        if !shaft_args.given() {
            bail!(
                "give a speed: --speed FILE (time_s,rpm), --angle-channel C, --rpm-channel C, \
                 --tacho FILE_OR_CHANNEL --ppr N, or --rpm R"
            );
        }
        let shaft = shaft_args.angle(&args.signal, &signal)?;
        (shaft.angle, shaft.source)
    };
    let options = VkOptions {
        bandwidth_hz: args.bandwidth,
        differences: args.differences,
    };
    let staging = args.out.staging(&crate::args::given([
        Some(args.signal.file.as_path()),
        args.shaft.tacho.as_deref().map(Path::new),
        args.speed.as_deref(),
    ]))?;
    let vk = vold_kalman(&signal.samples, &angle, fs, orders, &options)
        .map_err(|e| in_flags(args, e))?;
    crate::interrupt::check()?;
    let maps = match &staging {
        Some(_) => Some(maps(args, &signal, &angle)?),
        None => None,
    };
    crate::interrupt::check()?;
    // After the last step that can fail: a failure prints its one line only.
    run.report();
    let step = ((fs / (ENVELOPE_POINTS_PER_HZ * args.bandwidth)).floor() as usize).max(1);
    let report = report_of(&vk, step, &source, &signal);
    crate::output::report(args.json, &report, table)?;
    if let Some(staging) = staging {
        let dir = staging.dir();
        let mut files = vec![crate::output::report_file(dir, "vk.json", &report)?];
        files.extend(write_vk(dir, args, &signal, &vk, &report)?);
        if let Some((order_map, frequency_map)) = &maps {
            files.extend(write_maps(dir, args, &signal, order_map, frequency_map)?);
        }
        files.push(file("run.json", "this manifest"));
        let manifest = Manifest::new("orders").extend(json!({
            "input": args.signal.file.display().to_string(),
            "channel": signal.channel,
            "unit": signal.unit,
            "sample_rate": fs,
            "samples": signal.samples.len(),
            "shaft": source,
            "vk_orders": orders,
            "bandwidth_hz": vk.bandwidth_hz,
            "differences": vk.differences,
            "weighting": vk.weighting,
            "method": "second-generation Vold-Kalman filter, joint orders, banded LDLT (docs/model.md §17.4)",
            "files": files,
        }));
        write_json(&dir.join("run.json"), &manifest.into_value())?;
        crate::interrupt::commit(staging)?;
    }
    Ok(())
}

fn report_of(vk: &VoldKalman, step: usize, source: &str, signal: &Signal) -> VkReport {
    let n = signal.samples.len();
    let fs = vk.sample_rate;
    let kept: Vec<usize> = (0..n).step_by(step).collect();
    VkReport {
        orders: vk
            .orders
            .iter()
            .map(|o| OrderEnvelope {
                order: o.order,
                time_s: kept.iter().map(|&j| j as f64 / fs).collect(),
                amplitude: kept.iter().map(|&j| o.amplitude[j]).collect(),
                phase: kept.iter().map(|&j| o.phase[j]).collect(),
            })
            .collect(),
        bandwidth_hz: vk.bandwidth_hz,
        differences: vk.differences,
        weighting: vk.weighting,
        sample_rate: fs,
        samples: n,
        envelope_step: step,
        shaft: source.to_string(),
        amplitude_unit: signal.unit.clone(),
        amplitude_convention:
            "peak: a component A cos(k theta + phase) reads amplitude A, phase in rad",
    }
}

fn table(r: &VkReport) -> String {
    use std::fmt::Write;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "Vold-Kalman filter: {} orders, bandwidth {} Hz (-3 dB), differences of order {}, {} \
         samples at {} Hz; shaft from {}",
        r.orders.len(),
        brief(r.bandwidth_hz),
        r.differences,
        r.samples,
        brief(r.sample_rate),
        r.shaft
    );
    let unit = r.amplitude_unit.as_deref().unwrap_or("");
    let _ = writeln!(
        t,
        "{:>12} {:>14} {:>14} {:>14}  amplitude {unit}",
        "order", "min", "median", "max"
    );
    for o in &r.orders {
        let mut a = o.amplitude.clone();
        a.sort_by(f64::total_cmp);
        let _ = writeln!(
            t,
            "{:>12} {:>14.6e} {:>14.6e} {:>14.6e}",
            brief(o.order),
            a[0],
            a[a.len() / 2],
            a[a.len() - 1]
        );
    }
    t
}

/// The rpm-order map (orders up to `--max-order`, lowered to what the record's rate holds at its
/// top speed) and the rpm-frequency map (4096-sample segments, 75 % overlap).
fn maps(args: &OrdersArgs, signal: &Signal, angle: &[f64]) -> Result<(RpmMap, RpmMap)> {
    let fs = signal.sample_rate;
    let x = &signal.samples;
    let top = top_speed(angle, fs);
    // With N = 4K samples per revolution the kernel's band ends at order 3K: 3K f_max ≤ fs/2.
    let max_order = args.max_order.min(fs / (6.0 * top));
    let mut options = RpmOrderOptions::new(max_order);
    // The kernel's band, to order N − K, must stay below half the sample rate at the top speed.
    let room = (fs / (2.0 * top) + max_order).floor();
    if room.is_finite() && room >= 1.0 {
        options.samples_per_rev = options.samples_per_rev.min(room as usize);
    }
    if let Some(n) = args.samples_per_rev {
        options.samples_per_rev = n;
    }
    let order_map = rpm_order_map(x, angle, fs, &options).map_err(|e| match e {
        SignalError::Parameter {
            name,
            value,
            expected,
        } => anyhow!("the rpm-order map: {name} = {value}: {expected}"),
        other => anyhow!(
            "the rpm-order map of {}: {other}",
            args.signal.file.display()
        ),
    })?;
    let segment = x.len().min(4096);
    let stft = StftOptions {
        overlap: 3 * segment / 4,
        window: Window::Hann,
        ..StftOptions::new(segment)
    };
    let frequency_map = rpm_frequency_map(x, angle, fs, &stft).map_err(|e| {
        anyhow!(
            "the rpm-frequency map of {}: {e}",
            args.signal.file.display()
        )
    })?;
    Ok((order_map, frequency_map))
}

/// Writes the waveforms, the envelopes and their plots.
fn write_vk(
    dir: &Path,
    args: &OrdersArgs,
    signal: &Signal,
    vk: &VoldKalman,
    report: &VkReport,
) -> Result<Vec<serde_json::Value>> {
    let n = signal.samples.len();
    let k = vk.orders.len();
    let mut waveforms = Vec::with_capacity(n * k);
    let mut envelopes = Vec::with_capacity(n * 2 * k);
    for j in 0..n {
        for o in &vk.orders {
            waveforms.push(o.waveform[j]);
            envelopes.push(o.amplitude[j]);
            envelopes.push(o.phase[j]);
        }
    }
    write_npy(&dir.join("vk_waveforms.npy"), &waveforms, k)?;
    write_npy(&dir.join("vk_envelopes.npy"), &envelopes, 2 * k)?;
    let mut header = vec!["time_s".to_string()];
    for o in &vk.orders {
        header.push(format!("amplitude_{}", brief(o.order)));
        header.push(format!("phase_{}", brief(o.order)));
    }
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let rows = report.orders[0].time_s.len();
    write_csv_table(
        &dir.join("vk_envelopes.csv"),
        &header,
        (0..rows).map(|i| {
            let mut row = vec![format!("{}", report.orders[0].time_s[i])];
            for o in &report.orders {
                row.push(format!("{}", o.amplitude[i]));
                row.push(format!("{}", o.phase[i]));
            }
            row
        }),
    )?;
    let mut files = vec![
        file(
            "vk_waveforms.npy",
            "each order's waveform at every sample, float64, shape (samples, orders), in the order of --vk",
        ),
        file(
            "vk_envelopes.npy",
            "each order's amplitude and phase (rad) at every sample, float64, shape (samples, 2 x orders): amplitude, phase of the first order, then the next",
        ),
        file(
            "vk_envelopes.csv",
            "time_s, then amplitude and phase (rad) of each order, every envelope_step samples (20 points per Hz of bandwidth)",
        ),
    ];
    let unit = signal.unit.as_deref();
    for (i, o) in report.orders.iter().enumerate() {
        crate::interrupt::check()?;
        let name = format!("vk_amplitude_{i}");
        let title = format!(
            "{} ({}): order {} of the input shaft (Vold-Kalman, {} Hz band)",
            args.signal.file.display(),
            signal.channel,
            brief(o.order),
            brief(vk.bandwidth_hz)
        );
        let y_label = match unit {
            Some(u) => format!("amplitude [{u}]"),
            None => "amplitude".to_string(),
        };
        write_spectrum_plot(
            &SpectrumPlot {
                title: &title,
                x_label: "time [s]",
                y_label: &y_label,
                frequencies: &o.time_s,
                amplitudes: &o.amplitude,
                log_y: false,
                band: None,
                markers: &[],
                legend: &[],
            },
            &dir.join(format!("{name}.png")),
            &dir.join(format!("{name}.svg")),
        )?;
        files.push(json!({"name": format!("{name}.png"), "holds": format!("the amplitude of order {} against time", brief(o.order))}));
        files.push(json!({"name": format!("{name}.svg"), "holds": "the same as SVG"}));
    }
    Ok(files)
}

/// Amplitudes in dB re the largest, floored at `-RANGE_DB`.
fn db(values: &[f64]) -> Vec<f64> {
    let top = values.iter().cloned().fold(0.0, f64::max);
    values
        .iter()
        .map(|a| {
            if top > 0.0 && *a > 0.0 {
                (20.0 * (a / top).log10()).max(-RANGE_DB)
            } else {
                -RANGE_DB
            }
        })
        .collect()
}

/// Writes the two maps as arrays (npy and CSV axes) and pictures.
fn write_maps(
    dir: &Path,
    args: &OrdersArgs,
    signal: &Signal,
    order_map: &RpmMap,
    frequency_map: &RpmMap,
) -> Result<Vec<serde_json::Value>> {
    let mut files = Vec::new();
    for (name, map, row_name, y_label) in [
        ("rpm_order", order_map, "order", "order of the input shaft"),
        (
            "rpm_frequency",
            frequency_map,
            "frequency_hz",
            "frequency [Hz]",
        ),
    ] {
        crate::interrupt::check()?;
        write_npy(
            &dir.join(format!("{name}.npy")),
            &map.values,
            map.rows.len(),
        )?;
        write_csv_table(
            &dir.join(format!("{name}_segments.csv")),
            &["segment", "time_s", "rpm"],
            map.rpm
                .iter()
                .zip(&map.time_s)
                .enumerate()
                .map(|(s, (r, t))| [s.to_string(), format!("{t}"), format!("{r}")]),
        )?;
        write_csv_table(
            &dir.join(format!("{name}_rows.csv")),
            &[row_name],
            map.rows.iter().map(|v| [format!("{v}")]),
        )?;
        let title = format!(
            "{} ({}): {} map",
            args.signal.file.display(),
            signal.channel,
            name.replace('_', "-")
        );
        write_heat_map(
            &HeatMap {
                title: &title,
                x_label: "input speed [rpm]",
                y_label,
                value_label: "amplitude [dB re max]",
                columns: &map.rpm,
                rows: &map.rows,
                values: &db(&map.values),
                range: (-RANGE_DB, 0.0),
                lines: &[],
            },
            &dir.join(format!("{name}.png")),
            &dir.join(format!("{name}.svg")),
        )?;
        files.push(json!({"name": format!("{name}.npy"), "holds": format!("the {name} map's amplitudes, float64, shape (segments, rows): a component of amplitude A on a bin reads A")}));
        files.push(json!({"name": format!("{name}_segments.csv"), "holds": "segment, time_s (its centre), rpm (its mean input speed) of each row of the npy"}));
        files.push(json!({"name": format!("{name}_rows.csv"), "holds": format!("the {row_name} of each column of the npy")}));
        files.push(json!({"name": format!("{name}.png"), "holds": "the map against the input speed, dB re its largest"}));
        files.push(json!({"name": format!("{name}.svg"), "holds": "the same as SVG"}));
    }
    Ok(files)
}
