//! Calibration against a digital twin: records simulated from the exp1 drive with parameters
//! moved off their defaults are fitted from the defaults back to the moved values, or the
//! parameter is reported as not identifiable with its reason (docs/model.md §16).

mod common;

use hdvib::fit::result::Verdict;
use hdvib::fit::{FitProblem, FitResult, FitSpec, RecordData};
use hdvib::parameters::Preset;

/// The moved parameters: (key, default, true value).
const TRUTH: [(&str, f64, f64); 5] = [
    ("mesh.stiffness", 241_890.0, 302_362.5),           // +25 %
    ("rollers.contact_stiffness", 1.0e7, 8.0e6),         // −20 %
    ("housing.damping_ratio", 0.03, 0.04),               // +33 %
    ("installation_error.flexspline[1]", 5.0e-6, 6.5e-6), // +30 %
    ("housing.frequency", 1008.0, 856.8),                // −15 %
];
const SPEEDS_RPM: [f64; 3] = [3000.0, 2400.0, 1800.0];

/// A record of `sensor.acc` of the moved drive at `rpm`, two response periods after 0.3 s of
/// settling, with the sensor's noise of `noise` m/s²/√Hz (seed `seed`).
fn twin_record(rpm: f64, noise: f64, seed: u64) -> RecordData {
    let sets = vec![
        format!("mesh.stiffness={}", TRUTH[0].2),
        format!("rollers.contact_stiffness={:e}", TRUTH[1].2),
        format!("housing.damping_ratio={}", TRUTH[2].2),
        format!(
            "installation_error.flexspline=[1e-4, {:e}, 2.5e-6, 1.25e-6, 6.25e-7, 3.125e-7, \
             1.563e-7, 7.813e-8, 3.91e-8, 1.95e-8, 9.8e-9]",
            TRUTH[3].2
        ),
        format!("housing.frequency={}", TRUTH[4].2),
        format!("operation.input_speed_rpm={rpm}"),
        format!("sensor.noise_density={noise:e}"),
        format!("sensor.seed={seed}"),
        "simulation.settle=0.3".into(),
        "simulation.periods=2".into(),
    ];
    let c = hdvib::config::load(Preset::Exp1, None, &sets).unwrap();
    let (samples, sample_rate, _) = common::simulate_channel(&c, "sensor.acc");
    RecordData {
        samples,
        sample_rate,
    }
}

fn spec(params: &str, starts: usize) -> FitSpec {
    let mut text = format!("base = \"exp1\"\nstarts = {starts}\n");
    for rpm in SPEEDS_RPM {
        text.push_str(&format!(
            "[[records]]\npath = \"{rpm}.wav\"\nchannel = \"sensor.acc\"\nrpm = {rpm:.1}\n"
        ));
    }
    text.push_str("[params]\n");
    text.push_str(params);
    FitSpec::parse("twin.toml", &text).unwrap()
}

const ALL_FIVE: &str = r#""mesh.stiffness" = { min = 1e5, max = 1e6 }
"rollers.contact_stiffness" = { min = 1e6, max = 1e8 }
"housing.damping_ratio" = { min = 0.01, max = 0.1 }
"installation_error.flexspline[1]" = { min = 2e-6, max = 2e-5 }
"housing.frequency" = { min = 600.0, max = 1500.0 }
"#;

fn fit(params: &str, starts: usize, noise: f64, seed: u64) -> FitResult {
    let records = SPEEDS_RPM
        .iter()
        .map(|rpm| twin_record(*rpm, noise, seed))
        .collect();
    let problem = FitProblem::new(spec(params, starts), None, records).unwrap();
    problem
        .fit(&Default::default(), &[], &|_| {}, &|| false)
        .unwrap()
}

#[test]
fn the_twin_s_moved_parameters_are_found_or_reported_not_identifiable() {
    let result = fit(ALL_FIVE, 2, 1e-9, 1);
    for (p, (key, default, truth)) in result.params.iter().zip(TRUTH) {
        assert_eq!(p.key, key);
        assert_eq!(p.start, default);
        if p.verdict == Verdict::NotIdentifiable {
            assert!(p.reason.contains(key), "{key}: {}", p.reason);
            continue;
        }
        let error = (p.value - truth) / truth;
        let se = p.std_error.expect("an identified parameter has a standard error");
        assert!(error.abs() < 0.05, "{key}: {} vs {truth}", p.value);
        // One noise draw: the true value within three standard errors (the 95 % intervals'
        // coverage over 20 draws is measured by examples/fit_coverage.rs).
        assert!(
            (p.value - truth).abs() <= 3.0 * se,
            "{key}: {} ± {se} vs {truth}",
            p.value
        );
    }
    // The housing's damping acts only near its resonance, where the drive has no line of
    // note at these speeds: the records cannot fix it.
    assert_eq!(result.params[2].verdict, Verdict::NotIdentifiable);
    // Both starts end at the same optimum.
    let costs: Vec<f64> = result.starts.iter().map(|s| s.cost).collect();
    assert!((costs[0] - costs[1]).abs() <= 1e-6 * costs[0], "{costs:?}");
    // The residual variance is that of the noise: about 1.
    assert!((0.7..1.4).contains(&result.residual_variance), "{}", result.residual_variance);
}

#[test]
fn a_parameter_that_moves_no_fitted_line_is_not_identifiable() {
    // The flexspline's order-0 installation error is a constant offset of a part that does not
    // turn: it moves no line (docs/model.md §4).
    let result = fit(
        r#""mesh.stiffness" = { min = 1e5, max = 1e6 }
"installation_error.flexspline[0]" = { min = 5e-5, max = 2e-4 }
"#,
        1,
        1e-9,
        2,
    );
    let p = &result.params[1];
    assert_eq!(p.verdict, Verdict::NotIdentifiable, "{}", p.reason);
    assert!(p.reason.contains("changes no fitted line"), "{}", p.reason);
    assert!(p.std_error.is_none());
    assert!(p.identifiability < 1e-6);
    // The mesh stiffness beside it stays determined (its value absorbs the other moved
    // parameters, left at their defaults here).
    let k = &result.params[0];
    assert_ne!(k.verdict, Verdict::NotIdentifiable, "{}", k.reason);
    assert!(k.std_error.is_some());
}
