//! `hdvib theory` end to end: the files, the exp1 F1 carriers in theory.json, and one-line errors.

mod common;
use common::*;

const SPECTRA: [&str; 9] = ["kfc", "e", "s", "xe", "f1", "kwfy", "c2", "f2", "f3"];
const PLOTTED: [&str; 7] = ["kfc", "e", "xe", "f1", "kwfy", "f2", "f3"];

#[test]
fn theory_writes_tables_plots_and_the_exp1_carriers() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("theory");
    let o = hdvib(&["theory", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty() && o.stderr.is_empty(), "prints nothing");
    for name in SPECTRA {
        assert!(out.join(format!("{name}.csv")).is_file(), "{name}.csv");
    }
    for name in PLOTTED {
        for ext in ["png", "svg"] {
            let f = out.join(format!("{name}.{ext}"));
            assert!(
                f.metadata().map(|m| m.len() > 1000).unwrap_or(false),
                "{f:?}"
            );
        }
    }
    for name in ["xe", "f1", "f2", "f3"] {
        assert!(
            out.join(format!("{name}_n4.png")).is_file(),
            "{name}_n4.png"
        );
    }
    let theory = read_json(&out.join("theory.json"));
    assert_eq!(theory["fn"], 50.0);
    assert!((theory["fc"].as_f64().unwrap() - 100.0 / 202.0).abs() < 1e-15);
    assert_eq!(theory["spectra"]["f1"]["unit"], "N");
    let f1 = theory["spectra"]["f1"]["lines"].as_array().unwrap();
    assert_eq!(f1.len(), 84);
    for (hz, family) in [(200.000, "C0"), (198.515, "C-"), (197.525, "C+")] {
        let line = f1
            .iter()
            .find(|l| (l["hz"].as_f64().unwrap() - hz).abs() < 5e-4)
            .unwrap_or_else(|| panic!("no F1 line at {hz} Hz"));
        assert_eq!(line["family"], family, "{line}");
        assert_eq!((line["n"].as_u64(), line["k"].as_i64()), (Some(4), Some(0)));
        assert_eq!(line["input_order"], 4);
        assert!(line["amplitude"].as_f64().unwrap() > 0.0);
    }
    // Every F1 line is in the carrier families (n even) or an output harmonic.
    for l in f1 {
        let family = l["family"].as_str().unwrap();
        assert!(["C0", "C-", "C+", "fc"].contains(&family), "{l}");
        assert_eq!(l["input_order"].as_i64().unwrap() % 2, 0);
    }
    // The CSV holds the same lines.
    let csv = std::fs::read_to_string(out.join("f1.csv")).unwrap();
    let mut rows = csv.lines();
    assert_eq!(
        rows.next(),
        Some("hz,amplitude,phase_rad,input_order,output_order,family,n,k")
    );
    assert_eq!(rows.count(), 84);
    let run = read_json(&out.join("run.json"));
    assert_eq!(run["command"], "theory");
    assert_eq!(run["hdvib_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(run["preset"], "exp1");
    assert_eq!(run["direction"], "y");
    let files: Vec<&str> = run["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap())
        .collect();
    for f in std::fs::read_dir(&out).unwrap() {
        let name = f.unwrap().file_name().to_string_lossy().to_string();
        assert!(
            files.contains(&name.as_str()),
            "{name} not described in run.json"
        );
    }
    // A second run into the same directory needs --force.
    let again = hdvib(&["theory", "--out", out.to_str().unwrap()]);
    assert_one_line_error(&again, "not empty");
    let forced = hdvib(&[
        "theory",
        "--out",
        out.to_str().unwrap(),
        "--force",
        "--direction",
        "x",
        "--max-hz",
        "300",
    ]);
    assert!(forced.status.success(), "{}", stderr(&forced));
    assert!(out.join("kwfx.csv").is_file() && !out.join("kwfy.csv").exists());
    let theory = read_json(&out.join("theory.json"));
    assert_eq!(theory["direction"], "x");
    assert_eq!(
        theory["spectra"]["f1"]["lines"].as_array().unwrap().len(),
        84
    );
}

#[test]
fn theory_refuses_bad_input_in_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("t");
    let o = hdvib(&[
        "theory",
        "--set",
        "drive.fixed=circular_spline",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "drive.fixed");
    assert!(stderr(&o).contains("flexspline"));
    assert!(!out.exists(), "nothing written");
    let o = hdvib(&["theory", "--max-hz", "0", "--out", out.to_str().unwrap()]);
    assert_one_line_error(&o, "--max-hz");
    let o = hdvib(&[
        "theory",
        "--zoom-order",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "--zoom-order");
    let o = hdvib(&["theory", "--preset", "exp9", "--out", out.to_str().unwrap()]);
    assert_one_line_error(&o, "exp9");
}
