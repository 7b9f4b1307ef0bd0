//! `hdvib orders --vk`: Vold-Kalman order tracking of a CSV record with a `--speed` table, its
//! JSON, its output directory and its one-line errors.

mod common;

use std::f64::consts::PI;
use std::path::Path;

use common::{assert_one_line_error, hdvib, read_json};

const FS: f64 = 600.0;
const SECONDS: f64 = 20.0;

/// Writes `sig.csv` (orders 1 and 2 of a sweep 10 → 40 rev/s, amplitudes 1 and 0.5) and
/// `speed.csv` (its speed every 0.1 s).
fn write_record(dir: &Path) {
    let n = (FS * SECONDS) as usize;
    let mut sig = String::from("x\n");
    for j in 0..n {
        let t = j as f64 / FS;
        let a = 2.0 * PI * (10.0 * t + 15.0 * t * t / SECONDS);
        sig.push_str(&format!("{}\n", a.cos() + 0.5 * (2.0 * a + 1.0).cos()));
    }
    std::fs::write(dir.join("sig.csv"), sig).unwrap();
    let mut speed = String::from("time_s,rpm\n");
    for i in 0..=200 {
        let t = i as f64 * 0.1;
        speed.push_str(&format!("{t},{}\n", 60.0 * (10.0 + 30.0 * t / SECONDS)));
    }
    std::fs::write(dir.join("speed.csv"), speed).unwrap();
}

#[test]
fn orders_are_tracked_from_a_speed_table() {
    let tmp = tempfile::tempdir().unwrap();
    write_record(tmp.path());
    let sig = tmp.path().join("sig.csv");
    let speed = tmp.path().join("speed.csv");
    let (sig, speed) = (sig.to_str().unwrap(), speed.to_str().unwrap());
    let out = tmp.path().join("out");
    let o = hdvib(&[
        "orders",
        sig,
        "--fs",
        "600",
        "--vk",
        "1,2",
        "--bandwidth",
        "1",
        "--speed",
        speed,
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let orders = report["orders"].as_array().unwrap();
    assert_eq!(orders.len(), 2);
    for (order, amp) in orders.iter().zip([1.0, 0.5]) {
        let a = order["amplitude"].as_array().unwrap();
        let t = order["time_s"].as_array().unwrap();
        assert_eq!(a.len(), t.len());
        assert_eq!(order["phase"].as_array().unwrap().len(), a.len());
        // 20 points per Hz of bandwidth: every 30 samples, 0.05 s apart.
        assert!((t[1].as_f64().unwrap() - 0.05).abs() < 1e-12);
        for v in &a[a.len() / 10..9 * a.len() / 10] {
            let v = v.as_f64().unwrap();
            assert!((v - amp).abs() < 0.01 * amp, "{v} vs {amp}");
        }
    }
    let phase = orders[1]["phase"].as_array().unwrap();
    assert!((phase[phase.len() / 2].as_f64().unwrap() - 1.0).abs() < 0.01);
    for f in [
        "vk.json",
        "vk_waveforms.npy",
        "vk_envelopes.npy",
        "vk_envelopes.csv",
        "vk_amplitude_0.png",
        "vk_amplitude_1.svg",
        "rpm_order.npy",
        "rpm_order.png",
        "rpm_order_segments.csv",
        "rpm_order_rows.csv",
        "rpm_frequency.npy",
        "rpm_frequency.svg",
        "run.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let manifest = read_json(&out.join("run.json"));
    assert_eq!(manifest["bandwidth_hz"], 1.0);
}

#[test]
fn bad_input_gets_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    write_record(tmp.path());
    let sig = tmp.path().join("sig.csv");
    let speed = tmp.path().join("speed.csv");
    let (sig, speed) = (sig.to_str().unwrap(), speed.to_str().unwrap());
    let base = ["orders", sig, "--fs", "600"];
    let run = |extra: &[&str]| {
        let mut args: Vec<&str> = base.to_vec();
        args.extend_from_slice(extra);
        hdvib(&args)
    };
    // Order 8 at 40 rev/s is at 320 Hz, above half the sample rate.
    assert_one_line_error(
        &run(&["--vk", "1,8", "--speed", speed]),
        "half the sample rate",
    );
    assert_one_line_error(&run(&["--vk", "1,-2", "--speed", speed]), "--vk -2");
    assert_one_line_error(&run(&["--vk", "0", "--speed", speed]), "--vk 0");
    assert_one_line_error(
        &run(&["--vk", "1", "--bandwidth", "0", "--speed", speed]),
        "--bandwidth 0",
    );
    assert_one_line_error(&run(&["--vk", "1"]), "give a speed");
    // A table that ends before the record does.
    let short = tmp.path().join("short.csv");
    std::fs::write(&short, "time_s,rpm\n0,600\n5,900\n").unwrap();
    assert_one_line_error(
        &run(&["--vk", "1", "--speed", short.to_str().unwrap()]),
        "whole record",
    );
}
