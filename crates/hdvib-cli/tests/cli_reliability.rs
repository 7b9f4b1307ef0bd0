//! The reproducers of the reliability issue (#13), each a regression test: every one ends in a
//! one-line error that says what is wrong and what would be valid, with exit code 1 (never a
//! panic's 101, an abort's 134 or a hang), and leaves no output or staging directory behind.
//! Interrupts and `--force` have their own tests in `cli.rs`; the report's wording in
//! `cli_reproduce.rs`.

mod common;

use std::path::Path;
use std::process::{Command, Output, Stdio};

use common::{assert_one_line_error, hdvib};

/// Runs hdvib in `dir` with `args`, with a hang guard.
fn run_in(dir: &Path, args: &[&str]) -> Output {
    let child = Command::new(env!("CARGO_BIN_EXE_hdvib"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    common::wait_or_kill(child, &format!("hdvib {args:?}"))
}

/// One reproducer: its arguments and what the error must say.
struct Case {
    args: &'static [&'static str],
    says: &'static [&'static str],
}

const fn case(args: &'static [&'static str], says: &'static [&'static str]) -> Case {
    Case { args, says }
}

/// The rows 1-5, 11 and 12 (the commands that need a signal file read `run`, a short
/// simulation written first).
const CASES: &[Case] = &[
    // 1: capacity overflow.
    case(
        &[
            "simulate",
            "--set",
            "simulation.duration=1e12",
            "--out",
            "o",
        ],
        &["about 1.02e17 integration steps", "--max-steps"],
    ),
    case(
        &[
            "simulate",
            "--set",
            "simulation.sample_rate=1e308",
            "--out",
            "o",
        ],
        &["more than 1e308 integration steps", "at 1e308 Hz"],
    ),
    // 2: allocation aborts.
    case(
        &[
            "simulate",
            "--set",
            "simulation.periods=1000000000",
            "--out",
            "o",
        ],
        &["about 2.07e14 integration steps", "limit of 1e10"],
    ),
    case(
        &[
            "simulate",
            "--set",
            "simulation.sample_rate=1e12",
            "--out",
            "o",
        ],
        &["integration steps", "at 1e12 Hz"],
    ),
    case(
        &[
            "simulate",
            "--set",
            "drive.circular_spline_teeth=4294967295",
            "--out",
            "o",
        ],
        &["--set: drive.circular_spline_teeth = 4294967295: must be at most 10000"],
    ),
    // 3: the eigenvalue hang.
    case(
        &[
            "simulate",
            "--set",
            "mesh.stiffness=1e308",
            "--set",
            "simulation.periods=1",
            "--out",
            "o",
        ],
        &["--set: mesh.stiffness = 1e308: must be at most 1e14 N/m"],
    ),
    case(
        &["modes", "--set", "mesh.stiffness=1e308"],
        &["mesh.stiffness = 1e308: must be at most 1e14 N/m"],
    ),
    // 4: memory without bound.
    case(
        &[
            "features",
            "--rpm",
            "3000",
            "--teeth",
            "200,202",
            "--orders",
            "4294967295",
        ],
        &["would list about 8.59e10 lines", "limit of 1e6"],
    ),
    case(
        &[
            "features",
            "--rpm",
            "3000",
            "--teeth",
            "200,202",
            "--orders",
            "1000000",
            "--sidebands",
            "1000",
        ],
        &["would list about 3.00e9 lines"],
    ),
    case(
        &[
            "analyze",
            "run",
            "--teeth",
            "200,202",
            "--rpm",
            "3000",
            "--orders",
            "4294967295",
        ],
        &["--orders/--sidebands", "lines, more than the limit"],
    ),
    case(
        &[
            "analyze",
            "run",
            "--teeth",
            "200,202",
            "--rpm",
            "3000",
            "--sidebands",
            "4294967295",
        ],
        &["--orders/--sidebands", "lines, more than the limit"],
    ),
    // 5: accepted silently, running for minutes.
    case(
        &[
            "simulate",
            "--set",
            "simulation.eabm6_substeps=100000",
            "--out",
            "o",
        ],
        &["about 1.06e11 integration steps", "100000 steps per sample"],
    ),
    case(
        &["simulate", "--set", "simulation.settle=1e9", "--out", "o"],
        &["about 1.02e14 integration steps"],
    ),
    case(
        &["simulate", "--set", "rollers.count=1000000", "--out", "o"],
        &["--set: rollers.count = 1000000: must be at most 1000"],
    ),
    // 11: ignored or implausible values accepted.
    case(
        &["simulate", "--set", "rollers.x.mean=9e7", "--out", "o"],
        &["--set: key `rollers.x.mean`: is ignored: rollers.source = \"model\""],
    ),
    case(
        &["simulate", "--set", "simulation.threads=5", "--out", "o"],
        &["--set: simulation.threads = 5: must be 0", "or 2"],
    ),
    case(
        &[
            "simulate",
            "--set",
            "operation.load_torque=1e30",
            "--out",
            "o",
        ],
        &["--set: operation.load_torque = 1e30: must be at most 1e7 N·m"],
    ),
    // 12: wording.
    case(
        &["features", "--rpm", "1e308", "--teeth", "200,202"],
        &["--rpm 1e308: must be a positive number", "at most 1e6"],
    ),
    case(
        &["simulate", "--set", "mesh.stiffness=1e300", "--out", "o"],
        &["mesh.stiffness = 1e300: must be at most 1e14"],
    ),
    case(
        &["simulate", "--set", "rollers.orders=100000", "--out", "o"],
        &["--set: rollers.orders = 100000: must be at most 1000"],
    ),
    case(
        &["analyze", "run", "--teeth", "200,202", "--rpm", "1e-12"],
        &[
            "not even the orders of fn = 1.67e-14 Hz",
            "1.76e11 s every line (fc = 1.65e-16 Hz apart)",
        ],
    ),
    case(
        &["spectrum", "run", "--welch", "0", "--out", "o"],
        &["--welch 0: a segment needs at least 1 sample"],
    ),
];

#[test]
fn every_reproducer_ends_in_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let short = run_in(
        dir,
        &[
            "simulate",
            "-q",
            "--set",
            "simulation.periods=2",
            "--set",
            "simulation.settle=0.1",
            "--channels",
            "yf.acc",
            "--out",
            "run",
        ],
    );
    assert!(short.status.success(), "{}", common::stderr(&short));
    for c in CASES {
        let o = run_in(dir, c.args);
        assert_eq!(
            o.status.code(),
            Some(1),
            "{:?}: {}",
            c.args,
            common::stderr(&o)
        );
        for needle in c.says {
            assert_one_line_error(&o, needle);
        }
    }
    // Nothing written but the signal run: no output, no staging directory.
    let mut left: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into())
        .collect();
    left.sort();
    assert_eq!(left, ["run"]);
}

/// Row 7: an .npy whose header has a stray `(` is a one-line error, not the parser's diagram.
#[test]
fn a_broken_npy_header_is_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("x.npy");
    hdvib_io::write::write_npy(&path, &[1.0, 2.0, 3.0, 4.0], 1).unwrap();
    let mut bytes = std::fs::read(&path).unwrap();
    let at = bytes.iter().position(|&b| b == b'(').unwrap();
    bytes.insert(at, b'(');
    bytes.remove(bytes.len() - 1);
    std::fs::write(&path, &bytes).unwrap();
    let out = tmp.path().join("never");
    let o = hdvib(&[
        "spectrum",
        path.to_str().unwrap(),
        "--fs",
        "1000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "x.npy");
    assert!(!out.exists());
}

/// Rows 9 and 10: a `--fs` against a CSV's time column is an error; a CSV without a header is
/// read by column index, its first row kept as a sample.
#[test]
fn csv_rate_conflicts_and_headerless_files() {
    let tmp = tempfile::tempdir().unwrap();
    let timed = tmp.path().join("timed.csv");
    let mut text = String::from("time,value\n");
    for i in 0..64 {
        text.push_str(&format!("{},{}\n", i as f64 / 512.0, (i as f64).sin()));
    }
    std::fs::write(&timed, &text).unwrap();
    let never = tmp.path().join("never");
    let o = hdvib(&[
        "spectrum",
        timed.to_str().unwrap(),
        "--fs",
        "1000",
        "--out",
        never.to_str().unwrap(),
    ]);
    assert_one_line_error(&o, "--fs 1000 disagrees with the time column's 512 Hz");

    let bare = tmp.path().join("bare.csv");
    let samples: Vec<String> = (0..64)
        .map(|i| format!("{}", (i as f64 * 0.3).cos()))
        .collect();
    std::fs::write(&bare, samples.join("\n")).unwrap();
    let out = tmp.path().join("s");
    let o = hdvib(&[
        "spectrum",
        bare.to_str().unwrap(),
        "--fs",
        "51200",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let m = common::read_json(&out.join("run.json"));
    assert_eq!(m["samples"], 64, "{m}");
    assert_eq!(m["channel"], "column 0", "{m}");
}

/// `--config /dev/zero`, a FIFO as `--config` and a sweep spec of `/dev/zero` are refused at
/// once (they were read without bound, or blocked forever), one line, exit code 1.
#[cfg(unix)]
#[test]
fn a_device_or_fifo_as_a_text_input_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let out = out.to_str().unwrap();
    let o = run_in(
        tmp.path(),
        &["simulate", "--config", "/dev/zero", "--out", out],
    );
    assert_one_line_error(
        &o,
        "cannot read config file /dev/zero: a device, not a regular file",
    );
    let fifo = tmp.path().join("pipe.toml");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        let f = fifo.to_str().unwrap();
        let o = run_in(tmp.path(), &["simulate", "--config", f, "--out", out]);
        assert_one_line_error(&o, "a FIFO (named pipe), not a regular file");
    }
    let o = run_in(tmp.path(), &["sweep", "/dev/zero", "--out", out]);
    assert_one_line_error(&o, "a device, not a regular file");
    assert!(!Path::new(out).exists());
}
