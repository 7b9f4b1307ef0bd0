//! `operation.speed = { table_file = "..." }` read into an inline table.

use hdvib::parameters::Speed;
use hdvib::Preset;
use hdvib_io::read::resolve_speed_file;

fn config_with_file(text: &str, name: &str) -> (hdvib::Config, std::path::PathBuf) {
    let path = std::env::temp_dir().join(format!("hdvib-speed-{}-{name}.csv", std::process::id()));
    std::fs::write(&path, text).unwrap();
    let mut c = Preset::Exp1.config();
    c.operation.speed = Speed::TableFile(path.display().to_string());
    (c, path)
}

#[test]
fn a_csv_file_becomes_the_inline_table() {
    let (mut c, path) = config_with_file("# run-up\ntime_s,rpm\n0,600\n\n5.0, 3000\n", "ok");
    resolve_speed_file(&mut c).unwrap();
    assert_eq!(
        c.operation.speed,
        Speed::Table(vec![[0.0, 600.0], [5.0, 3000.0]])
    );
    // Other speeds are left alone.
    let mut d = Preset::Exp1.config();
    resolve_speed_file(&mut d).unwrap();
    assert_eq!(d.operation.speed, Speed::Constant);
    // The library refuses a file it has not been given read.
    let mut e = Preset::Exp1.config();
    e.operation.speed = Speed::TableFile(path.display().to_string());
    let err = hdvib::Model::new(&e).unwrap_err().to_string();
    assert!(err.contains("the file has not been read"), "{err}");
    std::fs::remove_file(path).unwrap();
}

#[test]
fn bad_files_name_the_file_and_line() {
    let (mut c, path) = config_with_file("0,600\n1,abc\n", "bad");
    let e = resolve_speed_file(&mut c).unwrap_err().to_string();
    assert!(
        e.ends_with(":2: expected two numbers time_s,rpm, found \"1,abc\""),
        "{e}"
    );
    std::fs::remove_file(&path).unwrap();
    let (mut c, path) = config_with_file("1,600\n2,900\n", "late");
    let e = resolve_speed_file(&mut c).unwrap_err().to_string();
    assert!(e.contains("must start at time 0"), "{e}");
    std::fs::remove_file(path).unwrap();
    let mut c = Preset::Exp1.config();
    c.operation.speed = Speed::TableFile("/nonexistent/p.csv".into());
    let e = resolve_speed_file(&mut c).unwrap_err().to_string();
    assert!(
        e.starts_with("operation.speed: cannot read table_file /nonexistent/p.csv"),
        "{e}"
    );
}

/// A `table_file` that is a device, a FIFO or larger than 64 MiB is refused before it is read.
#[cfg(unix)]
#[test]
fn a_device_fifo_or_huge_table_file_is_refused() {
    let mut c = Preset::Exp1.config();
    c.operation.speed = Speed::TableFile("/dev/zero".into());
    let e = resolve_speed_file(&mut c).unwrap_err().to_string();
    assert!(
        e.contains("table_file /dev/zero: a device, not a regular file"),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.csv");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(hdvib_io::text::TABLE_TEXT_LIMIT + 1).unwrap();
    c.operation.speed = Speed::TableFile(big.display().to_string());
    let e = resolve_speed_file(&mut c).unwrap_err().to_string();
    assert!(e.contains("more than the 64 MiB"), "{e}");
    let fifo = dir.path().join("pipe.csv");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        c.operation.speed = Speed::TableFile(fifo.display().to_string());
        let e = resolve_speed_file(&mut c).unwrap_err().to_string();
        assert!(e.contains("a FIFO (named pipe), not a regular file"), "{e}");
    }
}
