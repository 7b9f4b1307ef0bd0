//! `hdvib modes` end to end: the modal table, the files of --out, and one-line errors.

mod common;
use common::*;

#[test]
fn the_table_lists_nine_modes_from_1527_hz() {
    let o = hdvib(&["modes"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with("9 modes"), "{text}");
    let rows: Vec<Vec<&str>> = lines[2..]
        .iter()
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(rows.len(), 9, "{text}");
    let natural: Vec<f64> = rows.iter().map(|r| r[1].parse().unwrap()).collect();
    assert!((natural[0] - 1527.0).abs() < 0.5, "{text}");
    assert!(natural.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(rows[0][4], "tw");
    assert!(lines[2].contains("cam, torsion"));
    assert!((natural[8] - 30820.0).abs() < 0.5);
    for (row, k) in rows.iter().zip(1..) {
        assert_eq!(row[0], k.to_string());
    }
}

#[test]
fn json_is_the_modes_and_the_matrices() {
    let o = hdvib(&["modes", "--json", "--preset", "exp2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["dof_names"].as_array().unwrap().len(), 9);
    assert_eq!(v["stiffness_over_mass"].as_array().unwrap().len(), 9);
    assert_eq!(v["damping_over_mass"][0].as_array().unwrap().len(), 9);
    assert_eq!(v["masses"][7], 0.735);
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 9);
    let share: f64 = modes[0]["energy_share"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_f64().unwrap())
        .sum();
    assert!((share - 1.0).abs() < 1e-12);
    assert_eq!(modes[0]["shape"][2], serde_json::json!([1.0, 0.0]));
}

#[test]
fn out_writes_the_modes_the_frf_and_a_manifest() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("modes");
    let dir = out.to_str().unwrap();
    let o = hdvib(&["modes", "--quiet", "--out", dir, "--points", "7001"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        o.stdout.is_empty() && o.stderr.is_empty(),
        "--quiet prints nothing"
    );
    for f in [
        "modes.json",
        "modes.csv",
        "frf.csv",
        "frf.png",
        "frf.svg",
        "run.json",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let run = read_json(&out.join("run.json"));
    assert_eq!(run["hdvib_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(run["command"], "modes");
    assert_eq!(run["preset"], "exp1");
    assert_eq!(run["frf"]["input"], "yf");
    assert_eq!(run["frf"]["output"], "yf.acc");
    assert_eq!(run["frf"]["unit"], "(m/s^2)/N");
    assert_eq!(run["config"]["mesh"]["stiffness"], 241890.0);
    let files: Vec<&str> = run["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap())
        .collect();
    assert_eq!(files.len(), 6);
    let modes = read_json(&out.join("modes.json"));
    let natural: Vec<f64> = modes["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["natural_hz"].as_f64().unwrap())
        .collect();
    assert_eq!(natural.len(), 9);

    let csv = std::fs::read_to_string(out.join("modes.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("mode,natural_hz,damped_hz,damping_ratio,kind"));
    assert_eq!(lines.count(), 9);

    // frf.csv: the uniform grid plus the damped frequencies; |H| peaks at the flexspline's
    // x-y modes near 8016 Hz (the force acts on yf).
    let frf = std::fs::read_to_string(out.join("frf.csv")).unwrap();
    let mut lines = frf.lines();
    assert_eq!(lines.next().unwrap(), "hz,magnitude,phase_rad,real,imag");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert!(
        rows.len() >= 7001 && rows.len() <= 7001 + 9,
        "{}",
        rows.len()
    );
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(rows.last().unwrap()[0], 35_000.0);
    for r in &rows {
        let magnitude = (r[3] * r[3] + r[4] * r[4]).sqrt();
        assert!((r[1] - magnitude).abs() <= 1e-12 * magnitude.max(1e-300));
    }
    let peak = rows.iter().max_by(|a, b| a[1].total_cmp(&b[1])).unwrap();
    assert!((peak[0] - 8016.39).abs() < 0.5, "peak at {}", peak[0]);

    let png = std::fs::read(out.join("frf.png")).unwrap();
    assert_eq!(&png[..4], b"\x89PNG");
    let svg = std::fs::read_to_string(out.join("frf.svg")).unwrap();
    assert!(svg.contains("1527 Hz tw"), "natural frequencies are marked");

    // A second run into the same directory needs --force.
    let o = hdvib(&["modes", "--quiet", "--out", dir]);
    assert_one_line_error(&o, "pass --force");
    let o = hdvib(&[
        "modes", "--quiet", "--out", dir, "--force", "--points", "101",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_coarse_grid_or_a_decoupled_pair_is_warned_about() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("coarse");
    let o = hdvib(&[
        "modes",
        "--out",
        out.to_str().unwrap(),
        "--points",
        "101",
        "--input",
        "tc",
        "--output",
        "xf.disp",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("warning: --points 101 gives a 350.0000 Hz step"),
        "{e}"
    );
    assert!(e.contains("identically zero"), "{e}");
    let run = read_json(&out.join("run.json"));
    assert_eq!(run["frf"]["unit"], "m/(N*m)");
}

#[test]
fn bad_arguments_get_one_line_naming_them() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("never");
    let dir = out.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["--input", "zz"],
            "--input \"zz\": unknown DoF; valid DoFs are xw, yw, tw, xf, yf, tf, xc, yc, tc",
        ),
        (
            vec!["--output", "yf.jerk"],
            "--output: unknown channel \"yf.jerk\"",
        ),
        (vec!["--output", "yf"], "valid channels are DOF.QUANTITY"),
        (
            vec!["--max-hz", "-5"],
            "--max-hz -5: must be a finite number of Hz > 0",
        ),
        (vec!["--points", "1"], "--points 1: must lie in 2..="),
        (
            vec!["--set", "cam.mass=-1"],
            "cam.mass = -1: must be > 0 (kg)",
        ),
        (vec!["--preset", "exp9"], "unknown preset \"exp9\""),
    ] {
        let mut full = vec!["modes", "--out", dir];
        full.extend(args.iter().copied());
        let o = hdvib(&full);
        assert_one_line_error(&o, needle);
        assert!(!out.exists(), "no output on error: {args:?}");
    }
}

#[test]
fn help_gives_units_and_defaults() {
    let o = hdvib(&["modes", "--help"]);
    let text = String::from_utf8(o.stdout).unwrap();
    for needle in [
        "hdvib modes --out out/modes",
        "--input <DOF>",
        "[default: yf]",
        "[default: yf.acc]",
        "[default: 35000]",
        "[default: 35001]",
        "(m/s^2)/N",
        "half-power",
    ] {
        assert!(text.contains(needle), "{needle:?} not in --help:\n{text}");
    }
}
