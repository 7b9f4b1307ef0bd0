//! Signals stop the analysis commands within a step, and SIGHUP (a closed terminal) is handled
//! like SIGTERM: exit code 128 + the signal, one line on stderr, no staging directory left.
#![cfg(unix)]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::{assert_one_line_error, kill, stderr};
use hdvib_io::write::write_npy;

/// How long a stopped command may take to exit: a hang guard, far less than the commands below
/// would run for if they did not stop (thousands of zooms: many minutes).
const STOP_GUARD: Duration = Duration::from_secs(60);

/// Waits (polling) until `path` exists, failing after a minute.
fn wait_for(path: &Path, child: &mut Child) {
    let start = Instant::now();
    while !path.exists() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("hdvib ended ({status}) before {} appeared", path.display());
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no {}",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Sends `signal` to `child` and waits for it to end within [`STOP_GUARD`] (else kills it and
/// fails); asserts the exit code, the one-line message and that nothing is left in `dir`.
fn stop_and_check(mut child: Child, signal: &str, code: i32, dir: &Path, what: &str) {
    kill(child.id(), signal);
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > STOP_GUARD {
            child.kill().unwrap();
            panic!("{what}: still running {STOP_GUARD:?} after SIG{signal}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(code), "{what}: {}", stderr(&o));
    assert_one_line_error(&o, &format!("interrupted by SIG{signal}"));
    let left: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_none_or(|e| e != "npy"))
        .collect();
    assert!(left.is_empty(), "{what}: left {left:?}");
}

/// A 2^20-sample sine (fs 50 kHz) as `x.npy` in `dir`.
fn signal(dir: &Path) -> PathBuf {
    let fs = 50_000.0;
    let x: Vec<f64> = (0..1 << 20)
        .map(|i| (2.0 * std::f64::consts::PI * 1000.0 * i as f64 / fs).sin())
        .collect();
    let path = dir.join("x.npy");
    write_npy(&path, &x, 1).unwrap();
    path
}

/// `hdvib spectrum` with 2000 `--band` zooms (each a chirp-z transform and four plot files):
/// started, stopped by `signal` once the first zoom is written.
fn spectrum_zooms_stopped_by(signal_name: &str, code: i32) {
    let tmp = tempfile::tempdir().unwrap();
    let input = signal(tmp.path());
    let out = tmp.path().join("out");
    let mut command = Command::new(env!("CARGO_BIN_EXE_hdvib"));
    command.arg("spectrum").arg(&input).args(["--fs", "50000"]);
    for i in 0..2000 {
        command
            .arg("--band")
            .arg(format!("{}:{}", 100 + 10 * i, 105 + 10 * i));
    }
    let mut child = command
        .arg("--out")
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let staging = tmp.path().join(format!(".out.partial-{}", child.id()));
    wait_for(&staging.join("zoom_100_105.npy"), &mut child);
    stop_and_check(
        child,
        signal_name,
        code,
        tmp.path(),
        &format!("spectrum --band x2000, SIG{signal_name}"),
    );
}

#[test]
fn sigint_stops_a_spectrum_between_its_zooms() {
    spectrum_zooms_stopped_by("INT", 130);
}

#[test]
fn sighup_stops_a_spectrum_and_removes_its_staging_directory() {
    spectrum_zooms_stopped_by("HUP", 129);
}

#[test]
fn sighup_stops_a_simulation_like_sigterm() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let mut child = Command::new(env!("CARGO_BIN_EXE_hdvib"))
        .args(["simulate", "-q", "--channels", "yf.acc"])
        .args(["--set", "simulation.settle=5000", "--out"])
        .arg(&out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let staging = tmp.path().join(format!(".run.partial-{}", child.id()));
    wait_for(&staging, &mut child);
    stop_and_check(
        child,
        "HUP",
        129,
        tmp.path(),
        "a settling simulation, SIGHUP",
    );
}
