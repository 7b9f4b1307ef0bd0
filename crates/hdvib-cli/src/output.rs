//! Output files, written so that a failed run never leaves a half-written result: everything is
//! written into a staging directory beside the target, which is renamed into place at the end.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

/// A directory being written; [`Staging::commit`] moves it to its final name.
pub struct Staging {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
}

impl Staging {
    /// Prepares to write `target`. Fails if `target` exists and is not an empty directory,
    /// unless `force` (then it is replaced on commit).
    pub fn new(target: &Path, force: bool) -> Result<Self> {
        if target.exists() {
            if !target.is_dir() {
                bail!("--out {}: exists and is not a directory", target.display());
            }
            let non_empty = fs::read_dir(target)
                .with_context(|| format!("cannot read --out directory {}", target.display()))?
                .next()
                .is_some();
            if non_empty && !force {
                bail!(
                    "--out {}: directory is not empty; choose another or pass --force to replace it",
                    target.display()
                );
            }
        }
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        fs::create_dir_all(&parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
        let name = target
            .file_name()
            .with_context(|| format!("--out {}: not a directory name", target.display()))?
            .to_string_lossy()
            .to_string();
        let staging = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if staging.exists() {
            fs::remove_dir_all(&staging).ok();
        }
        fs::create_dir(&staging).with_context(|| format!("cannot create {}", staging.display()))?;
        Ok(Staging {
            target: target.to_path_buf(),
            staging,
            committed: false,
        })
    }

    /// Path of file `name` inside the staging directory.
    pub fn path(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Moves the staging directory to the target, replacing what was there.
    pub fn commit(mut self) -> Result<()> {
        if self.target.exists() {
            let old = self.staging.with_extension("old");
            fs::rename(&self.target, &old)
                .with_context(|| format!("cannot move old {} aside", self.target.display()))?;
            fs::rename(&self.staging, &self.target)
                .with_context(|| format!("cannot move results to {}", self.target.display()))?;
            fs::remove_dir_all(&old).ok();
        } else {
            fs::rename(&self.staging, &self.target)
                .with_context(|| format!("cannot move results to {}", self.target.display()))?;
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            fs::remove_dir_all(&self.staging).ok();
        }
    }
}

fn create(path: &Path) -> Result<BufWriter<File>> {
    Ok(BufWriter::with_capacity(
        1 << 20,
        File::create(path).with_context(|| format!("cannot create {}", path.display()))?,
    ))
}

/// The header of a version 1.0 `.npy` file holding a little-endian float64 C-order array of
/// `shape` (NEP 1): magic, version, header length, the dict, spaces and a newline padding the
/// whole to a multiple of 64 bytes.
fn npy_header(shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let shape = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let mut dict = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}");
    let unpadded = 10 + dict.len() + 1;
    dict.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    dict.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

/// Writes a row-major float64 matrix of `columns` columns as a C-order `.npy` array of shape
/// `(rows, columns)`, in bulk (the data are written as their little-endian bytes).
pub fn write_npy(path: &Path, data: &[f64], columns: usize) -> Result<()> {
    let rows = data.len() / columns.max(1);
    let err = || format!("cannot write {}", path.display());
    let mut file = create(path)?;
    file.write_all(&npy_header(&[rows, columns]))
        .with_context(err)?;
    let mut bytes = Vec::with_capacity(8 * 8192);
    for chunk in data.chunks(8192) {
        bytes.clear();
        for v in chunk {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        file.write_all(&bytes).with_context(err)?;
    }
    file.flush().with_context(err)?;
    Ok(())
}

/// Writes a CSV with a header `time,<names...>`; time is `t0 + k / sample_rate` in seconds and
/// the values are in the shortest exponent form that reads back exactly.
pub fn write_csv(
    path: &Path,
    names: &[String],
    data: &[f64],
    t0: f64,
    sample_rate: f64,
) -> Result<()> {
    let mut w = csv::Writer::from_writer(create(path)?);
    let err = || format!("cannot write {}", path.display());
    let mut header = vec!["time".to_string()];
    header.extend(names.iter().cloned());
    w.write_record(&header).with_context(err)?;
    let n = names.len();
    let first = (t0 * sample_rate).round();
    let mut row: Vec<String> = Vec::with_capacity(n + 1);
    for (k, values) in data.chunks_exact(n).enumerate() {
        row.clear();
        row.push(format!("{}", (first + k as f64) / sample_rate));
        row.extend(values.iter().map(|v| format!("{v:e}")));
        w.write_record(&row).with_context(err)?;
    }
    w.flush().with_context(err)?;
    Ok(())
}

/// Writes one channel as mono 32-bit float WAV at `sample_rate` (an integer number of Hz).
pub fn write_wav(path: &Path, samples: impl Iterator<Item = f64>, sample_rate: f64) -> Result<()> {
    if sample_rate.fract() != 0.0 || sample_rate > f64::from(u32::MAX) {
        bail!("--wav: WAV needs an integer sample rate in Hz, and simulation.sample_rate = {sample_rate}");
    }
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: sample_rate as u32,
        bits_per_sample: 32,
        sample_format: hound::SampleFormat::Float,
    };
    let err = || format!("cannot write {}", path.display());
    let mut w = hound::WavWriter::new(create(path)?, spec).with_context(err)?;
    for s in samples {
        w.write_sample(s as f32).with_context(err)?;
    }
    w.finalize().with_context(err)?;
    Ok(())
}

/// Writes pretty JSON followed by a newline.
pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<()> {
    let mut f = create(path)?;
    serde_json::to_writer_pretty(&mut f, value)
        .with_context(|| format!("cannot write {}", path.display()))?;
    f.write_all(b"\n")?;
    f.flush()?;
    Ok(())
}

/// Prints `text` to standard output; a closed pipe (as in `hdvib features ... | head`) ends the
/// output quietly instead of failing.
pub fn print(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(e).context("cannot write to standard output")
        }
        _ => Ok(()),
    }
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
