//! `hdvib envelope` and `hdvib indicators` on synthetic records: the JSON keys of their contract,
//! the files of `--out`, and one-line errors.

mod common;

use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

use common::{assert_one_line_error, hdvib, read_json, simulate_sensor, stderr};
use hdvib_io::write::write_npy;

const FS: f64 = 20_000.0;

/// `(1 + 0.3 cos 2π 100 t + 0.1 cos 2π fc t) cos(2π 6000 t)` for 10 s, fc = 100 / 202 Hz (the
/// 200/202 drive at 3000 rpm: 2 fn and fc), as a 1-D .npy.
fn write_am(dir: &Path) -> PathBuf {
    let fc = 100.0 / 202.0;
    let x: Vec<f64> = (0..(10.0 * FS) as usize)
        .map(|j| {
            let t = j as f64 / FS;
            (1.0 + 0.3 * (TAU * 100.0 * t).cos() + 0.1 * (TAU * fc * t).cos())
                * (TAU * 6000.0 * t).cos()
        })
        .collect();
    let path = dir.join("am.npy");
    write_npy(&path, &x, 1).unwrap();
    path
}

/// Impulses every 10 ms ringing at 6 kHz (damping ratio 0.05, peak 8) in unit Gaussian noise, 4 s.
fn write_impulses(dir: &Path) -> PathBuf {
    let mut state = 5u64;
    let mut uniform = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let x: Vec<f64> = (0..(4.0 * FS) as usize)
        .map(|j| {
            let t = (j % 200) as f64 / FS;
            let ringing = 8.0 * (-0.05 * TAU * 6000.0 * t).exp() * (TAU * 6000.0 * t).sin();
            let noise = (-2.0 * uniform().ln()).sqrt() * (TAU * uniform()).cos();
            ringing + noise
        })
        .collect();
    let path = dir.join("impulses.npy");
    write_npy(&path, &x, 1).unwrap();
    path
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let o = hdvib(args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn envelope_prints_band_peaks_and_matches() {
    let tmp = tempfile::tempdir().unwrap();
    let npy = write_am(tmp.path());
    let npy = npy.to_str().unwrap();
    let v = json_of(&[
        "envelope",
        npy,
        "--fs",
        "20000",
        "--band",
        "5000:7000",
        "--json",
    ]);
    assert_eq!(v["band"], serde_json::json!([5000.0, 7000.0]));
    assert_eq!(v["matched"], serde_json::json!([]));
    let peaks = v["peaks"].as_array().unwrap();
    let first = &peaks[0];
    assert!(
        (first["hz"].as_f64().unwrap() - 100.0).abs() < 1e-3,
        "{first}"
    );
    assert!(
        (first["amplitude"].as_f64().unwrap() - 0.3).abs() < 1e-3,
        "{first}"
    );
    let amplitudes: Vec<f64> = peaks
        .iter()
        .map(|p| p["amplitude"].as_f64().unwrap())
        .collect();
    assert!(
        amplitudes.windows(2).all(|w| w[0] >= w[1]),
        "strongest first"
    );

    let v = json_of(&[
        "envelope",
        npy,
        "--fs",
        "20000",
        "--band",
        "5000:7000",
        "--teeth",
        "200,202",
        "--rpm",
        "3000",
        "--json",
    ]);
    let matched = v["matched"].as_array().unwrap();
    let find = |family: &str, n: u64| {
        matched
            .iter()
            .find(|m| m["family"] == family && m["n"] == n && m["k"] == 0)
            .unwrap_or_else(|| panic!("{family} {n} not in {matched:?}"))
    };
    assert!((find("C0", 2)["amplitude"].as_f64().unwrap() - 0.3).abs() < 1e-3);
    assert!((find("fc", 1)["amplitude"].as_f64().unwrap() - 0.1).abs() < 1e-3);
}

#[test]
fn envelope_table_lists_the_matches_strongest_first() {
    // fc (0.1, at 0.495 Hz) and C0 of n = 2 (0.3, at 100 Hz): by frequency fc came first.
    let tmp = tempfile::tempdir().unwrap();
    let npy = write_am(tmp.path());
    let o = hdvib(&[
        "envelope",
        npy.to_str().unwrap(),
        "--fs",
        "20000",
        "--band",
        "5000:7000",
        "--teeth",
        "200,202",
        "--rpm",
        "3000",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    // The matched rows: a family name, n, k, predicted, measured, amplitude.
    let rows: Vec<(String, f64)> = text
        .lines()
        .skip(2)
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .filter(|w| w.len() == 6)
        .map(|w| (w[0].to_string(), w[5].parse().unwrap()))
        .collect();
    assert!(rows.len() >= 2, "{text}");
    assert_eq!(
        (rows[0].0.as_str(), rows[1].0.as_str()),
        ("C0", "fc"),
        "{text}"
    );
    assert!(
        rows.windows(2).all(|w| w[0].1 >= w[1].1),
        "strongest first: {text}"
    );
}

#[test]
fn envelope_auto_writes_the_spectrum_the_kurtogram_and_a_manifest() {
    let tmp = tempfile::tempdir().unwrap();
    let npy = write_impulses(tmp.path());
    let out = tmp.path().join("env");
    let o = hdvib(&[
        "envelope",
        npy.to_str().unwrap(),
        "--fs",
        "20000",
        "--auto",
        "--levels",
        "4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("(kurtogram)"));
    for f in [
        "envelope.json",
        "envelope_spectrum.csv",
        "envelope_spectrum.npy",
        "peaks.csv",
        "envelope_spectrum_linear.png",
        "envelope_spectrum_log.svg",
        "kurtogram.json",
        "kurtogram.csv",
        "kurtogram.png",
        "kurtogram.svg",
        "run.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let report = read_json(&out.join("envelope.json"));
    assert_eq!(report["auto"], true);
    let band: Vec<f64> = report["band"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(band[0] < 6000.0 && 6000.0 < band[1], "{band:?}");
    // The impulses' rate, 100 Hz, is the envelope's strongest line.
    assert!(
        (report["peaks"][0]["hz"].as_f64().unwrap() - 100.0).abs() < 0.5,
        "{report}"
    );
    let gram = read_json(&out.join("kurtogram.json"));
    assert_eq!(gram["levels"].as_array().unwrap().len(), 8);
    let manifest = read_json(&out.join("run.json"));
    assert_eq!(manifest["command"], "envelope");
}

#[test]
fn indicators_print_the_statistics_and_sideband_ratios() {
    let tmp = tempfile::tempdir().unwrap();
    let npy = write_am(tmp.path());
    let npy = npy.to_str().unwrap();
    let v = json_of(&["indicators", npy, "--fs", "20000", "--json"]);
    for key in ["rms", "peak", "crest_factor", "kurtosis", "skewness"] {
        assert!(v[key].is_number(), "{key}: {v}");
    }
    assert_eq!(v["sideband_ratios"], serde_json::json!([]));
    let v = json_of(&[
        "indicators",
        npy,
        "--fs",
        "20000",
        "--teeth",
        "200,202",
        "--rpm",
        "3000",
        "--orders",
        "4",
        "--json",
    ]);
    assert!(v["sideband_ratios"].is_array(), "{v}");
    let text = String::from_utf8(hdvib(&["indicators", npy, "--fs", "20000"]).stdout).unwrap();
    assert!(text.contains("crest factor"), "{text}");
}

#[test]
fn bad_input_gets_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let npy = write_am(tmp.path());
    let npy = npy.to_str().unwrap();
    for band in ["7000:5000", "5000:12000", "-1:100", "abc", "5000"] {
        assert_one_line_error(
            &hdvib(&["envelope", npy, "--fs", "20000", &format!("--band={band}")]),
            &format!("--band {band:?}: expected LO:HI in Hz with 0 <= LO < HI <= 10000 (fs/2)"),
        );
    }
    assert_one_line_error(
        &hdvib(&["envelope", npy, "--fs", "20000", "--auto", "--levels", "30"]),
        "--levels 30: the kurtogram of 200000 samples has levels 1 to 12",
    );
    assert_one_line_error(
        &hdvib(&[
            "envelope", npy, "--fs", "20000", "--band", "10:20", "--taper", "2",
        ]),
        "--taper 2: must be a fraction of the band from 0 to 1",
    );
    assert_one_line_error(
        &hdvib(&[
            "indicators",
            npy,
            "--fs",
            "20000",
            "--teeth",
            "200",
            "--rpm",
            "3000",
        ]),
        "--teeth \"200\": expected NF,NC",
    );
    let csv = tmp.path().join("flat.csv");
    std::fs::write(&csv, "x\n1\n1\n1\n").unwrap();
    assert_one_line_error(
        &hdvib(&["indicators", csv.to_str().unwrap(), "--fs", "10"]),
        "every sample equals 1: a constant record has no kurtosis or skewness",
    );
    let help = String::from_utf8(hdvib(&["envelope", "--help"]).stdout).unwrap();
    assert!(
        help.contains("hdvib envelope rig.wav --auto --json"),
        "{help}"
    );
}

#[test]
fn an_analysis_of_a_clipped_sensor_record_says_so_on_stderr() {
    // A full scale of 1e-9 V clips the healthy drive's sensor.acc (about 1e-6 m/s², 1 V/(m/s²)).
    let tmp = tempfile::tempdir().unwrap();
    let run = |name: &str, full_scale: &str| {
        let dir = tmp.path().join(name);
        let (_, manifest) = simulate_sensor(&dir, full_scale);
        let clipped = manifest["stats"]["sensor"]["clipped_samples"]
            .as_u64()
            .unwrap();
        (dir, clipped)
    };
    let (clipped_run, clipped) = run("clipped", "1e-9");
    let (clean_run, none) = run("clean", "0.2");
    assert!(clipped > 100 && none == 0, "{clipped} {none}");
    let indicators = |dir: &Path, channel: &str| {
        hdvib(&["indicators", dir.to_str().unwrap(), "--channel", channel])
    };
    // Its stderr but the note of what came from run.json and the warning that this short
    // record cannot resolve the drive's sidebands.
    let others = |o: &std::process::Output| -> String {
        stderr(o)
            .lines()
            .filter(|l| !l.starts_with("note: from ") && !l.starts_with("warning: record of "))
            .map(|l| format!("{l}\n"))
            .collect()
    };
    let o = indicators(&clipped_run, "sensor.acc");
    assert!(o.status.success(), "{}", stderr(&o));
    let e = others(&o);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.starts_with("note: ")
            && e.contains(&format!(
                "{clipped} of 2560 samples of sensor.acc were clipped"
            ))
            && e.contains("sensor.adc_full_scale"),
        "{e}"
    );
    // Nothing for the other channels, or for a record that did not clip.
    for (dir, channel) in [(&clipped_run, "yf.acc"), (&clean_run, "sensor.acc")] {
        let o = indicators(dir, channel);
        assert!(
            o.status.success() && others(&o).is_empty(),
            "{}",
            stderr(&o)
        );
    }
}

/// A config with exp1's assumed bearing geometry and one bearing defect at `location` (1 mm wide,
/// 0.1 µm deep), in `dir`.
fn bearing_config(dir: &Path, location: &str) -> PathBuf {
    let path = dir.join(format!("{location}.toml"));
    std::fs::write(
        &path,
        format!(
            "[rollers]\norbit = {{ ball_diameter = 0.00476, pitch_diameter = 0.0548, \
             contact_angle = 0.0 }}\n[[faults]]\nkind = \"bearing\"\nlocation = \"{location}\"\n\
             width = 1e-3\ndepth = 1e-7\n"
        ),
    )
    .unwrap();
    path
}

/// The strongest peak of an envelope report and the line it matched, if any.
fn strongest(report: &serde_json::Value) -> (f64, Option<&serde_json::Value>) {
    let top = report["peaks"][0]["hz"].as_f64().unwrap();
    let m = report["matched"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["measured_hz"].as_f64() == Some(top));
    (top, m)
}

/// Every peak of an `--auto` report lies at or below the band filter's width.
fn assert_peaks_below_width(report: &serde_json::Value) {
    let band = &report["band"];
    let width = band[1].as_f64().unwrap() - band[0].as_f64().unwrap()
        + report["taper_hz"].as_f64().unwrap();
    for p in report["peaks"].as_array().unwrap() {
        assert!(p["hz"].as_f64().unwrap() <= width, "{p} above {band}");
    }
}

#[test]
fn envelope_auto_on_noise_free_bearing_runs_finds_the_defect_or_says_so() {
    // Issue 24 item 4: exp1 at 3000 rpm, one period, no noise, yf.acc. Before, the inner race's
    // band was 12.8-25.6 kHz (kurtosis 3060 of round-off, 1e-14 per bin) and its strongest
    // envelope lines 1.98, 2.97, 3.96 Hz (the output's harmonics), reported as a result.
    let tmp = tempfile::tempdir().unwrap();
    for location in ["inner_race", "outer_race"] {
        let config = bearing_config(tmp.path(), location);
        let run = tmp.path().join(location);
        let o = hdvib(&[
            "simulate",
            "--config",
            config.to_str().unwrap(),
            "--set",
            "simulation.periods=1",
            "--channels",
            "yf.acc",
            "-q",
            "--out",
            run.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let o = hdvib(&[
            "envelope",
            run.to_str().unwrap(),
            "--channel",
            "yf.acc",
            "--auto",
            "--teeth",
            "200,202",
            "--rpm",
            "3000",
            "--json",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_peaks_below_width(&r);
        let (top, m) = strongest(&r);
        eprintln!(
            "{location}: band {}, K = {}, strongest {top} Hz = {m:?}, warning {}",
            r["band"], r["band_kurtosis"], r["band_warning"]
        );
        let fault_top = m.is_some_and(|m| m["family"] == "BPFI" || m["family"] == "BPFO");
        if location == "inner_race" {
            // The defect's own line, BPFI = 570.60 Hz, is the strongest.
            let m = m.unwrap();
            assert_eq!(
                (&m["family"], &m["n"], &m["k"]),
                (&"BPFI".into(), &1.into(), &0.into())
            );
            assert!(r["band_warning"].is_null(), "{r}");
        } else if r["band_warning"].is_null() {
            assert!(fault_top, "{r}");
        } else {
            // No band holds the family: said, on stderr too.
            assert!(stderr(&o).contains("no band found"), "{}", stderr(&o));
        }
    }
}

#[test]
fn envelope_auto_on_a_carrier_dominated_int16_record_finds_the_bpfo_band() {
    // Issue 24 item 4: a record whose spectrum is dominated by the carriers (79.6 Hz and its
    // harmonics, amplitude 1/m), with a weak outer-race defect (impulses at BPFO = 383.518 Hz for
    // exp1's bearing at 2400 rpm, ringing at 3.4 kHz, amplitude 0.05) in noise of 0.01, quantised
    // as an int16 ADC of ±4 would. The ideal band-pass of before chose, at the faults' level 4,
    // the carriers' band 0-1600 Hz (kurtosis 0.40, their beating), whose envelope's strongest line
    // is the carrier; at the default level 10, 450-475 Hz beside the carrier at 477.6 Hz.
    let tmp = tempfile::tempdir().unwrap();
    let (fs, n) = (51_200.0, 1usize << 18);
    let (bpfo, step) = (383.518_248, 4.0 / 32_768.0);
    let mut state = 17u64;
    let mut uniform = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let x: Vec<f64> = (0..n)
        .map(|j| {
            let t = j as f64 / fs;
            let carriers: f64 = (1..=8)
                .map(|m| (TAU * 79.6 * m as f64 * t + 0.7 * m as f64).sin() / m as f64)
                .sum();
            let mut impulses = 0.0;
            let mut u = t % (1.0 / bpfo);
            while u <= t && u < 0.01 {
                impulses += 0.05 * (-1000.0 * u).exp() * (TAU * 3400.0 * u).sin();
                u += 1.0 / bpfo;
            }
            let noise = 0.01 * (-2.0 * uniform().ln()).sqrt() * (TAU * uniform()).cos();
            ((carriers + impulses + noise) / step)
                .round()
                .clamp(-32768.0, 32767.0)
                * step
        })
        .collect();
    let npy = tmp.path().join("carriers.npy");
    write_npy(&npy, &x, 1).unwrap();
    let config = bearing_config(tmp.path(), "outer_race");
    let r = json_of(&[
        "envelope",
        npy.to_str().unwrap(),
        "--fs",
        "51200",
        "--auto",
        "--teeth",
        "200,202",
        "--rpm",
        "2400",
        "--faults",
        config.to_str().unwrap(),
        "--json",
    ]);
    assert_peaks_below_width(&r);
    let (top, m) = strongest(&r);
    eprintln!(
        "carriers: band {}, K = {}, strongest {top} Hz = {m:?}",
        r["band"], r["band_kurtosis"]
    );
    assert!(r["band_warning"].is_null(), "{r}");
    let m = m.unwrap_or_else(|| panic!("{r}"));
    assert_eq!(
        (&m["family"], &m["n"], &m["k"]),
        (&"BPFO".into(), &1.into(), &0.into())
    );
    // The band is above the carriers that dominate the record.
    assert!(
        r["band"][0].as_f64().unwrap() > 8.0 * 79.6 * 1.5,
        "{}",
        r["band"]
    );
}
