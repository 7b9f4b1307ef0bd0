//! A sweep's spec: the base configuration, what every case sets, and what varies (a cartesian
//! grid, lists varied together, random draws), parsed from TOML.

use serde_json::{json, Map};
use toml::{Table, Value};

use super::SweepError;
use crate::limits;
use crate::parameters::Preset;

/// The top-level keys of a spec.
const KEYS: [&str; 9] = [
    "preset", "config", "channels", "format", "dtype", "set", "grid", "zip", "random",
];

/// How one `[random]` key is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// `{uniform = [low, high]}`: uniform on `[low, high)`.
    Uniform {
        /// Lower bound (included).
        low: f64,
        /// Upper bound (excluded).
        high: f64,
    },
    /// `{normal = [mean, sigma]}`: normal of mean `mean` and standard deviation `sigma`.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (>= 0).
        sigma: f64,
    },
}

/// The `[random]` section: `n` draws from the seeded generator
/// ([`super::random::SplitMix64`]), each drawing every key in the order written.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomSpec {
    /// Number of draws (>= 1).
    pub n: usize,
    /// Seed of the generator (default 0).
    pub seed: u64,
    /// The keys drawn, in the order written, with their distributions.
    pub keys: Vec<(String, Distribution)>,
}

/// A parsed sweep spec ([`SweepSpec::parse`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// Where the spec came from (a file name), for error messages.
    pub source_name: String,
    /// The base preset (`preset`, default `exp1`).
    pub preset: Preset,
    /// A TOML config laid over the preset (`config`, a path relative to the spec file), as
    /// written; reading it is the caller's (see `hdvib-io`).
    pub config_file: Option<String>,
    /// The channels each case records (`channels`, default all 27), as written.
    pub channels: Option<Vec<String>>,
    /// The data format of each case: `"npy"` (default) or `"csv"`.
    pub format: String,
    /// The precision of each case's data file: `"f64"` (default) or `"f32"`.
    pub dtype: String,
    /// `[set]`: keys set in every case, in order.
    pub set: Vec<(String, Value)>,
    /// `[grid]`: keys whose lists form a cartesian product (the first key varies slowest).
    pub grid: Vec<(String, Vec<Value>)>,
    /// `[zip]`: keys whose lists, all of one length, are varied together.
    pub zip: Vec<(String, Vec<Value>)>,
    /// `[random]`: random draws.
    pub random: Option<RandomSpec>,
}

/// A spec's TOML syntax error in one line: `TOML syntax error at line N: what` (also the fit
/// spec's).
pub(crate) fn syntax_message(text: &str, e: &toml::de::Error) -> String {
    let at = e
        .span()
        .map(|s| {
            let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
            format!(" at line {line}")
        })
        .unwrap_or_default();
    format!(
        "TOML syntax error{at}: {}",
        e.message().lines().next().unwrap_or("")
    )
}

fn table_of<'a>(
    spec: &Table,
    name: &'a str,
    source: &str,
) -> Result<Option<(&'a str, Table)>, SweepError> {
    match spec.get(name) {
        None => Ok(None),
        Some(Value::Table(t)) => Ok(Some((name, t.clone()))),
        Some(_) => Err(SweepError::spec(
            source,
            name,
            "must be a table, e.g. [grid] with \"key\" = [values]",
        )),
    }
}

fn finite_pair(value: &Value) -> Option<(f64, f64)> {
    let items = value.as_array()?;
    let number = |v: &Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    match items.as_slice() {
        [a, b] => {
            let (a, b) = (number(a)?, number(b)?);
            (a.is_finite() && b.is_finite()).then_some((a, b))
        }
        _ => None,
    }
}

fn distribution(source: &str, key: &str, value: &Value) -> Result<Distribution, SweepError> {
    let bad = |message: &str| SweepError::spec(source, &format!("random.\"{key}\""), message);
    let form = "must be {uniform = [low, high]} or {normal = [mean, sigma]} with finite numbers";
    let t = value.as_table().ok_or_else(|| bad(form))?;
    if t.len() != 1 {
        return Err(bad(form));
    }
    let (kind, pair) = t.iter().next().ok_or_else(|| bad(form))?;
    let (a, b) = finite_pair(pair).ok_or_else(|| bad(form))?;
    match kind.as_str() {
        "uniform" if a < b => Ok(Distribution::Uniform { low: a, high: b }),
        "uniform" => Err(bad("uniform = [low, high] needs low < high")),
        "normal" if b >= 0.0 => Ok(Distribution::Normal { mean: a, sigma: b }),
        "normal" => Err(bad("normal = [mean, sigma] needs sigma >= 0")),
        _ => Err(bad(form)),
    }
}

fn lists(
    source: &str,
    section: &str,
    table: Table,
) -> Result<Vec<(String, Vec<Value>)>, SweepError> {
    let mut out = Vec::new();
    for (key, value) in table {
        let path = format!("{section}.\"{key}\"");
        match value {
            Value::Array(items) if !items.is_empty() => out.push((key, items)),
            _ => {
                return Err(SweepError::spec(
                    source,
                    &path,
                    "must be a non-empty list of values, e.g. [1000.0, 2000.0]",
                ))
            }
        }
    }
    Ok(out)
}

/// The string `key` of `spec`, one of `choices` (the first when absent).
fn one_of<const N: usize>(
    spec: &Table,
    source: &str,
    key: &str,
    choices: [&str; N],
) -> Result<String, SweepError> {
    match spec.get(key) {
        None => Ok(choices[0].to_string()),
        Some(Value::String(v)) if choices.contains(&v.as_str()) => Ok(v.clone()),
        Some(_) => {
            let quoted: Vec<String> = choices.iter().map(|c| format!("\"{c}\"")).collect();
            Err(SweepError::spec(
                source,
                key,
                &format!("must be {}", quoted.join(" or ")),
            ))
        }
    }
}

fn integer(source: &str, key: &str, value: &Value, max: u64) -> Result<u64, SweepError> {
    match value.as_integer() {
        Some(i) if i >= 0 && (i as u64) <= max => Ok(i as u64),
        _ => Err(SweepError::spec(
            source,
            key,
            &format!("must be an integer from 0 to {max}"),
        )),
    }
}

impl SweepSpec {
    /// Parses the spec `text` (from `source_name`): errors name the file and the key and say
    /// what is valid. Checks the form only; the keys' values are checked against the config when
    /// the cases are built ([`super::Sweep::new`]).
    pub fn parse(source_name: &str, text: &str) -> Result<SweepSpec, SweepError> {
        let source = source_name;
        let spec: Table = text
            .parse()
            .map_err(|e: toml::de::Error| SweepError::Spec {
                source_name: source.to_string(),
                key: String::new(),
                message: syntax_message(text, &e),
            })?;
        if let Some(k) = spec.keys().find(|k| !KEYS.contains(&k.as_str())) {
            return Err(SweepError::spec(
                source,
                k,
                &format!("unknown key; a spec has {}", KEYS.join(", ")),
            ));
        }
        let preset = match spec.get("preset") {
            None => Preset::Exp1,
            Some(Value::String(name)) => Preset::from_name(name)
                .map_err(|e| SweepError::spec(source, "preset", &e.to_string()))?,
            Some(_) => {
                return Err(SweepError::spec(
                    source,
                    "preset",
                    "must be a preset name, e.g. \"exp1\"",
                ))
            }
        };
        let config_file = match spec.get("config") {
            None => None,
            Some(Value::String(path)) if !path.is_empty() => Some(path.clone()),
            Some(_) => {
                return Err(SweepError::spec(
                    source,
                    "config",
                    "must be the path of a TOML config, relative to the spec",
                ))
            }
        };
        let channels = match spec.get("channels") {
            None => None,
            Some(Value::Array(items)) if !items.is_empty() => Some(
                items
                    .iter()
                    .map(|v| v.as_str().map(str::to_string))
                    .collect::<Option<Vec<_>>>()
                    .ok_or_else(|| {
                        SweepError::spec(source, "channels", "must be a list of channel names")
                    })?,
            ),
            Some(_) => {
                return Err(SweepError::spec(
                    source,
                    "channels",
                    "must be a non-empty list of channel names, e.g. [\"yf.acc\", \"xf.acc\"]",
                ))
            }
        };
        let format = one_of(&spec, source, "format", ["npy", "csv"])?;
        let dtype = one_of(&spec, source, "dtype", ["f64", "f32"])?;
        let set = table_of(&spec, "set", source)?
            .map(|(_, t)| t.into_iter().collect())
            .unwrap_or_default();
        let grid = match table_of(&spec, "grid", source)? {
            Some((name, t)) => lists(source, name, t)?,
            None => Vec::new(),
        };
        let zip = match table_of(&spec, "zip", source)? {
            Some((name, t)) => lists(source, name, t)?,
            None => Vec::new(),
        };
        if let Some((first, items)) = zip.first() {
            if let Some((key, other)) = zip.iter().find(|(_, v)| v.len() != items.len()) {
                return Err(SweepError::spec(
                    source,
                    &format!("zip.\"{key}\""),
                    &format!(
                        "has {} values but zip.\"{first}\" has {}: zipped lists must be of one length",
                        other.len(),
                        items.len()
                    ),
                ));
            }
        }
        let random = match table_of(&spec, "random", source)? {
            None => None,
            Some((_, t)) => {
                let n = t.get("n").ok_or_else(|| {
                    SweepError::spec(source, "random.n", "missing: the number of draws")
                })?;
                let n = integer(source, "random.n", n, limits::SWEEP_CASES as u64)?;
                if n == 0 {
                    return Err(SweepError::spec(source, "random.n", "must be >= 1"));
                }
                let seed = match t.get("seed") {
                    Some(v) => integer(source, "random.seed", v, i64::MAX as u64)?,
                    None => 0,
                };
                let mut keys = Vec::new();
                for (key, value) in &t {
                    if key != "n" && key != "seed" {
                        keys.push((key.clone(), distribution(source, key, value)?));
                    }
                }
                if keys.is_empty() {
                    return Err(SweepError::spec(
                        source,
                        "random",
                        "draws no key: add e.g. \"mesh.stiffness\" = {uniform = [2e5, 3e5]}",
                    ));
                }
                Some(RandomSpec {
                    n: n as usize,
                    seed,
                    keys,
                })
            }
        };
        let spec = SweepSpec {
            source_name: source.to_string(),
            preset,
            config_file,
            channels,
            format,
            dtype,
            set,
            grid,
            zip,
            random,
        };
        // A key varied twice, or both set and varied, is ambiguous.
        let mut seen: Vec<(&str, &str)> =
            spec.set.iter().map(|(k, _)| (k.as_str(), "set")).collect();
        for (section, key) in spec.varied() {
            if let Some((_, before)) = seen.iter().find(|(k, _)| *k == key) {
                return Err(SweepError::spec(
                    source,
                    &format!("{section}.\"{key}\""),
                    &format!("is also in [{before}]: give each key in one section"),
                ));
            }
            seen.push((key, section));
        }
        Ok(spec)
    }

    /// The varied keys with their sections (`grid`, `zip`, `random`), in the order of the case
    /// list's columns.
    pub fn varied(&self) -> Vec<(&'static str, &str)> {
        let mut out: Vec<(&'static str, &str)> = Vec::new();
        out.extend(self.grid.iter().map(|(k, _)| ("grid", k.as_str())));
        out.extend(self.zip.iter().map(|(k, _)| ("zip", k.as_str())));
        if let Some(r) = &self.random {
            out.extend(r.keys.iter().map(|(k, _)| ("random", k.as_str())));
        }
        out
    }

    /// The number of cases: the product of the grid's list lengths, the zip length and the
    /// number of random draws (each 1 when absent), or `None` above [`limits::SWEEP_CASES`].
    pub fn case_count(&self) -> Option<usize> {
        let mut count: f64 = self.grid.iter().map(|(_, v)| v.len() as f64).product();
        count *= self.zip.first().map_or(1, |(_, v)| v.len()) as f64;
        count *= self.random.as_ref().map_or(1, |r| r.n) as f64;
        (count <= limits::SWEEP_CASES as f64).then_some(count as usize)
    }

    /// The spec as JSON (what `sweep.json` records).
    pub fn to_json(&self) -> serde_json::Value {
        let values = |items: &[(String, Vec<Value>)]| {
            let mut m = Map::new();
            for (k, v) in items {
                m.insert(k.clone(), json!(v));
            }
            m
        };
        let mut set = Map::new();
        for (k, v) in &self.set {
            set.insert(k.clone(), json!(v));
        }
        let random = self.random.as_ref().map(|r| {
            let mut keys = Map::new();
            for (k, d) in &r.keys {
                keys.insert(
                    k.clone(),
                    match d {
                        Distribution::Uniform { low, high } => json!({"uniform": [low, high]}),
                        Distribution::Normal { mean, sigma } => json!({"normal": [mean, sigma]}),
                    },
                );
            }
            json!({"n": r.n, "seed": r.seed, "keys": keys})
        });
        json!({
            "preset": self.preset.name(),
            "config": self.config_file,
            "channels": self.channels,
            "format": self.format,
            "dtype": self.dtype,
            "set": set,
            "grid": values(&self.grid),
            "zip": values(&self.zip),
            "random": random,
        })
    }
}
