//! A fit's spec (`hdvib fit SPEC`): the base model, the records, the parameters and the
//! objective, parsed from TOML (docs/model.md §16; every key in docs/calibration.md).

use toml::{Table, Value};

use super::FitError;
use crate::parameters::Preset;
use crate::sweep::spec::syntax_message;

/// The top-level keys of a spec.
const KEYS: [&str; 8] = [
    "base",
    "set",
    "records",
    "params",
    "objective",
    "starts",
    "seed",
    "max_evaluations",
];
/// The keys of a `[[records]]` entry.
const RECORD_KEYS: [&str; 10] = [
    "path",
    "channel",
    "column",
    "rpm",
    "set",
    "fs",
    "scale",
    "full_scale",
    "sensitivity",
    "unit",
];
/// The keys of a `[params]` entry.
const PARAM_KEYS: [&str; 4] = ["min", "max", "scale", "start"];
/// The keys of `[objective]`.
const OBJECTIVE_KEYS: [&str; 8] = [
    "lines",
    "max_order",
    "sidebands",
    "mesh_harmonics",
    "max_hz",
    "min_snr",
    "model_sigma_db",
    "bands",
];
/// Most records a spec may list.
pub const MAX_RECORDS: usize = 64;
/// Most parameters a spec may fit.
pub const MAX_PARAMS: usize = 32;
/// Most starts of the multi-start search.
pub const MAX_STARTS: usize = 256;

/// The model a fit starts from.
#[derive(Debug, Clone, PartialEq)]
pub enum Base {
    /// A preset by name (`base = "exp1"`).
    Preset(Preset),
    /// A TOML config laid over the exp1 preset, as written (relative to the spec); reading it
    /// is the caller's.
    File(String),
}

/// The speed of a record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RpmSpec {
    /// Given, input rpm.
    Given(f64),
    /// Estimated from the record's own carrier lines (`rpm = "estimate"`).
    Estimate,
}

/// How a stored record becomes a physical signal: the keys `read` takes as flags
/// (`--fs`, `--scale`, `--full-scale`, `--sensitivity`, `--unit`); applying them is the I/O
/// layer's.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordUnits {
    /// Sample rate, Hz, for a file that does not store one (`fs`).
    pub sample_rate: Option<f64>,
    /// Units per stored value or count (`scale`).
    pub scale: Option<f64>,
    /// A WAV's full scale in units (`full_scale`).
    pub full_scale: Option<f64>,
    /// The sensor's sensitivity, V per unit (`sensitivity`).
    pub sensitivity: Option<f64>,
    /// The unit of the values once scaled (`unit`, e.g. `"m/s^2"`, `"g"`).
    pub unit: Option<String>,
}

/// One `[[records]]` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordSpec {
    /// The file, as written (relative to the spec).
    pub path: String,
    /// The channel it holds, e.g. `"sensor.acc"`, `"yf.acc"`.
    pub channel: String,
    /// Which of the file's columns holds it, as `read --channel` takes it (a CSV column's name
    /// or a 0-based index; default: the channel's name in an hdvib run, else the first).
    pub column: Option<String>,
    /// Its input speed.
    pub rpm: RpmSpec,
    /// Config keys of this record's operating point (`set = { "operation.load_torque" = 12.0 }`).
    pub set: Vec<(String, Value)>,
    /// How its stored values become the channel's unit.
    pub units: RecordUnits,
}

/// How a parameter is scaled for the search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// `u = (p − min)/(max − min)`.
    Linear,
    /// `u = ln(p/min)/ln(max/min)` (needs `min > 0`).
    Log,
}

/// One `[params]` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// The config key, dotted, with an element index for a list: `mesh.stiffness`,
    /// `installation_error.flexspline[0]`.
    pub key: String,
    /// Lower bound, in the key's unit.
    pub min: f64,
    /// Upper bound (> min).
    pub max: f64,
    /// Scale of the search (default `log` for a stiffness, else `linear`).
    pub scale: Scale,
    /// Start value (default: the base model's value).
    pub start: Option<f64>,
}

/// A band whose RMS is matched (`[[objective.bands]]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandSpec {
    /// Lower edge, Hz.
    pub low_hz: f64,
    /// Upper edge, Hz (> low_hz).
    pub high_hz: f64,
    /// The standard deviation of its level, dB (default 0.5).
    pub sigma_db: f64,
}

/// `[objective]`: which features are matched.
#[derive(Debug, Clone, PartialEq)]
pub struct Objective {
    /// Match the carrier lines (default true).
    pub lines: bool,
    /// Highest order of fn of the carriers and odd orders (default 20).
    pub max_order: u32,
    /// Sidebands `k` around each carrier (default 4).
    pub sidebands: u32,
    /// Harmonics of the meshing frequency (default 0: the model's mesh stiffness has no
    /// tooth-passing term, so it predicts no mesh line).
    pub mesh_harmonics: u32,
    /// Lines above this frequency are left out, Hz (default: 0.8 × the anti-alias cutoff, or
    /// 0.8 × Nyquist for a channel of the model itself).
    pub max_hz: Option<f64>,
    /// A line whose measured amplitude is below `min_snr` noise standard deviations is an
    /// upper bound (default 3).
    pub min_snr: f64,
    /// The model's own error per line, dB, added in quadrature to the noise's (default 0).
    pub model_sigma_db: f64,
    /// Bands whose RMS is matched (default none).
    pub bands: Vec<BandSpec>,
}

impl Default for Objective {
    fn default() -> Self {
        Objective {
            lines: true,
            max_order: 20,
            sidebands: 4,
            mesh_harmonics: 0,
            max_hz: None,
            min_snr: 3.0,
            model_sigma_db: 0.0,
            bands: Vec::new(),
        }
    }
}

/// A parsed fit spec ([`FitSpec::parse`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FitSpec {
    /// Where the spec came from (a file name), for error messages.
    pub source_name: String,
    /// The base model (`base`, default `"exp1"`).
    pub base: Base,
    /// Config keys set for every record (`set`), in order.
    pub set: Vec<(String, Value)>,
    /// The records (`[[records]]`, at least one).
    pub records: Vec<RecordSpec>,
    /// The fitted parameters (`[params]`, at least one), in the order written.
    pub params: Vec<ParamSpec>,
    /// `[objective]`.
    pub objective: Objective,
    /// Starts of the multi-start search, the first at the start values (`starts`, default 4).
    pub starts: usize,
    /// Seed of the Latin hypercube of the other starts (`seed`, default 1).
    pub seed: u64,
    /// Most evaluations of the residuals per start (`max_evaluations`, default 100).
    pub max_evaluations: usize,
}

fn number(v: &Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// Whether `key` names a stiffness (searched on a log scale by default).
pub fn is_stiffness_key(key: &str) -> bool {
    let bare = key.split('[').next().unwrap_or(key);
    bare.contains("stiffness")
        || bare.starts_with("rollers.x.")
        || bare.starts_with("rollers.y.")
        || bare.starts_with("rollers.tau.")
}

struct Source<'a>(&'a str);

impl Source<'_> {
    fn err(&self, key: &str, message: impl Into<String>) -> FitError {
        FitError::Spec {
            source_name: self.0.to_string(),
            key: key.to_string(),
            message: message.into(),
        }
    }

    fn finite(&self, key: &str, v: &Value, what: &str) -> Result<f64, FitError> {
        number(v)
            .filter(|x| x.is_finite())
            .ok_or_else(|| self.err(key, format!("must be a finite number ({what})")))
    }

    fn positive(&self, key: &str, v: &Value, what: &str) -> Result<f64, FitError> {
        let x = self.finite(key, v, what)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(self.err(key, format!("must be > 0 ({what}); got {x}")))
        }
    }

    fn count(&self, key: &str, v: &Value, low: i64, high: i64) -> Result<i64, FitError> {
        match v.as_integer() {
            Some(i) if (low..=high).contains(&i) => Ok(i),
            _ => Err(self.err(key, format!("must be a whole number from {low} to {high}"))),
        }
    }

    fn set(&self, key: &str, v: &Value) -> Result<Vec<(String, Value)>, FitError> {
        let t = v.as_table().ok_or_else(|| {
            self.err(
                key,
                "must be a table of config keys, e.g. { \"operation.load_torque\" = 12.0 }",
            )
        })?;
        Ok(t.iter().map(|(k, v)| (k.clone(), v.clone())).collect())
    }

    fn unknown(&self, table: &Table, prefix: &str, allowed: &[&str]) -> Result<(), FitError> {
        match table.keys().find(|k| !allowed.contains(&k.as_str())) {
            Some(k) => Err(self.err(
                &format!("{prefix}{k}"),
                format!("unknown key; expected one of {}", allowed.join(", ")),
            )),
            None => Ok(()),
        }
    }
}

impl FitSpec {
    /// Parses a spec's TOML text. Errors name the spec (`source_name`), the key and what is
    /// valid; the config keys themselves are checked against the model by
    /// [`super::FitProblem::new`].
    pub fn parse(source_name: &str, text: &str) -> Result<FitSpec, FitError> {
        let s = Source(source_name);
        let spec: Table = text
            .parse()
            .map_err(|e: toml::de::Error| s.err("", syntax_message(text, &e)))?;
        s.unknown(&spec, "", &KEYS)?;
        let base = match spec.get("base") {
            None => Base::Preset(Preset::Exp1),
            Some(Value::String(name)) => match Preset::from_name(name) {
                Ok(p) => Base::Preset(p),
                Err(_) if name.ends_with(".toml") => Base::File(name.clone()),
                Err(e) => {
                    return Err(s.err(
                        "base",
                        format!("{e}; or the path of a TOML config ending in .toml"),
                    ))
                }
            },
            Some(_) => {
                return Err(s.err(
                    "base",
                    "must be a preset name (\"exp1\") or a config path (\"drive.toml\")",
                ))
            }
        };
        let set = match spec.get("set") {
            None => Vec::new(),
            Some(v) => s.set("set", v)?,
        };
        let records = match spec.get("records") {
            Some(Value::Array(items)) if !items.is_empty() => items,
            _ => {
                return Err(s.err(
                    "records",
                    "a spec needs at least one [[records]] entry with path, channel and rpm",
                ))
            }
        };
        if records.len() > MAX_RECORDS {
            return Err(s.err(
                "records",
                format!("at most {MAX_RECORDS} records; got {}", records.len()),
            ));
        }
        let records = records
            .iter()
            .enumerate()
            .map(|(i, r)| parse_record(&s, i, r))
            .collect::<Result<Vec<_>, _>>()?;
        let params = match spec.get("params") {
            Some(Value::Table(t)) if !t.is_empty() => t,
            _ => {
                return Err(s.err(
                    "params",
                    "a spec needs a [params] table of the keys to fit, e.g. \
                     \"mesh.stiffness\" = { min = 1e5, max = 1e6 }",
                ))
            }
        };
        if params.len() > MAX_PARAMS {
            return Err(s.err(
                "params",
                format!("at most {MAX_PARAMS} parameters; got {}", params.len()),
            ));
        }
        let params = params
            .iter()
            .map(|(k, v)| parse_param(&s, k, v))
            .collect::<Result<Vec<_>, _>>()?;
        let objective = match spec.get("objective") {
            None => Objective::default(),
            Some(Value::Table(t)) => parse_objective(&s, t)?,
            Some(_) => return Err(s.err("objective", "must be a table ([objective])")),
        };
        let starts = match spec.get("starts") {
            None => 4,
            Some(v) => s.count("starts", v, 1, MAX_STARTS as i64)? as usize,
        };
        let seed = match spec.get("seed") {
            None => 1,
            Some(v) => s.count("seed", v, 0, i64::MAX)? as u64,
        };
        let max_evaluations = match spec.get("max_evaluations") {
            None => 100,
            Some(v) => s.count("max_evaluations", v, 1, 100_000)? as usize,
        };
        if objective.bands.is_empty() && !objective.lines {
            return Err(s.err(
                "objective",
                "matches nothing: set lines = true or give [[objective.bands]]",
            ));
        }
        Ok(FitSpec {
            source_name: source_name.to_string(),
            base,
            set,
            records,
            params,
            objective,
            starts,
            seed,
            max_evaluations,
        })
    }
}

fn parse_record(s: &Source<'_>, i: usize, r: &Value) -> Result<RecordSpec, FitError> {
    let at = |k: &str| format!("records[{i}].{k}");
    let t = r
        .as_table()
        .ok_or_else(|| s.err(&format!("records[{i}]"), "must be a table ([[records]])"))?;
    s.unknown(t, &format!("records[{i}]."), &RECORD_KEYS)?;
    let text = |k: &str| -> Result<Option<String>, FitError> {
        match t.get(k) {
            None => Ok(None),
            Some(Value::String(v)) if !v.is_empty() => Ok(Some(v.clone())),
            Some(_) => Err(s.err(&at(k), "must be a non-empty string")),
        }
    };
    let path = text("path")?.ok_or_else(|| s.err(&at("path"), "missing: the record's file"))?;
    let channel = text("channel")?.ok_or_else(|| {
        s.err(
            &at("channel"),
            "missing: the channel the record holds, e.g. \"sensor.acc\"",
        )
    })?;
    let column = match t.get("column") {
        None => None,
        Some(Value::String(v)) if !v.is_empty() => Some(v.clone()),
        Some(Value::Integer(i)) if *i >= 0 => Some(i.to_string()),
        Some(_) => return Err(s.err(&at("column"), "must be a column's name or a 0-based index")),
    };
    let rpm = match t.get("rpm") {
        None => {
            return Err(s.err(
                &at("rpm"),
                "missing: the input speed in rpm, or \"estimate\"",
            ))
        }
        Some(Value::String(v)) if v == "estimate" => RpmSpec::Estimate,
        Some(v) => RpmSpec::Given(s.positive(&at("rpm"), v, "input rpm, or \"estimate\"")?),
    };
    let set = match t.get("set") {
        None => Vec::new(),
        Some(v) => s.set(&at("set"), v)?,
    };
    let opt = |k: &str, what: &str| -> Result<Option<f64>, FitError> {
        t.get(k).map(|v| s.positive(&at(k), v, what)).transpose()
    };
    let units = RecordUnits {
        sample_rate: opt("fs", "Hz")?,
        scale: opt("scale", "units per stored value")?,
        full_scale: opt("full_scale", "units at a WAV's full scale")?,
        sensitivity: opt("sensitivity", "V per unit")?,
        unit: text("unit")?,
    };
    Ok(RecordSpec {
        path,
        channel,
        column,
        rpm,
        set,
        units,
    })
}

fn parse_param(s: &Source<'_>, key: &str, v: &Value) -> Result<ParamSpec, FitError> {
    let at = |k: &str| format!("params.\"{key}\".{k}");
    let t = v.as_table().ok_or_else(|| {
        s.err(
            &format!("params.\"{key}\""),
            "must be a table, e.g. { min = 1e5, max = 1e6, scale = \"log\" }",
        )
    })?;
    s.unknown(t, &format!("params.\"{key}\"."), &PARAM_KEYS)?;
    let bound = |k: &str| -> Result<f64, FitError> {
        let v = t
            .get(k)
            .ok_or_else(|| s.err(&at(k), "missing: the parameter's bounds"))?;
        s.finite(&at(k), v, "a bound in the key's unit")
    };
    let (min, max) = (bound("min")?, bound("max")?);
    if min >= max {
        return Err(s.err(&at("min"), format!("min = {min} must be below max = {max}")));
    }
    let scale = match t.get("scale") {
        None if is_stiffness_key(key) && min > 0.0 => Scale::Log,
        None => Scale::Linear,
        Some(Value::String(v)) if v == "linear" => Scale::Linear,
        Some(Value::String(v)) if v == "log" => Scale::Log,
        Some(_) => return Err(s.err(&at("scale"), "must be \"linear\" or \"log\"")),
    };
    if scale == Scale::Log && min <= 0.0 {
        return Err(s.err(
            &at("scale"),
            format!("\"log\" needs min > 0; got min = {min}"),
        ));
    }
    let start = t
        .get("start")
        .map(|v| s.finite(&at("start"), v, "the start value"))
        .transpose()?;
    if let Some(x) = start {
        if !(min..=max).contains(&x) {
            return Err(s.err(
                &at("start"),
                format!("start = {x} lies outside [min, max] = [{min}, {max}]"),
            ));
        }
    }
    Ok(ParamSpec {
        key: key.to_string(),
        min,
        max,
        scale,
        start,
    })
}

fn parse_objective(s: &Source<'_>, t: &Table) -> Result<Objective, FitError> {
    s.unknown(t, "objective.", &OBJECTIVE_KEYS)?;
    let mut o = Objective::default();
    let at = |k: &str| format!("objective.{k}");
    if let Some(v) = t.get("lines") {
        o.lines = v
            .as_bool()
            .ok_or_else(|| s.err(&at("lines"), "must be true or false"))?;
    }
    if let Some(v) = t.get("max_order") {
        o.max_order = s.count(&at("max_order"), v, 1, 1000)? as u32;
    }
    if let Some(v) = t.get("sidebands") {
        o.sidebands = s.count(&at("sidebands"), v, 0, 100)? as u32;
    }
    if let Some(v) = t.get("mesh_harmonics") {
        o.mesh_harmonics = s.count(&at("mesh_harmonics"), v, 0, 100)? as u32;
    }
    if let Some(v) = t.get("max_hz") {
        o.max_hz = Some(s.positive(&at("max_hz"), v, "Hz")?);
    }
    if let Some(v) = t.get("min_snr") {
        o.min_snr = s.positive(&at("min_snr"), v, "noise standard deviations")?;
    }
    if let Some(v) = t.get("model_sigma_db") {
        let x = s.finite(&at("model_sigma_db"), v, "dB")?;
        if x < 0.0 {
            return Err(s.err(&at("model_sigma_db"), "must be >= 0 dB"));
        }
        o.model_sigma_db = x;
    }
    if let Some(v) = t.get("bands") {
        let items = v
            .as_array()
            .ok_or_else(|| s.err(&at("bands"), "must be a list of [[objective.bands]]"))?;
        for (i, b) in items.iter().enumerate() {
            let key = |k: &str| format!("objective.bands[{i}].{k}");
            let bt = b
                .as_table()
                .ok_or_else(|| s.err(&format!("objective.bands[{i}]"), "must be a table"))?;
            s.unknown(
                bt,
                &format!("objective.bands[{i}]."),
                &["low_hz", "high_hz", "sigma_db"],
            )?;
            let get = |k: &str| {
                bt.get(k)
                    .ok_or_else(|| s.err(&key(k), "missing (Hz)"))
                    .and_then(|v| s.finite(&key(k), v, "Hz"))
            };
            let (low_hz, high_hz) = (get("low_hz")?, get("high_hz")?);
            if !(low_hz >= 0.0 && high_hz > low_hz) {
                return Err(s.err(
                    &key("low_hz"),
                    format!("needs 0 <= low_hz < high_hz; got [{low_hz}, {high_hz}]"),
                ));
            }
            let sigma_db = match bt.get("sigma_db") {
                None => 0.5,
                Some(v) => s.positive(&key("sigma_db"), v, "dB")?,
            };
            o.bands.push(BandSpec {
                low_hz,
                high_hz,
                sigma_db,
            });
        }
    }
    Ok(o)
}

#[cfg(test)]
mod tests {
    use super::*;

    const RECORD: &str = "[[records]]\npath = \"a.wav\"\nchannel = \"sensor.acc\"\nrpm = 3000\n";
    const PARAM: &str = "[params]\n\"mesh.stiffness\" = { min = 1e5, max = 1e6 }\n";

    fn parse(text: &str) -> Result<FitSpec, FitError> {
        FitSpec::parse("s.toml", text)
    }

    fn error(text: &str) -> (String, String) {
        match parse(text).unwrap_err() {
            FitError::Spec { key, message, .. } => (key, message),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_minimal_spec_takes_its_defaults() {
        let s = parse(&format!("{RECORD}{PARAM}")).unwrap();
        assert_eq!(s.base, Base::Preset(Preset::Exp1));
        assert_eq!((s.starts, s.seed, s.max_evaluations), (4, 1, 100));
        assert_eq!(s.records[0].rpm, RpmSpec::Given(3000.0));
        assert_eq!(
            s.params[0].scale,
            Scale::Log,
            "a stiffness is searched on a log scale"
        );
        assert_eq!(s.objective, Objective::default());
        let s = parse(&format!(
            "base = \"drive.toml\"\n{}rpm = \"estimate\"\n{PARAM}\"housing.frequency\" = {{ min = 500, max = 2000 }}\n",
            RECORD.replace("rpm = 3000\n", "")
        ))
        .unwrap();
        assert_eq!(s.base, Base::File("drive.toml".into()));
        assert_eq!(s.records[0].rpm, RpmSpec::Estimate);
        assert_eq!(s.params[1].scale, Scale::Linear);
    }

    #[test]
    fn bad_specs_name_the_key_and_what_is_valid() {
        let cases = [
            (format!("colour = 1\n{RECORD}{PARAM}"), "colour", "unknown key"),
            (PARAM.to_string(), "records", "at least one"),
            (RECORD.to_string(), "params", "[params]"),
            (
                format!("{RECORD}[params]\n\"mesh.stiffness\" = {{ min = 1e6, max = 1e5 }}\n"),
                "params.\"mesh.stiffness\".min",
                "must be below max",
            ),
            (
                format!("{RECORD}[params]\n\"mesh.stiffness\" = {{ min = 1e6, max = 1e6 }}\n"),
                "params.\"mesh.stiffness\".min",
                "must be below max",
            ),
            (
                format!("{RECORD}[params]\n\"mesh.angle\" = {{ min = -1, max = 1, scale = \"log\" }}\n"),
                "params.\"mesh.angle\".scale",
                "min > 0",
            ),
            (
                format!("{RECORD}[params]\n\"mesh.stiffness\" = {{ min = 1e5, max = 1e6, start = 2e6 }}\n"),
                "params.\"mesh.stiffness\".start",
                "outside",
            ),
            (
                format!("{RECORD}[params]\n\"mesh.stiffness\" = {{ min = nan, max = 1e6 }}\n"),
                "params.\"mesh.stiffness\".min",
                "finite",
            ),
            (
                format!("{}{PARAM}", RECORD.replace("rpm = 3000", "rpm = -5")),
                "records[0].rpm",
                "must be > 0",
            ),
            (
                format!("{}{PARAM}", RECORD.replace("channel = \"sensor.acc\"\n", "")),
                "records[0].channel",
                "missing",
            ),
            (
                format!("{RECORD}gain = 2\n{PARAM}"),
                "records[0].gain",
                "unknown key",
            ),
            (
                format!("{RECORD}{PARAM}[objective]\nlines = false\n"),
                "objective",
                "matches nothing",
            ),
            (
                format!("starts = 0\n{RECORD}{PARAM}"),
                "starts",
                "whole number from 1",
            ),
            ("base = [\n".to_string(), "", "TOML syntax error at line"),
        ];
        for (text, key, fragment) in cases {
            let (k, m) = error(&text);
            assert_eq!(k, key, "{text}: {m}");
            assert!(m.contains(fragment), "{text}: {m}");
        }
    }
}
