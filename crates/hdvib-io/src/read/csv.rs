//! CSV files with a header row (or none): one column by name or index, the sample rate given
//! or inferred from a uniformly spaced time column.

use std::io::BufReader;
use std::path::Path;

use super::{finish, open_nonempty, Signal};
use crate::Result;

/// Relative tolerance on the steps of a CSV time column (of times printed to full precision;
/// times rounded to fewer digits get the tolerance of their printing, see [`csv_rate`]).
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
    let mut notes = Vec::new();
    let fs = match (sample_rate, col.time.as_ref()) {
        (None, time) => {
            let (rate, note) = csv_rate(path, time)?;
            notes.extend(note);
            rate
        }
        (Some(fs), None) => fs,
        // Both: they must agree. A time column too irregular to give a rate yields to --fs.
        (Some(fs), Some(time)) => match csv_rate(path, Some(time)) {
            Ok((rate, _)) if (fs - rate).abs() > 1e-6 * rate => fail!(
                "{}: --fs {fs} disagrees with the {} column's {rate} Hz; omit --fs, or drop the \
                 column",
                path.display(),
                time.name
            ),
            _ => fs,
        },
    };
    let mut signal = finish(path, col.samples, fs, col.name, None)?;
    signal.notes = notes;
    Ok(signal)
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
    /// The power of ten of the finest last digit printed in the column (-10 for `0.0000195313`,
    /// -11 for `1.953125e-05`), `i32::MAX` before a value is read.
    finest_digit: i32,
}

/// The power of ten of the last digit of the number `text` as printed (`12.50` gives -2, `3e-7`
/// gives -7, `120` gives 0); `None` if that is not plain decimal notation.
fn last_digit(text: &str) -> Option<i32> {
    let (mantissa, exponent) = match text.find(['e', 'E']) {
        Some(at) => (&text[..at], text[at + 1..].parse::<i32>().ok()?),
        None => (text, 0),
    };
    let decimals = mantissa.find('.').map_or(0, |dot| mantissa.len() - dot - 1);
    exponent.checked_sub(i32::try_from(decimals).ok()?)
}

/// Whether a column named `name` is the time in seconds: `time` or `t`, bare or with the unit
/// `s` as a suffix (`time_s`, `t_s`, `time [s]`, `time (s)`; any case). A time in another unit
/// (`time_ms`) is not, since its rate would be read a thousand times off.
fn is_time(name: &str) -> bool {
    let lower = name.to_ascii_lowercase();
    let base = ["time", "t"];
    let in_seconds = |rest: &str| {
        let rest = rest.trim();
        rest.is_empty() || matches!(rest, "_s" | "[s]" | "(s)" | "/s" | "/ s")
    };
    base.iter()
        .any(|b| lower.strip_prefix(b).is_some_and(in_seconds))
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
        finest_digit: i32::MAX,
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
            let text = String::from_utf8_lossy(record.get(ti).unwrap_or(b""));
            if let Some(d) = last_digit(text.trim()) {
                t.finest_digit = t.finest_digit.min(d);
            }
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

/// The sample rate from a uniformly spaced time column, with a note when it was inferred from
/// times rounded to their printed precision.
///
/// Each step must be within [`TIME_TOLERANCE`] (relative) of the median step; the rate is then
/// 1/(mean step), snapped to a whole number of Hz within 1e-9 relative. Failing that, a column
/// whose times are rounded to a last digit of 1e`d` s (the finest printed in it) passes if every
/// step is within one unit of that digit of the mean step (t_last - t_first)/(n-1), plus 1/(n-1)
/// unit for the mean's own rounding and float round-off (each time is within half a unit of its
/// exact value, so each step within one unit of the exact step): the rate is then
/// (n-1)/(t_last - t_first), snapped to the nearest whole number of Hz when that is within the
/// uncertainty of the rounded span. The row named when it fails is the step farthest from the
/// median.
fn csv_rate(path: &Path, time: Option<&TimeColumn>) -> Result<(f64, Option<String>)> {
    let shown = path.display();
    let Some(t) = time else {
        fail!(
            "{shown}: no sample rate: the CSV has no time column (time, t or time_s, in seconds); \
             pass --fs HZ"
        );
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
    let off = (1..n).find(|&k| (v[k] - v[k - 1] - typical).abs() > TIME_TOLERANCE * typical);
    if let Some(k) = off {
        match rounded_rate(t, typical) {
            Ok(found) => return Ok(found),
            Err(Some((k, tolerance))) => fail!(
                "{shown}: line {}: the {name} column is not uniformly spaced, even for times \
                 rounded to 1e{} s (step {:e} s, mean step {:e} s, tolerance {tolerance:e} \
                 s); pass --fs HZ",
                t.lines[k],
                t.finest_digit,
                v[k] - v[k - 1],
                dt
            ),
            Err(None) => {}
        }
        let step = v[k] - v[k - 1];
        fail!(
            "{shown}: line {}: the {name} column is not uniformly spaced (step {step:e} s, \
             typical step {typical:e} s, tolerance {TIME_TOLERANCE:e} relative); pass --fs HZ",
            t.lines[k]
        );
    }
    // Every step agrees with the median one; the mean step is the more accurate.
    let fs = 1.0 / dt;
    // Times printed in decimal rarely give the rate exactly; snap to a whole number of Hz when
    // that is within rounding.
    let whole = fs.round();
    let fs = if (fs - whole).abs() <= 1e-9 * fs {
        whole
    } else {
        fs
    };
    Ok((fs, None))
}

/// What [`rounded_rate`] finds: the rate and its note, or the first step off (the index of the
/// time after it, and the tolerance, s) if any.
type RoundedRate = std::result::Result<(f64, Option<String>), Option<(usize, f64)>>;

/// The rate of a time column whose times are rounded to their printed precision (see
/// [`csv_rate`]; `typical` is the median step), with the note that says so. Else the first step
/// off by more than the rounding explains (the index of the time after it, and the tolerance,
/// s), or `None` if the printing does not resolve the step (or is not plain decimals).
fn rounded_rate(t: &TimeColumn, typical: f64) -> RoundedRate {
    let v = &t.values;
    let n = v.len();
    if !(-300..=300).contains(&t.finest_digit) {
        return Err(None);
    }
    let unit = 10f64.powi(t.finest_digit);
    let span = v[n - 1] - v[0];
    let round_off = 8.0 * f64::EPSILON * v[0].abs().max(v[n - 1].abs());
    // The printing must resolve the step.
    if unit > 0.5 * typical {
        return Err(None);
    }
    let mean = span / (n - 1) as f64;
    let tolerance = unit * (1.0 + 1.0 / (n - 1) as f64) + round_off;
    let bad = |k: usize| {
        let step = v[k] - v[k - 1];
        step <= 0.0 || (step - mean).abs() > tolerance
    };
    if (1..n).any(bad) {
        let from_typical = |k: usize| (v[k] - v[k - 1] - typical).abs();
        let worst = (1..n).max_by(|&a, &b| from_typical(a).total_cmp(&from_typical(b)));
        return Err(worst.map(|k| (k, tolerance)));
    }
    let fs = (n - 1) as f64 / span;
    // The span is known to within one unit (plus round-off): so is the rate, relatively.
    let uncertainty = fs * (unit + round_off) / span;
    let whole = fs.round();
    let fs = if (fs - whole).abs() <= uncertainty {
        whole
    } else {
        fs
    };
    let digits = if t.finest_digit < 0 {
        format!("{} decimals", -t.finest_digit)
    } else {
        format!("a last digit of 1e{} s", t.finest_digit)
    };
    let note = format!(
        "the {} column is rounded to {digits}: sample rate {fs} Hz inferred from its span \
         ({n} samples in {span} s); pass --fs HZ to set it",
        t.name
    );
    Ok((fs, Some(note)))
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

    /// A CSV of `n` rows `t,v` at `fs`, the times printed to `decimals` decimals.
    fn rounded_times(fs: f64, n: usize, decimals: usize) -> String {
        let mut text = String::from("time,v\n");
        for k in 0..n {
            let t = k as f64 / fs;
            text.push_str(&format!("{t:.decimals$},{}\n", (k % 7) as f64));
        }
        text
    }

    /// Times rounded to 6, 7, 9 or 10 decimals at 51.2 kHz and 44.1 kHz (each step off by up
    /// to one unit of the last digit: far more than 1e-6 of the step) give the rate from the
    /// span, snapped to the whole Hz within the rounding, and a note saying so; a column
    /// printed to full precision gives none.
    #[test]
    fn csv_time_rounded_to_its_printed_precision() {
        for fs in [51_200.0, 44_100.0] {
            for decimals in [6, 7, 9, 10] {
                let text = rounded_times(fs, 5000, decimals);
                let (_d, p) = temp_file("rounded.csv", text.as_bytes());
                let s = read_signal(&p, None, None)
                    .unwrap_or_else(|e| panic!("{fs} Hz, {decimals} decimals: {e}"));
                assert_eq!(s.sample_rate, fs, "{decimals} decimals");
                assert_eq!(s.samples.len(), 5000);
                assert_eq!(s.notes.len(), 1, "{:?}", s.notes);
                let note = &s.notes[0];
                assert_has(
                    note,
                    &[
                        &format!("rounded to {decimals} decimals"),
                        &format!("sample rate {fs} Hz inferred from its span"),
                    ],
                );
                // --fs agrees with it.
                assert_eq!(read_signal(&p, None, Some(fs)).unwrap().sample_rate, fs);
            }
            let text = rounded_times(fs, 5000, 17);
            let (_d, p) = temp_file("full.csv", text.as_bytes());
            let s = read_signal(&p, None, None).unwrap();
            assert_eq!(s.sample_rate, fs);
            assert!(s.notes.is_empty(), "{:?}", s.notes);
        }
        assert!(read("with_time.csv", None, None).unwrap().notes.is_empty());
    }

    /// A time column named with its unit, seconds, gives the rate (`time_s`, `t [s]`, `Time (s)`);
    /// one in another unit (`time_ms`) is a value column, and the rate must be given.
    #[test]
    fn csv_time_named_with_its_unit_in_seconds() {
        for name in ["time_s", "t [s]", "Time (s)", "T", "t/s"] {
            let text = rounded_times(1000.0, 100, 17).replacen("time", name, 1);
            let (_d, p) = temp_file("named.csv", text.as_bytes());
            let s = read_signal(&p, None, None).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(s.sample_rate, 1000.0, "{name}");
            assert_eq!(s.channel, "v", "{name}");
        }
        for name in ["time_ms", "timestamp", "tension"] {
            let text = rounded_times(1000.0, 100, 17).replacen("time", name, 1);
            let (_d, p) = temp_file("other.csv", text.as_bytes());
            let e = read_signal(&p, None, None).unwrap_err().to_string();
            assert_has(&e, &["no time column", "time_s", "--fs"]);
        }
    }

    /// A column uneven by more than its printing explains is still refused: a sample missing,
    /// one time off by three units of its last digit, times repeated by a coarse printing.
    #[test]
    fn csv_time_uneven_beyond_its_precision_is_refused() {
        let text = rounded_times(51_200.0, 2000, 10);
        let mut lines: Vec<&str> = text.lines().collect();
        lines.remove(1000);
        let (_d, p) = temp_file("gap.csv", lines.join("\n").as_bytes());
        assert_has(
            &err(&p, None, None),
            &[
                "gap.csv",
                "line 1001",
                "not uniformly spaced, even for times rounded to 1e-10 s",
            ],
        );
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let t: f64 = lines[700].split(',').next().unwrap().parse().unwrap();
        lines[700] = format!("{:.10},3", t + 3e-10);
        let (_d, p) = temp_file("nudged.csv", lines.join("\n").as_bytes());
        assert_has(
            &err(&p, None, None),
            &["nudged.csv", "line 701", "not uniformly spaced"],
        );
        // At 3 decimals, 51.2 kHz times repeat: the printing does not resolve the step.
        let text = rounded_times(51_200.0, 200, 3);
        let (_d, p) = temp_file("coarse.csv", text.as_bytes());
        assert_has(
            &err(&p, None, None),
            &["coarse.csv", "not uniformly spaced"],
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
