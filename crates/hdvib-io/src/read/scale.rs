//! A record's stored values in its physical unit: a scale (per count, or at full scale), a
//! sensor's sensitivity, and the unit's name, given by the user or, for a WAV that hdvib wrote,
//! by the `run.json` beside it (its `wav` entry).

use std::path::Path;

use serde::Deserialize;

use super::run::{manifest_text, run_manifest};
use super::Signal;
use crate::Result;

/// How the reader coded a record's samples, which a scale per count or at full scale needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Coding {
    /// The values as stored (npy, CSV, an hdvib run's data file).
    Stored,
    /// Integer PCM of `bits` bits, read as fractions of full scale (code / 2^(bits−1)).
    Pcm {
        /// Bits per sample.
        bits: u32,
    },
    /// A float WAV: the values as stored, full scale ±1.
    FloatWav,
}

/// How the stored values become the physical quantity (the command line's `--scale`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    /// Physical units per count of integer PCM (a WAV's codes), or per stored unit of any other
    /// file (`--scale X`).
    PerCount(f64),
    /// The physical value at full scale of a WAV: ±2^(bits−1) counts of integer PCM, ±1.0 of
    /// float (`--full-scale X`).
    FullScale(f64),
}

/// A sensor's sensitivity: the volts it gives per physical unit (`--sensitivity`, e.g.
/// `100mV/g`, `0.1V/g` or `0.1`).
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// V per physical unit; positive and finite.
    pub volts_per_unit: f64,
    /// The physical unit, where the text names it (`g` of `100mV/g`).
    pub unit: Option<String>,
}

impl Sensitivity {
    /// Parses `NUMBER[mV|V][/UNIT]`: volts (or millivolts) per unit, e.g. `100mV/g`,
    /// `1.02V/(m/s^2)`, `0.1`. An error names the text and what is valid.
    pub fn parse(text: &str) -> Result<Sensitivity> {
        let bad = |why: &str| {
            read_error!(
                "--sensitivity {text:?}: {why}; expected a positive number of volts per unit, \
                 e.g. 0.1, 100mV/g or 1.02V/(m/s^2)"
            )
        };
        let (value, unit) = match text.split_once('/') {
            Some((v, u)) => (v.trim(), Some(u.trim())),
            None => (text.trim(), None),
        };
        let (number, factor) = if let Some(n) = value.strip_suffix("mV") {
            (n, 1e-3)
        } else if let Some(n) = value.strip_suffix('V') {
            (n, 1.0)
        } else {
            (value, 1.0)
        };
        let v: f64 = number.trim().parse().map_err(|_| bad("not a number"))?;
        let volts_per_unit = v * factor;
        if !(volts_per_unit.is_finite() && volts_per_unit > 0.0) {
            return Err(bad("not a positive, finite number"));
        }
        let unit = match unit {
            None => None,
            Some(u) => {
                let u = u
                    .strip_prefix('(')
                    .and_then(|u| u.strip_suffix(')'))
                    .unwrap_or(u)
                    .trim();
                if u.is_empty() {
                    return Err(bad("no unit after '/'"));
                }
                Some(u.to_string())
            }
        };
        Ok(Sensitivity {
            volts_per_unit,
            unit,
        })
    }
}

/// What the user says of a record's scale and unit (all `None`: the file's own, see
/// [`read_signal_scaled`](super::read_signal_scaled)). The physical value of a stored value `v`
/// is `v · scale / sensitivity`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scaling {
    /// The scale; `None`: the file's (for a WAV that hdvib wrote, its run.json's), else 1.
    pub scale: Option<Scale>,
    /// The sensor's sensitivity, for a record in volts (after the scale); `None`: none.
    pub sensitivity: Option<Sensitivity>,
    /// The physical unit's name (e.g. `m/s^2`, `g`, `V`); `None`: the sensitivity's, else the
    /// file's when neither scale nor sensitivity is given, else unknown.
    pub unit: Option<String>,
}

impl Scaling {
    /// Checks the values: a scale positive and finite, a unit not empty and agreeing with the
    /// sensitivity's.
    pub fn validate(&self) -> Result<()> {
        match self.scale {
            Some(Scale::PerCount(x)) if !(x.is_finite() && x > 0.0) => fail!(
                "--scale {x}: must be a positive, finite number of physical units per count \
                 (per stored value of a float file)"
            ),
            Some(Scale::FullScale(x)) if !(x.is_finite() && x > 0.0) => fail!(
                "--full-scale {x}: must be a positive, finite physical value at the WAV's full scale"
            ),
            _ => {}
        }
        if let Some(u) = &self.unit {
            if u.trim().is_empty() || u.contains(['\n', '\r']) {
                fail!("--unit {u:?}: must be a unit's name on one line, e.g. m/s^2, g or V");
            }
            if let Some(s) = self.sensitivity.as_ref().and_then(|s| s.unit.as_ref()) {
                if s != u.trim() {
                    fail!("--unit {u} disagrees with the unit of --sensitivity ({s}): give one");
                }
            }
        }
        Ok(())
    }
}

/// The `wav` entry of an hdvib run's manifest, and its channels' units.
#[derive(Deserialize)]
struct WavManifest {
    #[serde(default)]
    wav: Option<WavEntry>,
    #[serde(default)]
    channels: Vec<ChannelEntry>,
}

#[derive(Deserialize)]
struct WavEntry {
    file: String,
    channel: String,
    sample_format: String,
    #[serde(default)]
    acceleration_per_count: Option<f64>,
    #[serde(default)]
    volts_per_count: Option<f64>,
}

#[derive(Deserialize)]
struct ChannelEntry {
    name: String,
    #[serde(default)]
    unit: Option<String>,
}

/// The scale of a WAV that hdvib wrote, from the `run.json` beside it.
struct RunWavScale {
    /// Stored value (fraction of full scale for PCM) to the channel's unit, or to volts with a
    /// sensitivity.
    factor: f64,
    /// The channel's unit (m/s² for `sensor.acc`); `None` when the factor gives volts.
    unit: Option<String>,
    /// Where it came from, for the note.
    source: String,
}

/// The scale that the run.json beside the WAV `path` gives its samples (coded as `coding`), to
/// the channel's unit or, with `to_volts`, to volts; `None` if no run.json names the file.
fn run_wav_scale(path: &Path, coding: Coding, to_volts: bool) -> Result<Option<RunWavScale>> {
    let Some(manifest) = run_manifest(path) else {
        return Ok(None);
    };
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let Ok(m) = serde_json::from_str::<WavManifest>(&manifest_text(&manifest)?) else {
        return Ok(None);
    };
    let Some(w) = m.wav.filter(|w| w.file == name) else {
        return Ok(None);
    };
    let shown = manifest.display();
    let unit = m
        .channels
        .iter()
        .find(|c| c.name == w.channel)
        .and_then(|c| c.unit.clone());
    let scale = match coding {
        Coding::Pcm { bits } => {
            if w.sample_format != format!("int{bits}") {
                fail!(
                    "{}: {bits}-bit integer PCM, but {shown} says its sample_format is {}: \
                     give --scale or --full-scale",
                    path.display(),
                    w.sample_format
                );
            }
            let counts = f64::from(1u32 << (bits - 1));
            let (key, per_count, unit) = if to_volts {
                ("volts_per_count", w.volts_per_count, Some("V".to_string()))
            } else {
                ("acceleration_per_count", w.acceleration_per_count, unit)
            };
            let Some(q) = per_count.filter(|q| q.is_finite() && *q > 0.0) else {
                fail!(
                    "{shown}: wav.{key} is missing or not a positive number; give --scale or \
                     --full-scale"
                );
            };
            RunWavScale {
                factor: q * counts,
                source: format!(
                    "2^{} counts at full scale × {q:.6e} {} per count, wav.{key} of {shown}",
                    bits - 1,
                    unit.as_deref().unwrap_or("")
                ),
                unit: if to_volts { None } else { unit },
            }
        }
        _ if to_volts => fail!(
            "--sensitivity: {} is {} in {} (a float WAV, as {shown} says), not volts; \
             --sensitivity converts a record in volts",
            path.display(),
            w.channel,
            unit.as_deref().unwrap_or("its channel's unit")
        ),
        // A float WAV holds the channel as it is: the manifest gives only the unit.
        _ => RunWavScale {
            factor: 1.0,
            source: format!("a float WAV, unscaled, as {shown} says"),
            unit,
        },
    };
    Ok(Some(scale))
}

/// Brings `signal` (read from `path`, coded as `coding`) into its physical unit by `scaling`,
/// or, without a scale, by the run.json beside a WAV that hdvib wrote; adds a note saying the
/// scale applied and where it came from.
pub(super) fn apply(
    path: &Path,
    signal: &mut Signal,
    coding: Coding,
    scaling: &Scaling,
) -> Result<()> {
    let shown = path.display();
    let volts = scaling.sensitivity.is_some();
    let from_run = match (scaling.scale, coding) {
        (None, Coding::Pcm { .. } | Coding::FloatWav) => run_wav_scale(path, coding, volts)?,
        _ => None,
    };
    let (factor, source) = match (scaling.scale, coding) {
        (Some(Scale::PerCount(x)), Coding::Pcm { bits }) => (
            x * f64::from(1u32 << (bits - 1)),
            Some(format!(
                "2^{} counts at full scale × --scale {} per count",
                bits - 1,
                factor_text(x)
            )),
        ),
        (Some(Scale::PerCount(x)), _) => (
            x,
            Some(format!("--scale {} per stored value", factor_text(x))),
        ),
        (Some(Scale::FullScale(x)), Coding::Pcm { .. } | Coding::FloatWav) => (
            x,
            Some(format!("--full-scale {} at full scale", factor_text(x))),
        ),
        (Some(Scale::FullScale(x)), Coding::Stored) => fail!(
            "--full-scale {x}: {shown} is not a WAV file, its values have no full scale; give \
             --scale (physical units per stored value)"
        ),
        (None, _) => match &from_run {
            Some(r) => (r.factor, Some(r.source.clone())),
            None => (1.0, None),
        },
    };
    if volts && scaling.scale.is_none() && from_run.is_none() {
        if let Some(u) = signal.unit.as_deref().filter(|u| *u != "V") {
            fail!(
                "--sensitivity: {shown} ({}) is in {u}, not volts; --sensitivity converts a \
                 record in volts (give --scale to bring it to volts first)",
                signal.channel
            );
        }
    }
    let sensitivity = scaling
        .sensitivity
        .as_ref()
        .map_or(1.0, |s| s.volts_per_unit);
    let total = factor / sensitivity;
    let unit = match (
        &scaling.unit,
        &scaling.sensitivity,
        scaling.scale,
        &from_run,
    ) {
        (Some(u), ..) => Some(u.trim().to_string()),
        (None, Some(s), ..) => s.unit.clone(),
        (None, None, None, Some(r)) => r.unit.clone(),
        (None, None, None, None) => signal.unit.clone(),
        (None, None, Some(_), _) => None,
    };
    if total != 1.0 {
        signal.samples.iter_mut().for_each(|v| *v *= total);
    }
    if source.is_some() || volts {
        let mut steps: Vec<String> = source.into_iter().collect();
        let unit = unit.as_deref().unwrap_or("a unit not named (give --unit)");
        if let Some(s) = &scaling.sensitivity {
            let per = s
                .unit
                .as_deref()
                .or(scaling.unit.as_deref())
                .unwrap_or("unit");
            steps.push(format!(
                "÷ --sensitivity {} V per {per}",
                factor_text(s.volts_per_unit)
            ));
        }
        let factor = if total == 1.0 {
            String::new()
        } else {
            format!(": × {total:.6e}")
        };
        signal
            .notes
            .push(format!("read in {unit}{factor} ({})", steps.join("; ")));
    }
    signal.unit = unit;
    Ok(())
}

/// A factor for a note: plain between 1e-3 and 1e6, else in exponent form.
fn factor_text(x: f64) -> String {
    if (1e-3..1e6).contains(&x) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::read::read_signal_scaled;
    use crate::read::tests::assert_has;

    /// An int16 mono WAV of `codes` at 1000 Hz in `dir`.
    fn int16_wav(dir: &Path, name: &str, codes: &[i16]) -> std::path::PathBuf {
        let path = dir.join(name);
        let spec = hound::WavSpec {
            channels: 1,
            sample_rate: 1000,
            bits_per_sample: 16,
            sample_format: hound::SampleFormat::Int,
        };
        let mut w = hound::WavWriter::create(&path, spec).unwrap();
        for &c in codes {
            w.write_sample(c).unwrap();
        }
        w.finalize().unwrap();
        path
    }

    fn scaled(path: &Path, scaling: Scaling) -> Result<Signal> {
        read_signal_scaled(path, None, None, &scaling)
    }

    #[test]
    fn sensitivity_text() {
        let s = Sensitivity::parse("100mV/g").unwrap();
        assert_eq!((s.volts_per_unit, s.unit.as_deref()), (0.1, Some("g")));
        let s = Sensitivity::parse("1.02V/(m/s^2)").unwrap();
        assert_eq!((s.volts_per_unit, s.unit.as_deref()), (1.02, Some("m/s^2")));
        let s = Sensitivity::parse(" 0.5 ").unwrap();
        assert_eq!((s.volts_per_unit, s.unit), (0.5, None));
        for bad in ["0", "-1", "nan", "inf", "abc", "1V/", "mV/g", "-5mV/g"] {
            let e = format!("{}", Sensitivity::parse(bad).unwrap_err());
            assert_has(&e, &[&format!("--sensitivity {bad:?}"), "volts per unit"]);
        }
    }

    /// Per count, at full scale, with a sensitivity: code · scale / sensitivity exactly as the
    /// arithmetic says; the unit from --unit or the sensitivity; a note for each.
    #[test]
    fn pcm_scales() {
        let dir = tempfile::tempdir().unwrap();
        let codes = [0i16, 1, -1, 1000, -32768, 32767];
        let path = int16_wav(dir.path(), "x.wav", &codes);
        let plain = scaled(&path, Scaling::default()).unwrap();
        let want: Vec<f64> = codes.iter().map(|&c| f64::from(c) / 32768.0).collect();
        assert_eq!(plain.samples, want);
        assert!(plain.notes.is_empty() && plain.unit.is_none());

        let per_count = Scaling {
            scale: Some(Scale::PerCount(0.25)),
            unit: Some("V".into()),
            ..Default::default()
        };
        let s = scaled(&path, per_count.clone()).unwrap();
        let want: Vec<f64> = codes.iter().map(|&c| f64::from(c) * 0.25).collect();
        assert_eq!(s.samples, want);
        assert_eq!(s.unit.as_deref(), Some("V"));
        assert_has(
            &s.notes[0],
            &["read in V", "2^15 counts", "--scale 0.25 per count"],
        );

        let full = Scaling {
            scale: Some(Scale::FullScale(10.0)),
            sensitivity: Some(Sensitivity::parse("100mV/g").unwrap()),
            ..Default::default()
        };
        let s = scaled(&path, full).unwrap();
        for (v, &c) in s.samples.iter().zip(&codes) {
            let want = f64::from(c) / 32768.0 * 10.0 / 0.1;
            assert!((v - want).abs() <= 1e-12 * want.abs(), "{v} vs {want}");
        }
        assert_eq!(s.unit.as_deref(), Some("g"));
        assert_has(
            &s.notes[0],
            &["read in g", "--full-scale 10", "--sensitivity 0.1 V per g"],
        );

        // A scale of a float file is per stored value; a full scale is refused.
        let npy = dir.path().join("x.npy");
        crate::write::write_npy(&npy, &[1.0, -2.0], 1).unwrap();
        let read = |s: Scaling| read_signal_scaled(&npy, None, Some(10.0), &s);
        let s = read(Scaling {
            scale: Some(Scale::PerCount(3.0)),
            ..Default::default()
        })
        .unwrap();
        assert_eq!(s.samples, [3.0, -6.0]);
        let e = read(Scaling {
            scale: Some(Scale::FullScale(3.0)),
            ..Default::default()
        })
        .unwrap_err()
        .to_string();
        assert_has(&e, &["--full-scale 3", "not a WAV file", "--scale"]);
        for x in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = read(Scaling {
                scale: Some(Scale::PerCount(x)),
                ..Default::default()
            })
            .unwrap_err()
            .to_string();
            assert_has(&e, &[&format!("--scale {x}"), "positive, finite"]);
        }
    }

    /// A run.json beside a WAV scales it only if it names the file, and by its sample format.
    #[test]
    fn run_json_beside_a_wav() {
        let dir = tempfile::tempdir().unwrap();
        let path = int16_wav(dir.path(), "sensor.acc.wav", &[0, 100, -100]);
        let manifest = |file: &str, format: &str| {
            let m = serde_json::json!({
                "channels": [{"name": "sensor.acc", "unit": "m/s^2"}],
                "wav": {"file": file, "channel": "sensor.acc", "sample_format": format,
                        "acceleration_per_count": 0.5, "volts_per_count": 0.25},
                "files": [{"name": file}],
            });
            crate::write::write_json(&dir.path().join("run.json"), &m).unwrap();
        };
        manifest("other.wav", "int16");
        let s = scaled(&path, Scaling::default()).unwrap();
        assert_eq!(s.samples, [0.0, 100.0 / 32768.0, -100.0 / 32768.0]);
        assert!(s.unit.is_none());
        manifest("sensor.acc.wav", "int16");
        let s = scaled(&path, Scaling::default()).unwrap();
        assert_eq!(s.samples, [0.0, 50.0, -50.0]);
        assert_eq!(s.unit.as_deref(), Some("m/s^2"));
        assert_has(
            &s.notes[0],
            &["read in m/s^2", "wav.acceleration_per_count", "run.json"],
        );
        // With a sensitivity, the run's volts per count.
        let s = scaled(
            &path,
            Scaling {
                sensitivity: Some(Sensitivity::parse("0.5V/g").unwrap()),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(s.samples, [0.0, 50.0, -50.0]);
        assert_eq!(s.unit.as_deref(), Some("g"));
        assert_has(&s.notes[0], &["wav.volts_per_count"]);
        manifest("sensor.acc.wav", "int24");
        let e = scaled(&path, Scaling::default()).unwrap_err().to_string();
        assert_has(
            &e,
            &["16-bit integer PCM", "sample_format is int24", "--scale"],
        );
    }
}
