//! A run's recorded config (`run.json`'s `config`), read for its faults' frequencies, is checked
//! as a config file is: an edited manifest is a one-line error naming the manifest and the key,
//! never an inverted bearing's frequencies or 10,000 faults' families.

use std::path::Path;

use hdvib::faults::{BearingFault, BearingLocation, DefectContact, Fault, Orbit};
use hdvib::{Config, Preset};
use hdvib_io::read::{config_of, run_config};

fn write_run(dir: &Path, config: &Config) -> std::path::PathBuf {
    let manifest = dir.join("run.json");
    let json = serde_json::json!({ "config": config });
    std::fs::write(&manifest, serde_json::to_string(&json).unwrap()).unwrap();
    manifest
}

fn bearing() -> Fault {
    Fault::Bearing(BearingFault {
        location: BearingLocation::OuterRace,
        position: 0.0,
        width: 1e-3,
        depth: 1e-6,
        contact: DefectContact::Hertz,
    })
}

fn faulty() -> Config {
    let mut c = Preset::Exp1.config();
    c.rollers.orbit = Some(Orbit {
        ball_diameter: 0.00476,
        pitch_diameter: 0.0548,
        contact_angle: 0.0,
    });
    c.faults = vec![bearing()];
    c
}

#[test]
fn a_recorded_config_is_validated_as_a_config_file() {
    let tmp = tempfile::tempdir().unwrap();
    // As recorded, it reads back (by the directory or the manifest).
    let manifest = write_run(tmp.path(), &faulty());
    assert_eq!(run_config(tmp.path()).unwrap(), Some(faulty()));
    assert_eq!(config_of(&manifest).unwrap(), faulty());

    // An orbit inverted: the pitch circle inside the ball (a cage faster than the input).
    let mut inverted = faulty();
    inverted.rollers.orbit.as_mut().unwrap().pitch_diameter = 0.001;
    // Past the 64-fault limit.
    let mut many = faulty();
    many.faults = vec![bearing(); 10_000];
    // A dopri5 tolerance that cannot hold the accelerations.
    let mut loose = faulty();
    loose.simulation.method = hdvib::parameters::Method::Dopri5;
    loose.simulation.atol = 1e-6;
    for (config, key) in [
        (inverted, "rollers.orbit.pitch_diameter = 0.001: "),
        (many, "faults = 10000: "),
        (loose, "simulation.atol = 1e-6: "),
    ] {
        let manifest = write_run(tmp.path(), &config);
        for e in [
            run_config(tmp.path()).unwrap_err().to_string(),
            config_of(&manifest).unwrap_err().to_string(),
        ] {
            let expected = format!("{}: its config: {key}", manifest.display());
            assert!(e.starts_with(&expected) && !e.contains('\n'), "{e}");
        }
    }
}

/// The numeric and text leaves of a JSON value, as JSON pointers (`/mesh/stiffness`,
/// `/faults/0/width`, ...).
fn leaves(value: &serde_json::Value, at: String, out: &mut Vec<String>) {
    match value {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                leaves(v, format!("{at}/{k}"), out);
            }
        }
        serde_json::Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                leaves(v, format!("{at}/{i}"), out);
            }
        }
        _ => out.push(at),
    }
}

/// A value a corrupted or hand-edited manifest might hold where a number or a word stood.
fn odd_value() -> impl proptest::strategy::Strategy<Value = serde_json::Value> {
    use proptest::prelude::*;
    use serde_json::json;
    prop_oneof![
        prop::num::f64::NORMAL.prop_map(|v| json!(v)),
        prop::sample::select(vec![
            0.0, -0.0, -1.0, 1e-300, -1e-300, 1e300, -1e300, 5e-324, 1.7e308
        ])
        .prop_map(|v| json!(v)),
        any::<i64>().prop_map(|v| json!(v)),
        any::<u64>().prop_map(|v| json!(v)),
        "[a-z_]{0,12}".prop_map(|s| json!(s)),
        Just(json!(null)),
        Just(json!(true)),
        Just(json!([])),
        Just(json!({})),
        prop::collection::vec(-1e3f64..1e3, 0..40).prop_map(|v| json!(v)),
    ]
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(200),
        failure_persistence: None,
        ..proptest::prelude::ProptestConfig::default()
    })]

    /// A recorded config with up to three of its leaves (the faulty drive's: orbit, faults,
    /// every section) replaced by odd values: either a config that passes the checks a config
    /// file passes and builds a model, or a one-line error naming the manifest.
    #[test]
    fn edited_recorded_configs_are_valid_or_refused(
        picks in proptest::collection::vec((proptest::prelude::any::<proptest::sample::Index>(), odd_value()), 1..4),
    ) {
        let tmp = tempfile::tempdir().unwrap();
        let mut value = serde_json::to_value(faulty()).unwrap();
        let mut paths = Vec::new();
        leaves(&value, String::new(), &mut paths);
        for (index, replacement) in picks {
            let path = index.get(&paths);
            *value.pointer_mut(path).unwrap() = replacement;
        }
        let manifest = tmp.path().join("run.json");
        let text = serde_json::to_string(&serde_json::json!({ "config": value })).unwrap();
        std::fs::write(&manifest, text).unwrap();
        match run_config(&manifest) {
            Ok(Some(config)) => {
                hdvib::config::validate(&config).unwrap();
                // The model may still refuse it (a contact fit that fails), in one line.
                if let Err(e) = hdvib::Model::new(&config) {
                    proptest::prop_assert!(!e.to_string().contains('\n'), "{e}");
                }
            }
            Ok(None) => panic!("a run.json with a config read as none"),
            Err(e) => {
                let text = e.to_string();
                proptest::prop_assert!(!text.contains('\n'), "a multi-line error: {text:?}");
                proptest::prop_assert!(text.contains("run.json"), "names no manifest: {text}");
            }
        }
    }
}
