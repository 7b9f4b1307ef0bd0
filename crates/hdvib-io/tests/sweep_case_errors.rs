//! A sweep case that fails is that case's error, whatever fails in it: an invalid value (a zone
//! too narrow for a tooth fault's window, which once panicked in the model and ended the sweep
//! at every `--resume`), or a panic (a bug), which `catching_panics` turns into the case's error.

use hdvib_io::sweep::{catching_panics, parse_spec, run, Status, SweepOptions};

/// A tooth fault, and a sweep over the zone's half-width: 0.003 rad is too narrow for the
/// fault's window, 0.4 rad is fine.
const SPEC: &str = r#"
preset = "exp1"
config = "faults.toml"
channels = ["yf.acc"]
[set]
"simulation.duration" = 0.01
"simulation.settle" = 0.0
[grid]
"mesh.zone_half_width" = [0.003, 0.4]
"#;

const FAULTS: &str = "[[faults]]\nkind = \"tooth\"\npart = \"flexspline\"\nstiffness_loss = 0.3\n";

#[test]
fn a_case_the_model_refuses_is_its_error_and_a_resumed_sweep_goes_on() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("faults.toml"), FAULTS).unwrap();
    let sweep = parse_spec("spec.toml", SPEC, tmp.path()).unwrap();
    let dir = tmp.path().join("out");
    for resume in [false, true] {
        let options = SweepOptions {
            jobs: 1,
            resume,
            ..Default::default()
        };
        let outcome = run(&sweep, SPEC, &dir, &options, &|_, _, _| {}, &|| false).unwrap();
        let statuses: Vec<Status> = outcome.rows.iter().map(|r| r.status).collect();
        assert_eq!(statuses, [Status::Error, Status::Ok], "resume {resume}");
        let error = &outcome.rows[0].error;
        assert!(
            error.contains("mesh.zone_half_width = 0.003: must be in [0.00334, pi/2] rad"),
            "{error}"
        );
    }
}

#[test]
fn a_panic_in_a_case_is_the_case_error() {
    let caught = catching_panics(|| -> Result<(), String> { panic!("a bug\nover two lines") });
    assert_eq!(
        caught.unwrap_err(),
        "the case panicked (a bug in hdvib): a bug over two lines"
    );
    let formatted = catching_panics(|| -> Result<(), String> { panic!("index {}", 3) });
    assert_eq!(
        formatted.unwrap_err(),
        "the case panicked (a bug in hdvib): index 3"
    );
    assert_eq!(catching_panics(|| Ok::<_, String>(7)), Ok(7));
    assert_eq!(
        catching_panics(|| Err::<(), _>("refused".to_string())),
        Err("refused".to_string())
    );
}
