//! `hdvib fit`: a twin of known parameters recovered from int24 WAV records, fitted.toml taken
//! by `hdvib simulate`, --resume, interrupts, and bad input refused by --check and by a run.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;

use common::{assert_one_line_error, hdvib, kill, read_json, stderr, wait_or_kill};

/// The twin's true values of the fitted keys (exp1 with five keys moved).
const TRUTH: [(&str, f64); 5] = [
    ("mesh.stiffness", 302362.5),                 // +25 %
    ("rollers.contact_stiffness", 8.0e6),         // −20 %
    ("housing.damping_ratio", 0.04),              // +33 %
    ("installation_error.flexspline[1]", 6.5e-6), // +30 %
    ("housing.frequency", 856.8),                 // −15 %
];

/// The twin's records: input speeds, rpm.
const SPEEDS: [u32; 3] = [3000, 2400, 1800];

/// The fit spec of the twin: exp1 as the base (the defaults), the five keys with bounds.
fn twin_spec(records: &str) -> String {
    format!(
        r#"base = "exp1"
starts = 2
{records}
[params]
"mesh.stiffness" = {{ min = 1e5, max = 1e6 }}
"rollers.contact_stiffness" = {{ min = 1e6, max = 1e8 }}
"housing.damping_ratio" = {{ min = 0.01, max = 0.1 }}
"installation_error.flexspline[1]" = {{ min = 2e-6, max = 2e-5 }}
"housing.frequency" = {{ min = 600.0, max = 1500.0 }}
"#
    )
}

/// Writes the twin's records into `dir` (`r<rpm>/sensor.acc.wav`: the housing accelerometer
/// after its noise, anti-alias filter and 24-bit ADC, as int24 PCM with its run.json beside
/// it) and the spec `dir/spec.toml`; returns the spec's path.
fn write_twin(dir: &Path) -> PathBuf {
    let mut records = String::new();
    for rpm in SPEEDS {
        let out = dir.join(format!("r{rpm}"));
        let rpm_set = format!("operation.input_speed_rpm={rpm}");
        let mut args = vec![
            "simulate",
            "--channels",
            "sensor.acc",
            "--wav",
            "sensor.acc",
            "--set",
            "mesh.stiffness=302362.5",
            "--set",
            "rollers.contact_stiffness=8.0e6",
            "--set",
            "housing.damping_ratio=0.04",
            "--set",
            "installation_error.flexspline=[1e-4, 6.5e-6, 2.5e-6, 1.25e-6, 6.25e-7, 3.125e-7, \
             1.563e-7, 7.813e-8, 3.91e-8, 1.95e-8, 9.8e-9]",
            "--set",
            "housing.frequency=856.8",
            "--set",
            "sensor.noise_density=1e-9",
            "--set",
            "simulation.settle=0.3",
            "--set",
            "simulation.periods=2",
            "--set",
            &rpm_set,
            "-q",
            "--out",
        ];
        args.push(out.to_str().unwrap());
        let o = hdvib(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let run = read_json(&out.join("run.json"));
        assert_eq!(run["config"]["sensor"]["adc_bits"], 24, "an int24 WAV");
        records.push_str(&format!(
            "\n[[records]]\npath = \"r{rpm}/sensor.acc.wav\"\nchannel = \"sensor.acc\"\n\
             rpm = {rpm}.0\n"
        ));
    }
    let spec = dir.join("spec.toml");
    std::fs::write(&spec, twin_spec(&records)).unwrap();
    spec
}

/// The twin, fitted once for the tests that read its outputs: (its directory, the spec, the
/// fit's output directory).
fn twin_fit() -> &'static (tempfile::TempDir, PathBuf, PathBuf) {
    static FIT: OnceLock<(tempfile::TempDir, PathBuf, PathBuf)> = OnceLock::new();
    FIT.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        let spec = write_twin(tmp.path());
        let out = tmp.path().join("fit");
        let o = hdvib(&[
            "fit",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        // The table: one row per parameter, then where the outputs went.
        let table = String::from_utf8_lossy(&o.stdout).to_string();
        for (key, _) in TRUTH {
            assert!(table.contains(key), "{table}");
        }
        assert!(table.contains(out.to_str().unwrap()), "{table}");
        (tmp, spec, out)
    })
}

fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn a_twin_s_parameters_are_recovered_from_int24_wav_records() {
    let (_, _, out) = twin_fit();
    assert_eq!(
        entries(out),
        [
            "fit.json",
            "fit_correlation.png",
            "fit_correlation.svg",
            "fit_lines.png",
            "fit_lines.svg",
            "fit_residuals.png",
            "fit_residuals.svg",
            "fitted.toml",
            "run.json"
        ]
    );
    let fit = read_json(&out.join("fit.json"));
    assert_eq!(fit["interrupted"], false);
    assert!(fit["spec"].as_str().unwrap().contains("[params]"));
    let params = fit["params"].as_array().unwrap();
    assert_eq!(params.len(), TRUTH.len());
    // Each parameter is either declared not identifiable, with a reason that names it, or
    // within 5 % of its true value with the true value inside ±3 standard errors. (That the
    // 95 % intervals cover the truth 95 % of the time is measured over 20 noise seeds outside
    // CI, not here.)
    for (p, (key, truth)) in params.iter().zip(TRUTH) {
        assert_eq!(p["key"], key);
        let verdict = p["verdict"].as_str().unwrap();
        if verdict == "not identifiable from these records" {
            let reason = p["reason"].as_str().unwrap();
            assert!(reason.contains(key), "{key}: {reason}");
            continue;
        }
        let value = p["value"].as_f64().unwrap();
        let error = p["std_error"].as_f64().unwrap();
        assert!(
            (value - truth).abs() <= 0.05 * truth,
            "{key}: {value} is not within 5 % of {truth} ({verdict})"
        );
        assert!(
            (value - truth).abs() <= 3.0 * error,
            "{key}: {truth} lies outside {value} ± 3 × {error} ({verdict})"
        );
    }
    // The records were read in m/s² from the ADC's codes (their run.json's scale).
    for r in fit["records"].as_array().unwrap() {
        assert_eq!(r["channel"], "sensor.acc");
        assert_eq!(r["sample_rate"], 51200.0);
    }
    let run = read_json(&out.join("run.json"));
    assert_eq!(run["command"], "fit");
    assert_eq!(run["interrupted"], false);
    let listed: Vec<&str> = run["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap())
        .collect();
    let mut listed = listed.clone();
    listed.sort_unstable();
    assert_eq!(listed, entries(out));
}

#[test]
fn fitted_toml_runs_as_a_config_of_simulate() {
    let (tmp, _, out) = twin_fit();
    let fitted = out.join("fitted.toml");
    let text = std::fs::read_to_string(&fitted).unwrap();
    assert!(text.starts_with("# hdvib "), "{}", &text[..80]);
    let sim = tmp.path().join("from-fitted");
    let o = hdvib(&[
        "simulate",
        "--config",
        fitted.to_str().unwrap(),
        "--set",
        "simulation.duration=0.05",
        "--channels",
        "yf.acc",
        "-q",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // It holds the fitted values, exactly as fit.json gives them.
    let run = read_json(&sim.join("run.json"));
    let fit = read_json(&out.join("fit.json"));
    let value = |key: &str| {
        fit["params"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["key"] == key)
            .unwrap()["value"]
            .clone()
    };
    assert_eq!(run["config"]["mesh"]["stiffness"], value("mesh.stiffness"));
    assert_eq!(
        run["config"]["installation_error"]["flexspline"][1],
        value("installation_error.flexspline[1]")
    );
    assert_eq!(
        run["config"]["housing"]["frequency"],
        value("housing.frequency")
    );
}

#[test]
fn resume_of_a_completed_fit_reproduces_it_and_refuses_another_spec() {
    let (tmp, spec, out) = twin_fit();
    // A copy to resume into (the other tests read the original).
    let again = tmp.path().join("resumed");
    std::fs::create_dir(&again).unwrap();
    for name in entries(out) {
        std::fs::copy(out.join(&name), again.join(&name)).unwrap();
    }
    let before = read_json(&out.join("fit.json"));
    let o = hdvib(&[
        "fit",
        spec.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--resume",
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let after = read_json(&again.join("fit.json"));
    // The completed starts were not run again, and the values are the same bits.
    assert_eq!(after["starts"], before["starts"]);
    assert_eq!(after["evaluations"], 0, "no evaluation of the search");
    for (a, b) in after["params"]
        .as_array()
        .unwrap()
        .iter()
        .zip(before["params"].as_array().unwrap())
    {
        assert_eq!(
            a["value"].as_f64().unwrap().to_bits(),
            b["value"].as_f64().unwrap().to_bits(),
            "{}",
            a["key"]
        );
    }
    // Another spec (one more start) is refused, naming both.
    let other = tmp.path().join("other.toml");
    let text = std::fs::read_to_string(spec).unwrap();
    std::fs::write(&other, text.replace("starts = 2", "starts = 3")).unwrap();
    let o = hdvib(&[
        "fit",
        other.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--resume",
    ]);
    assert_one_line_error(&o, "is the fit of another spec");
    assert!(stderr(&o).contains("spec.toml"), "{}", stderr(&o));
    assert_eq!(read_json(&again.join("fit.json")), after, "left as it was");
}

#[cfg(unix)]
#[test]
fn an_interrupted_fit_writes_its_best_point_and_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_twin(tmp.path());
    let out = tmp.path().join("fit");
    let child = Command::new(env!("CARGO_BIN_EXE_hdvib"))
        .args([
            "fit",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["-q"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The staging directory appears once the records are read and checked: the search runs.
    let staging = format!(".fit.partial-{}", child.id());
    let start = std::time::Instant::now();
    while !tmp.path().join(&staging).exists() {
        assert!(
            start.elapsed() < std::time::Duration::from_secs(60),
            "no staging directory"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    kill(child.id(), "INT");
    let o = wait_or_kill(child, "an interrupted fit");
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert_one_line_error(&o, "--resume continues the fit");
    let fit = read_json(&out.join("fit.json"));
    assert_eq!(fit["interrupted"], true);
    assert_eq!(read_json(&out.join("run.json"))["interrupted"], true);
    assert!(out.join("fitted.toml").exists());
    let o = hdvib(&[
        "fit",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--resume",
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let done = read_json(&out.join("fit.json"));
    assert_eq!(done["interrupted"], false);
    for s in done["starts"].as_array().unwrap() {
        assert_eq!(s["completed"], true, "{s}");
    }
}

/// A spec of one CSV record `rec.csv` with `extra` appended, and `[params]` of `params`.
fn small_spec(dir: &Path, record: &str, params: &str, extra: &str) -> PathBuf {
    let spec = dir.join("spec.toml");
    std::fs::write(
        &spec,
        format!(
            "{extra}\n[[records]]\npath = \"{record}\"\nchannel = \"sensor.acc\"\nrpm = 3000.0\n\
             \n[params]\n{params}\n"
        ),
    )
    .unwrap();
    spec
}

/// A CSV record of 4096 samples at 51.2 kHz, its sample `nan_at` NaN if given.
fn write_csv(path: &Path, rows: usize, nan_at: Option<usize>) {
    let mut text = String::from("time_s,acc\n");
    for i in 0..rows {
        let t = i as f64 / 51200.0;
        let x = if Some(i) == nan_at {
            "nan".to_string()
        } else {
            format!("{}", (2.0 * std::f64::consts::PI * 100.0 * t).sin())
        };
        text.push_str(&format!("{t},{x}\n"));
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn bad_input_is_refused_by_check_with_code_2_and_by_a_run_writing_nothing() {
    let good = r#""mesh.stiffness" = { min = 1e5, max = 1e6 }"#;
    // (record file, params, extra top-level text, what the error must name)
    let cases: [(&str, &str, &str, &str); 8] = [
        ("missing.csv", good, "", "records[0] (missing.csv)"),
        ("empty.csv", good, "", "records[0] (empty.csv)"),
        ("nan.csv", good, "", "records[0] (nan.csv)"),
        (
            "ok.csv",
            r#""mesh.stiffness" = { min = 1e6, max = 1e5 }"#,
            "",
            r#"params."mesh.stiffness".min"#,
        ),
        (
            "ok.csv",
            r#""mesh.nope" = { min = 1.0, max = 2.0 }"#,
            "",
            r#"params."mesh.nope""#,
        ),
        (
            "ok.csv",
            r#""rollers.source" = { min = 1.0, max = 2.0 }"#,
            "",
            r#"params."rollers.source""#,
        ),
        ("ok.csv", good, "colour = \"blue\"", "colour"),
        ("ok.csv", good, "[objective]\nmax_hz = 30000.0", "max_hz"),
    ];
    for (record, params, extra, needle) in cases {
        let tmp = tempfile::tempdir().unwrap();
        write_csv(&tmp.path().join("ok.csv"), 4096, None);
        write_csv(&tmp.path().join("empty.csv"), 0, None);
        write_csv(&tmp.path().join("nan.csv"), 4096, Some(100));
        let spec = small_spec(tmp.path(), record, params, extra);
        let before = entries(tmp.path());
        let o = hdvib(&["fit", spec.to_str().unwrap(), "--check"]);
        assert_eq!(o.status.code(), Some(2), "{needle}: {}", stderr(&o));
        assert_one_line_error(&o, needle);
        assert!(o.stdout.is_empty(), "{needle}");
        let out = tmp.path().join("out");
        let o = hdvib(&[
            "fit",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(1), "{needle}: {}", stderr(&o));
        assert_one_line_error(&o, needle);
        assert_eq!(entries(tmp.path()), before, "{needle}: nothing written");
    }
}

#[test]
fn check_prints_what_would_be_fitted() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_twin(tmp.path());
    let before = entries(tmp.path());
    let o = hdvib(&["fit", spec.to_str().unwrap(), "--check"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let line = String::from_utf8_lossy(&o.stdout).to_string();
    assert_eq!(line.lines().count(), 1, "{line}");
    assert!(
        line.contains("5 parameters") && line.contains("3 records"),
        "{line}"
    );
    assert!(line.contains("records[2] 1800 rpm"), "{line}");
    assert_eq!(entries(tmp.path()), before, "nothing written");
}
