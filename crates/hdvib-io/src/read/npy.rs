//! `.npy` arrays: one column of a 1-D or 2-D array of floats or integers, in C or Fortran
//! order, read a block (or a thread's share of the rows) at a time.

use std::fs::File;
use std::io::{self, BufReader, Read, Seek, SeekFrom};
use std::path::Path;

use npyz::{Endianness, TypeChar};

use super::npy_header::{parse_header, Descr, HeaderError};

use super::{finish, open_nonempty, pick_index, Signal};
use crate::Result;

/// A `.npy` file's column `channel` as a signal at `sample_rate` (which it needs: the file has
/// none), as [`read_signal`](super::read_signal) reads it.
pub(super) fn read_npy(
    path: &Path,
    channel: Option<&str>,
    sample_rate: Option<f64>,
) -> Result<Signal> {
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
pub(super) struct NpyColumn {
    pub(super) samples: Vec<f64>,
    column: usize,
    pub(super) columns: usize,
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
pub(super) fn npy_column(path: &Path, channel: Option<&str>) -> Result<NpyColumn> {
    let shown = path.display();
    let (file, file_len) = open_nonempty(path)?;
    let mut reader = BufReader::new(file);
    let (header, data_start) = read_header(path, &mut reader)?;
    let shape = header.shape;
    let (rows, cols) = match shape.as_slice() {
        [n] => (*n, 1),
        [n, m] => (*n, *m),
        _ => fail!(
            "{shown}: array of shape {}; expected 1-D (samples) or 2-D (samples, channels)",
            fmt_shape(&shape)
        ),
    };
    let ts = match &header.descr {
        Descr::Plain(ts) => ts,
        Descr::Other(what) => {
            fail!("{shown}: unsupported dtype {what}; supported: float64, float32 and integers")
        }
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
    let fortran = header.fortran;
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

/// Reads and parses the `.npy` header (magic, version, length and the dict: see
/// [`parse_header`], linear in the header's length) of a file opened at its start; returns it
/// with where the data start, the reader left there.
fn read_header(
    path: &Path,
    reader: &mut BufReader<File>,
) -> Result<(super::npy_header::Header, u64)> {
    let shown = path.display();
    let mut pre = [0u8; 10];
    if reader.read_exact(&mut pre).is_err() || &pre[..6] != b"\x93NUMPY" {
        fail!("{shown}: not a valid .npy file: no \\x93NUMPY header");
    }
    let (len, start) = match pre[6] {
        1 => (u64::from(u16::from_le_bytes([pre[8], pre[9]])), 10),
        2 | 3 => {
            let mut rest = [0u8; 2];
            if reader.read_exact(&mut rest).is_err() {
                fail!("{shown}: truncated .npy header");
            }
            let len = u32::from_le_bytes([pre[8], pre[9], rest[0], rest[1]]);
            (u64::from(len), 12)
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
    match parse_header(&String::from_utf8_lossy(&text)) {
        Ok(header) => Ok((header, start + len)),
        Err(HeaderError::Invalid(why)) => fail!("{shown}: not a valid .npy file: {why}"),
        Err(HeaderError::TooLarge(shape)) => {
            fail!("{shown}: corrupt .npy header: shape {shape} is too large")
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::read::read_signal;
    use crate::read::tests::{
        assert_has, close, err, fixture_err, read, sine, temp_file, truncated,
    };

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

    /// A 208-byte file whose header nests brackets 30 deep (npyz's parser took time exponential
    /// in the depth: 22 took 17 s, 24 never ended) is refused at once; so is an unclosed one.
    #[test]
    fn npy_deeply_nested_header_is_refused() {
        for (open, close) in [("[", "]"), ("(", ")"), ("{'a': ", "}"), ("[", "")] {
            let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
            let text = format!(
                "{{'descr': {}'<f8'{}, 'fortran_order': False, 'shape': (3,), }}\n",
                open.repeat(30),
                close.repeat(30)
            );
            bytes.extend_from_slice(&(text.len() as u16).to_le_bytes());
            bytes.extend_from_slice(text.as_bytes());
            bytes.extend_from_slice(&[0; 24]);
            let (_d, p) = temp_file("deep.npy", &bytes);
            assert_has(
                &err(&p, None, Some(1.0)),
                &[
                    "deep.npy",
                    "not a valid .npy file",
                    "nest more than 16 deep",
                ],
            );
        }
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
}
