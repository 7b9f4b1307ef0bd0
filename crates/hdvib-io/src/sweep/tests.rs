use std::path::Path;

use hdvib::simulate::no_progress;

use super::merge::merge;
use super::*;
use crate::read::read_signal;

/// Short cases: 0.1 s records after 0.05 s of settling.
const SPEC: &str = r#"
preset = "exp1"
channels = ["yf.acc", "xf.acc", "yf.disp"]
[set]
"simulation.duration" = 0.1
"simulation.settle" = 0.05
[grid]
"operation.input_speed_rpm" = [2000.0, 3000.0]
[zip]
"mesh.stiffness" = [2.5e5, -1.0, 3.5e5]
"#;

fn sweep_of(text: &str) -> Sweep {
    parse_spec("spec.toml", text, Path::new(".")).unwrap()
}

fn never() -> bool {
    false
}

fn run_all(sweep: &Sweep, dir: &Path, options: &SweepOptions) -> Outcome {
    run(sweep, SPEC, dir, options, &|_, _, _| {}, &never).unwrap()
}

/// cases.csv without its wall_s column.
fn index_without_wall(dir: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(dir.join("cases.csv")).unwrap();
    let header = r.headers().unwrap().clone();
    let wall = header.iter().position(|h| h == "wall_s").unwrap();
    let mut rows = vec![header
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != wall)
        .map(|(_, s)| s.to_string())
        .collect::<Vec<_>>()];
    for rec in r.records() {
        let rec = rec.unwrap();
        rows.push(
            rec.iter()
                .enumerate()
                .filter(|(i, _)| *i != wall)
                .map(|(_, s)| s.to_string())
                .collect(),
        );
    }
    rows
}

fn data(dir: &Path, case: &str) -> Vec<u8> {
    std::fs::read(dir.join("cases").join(case).join("response.npy")).unwrap()
}

#[test]
fn a_sweep_writes_each_case_as_simulate_would_and_records_failures() {
    let sweep = sweep_of(SPEC);
    assert_eq!(sweep.cases.len(), 6);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let outcome = run_all(
        &sweep,
        &dir,
        &SweepOptions {
            jobs: 2,
            ..Default::default()
        },
    );
    assert_eq!(
        (outcome.count(Status::Ok), outcome.count(Status::Error)),
        (4, 2)
    );
    assert_eq!(outcome.ran, 6);
    // The failing case: its error, one line, naming the key.
    let failed = &outcome.rows[1];
    assert_eq!(failed.status, Status::Error);
    assert!(
        failed.error.contains("mesh.stiffness = -1"),
        "{}",
        failed.error
    );
    assert!(!dir.join("cases/0001/response.npy").exists());
    // A case directory is what the library writes for that config, to the bit, and the summary
    // is the RMS of the data written.
    for row in outcome.rows.iter().filter(|r| r.status == Status::Ok) {
        let case = &sweep.cases[row.index];
        let config = sweep.case_config(case).unwrap();
        let model = Model::new(&config).unwrap();
        let options = SimOptions::from(&config.simulation);
        let response = model
            .simulate(&options, &sweep.channels, &mut no_progress)
            .unwrap();
        let rows: Vec<f64> = (0..response.samples())
            .flat_map(|k| response.row(k))
            .collect();
        let oracle = tmp.path().join(format!("oracle-{}.npy", case.name));
        crate::write::write_npy(&oracle, &rows, sweep.channels.len()).unwrap();
        assert_eq!(std::fs::read(&oracle).unwrap(), data(&dir, &case.name));
        let yf = read_signal(&dir.join("cases").join(&case.name), Some("yf.acc"), None).unwrap();
        let rms = (yf.samples.iter().map(|x| x * x).sum::<f64>() / yf.samples.len() as f64).sqrt();
        assert!(
            (row.summary[0] - rms).abs() <= 1e-12 * rms,
            "{} {rms}",
            row.summary[0]
        );
        let manifest: Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("cases").join(&case.name).join("run.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(manifest["command"], "simulate");
        assert_eq!(manifest["overrides"], json!(sweep.overrides(case)));
    }
    // The index: a header, one row per case.
    let index = index_without_wall(&dir);
    assert_eq!(
        index[0][..5],
        [
            "case",
            "operation.input_speed_rpm",
            "mesh.stiffness",
            "status",
            "error"
        ]
    );
    assert_eq!(index[0][5..8], ["yf.acc.rms", "xf.acc.rms", "yf.acc.C0_n2"]);
    assert_eq!(index.len(), 7);
    assert_eq!(index[2][..4], ["0001", "2000", "-1", "error"]);
    assert_eq!(index[6][..4], ["0005", "3000", "350000", "ok"]);
    let run_json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(run_json["ok"], 4);
    assert_eq!(run_json["status"], "finished");
    // Parallel or not, the same cases.
    let one = tmp.path().join("one");
    run_all(
        &sweep,
        &one,
        &SweepOptions {
            jobs: 1,
            ..Default::default()
        },
    );
    assert_eq!(index_without_wall(&one), index);
    for c in ["0000", "0005"] {
        assert_eq!(data(&one, c), data(&dir, c));
    }
}

#[test]
fn an_interrupted_sweep_resumed_equals_an_uninterrupted_one_and_shards_merge_into_it() {
    let sweep = sweep_of(SPEC);
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    run_all(
        &sweep,
        &whole,
        &SweepOptions {
            jobs: 1,
            ..Default::default()
        },
    );

    // Stop after two cases have finished.
    let part = tmp.path().join("part");
    let finished = std::sync::atomic::AtomicUsize::new(0);
    let on_case = |_: &Row, _: usize, _: usize| {
        finished.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    };
    let stop = || finished.load(std::sync::atomic::Ordering::SeqCst) >= 2;
    let options = SweepOptions {
        jobs: 1,
        ..Default::default()
    };
    let outcome = run(&sweep, SPEC, &part, &options, &on_case, &stop).unwrap();
    assert_eq!(outcome.count(Status::Pending), 4);
    let index = index_without_wall(&part);
    assert_eq!(index[3][3], "pending");
    // Nothing of a stopped case is left, only whole case directories.
    let names: Vec<String> = std::fs::read_dir(part.join("cases"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    // Without --resume, the directory is refused; with it, the rest runs.
    let e = prepare(&sweep, SPEC, &part, Shard::ALL, false, false).unwrap_err();
    assert!(e.to_string().contains("pass --resume"), "{e}");
    let resumed = run_all(
        &sweep,
        &part,
        &SweepOptions {
            jobs: 2,
            resume: true,
            ..options
        },
    );
    // Case 0000 is kept; 0001 failed, and a failed case is run again.
    assert_eq!(resumed.ran, 5);
    assert_eq!(index_without_wall(&part), index_without_wall(&whole));
    for c in ["0000", "0002", "0005"] {
        assert_eq!(data(&part, c), data(&whole, c));
    }

    // Two shards, merged.
    let (s1, s2, merged) = (
        tmp.path().join("s1"),
        tmp.path().join("s2"),
        tmp.path().join("m"),
    );
    for (dir, k) in [(&s1, 1), (&s2, 2)] {
        let shard = Shard { index: k, count: 2 };
        let o = run_all(
            &sweep,
            dir,
            &SweepOptions {
                jobs: 1,
                shard,
                ..Default::default()
            },
        );
        assert_eq!(o.rows.len(), 3);
        assert!(o.rows.iter().all(|r| r.index % 2 == k - 1));
    }
    // Resuming a shard's directory as another shard is refused.
    let e = prepare(&sweep, SPEC, &s1, Shard { index: 2, count: 2 }, true, false).unwrap_err();
    assert!(e.to_string().contains("holds shard 1/2"), "{e}");
    let m = merge(&[s1.clone(), s2.clone()], &merged).unwrap();
    assert!(m.dirs.iter().all(Option::is_some));
    assert_eq!(index_without_wall(&merged), index_without_wall(&whole));
    let def: Value =
        serde_json::from_str(&std::fs::read_to_string(merged.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(def["cases"][1]["dir"], "../s2/cases/0001");
    // A shard merged twice, or a different sweep, is refused; one shard alone leaves pending.
    let e = merge(&[s1.clone(), s1.clone()], &tmp.path().join("m2")).unwrap_err();
    assert!(e.to_string().contains("is in both"), "{e}");
    let m = merge(std::slice::from_ref(&s1), &tmp.path().join("m3")).unwrap();
    assert_eq!(
        m.rows
            .iter()
            .filter(|r| r.status == Status::Pending)
            .count(),
        3
    );
    let other = sweep_of(&SPEC.replace("2000.0", "2500.0"));
    let d = tmp.path().join("other");
    run(
        &other,
        SPEC,
        &d,
        &SweepOptions {
            jobs: 1,
            shard: Shard { index: 1, count: 6 },
            ..Default::default()
        },
        &|_, _, _| {},
        &never,
    )
    .unwrap();
    let e = merge(&[s1.clone(), d.clone()], &tmp.path().join("m4")).unwrap_err();
    assert!(e.to_string().contains("hold different sweeps"), "{e}");
    // And resuming with a different spec is refused; --force replaces.
    let e = prepare(&other, SPEC, &part, Shard::ALL, true, false).unwrap_err();
    assert!(e.to_string().contains("holds a different sweep"), "{e}");
    prepare(&other, SPEC, &part, Shard::ALL, false, true).unwrap();
    assert!(!part.join("cases/0000").exists());
}

#[test]
fn directories_that_are_not_sweeps_are_never_replaced() {
    let sweep = sweep_of(SPEC);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("mine");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("notes.txt"), "keep").unwrap();
    for (resume, force) in [(false, false), (true, false), (false, true)] {
        let e = prepare(&sweep, SPEC, &dir, Shard::ALL, resume, force).unwrap_err();
        assert!(
            e.to_string().contains("not a sweep written by hdvib"),
            "{e}"
        );
    }
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "keep"
    );
    let file = tmp.path().join("file");
    std::fs::write(&file, "x").unwrap();
    assert!(prepare(&sweep, SPEC, &file, Shard::ALL, false, false).is_err());
    // Shards: K/N with 1 <= K <= N.
    for bad in ["0/2", "3/2", "1", "a/b", "1/0"] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
    assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
    // A spec's config file is read relative to the spec.
    std::fs::write(
        tmp.path().join("drive.toml"),
        "[operation]\ninput_speed_rpm = 1234.0\n",
    )
    .unwrap();
    let spec = tmp.path().join("spec.toml");
    std::fs::write(&spec, "config = \"drive.toml\"\n").unwrap();
    let (s, _) = load_spec(&spec).unwrap();
    assert_eq!(s.base_config().unwrap().operation.input_speed_rpm, 1234.0);
    std::fs::write(&spec, "config = \"missing.toml\"\n").unwrap();
    let e = load_spec(&spec).unwrap_err().to_string();
    assert!(e.contains("config = \"missing.toml\": cannot read"), "{e}");
}

#[test]
fn force_replaces_a_sweep_only_when_everything_in_it_is_the_sweeps() {
    let sweep = sweep_of(SPEC);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    run_all(&sweep, &dir, &SweepOptions::default());
    // The user's files in the sweep directory, in cases/, in a case directory: each is named,
    // and nothing is removed.
    for (mine, named) in [
        ("notes.txt", "notes.txt"),
        ("plots/a.png", "plots"),
        ("cases/extra/x", "cases/extra"),
        ("cases/0000/mine.csv", "cases/0000/mine.csv"),
    ] {
        let path = dir.join(mine);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, "keep").unwrap();
        let e = prepare(&sweep, SPEC, &dir, Shard::ALL, false, true)
            .unwrap_err()
            .to_string();
        assert!(e.contains(&dir.join(named).display().to_string()), "{e}");
        assert!(e.contains("not part of the sweep"), "{e}");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "keep");
        assert!(dir.join("cases/0001/case.json").exists());
        std::fs::remove_file(&path).unwrap();
        if named != mine {
            std::fs::remove_dir(dir.join(named)).unwrap();
        }
    }
    // Only the sweep's own files: replaced (the lock stays, held).
    prepare(&sweep, SPEC, &dir, Shard::ALL, false, true).unwrap();
    assert!(!dir.join("cases/0000").exists());
    assert!(dir.join(LOCK_FILE).exists() && dir.join("sweep.json").exists());
}

#[test]
fn a_second_sweep_into_a_locked_directory_is_refused() {
    let sweep = sweep_of(SPEC);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    let held = lock(&dir).unwrap().expect("a file system with locks");
    let pid = std::process::id().to_string();
    for (resume, force) in [(false, false), (true, false), (false, true)] {
        let e = prepare(&sweep, SPEC, &dir, Shard::ALL, resume, force)
            .unwrap_err()
            .to_string();
        assert!(e.contains("another hdvib sweep") && e.contains(&pid), "{e}");
    }
    let e = run(
        &sweep,
        SPEC,
        &dir,
        &SweepOptions::default(),
        &|_, _, _| {},
        &never,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("another hdvib sweep"), "{e}");
    assert!(!dir.join("sweep.json").exists());
    // Released (as when its process dies): the lock file left behind blocks nothing.
    drop(held);
    let outcome = run_all(&sweep, &dir, &SweepOptions::default());
    assert_eq!(outcome.ran, 6);
}

#[test]
fn resume_runs_again_a_finished_case_whose_files_were_cut_short() {
    let sweep = sweep_of(SPEC);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    let first = run_all(&sweep, &dir, &SweepOptions::default());
    assert_eq!(first.rows[0].status, Status::Ok);
    let failed = first.count(Status::Error);
    let whole = data(&dir, "0000");
    let record = read_json(&dir.join("cases/0000/case.json"));
    assert_eq!(
        record["file_sizes"]["response.npy"].as_u64(),
        Some(whole.len() as u64)
    );
    assert!(record["file_sizes"]["run.json"].as_u64().is_some());
    verify_case(&dir.join("cases/0000")).unwrap();
    // Cut short: not done, run again, and whole after.
    let f = std::fs::OpenOptions::new()
        .write(true)
        .open(dir.join("cases/0000/response.npy"))
        .unwrap();
    f.set_len(whole.len() as u64 / 2).unwrap();
    drop(f);
    let e = verify_case(&dir.join("cases/0000")).unwrap_err();
    assert!(
        e.contains("response.npy is") && e.contains("when the case finished"),
        "{e}"
    );
    let rows = prepare(&sweep, SPEC, &dir, Shard::ALL, true, false).unwrap();
    assert_eq!(rows[0].status, Status::Pending);
    assert_eq!(count(&rows, Status::Ok), 6 - failed - 1);
    let outcome = run_all(
        &sweep,
        &dir,
        &SweepOptions {
            resume: true,
            ..Default::default()
        },
    );
    // Case 0000 and the failed cases (mesh.stiffness = -1) again.
    assert_eq!(outcome.ran, 1 + failed);
    assert_eq!(data(&dir, "0000"), whole);
    // A case.json of an older hdvib (no sizes) cannot be checked: run again too.
    let k = (1..6)
        .find(|&k| first.rows[k].status == Status::Ok)
        .unwrap();
    let path = case_dir(&dir, &sweep, k).join("case.json");
    let mut record = read_json(&path);
    record.as_object_mut().unwrap().remove("file_sizes");
    std::fs::write(&path, record.to_string()).unwrap();
    let rows = prepare(&sweep, SPEC, &dir, Shard::ALL, true, false).unwrap();
    assert_eq!(rows[k].status, Status::Pending);
    assert_eq!(rows[0].status, Status::Ok);
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}
