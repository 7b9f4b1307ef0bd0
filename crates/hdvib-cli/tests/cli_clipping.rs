//! `hdvib simulate` says on stderr when the ADC clips `sensor.acc`, and `run.json` records how
//! much (`stats.sensor.clipped_samples`, `clipped_fraction`); a run that does not clip is silent.

mod common;

use common::simulate_sensor as simulate;

#[test]
fn a_clipping_run_warns_once_and_records_the_fraction() {
    // Over the first 0.05 s (its settle cut short) the healthy drive's sensor.acc reaches about
    // 1e-6 m/s² at 1.02 V/(m/s²): a full scale of 1e-6 V clips part of it (800 of 2560).
    let tmp = tempfile::tempdir().unwrap();
    let (err, run) = simulate(&tmp.path().join("clipped"), "1e-6");
    let sensor = &run["stats"]["sensor"];
    let clipped = sensor["clipped_samples"].as_u64().unwrap();
    let samples = run["samples"].as_u64().unwrap();
    let fraction = sensor["clipped_fraction"].as_f64().unwrap();
    assert!(clipped > 0 && clipped < samples, "{clipped} of {samples}");
    assert_eq!(fraction, clipped as f64 / samples as f64);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {err}");
    let expected = format!(
        "warning: sensor.acc: {clipped} of {samples} samples ({:.3} %) clipped at the ADC's \
         full scale ±0.000001 V",
        100.0 * fraction
    );
    assert!(
        lines[0].starts_with(&expected),
        "{}\nwanted {expected}",
        lines[0]
    );
    for key in [
        "sensor.sensitivity",
        "sensor.adc_full_scale",
        "clipped_fraction",
    ] {
        assert!(lines[0].contains(key), "{key} in {}", lines[0]);
    }
}

#[test]
fn a_run_that_does_not_clip_is_silent_and_records_zero() {
    let tmp = tempfile::tempdir().unwrap();
    let (err, run) = simulate(&tmp.path().join("clean"), "0.2");
    assert_eq!(err, "", "a clean run prints nothing with -q");
    let sensor = &run["stats"]["sensor"];
    assert_eq!(sensor["clipped_samples"].as_u64(), Some(0));
    assert_eq!(sensor["clipped_fraction"].as_f64(), Some(0.0));
}
