//! `hdvib orders` and `hdvib spectrogram` on a synthetic run directory: a 600 → 3000 rpm run-up
//! of the 200/202 drive's carriers, with its angle, speed and tacho channels (as `simulate` will
//! write them), and their one-line errors.

mod common;

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use common::{assert_one_line_error, hdvib, read_json, stderr};
use hdvib_io::write::{write_json, write_npy};
use serde_json::json;

const FS: f64 = 4096.0;
const SECONDS: usize = 20;

/// The run-up's angle: 10 → 50 rev/s in 20 s, `φ = 2π (10 t + t²)` (600 revolutions).
fn angle(t: f64) -> f64 {
    2.0 * PI * (10.0 * t + t * t)
}

/// Writes a run directory with channels yf.acc (the C0, C-, C+ carriers n = 2, 4, 6, amplitude
/// 1/n, 0.8/n, 0.3/n), w.angle (rad), w.speed (rpm), tacho (0/1, 4 pulses per revolution),
/// flat (zeros) and back (an angle that turns back half way).
fn write_run(dir: &Path) -> PathBuf {
    let run = dir.join("runup");
    std::fs::create_dir_all(&run).unwrap();
    let i = 101.0;
    let samples = SECONDS * FS as usize;
    let mut data = Vec::with_capacity(6 * samples);
    for j in 0..samples {
        let t = j as f64 / FS;
        let phi = angle(t);
        let mut x = 0.0;
        let mut m = 0.0;
        for n in [2.0, 4.0, 6.0] {
            for (o, a) in [
                (n, 1.0 / n),
                (n - (n - 1.0) / i, 0.8 / n),
                (n - (n + 1.0) / i, 0.3 / n),
            ] {
                x += a * (o * phi + m).sin();
                m += 1.0;
            }
        }
        let tacho = if (phi * 4.0 / (2.0 * PI)).rem_euclid(1.0) < 0.5 {
            1.0
        } else {
            0.0
        };
        let back = if t < 10.0 { phi } else { angle(20.0 - t) };
        data.extend([x, phi, 60.0 * (10.0 + 2.0 * t), tacho, 0.0, back]);
    }
    write_npy(&run.join("response.npy"), &data, 6).unwrap();
    let channels: Vec<_> = [
        ("yf.acc", "m/s^2"),
        ("w.angle", "rad"),
        ("w.speed", "rpm"),
        ("tacho", "1"),
        ("flat", "1"),
        ("back", "rad"),
    ]
    .iter()
    .map(|(name, unit)| json!({"name": name, "unit": unit}))
    .collect();
    write_json(
        &run.join("run.json"),
        &json!({"sample_rate": FS, "samples": samples, "channels": channels,
                "data": "response.npy", "format": "npy"}),
    )
    .unwrap();
    run
}

/// Runs `hdvib orders RUN ARGS --json` and returns the report.
fn orders_json(run: &Path, args: &[&str]) -> serde_json::Value {
    let mut all = vec![
        "orders",
        run.to_str().unwrap(),
        "--max-order",
        "8",
        "--json",
    ];
    all.extend(args);
    let o = hdvib(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The carriers C0, C-, C+ of n = 2, 4, 6 are matched within 0.01 order; returns the worst.
fn check_carriers(report: &serde_json::Value) -> f64 {
    let matched = report["matched"].as_array().unwrap();
    for m in matched {
        let keys: Vec<&str> = m.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        assert_eq!(
            keys,
            [
                "family",
                "n",
                "k",
                "predicted_order",
                "measured_order",
                "amplitude"
            ]
        );
    }
    let mut worst = 0.0f64;
    for family in ["C0", "C-", "C+"] {
        for n in [2, 4, 6] {
            let m = matched
                .iter()
                .find(|m| m["family"] == family && m["n"] == n && m["k"] == 0)
                .unwrap_or_else(|| panic!("{family} n = {n} not matched: {report}"));
            let error = (m["measured_order"].as_f64().unwrap()
                - m["predicted_order"].as_f64().unwrap())
            .abs();
            assert!(error < 0.01, "{m}");
            worst = worst.max(error);
        }
    }
    worst
}

#[test]
fn orders_of_a_run_up_match_the_carriers_from_each_speed_source() {
    let tmp = tempfile::tempdir().unwrap();
    let run = write_run(tmp.path());
    let report = orders_json(&run, &["--angle-channel", "w.angle"]);
    for key in [
        "ratio",
        "output_order",
        "revolutions",
        "samples_per_rev",
        "max_order",
        "min_rpm",
        "max_rpm",
        "tolerance_order",
        "direction",
        "speed_power",
        "matched",
        "unmatched",
        "amplitude_unit",
        "amplitude_convention",
    ] {
        assert!(report.get(key).is_some(), "{key} missing: {report}");
    }
    assert_eq!(report["ratio"], 101.0);
    assert_eq!(report["amplitude_unit"], "m/s^2");
    assert!(
        report["unmatched"].as_array().unwrap().is_empty(),
        "{report}"
    );
    let from_angle = check_carriers(&report);
    let from_speed = check_carriers(&orders_json(&run, &["--rpm-channel", "w.speed"]));
    let from_tacho = check_carriers(&orders_json(&run, &["--tacho", "tacho", "--ppr", "4"]));
    println!(
        "orders: worst carrier order error from the angle {from_angle:.1e}, the speed \
         {from_speed:.1e}, the tacho {from_tacho:.1e}"
    );
    // The table, and the output directory.
    let out = tmp.path().join("orders");
    let o = hdvib(&[
        "orders",
        run.to_str().unwrap(),
        "--angle-channel",
        "w.angle",
        "--max-order",
        "8",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.starts_with("input shaft 600.0..3000.0 rpm, 599.50 revolutions at 32 samples/rev"),
        "{table}"
    );
    assert!(
        table.contains("C-       4   0        3.970297        3.970297"),
        "{table}"
    );
    for f in [
        "orders.json",
        "order_spectrum.csv",
        "order_spectrum.npy",
        "peaks.csv",
        "order_spectrum_linear.png",
        "order_spectrum_log.svg",
        "run.json",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let manifest = read_json(&out.join("run.json"));
    assert_eq!(manifest["command"], "orders");
    assert_eq!(manifest["shaft"], "--angle-channel w.angle");
    assert_eq!(read_json(&out.join("orders.json")), report);
    let csv = std::fs::read_to_string(out.join("order_spectrum.csv")).unwrap();
    assert!(csv.starts_with("order,amplitude\n"), "{}", &csv[..40]);
}

#[test]
fn orders_at_a_constant_speed_from_an_npy_file() {
    // 3000 rpm, the carriers of n = 2: the --rpm fallback on a plain npy with --fs.
    let tmp = tempfile::tempdir().unwrap();
    let npy = tmp.path().join("x.npy");
    let x: Vec<f64> = (0..(20 * 4096))
        .map(|j| {
            let phi = 2.0 * PI * 50.0 * j as f64 / FS;
            (2.0 * phi).sin() + 0.5 * ((2.0 - 1.0 / 101.0) * phi).sin()
        })
        .collect();
    write_npy(&npy, &x, 1).unwrap();
    let o = hdvib(&[
        "orders",
        npy.to_str().unwrap(),
        "--fs",
        "4096",
        "--rpm",
        "3000",
        "--max-order",
        "4",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let matched = report["matched"].as_array().unwrap();
    let names: Vec<(&str, u64)> = matched
        .iter()
        .map(|m| (m["family"].as_str().unwrap(), m["n"].as_u64().unwrap()))
        .collect();
    assert_eq!(names, [("C-", 2), ("C0", 2)], "{report}");
    let (lo, hi) = (
        report["min_rpm"].as_f64().unwrap(),
        report["max_rpm"].as_f64().unwrap(),
    );
    assert!(
        (lo - 3000.0).abs() < 1e-6 && (hi - 3000.0).abs() < 1e-6,
        "{report}"
    );
}

#[test]
fn spectrogram_writes_the_stft_and_the_campbell_map() {
    let tmp = tempfile::tempdir().unwrap();
    let run = write_run(tmp.path());
    let out = tmp.path().join("stft");
    let o = hdvib(&[
        "spectrogram",
        run.to_str().unwrap(),
        "--rpm-channel",
        "w.speed",
        "--segment",
        "2048",
        "--overlap",
        "0.5",
        "--max-hz",
        "400",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "spectrogram.npy",
        "times.csv",
        "frequencies.csv",
        "spectrogram.png",
        "spectrogram.svg",
        "campbell.png",
        "campbell.svg",
        "run.json",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let manifest = read_json(&out.join("run.json"));
    assert_eq!(manifest["command"], "spectrogram");
    // 81920 samples in segments of 2048, hop 1024: 79 segments; bins of 2 Hz up to 400 Hz.
    assert_eq!(manifest["segments"], 79);
    assert_eq!(manifest["bins"], 201);
    let npy = std::fs::read(out.join("spectrogram.npy")).unwrap();
    let header = String::from_utf8_lossy(&npy[10..80]);
    assert!(header.contains("'shape': (79, 201)"), "{header}");
    // Segment 0 (centred at 0.25 s) holds C0 n = 2 at 2 × 10.5 rev/s = 21 Hz, read near 1/2.
    let row0: Vec<f64> = npy[npy.len() - 79 * 201 * 8..][..201 * 8]
        .chunks(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    let peak = (0..201)
        .max_by(|&a, &b| row0[a].total_cmp(&row0[b]))
        .unwrap();
    assert!(
        (peak as f64 * 2.0 - 21.0).abs() <= 2.0,
        "peak at {} Hz",
        peak * 2
    );
    let times = std::fs::read_to_string(out.join("times.csv")).unwrap();
    let first: Vec<f64> = times
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(first[1], 0.25);
    assert!((first[2] - 630.0).abs() < 1.0, "{times}");
    // Without a speed source: no Campbell map.
    let plain = tmp.path().join("plain");
    let o = hdvib(&[
        "spectrogram",
        run.to_str().unwrap(),
        "--out",
        plain.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(plain.join("spectrogram.png").exists() && !plain.join("campbell.png").exists());
}

#[test]
fn bad_input_gets_one_line_naming_the_argument() {
    let tmp = tempfile::tempdir().unwrap();
    let run = write_run(tmp.path());
    let r = run.to_str().unwrap();
    let orders = |args: &[&str]| {
        let mut all = vec!["orders", r, "--max-order", "8"];
        all.extend(args);
        hdvib(&all)
    };
    assert_one_line_error(
        &orders(&["--angle-channel", "w.nope"]),
        "--angle-channel w.nope: ",
    );
    assert_one_line_error(
        &orders(&["--angle-channel", "w.nope"]),
        "no channel 'w.nope' in this run; valid channels are: yf.acc, w.angle, w.speed, tacho",
    );
    assert_one_line_error(
        &orders(&["--tacho", "tacho", "--ppr", "0"]),
        "--ppr 0: must be a whole number of pulses per revolution, 1 to 1000000",
    );
    assert_one_line_error(
        &orders(&["--tacho", "flat", "--ppr", "4"]),
        "--tacho flat: the tacho signal has 0 rising edge(s): at least 2 are needed",
    );
    assert_one_line_error(
        &orders(&["--angle-channel", "back"]),
        "--angle-channel back: the shaft angle turns back at sample 40961 (10 s): give a \
         monotone angle, or follow one direction of motion (--direction forward or --direction \
         reverse)",
    );
    // Forward, `back` turns 200 revolutions (199.5 on the grid) before it returns: too few for
    // lines 1/101 order apart.
    assert_one_line_error(
        &orders(&["--angle-channel", "back", "--direction", "forward"]),
        "the record turns 199.53125 revolutions of the input shaft, too few to resolve its lines",
    );
    assert_one_line_error(
        &orders(&["--angle-channel", "w.angle", "--speed-power", "5"]),
        "--speed-power 5: must be a number from 0 to 4 (2 for an acceleration, 1 for a velocity",
    );
    assert_one_line_error(
        &orders(&[
            "--angle-channel",
            "w.angle",
            "--speed-power",
            "2",
            "--min-speed",
            "1",
        ]),
        "--min-speed 1: must be a fraction of the top speed between 0 and 1 (exclusive)",
    );
    let sideways = orders(&["--angle-channel", "w.angle", "--direction", "sideways"]);
    assert!(!sideways.status.success());
    assert!(
        stderr(&sideways).contains("[possible values: monotone, forward, reverse]"),
        "{}",
        stderr(&sideways)
    );
    assert_one_line_error(
        &orders(&["--rpm", "3000", "--teeth", "202,200"]),
        "--teeth \"202,200\": expected NF,NC with 0 < NF < NC",
    );
    assert_one_line_error(
        &orders(&["--angle-channel", "w.angle", "--samples-per-rev", "16"]),
        "--samples-per-rev 16: must be above twice the highest order 8 (at least 17)",
    );
    assert_one_line_error(
        &orders(&["--angle-channel", "w.angle", "--samples-per-rev", "100"]),
        "--samples-per-rev 100: at the record's top speed of 50 rev/s",
    );
    assert_one_line_error(
        &orders(&["--rpm", "nan"]),
        "--rpm NaN: must be a nonzero number",
    );
    let no_source = hdvib(&["orders", r]);
    assert!(!no_source.status.success());
    assert!(
        stderr(&no_source).contains("--angle-channel"),
        "{}",
        stderr(&no_source)
    );
    // A tacho file of another length.
    let short = tmp.path().join("short.npy");
    write_npy(&short, &[0.0, 1.0, 0.0, 1.0], 1).unwrap();
    assert_one_line_error(
        &orders(&["--tacho", short.to_str().unwrap(), "--ppr", "1"]),
        "4 samples at 4096 Hz, but the signal has 81920 samples at 4096 Hz",
    );
    let out = tmp.path().join("s");
    let spectrogram = |args: &[&str]| {
        let mut all = vec!["spectrogram", r, "--out", out.to_str().unwrap()];
        all.extend(args);
        hdvib(&all)
    };
    assert_one_line_error(
        &spectrogram(&["--overlap", "1"]),
        "--overlap 1: must be a fraction of the segment in [0, 1)",
    );
    assert_one_line_error(
        &spectrogram(&["--segment", "100000"]),
        "--segment 100000: must be 1 to 81920 samples",
    );
    assert_one_line_error(
        &spectrogram(&["--segment", "40960", "--overlap", "0.99999"]),
        "--segment 40960 --overlap 0.99999: the STFT (segments × bins) would hold 838922241 \
         values, more than the limit of 33554432",
    );
    assert_one_line_error(
        &spectrogram(&["--max-hz", "5000"]),
        "--max-hz 5000: must be above 0 and at most half the sample rate, 2048 Hz",
    );
    assert!(!out.exists(), "a failed run left its output");
}
