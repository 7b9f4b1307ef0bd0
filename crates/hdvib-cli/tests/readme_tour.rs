//! The documentation's commands paste as is: every `sh` block of `README.md` and of each page
//! `docs/*.md` runs and succeeds, with the binary under test as `hdvib` on the PATH.
//!
//! The convention, which `docs/development.md` states for the writers of the pages:
//! - Each file runs in its own empty temporary directory, so a page makes whatever it reads
//!   itself (no page depends on another's outputs); its `sh` blocks run in file order, one line
//!   at a time through `sh -c`, and every line must exit with 0.
//! - Blank lines, comment lines and lines that start with `cargo ` are left out: the `cargo`
//!   lines build and install the binary that the test already has on the PATH.
//! - A block fenced as `sh no-run` is shown, not run (it needs a batch scheduler, installs
//!   packages or takes minutes). A shell block under any other fence (`bash`, `shell`,
//!   `console`, ...) fails the test, so that no command escapes it by its fence.
//! - Other blocks (`python`, `toml`, `rust`, `text`) are not run.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The fence that runs, and the one that shows a shell block without running it.
const RUN: &str = "sh";
const NO_RUN: &str = "sh no-run";
/// Fences of shell code that are neither: a block under one of them fails `fences_are_known`.
const OTHER_SHELLS: [&str; 6] = [
    "bash",
    "shell",
    "console",
    "zsh",
    "shell-session",
    "sh-session",
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// README.md, then every docs/*.md page by name.
fn files() -> Vec<PathBuf> {
    let mut pages: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    pages.sort();
    let mut files = vec![root().join("README.md")];
    files.extend(pages);
    files
}

/// The fenced blocks of a Markdown text: (info string, the block's lines).
fn blocks(text: &str) -> Vec<(String, Vec<String>)> {
    let mut out = Vec::new();
    let mut open: Option<(String, Vec<String>)> = None;
    for line in text.lines() {
        let fence = line.trim_start().strip_prefix("```");
        match (&mut open, fence) {
            (None, Some(info)) => open = Some((info.trim().to_string(), Vec::new())),
            (Some(_), Some(_)) => out.push(open.take().unwrap()),
            (Some((_, lines)), None) => lines.push(line.to_string()),
            (None, None) => {}
        }
    }
    assert!(open.is_none(), "a fence is not closed");
    out
}

/// The commands of a file that the test runs, in order.
fn commands(file: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(file).unwrap();
    blocks(&text)
        .into_iter()
        .filter(|(info, _)| info == RUN)
        .flat_map(|(_, lines)| lines)
        .map(|l| l.trim().to_string())
        .filter(|l| !l.is_empty() && !l.starts_with('#') && !l.starts_with("cargo "))
        .collect()
}

/// Runs a file's commands in a new empty directory; returns it and each command's stdout.
fn run(file: &Path) -> (tempfile::TempDir, Vec<(String, String)>) {
    let bin = Path::new(env!("CARGO_BIN_EXE_hdvib"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let tmp = tempfile::tempdir().unwrap();
    // The documentation's commands run from the repository, whose examples they may name.
    std::os::unix::fs::symlink(root().join("examples"), tmp.path().join("examples")).unwrap();
    let mut outputs = Vec::new();
    for line in commands(file) {
        assert!(
            !line.contains("rig.wav"),
            "{}: the documentation names only files it writes: `{line}`",
            file.display()
        );
        let o = Command::new("sh")
            .args(["-c", &line])
            .current_dir(tmp.path())
            .env("PATH", &path)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{}: the line `{line}` failed: {}",
            file.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        outputs.push((line, String::from_utf8_lossy(&o.stdout).into_owned()));
    }
    (tmp, outputs)
}

fn assert_files(dir: &Path, files: &[&str]) {
    for file in files {
        assert!(dir.join(file).is_file(), "{file} missing");
    }
}

#[test]
fn fences_are_known() {
    let files = files();
    assert!(
        files.iter().any(|f| f.ends_with("docs/tour.md")),
        "the guide has a tour"
    );
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        for (info, _) in blocks(&text) {
            let lang = info.split_whitespace().next().unwrap_or("");
            assert!(
                !OTHER_SHELLS.contains(&lang) && (lang != "sh" || info == RUN || info == NO_RUN),
                "{}: a shell block is fenced `{info}`: use `{RUN}` (run by this test) or \
                 `{NO_RUN}`",
                file.display()
            );
        }
    }
}

#[test]
fn the_readme_runs_as_written() {
    let readme = root().join("README.md");
    let text = std::fs::read_to_string(&readme).unwrap();
    // `.ci/run` runs exactly the README's test command.
    assert!(
        text.contains("\ncargo test --release "),
        "the README lost its test command"
    );
    // The script the README shows is the one its tour runs.
    let shown = text
        .split("```python\n")
        .filter_map(|b| b.split("```").next())
        .find(|b| b.contains("f.write(\"time,acc"))
        .expect("the README shows the script that writes a record of one's own");
    let script = std::fs::read_to_string(root().join("examples/own_record.py")).unwrap();
    assert!(
        script.contains(shown),
        "examples/own_record.py is not what the README shows"
    );
    let lines = commands(&readme);
    assert!(
        lines.len() >= 8,
        "the README's tour lost its lines: {lines:?}"
    );
    let (tmp, outputs) = run(&readme);
    assert_files(
        tmp.path(),
        &[
            "out/readme/exp2/response.npy",
            "out/readme/exp1/yf.acc.wav",
            // The README's picture is this plot.
            "out/readme/exp1-analysis/zoom_n4_log.png",
            "out/readme/bearing/run.json",
            "out/readme/speeds/cases.csv",
        ],
    );
    // The speed estimated from the WAV alone is the run's 3000 rpm (fn = 50 Hz).
    let (_, estimate) = outputs
        .iter()
        .find(|(line, _)| line.contains("--estimate-speed"))
        .expect("the README estimates a speed");
    assert!(
        estimate.starts_with("fn = 50.00000 Hz (estimated)"),
        "{estimate}"
    );
    // The record of one's own (2 s): 50 Hz matched as fn's first order, the peaks at 100 and
    // 200 Hz clusters of the carrier lines they hold, no line of the 37 Hz comb named, and
    // short; its envelope's strongest line is the comb's 37 Hz, matched to nothing.
    let output = |command: &str| {
        &outputs
            .iter()
            .find(|(line, _)| line.starts_with(command))
            .unwrap_or_else(|| panic!("the README runs `{command}`"))
            .1
    };
    let own = output("hdvib analyze out/readme/own.csv");
    assert!(own.lines().count() < 40, "{own}");
    assert!(own.contains("; 1 peaks matched,"), "{own}");
    assert!(own.contains("odd(1): "), "{own}");
    for cluster in ["100.1", "199.9"] {
        assert!(
            own.lines()
                .any(|l| l.trim_start().starts_with(cluster) && l.contains("C0 ")),
            "no cluster at {cluster} Hz: {own}"
        );
    }
    let envelope = output("hdvib envelope out/readme/own.csv");
    let top: Vec<&str> = envelope
        .lines()
        .nth(2)
        .unwrap()
        .split_whitespace()
        .collect();
    assert_eq!(top[0], "-", "{envelope}");
    assert!(
        (top[1].parse::<f64>().unwrap() - 37.0).abs() < 0.05,
        "{envelope}"
    );
}

#[test]
fn the_tour_runs_as_written() {
    let tour = root().join("docs/tour.md");
    let lines = commands(&tour);
    assert!(lines.len() >= 10, "the tour lost its lines: {lines:?}");
    let (tmp, _) = run(&tour);
    // What the tour says it writes is there.
    assert_files(
        tmp.path(),
        &[
            "out/tour/exp2/response.npy",
            "out/tour/y/response.csv",
            "out/tour/y/yf.acc.wav",
            "out/tour/sensor/sensor.acc.wav",
            "out/tour/wav.json",
            "out/tour/report/index.html",
        ],
    );
    let analysis: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("out/tour/wav.json")).unwrap(),
    )
    .unwrap();
    // The speed estimated from the WAV alone is the run's 3000 rpm (fn = 50 Hz).
    assert!((analysis["fn"].as_f64().unwrap() - 50.0).abs() < 1e-6);
}

#[test]
fn every_other_guide_page_runs_as_written() {
    for file in files() {
        if file.ends_with("README.md") || file.ends_with("docs/tour.md") {
            continue;
        }
        run(&file);
    }
}
