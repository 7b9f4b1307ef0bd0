//! hdvib runs: a run directory or its `run.json` manifest, read as a signal (one of its
//! channels) or for the config it recorded.

use std::io;
use std::path::{Component, Path, PathBuf};

use serde::Deserialize;

use super::csv::csv_column;
use super::npy::npy_column;
use super::{finish, Signal};
use crate::text::{read_text, CONFIG_TEXT_LIMIT, TABLE_TEXT_LIMIT};
use crate::Result;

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

/// The text of the manifest `path` (a run's `run.json`), refusing an empty file.
pub(super) fn manifest_text(path: &Path) -> Result<String> {
    let shown = path.display();
    let text = read_text(path, TABLE_TEXT_LIMIT).map_err(|e| match e.kind() {
        io::ErrorKind::NotFound => read_error!("{shown}: no such file"),
        _ => read_error!("{shown}: cannot read: {e}"),
    })?;
    if text.is_empty() {
        fail!("{shown}: empty file");
    }
    Ok(text)
}

/// The config of an hdvib run (`DIR` or `DIR/run.json`: its recorded `config`), or `None` if
/// `path` is not a run (another signal file). The config is checked as a config file is
/// ([`hdvib::config::validate`]): a manifest edited or written by hand (an orbit whose pitch is
/// below its ball, 10,000 faults) is a one-line error naming the manifest and the key.
///
/// A file that a run wrote (its `yf.acc.wav`, its `response.npy`) is of that run: see
/// [`run_manifest`].
pub fn run_config(path: &Path) -> Result<Option<hdvib::Config>> {
    let Some(manifest) = run_manifest(path) else {
        return Ok(None);
    };
    let shown = manifest.display();
    let text = manifest_text(&manifest)?;
    #[derive(Deserialize)]
    struct WithConfig {
        config: hdvib::Config,
    }
    let m: WithConfig = serde_json::from_str(&text)
        .map_err(|e| read_error!("{shown}: not an hdvib run manifest with a config: {e}"))?;
    hdvib::config::validate(&m.config).map_err(|e| read_error!("{shown}: its config: {e}"))?;
    Ok(Some(m.config))
}

/// The manifest of the hdvib run that `path` is or belongs to: `DIR/run.json` for a run
/// directory, `path` itself for a `.json` file, and for any other file the `run.json` beside it
/// when that manifest names the file (its `data`, its `wav.file` or one of its `files`); `None`
/// if there is no such manifest (or the one beside the file is not JSON, or does not name it).
pub fn run_manifest(path: &Path) -> Option<PathBuf> {
    let manifest = if path.is_dir() {
        path.join("run.json")
    } else if path.extension().and_then(|e| e.to_str()) == Some("json") {
        path.to_path_buf()
    } else {
        let name = path.file_name()?.to_str()?;
        let beside = path.parent().unwrap_or(Path::new("")).join("run.json");
        let text = manifest_text(&beside).ok()?;
        let m: serde_json::Value = serde_json::from_str(&text).ok()?;
        let names = m
            .get("data")
            .into_iter()
            .chain(m.pointer("/wav/file"))
            .chain(
                m.get("files")
                    .and_then(|f| f.as_array())
                    .into_iter()
                    .flatten()
                    .filter_map(|f| f.get("name")),
            );
        let listed = names.filter_map(|n| n.as_str()).any(|n| n == name);
        if !listed || !beside.is_file() {
            return None;
        }
        beside
    };
    manifest.is_file().then_some(manifest)
}

/// A drive's config from `path`: an hdvib run (its directory or run.json: the config it
/// recorded) or a TOML config laid over the `exp1` preset (as `--config` reads one), validated.
pub fn config_of(path: &Path) -> Result<hdvib::Config> {
    if let Some(c) = run_config(path)? {
        return Ok(c);
    }
    let shown = path.display();
    let text = read_text(path, CONFIG_TEXT_LIMIT).map_err(|e| match e.kind() {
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

/// Channel `channel` of the run whose manifest is `manifest_path`, as
/// [`read_signal`](super::read_signal) reads it.
pub(super) fn read_run(
    manifest_path: &Path,
    channel: Option<&str>,
    sample_rate: Option<f64>,
) -> Result<Signal> {
    let shown = manifest_path.display();
    let text = manifest_text(manifest_path)?;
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

#[cfg(test)]
mod tests {
    use crate::read::read_signal;
    use crate::read::tests::{assert_has, err, temp_file};
    use std::fs;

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
