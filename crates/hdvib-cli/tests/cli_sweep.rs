//! `hdvib sweep`: a sweep killed and resumed equals an uninterrupted one, shards merge into the
//! whole, a signal keeps the finished cases, and bad input is one line.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::*;

fn write_spec(dir: &Path) -> String {
    let path = dir.join("spec.toml");
    // Each case a few tenths of a second of work.
    std::fs::write(&path, sweep_spec("4.0")).unwrap();
    path.display().to_string()
}

/// cases.csv without its wall_s column.
fn index(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("cases.csv")).unwrap();
    let wall = text
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|h| h == "wall_s")
        .unwrap();
    text.lines()
        .map(|l| {
            let mut cells: Vec<&str> = l.split(',').collect();
            cells.remove(wall);
            cells.join(",")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn case_files_equal(a: &Path, b: &Path) {
    for case in ["0000", "0001", "0002", "0003", "0004", "0005"] {
        let read =
            |d: &Path| std::fs::read(d.join("cases").join(case).join("response.npy")).unwrap();
        assert!(read(a) == read(b), "case {case} differs");
    }
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

#[cfg(unix)]
/// Starts `hdvib sweep SPEC --out OUT --jobs 1` and returns once case `case` has finished.
fn start_sweep(spec: &str, out: &Path, case: &str) -> Child {
    let child = Command::new(env!("CARGO_BIN_EXE_hdvib"))
        .args(["sweep", spec, "-q", "--jobs", "1", "--out"])
        .arg(out)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !out.join("cases").join(case).join("case.json").exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no case finished"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child
}

#[cfg(unix)]
#[test]
fn a_killed_sweep_resumed_equals_an_uninterrupted_one_and_shards_merge_into_it() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path());
    let whole = tmp.path().join("whole");
    let o = hdvib(&[
        "sweep",
        &spec,
        "--out",
        whole.to_str().unwrap(),
        "--jobs",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        o.stdout.is_empty() && stderr(&o).is_empty(),
        "success prints nothing"
    );
    // The lock file stays (unlocked): removing it would let two sweeps lock two files.
    assert_eq!(
        entries(&whole),
        [
            ".hdvib-sweep.lock",
            "cases",
            "cases.csv",
            "run.json",
            "sweep.json"
        ]
    );
    assert_eq!(entries(&whole.join("cases")).len(), 6);
    let manifest = read_json(&whole.join("cases/0004/run.json"));
    assert_eq!(manifest["command"], "simulate");

    // Killed (SIGKILL: no clean-up at all) once a case is done, then resumed.
    let part = tmp.path().join("part");
    let child = start_sweep(&spec, &part, "0001");
    kill(child.id(), "KILL");
    let o = child.wait_with_output().unwrap();
    assert!(!o.status.success());
    let done = entries(&part.join("cases"))
        .iter()
        .filter(|n| !n.starts_with('.'))
        .count();
    assert!(
        done < 6,
        "the sweep was killed before its end ({done} cases)"
    );
    let o = hdvib(&["sweep", &spec, "--out", part.to_str().unwrap()]);
    assert_one_line_error(&o, "pass --resume to finish it");
    let o = hdvib(&["sweep", &spec, "--out", part.to_str().unwrap(), "--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(index(&part), index(&whole));
    case_files_equal(&part, &whole);
    // What the killed case left (its staging directory and lock) was removed.
    assert_eq!(
        entries(&part.join("cases")).len(),
        6,
        "{:?}",
        entries(&part.join("cases"))
    );

    // Shards in their own directories, merged.
    let (s1, s2, all) = (
        tmp.path().join("s1"),
        tmp.path().join("s2"),
        tmp.path().join("all"),
    );
    for (dir, shard) in [(&s1, "1/2"), (&s2, "2/2")] {
        let o = hdvib(&[
            "sweep",
            &spec,
            "--shard",
            shard,
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(entries(&dir.join("cases")).len(), 3);
    }
    let o = hdvib(&[
        "sweep",
        "merge",
        s1.to_str().unwrap(),
        s2.to_str().unwrap(),
        "--out",
        all.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(index(&all), index(&whole));
    let def = read_json(&all.join("sweep.json"));
    assert_eq!(def["cases"][3]["dir"], "../s2/cases/0003");
    let o = hdvib(&[
        "sweep",
        "merge",
        s1.to_str().unwrap(),
        "--out",
        tmp.path().join("half").to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(
        stderr(&o).contains("3 of 6 cases are in none of the directories"),
        "{}",
        stderr(&o)
    );
}

#[cfg(unix)]
#[test]
fn an_interrupt_keeps_the_finished_cases_and_says_how_to_resume() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path());
    let out = tmp.path().join("out");
    let child = start_sweep(&spec, &out, "0000");
    kill(child.id(), "INT");
    let o = wait_or_kill(child, "a sweep after SIGINT");
    assert_eq!(o.status.code(), Some(130));
    assert_one_line_error(&o, "the finished cases are kept");
    // Only whole cases, no staging directory; the index lists the rest as pending.
    let cases = entries(&out.join("cases"));
    assert!(cases.iter().all(|n| !n.starts_with('.')), "{cases:?}");
    let csv = std::fs::read_to_string(out.join("cases.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7);
    assert!(csv.contains(",pending,"), "{csv}");
    assert_eq!(read_json(&out.join("run.json"))["status"], "unfinished");
}

#[test]
fn bad_input_is_one_line_naming_what_is_wrong() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path());
    let out = tmp.path().join("o");
    let out = out.to_str().unwrap();
    let bad = tmp.path().join("bad.toml");
    for (text, needle) in [
        (
            "[grid]\n\"mesh.stifness\" = [1.0]\n",
            "grid.\"mesh.stifness\": ",
        ),
        (
            "[zip]\na = [1]\nb = [1, 2]\n",
            "zipped lists must be of one length",
        ),
        (
            "[random]\nn = 3\n\"mesh.stiffness\" = {uniform = [3, 1]}\n",
            "needs low < high",
        ),
        ("preset = 3\n", "preset: must be a preset name"),
    ] {
        std::fs::write(&bad, text).unwrap();
        let o = hdvib(&["sweep", bad.to_str().unwrap(), "--out", out]);
        assert_one_line_error(&o, needle);
        assert!(
            o.stderr
                .starts_with(format!("error: {}", bad.display()).as_bytes()),
            "{}",
            stderr(&o)
        );
    }
    assert!(!Path::new(out).exists(), "nothing written for a bad spec");
    assert_one_line_error(
        &hdvib(&["sweep", "missing.toml", "--out", out]),
        "cannot read sweep spec missing.toml",
    );
    assert_one_line_error(
        &hdvib(&["sweep", &spec, "--out", out, "--shard", "3/2"]),
        "--shard \"3/2\": expected K/N",
    );
    let o = hdvib(&["sweep", &spec]);
    assert!(
        !o.status.success() && stderr(&o).contains("--out"),
        "{}",
        stderr(&o)
    );
    let o = hdvib(&["sweep", "merge", "--out", out]);
    assert!(
        !o.status.success() && stderr(&o).contains("DIR"),
        "{}",
        stderr(&o)
    );
    assert_one_line_error(
        &hdvib(&["sweep", "merge", tmp.path().to_str().unwrap(), "--out", out]),
        "sweep.json",
    );
    // A directory of the user's is never replaced.
    let mine = tmp.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "keep").unwrap();
    let o = hdvib(&["sweep", &spec, "--out", mine.to_str().unwrap(), "--force"]);
    assert_one_line_error(&o, "not a sweep written by hdvib");
    assert!(mine.join("notes.txt").exists());
}
