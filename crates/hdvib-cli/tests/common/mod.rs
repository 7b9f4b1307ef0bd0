//! What the CLI tests share: running the binary, its stderr, the one-line error check, JSON files.
#![allow(dead_code)] // each test file uses a subset

use std::path::Path;
use std::process::{Child, Command, Output};
use std::time::{Duration, Instant};

/// Runs the `hdvib` binary with `args`.
pub fn hdvib(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hdvib"))
        .args(args)
        .output()
        .expect("run hdvib")
}

/// The command's stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// A failed command prints exactly one line starting with `error:` and no panic.
pub fn assert_one_line_error(o: &Output, needle: &str) {
    assert!(!o.status.success(), "expected failure");
    let e = stderr(o);
    assert_eq!(e.trim_end().lines().count(), 1, "one line expected: {e}");
    assert!(e.starts_with("error: "), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert!(e.contains(needle), "{needle:?} not in {e}");
}

/// A JSON file, parsed.
pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Waits for `child` to end and returns its output; still running after a minute, it is a hang:
/// killed, and the test fails naming `what`. A hang guard, not a timing.
pub fn wait_or_kill(mut child: Child, what: &str) -> Output {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("{what} hangs");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child.wait_with_output().unwrap()
}

/// Sends `signal` (e.g. `INT`, `KILL`) to the process `pid` with the system's `kill`.
#[cfg(unix)]
pub fn kill(pid: u32, signal: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{signal}"), &pid.to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill -{signal} {pid}");
}

/// Simulates 0.05 s of exp1 with `sensor.acc` at the ADC full scale `full_scale` (V); its
/// stderr and `run.json`.
pub fn simulate_sensor(dir: &Path, full_scale: &str) -> (String, serde_json::Value) {
    let o = hdvib(&[
        "simulate",
        "--set",
        "simulation.duration=0.05",
        "--set",
        &format!("sensor.adc_full_scale={full_scale}"),
        "--channels",
        "yf.acc,sensor.acc",
        "-q",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    (stderr(&o), read_json(&dir.join("run.json")))
}

/// A sweep spec of six exp1 cases of `yf.acc` (two speeds times three mesh stiffnesses), each
/// `duration` seconds long after 0.05 s of settling.
pub fn sweep_spec(duration: &str) -> String {
    format!(
        r#"
preset = "exp1"
channels = ["yf.acc"]
[set]
"simulation.duration" = {duration}
"simulation.settle" = 0.05
[grid]
"operation.input_speed_rpm" = [2000.0, 3000.0]
[zip]
"mesh.stiffness" = [2.5e5, 3.0e5, 3.5e5]
"#
    )
}
