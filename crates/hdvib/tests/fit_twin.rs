//! Calibration against a digital twin: records simulated from the exp1 drive with parameters
//! moved off their defaults are fitted from the defaults back to the moved values, or the
//! parameter is reported as not identifiable with its reason (docs/model.md §16).

#[path = "common/twin.rs"]
mod twin;

use hdvib::fit::result::Verdict;
use twin::{fit, ALL_FIVE, TRUTH};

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
        let se = p
            .std_error
            .expect("an identified parameter has a standard error");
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
    assert!(
        (0.7..1.4).contains(&result.residual_variance),
        "{}",
        result.residual_variance
    );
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

#[test]
fn a_record_s_speed_is_estimated_from_its_own_carriers() {
    let record = twin::twin_record(2400.0, 1e-9, 3);
    let spec = hdvib::fit::FitSpec::parse(
        "estimate.toml",
        "[[records]]\npath = \"r.wav\"\nchannel = \"sensor.acc\"\nrpm = \"estimate\"\n\
         [params]\n\"mesh.stiffness\" = { min = 1e5, max = 1e6 }\n",
    )
    .unwrap();
    let problem = hdvib::fit::FitProblem::new(spec, None, vec![record]).unwrap();
    let r = &problem.records[0];
    assert!(r.rpm_estimated);
    // Two periods of 2.525 s at 51.2 kHz: bins of 0.198 Hz, 5e-3 of fn. The refined estimate is
    // far finer: an error of 1e-5 would put the 20th order 0.04 bins off, where Hann reads it
    // 0.002 dB low.
    assert!((r.rpm / 2400.0 - 1.0).abs() < 1e-5, "{} rpm", r.rpm);
}
