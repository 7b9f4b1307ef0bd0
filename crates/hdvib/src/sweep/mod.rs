//! Parameter sweeps: a spec ([`SweepSpec`]) names a base configuration and the keys that vary; a
//! [`Sweep`] checks it against the config and lists its cases ([`Case`]), each a set of
//! overrides applied after the spec's `[set]`; [`summary`] computes the per-case summary
//! columns (the RMS of the acceleration channels, the carrier amplitudes of `yf.acc`) from the
//! samples as they stream past.
//!
//! Running the cases and writing their directories is I/O: `hdvib-io`'s `sweep` module does it,
//! for the `hdvib sweep` command and the Python package alike.
//!
//! The case list is the cartesian product of the `[grid]` lists (the first key varies slowest),
//! then the `[zip]` lists (one axis), then the `[random]` draws (one axis of `n` draws, drawn
//! once, so every grid point sees the same draws); an absent section is an axis of length 1.

pub mod random;
pub mod spec;
pub mod summary;

use toml::Value;

use crate::config::{self, ConfigText};
use crate::dof::Channel;
use crate::error::ConfigError;
use crate::limits;
use crate::parameters::Config;
pub use spec::{Distribution, RandomSpec, SweepSpec};

/// Why a sweep cannot run (a single case's failure is not one: it is recorded with the case).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// The spec is malformed: a key, its form or its value.
    #[error("{source_name}: {}{message}", if .key.is_empty() { String::new() } else { format!("{}: ", .key) })]
    Spec {
        /// The spec's file name.
        source_name: String,
        /// The key at fault (dotted, e.g. `grid."mesh.stiffness"`), or empty.
        key: String,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// The base configuration (preset, config file and `[set]`) is not valid.
    #[error("{source_name}: the base configuration (preset, config, [set]): {error}")]
    Base {
        /// The spec's file name.
        source_name: String,
        /// The config's error.
        error: Box<ConfigError>,
    },
}

impl SweepError {
    pub(crate) fn spec(source: &str, key: &str, message: &str) -> Self {
        SweepError::Spec {
            source_name: source.to_string(),
            key: key.to_string(),
            message: message.to_string(),
        }
    }
}

/// One case of a sweep: its index, its name and the values of the varied keys.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Position in the case list, from 0.
    pub index: usize,
    /// Name: the index zero-padded to the width of the largest (at least 4 digits), e.g. `0007`;
    /// also the name of its directory.
    pub name: String,
    /// The varied keys' values, in the order of [`SweepSpec::varied`].
    pub values: Vec<(String, Value)>,
}

/// A `key=value` override as `--set` takes it: the value in TOML syntax.
pub fn override_string(key: &str, value: &Value) -> String {
    format!("{key}={value}")
}

/// A sweep ready to run: its spec, the config file's text, the recorded channels and the cases.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The spec.
    pub spec: SweepSpec,
    /// The config file laid over the preset: its name (as written in the spec) and text.
    pub config_text: Option<(String, String)>,
    /// The channels each case records.
    pub channels: Vec<Channel>,
    /// The cases, in order.
    pub cases: Vec<Case>,
}

/// A value that stands for a `[random]` key when its key is checked: the middle of a uniform
/// range, the mean of a normal.
fn representative(d: &Distribution) -> Value {
    match *d {
        Distribution::Uniform { low, high } => Value::Float(0.5 * (low + high)),
        Distribution::Normal { mean, .. } => Value::Float(mean),
    }
}

impl Sweep {
    /// Checks `spec` against the configuration (the base of preset, `config_text` and `[set]`
    /// must be valid; every varied key must be a config key of a type its values can take) and
    /// lists its cases. A value that is of the right type but invalid fails its case only.
    pub fn new(spec: SweepSpec, config_text: Option<(String, String)>) -> Result<Self, SweepError> {
        let source = spec.source_name.clone();
        let channels = match &spec.channels {
            None => Channel::all(),
            Some(names) => names
                .iter()
                .map(|n| Channel::parse(n))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| SweepError::spec(&source, "channels", &e.to_string()))?,
        };
        let count = spec.case_count().ok_or_else(|| {
            SweepError::spec(
                &source,
                "",
                &format!(
                    "more than {} cases: shorten the [grid], [zip] or [random] lists",
                    limits::SWEEP_CASES
                ),
            )
        })?;
        let mut sweep = Sweep {
            spec,
            config_text,
            channels,
            cases: Vec::new(),
        };
        sweep.base_config().map_err(|error| SweepError::Base {
            source_name: source.clone(),
            error: Box::new(error),
        })?;
        // Each varied key, with one of its values: an unknown key or a wrong type fails the
        // whole sweep here rather than every case.
        let mut probes: Vec<(String, String, Value)> = Vec::new();
        for (k, v) in &sweep.spec.grid {
            probes.push((format!("grid.\"{k}\""), k.clone(), v[0].clone()));
        }
        for (k, v) in &sweep.spec.zip {
            probes.push((format!("zip.\"{k}\""), k.clone(), v[0].clone()));
        }
        if let Some(r) = &sweep.spec.random {
            for (k, d) in &r.keys {
                probes.push((format!("random.\"{k}\""), k.clone(), representative(d)));
            }
        }
        for (path, key, value) in probes {
            let mut overrides = sweep.base_overrides();
            overrides.push(override_string(&key, &value));
            match sweep.load(&overrides) {
                Err(e @ (ConfigError::Key { .. } | ConfigError::Override { .. })) => {
                    return Err(SweepError::spec(&source, &path, &e.to_string()))
                }
                _ => continue,
            }
        }
        sweep.cases = sweep.expand(count);
        Ok(sweep)
    }

    /// The `[set]` overrides, as `key=value` strings.
    pub fn base_overrides(&self) -> Vec<String> {
        self.spec
            .set
            .iter()
            .map(|(k, v)| override_string(k, v))
            .collect()
    }

    /// The overrides of `case`: the `[set]` ones, then the case's values.
    pub fn overrides(&self, case: &Case) -> Vec<String> {
        let mut out = self.base_overrides();
        out.extend(case.values.iter().map(|(k, v)| override_string(k, v)));
        out
    }

    fn load(&self, overrides: &[String]) -> Result<Config, ConfigError> {
        let file = self
            .config_text
            .as_ref()
            .map(|(name, text)| ConfigText { name, text });
        config::load(self.spec.preset, file, overrides)
    }

    /// The base configuration: the preset, the config file and `[set]`.
    pub fn base_config(&self) -> Result<Config, ConfigError> {
        self.load(&self.base_overrides())
    }

    /// The configuration of `case` (validated as `hdvib simulate --set` would).
    pub fn case_config(&self, case: &Case) -> Result<Config, ConfigError> {
        self.load(&self.overrides(case))
    }

    /// The varied keys, in column order.
    pub fn varied_keys(&self) -> Vec<String> {
        self.spec
            .varied()
            .into_iter()
            .map(|(_, k)| k.to_string())
            .collect()
    }

    fn expand(&self, count: usize) -> Vec<Case> {
        let spec = &self.spec;
        // The random draws, once: draw d takes every key in order.
        let draws: Vec<Vec<Value>> = match &spec.random {
            None => vec![Vec::new()],
            Some(r) => {
                let mut g = random::SplitMix64::new(r.seed);
                (0..r.n)
                    .map(|_| {
                        r.keys
                            .iter()
                            .map(|(_, d)| {
                                Value::Float(match *d {
                                    Distribution::Uniform { low, high } => g.uniform(low, high),
                                    Distribution::Normal { mean, sigma } => g.normal(mean, sigma),
                                })
                            })
                            .collect()
                    })
                    .collect()
            }
        };
        let zip_len = spec.zip.first().map_or(1, |(_, v)| v.len());
        let width = (count.saturating_sub(1)).to_string().len().max(4);
        let mut cases = Vec::with_capacity(count);
        for index in 0..count {
            // Mixed radix, the last axis fastest: grid keys, then zip, then random.
            let mut rest = index;
            let d = rest % draws.len();
            rest /= draws.len();
            let z = rest % zip_len;
            rest /= zip_len;
            let mut grid_at = vec![0; spec.grid.len()];
            for (g, (_, items)) in spec.grid.iter().enumerate().rev() {
                grid_at[g] = rest % items.len();
                rest /= items.len();
            }
            let mut values = Vec::new();
            for (g, (k, items)) in spec.grid.iter().enumerate() {
                values.push((k.clone(), items[grid_at[g]].clone()));
            }
            for (k, items) in &spec.zip {
                values.push((k.clone(), items[z].clone()));
            }
            if let Some(r) = &spec.random {
                for ((k, _), v) in r.keys.iter().zip(&draws[d]) {
                    values.push((k.clone(), v.clone()));
                }
            }
            cases.push(Case {
                index,
                name: format!("{index:0width$}"),
                values,
            });
        }
        cases
    }
}

#[cfg(test)]
mod tests;
