//! `hdvib reproduce --quick` end to end: a self-contained report whose numbers hold.

use std::path::Path;
use std::process::Command;

/// Every `src="..."` and `href="..."` of the page that is not an in-page anchor.
fn links(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for attr in ["src=\"", "href=\""] {
        let mut rest = html;
        while let Some(i) = rest.find(attr) {
            rest = &rest[i + attr.len()..];
            let end = rest.find('"').unwrap();
            let target = &rest[..end];
            if !target.starts_with('#') {
                out.push(target.to_string());
            }
            rest = &rest[end..];
        }
    }
    out
}

#[test]
fn quick_reproduction_writes_a_self_contained_report() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("report");
    let o = Command::new(env!("CARGO_BIN_EXE_hdvib"))
        .args([
            "reproduce",
            "--quick",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        o.stdout.is_empty() && o.stderr.is_empty(),
        "a quiet success prints nothing"
    );

    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "no network"
    );
    let targets = links(&html);
    assert!(targets.iter().filter(|t| t.ends_with(".svg")).count() >= 20);
    for t in &targets {
        assert!(
            Path::new(&out).join(t).exists(),
            "{t} is linked but missing"
        );
    }

    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["mode"], "quick");
    let experiments = s["experiments"].as_array().unwrap();
    assert_eq!(experiments.len(), 4);
    for e in experiments {
        // Every peak of the simulated spectrum is a feature line, and the carriers hold it all.
        assert_eq!(e["matched"], e["peaks"], "{}", e["preset"]);
        assert!(e["energy_share"]["carriers"].as_f64().unwrap() > 0.999_999);
        // The periodic solution reproduces every compared line of the simulation.
        let exact = &e["theory"]["exact"];
        assert_eq!(exact["missing"], 0);
        assert!(exact["max_abs_error_db"].as_f64().unwrap() < 1e-3);
        assert!(e["theory"]["time_domain_difference"].as_f64().unwrap() < 2e-6);
        // Nothing at the meshing frequency, nothing at odd orders.
        // (null: exactly zero)
        assert!(e["absent_lines"]["odd_order_db"]
            .as_f64()
            .is_none_or(|db| db < -150.0));
        assert!(e["absent_lines"]["mesh_db"]
            .as_f64()
            .is_none_or(|db| db < -150.0));
        // The carriers of n = 4, 8, 10 are found at their nominal frequencies.
        for c in e["carriers"].as_array().unwrap() {
            let nominal = c["nominal_hz"].as_f64().unwrap();
            let found = c["simulated_hz"].as_f64().unwrap();
            assert!((found - nominal).abs() < 1e-6, "{c}");
        }
    }
    // exp1's reported peaks lie within 0.06 Hz of the nominal carriers.
    for c in experiments[0]["carriers"].as_array().unwrap() {
        let d = c["paper_hz"].as_f64().unwrap() - c["nominal_hz"].as_f64().unwrap();
        assert!(d.abs() < 0.06, "{c}");
    }
    assert_eq!(s["decoupling"]["coupled_vs_translational"], 0.0);
    // The run's wall time is recorded (benchmarks, not tests, judge it).
    assert!(s["wall_time_s"].as_f64().unwrap() > 0.0);
}
