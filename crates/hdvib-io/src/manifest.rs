//! The `run.json` manifest that every command writes beside its outputs: hdvib's version, the
//! command, where its config came from and what it resolved to, then the command's own fields.

use hdvib::{Config, Model};
use serde::Serialize;
use serde_json::{json, Map, Value};

/// Where a config came from: a preset, a TOML file laid over it, and `key=value` overrides.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Provenance {
    /// The preset's name, e.g. `exp1`.
    pub preset: String,
    /// The config file laid over the preset, as given.
    pub config_file: Option<String>,
    /// The overrides, in order, as given.
    pub overrides: Vec<String>,
}

impl Provenance {
    /// A preset with nothing laid over it.
    pub fn preset(name: &str) -> Self {
        Provenance {
            preset: name.to_string(),
            config_file: None,
            overrides: Vec::new(),
        }
    }
}

/// A manifest under construction: a JSON object whose keys keep their insertion order.
#[derive(Debug, Clone, PartialEq)]
pub struct Manifest {
    fields: Map<String, Value>,
}

impl Manifest {
    /// The manifest of `command`: `hdvib_version`, `command`.
    pub fn new(command: &str) -> Self {
        let mut fields = Map::new();
        fields.insert("hdvib_version".into(), json!(hdvib::VERSION));
        fields.insert("command".into(), json!(command));
        Manifest { fields }
    }

    /// Adds what configuration ran: `preset`, `config_file`, `overrides` and the full `config`.
    pub fn config(mut self, provenance: &Provenance, config: &Config) -> Self {
        self.fields
            .insert("preset".into(), json!(provenance.preset));
        self.fields
            .insert("config_file".into(), json!(provenance.config_file));
        self.fields
            .insert("overrides".into(), json!(provenance.overrides));
        self.fields.insert("config".into(), to_value(config));
        self
    }

    /// Adds the configuration of `model` ([`Manifest::config`] of its config as given) and
    /// `resolved`: the contact-model coefficients it resolved to (derived mesh values, fitted
    /// roller series).
    pub fn model(self, provenance: &Provenance, model: &Model) -> Self {
        let mut m = self.config(provenance, model.config());
        m.fields
            .insert("resolved".into(), to_value(&model.resolution()));
        m
    }

    /// Adds (or replaces) the field `key`.
    pub fn set(mut self, key: &str, value: impl Serialize) -> Self {
        self.fields.insert(key.into(), to_value(&value));
        self
    }

    /// Adds every field of `object` (anything but an object is ignored).
    pub fn extend(mut self, object: Value) -> Self {
        if let Value::Object(rest) = object {
            self.fields.extend(rest);
        }
        self
    }

    /// The manifest as JSON.
    pub fn into_value(self) -> Value {
        Value::Object(self.fields)
    }
}

/// A value as JSON; the types written here (configs, plain structs of numbers and strings)
/// always serialise, so a failure is a bug and shows as `null`.
fn to_value(v: &impl Serialize) -> Value {
    serde_json::to_value(v).unwrap_or(Value::Null)
}

/// A file of an output directory and what it holds, as the manifests list them
/// (`{"name", "holds"}`).
pub fn file(name: &str, holds: &str) -> Value {
    json!({"name": name, "holds": holds})
}

/// The files of a sweep directory, as its `run.json` lists them.
pub fn sweep_files() -> Value {
    json!([
        file("sweep.json", "the sweep's definition: the spec (its text and as JSON), the config file's text, the channels, the summary columns and every case's values and overrides"),
        file("cases.csv", "one row per case: case, the varied keys, status (ok, error, pending), error, wall_s, then the summary: <channel>.rms of each acceleration channel and yf.acc.<C0|C-|C+>_n<2|4>, the carriers' amplitudes"),
        file("cases/<case>/", "each case's run directory, as hdvib simulate --out writes it, with case.json (its values, status, error, wall time and summary)"),
        file("run.json", "this manifest"),
        file(".hdvib-sweep.lock", "locked while a sweep writes into this directory; the process id of the sweep that last did"),
    ])
}
