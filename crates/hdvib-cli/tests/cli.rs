//! The `hdvib` binary end to end: outputs a user opens elsewhere, the manifest, atomic writes,
//! and one-line errors for bad input.

use std::path::Path;
mod common;
use common::*;

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap()
}

const SHORT: [&str; 4] = [
    "--set",
    "simulation.duration=0.02",
    "--set",
    "simulation.settle=0.01",
];

#[test]
fn simulate_writes_npy_and_a_manifest() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let mut args = vec!["simulate", "--quiet", "--out", out.to_str().unwrap()];
    args.extend(SHORT);
    let o = hdvib(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        o.stdout.is_empty() && o.stderr.is_empty(),
        "a successful run prints nothing"
    );
    let m = manifest(&out);
    assert_eq!(m["hdvib_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(m["samples"], 1024);
    assert_eq!(m["sample_rate"], 51200.0);
    assert_eq!(m["t0"], 0.01);
    assert_eq!(m["data"], "response.npy");
    assert_eq!(m["format"], "npy");
    assert_eq!(m["config"]["drive"]["flexspline_teeth"], 200);
    assert_eq!(m["config"]["simulation"]["duration"], 0.02);
    let channels = m["channels"].as_array().unwrap();
    assert_eq!(channels.len(), 27);
    assert_eq!(channels[14]["name"], "yf.acc");
    assert_eq!(channels[14]["unit"], "m/s^2");
    // The npy reads back with the announced shape (parsed by hand: magic, header, data).
    let bytes = std::fs::read(out.join("response.npy")).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY");
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
    assert!(
        header.contains("'descr': '<f8'") && header.contains("'shape': (1024, 27"),
        "{header}"
    );
    assert_eq!(bytes.len() - 10 - header_len, 1024 * 27 * 8);
    // Nothing but the announced files, no staging leftovers beside the directory.
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 1);
}

#[test]
fn csv_and_wav_hold_the_same_samples() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("csv");
    let mut args = vec![
        "simulate",
        "-q",
        "--channels",
        "yf.acc,xf.disp",
        "--format",
        "csv",
        "--wav",
        "yf.acc",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(SHORT);
    let o = hdvib(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(out.join("response.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,yf.acc,xf.disp"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 1024);
    assert_eq!(rows[0][0], 0.01);
    assert!((rows[1][0] - (0.01 + 1.0 / 51200.0)).abs() < 1e-15);
    let wav = hound::WavReader::open(out.join("yf.acc.wav")).unwrap();
    assert_eq!(wav.spec().sample_rate, 51200);
    assert_eq!(wav.spec().sample_format, hound::SampleFormat::Float);
    let samples: Vec<f32> = wav.into_samples::<f32>().map(Result::unwrap).collect();
    assert_eq!(samples.len(), 1024);
    for (row, s) in rows.iter().zip(&samples) {
        assert_eq!(row[1] as f32, *s);
    }
    assert!(rows.iter().any(|r| r[1] != 0.0 && r[2] != 0.0));
    let m = manifest(&out);
    assert_eq!(m["wav"]["channel"], "yf.acc");
    assert_eq!(m["channels"].as_array().unwrap().len(), 2);
}

#[test]
fn refuses_a_non_empty_directory_unless_forced() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("r");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "x").unwrap();
    let mut args = vec![
        "simulate",
        "-q",
        "--channels",
        "yf.acc",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(SHORT);
    assert_one_line_error(
        &hdvib(&args),
        "directory is not empty; choose another or pass --force",
    );
    assert!(out.join("keep.txt").exists());
    // --force replaces an hdvib output only: a directory of the user's stays as it is.
    args.push("--force");
    assert_one_line_error(&hdvib(&args), "holds files that are not an hdvib output");
    assert_eq!(std::fs::read_to_string(out.join("keep.txt")).unwrap(), "x");
    std::fs::remove_file(out.join("keep.txt")).unwrap();
    args.pop();
    assert!(hdvib(&args).status.success());
    // A file of the user's beside the run: not among run.json's files, so refused, and kept.
    std::fs::write(out.join("notes.txt"), "a file beside the run").unwrap();
    args.push("--force");
    assert_one_line_error(
        &hdvib(&args),
        "notes.txt is not among the files its run.json lists",
    );
    assert!(out.join("notes.txt").exists());
    std::fs::remove_file(out.join("notes.txt")).unwrap();
    assert!(hdvib(&args).status.success(), "an hdvib output is replaced");
    assert!(out.join("run.json").exists());
    // Never the current directory, by any name.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hdvib"))
        .args(["simulate", "-q", "--force", "--out"])
        .arg(out.canonicalize().unwrap())
        .args(SHORT)
        .current_dir(&out)
        .output()
        .unwrap();
    assert_one_line_error(&o, "is the current directory");
    assert!(out.join("run.json").exists());
}

#[cfg(unix)]
#[test]
fn a_signal_stops_a_run_cleanly_and_a_killed_runs_leftovers_are_removed() {
    use std::time::{Duration, Instant};
    let tmp = tempfile::tempdir().unwrap();
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let out = tmp.path().join(format!("run-{signal}"));
        let child = std::process::Command::new(env!("CARGO_BIN_EXE_hdvib"))
            .args(["simulate", "-q", "--set", "simulation.periods=200", "--out"])
            .arg(&out)
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Wait until the run writes into its staging directory, then stop it.
        let staging = tmp
            .path()
            .join(format!(".run-{signal}.partial-{}", child.id()));
        let start = Instant::now();
        while !staging.join("response.npy").exists() {
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "no staging directory"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        kill(child.id(), signal);
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(code), "{signal}");
        assert_one_line_error(&o, "interrupted by SIG");
        assert!(!out.exists() && !staging.exists(), "{signal}: nothing left");
    }
    // A run still settling stops too (5000 s of settling would take minutes).
    let out = tmp.path().join("settling");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_hdvib"))
        .args(["simulate", "-q", "--channels", "yf.acc"])
        .args(["--set", "simulation.settle=5000", "--out"])
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let staging = tmp.path().join(format!(".settling.partial-{}", child.id()));
    let start = Instant::now();
    while !staging.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no staging directory"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    kill(child.id(), "INT");
    // The run stops at its next settling check.
    let o = common::wait_or_kill(child, "a settling run after SIGINT");
    assert_eq!(o.status.code(), Some(130));
    assert_one_line_error(&o, "interrupted by SIGINT");
    assert!(!out.exists() && !staging.exists());

    let leftovers: Vec<String> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into())
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // A killed run's staging directory (its lock released) goes at the next run into the same
    // target.
    let out = tmp.path().join("r");
    let stale = tmp.path().join(".r.partial-4000000");
    std::fs::create_dir(&stale).unwrap();
    std::fs::write(stale.join("response.npy"), "partial").unwrap();
    std::fs::write(
        tmp.path().join(".r.partial-4000000.lock"),
        "hdvib staging directory, process 4000000\n",
    )
    .unwrap();
    // A directory of that shape without hdvib's marker is the user's: it stays.
    let mine = tmp.path().join(".r.partial-4000001");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("data.txt"), "keep").unwrap();
    let mut args = vec![
        "simulate",
        "-q",
        "--channels",
        "yf.acc",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(SHORT);
    assert!(hdvib(&args).status.success());
    assert!(!stale.exists() && !tmp.path().join(".r.partial-4000000.lock").exists());
    assert_eq!(
        std::fs::read_to_string(mine.join("data.txt")).unwrap(),
        "keep"
    );
}

#[test]
fn bad_input_gets_one_line_naming_the_problem_and_leaves_no_output() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("bad.toml");
    let out = tmp.path().join("never");
    let o = out.to_str().unwrap();
    std::fs::write(&cfg, "[mesh]\nstiffness = \n").unwrap();
    let c = cfg.to_str().unwrap();
    assert_one_line_error(
        &hdvib(&["simulate", "--config", c, "--out", o]),
        "bad.toml: TOML syntax error at line 2",
    );
    std::fs::write(&cfg, "[cam]\nmass = -1.0\n").unwrap();
    assert_one_line_error(
        &hdvib(&["simulate", "--config", c, "--out", o]),
        "cam.mass = -1: must be > 0 (kg)",
    );
    std::fs::write(&cfg, "[drive]\nteeth = 3\n").unwrap();
    assert_one_line_error(
        &hdvib(&["simulate", "--config", c, "--out", o]),
        "bad.toml: key `drive.teeth`: unknown field `teeth`",
    );
    assert_one_line_error(
        &hdvib(&["simulate", "--config", "/nonexistent.toml", "--out", o]),
        "cannot read config file /nonexistent.toml",
    );
    assert_one_line_error(
        &hdvib(&["simulate", "--channels", "yf.jerk", "--out", o]),
        "unknown channel \"yf.jerk\"",
    );
    assert_one_line_error(
        &hdvib(&["simulate", "--preset", "exp9", "--out", o]),
        "unknown preset \"exp9\": valid presets are exp1, exp2, exp3, exp4",
    );
    assert_one_line_error(
        &hdvib(&[
            "simulate",
            "--set",
            "simulation.method=rk4",
            "--set",
            "simulation.substeps=1",
            "--out",
            o,
        ]),
        "use substeps >= 2",
    );
    assert_one_line_error(
        &hdvib(&[
            "simulate",
            "--set",
            "drive.minor_semi_axis=0.04",
            "--out",
            o,
        ]),
        "drive.major_semi_axis = 0.031: must exceed",
    );
    assert_one_line_error(
        &hdvib(&[
            "simulate",
            "--set",
            "simulation.sample_rate=800",
            "--out",
            o,
        ]),
        "cannot resolve",
    );
    assert_one_line_error(
        &hdvib(&[
            "simulate",
            "--channels",
            "xf.disp",
            "--wav",
            "yf.acc",
            "--out",
            o,
        ]),
        "not among the recorded --channels",
    );
    assert!(!out.exists());
    assert_eq!(
        std::fs::read_dir(tmp.path()).unwrap().count(),
        1,
        "only bad.toml: no partial output"
    );
}

#[test]
fn config_show_round_trips_through_a_file() {
    let tmp = tempfile::tempdir().unwrap();
    for preset in ["exp1", "exp3"] {
        let shown = hdvib(&["config", "show", "--preset", preset]);
        assert!(shown.status.success());
        let text = String::from_utf8(shown.stdout).unwrap();
        assert!(text.contains("# reference mesh stiffness kfc"));
        let file = tmp.path().join(format!("{preset}.toml"));
        std::fs::write(&file, &text).unwrap();
        // Laid over a different preset, the complete file reproduces its own preset exactly.
        let again = hdvib(&[
            "config",
            "show",
            "--preset",
            preset,
            "--config",
            file.to_str().unwrap(),
        ]);
        let again = String::from_utf8(again.stdout).unwrap();
        let body = |t: &str| {
            t.lines()
                .skip_while(|l| l.starts_with('#'))
                .collect::<Vec<_>>()
                .join("\n")
        };
        assert_eq!(body(&text), body(&again));
        let over_other = hdvib(&[
            "config",
            "show",
            "--preset",
            "exp2",
            "--config",
            file.to_str().unwrap(),
        ]);
        assert_eq!(
            body(&text),
            body(&String::from_utf8(over_other.stdout).unwrap())
        );
    }
}

#[test]
fn help_teaches() {
    let o = hdvib(&["simulate", "--help"]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("hdvib simulate --out out/exp1"));
    assert!(text.contains("--set <KEY=VALUE>"));
    // Every channel kind is named, and the WAV of sensor.acc is said to be integer PCM.
    for channel in ["w.angle", "w.speed", "tacho", "sensor.acc"] {
        assert!(text.contains(channel), "{channel} not in the help:\n{text}");
    }
    let wav = text.split("--wav <CHANNEL>").nth(1).unwrap();
    let wav = wav.split("--max-steps").next().unwrap();
    assert!(
        wav.contains("sensor.acc") && wav.contains("int16") && wav.contains("int24"),
        "{wav}"
    );
    let list = String::from_utf8(hdvib(&["config", "list"]).stdout).unwrap();
    assert_eq!(list.lines().count(), 4);
}

#[test]
fn features_lists_the_paper_carriers() {
    let o = hdvib(&["features", "--rpm", "3000", "--teeth", "200,202", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["fn"], 50.0);
    assert_eq!(v["mesh_hz"], 10000.0);
    let find = |family: &str, n: u64, k: i64| {
        v["lines"]
            .as_array()
            .unwrap()
            .iter()
            .find(|l| l["family"] == family && l["n"] == n && l["k"] == k)
            .map(|l| l["hz"].as_f64().unwrap())
    };
    // docs/model.md §8, Exp. 1, n = 4: 200.05, 198.52, 197.53 Hz reported; nominal within 0.06 Hz.
    for (family, paper) in [("C0", 200.05), ("C-", 198.52), ("C+", 197.53)] {
        let hz = find(family, 4, 0).unwrap();
        assert!((hz - paper).abs() < 0.06, "{family}: {hz}");
    }
    // The default sidebands are analyze's (hdvib::analysis::DEFAULT_SIDEBANDS = 6): k = 1..6.
    assert!(find("C0", 4, 6).is_some() && find("C0", 4, 7).is_none());
    let fc_lines = v["lines"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|l| l["family"] == "fc")
        .count();
    assert_eq!(fc_lines, 6);
    let table =
        String::from_utf8(hdvib(&["features", "--rpm", "4000", "--teeth", "200,202"]).stdout)
            .unwrap();
    assert!(table.starts_with("fn = 66.666667 Hz"), "{table}");
    assert_one_line_error(
        &hdvib(&["features", "--rpm", "3000", "--teeth", "200"]),
        "expected NF,NC with 0 < NF < NC",
    );
    assert_one_line_error(
        &hdvib(&["features", "--rpm=-5", "--teeth", "200,202"]),
        "--rpm -5: must be a positive number",
    );
}

#[test]
fn spectrum_of_a_wav_finds_its_tone_and_writes_plots() {
    let tmp = tempfile::tempdir().unwrap();
    let wav = tmp.path().join("tone.wav");
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: 8000,
        bits_per_sample: 32,
        sample_format: hound::SampleFormat::Float,
    };
    let mut w = hound::WavWriter::create(&wav, spec).unwrap();
    for k in 0..8000 {
        // 0.5 at 1000.3 Hz: between bins of the 1 Hz grid.
        w.write_sample((0.5 * (std::f64::consts::TAU * 1000.3 * k as f64 / 8000.0).sin()) as f32)
            .unwrap();
    }
    w.finalize().unwrap();
    let out = tmp.path().join("s");
    let o = hdvib(&[
        "spectrum",
        wav.to_str().unwrap(),
        "--window",
        "flat-top",
        "--band",
        "990:1010",
        "--band",
        "0:100",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "spectrum.csv",
        "spectrum.npy",
        "peaks.csv",
        "spectrum_linear.png",
        "spectrum_log.svg",
        "zoom_990_1010.csv",
        "zoom_990_1010_log.png",
        "zoom_0_100_linear.svg",
        "run.json",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let peaks = std::fs::read_to_string(out.join("peaks.csv")).unwrap();
    let first: Vec<f64> = peaks
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .take(2)
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((first[0] - 1000.3).abs() < 1e-3, "{peaks}");
    assert!(
        (first[1] - 0.5).abs() < 0.5e-3,
        "amplitude {} (flat-top, refined)",
        first[1]
    );
    assert_one_line_error(
        &hdvib(&[
            "spectrum",
            wav.to_str().unwrap(),
            "--band",
            "100:5000",
            "--out",
            tmp.path().join("x").to_str().unwrap(),
        ]),
        "--band \"100:5000\": expected LO:HI",
    );
    assert_one_line_error(
        &hdvib(&[
            "spectrum",
            wav.to_str().unwrap(),
            "--window",
            "kaiser",
            "--out",
            tmp.path().join("y").to_str().unwrap(),
        ]),
        "unknown window",
    );
    assert_one_line_error(
        &hdvib(&[
            "spectrum",
            tmp.path().join("none.wav").to_str().unwrap(),
            "--out",
            tmp.path().join("z").to_str().unwrap(),
        ]),
        "none.wav",
    );
}

#[test]
fn analyze_a_simulated_run_finds_the_carriers_and_the_speed() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("exp1");
    let o = hdvib(&[
        "simulate",
        "-q",
        "--channels",
        "yf.acc",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = run.to_str().unwrap();
    let o = hdvib(&[
        "analyze", r, "--teeth", "200,202", "--rpm", "3000", "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["speed_estimated"], false);
    let matched = v["matched"].as_array().unwrap();
    for n in [4, 8, 10] {
        for family in ["C0", "C-", "C+"] {
            let m = matched
                .iter()
                .find(|m| m["family"] == family && m["n"] == n && m["k"] == 0);
            let m = m.unwrap_or_else(|| panic!("{family} n = {n} not matched"));
            assert!(
                (m["measured_hz"].as_f64().unwrap() - m["predicted_hz"].as_f64().unwrap()).abs()
                    < 1e-4
            );
        }
    }
    assert!(!matched
        .iter()
        .any(|m| m["family"] == "mesh" || m["family"] == "odd"));
    assert!(v["energy_share"]["carriers"].as_f64().unwrap() > 0.99);
    // The speed from the spectrum alone.
    let o = hdvib(&[
        "analyze",
        r,
        "--teeth",
        "200,202",
        "--estimate-speed",
        "--rpm-near",
        "3000",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["speed_estimated"], true);
    assert!(
        (v["fn"].as_f64().unwrap() - 50.0).abs() < 1e-4,
        "{}",
        v["fn"]
    );
    // With --out: the report, the spectrum and the plots with the families marked.
    let out = tmp.path().join("analysis");
    let o = hdvib(&[
        "analyze",
        r,
        "--teeth",
        "200,202",
        "--rpm",
        "3000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("fn = 50.00000 Hz"));
    for f in [
        "analysis.json",
        "spectrum.csv",
        "spectrum_log.png",
        "zoom_n4_linear.svg",
        "zoom_n10_log.png",
        "run.json",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    // A record too short to separate the fc sidebands is refused, saying how long it must be.
    let short = tmp.path().join("short");
    let mut args = vec![
        "simulate",
        "-q",
        "--channels",
        "yf.acc",
        "--out",
        short.to_str().unwrap(),
    ];
    args.extend(SHORT);
    assert!(hdvib(&args).status.success());
    assert_one_line_error(
        &hdvib(&[
            "analyze",
            short.to_str().unwrap(),
            "--teeth",
            "200,202",
            "--rpm",
            "3000",
        ]),
        "resolves only lines 100 Hz apart, not even the orders of fn = 50 Hz",
    );
}

/// The amplitudes of the rows of `text` that `analyze`'s tables print for matched peaks (family,
/// n, k, predicted, measured, amplitude), with their family and predicted Hz.
fn match_rows(text: &str) -> Vec<(String, f64, f64)> {
    text.lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .filter(|w| w.len() == 6 && w[1].parse::<u32>().is_ok() && w[2].parse::<i32>().is_ok())
        .map(|w| {
            (
                w[0].to_string(),
                w[3].parse().unwrap(),
                w[5].parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn analyze_prints_a_short_summary_and_with_all_the_full_table() {
    // The tour's bearing run: an outer-race defect, 2 response periods (4.04 s) of yf.acc.
    let tmp = tempfile::tempdir().unwrap();
    let toml = tmp.path().join("bearing.toml");
    std::fs::write(
        &toml,
        "[rollers]\norbit = { ball_diameter = 0.00476, pitch_diameter = 0.0548, contact_angle = 0.0 }\n\
         [[faults]]\nkind = \"bearing\"\nlocation = \"outer_race\"\ndepth = 1e-7\n",
    )
    .unwrap();
    let run = tmp.path().join("bearing");
    let o = hdvib(&[
        "simulate",
        "-q",
        "--config",
        toml.to_str().unwrap(),
        "--set",
        "simulation.periods=2",
        "--channels",
        "yf.acc",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = run.to_str().unwrap();
    let analyze = |extra: &[&str]| {
        let mut args = vec!["analyze", r, "--teeth", "200,202", "--rpm", "3000"];
        args.extend(extra);
        let o = hdvib(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        String::from_utf8(o.stdout).unwrap()
    };
    let v: serde_json::Value = serde_json::from_str(&analyze(&["--json"])).unwrap();
    let matched = v["matched"].as_array().unwrap();
    let unmatched = v["unmatched"].as_array().unwrap();
    assert!(
        matched.len() > 40 && unmatched.len() > 1000,
        "the record is rich: {} matched, {} unmatched",
        matched.len(),
        unmatched.len()
    );
    let summary = analyze(&[]);
    let lines: Vec<&str> = summary.lines().collect();
    assert!(lines.len() < 60, "{} lines:\n{summary}", lines.len());
    // Per family its count, as the JSON has it, the drive's families first.
    let count = |family: &str| matched.iter().filter(|m| m["family"] == family).count();
    let mut families = Vec::new();
    for l in &lines {
        let w: Vec<&str> = l.split_whitespace().collect();
        if l.starts_with("  ") && w.len() > 2 && w[1].parse::<usize>().is_ok() {
            families.push(w[0]);
            assert_eq!(w[1].parse::<usize>().unwrap(), count(w[0]), "{l}");
        }
    }
    // Every family that matched a peak, in the summary's order.
    let expected: Vec<&str> = ["C0", "C-", "C+", "odd", "fc", "mesh", "BPFO"]
        .into_iter()
        .filter(|f| count(f) > 0)
        .collect();
    assert!(expected.len() >= 3, "{summary}");
    assert_eq!(families, expected, "{summary}");
    // The 20 strongest matches, strongest first: the JSON's 20 largest amplitudes.
    let top = match_rows(&summary);
    assert_eq!(top.len(), 20, "{summary}");
    let mut amplitudes: Vec<f64> = matched
        .iter()
        .map(|m| m["amplitude"].as_f64().unwrap())
        .collect();
    amplitudes.sort_by(|a, b| b.total_cmp(a));
    for (row, a) in top.iter().zip(&amplitudes) {
        assert!((row.2 - a).abs() <= 1e-4 * a, "{row:?} against {a}");
    }
    assert!(top.windows(2).all(|w| w[0].2 >= w[1].2), "{summary}");
    // The strongest peaks of the record match no line: the flexspline's x-y whirl (8016 Hz)
    // rings under the defect's impulses, and the summary says so.
    assert!(
        summary.contains("8016.4 Hz") && summary.contains("flexspline, x-y whirl"),
        "{summary}"
    );
    // --all: every match by frequency, then the ten strongest unmatched, as before.
    let all = analyze(&["--all"]);
    let rows = match_rows(&all);
    assert_eq!(rows.len(), matched.len());
    assert!(rows.windows(2).all(|w| w[0].1 <= w[1].1), "by frequency");
    assert_eq!(all.lines().count(), matched.len() + 10 + 4, "{all}");
}

#[test]
fn features_lists_each_frequency_once_with_every_name() {
    let args = ["features", "--rpm", "3000", "--teeth", "200,202"];
    let o = hdvib(&[&args[..], &["--json"]].concat());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let lines = v["lines"].as_array().unwrap();
    let text = String::from_utf8(hdvib(&args).stdout).unwrap();
    let rows: Vec<(f64, Vec<&str>)> = text
        .lines()
        .skip(3)
        .map(|l| {
            let mut w = l.split_whitespace();
            (w.next().unwrap().parse().unwrap(), w.collect())
        })
        .collect();
    // Every line once, at strictly increasing frequencies (no frequency twice).
    assert_eq!(rows.iter().map(|r| r.1.len()).sum::<usize>(), lines.len());
    assert!(rows.windows(2).all(|w| w[1].0 - w[0].0 > 1e-6), "{text}");
    // 99.504950 Hz is C-(2) and the -1 sideband of C0(2); analyze names it C-(2).
    let row = rows.iter().find(|r| (r.0 - 99.50495).abs() < 1e-6).unwrap();
    assert_eq!(row.1[..2], ["C-(2)", "C0(2)-1"], "{text}");
    // --all: the raw list, one line per row.
    let all = String::from_utf8(hdvib(&[&args[..], &["--all"]].concat()).stdout).unwrap();
    assert_eq!(all.lines().count(), lines.len() + 2);
}

#[test]
fn stiffness_reports_both_contact_models_and_plots_them() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("st");
    let o = hdvib(&["stiffness", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("stiffness.json")).unwrap())
            .unwrap();
    // One zone carries T/2 = 40 N·m; the derived spring, as docs/model.md §2 says, has rfc ≈ 0.030 m.
    assert!((v["mesh"]["tangential_torque"].as_f64().unwrap() - 40.0).abs() < 1e-9);
    assert!((v["mesh"]["radius"].as_f64().unwrap() - 0.030).abs() < 0.001);
    let x = &v["rollers"]["forms"]["stiffness"]["x"];
    assert!((x["mean"].as_f64().unwrap() - 5.0043e7).abs() < 0.0001e7);
    assert!((x["even_orders"][0].as_f64().unwrap() - 2.9027e7).abs() < 0.0001e7);
    assert_eq!(x["even_orders"][1], 0.0);
    assert!((v["rollers"]["mean_deflection"].as_f64().unwrap() + 5.25e-5).abs() < 0.01e-5);
    let literal = v["rollers"]["forms"]["literal"]["x"]["mean"]
        .as_f64()
        .unwrap();
    assert!(
        literal.abs() < 1.0,
        "the literal form's kwfx has (numerically) zero mean: {literal}"
    );
    for f in [
        "rollers.csv",
        "kwfx_time.png",
        "kwfy_spectrum.svg",
        "kwftau_time.svg",
        "tooth_forces.png",
        "run.json",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let csv = std::fs::read_to_string(out.join("rollers.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("time,kwfx,kwfy,kwftau"));
    assert_eq!(csv.lines().count(), 4097);
    assert_one_line_error(
        &hdvib(&[
            "stiffness",
            "--set",
            "rollers.count=0",
            "--out",
            tmp.path().join("z").to_str().unwrap(),
        ]),
        "rollers.count: need at least 1 roller",
    );
    assert_one_line_error(
        &hdvib(&[
            "stiffness",
            "--set",
            "mesh.zone_half_width=2",
            "--out",
            tmp.path().join("w").to_str().unwrap(),
        ]),
        "zone",
    );
}

#[test]
fn dtype_f32_writes_the_same_samples_rounded_to_float_in_half_the_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("f64"), tmp.path().join("f32"));
    for (dir, dtype) in [(&a, "f64"), (&b, "f32")] {
        let mut args = vec![
            "simulate",
            "-q",
            "--channels",
            "yf.acc,xf.disp",
            "--dtype",
            dtype,
        ];
        args.extend(SHORT);
        args.extend(["--out", dir.to_str().unwrap()]);
        let o = hdvib(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(read_json(&a.join("run.json"))["dtype"], "float64");
    assert_eq!(read_json(&b.join("run.json"))["dtype"], "float32");
    let (wide, narrow) = (
        std::fs::read(a.join("response.npy")).unwrap(),
        std::fs::read(b.join("response.npy")).unwrap(),
    );
    // Each header: 10 bytes, then the length its bytes 8..10 give; then 8 or 4 bytes a value.
    let header = |b: &[u8]| 10 + u16::from_le_bytes([b[8], b[9]]) as usize;
    let (hw, hn) = (header(&wide), header(&narrow));
    assert_eq!((wide.len() - hw) / 8, (narrow.len() - hn) / 4);
    assert!(String::from_utf8_lossy(&narrow[..hn]).contains("'descr': '<f4'"));
    for (w, n) in wide[hw..].chunks_exact(8).zip(narrow[hn..].chunks_exact(4)) {
        let w = f64::from_le_bytes(w.try_into().unwrap());
        let n = f32::from_le_bytes(n.try_into().unwrap());
        assert_eq!(n, w as f32);
    }
}
