//! CSV files with a header row (or none): one column by name or index, the sample rate given
//! or inferred from a uniformly spaced time column.

use std::io::BufReader;
use std::path::Path;

use super::{finish, open_nonempty, Signal};
use crate::Result;

/// Relative tolerance on the steps of a CSV time column.
const TIME_TOLERANCE: f64 = 1e-6;

/// A CSV file's column `channel` as a signal, at `sample_rate` or the rate of its time column, as
/// [`read_signal`](super::read_signal) reads it.
pub(super) fn read_csv(
    path: &Path,
    channel: Option<&str>,
    sample_rate: Option<f64>,
) -> Result<Signal> {
    let col = csv_column(path, channel, true)?;
    if col.samples.is_empty() {
        fail!(
            "{}: no samples: the CSV has only a header row",
            path.display()
        );
    }
    let fs = match (sample_rate, col.time.as_ref()) {
        (None, time) => csv_rate(path, time)?,
        (Some(fs), None) => fs,
        // Both: they must agree. A time column too irregular to give a rate yields to --fs.
        (Some(fs), Some(time)) => match csv_rate(path, Some(time)) {
            Ok(rate) if (fs - rate).abs() > 1e-6 * rate => fail!(
                "{}: --fs {fs} disagrees with the {} column's {rate} Hz; omit --fs, or drop the \
                 column",
                path.display(),
                time.name
            ),
            _ => fs,
        },
    };
    finish(path, col.samples, fs, col.name, None)
}

/// One column of a CSV, with its time column where one was wanted and found.
pub(super) struct CsvColumn {
    pub(super) samples: Vec<f64>,
    name: String,
    time: Option<TimeColumn>,
}

struct TimeColumn {
    name: String,
    values: Vec<f64>,
    lines: Vec<u64>,
}

fn is_time(name: &str) -> bool {
    name.eq_ignore_ascii_case("time") || name.eq_ignore_ascii_case("t")
}

pub(super) fn csv_column(path: &Path, channel: Option<&str>, want_time: bool) -> Result<CsvColumn> {
    let shown = path.display();
    let (file, _) = open_nonempty(path)?;
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(BufReader::new(file));
    let mut headers: Vec<String> = rdr
        .headers()
        .map_err(|e| read_error!("{shown}: cannot read the CSV header row: {e}"))?
        .iter()
        .map(str::to_string)
        .collect();
    if headers.iter().all(String::is_empty) {
        fail!("{shown}: no header row (expected column names, e.g. time,value)");
    }
    // A first row of numbers is data, not names: read the file as headerless, columns by index
    // (and so without a time column).
    if headers.iter().all(|h| h.parse::<f64>().is_ok()) {
        let (file, _) = open_nonempty(path)?;
        rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .has_headers(false)
            .from_reader(BufReader::new(file));
        headers = (0..headers.len()).map(|i| format!("column {i}")).collect();
        if let Some(c) = channel {
            if c.trim().parse::<usize>().is_err() {
                fail!(
                    "{shown}: has no header row (its first row is numbers), so columns go by \
                     0-based index, not '{c}'"
                );
            }
        }
    }
    let index = match channel {
        Some(c) => match headers.iter().position(|h| h == c.trim()) {
            Some(i) => i,
            None => match c.trim().parse::<usize>() {
                Ok(i) if i < headers.len() => i,
                _ => fail!(
                    "{shown}: no column '{c}'; valid columns are: {} (by name or 0-based index)",
                    headers.join(", ")
                ),
            },
        },
        None => headers.iter().position(|h| !is_time(h)).ok_or_else(|| {
            read_error!(
                "{shown}: no data column: the only column is {}",
                headers.join(", ")
            )
        })?,
    };
    let name = if headers[index].is_empty() {
        format!("column {index}")
    } else {
        headers[index].clone()
    };
    let time_index = if want_time {
        headers.iter().position(|h| is_time(h))
    } else {
        None
    };
    let mut samples = Vec::new();
    let mut time = time_index.map(|i| TimeColumn {
        name: headers[i].clone(),
        values: Vec::new(),
        lines: Vec::new(),
    });
    let mut record = csv::ByteRecord::new();
    loop {
        match rdr.read_byte_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => fail!("{shown}: {e}"),
        }
        let line = record.position().map_or(0, csv::Position::line);
        samples.push(csv_number(path, &record, index, &name, line)?);
        if let (Some(t), Some(ti)) = (time.as_mut(), time_index) {
            t.values
                .push(csv_number(path, &record, ti, &headers[ti], line)?);
            t.lines.push(line);
        }
    }
    Ok(CsvColumn {
        samples,
        name,
        time,
    })
}

fn csv_number(
    path: &Path,
    record: &csv::ByteRecord,
    index: usize,
    name: &str,
    line: u64,
) -> Result<f64> {
    let raw = record.get(index).unwrap_or(b"");
    let text = String::from_utf8_lossy(raw);
    let text = text.trim();
    text.parse::<f64>().map_err(|_| {
        read_error!(
            "{}: line {line}, column '{name}': '{text}' is not a number",
            path.display()
        )
    })
}

/// The sample rate from a uniformly spaced time column.
fn csv_rate(path: &Path, time: Option<&TimeColumn>) -> Result<f64> {
    let shown = path.display();
    let Some(t) = time else {
        fail!("{shown}: no sample rate: the CSV has no time (or t) column; pass --fs HZ");
    };
    let (name, v) = (&t.name, &t.values);
    if let Some(k) = v.iter().position(|x| !x.is_finite()) {
        fail!(
            "{shown}: line {}: {name} {} is not finite",
            t.lines[k],
            v[k]
        );
    }
    let n = v.len();
    if n < 2 {
        fail!("{shown}: cannot infer the sample rate from a single {name} value; pass --fs HZ");
    }
    let dt = (v[n - 1] - v[0]) / (n - 1) as f64;
    if !(dt.is_finite() && dt > 0.0) {
        fail!("{shown}: the {name} column does not increase; pass --fs HZ");
    }
    // Each step is compared with the median step, so that an irregular row is the one named.
    let mut steps: Vec<f64> = v.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let typical = steps[steps.len() / 2];
    for k in 1..n {
        let step = v[k] - v[k - 1];
        if (step - typical).abs() > TIME_TOLERANCE * typical {
            fail!(
                "{shown}: line {}: the {name} column is not uniformly spaced (step {step:e} s, \
                 typical step {typical:e} s, tolerance {TIME_TOLERANCE:e} relative); pass --fs HZ",
                t.lines[k]
            );
        }
    }
    // Every step agrees with the median one; the mean step is the more accurate.
    let fs = 1.0 / dt;
    // Times printed in decimal rarely give the rate exactly; snap to a whole number of Hz when
    // that is within rounding.
    let whole = fs.round();
    Ok(if (fs - whole).abs() <= 1e-9 * fs {
        whole
    } else {
        fs
    })
}

#[cfg(test)]
mod tests {
    use crate::read::read_signal;
    use crate::read::tests::{assert_has, close, err, fixture_err, read, sine, temp_file};

    #[test]
    fn csv_rate_from_the_time_column() {
        let a = read("with_time.csv", None, None).unwrap();
        assert_eq!(a.channel, "a");
        assert_eq!(a.sample_rate, 250.0);
        assert_eq!(a.samples.len(), 100);
        for (k, v) in a.samples.iter().enumerate() {
            assert_eq!(*v, k as f64);
        }
        let b = read("with_time.csv", Some("b"), None).unwrap();
        let b2 = read("with_time.csv", Some("2"), None).unwrap();
        assert_eq!(b, b2);
        for (k, v) in b.samples.iter().enumerate() {
            assert!(close(*v, sine(k, 250.0, 25.0, 2.0), 1e-12));
        }
        // --fs must agree with the time column.
        assert_eq!(
            read("with_time.csv", None, Some(250.0))
                .unwrap()
                .sample_rate,
            250.0
        );
        let e = fixture_err("with_time.csv", None, Some(100.0));
        assert_has(
            &e,
            &[
                "with_time.csv",
                "--fs 100 disagrees",
                "time column's 250 Hz",
            ],
        );
    }

    #[test]
    fn csv_without_a_header_row_is_read_by_index() {
        let (_d, p) = temp_file("bare.csv", b"1.5,10\n2.5,20\n3.5,30\n");
        let s = read_signal(&p, None, Some(100.0)).unwrap();
        assert_eq!(s.samples, [1.5, 2.5, 3.5], "the first row is a sample");
        assert_eq!(s.channel, "column 0");
        let s = read_signal(&p, Some("1"), Some(100.0)).unwrap();
        assert_eq!(s.samples, [10.0, 20.0, 30.0]);
        assert_has(
            &err(&p, None, None),
            &["bare.csv", "no sample rate", "--fs"],
        );
        assert_has(&err(&p, Some("x"), Some(1.0)), &["no header row", "index"]);
    }

    #[test]
    fn csv_without_time_needs_fs() {
        let e = fixture_err("no_time.csv", None, None);
        assert_has(&e, &["no_time.csv", "no sample rate", "--fs HZ"]);
        let y = read("no_time.csv", Some("y"), Some(50.0)).unwrap();
        assert_eq!(y.sample_rate, 50.0);
        let x = read("no_time.csv", None, Some(50.0)).unwrap();
        assert_eq!(x.channel, "x");
        for k in 0..50 {
            assert_eq!(x.samples[k], k as f64);
            assert_eq!(y.samples[k], -3.0 * k as f64);
        }
    }

    #[test]
    fn csv_non_uniform_time_names_the_row() {
        // Data row 37 (0-based) is line 39: the header is line 1.
        let e = fixture_err("jitter.csv", None, None);
        assert_has(
            &e,
            &["jitter.csv", "line 39", "not uniformly spaced", "--fs"],
        );
        assert_eq!(
            read("jitter.csv", Some("v"), Some(100.0))
                .unwrap()
                .samples
                .len(),
            60
        );
    }

    #[test]
    fn csv_bad_inputs() {
        let e = fixture_err("with_time.csv", Some("c"), None);
        assert_has(&e, &["with_time.csv", "no column 'c'", "time, a, b"]);
        let e = fixture_err("with_time.csv", Some("3"), None);
        assert_has(&e, &["no column '3'", "time, a, b"]);

        let (_d, p) = temp_file("nan.csv", b"t,v\n0,1\n0.5,nan\n1,3\n");
        assert_has(&err(&p, None, None), &["nan.csv", "sample 1", "NaN"]);
        let (_d, p) = temp_file("word.csv", b"t,v\n0,1\n0.5,oops\n1,3\n");
        assert_has(
            &err(&p, None, None),
            &["word.csv", "line 3", "'v'", "'oops' is not a number"],
        );
        let (_d, p) = temp_file("ragged.csv", b"t,v\n0,1\n0.5\n");
        assert_has(&err(&p, None, None), &["ragged.csv", "fields"]);
        let (_d, p) = temp_file("header.csv", b"time,v\n");
        assert_has(&err(&p, None, None), &["header.csv", "no samples"]);
        let (_d, p) = temp_file("one.csv", b"time,v\n0,1\n");
        assert_has(
            &err(&p, None, None),
            &["one.csv", "single time value", "--fs"],
        );
        let (_d, p) = temp_file("back.csv", b"time,v\n1,1\n0.5,2\n0,3\n");
        assert_has(&err(&p, None, None), &["back.csv", "does not increase"]);
        let (_d, p) = temp_file("only.csv", b"time\n0\n1\n");
        assert_has(&err(&p, None, None), &["only.csv", "no data column"]);
        let (_d, p) = temp_file("blank.csv", b"\n\n");
        assert_has(&err(&p, None, None), &["blank.csv", "no header row"]);
    }
}
