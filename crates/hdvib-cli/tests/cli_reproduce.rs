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
        // Every peak of the simulated spectrum is on a feature line (matched, or a sideband on
        // its frequency without a found neighbour: exp1's C- 14 4, 1.5e-8 m/s²), and the
        // carriers hold it all.
        let on_lines = e["matched"].as_u64().unwrap() + e["rejected"].as_u64().unwrap();
        assert_eq!(on_lines, e["peaks"].as_u64().unwrap(), "{}", e["preset"]);
        assert!(e["rejected"].as_u64().unwrap() <= 1, "{}", e["preset"]);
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

    // A line the record cannot hold says so: exp2's 2 fm = 26.7 kHz is above Nyquist.
    let exp2 = &experiments[1]["absent_lines"];
    assert_eq!(exp2["mesh2_above_nyquist"], true);
    assert!(exp2["mesh2_db"].is_null());
    assert_eq!(experiments[0]["absent_lines"]["mesh2_above_nyquist"], false);
    assert!(html.contains("above Nyquist"));
    // No wording the data contradict: the fit finds no single speed for the reported peaks.
    assert!(!html.contains("off nominal"));
    assert_eq!(experiments[0]["speed_fit"]["explains"], false);
    assert!(experiments[2]["speed_fit"].is_null());

    // What the carriers come from: with kfc constant and no CS eccentricity, C- and C+ vanish
    // and C0 stays; without the FS eccentricity C0 vanishes; the cyclic kfc(t) raises the lines
    // off the carriers (the sidebands).
    let cases = s["carrier_origins"].as_array().unwrap();
    let case = |name: &str| cases.iter().find(|c| c["case"] == name).unwrap();
    let no_cs = case("constant kfc, no CS eccentricity");
    assert!(
        no_cs["c_minus_db"].is_null() && no_cs["c_plus_db"].is_null(),
        "{no_cs}"
    );
    assert!(no_cs["c0_db"].as_f64().unwrap() > -10.0);
    let no_fs = case("constant kfc, no FS eccentricity");
    assert!(no_fs["c0_db"].is_null() && no_fs["c_minus_db"].as_f64().unwrap() > -10.0);
    let db = |c: &serde_json::Value| c["other_db"].as_f64().unwrap();
    assert!(db(case("exp1")) > db(case("constant kfc")) + 10.0);
    // The roller series hold 2 fn alone of the seven fitted orders.
    assert_eq!(s["roller_orders"]["fitted"], 7);
    assert_eq!(s["roller_orders"]["nonzero_y"], serde_json::json!([2]));
    // The "what disagrees" list names the roller orders, Fig. 13b's band and Conclusion (2).
    let disagreements: Vec<&str> = s["disagreements"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d.as_str().unwrap())
        .collect();
    for needle in ["seven even orders", "Fig. 13b", "Conclusion (2)"] {
        assert!(
            disagreements.iter().any(|d| d.contains(needle)),
            "no disagreement names {needle}"
        );
    }
    // Near the translational modes there is no line at all (EABM6), or only far below anything
    // visible (ABM6 found one at -175 dB).
    let band = &experiments[0]["resonant_band"];
    assert!(band["band_hz"].is_array(), "{band}");
    assert!(
        band["strongest_db"].as_f64().is_none_or(|db| db < -100.0),
        "{band}"
    );
    // The run's wall time is recorded (benchmarks, not tests, judge it).
    assert!(s["wall_time_s"].as_f64().unwrap() > 0.0);

    honest_claims(&html, &s);
}

/// The report claims no more than it compares (issue 24, items 7-9): the title does not say
/// "reproduced", the comparisons with the paper are listed with tolerance and source apart from
/// hdvib's checks against itself, assumed tooth counts are marked, `adc_bits = 0` is not called
/// assumed, and the lift's departure from the housing's |H| is stated as summary.json has it.
fn honest_claims(html: &str, s: &serde_json::Value) {
    let h1 = &html[html.find("<h1>").unwrap()..html.find("</h1>").unwrap()];
    assert!(!h1.to_lowercase().contains("reproduced"), "{h1}");
    assert!(h1.contains("re-run and compared"), "{h1}");
    for needle in [
        "id=\"compared\">What is compared with the paper</h2>",
        "<h3>Against the paper</h3>",
        "Internal consistency checks (hdvib against hdvib)",
        "exact solution (harmonic balance) vs simulation",
        "F1 × FRF (theory) vs simulation",
        "Not compared with the paper",
    ] {
        assert!(html.contains(needle), "no {needle}");
    }
    assert!(!html.contains("Checks at a glance"));

    // Every comparison with the paper names its source and tolerance and is judged by it.
    let comparisons = s["paper_comparisons"].as_array().unwrap();
    for c in comparisons {
        let (paper, hdvib, tol) = (
            c["paper"].as_f64().unwrap(),
            c["hdvib"].as_f64().unwrap(),
            c["tolerance"].as_f64().unwrap(),
        );
        assert_eq!(c["agrees"], (hdvib - paper).abs() <= tol, "{c}");
        assert!(!c["source"].as_str().unwrap().is_empty(), "{c}");
        assert_eq!(c["read"], "printed as a number", "{c}");
    }
    let find = |experiment: &str, quantity: &str| {
        comparisons
            .iter()
            .find(|c| c["experiment"] == experiment && c["quantity"] == quantity)
            .unwrap_or_else(|| panic!("no comparison of {quantity} in {experiment}"))
    };
    // The 18 printed carriers agree within 0.06 Hz; the model has no mode near 1008 Hz, and
    // its kwfy holds one even order below 700 Hz, not Fig. 12's seven.
    let carriers = comparisons
        .iter()
        .filter(|c| c["quantity"].as_str().unwrap().starts_with("carrier "))
        .collect::<Vec<_>>();
    assert_eq!(carriers.len(), 18);
    assert!(carriers
        .iter()
        .all(|c| c["agrees"] == true && c["tolerance"] == 0.06));
    assert_eq!(find("exp1", "meshing frequency")["paper"], 10_000.0);
    let resonance = find(
        "exp1 (model)",
        "the model's natural frequency nearest the rig's measured resonance",
    );
    assert_eq!(resonance["paper"], 1008.0);
    assert_eq!(resonance["hdvib"], s["modes"]["nearest_mode_hz"]);
    assert_eq!(resonance["agrees"], false);
    let orders = find("exp1", "even orders of fn in kwfy below 700 Hz (Fig. 12b)");
    assert_eq!(
        (orders["paper"].as_f64(), orders["agrees"].as_bool()),
        (Some(7.0), Some(false))
    );
    for e in ["exp1", "exp2", "exp3", "exp4"] {
        assert_eq!(find(e, "output frequency fc")["source"], "Table 5");
    }
    assert!(!s["not_compared"].as_array().unwrap().is_empty());

    // Exp. 3 and 4's tooth counts are assumed, and marked so; Exp. 1 and 2's are the paper's.
    let experiments = s["experiments"].as_array().unwrap();
    let assumed: Vec<bool> = experiments
        .iter()
        .map(|e| e["teeth_assumed"].as_bool().unwrap())
        .collect();
    assert_eq!(assumed, [false, false, true, true]);
    for (preset, teeth) in [("exp3", "100/102"), ("exp4", "240/242")] {
        assert!(
            html.contains(&format!("({teeth} teeth, assumed)")),
            "{preset}"
        );
        assert!(
            html.contains(&format!("{preset} ({teeth} teeth, assumed)")),
            "{preset}"
        );
        assert!(
            html.contains(&format!(
                "<code>drive.circular_spline_teeth</code> ({preset})"
            )),
            "{preset} has no row in the parameter table"
        );
    }
    assert!(!html.contains("200/202 teeth, assumed"));

    // sensor.adc_bits = 0 is "no ADC", not an assumed value.
    let adc = s["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["key"] == "sensor.adc_bits")
        .unwrap();
    assert_eq!(
        (adc["value"].as_str(), adc["assumed"].as_bool()),
        (Some("0"), Some(false))
    );
    assert!(
        adc["source"].as_str().unwrap().starts_with("no ADC"),
        "{adc}"
    );

    // The lift's departure from |H|, per carrier group and as the report states it.
    assert!(!html.contains("follows the housing's |H|"));
    for e in &experiments[..2] {
        let h = &e["housing"];
        let split = h["lift_split_order"].as_u64().unwrap();
        let (mut low, mut high) = (0.0f64, 0.0f64);
        for g in h["groups"].as_array().unwrap() {
            let d = g["gain_db"].as_f64().unwrap() - g["frf_db"].as_f64().unwrap();
            assert_eq!(g["lift_minus_frf_db"].as_f64().unwrap(), d, "{g}");
            if g["order"].as_u64().unwrap() <= split {
                low = low.max(d.abs());
            } else {
                high = high.max(d.abs());
            }
        }
        assert_eq!(h["lift_error_low_db"].as_f64().unwrap(), low);
        assert_eq!(h["lift_error_high_db"].as_f64().unwrap(), high);
        // The groups the excitation reaches directly sit some 3 dB off |H|, the rest within 1.5.
        assert!((2.5..3.5).contains(&low) && high < 1.5, "{low} {high}");
        let stated = format!(
            "in {}, it follows |H| to within {high:.2} dB for n > {split} and departs from it by up to {low:.2} dB for n ≤ {split}",
            e["preset"].as_str().unwrap()
        );
        assert!(html.contains(&stated), "the report does not say: {stated}");
    }
}
