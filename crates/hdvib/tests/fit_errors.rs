//! A fit's bad inputs are refused with an error that names the field, before anything is
//! fitted.

use hdvib::fit::{FitError, FitProblem, FitSpec, RecordData};

fn tone(n: usize) -> RecordData {
    let fs = 51_200.0;
    RecordData {
        samples: (0..n)
            .map(|i| (std::f64::consts::TAU * 100.0 * i as f64 / fs).sin())
            .collect(),
        sample_rate: fs,
    }
}

fn problem(params: &str, extra: &str, record: RecordData) -> Result<FitProblem, FitError> {
    let spec = FitSpec::parse(
        "bad.toml",
        &format!(
            "[[records]]\npath = \"r.wav\"\nchannel = \"sensor.acc\"\nrpm = 3000.0\n{extra}\
             [params]\n{params}"
        ),
    )
    .unwrap();
    FitProblem::new(spec, None, vec![record])
}

const STIFFNESS: &str = "\"mesh.stiffness\" = { min = 1e5, max = 1e6 }\n";

#[test]
fn keys_that_cannot_be_fitted_are_named() {
    for (params, key, fragment) in [
        (
            "\"mesh.nope\" = { min = 0, max = 1 }\n",
            "params.\"mesh.nope\"",
            "not a key of the config",
        ),
        (
            "\"rollers.source\" = { min = 0, max = 1 }\n",
            "params.\"rollers.source\"",
            "not numeric",
        ),
        (
            "\"rollers.count\" = { min = 10, max = 30 }\n",
            "params.\"rollers.count\"",
            "whole number",
        ),
        (
            "\"mesh.series\" = { min = 0, max = 1 }\n",
            "params.\"mesh.series\"",
            "is a list",
        ),
        (
            "\"mesh.series[9]\" = { min = 0, max = 1 }\n",
            "params.\"mesh.series[9]\"",
            "beyond",
        ),
        (
            "\"mesh.stiffness\" = { min = 1e6, max = 2e6 }\n",
            "params.\"mesh.stiffness\".min",
            "exclude the start value 241890",
        ),
        (
            "\"housing.damping_ratio\" = { min = -0.5, max = 0.0, start = -0.1 }\n",
            "params.\"housing.damping_ratio\"",
            "damping_ratio",
        ),
    ] {
        match problem(params, "", tone(4096)) {
            Err(FitError::Spec {
                key: k, message, ..
            }) => {
                assert_eq!(k, key, "{message}");
                assert!(message.contains(fragment), "{key}: {message}");
            }
            other => panic!("{key}: {other:?}"),
        }
    }
}

#[test]
fn records_that_cannot_be_fitted_are_named() {
    let mut nan = tone(4096);
    nan.samples[17] = f64::NAN;
    for (record, fragment) in [
        (tone(0), "empty"),
        (nan, "sample 17 is NaN"),
        (tone(100), "at least 256"),
        (
            RecordData {
                samples: vec![0.0; 4096],
                sample_rate: f64::INFINITY,
            },
            "positive number",
        ),
    ] {
        match problem(STIFFNESS, "", record) {
            Err(FitError::Record { index, message, .. }) => {
                assert_eq!(index, 0);
                assert!(message.contains(fragment), "{message}");
            }
            other => panic!("{fragment}: {other:?}"),
        }
    }
    // A fitted band above the record's Nyquist frequency.
    let e = problem(STIFFNESS, "[objective]\nmax_hz = 30000.0\n", tone(4096)).unwrap_err();
    assert!(
        matches!(&e, FitError::Spec { key, message, .. } if key == "records[0].fs" && message.contains("Nyquist")),
        "{e}"
    );
    // A channel the steady state does not give.
    let spec = FitSpec::parse(
        "bad.toml",
        &format!("[[records]]\npath = \"r.wav\"\nchannel = \"tc.acc\"\nrpm = 3000.0\n[params]\n{STIFFNESS}"),
    )
    .unwrap();
    let e = FitProblem::new(spec, None, vec![tone(4096)]).unwrap_err();
    assert!(
        e.to_string()
            .contains("records[0].channel: tc.acc cannot be fitted"),
        "{e}"
    );
}
