//! Writers of the files a user opens elsewhere: `.npy` (NEP 1, C-order little-endian float64),
//! CSV, 32-bit float WAV, and pretty JSON. Each writes a whole file and names it in its errors.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use rayon::prelude::*;

use crate::float_text::push_float;
pub use crate::float_text::FloatStyle;
use crate::{write_error, Error, Result};

fn create(path: &Path) -> Result<BufWriter<File>> {
    Ok(BufWriter::with_capacity(
        1 << 20,
        File::create(path)
            .map_err(|e| Error::Write(format!("cannot create {}: {e}", path.display())))?,
    ))
}

/// The header of a version 1.0 `.npy` file holding a little-endian float64 C-order array of
/// `shape` (NEP 1): magic, version, header length, the dict, spaces and a newline padding the
/// whole to a multiple of 64 bytes.
pub(crate) fn npy_header(shape: &[usize]) -> Vec<u8> {
    npy_header_of("<f8", shape)
}

/// As [`npy_header`], for elements of numpy type `descr` (e.g. `<f4`).
pub(crate) fn npy_header_of(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    let unpadded = 10 + dict.len() + 1;
    dict.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    dict.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

/// Rows written per chunk.
const CHUNK_ROWS: usize = 8192;

/// Writes a row-major float64 matrix of `columns` columns as a C-order `.npy` array of shape
/// `(rows, columns)`.
pub fn write_npy(path: &Path, data: &[f64], columns: usize) -> Result<()> {
    let rows = data.len() / columns.max(1);
    let mut file = create(path)?;
    file.write_all(&npy_header(&[rows, columns]))
        .map_err(|e| write_error(path, e))?;
    let mut bytes = Vec::with_capacity(8 * CHUNK_ROWS);
    for chunk in data.chunks(CHUNK_ROWS) {
        bytes.clear();
        for v in chunk {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        file.write_all(&bytes).map_err(|e| write_error(path, e))?;
    }
    file.flush().map_err(|e| write_error(path, e))
}

/// Writes a table: a header row, then one row of cells per record.
pub fn write_csv_table<R, I, S>(path: &Path, header: &[&str], rows: R) -> Result<()>
where
    R: IntoIterator<Item = I>,
    I: IntoIterator<Item = S>,
    S: AsRef<[u8]>,
{
    let err = |e: csv::Error| write_error(path, e);
    let mut w = csv::Writer::from_writer(create(path)?);
    w.write_record(header).map_err(err)?;
    for r in rows {
        w.write_record(r).map_err(err)?;
    }
    w.flush().map_err(|e| write_error(path, e))
}

/// Rows of [`write_csv_floats`] formatted as one piece of work.
const FLOAT_ROWS: usize = 1 << 15;

/// Writes a table of float columns: a header row, then row `k` holding the `k`-th value of each
/// column in its style. The bytes are those [`write_csv_table`] writes given the cells
/// `format!("{v}")` ([`FloatStyle::Decimal`]) or `format!("{v:e}")` ([`FloatStyle::Exponential`]),
/// but without a string per cell, with ryu's digits, and in blocks on every core: a spectrum of
/// half a million rows takes a quarter of the time. Columns of unequal length are cut to the
/// shortest.
pub fn write_csv_floats(
    path: &Path,
    header: &[&str],
    columns: &[(&[f64], FloatStyle)],
) -> Result<()> {
    let rows = columns.iter().map(|(c, _)| c.len()).min().unwrap_or(0);
    let mut file = create(path)?;
    let mut head = csv::Writer::from_writer(Vec::new());
    head.write_record(header)
        .map_err(|e| write_error(path, e))?;
    let head = head
        .into_inner()
        .map_err(|e| write_error(path, e.into_error()))?;
    file.write_all(&head).map_err(|e| write_error(path, e))?;
    let format_rows = |text: &mut Vec<u8>, start: usize| {
        text.clear();
        let mut buffer = ryu::Buffer::new();
        for k in start..(start + FLOAT_ROWS).min(rows) {
            for (j, (column, style)) in columns.iter().enumerate() {
                if j > 0 {
                    text.push(b',');
                }
                push_float(text, column[k], *style, &mut buffer);
            }
            text.push(b'\n');
        }
    };
    // A few blocks per core at a time, the blocks' buffers reused: the text in memory stays a
    // few MB however long the table. A group is written while the next is formatted.
    let per_group = 4 * rayon::current_num_threads();
    let blocks = rows.div_ceil(FLOAT_ROWS);
    let mut formatting = vec![Vec::new(); per_group.min(blocks)];
    let mut writing = formatting.clone();
    let mut to_write = 0;
    for group in (0..blocks).step_by(per_group) {
        let count = per_group.min(blocks - group);
        let (written, ()) = rayon::join(
            || {
                writing[..to_write]
                    .iter()
                    .try_for_each(|text| file.write_all(text))
            },
            || {
                formatting[..count]
                    .par_iter_mut()
                    .enumerate()
                    .for_each(|(b, text)| format_rows(text, (group + b) * FLOAT_ROWS));
            },
        );
        written.map_err(|e| write_error(path, e))?;
        std::mem::swap(&mut formatting, &mut writing);
        to_write = count;
    }
    for text in &writing[..to_write] {
        file.write_all(text).map_err(|e| write_error(path, e))?;
    }
    file.flush().map_err(|e| write_error(path, e))
}

/// Writes one channel as mono 32-bit float WAV at `sample_rate` (an integer number of Hz).
pub fn write_wav(path: &Path, samples: impl Iterator<Item = f64>, sample_rate: f64) -> Result<()> {
    check_wav_rate(sample_rate)?;
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: sample_rate as u32,
        bits_per_sample: 32,
        sample_format: hound::SampleFormat::Float,
    };
    let mut w = hound::WavWriter::new(create(path)?, spec).map_err(|e| write_error(path, e))?;
    for s in samples {
        w.write_sample(s as f32).map_err(|e| write_error(path, e))?;
    }
    w.finalize().map_err(|e| write_error(path, e))
}

/// Checks that WAV can hold `sample_rate`: an integer number of Hz.
pub fn check_wav_rate(sample_rate: f64) -> Result<()> {
    if sample_rate.fract() != 0.0 || !(1.0..=f64::from(u32::MAX)).contains(&sample_rate) {
        return Err(Error::Write(format!(
            "--wav: WAV needs an integer sample rate, and simulation.sample_rate = {sample_rate}"
        )));
    }
    Ok(())
}

/// Writes pretty JSON followed by a newline.
pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<()> {
    let mut f = create(path)?;
    serde_json::to_writer_pretty(&mut f, value).map_err(|e| write_error(path, e))?;
    f.write_all(b"\n").map_err(|e| write_error(path, e))?;
    f.flush().map_err(|e| write_error(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_header_is_aligned_and_describes_the_array() {
        for shape in [vec![1024, 27], vec![5], vec![3, 1, 2]] {
            let h = npy_header(&shape);
            assert_eq!(h.len() % 64, 0);
            assert_eq!(&h[..8], b"\x93NUMPY\x01\x00");
            assert_eq!(u16::from_le_bytes([h[8], h[9]]) as usize, h.len() - 10);
            assert_eq!(*h.last().unwrap(), b'\n');
            let text = std::str::from_utf8(&h[10..]).unwrap();
            assert!(text.starts_with("{'descr': '<f8', 'fortran_order': False, 'shape': ("));
        }
        assert!(String::from_utf8_lossy(&npy_header(&[5])).contains("'shape': (5,)"));
    }
}
