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
