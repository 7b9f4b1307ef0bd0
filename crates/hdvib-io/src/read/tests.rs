//! What the readers' unit tests share (fixtures, temporary files, the one-line error of a read
//! that must fail), and the tests of what the formats share: missing, empty and unknown files,
//! the sample rate given, and a parser's report on one line.

use std::f64::consts::PI;
use std::path::PathBuf;

use super::*;

pub(super) fn fixture(name: &str) -> PathBuf {
    Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/readers"
    ))
    .join(name)
}

pub(super) fn read(name: &str, channel: Option<&str>, fs: Option<f64>) -> Result<Signal> {
    read_signal(&fixture(name), channel, fs)
}

/// The error message of a read that must fail.
pub(super) fn err(path: &Path, channel: Option<&str>, fs: Option<f64>) -> String {
    match read_signal(path, channel, fs) {
        Ok(s) => panic!("{} read without error: {:?}", path.display(), s.channel),
        Err(e) => {
            let msg = format!("{e:#}");
            assert!(!msg.contains('\n'), "not one line: {msg}");
            msg
        }
    }
}

pub(super) fn fixture_err(name: &str, channel: Option<&str>, fs: Option<f64>) -> String {
    err(&fixture(name), channel, fs)
}

pub(super) fn assert_has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "{msg:?} lacks {p:?}");
    }
}

pub(super) fn sine(k: usize, fs: f64, f: f64, a: f64) -> f64 {
    a * (2.0 * PI * f * k as f64 / fs).sin()
}

pub(super) fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

/// Writes `bytes` to `name` in a fresh temporary directory.
pub(super) fn temp_file(name: &str, bytes: &[u8]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    fs::write(&path, bytes).unwrap();
    (dir, path)
}

pub(super) fn truncated(name: &str, keep: usize) -> (tempfile::TempDir, PathBuf) {
    let bytes = fs::read(fixture(name)).unwrap();
    temp_file(name, &bytes[..keep.min(bytes.len())])
}

#[test]
fn a_parser_report_becomes_one_line() {
    let mut bytes = fs::read(fixture("sine_f64.npy")).unwrap();
    let at = bytes.windows(9).position(|w| w == b"'shape': ").unwrap() + 9;
    bytes.insert(at, b'(');
    let (_d, p) = temp_file("stray.npy", &bytes);
    let e = err(&p, None, Some(1.0));
    assert_has(&e, &["stray.npy", "not a valid .npy file"]);
    assert!(!e.contains('^'), "{e}");
}

#[test]
fn missing_empty_and_unknown_files() {
    let e = fixture_err("absent.npy", None, Some(1.0));
    assert_has(&e, &["absent.npy", "no such file"]);
    for name in ["empty.npy", "empty.csv", "empty.wav", "run.json"] {
        let (_d, p) = temp_file(name, b"");
        assert_has(&err(&p, None, Some(1.0)), &[name, "empty file"]);
    }
    let (_d, p) = temp_file("signal.mat", b"MATLAB");
    assert_has(
        &err(&p, None, None),
        &["signal.mat", "unknown file type", ".npy", ".csv", ".wav"],
    );
    let dir = tempfile::tempdir().unwrap();
    assert_has(&err(dir.path(), None, None), &["has no run.json"]);
    for fs in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = fixture_err("sine_f64.npy", None, Some(fs));
        assert_has(&e, &["--fs", "positive"]);
    }
}

/// Makes a FIFO at `path` with the system's `mkfifo`; false where there is none.
#[cfg(unix)]
fn make_fifo(path: &Path) -> bool {
    std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .is_ok_and(|s| s.success())
}

/// A device, a FIFO or an oversized file named as a config, a sweep spec, a sweep's config, a
/// run manifest or a signal is refused at once (opening a FIFO, or reading `/dev/zero`, never
/// returned before).
#[cfg(unix)]
#[test]
fn devices_fifos_and_huge_text_inputs_are_refused() {
    let zero = Path::new("/dev/zero");
    let e = config_of(zero).unwrap_err().to_string();
    assert_has(&e, &["/dev/zero", "a device, not a regular file"]);
    let e = crate::sweep::load_spec(zero).unwrap_err().to_string();
    assert_has(
        &e,
        &["sweep spec /dev/zero", "a device, not a regular file"],
    );
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("spec.toml");
    fs::write(
        &spec,
        "config = \"/dev/zero\"\n[grid]\n\"mesh.stiffness\" = [1e5]\n",
    )
    .unwrap();
    let e = crate::sweep::load_spec(&spec).unwrap_err().to_string();
    assert_has(
        &e,
        &["config = \"/dev/zero\"", "a device, not a regular file"],
    );

    let big = dir.path().join("big.toml");
    let line = "# padding padding padding padding padding padding padding padding\n";
    let text = line.repeat((crate::text::CONFIG_TEXT_LIMIT as usize) / line.len() + 1);
    fs::write(&big, text).unwrap();
    let e = config_of(&big).unwrap_err().to_string();
    assert_has(&e, &["big.toml", "more than the 4 MiB"]);

    for name in ["pipe.toml", "run.json", "pipe.csv", "pipe.npy", "pipe.wav"] {
        let fifo = dir.path().join(name);
        if !make_fifo(&fifo) {
            return;
        }
        let e = if name.ends_with(".toml") {
            config_of(&fifo).unwrap_err().to_string()
        } else {
            err(&fifo, None, Some(1.0))
        };
        assert_has(&e, &[name, "a FIFO (named pipe), not a regular file"]);
    }
}
