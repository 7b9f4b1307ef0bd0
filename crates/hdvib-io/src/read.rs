//! Readers of single-channel sampled signals, for the analysis of recorded or simulated data.
//!
//! [`read_signal`] picks the format from the path: a directory or a `.json` file is an hdvib run
//! (the `run.json` manifest written by `hdvib simulate`, with its `response.npy` or
//! `response.csv` next to it), and otherwise the extension decides: `.npy`, `.csv`, `.wav`.
//! Every error is one line that names the file and what would be valid; nothing panics on bad
//! input.

use std::fs::{self, File};
use std::io::{self, BufReader, Read, Seek, SeekFrom};
use std::path::{Component, Path};

use crate::{Error, Result};

/// A read error: one line naming the file (as `format!`).
macro_rules! read_error {
    ($($t:tt)*) => {
        Error::Read(one_line(&format!($($t)*)))
    };
}

/// `message` on one line: a parser's multi-line report (a source line, a caret under it, a note)
/// keeps its text lines, joined by "; ", and drops the drawing.
fn one_line(message: &str) -> String {
    if !message.contains('\n') {
        return message.to_string();
    }
    let drawing = |l: &str| {
        let t = l
            .trim_start_matches(|c: char| c.is_ascii_digit())
            .trim_start();
        t.starts_with('|') || t.is_empty()
    };
    message
        .lines()
        .filter(|l| !drawing(l))
        .map(|l| l.split_whitespace().collect::<Vec<_>>().join(" "))
        .collect::<Vec<_>>()
        .join("; ")
}

/// Returns a read error (as `format!`).
macro_rules! fail {
    ($($t:tt)*) => {
        return Err(read_error!($($t)*))
    };
}
use npyz::{DType, Endianness, NpyHeader, Order, TypeChar};
use serde::Deserialize;

/// A single-channel sampled signal read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    /// The samples, all finite; never empty.
    pub samples: Vec<f64>,
    /// Sample rate in Hz (positive, finite).
    pub sample_rate: f64,
    /// What was read, e.g. `yf.acc` (a run), `column 2` (npy), `b` (a CSV column's name) or
    /// `channel 0` (WAV).
    pub channel: String,
    /// The unit, where the file says it (hdvib runs).
    pub unit: Option<String>,
    /// Samples the ADC clipped at its full scale, where the run says so (`sensor.acc` of an
    /// hdvib run: its `run.json`'s `stats.sensor.clipped_samples`); 0 otherwise.
    pub clipped_samples: u64,
}

/// Relative tolerance on the steps of a CSV time column.
const TIME_TOLERANCE: f64 = 1e-6;

/// Reads one channel of a sampled signal.
///
/// * hdvib run (`DIR` or `DIR/run.json`): `channel` is a channel name (default `yf.acc` if
///   recorded, else the first); the rate is the run's (`sample_rate`, if given, must agree).
/// * `.npy` (float64, float32 or integer; 1-D, or 2-D with samples in rows; C or Fortran
///   order): `channel` is a 0-based column index (default 0); `sample_rate` is required.
/// * `.csv` with a header row: `channel` is a column name or 0-based index (default: the first
///   column not named `time`/`t`); the rate is `sample_rate`, else inferred from a uniformly
///   spaced `time` (or `t`) column.
/// * `.wav` (8/16/24/32-bit PCM scaled to [-1, 1), 32- and 64-bit float): `channel` is a 0-based
///   index (default 0); the rate is the file's (`sample_rate`, if given, must agree).
pub fn read_signal(path: &Path, channel: Option<&str>, sample_rate: Option<f64>) -> Result<Signal> {
    if let Some(fs) = sample_rate {
        if !(fs.is_finite() && fs > 0.0) {
            fail!("--fs {fs}: the sample rate must be a positive, finite number of Hz");
        }
    }
    let shown = path.display();
    let meta = match fs::metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            fail!("{shown}: no such file or directory")
        }
        Err(e) => fail!("{shown}: cannot read: {e}"),
    };
    if meta.is_dir() {
        let manifest = path.join("run.json");
        if !manifest.is_file() {
            fail!("{shown}: a directory is read as an hdvib run, but it has no run.json");
        }
        return read_run(&manifest, channel, sample_rate);
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    match ext.as_str() {
        "json" => read_run(path, channel, sample_rate),
        "npy" => read_npy(path, channel, sample_rate),
        "csv" => read_csv(path, channel, sample_rate),
        "wav" | "wave" => read_wav(path, channel, sample_rate),
        _ => fail!(
            "{shown}: unknown file type; expected an hdvib run (its directory or run.json), \
             a .npy, a .csv or a .wav file"
        ),
    }
}

/// Checks the samples and builds the signal.
fn finish(
    path: &Path,
    samples: Vec<f64>,
    sample_rate: f64,
    channel: String,
    unit: Option<String>,
) -> Result<Signal> {
    if samples.is_empty() {
        fail!("{}: {channel} has no samples", path.display());
    }
    if let Some(i) = samples.iter().position(|v| !v.is_finite()) {
        fail!(
            "{}: sample {i} of {channel} is {}; samples must be finite",
            path.display(),
            samples[i]
        );
    }
    Ok(Signal {
        samples,
        sample_rate,
        channel,
        unit,
        clipped_samples: 0,
    })
}

/// Opens a file, refusing an empty one; returns it with its length.
fn open_nonempty(path: &Path) -> Result<(File, u64)> {
    let shown = path.display();
    let file = File::open(path).map_err(|e| match e.kind() {
        io::ErrorKind::NotFound => read_error!("{shown}: no such file"),
        _ => read_error!("{shown}: cannot open: {e}"),
    })?;
    let len = file
        .metadata()
        .map_err(|e| read_error!("{shown}: cannot read: {e}"))?
        .len();
    if len == 0 {
        fail!("{shown}: empty file");
    }
    Ok((file, len))
}

/// The valid 0-based indices below `n`, for an error message.
fn valid_indices(n: usize) -> String {
    match n {
        0 => "none".to_string(),
        1..=16 => (0..n).map(|i| i.to_string()).collect::<Vec<_>>().join(", "),
        _ => format!("0 to {}", n - 1),
    }
}

/// Parses `channel` as a 0-based index below `n` (default 0).
fn pick_index(path: &Path, channel: Option<&str>, n: usize, what: &str) -> Result<usize> {
    let Some(c) = channel else {
        return Ok(0);
    };
    match c.trim().parse::<usize>() {
        Ok(i) if i < n => Ok(i),
        _ => fail!(
            "{}: no {what} '{c}'; valid {what}s (0-based) are: {}",
            path.display(),
            valid_indices(n)
        ),
    }
}

// ---- hdvib run ---------------------------------------------------------------------------------

/// The fields of `run.json` that the reader needs.
#[derive(Deserialize)]
struct Manifest {
    sample_rate: f64,
    #[serde(default)]
    samples: Option<u64>,
    channels: Vec<ManifestChannel>,
    data: String,
    format: String,
    #[serde(default)]
    stats: Option<ManifestStats>,
}

#[derive(Deserialize)]
struct ManifestStats {
    #[serde(default)]
    sensor: Option<ManifestSensor>,
}

#[derive(Deserialize)]
struct ManifestSensor {
    #[serde(default)]
    clipped_samples: u64,
}

#[derive(Deserialize)]
struct ManifestChannel {
    name: String,
    #[serde(default)]
    unit: Option<String>,
}

/// The config of an hdvib run (`DIR` or `DIR/run.json`: its recorded `config`), or `None` if
/// `path` is not a run (another signal file).
pub fn run_config(path: &Path) -> Result<Option<hdvib::Config>> {
    let manifest = if path.is_dir() {
        path.join("run.json")
    } else if path.extension().and_then(|e| e.to_str()) == Some("json") {
        path.to_path_buf()
    } else {
        return Ok(None);
    };
    if !manifest.is_file() {
        return Ok(None);
    }
    let shown = manifest.display();
    let (mut file, _) = open_nonempty(&manifest)?;
    let mut text = String::new();
    file.read_to_string(&mut text)
        .map_err(|e| read_error!("{shown}: cannot read: {e}"))?;
    #[derive(Deserialize)]
    struct WithConfig {
        config: hdvib::Config,
    }
    let m: WithConfig = serde_json::from_str(&text)
        .map_err(|e| read_error!("{shown}: not an hdvib run manifest with a config: {e}"))?;
    Ok(Some(m.config))
}

/// A drive's config from `path`: an hdvib run (its directory or run.json: the config it
/// recorded) or a TOML config laid over the `exp1` preset (as `--config` reads one), validated.
pub fn config_of(path: &Path) -> Result<hdvib::Config> {
    if let Some(c) = run_config(path)? {
        return Ok(c);
    }
    let shown = path.display();
    let text = fs::read_to_string(path).map_err(|e| match e.kind() {
        io::ErrorKind::NotFound => read_error!("{shown}: no such file"),
        _ => read_error!("{shown}: cannot read: {e}"),
    })?;
    let name = shown.to_string();
    hdvib::config::load(
        hdvib::Preset::Exp1,
        Some(hdvib::config::ConfigText {
            name: &name,
            text: &text,
        }),
        &[],
    )
    .map_err(|e| read_error!("{e}"))
}

fn read_run(
    manifest_path: &Path,
    channel: Option<&str>,
    sample_rate: Option<f64>,
) -> Result<Signal> {
    let shown = manifest_path.display();
    let (mut file, _) = open_nonempty(manifest_path)?;
    let mut text = String::new();
    file.read_to_string(&mut text)
        .map_err(|e| read_error!("{shown}: cannot read: {e}"))?;
    let m: Manifest = serde_json::from_str(&text)
        .map_err(|e| read_error!("{shown}: not an hdvib run manifest: {e}"))?;
    if !(m.sample_rate.is_finite() && m.sample_rate > 0.0) {
        fail!(
            "{shown}: sample_rate {} is not a positive number of Hz",
            m.sample_rate
        );
    }
    if let Some(fs) = sample_rate {
        if (fs - m.sample_rate).abs() > 1e-9 * m.sample_rate {
            fail!(
                "{shown}: --fs {fs} disagrees with the run's sample_rate of {} Hz; omit --fs",
                m.sample_rate
            );
        }
    }
    if m.channels.is_empty() {
        fail!("{shown}: the run lists no channels");
    }
    let names: Vec<&str> = m.channels.iter().map(|c| c.name.as_str()).collect();
    let index = match channel {
        Some(c) => names.iter().position(|n| *n == c.trim()).ok_or_else(|| {
            read_error!(
                "{shown}: no channel '{c}' in this run; valid channels are: {}",
                names.join(", ")
            )
        })?,
        None => names.iter().position(|n| *n == "yf.acc").unwrap_or(0),
    };
    let data = Path::new(&m.data);
    let plain_name = data.components().count() == 1
        && matches!(data.components().next(), Some(Component::Normal(_)));
    if !plain_name {
        fail!(
            "{shown}: data {:?} is not a file name next to run.json",
            m.data
        );
    }
    let data_path = manifest_path.parent().unwrap_or(Path::new("")).join(data);
    if !data_path.is_file() {
        fail!("{shown}: its data file {} is missing", data_path.display());
    }
    let name = names[index];
    let samples = match m.format.as_str() {
        "npy" => {
            let col = npy_column(&data_path, Some(&index.to_string()))?;
            if col.columns != names.len() {
                fail!(
                    "{}: has {} columns, but {shown} lists {} channels",
                    data_path.display(),
                    col.columns,
                    names.len()
                );
            }
            col.samples
        }
        "csv" => csv_column(&data_path, Some(name), false)?.samples,
        other => fail!("{shown}: unknown data format '{other}'; valid formats are npy, csv"),
    };
    if let Some(n) = m.samples {
        if samples.len() as u64 != n {
            fail!(
                "{}: holds {} samples, but {shown} says {n}",
                data_path.display(),
                samples.len()
            );
        }
    }
    let unit = m.channels[index].unit.clone();
    let mut signal = finish(&data_path, samples, m.sample_rate, name.to_string(), unit)?;
    if name == "sensor.acc" {
        signal.clipped_samples = m
            .stats
            .and_then(|s| s.sensor)
            .map_or(0, |s| s.clipped_samples);
    }
    Ok(signal)
}

// ---- .npy --------------------------------------------------------------------------------------

fn read_npy(path: &Path, channel: Option<&str>, sample_rate: Option<f64>) -> Result<Signal> {
    let Some(fs) = sample_rate else {
        fail!(
            "{}: a .npy file has no sample rate: pass --fs HZ",
            path.display()
        );
    };
    let col = npy_column(path, channel)?;
    finish(
        path,
        col.samples,
        fs,
        format!("column {}", col.column),
        None,
    )
}

/// One column of a 1-D or 2-D `.npy` array.
struct NpyColumn {
    samples: Vec<f64>,
    column: usize,
    columns: usize,
}

/// The element types read, by numpy's kind and size.
#[derive(Clone, Copy)]
enum NpyKind {
    F64,
    F32,
    I8,
    I16,
    I32,
    I64,
    U8,
    U16,
    U32,
    U64,
}

fn fmt_shape(shape: &[u64]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Reads column `channel` (a 0-based index, default 0) of a `.npy` file.
fn npy_column(path: &Path, channel: Option<&str>) -> Result<NpyColumn> {
    let shown = path.display();
    let (file, file_len) = open_nonempty(path)?;
    let mut reader = BufReader::new(file);
    check_npy_shape(path, &mut reader)?;
    let header = NpyHeader::from_reader(&mut reader)
        .map_err(|e| read_error!("{shown}: not a valid .npy file: {e}"))?;
    let data_start = reader
        .stream_position()
        .map_err(|e| read_error!("{shown}: cannot read: {e}"))?;
    let shape = header.shape().to_vec();
    let (rows, cols) = match shape.as_slice() {
        [n] => (*n, 1),
        [n, m] => (*n, *m),
        _ => fail!(
            "{shown}: array of shape {}; expected 1-D (samples) or 2-D (samples, channels)",
            fmt_shape(&shape)
        ),
    };
    let dtype = header.dtype();
    let DType::Plain(ts) = &dtype else {
        fail!(
            "{shown}: unsupported dtype {}; supported: float64, float32 and integers",
            dtype.descr()
        );
    };
    let kind = match (ts.type_char(), ts.size_field()) {
        (TypeChar::Float, 8) => NpyKind::F64,
        (TypeChar::Float, 4) => NpyKind::F32,
        (TypeChar::Int, 1) => NpyKind::I8,
        (TypeChar::Int, 2) => NpyKind::I16,
        (TypeChar::Int, 4) => NpyKind::I32,
        (TypeChar::Int, 8) => NpyKind::I64,
        (TypeChar::Uint, 1) => NpyKind::U8,
        (TypeChar::Uint, 2) => NpyKind::U16,
        (TypeChar::Uint, 4) => NpyKind::U32,
        (TypeChar::Uint, 8) => NpyKind::U64,
        _ => fail!(
            "{shown}: unsupported dtype '{ts}'; supported: float64, float32 and integers \
             (int8 to int64, uint8 to uint64)"
        ),
    };
    let item = ts.size_field();
    let need = rows
        .checked_mul(cols)
        .and_then(|n| n.checked_mul(item))
        .ok_or_else(|| {
            read_error!(
                "{shown}: corrupt .npy header: shape {} is too large",
                fmt_shape(&shape)
            )
        })?;
    let have = file_len.saturating_sub(data_start);
    if have < need {
        fail!(
            "{shown}: truncated .npy file: shape {} of '{ts}' needs {need} bytes of data, the file holds {have}",
            fmt_shape(&shape)
        );
    }
    // `need` fits in the file, so `rows` and `cols` fit in usize.
    let (rows, cols) = (rows as usize, cols as usize);
    if rows == 0 || cols == 0 {
        fail!(
            "{shown}: array of shape {} has no samples",
            fmt_shape(&shape)
        );
    }
    let column = pick_index(path, channel, cols, "column")?;
    let at = Layout { rows, cols, column };
    let big = ts.endianness() == Endianness::Big;
    let fortran = header.order() == Order::Fortran;
    let read = npy_read(
        path,
        reader,
        data_start,
        at,
        item as usize,
        fortran,
        decoder(kind, big),
    );
    let samples = read.map_err(|e| read_error!("{shown}: cannot read the array data: {e}"))?;
    Ok(NpyColumn {
        samples,
        column,
        columns: cols,
    })
}

/// Where the wanted column is in a 2-D array.
#[derive(Clone, Copy)]
struct Layout {
    rows: usize,
    cols: usize,
    column: usize,
}

/// The decoder of one element of `kind`, in big-endian order if `big`, to f64.
fn decoder(kind: NpyKind, big: bool) -> fn(&[u8]) -> f64 {
    macro_rules! dec {
        ($t:ty, $conv:expr) => {
            if big {
                |b: &[u8]| {
                    let mut a = [0u8; std::mem::size_of::<$t>()];
                    a.copy_from_slice(b);
                    let conv: fn($t) -> f64 = $conv;
                    conv(<$t>::from_be_bytes(a))
                }
            } else {
                |b: &[u8]| {
                    let mut a = [0u8; std::mem::size_of::<$t>()];
                    a.copy_from_slice(b);
                    let conv: fn($t) -> f64 = $conv;
                    conv(<$t>::from_le_bytes(a))
                }
            }
        };
    }
    match kind {
        NpyKind::F64 => dec!(f64, |v| v),
        NpyKind::F32 => dec!(f32, f64::from),
        NpyKind::I8 => dec!(i8, f64::from),
        NpyKind::I16 => dec!(i16, f64::from),
        NpyKind::I32 => dec!(i32, f64::from),
        NpyKind::I64 => dec!(i64, |v| v as f64),
        NpyKind::U8 => dec!(u8, f64::from),
        NpyKind::U16 => dec!(u16, f64::from),
        NpyKind::U32 => dec!(u32, f64::from),
        NpyKind::U64 => dec!(u64, |v| v as f64),
    }
}

/// Bytes read at once.
const BLOCK_BYTES: usize = 1 << 20;

/// A C-order array at least this large is read by several threads, each its share of the rows
/// through a file handle of its own: the copy out of the page cache is most of the time.
const PARALLEL_BYTES: usize = 16 << 20;

/// Reads column `at.column` of the array of file `path` whose data start at `data_start` (its
/// size checked against the file's), `item` bytes an element, decoded by `decode`: a 1-D or
/// Fortran-order array's column is one run of bytes; a C-order array's is read a block of whole
/// rows at a time (about 1 MiB; by up to four threads when the array is 16 MiB or more), or
/// element by element when one row is longer than that.
fn npy_read(
    path: &Path,
    mut reader: BufReader<File>,
    data_start: u64,
    at: Layout,
    item: usize,
    fortran: bool,
    decode: fn(&[u8]) -> f64,
) -> io::Result<Vec<f64>> {
    let row_bytes = at.cols * item;
    if at.cols == 1 || fortran {
        let mut out = Vec::with_capacity(at.rows);
        reader.seek(SeekFrom::Start(
            data_start + (at.column * at.rows * item) as u64,
        ))?;
        let per_block = (BLOCK_BYTES / item).max(1);
        let mut buf = vec![0u8; per_block.min(at.rows) * item];
        let mut left = at.rows;
        while left > 0 {
            let n = left.min(per_block);
            let bytes = &mut buf[..n * item];
            reader.read_exact(bytes)?;
            out.extend(bytes.chunks_exact(item).map(decode));
            left -= n;
        }
        Ok(out)
    } else if row_bytes <= BLOCK_BYTES {
        let rows = RowBlocks {
            row_bytes,
            offset: at.column * item,
            item,
            decode,
        };
        let mut out = vec![0.0; at.rows];
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads = cores
            .min(4)
            .min((at.rows * row_bytes).div_ceil(PARALLEL_BYTES));
        if threads <= 1 {
            reader.seek(SeekFrom::Start(data_start))?;
            rows.read_into(&mut reader, &mut out)?;
            return Ok(out);
        }
        drop(reader);
        let share = at.rows.div_ceil(threads);
        std::thread::scope(|scope| {
            let readers: Vec<_> = out
                .chunks_mut(share)
                .enumerate()
                .map(|(t, part)| {
                    scope.spawn(move || {
                        let mut file = File::open(path)?;
                        file.seek(SeekFrom::Start(data_start + (t * share * row_bytes) as u64))?;
                        rows.read_into(&mut file, part)
                    })
                })
                .collect();
            readers.into_iter().try_for_each(|r| match r.join() {
                Ok(read) => read,
                Err(panic) => std::panic::resume_unwind(panic),
            })
        })?;
        Ok(out)
    } else {
        let mut out = Vec::with_capacity(at.rows);
        let mut one = vec![0u8; item];
        for r in 0..at.rows {
            let at_byte = data_start + (r * row_bytes + at.column * item) as u64;
            reader.seek(SeekFrom::Start(at_byte))?;
            reader.read_exact(&mut one)?;
            out.push(decode(&one));
        }
        Ok(out)
    }
}

/// One column out of whole rows of a C-order array, read a block of rows (about 1 MiB) at a
/// time.
#[derive(Clone, Copy)]
struct RowBlocks {
    /// Bytes a row.
    row_bytes: usize,
    /// Where the column's element starts in a row, bytes.
    offset: usize,
    /// Bytes an element.
    item: usize,
    decode: fn(&[u8]) -> f64,
}

impl RowBlocks {
    /// Fills `out` with the column of the next `out.len()` rows of `reader`.
    fn read_into(&self, reader: &mut impl Read, out: &mut [f64]) -> io::Result<()> {
        let per_block = BLOCK_BYTES / self.row_bytes;
        let mut buf = vec![0u8; per_block.min(out.len()) * self.row_bytes];
        for part in out.chunks_mut(per_block) {
            let bytes = &mut buf[..part.len() * self.row_bytes];
            reader.read_exact(bytes)?;
            for (v, row) in part.iter_mut().zip(bytes.chunks_exact(self.row_bytes)) {
                *v = (self.decode)(&row[self.offset..self.offset + self.item]);
            }
        }
        Ok(())
    }
}

/// Reads the `.npy` header text ahead of `npyz` to refuse a shape whose element count does not
/// fit in 64 bits (`npyz` would overflow on it); leaves the reader at the start.
fn check_npy_shape(path: &Path, reader: &mut BufReader<File>) -> Result<()> {
    let shown = path.display();
    let mut pre = [0u8; 10];
    if reader.read_exact(&mut pre).is_err() || &pre[..6] != b"\x93NUMPY" {
        fail!("{shown}: not a valid .npy file: no \\x93NUMPY header");
    }
    let len = match pre[6] {
        1 => u64::from(u16::from_le_bytes([pre[8], pre[9]])),
        2 | 3 => {
            let mut rest = [0u8; 2];
            if reader.read_exact(&mut rest).is_err() {
                fail!("{shown}: truncated .npy header");
            }
            u64::from(u32::from_le_bytes([pre[8], pre[9], rest[0], rest[1]]))
        }
        v => fail!("{shown}: not a valid .npy file: unknown format version {v}"),
    };
    if len > 1 << 20 {
        fail!("{shown}: corrupt .npy header: it claims {len} bytes");
    }
    let mut text = Vec::new();
    let got = reader
        .by_ref()
        .take(len)
        .read_to_end(&mut text)
        .map_err(|e| read_error!("{shown}: cannot read: {e}"))?;
    if (got as u64) < len {
        fail!("{shown}: truncated .npy header");
    }
    let text = String::from_utf8_lossy(&text);
    if let Some(at) = text.find("shape") {
        let tail = &text[at..];
        if let (Some(open), Some(close)) = (tail.find('('), tail.find(')')) {
            if open < close {
                let mut count: Option<u64> = Some(1);
                for dim in tail[open + 1..close].split(',').map(str::trim) {
                    if let Ok(d) = dim.parse::<u64>() {
                        count = count.and_then(|c| c.checked_mul(d));
                    }
                }
                if count.is_none() {
                    fail!(
                        "{shown}: corrupt .npy header: shape {} is too large",
                        &tail[open..=close]
                    );
                }
            }
        }
    }
    reader
        .seek(SeekFrom::Start(0))
        .map_err(|e| read_error!("{shown}: cannot read: {e}"))?;
    Ok(())
}

// ---- CSV ---------------------------------------------------------------------------------------

fn read_csv(path: &Path, channel: Option<&str>, sample_rate: Option<f64>) -> Result<Signal> {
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
struct CsvColumn {
    samples: Vec<f64>,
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

fn csv_column(path: &Path, channel: Option<&str>, want_time: bool) -> Result<CsvColumn> {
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

// ---- WAV ---------------------------------------------------------------------------------------

const WAV_SUPPORTED: &str = "supported: 8/16/24/32-bit integer PCM, 32- and 64-bit float";

fn read_wav(path: &Path, channel: Option<&str>, sample_rate: Option<f64>) -> Result<Signal> {
    let shown = path.display();
    let (file, file_len) = open_nonempty(path)?;
    // hound reads everything but 64-bit float; that case is parsed here.
    if let Ok(layout) = riff_layout(BufReader::new(&file), file_len) {
        if layout.format == WAVE_FORMAT_IEEE_FLOAT && layout.bits == 64 {
            return read_wav_f64(path, &file, &layout, channel, sample_rate);
        }
        check_wav_data_len(path, &layout)?;
    }
    let mut file = file;
    file.seek(SeekFrom::Start(0))
        .map_err(|e| read_error!("{shown}: cannot read: {e}"))?;
    let reader = hound::WavReader::new(BufReader::new(file)).map_err(|e| match e {
        // hound reports a short read as an `Other` I/O error.
        hound::Error::IoError(io) => {
            read_error!("{shown}: truncated or unreadable WAV header: {io}")
        }
        hound::Error::FormatError(m) => read_error!("{shown}: not a valid WAV file: {m}"),
        hound::Error::Unsupported => {
            read_error!("{shown}: unsupported WAV encoding; {WAV_SUPPORTED}")
        }
        other => read_error!("{shown}: cannot read the WAV file: {other}"),
    })?;
    let spec = reader.spec();
    let nch = usize::from(spec.channels);
    let ch = pick_index(path, channel, nch, "channel")?;
    check_wav_rate(path, spec.sample_rate, sample_rate)?;
    let frames = reader.duration() as usize;
    let capacity = frames.min(file_len as usize);
    let samples = match spec.sample_format {
        hound::SampleFormat::Float => wav_channel(
            path,
            reader.into_samples::<f32>(),
            nch,
            ch,
            frames,
            capacity,
            f64::from,
        )?,
        hound::SampleFormat::Int => {
            if !matches!(spec.bits_per_sample, 8 | 16 | 24 | 32) {
                fail!(
                    "{shown}: unsupported WAV encoding: {}-bit integer PCM; {WAV_SUPPORTED}",
                    spec.bits_per_sample
                );
            }
            let scale = 1.0 / f64::from(1u32 << (spec.bits_per_sample - 1));
            let mut out = wav_channel(
                path,
                reader.into_samples::<i32>(),
                nch,
                ch,
                frames,
                capacity,
                f64::from,
            )?;
            out.iter_mut().for_each(|v| *v *= scale);
            out
        }
    };
    finish(
        path,
        samples,
        f64::from(spec.sample_rate),
        format!("channel {ch}"),
        None,
    )
}

fn wav_channel<S>(
    path: &Path,
    samples: impl Iterator<Item = hound::Result<S>>,
    nch: usize,
    ch: usize,
    frames: usize,
    capacity: usize,
    conv: fn(S) -> f64,
) -> Result<Vec<f64>> {
    let mut out = Vec::with_capacity(capacity);
    for (i, s) in samples.enumerate() {
        let s = s.map_err(|e| match e {
            hound::Error::IoError(io) => read_error!(
                "{}: truncated or unreadable WAV file: the data chunk declares {frames} frames, \
                 reading frame {} failed: {io}",
                path.display(),
                i / nch
            ),
            other => read_error!(
                "{}: cannot read WAV sample {} of channel {}: {other}",
                path.display(),
                i / nch,
                i % nch
            ),
        })?;
        if i % nch == ch {
            out.push(conv(s));
        }
    }
    Ok(out)
}

/// Refuses a data chunk that runs past the end of the file.
fn check_wav_data_len(path: &Path, l: &RiffLayout) -> Result<()> {
    let held = l.file_len.saturating_sub(l.data_offset);
    if held < l.data_len {
        let frames = match l.block_align {
            0 => String::new(),
            b => format!("{} frames, ", l.data_len / u64::from(b)),
        };
        fail!(
            "{}: truncated WAV file: the data chunk declares {frames}{} bytes, the file holds {held} bytes of it",
            path.display(),
            l.data_len
        );
    }
    Ok(())
}

fn check_wav_rate(path: &Path, rate: u32, given: Option<f64>) -> Result<()> {
    if rate == 0 {
        fail!(
            "{}: corrupt WAV header: a sample rate of 0 Hz",
            path.display()
        );
    }
    if let Some(fs) = given {
        if fs != f64::from(rate) {
            fail!(
                "{}: --fs {fs} disagrees with the file's sample rate of {rate} Hz; omit --fs",
                path.display()
            );
        }
    }
    Ok(())
}

const WAVE_FORMAT_IEEE_FLOAT: u16 = 3;
const WAVE_FORMAT_EXTENSIBLE: u16 = 0xFFFE;
/// The bytes of the KSDATAFORMAT_SUBTYPE GUIDs after their leading format code.
const KSDATAFORMAT_TAIL: [u8; 14] = [
    0x00, 0x00, 0x00, 0x00, 0x10, 0x00, 0x80, 0x00, 0x00, 0xAA, 0x00, 0x38, 0x9B, 0x71,
];

/// What the fmt and data chunks of a RIFF/WAVE file say.
#[derive(Debug)]
struct RiffLayout {
    /// The format code: the fmt tag, or for WAVE_FORMAT_EXTENSIBLE the sub-format's.
    format: u16,
    channels: u16,
    sample_rate: u32,
    block_align: u16,
    bits: u16,
    data_offset: u64,
    data_len: u64,
    file_len: u64,
}

/// Walks the RIFF chunks up to the data chunk.
fn riff_layout(mut r: impl Read + Seek, file_len: u64) -> Result<RiffLayout> {
    let mut head = [0u8; 12];
    r.read_exact(&mut head)
        .map_err(|_| read_error!("truncated RIFF header"))?;
    if &head[..4] != b"RIFF" || &head[8..] != b"WAVE" {
        fail!("not a RIFF/WAVE file");
    }
    let mut pos = 12u64;
    let mut fmt: Option<[u16; 4]> = None;
    let mut rate = 0u32;
    loop {
        let mut chunk = [0u8; 8];
        r.read_exact(&mut chunk)
            .map_err(|_| read_error!("no data chunk"))?;
        let len = u64::from(u32::from_le_bytes([chunk[4], chunk[5], chunk[6], chunk[7]]));
        pos += 8;
        match &chunk[..4] {
            b"fmt " => {
                if len < 16 {
                    fail!("fmt chunk of {len} bytes is too short");
                }
                let mut b = vec![0u8; len.min(40) as usize];
                r.read_exact(&mut b)
                    .map_err(|_| read_error!("truncated fmt chunk"))?;
                let u16_at = |i: usize| u16::from_le_bytes([b[i], b[i + 1]]);
                let mut format = u16_at(0);
                if format == WAVE_FORMAT_EXTENSIBLE {
                    if b.len() < 40 || b[26..40] != KSDATAFORMAT_TAIL {
                        fail!("unknown WAVE_FORMAT_EXTENSIBLE sub-format");
                    }
                    format = u16_at(24);
                }
                rate = u32::from_le_bytes([b[4], b[5], b[6], b[7]]);
                fmt = Some([format, u16_at(2), u16_at(12), u16_at(14)]);
            }
            b"data" => {
                let Some([format, channels, block_align, bits]) = fmt else {
                    fail!("data chunk before the fmt chunk");
                };
                return Ok(RiffLayout {
                    format,
                    channels,
                    sample_rate: rate,
                    block_align,
                    bits,
                    data_offset: pos,
                    data_len: len,
                    file_len,
                });
            }
            _ => {}
        }
        // Chunks are padded to an even length.
        pos += len + (len & 1);
        r.seek(SeekFrom::Start(pos))
            .map_err(|e| read_error!("cannot read: {e}"))?;
    }
}

fn read_wav_f64(
    path: &Path,
    file: &File,
    l: &RiffLayout,
    channel: Option<&str>,
    sample_rate: Option<f64>,
) -> Result<Signal> {
    let shown = path.display();
    let nch = usize::from(l.channels);
    if nch == 0 {
        fail!("{shown}: corrupt WAV header: zero channels");
    }
    let block = 8 * nch;
    if usize::from(l.block_align) != block {
        fail!(
            "{shown}: corrupt WAV header: 64-bit float with {nch} channels needs a block align of {block}, the header says {}",
            l.block_align
        );
    }
    let ch = pick_index(path, channel, nch, "channel")?;
    check_wav_rate(path, l.sample_rate, sample_rate)?;
    if !l.data_len.is_multiple_of(block as u64) {
        fail!(
            "{shown}: corrupt WAV file: a data chunk of {} bytes is not a whole number of {block}-byte frames",
            l.data_len
        );
    }
    let frames = l.data_len / block as u64;
    check_wav_data_len(path, l)?;
    let mut r = BufReader::new(file);
    r.seek(SeekFrom::Start(l.data_offset))
        .map_err(|e| read_error!("{shown}: cannot read: {e}"))?;
    // `frames` fits in the file, so in usize.
    let mut out = Vec::with_capacity(frames as usize);
    let mut frame = vec![0u8; block];
    for k in 0..frames {
        r.read_exact(&mut frame)
            .map_err(|e| read_error!("{shown}: cannot read frame {k}: {e}"))?;
        let b = &frame[8 * ch..8 * ch + 8];
        out.push(f64::from_le_bytes([
            b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7],
        ]));
    }
    finish(
        path,
        out,
        f64::from(l.sample_rate),
        format!("channel {ch}"),
        None,
    )
}

/// Reads a `{ table_file = "path.csv" }` speed profile into an inline table (`operation.speed`,
/// docs/model.md §1.1): rows `time_s,rpm`, an optional header line of names, `#` comments and
/// blank lines skipped. A relative path is taken from the current directory. The table's own
/// checks (from time 0, rising) then apply as for an inline one. Other speeds are left alone.
pub fn resolve_speed_file(config: &mut hdvib::Config) -> Result<()> {
    let hdvib::parameters::Speed::TableFile(path) = &config.operation.speed else {
        return Ok(());
    };
    let path = path.clone();
    let text = std::fs::read_to_string(&path).map_err(|e| {
        Error::Read(format!(
            "operation.speed: cannot read table_file {path}: {e}"
        ))
    })?;
    let mut points = Vec::new();
    let mut first = true;
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let header_allowed = std::mem::replace(&mut first, false);
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let parsed: Option<Vec<f64>> = fields.iter().map(|f| f.parse().ok()).collect();
        match parsed {
            Some(v) if v.len() == 2 => points.push([v[0], v[1]]),
            None if header_allowed => continue, // a header
            _ => {
                return Err(Error::Read(format!(
                    "{path}:{}: expected two numbers time_s,rpm, found {line:?}",
                    i + 1
                )))
            }
        }
        if points.len() > 1_000_000 {
            return Err(Error::Read(format!("{path}: more than 1e6 rows")));
        }
    }
    config.operation.speed = hdvib::parameters::Speed::Table(points);
    hdvib::config::validate(config).map_err(|e| Error::Read(format!("{path}: {e}")))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;
    use std::path::PathBuf;

    fn fixture(name: &str) -> PathBuf {
        Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/readers"
        ))
        .join(name)
    }

    fn read(name: &str, channel: Option<&str>, fs: Option<f64>) -> Result<Signal> {
        read_signal(&fixture(name), channel, fs)
    }

    /// The error message of a read that must fail.
    fn err(path: &Path, channel: Option<&str>, fs: Option<f64>) -> String {
        match read_signal(path, channel, fs) {
            Ok(s) => panic!("{} read without error: {:?}", path.display(), s.channel),
            Err(e) => {
                let msg = format!("{e:#}");
                assert!(!msg.contains('\n'), "not one line: {msg}");
                msg
            }
        }
    }

    fn fixture_err(name: &str, channel: Option<&str>, fs: Option<f64>) -> String {
        err(&fixture(name), channel, fs)
    }

    fn assert_has(msg: &str, parts: &[&str]) {
        for p in parts {
            assert!(msg.contains(p), "{msg:?} lacks {p:?}");
        }
    }

    fn sine(k: usize, fs: f64, f: f64, a: f64) -> f64 {
        a * (2.0 * PI * f * k as f64 / fs).sin()
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    /// Writes `bytes` to `name` in a fresh temporary directory.
    fn temp_file(name: &str, bytes: &[u8]) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(name);
        fs::write(&path, bytes).unwrap();
        (dir, path)
    }

    fn truncated(name: &str, keep: usize) -> (tempfile::TempDir, PathBuf) {
        let bytes = fs::read(fixture(name)).unwrap();
        temp_file(name, &bytes[..keep.min(bytes.len())])
    }

    // ---- npy ----

    #[test]
    fn npy_1d_float64_reads_exact_values() {
        let s = read("sine_f64.npy", None, Some(1000.0)).unwrap();
        assert_eq!(s.samples.len(), 1000);
        assert_eq!(s.sample_rate, 1000.0);
        assert_eq!(s.channel, "column 0");
        assert_eq!(s.unit, None);
        for (k, v) in s.samples.iter().enumerate() {
            let want = sine(k, 1000.0, 50.0, 0.5) + 0.001 * k as f64;
            assert!(close(*v, want, 1e-12), "sample {k}: {v} vs {want}");
        }
    }

    #[test]
    fn npy_2d_float32_columns() {
        let c0 = read("multi_f32.npy", None, Some(400.0)).unwrap();
        let c1 = read("multi_f32.npy", Some("1"), Some(400.0)).unwrap();
        let c2 = read("multi_f32.npy", Some("2"), Some(400.0)).unwrap();
        assert_eq!(c2.channel, "column 2");
        assert_eq!(c0.samples.len(), 400);
        for k in 0..400 {
            assert_eq!(c0.samples[k], k as f64);
            assert_eq!(c2.samples[k], -(k as f64) / 2.0);
            let want = f64::from(sine(k, 400.0, 20.0, 0.25) as f32);
            assert!(close(c1.samples[k], want, 1e-7), "sample {k}");
        }
    }

    #[test]
    fn npy_fortran_order() {
        for j in 0..3 {
            let s = read("fortran_f64.npy", Some(&j.to_string()), Some(10.0)).unwrap();
            assert_eq!(s.samples.len(), 200);
            for (k, v) in s.samples.iter().enumerate() {
                assert_eq!(*v, (10 * k + j) as f64);
            }
        }
    }

    #[test]
    fn npy_int16_is_read_unscaled() {
        let s = read("ramp_i16.npy", None, Some(1.0)).unwrap();
        assert_eq!(s.samples.len(), 600);
        for (k, v) in s.samples.iter().enumerate() {
            assert_eq!(*v, k as f64 - 300.0);
        }
    }

    #[test]
    fn npy_needs_a_sample_rate() {
        let e = fixture_err("sine_f64.npy", None, None);
        assert_has(&e, &["sine_f64.npy", "has no sample rate: pass --fs HZ"]);
    }

    #[test]
    fn npy_unknown_column_lists_the_valid_ones() {
        let e = fixture_err("multi_f32.npy", Some("3"), Some(1.0));
        assert_has(&e, &["multi_f32.npy", "no column '3'", "0, 1, 2"]);
        let e = fixture_err("multi_f32.npy", Some("yf.acc"), Some(1.0));
        assert_has(&e, &["no column 'yf.acc'", "0, 1, 2"]);
        let e = fixture_err("sine_f64.npy", Some("1"), Some(1.0));
        assert_has(&e, &["no column '1'", "are: 0"]);
    }

    #[test]
    fn npy_nan_names_the_sample() {
        let e = fixture_err("nan_f64.npy", None, Some(1.0));
        assert_has(&e, &["nan_f64.npy", "sample 7", "NaN", "finite"]);
    }

    #[test]
    fn npy_unsupported_dtype_and_shape() {
        let e = fixture_err("complex.npy", None, Some(1.0));
        assert_has(&e, &["complex.npy", "unsupported dtype '<c16'", "float64"]);
        let e = fixture_err("three_d.npy", None, Some(1.0));
        assert_has(&e, &["three_d.npy", "shape (2, 2, 2)", "expected 1-D"]);
    }

    #[test]
    fn npy_zero_samples() {
        let e = fixture_err("empty_f64.npy", None, Some(1.0));
        assert_has(&e, &["empty_f64.npy", "(0,)", "no samples"]);
    }

    #[test]
    fn npy_corrupt_files() {
        // Data cut short.
        let (_d, p) = truncated("sine_f64.npy", 4000);
        assert_has(
            &err(&p, None, Some(1.0)),
            &["truncated .npy", "(1000,)", "8000 bytes"],
        );
        // Header cut short.
        let (_d, p) = truncated("sine_f64.npy", 40);
        assert_has(
            &err(&p, None, Some(1.0)),
            &["sine_f64.npy", "truncated .npy header"],
        );
        // No magic.
        let (_d, p) = temp_file("junk.npy", b"time,value\n0,1\n");
        assert_has(
            &err(&p, None, Some(1.0)),
            &["junk.npy", "not a valid .npy file"],
        );
        // A header that is not a dict.
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        let text = b"[1, 2, 3]                                                      \n";
        bytes.extend_from_slice(&(text.len() as u16).to_le_bytes());
        bytes.extend_from_slice(text);
        let (_d, p) = temp_file("list.npy", &bytes);
        assert_has(
            &err(&p, None, Some(1.0)),
            &["list.npy", "not a valid .npy file"],
        );
        // A shape whose element count overflows.
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        let text =
            b"{'descr': '<f8', 'fortran_order': False, 'shape': (4294967296, 4294967296), }\n";
        bytes.extend_from_slice(&(text.len() as u16).to_le_bytes());
        bytes.extend_from_slice(text);
        bytes.extend_from_slice(&[0; 16]);
        let (_d, p) = temp_file("huge.npy", &bytes);
        assert_has(&err(&p, None, Some(1.0)), &["huge.npy", "too large"]);
        // A shape that fits in 64 bits but not in the file.
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        let text = b"{'descr': '<f8', 'fortran_order': False, 'shape': (1000000000000, 3), }\n";
        bytes.extend_from_slice(&(text.len() as u16).to_le_bytes());
        bytes.extend_from_slice(text);
        let (_d, p) = temp_file("big.npy", &bytes);
        assert_has(&err(&p, None, Some(1.0)), &["big.npy", "truncated .npy"]);
    }

    #[test]
    fn npy_big_endian_and_unsigned_are_read() {
        // Written by hand: '>f8' and '|u1'.
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        let mut text = b"{'descr': '>f8', 'fortran_order': False, 'shape': (3,), }".to_vec();
        while !(10 + text.len() + 1).is_multiple_of(64) {
            text.push(b' ');
        }
        text.push(b'\n');
        bytes.extend_from_slice(&(text.len() as u16).to_le_bytes());
        bytes.extend_from_slice(&text);
        for v in [1.5f64, -2.0, 3.25] {
            bytes.extend_from_slice(&v.to_be_bytes());
        }
        let (_d, p) = temp_file("be.npy", &bytes);
        assert_eq!(
            read_signal(&p, None, Some(2.0)).unwrap().samples,
            [1.5, -2.0, 3.25]
        );
    }

    /// An npy file of `descr` and `shape` (C order) holding `data`, already encoded.
    fn npy_bytes(descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        let mut text =
            format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}")
                .into_bytes();
        while !(10 + text.len() + 1).is_multiple_of(64) {
            text.push(b' ');
        }
        text.push(b'\n');
        bytes.extend_from_slice(&(text.len() as u16).to_le_bytes());
        bytes.extend_from_slice(&text);
        bytes.extend_from_slice(data);
        bytes
    }

    #[test]
    fn npy_columns_across_read_blocks_and_rows_longer_than_a_block() {
        // (rows, cols): rows spanning many 1 MiB blocks and a partial last block; rows of
        // 1.2 MB, longer than a block, read element by element; and 28 MB of float64 (14 MB of
        // int32), read by a thread a share of the rows on two cores or more (by one).
        for (rows, cols) in [(150_001usize, 3usize), (3, 150_000), (700_001, 5)] {
            let value = |r: usize, c: usize| (r * 7 + c * 1_000_003) as f64 * 0.5 - 1e5;
            let mut le = Vec::with_capacity(rows * cols * 8);
            let mut be_i32 = Vec::with_capacity(rows * cols * 4);
            for r in 0..rows {
                for c in 0..cols {
                    le.extend_from_slice(&value(r, c).to_le_bytes());
                    be_i32.extend_from_slice(&((r as i32) - (c as i32)).to_be_bytes());
                }
            }
            let shape = format!("({rows}, {cols})");
            let (_d, p) = temp_file("c.npy", &npy_bytes("<f8", &shape, &le));
            let (_e, q) = temp_file("i.npy", &npy_bytes(">i4", &shape, &be_i32));
            for c in [0, cols / 2, cols - 1] {
                let got = read_signal(&p, Some(&c.to_string()), Some(1.0))
                    .unwrap()
                    .samples;
                assert_eq!(got.len(), rows);
                assert!(
                    got.iter().enumerate().all(|(r, v)| *v == value(r, c)),
                    "column {c}"
                );
                let got = read_signal(&q, Some(&c.to_string()), Some(1.0))
                    .unwrap()
                    .samples;
                assert!(got
                    .iter()
                    .enumerate()
                    .all(|(r, v)| *v == (r as f64) - (c as f64)));
            }
        }
    }

    // ---- WAV ----

    #[test]
    fn wav_pcm8_unsigned_is_scaled() {
        let s = read("pcm8.wav", None, None).unwrap();
        assert_eq!(s.sample_rate, 8000.0);
        assert_eq!(s.channel, "channel 0");
        assert_eq!(s.samples.len(), 256);
        for (k, v) in s.samples.iter().enumerate() {
            assert_eq!(*v, (k as f64 - 128.0) / 128.0);
        }
    }

    #[test]
    fn wav_pcm16_and_pcm24_are_scaled() {
        let s = read("pcm16.wav", None, Some(16000.0)).unwrap();
        assert_eq!(s.sample_rate, 16000.0);
        assert_eq!(s.samples.len(), 512);
        assert_eq!(s.samples[0], -1.0);
        for (k, v) in s.samples.iter().enumerate() {
            assert_eq!(*v, (-32768.0 + 128.0 * k as f64) / 32768.0);
        }
        let s = read("pcm24.wav", None, None).unwrap();
        assert_eq!(s.sample_rate, 48000.0);
        assert_eq!(s.samples.len(), 512);
        assert_eq!(s.samples[0], -1.0);
        for (k, v) in s.samples.iter().enumerate() {
            assert_eq!(*v, (-8388608.0 + 32768.0 * k as f64) / 8388608.0);
        }
    }

    #[test]
    fn wav_stereo_channels() {
        let l = read("stereo16.wav", None, None).unwrap();
        let r = read("stereo16.wav", Some("1"), None).unwrap();
        assert_eq!(r.channel, "channel 1");
        assert_eq!(l.sample_rate, 22050.0);
        assert_eq!(l.samples.len(), 300);
        assert_eq!(r.samples.len(), 300);
        for k in 0..300 {
            assert_eq!(l.samples[k], 10.0 * k as f64 / 32768.0);
            assert_eq!(r.samples[k], (-10.0 * k as f64 - 1.0) / 32768.0);
        }
        let e = fixture_err("stereo16.wav", Some("2"), None);
        assert_has(&e, &["stereo16.wav", "no channel '2'", "0, 1"]);
    }

    #[test]
    fn wav_float32_is_unscaled() {
        let s = read("float32.wav", None, None).unwrap();
        assert_eq!(s.sample_rate, 1000.0);
        assert_eq!(s.samples.len(), 500);
        for (k, v) in s.samples.iter().enumerate() {
            assert_eq!(*v, f64::from(sine(k, 1000.0, 50.0, 0.5) as f32));
        }
    }

    #[test]
    fn wav_float64_plain_and_extensible() {
        let s = read("float64.wav", None, Some(1000.0)).unwrap();
        assert_eq!(s.sample_rate, 1000.0);
        assert_eq!(s.samples.len(), 300);
        for (k, v) in s.samples.iter().enumerate() {
            let want = sine(k, 1000.0, 50.0, 0.5) + 0.001 * k as f64;
            assert!(close(*v, want, 1e-12), "sample {k}: {v} vs {want}");
        }
        let l = read("float64_ext.wav", None, None).unwrap();
        let r = read("float64_ext.wav", Some("1"), None).unwrap();
        assert_eq!(l.sample_rate, 2000.0);
        assert_eq!(l.samples.len(), 100);
        for k in 0..100 {
            assert_eq!(l.samples[k], k as f64 / 8.0);
            assert_eq!(r.samples[k], -(k as f64));
        }
        let e = fixture_err("float64_ext.wav", Some("2"), None);
        assert_has(&e, &["no channel '2'", "0, 1"]);
    }

    #[test]
    fn wav_rate_disagreeing_with_fs_is_an_error() {
        for name in ["pcm16.wav", "float64.wav"] {
            let e = fixture_err(name, None, Some(8000.0));
            assert_has(&e, &[name, "--fs 8000 disagrees", "omit --fs"]);
        }
    }

    #[test]
    fn wav_corrupt_files() {
        // PCM data cut short (hound's path).
        let (_d, p) = truncated("pcm16.wav", 44 + 100);
        assert_has(
            &err(&p, None, None),
            &[
                "pcm16.wav",
                "truncated WAV file",
                "512 frames",
                "1024 bytes",
            ],
        );
        // Float64 data cut short (the own parser).
        let (_d, p) = truncated("float64.wav", 1000);
        assert_has(
            &err(&p, None, None),
            &["float64.wav", "truncated WAV file", "300 frames"],
        );
        // Header cut short.
        let (_d, p) = truncated("pcm16.wav", 20);
        assert_has(
            &err(&p, None, None),
            &["pcm16.wav", "truncated or unreadable WAV header"],
        );
        // Not RIFF.
        let (_d, p) = temp_file("junk.wav", b"this is not a wav file at all, not even close");
        assert_has(&err(&p, None, None), &["junk.wav", "not a valid WAV file"]);
        // An unsupported encoding: A-law (format tag 6).
        let mut bytes = fs::read(fixture("pcm8.wav")).unwrap();
        bytes[20] = 6;
        let (_d, p) = temp_file("alaw.wav", &bytes);
        assert_has(
            &err(&p, None, None),
            &["alaw.wav", "unsupported WAV encoding"],
        );
        // Zero frames.
        let mut bytes = fs::read(fixture("pcm16.wav")).unwrap();
        bytes.truncate(44);
        bytes[40..44].copy_from_slice(&0u32.to_le_bytes());
        let (_d, p) = temp_file("silent.wav", &bytes);
        assert_has(&err(&p, None, None), &["silent.wav", "no samples"]);
    }

    #[test]
    fn wav_nan_names_the_sample() {
        let mut bytes = fs::read(fixture("float32.wav")).unwrap();
        let at = bytes.len() - 4 * (500 - 42);
        bytes[at..at + 4].copy_from_slice(&f32::INFINITY.to_le_bytes());
        let (_d, p) = temp_file("inf.wav", &bytes);
        assert_has(
            &err(&p, None, None),
            &["inf.wav", "sample 42", "inf", "finite"],
        );
    }

    // ---- CSV ----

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
    fn a_parser_report_becomes_one_line() {
        let mut bytes = fs::read(fixture("sine_f64.npy")).unwrap();
        let at = bytes.windows(9).position(|w| w == b"'shape': ").unwrap() + 9;
        bytes.insert(at, b'(');
        let (_d, p) = temp_file("stray.npy", &bytes);
        let e = err(&p, None, Some(1.0));
        assert_has(&e, &["stray.npy", "not a valid .npy file"]);
        assert!(!e.contains('^'), "{e}");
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

    // ---- common ----

    #[test]
    fn missing_empty_and_unknown_files() {
        let e = fixture_err("absent.npy", None, Some(1.0));
        assert_has(&e, &["absent.npy", "no such file"]);
        for name in ["empty.npy", "empty.csv", "empty.wav", "run.json"] {
            let (_d, p) = temp_file(name, b"");
            assert_has(&err(&p, None, Some(1.0)), &[name, "empty file"]);
        }
        let (_d, p) = temp_file("signal.mat", b"MATLAB");
        assert_has(
            &err(&p, None, None),
            &["signal.mat", "unknown file type", ".npy", ".csv", ".wav"],
        );
        let dir = tempfile::tempdir().unwrap();
        assert_has(&err(dir.path(), None, None), &["has no run.json"]);
        for fs in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = fixture_err("sine_f64.npy", None, Some(fs));
            assert_has(&e, &["--fs", "positive"]);
        }
    }

    // ---- hdvib run ----

    /// A run of 3 channels × 64 samples at 512 Hz: column j of row k is 100 j + k.
    fn write_run(format: &str) -> tempfile::TempDir {
        use crate::run::{DataFormat, RunFiles, RunWriter};
        let dir = tempfile::tempdir().unwrap();
        let channels = hdvib::Channel::parse_list("xf.acc,yf.acc,yf.disp").unwrap();
        let columns: Vec<Vec<f64>> = (0..3)
            .map(|j| (0..64).map(|k| (100 * j + k) as f64).collect())
            .collect();
        let columns: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
        let files = RunFiles {
            format: if format == "npy" {
                DataFormat::Npy
            } else {
                DataFormat::Csv
            },
            wav: None,
            dtype: Default::default(),
            adc: None,
        };
        let plan = hdvib::simulate::RecordPlan {
            sample_rate: 512.0,
            first_sample: 256,
            samples: 64,
            t0: 0.5,
            duration: 0.125,
            response_period: 1.0,
            synchronous: false,
        };
        let mut w = RunWriter::create(dir.path(), &files, &channels, &plan).unwrap();
        hdvib::simulate::Sink::write(&mut w, 0, &columns).unwrap();
        w.finish().unwrap();
        let file = files.format.file_name();
        let manifest = serde_json::json!({
            "hdvib_version": "test",
            "sample_rate": 512.0,
            "t0": 0.5,
            "samples": 64,
            "channels": [
                {"name": "xf.acc", "quantity": "acc", "unit": "m/s^2"},
                {"name": "yf.acc", "quantity": "acc", "unit": "m/s^2"},
                {"name": "yf.disp", "quantity": "disp", "unit": "m"},
            ],
            "data": file,
            "format": format,
        });
        crate::write::write_json(&dir.path().join("run.json"), &manifest).unwrap();
        dir
    }

    #[test]
    fn run_manifest_npy_and_csv() {
        for format in ["npy", "csv"] {
            let dir = write_run(format);
            let s = read_signal(dir.path(), None, None).unwrap();
            assert_eq!(s.channel, "yf.acc", "{format}");
            assert_eq!(s.unit.as_deref(), Some("m/s^2"));
            assert_eq!(s.sample_rate, 512.0);
            let want: Vec<f64> = (0..64).map(|k| (100 + k) as f64).collect();
            assert_eq!(s.samples, want, "{format}");
            let d =
                read_signal(&dir.path().join("run.json"), Some("yf.disp"), Some(512.0)).unwrap();
            assert_eq!(d.channel, "yf.disp");
            assert_eq!(d.unit.as_deref(), Some("m"));
            assert_eq!(d.samples[5], 205.0);
            let x = read_signal(dir.path(), Some("xf.acc"), None).unwrap();
            assert_eq!(x.samples[63], 63.0);
        }
    }

    #[test]
    fn run_manifest_without_yf_acc_defaults_to_the_first_channel() {
        let dir = write_run("npy");
        let path = dir.path().join("run.json");
        let text = fs::read_to_string(&path)
            .unwrap()
            .replace("\"yf.acc\"", "\"zf.acc\"");
        fs::write(&path, text).unwrap();
        let s = read_signal(dir.path(), None, None).unwrap();
        assert_eq!(s.channel, "xf.acc");
    }

    #[test]
    fn run_manifest_errors() {
        let dir = write_run("npy");
        let e = err(dir.path(), Some("zf.acc"), None);
        assert_has(
            &e,
            &["run.json", "no channel 'zf.acc'", "xf.acc, yf.acc, yf.disp"],
        );
        let e = err(dir.path(), None, Some(1000.0));
        assert_has(&e, &["run.json", "--fs 1000 disagrees", "512"]);

        // Columns disagreeing with the channels.
        crate::write::write_npy(&dir.path().join("response.npy"), &[1.0; 128], 2).unwrap();
        assert_has(
            &err(dir.path(), None, None),
            &["response.npy", "2 columns", "3 channels"],
        );
        // A sample count disagreeing with the manifest.
        crate::write::write_npy(&dir.path().join("response.npy"), &[1.0; 96], 3).unwrap();
        assert_has(
            &err(dir.path(), None, None),
            &["response.npy", "32 samples", "says 64"],
        );
        // A NaN in the data names the sample.
        let mut data = vec![1.0; 192];
        data[3 * 10 + 1] = f64::NAN;
        crate::write::write_npy(&dir.path().join("response.npy"), &data, 3).unwrap();
        assert_has(
            &err(dir.path(), None, None),
            &["response.npy", "sample 10 of yf.acc", "NaN"],
        );
        // A missing data file.
        fs::remove_file(dir.path().join("response.npy")).unwrap();
        assert_has(
            &err(dir.path(), None, None),
            &["run.json", "response.npy is missing"],
        );

        // Not a manifest.
        let (_d, p) = temp_file("run.json", b"{\"hello\": 1}");
        assert_has(
            &err(&p, None, None),
            &["run.json", "not an hdvib run manifest", "sample_rate"],
        );
        let (_d, p) = temp_file("run.json", b"[1, 2");
        assert_has(
            &err(&p, None, None),
            &["run.json", "not an hdvib run manifest"],
        );
        let dir = write_run("npy");
        let path = dir.path().join("run.json");
        let text = fs::read_to_string(&path).unwrap();
        fs::write(
            &path,
            text.replace("\"format\": \"npy\"", "\"format\": \"hdf5\""),
        )
        .unwrap();
        assert_has(
            &err(dir.path(), None, None),
            &["unknown data format 'hdf5'", "npy, csv"],
        );
        fs::write(
            &path,
            text.replace("\"response.npy\"", "\"../response.npy\""),
        )
        .unwrap();
        assert_has(&err(dir.path(), None, None), &["not a file name"]);
    }
}
