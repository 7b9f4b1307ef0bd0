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
