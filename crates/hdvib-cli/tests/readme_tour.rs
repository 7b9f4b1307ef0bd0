//! The README's tour pastes as is: every line of its first `sh` block runs and succeeds, with
//! the binary under test as `hdvib` on the PATH (the block's `cargo` line, which builds and puts
//! it there, is left out), in an empty directory.

use std::path::Path;
use std::process::Command;

/// The tour's lines, from the README's "A short tour" section.
fn tour() -> Vec<String> {
    let readme = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md");
    let text = std::fs::read_to_string(&readme).unwrap();
    let section = &text[text.find("## A short tour").expect("README has a tour")..];
    let block = &section[section.find("```sh").expect("the tour is an sh block") + 5..];
    let block = &block[..block.find("```").unwrap()];
    block
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("cargo "))
        .map(String::from)
        .collect()
}

#[test]
fn the_readme_tour_runs_as_written() {
    let lines = tour();
    assert!(lines.len() >= 10, "the tour lost its lines: {lines:?}");
    assert!(
        lines.iter().all(|l| !l.contains("rig.wav")),
        "the tour names only files it writes"
    );
    let bin = Path::new(env!("CARGO_BIN_EXE_hdvib"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let tmp = tempfile::tempdir().unwrap();
    for line in &lines {
        let o = Command::new("sh")
            .args(["-c", line])
            .current_dir(tmp.path())
            .env("PATH", &path)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "the tour's line `{line}` failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    // What the tour says it writes is there.
    for file in [
        "out/tour/exp2/response.npy",
        "out/tour/y/response.csv",
        "out/tour/y/yf.acc.wav",
        "out/tour/sensor/sensor.acc.wav",
        "out/tour/wav.json",
        "out/tour/report/index.html",
    ] {
        assert!(tmp.path().join(file).is_file(), "{file} missing");
    }
    let analysis: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("out/tour/wav.json")).unwrap(),
    )
    .unwrap();
    // The speed estimated from the WAV alone is the run's 3000 rpm (fn = 50 Hz).
    assert!((analysis["fn"].as_f64().unwrap() - 50.0).abs() < 1e-6);
}
