//! What `--force`, `--out` and `hdvib sweep` may delete: only the files an hdvib manifest lists
//! as its own, never an input of the command, never a staging-like directory without hdvib's
//! marker; a sweep directory takes one sweep at a time, and `--resume` re-runs a case whose
//! files were cut short (issue 29, items 6-9).

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::*;

const SHORT: [&str; 4] = [
    "--set",
    "simulation.duration=0.05",
    "--set",
    "simulation.settle=0.01",
];

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn force_keeps_a_directory_whose_run_json_does_not_list_its_files() {
    let tmp = tempfile::tempdir().unwrap();
    // The issue's reproducer: a run.json with hdvib_version only, the user's files beside it.
    let p = tmp.path().join("p");
    std::fs::create_dir_all(p.join("sub")).unwrap();
    std::fs::write(p.join("run.json"), r#"{"hdvib_version":"x"}"#).unwrap();
    std::fs::write(p.join("notes.txt"), "keep").unwrap();
    std::fs::write(p.join("sub/data.csv"), "keep").unwrap();
    let run = tmp.path().join("run");
    let mut sim = vec!["simulate", "-q", "--out", s(&run)];
    sim.extend(SHORT);
    assert!(hdvib(&sim).status.success());
    let commands: Vec<Vec<&str>> = vec![
        vec!["theory", "-q"],
        [&["simulate", "-q"][..], &SHORT].concat(),
        vec!["spectrum", s(&run)],
        vec!["stiffness"],
    ];
    for c in &commands {
        let mut args = c.clone();
        args.extend(["--out", s(&p), "--force"]);
        let o = hdvib(&args);
        assert_one_line_error(&o, "notes.txt cannot be shown to be hdvib's");
        assert!(stderr(&o).contains("lists no files"), "{}", stderr(&o));
        assert_eq!(
            std::fs::read_to_string(p.join("notes.txt")).unwrap(),
            "keep"
        );
        assert_eq!(
            std::fs::read_to_string(p.join("sub/data.csv")).unwrap(),
            "keep"
        );
    }
    // With the notes gone, sub/ is named next.
    std::fs::remove_file(p.join("notes.txt")).unwrap();
    let o = hdvib(&["theory", "-q", "--out", s(&p), "--force"]);
    assert_one_line_error(&o, "sub cannot be shown to be hdvib's");
    // An hdvib output with a file of the user's added: refused, naming it; without: replaced.
    let t = tmp.path().join("t");
    assert!(hdvib(&["theory", "-q", "--out", s(&t)]).status.success());
    std::fs::create_dir(t.join("mine")).unwrap();
    std::fs::write(t.join("mine/a.txt"), "keep").unwrap();
    let o = hdvib(&["theory", "-q", "--out", s(&t), "--force"]);
    assert_one_line_error(&o, "mine is not among the files its run.json lists");
    assert!(t.join("mine/a.txt").exists());
    std::fs::remove_dir_all(t.join("mine")).unwrap();
    assert!(hdvib(&["theory", "-q", "--out", s(&t), "--force"])
        .status
        .success());
    // A run.json alone (nothing else to lose) may be replaced.
    std::fs::remove_dir_all(p.join("sub")).unwrap();
    assert!(hdvib(&["theory", "-q", "--out", s(&p), "--force"])
        .status
        .success());
}

#[test]
fn an_out_that_is_or_holds_an_input_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let r = tmp.path().join("r");
    let mut sim = vec!["simulate", "-q", "--out", s(&r)];
    sim.extend([
        "--set",
        "simulation.duration=0.3",
        "--set",
        "simulation.settle=0.01",
    ]);
    assert!(hdvib(&sim).status.success());
    let data = std::fs::read(r.join("response.npy")).unwrap();
    let npy = r.join("response.npy");
    let inside = r.join("sub");
    let commands: Vec<Vec<&str>> = vec![
        vec!["spectrum", s(&r)],
        vec!["spectrum", s(&npy), "--channel", "1", "--fs", "1000"],
        vec!["analyze", s(&r), "--teeth", "200,202", "--rpm", "3000"],
        vec!["envelope", s(&r), "--band", "1000:3000"],
        vec!["orders", s(&r), "--rpm", "3000"],
        vec!["spectrogram", s(&r)],
    ];
    let dotted = format!("{}/.", s(&r));
    for c in &commands {
        for out in [s(&r), dotted.as_str()] {
            let mut args = c.clone();
            args.extend(["--out", out, "--force"]);
            assert_one_line_error(&hdvib(&args), "is, or contains, the input");
            assert_eq!(std::fs::read(&npy).unwrap(), data, "{args:?}");
        }
    }
    // The same with the input given through a path inside another directory of the output.
    std::fs::create_dir(&inside).unwrap();
    let o = hdvib(&["spectrum", s(&r), "--out", s(tmp.path()), "--force"]);
    assert!(!o.status.success());
    assert_eq!(std::fs::read(&npy).unwrap(), data);
    // --config read from the output directory is an input too.
    let t = tmp.path().join("t");
    assert!(hdvib(&["theory", "-q", "--out", s(&t)]).status.success());
    let cfg = t.join("drive.toml");
    std::fs::write(&cfg, "[operation]\ninput_speed_rpm = 2000.0\n").unwrap();
    let o = hdvib(&[
        "theory",
        "-q",
        "--config",
        s(&cfg),
        "--out",
        s(&t),
        "--force",
    ]);
    assert_one_line_error(&o, "is, or contains, the input");
    assert!(cfg.exists());
}

#[test]
fn sweep_force_keeps_the_users_files() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("spec.toml");
    std::fs::write(&spec, sweep_spec("0.1")).unwrap();
    let out = tmp.path().join("s");
    assert!(hdvib(&["sweep", s(&spec), "-q", "--out", s(&out)])
        .status
        .success());
    for mine in ["notes.txt", "cases/0001/mine.csv"] {
        std::fs::write(out.join(mine), "keep").unwrap();
        let o = hdvib(&["sweep", s(&spec), "-q", "--out", s(&out), "--force"]);
        assert_one_line_error(&o, &format!("{mine} is not part of the sweep"));
        assert_eq!(std::fs::read_to_string(out.join(mine)).unwrap(), "keep");
        std::fs::remove_file(out.join(mine)).unwrap();
    }
    // The spec inside the directory: an input.
    let inner = out.join("spec.toml");
    std::fs::copy(&spec, &inner).unwrap();
    let o = hdvib(&["sweep", s(&inner), "-q", "--out", s(&out), "--force"]);
    assert_one_line_error(&o, "is, or contains, the input");
    assert!(inner.exists());
    std::fs::remove_file(&inner).unwrap();
    assert!(
        hdvib(&["sweep", s(&spec), "-q", "--out", s(&out), "--force"])
            .status
            .success()
    );
}

#[cfg(unix)]
#[test]
fn a_second_sweep_into_the_same_directory_is_refused_and_resume_checks_each_case() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("spec.toml");
    std::fs::write(&spec, sweep_spec("2.0")).unwrap();
    let out = tmp.path().join("s");
    let first = Command::new(env!("CARGO_BIN_EXE_hdvib"))
        .args(["sweep", s(&spec), "-q", "--jobs", "1", "--out", s(&out)])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !out.join("sweep.json").exists() {
        assert!(start.elapsed() < Duration::from_secs(60), "no sweep.json");
        std::thread::sleep(Duration::from_millis(5));
    }
    for extra in [&["--resume"][..], &["--force"], &[]] {
        let mut args = vec!["sweep", s(&spec), "-q", "--out", s(&out)];
        args.extend(extra);
        let o = hdvib(&args);
        assert_one_line_error(&o, "another hdvib sweep");
        assert!(
            stderr(&o).contains(&format!("process {}", first.id())),
            "{}",
            stderr(&o)
        );
    }
    let o = wait_or_kill(first, "the first sweep");
    assert!(o.status.success(), "{}", stderr(&o));
    // Its lock released, the directory takes the next sweep: a resume with a case cut short
    // runs that case again, says so, and ends with the same data.
    let npy = out.join("cases/0002/response.npy");
    let whole = std::fs::read(&npy).unwrap();
    let f = std::fs::OpenOptions::new().write(true).open(&npy).unwrap();
    f.set_len(100).unwrap();
    drop(f);
    let o = hdvib(&["sweep", s(&spec), "-q", "--resume", "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("case 0002: response.npy is 100 bytes") && e.contains("running it again"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
    assert_eq!(std::fs::read(&npy).unwrap(), whole);
    // Nothing to redo now.
    let o = hdvib(&["sweep", s(&spec), "-q", "--resume", "--out", s(&out)]);
    assert!(
        o.status.success() && stderr(&o).is_empty(),
        "{}",
        stderr(&o)
    );
}
