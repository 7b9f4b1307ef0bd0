//! `hdvib speed` on a synthetic record (a chirp of order 2 of a 1500 → 3000 rpm run-up, with
//! order 4 three times stronger, written as .npy): its JSON, its files, and its one-line errors.

mod common;

use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

use common::{assert_one_line_error, hdvib, read_json};
use hdvib_io::write::write_npy;

const FS: f64 = 8192.0;

/// The true speed at `t`, rpm: 1500 → 3000 over 4 s.
fn rpm(t: f64) -> f64 {
    1500.0 + 375.0 * t
}

/// Writes `name.npy`: orders 2 (amplitude 1) and 4 (amplitude 3) of the run-up, `seconds` long,
/// or zeros-free noise-like content when `orders` is false.
fn write_record(dir: &Path, name: &str, seconds: f64, orders: bool) -> PathBuf {
    let n = (seconds * FS) as usize;
    let mut state = 12345u64;
    let x: Vec<f64> = (0..n)
        .map(|j| {
            let t = j as f64 / FS;
            let revs = (1500.0 * t + 0.5 * 375.0 * t * t) / 60.0;
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let noise = (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0;
            if orders {
                (TAU * 2.0 * revs).cos() + 3.0 * (TAU * 4.0 * revs).cos() + 0.3 * noise
            } else {
                noise
            }
        })
        .collect();
    let path = dir.join(format!("{name}.npy"));
    write_npy(&path, &x, 1).unwrap();
    path
}

#[test]
fn speed_prints_time_and_rpm_first_and_writes_its_files() {
    let tmp = tempfile::tempdir().unwrap();
    let record = write_record(tmp.path(), "runup", 4.0, true);
    let r = record.to_str().unwrap();
    let o = hdvib(&["speed", r, "--fs", "8192", "--json"]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let text = String::from_utf8(o.stdout.clone()).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    assert_eq!(keys[..2], ["time_s", "rpm"]);
    // The guard took the stronger order 4 back to order 2 (and said so on stderr).
    assert_eq!(v["guard_moved"], 0.5);
    assert!(common::stderr(&o).contains("1/2 of its frequency"));
    let times = v["time_s"].as_array().unwrap();
    let speeds = v["rpm"].as_array().unwrap();
    assert_eq!(times.len(), speeds.len());
    let margin = v["segment"].as_f64().unwrap() / FS + 2.0 / v["bandwidth_hz"].as_f64().unwrap();
    let mut checked = 0;
    for (t, s) in times.iter().zip(speeds) {
        let (t, s) = (t.as_f64().unwrap(), s.as_f64().unwrap());
        if t < margin || t > 4.0 - margin {
            continue;
        }
        assert!(
            (s / rpm(t) - 1.0).abs() < 0.005,
            "{t} s: {s} rpm vs {}",
            rpm(t)
        );
        checked += 1;
    }
    assert!(checked > 20, "{checked}");

    let out = tmp.path().join("out");
    let o = hdvib(&[
        "speed",
        r,
        "--fs",
        "8192",
        "--order",
        "2",
        "--near",
        "50",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let csv = std::fs::read_to_string(out.join("speed.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("time_s,rpm"));
    assert_eq!(csv.lines().count(), times.len() + 1);
    let manifest = read_json(&out.join("run.json"));
    assert_eq!(manifest["command"], "speed");
    for f in [
        "speed.csv",
        "speed.json",
        "speed.png",
        "speed.svg",
        "run.json",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
}

#[test]
fn speed_refuses_a_short_record_an_order_above_nyquist_and_a_record_without_a_ridge() {
    let tmp = tempfile::tempdir().unwrap();
    let short = write_record(tmp.path(), "short", 0.2, true);
    let o = hdvib(&["speed", short.to_str().unwrap(), "--fs", "8192"]);
    assert_one_line_error(&o, "too short for the speed tracker's spectrogram");
    let record = write_record(tmp.path(), "runup", 2.0, true);
    let o = hdvib(&[
        "speed",
        record.to_str().unwrap(),
        "--fs",
        "8192",
        "--near",
        "5000",
    ]);
    assert_one_line_error(&o, "Nyquist");
    let noise = write_record(tmp.path(), "noise", 2.0, false);
    let o = hdvib(&["speed", noise.to_str().unwrap(), "--fs", "8192"]);
    assert_one_line_error(&o, "no ridge found");
    let o = hdvib(&[
        "speed",
        record.to_str().unwrap(),
        "--fs",
        "8192",
        "--order=-2",
    ]);
    assert_one_line_error(&o, "--order -2: the order must be");
}
