//! `hdvib.Config` and `hdvib.presets()`: a configuration built exactly as the command line
//! builds it (`--preset`, `--config`, `--set`), through [`hdvib::config::load`].

use std::path::Path;

use hdvib::config::{self, ConfigText};
use hdvib::{Config, Preset};
use hdvib_io::manifest::Provenance;
use pyo3::exceptions::{PyKeyError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::convert;
use crate::errors;

/// A configuration of the model: a preset, optionally a TOML file (or text) laid over it, then
/// `key=value` overrides, validated like the command line's `--preset`, `--config` and `--set`.
///
/// `Config()` is the default preset `exp1`; `Config.preset(name)` another preset;
/// `Config.from_toml(path_or_text)` a TOML laid over a preset; `cfg.set(key, value)` one key.
/// Every change is checked at once (a `ConfigError` with the command line's message leaves the
/// config as it was).
#[pyclass(name = "Config", module = "hdvib")]
#[derive(Debug, Clone)]
pub struct PyConfig {
    /// The preset.
    pub preset: Preset,
    /// The TOML laid over the preset: its name (the path, or `<text>`) and text.
    pub file: Option<(String, String)>,
    /// The overrides, in order, as `key=value` strings.
    pub overrides: Vec<String>,
    /// The validated configuration.
    pub config: Config,
}

/// The name of a TOML given as text rather than as a file, in messages and `run.json`.
const TEXT_NAME: &str = "<text>";

impl PyConfig {
    /// Loads `preset`, `file` and `overrides` as `hdvib simulate --preset --config --set` does.
    pub(crate) fn load(
        preset: Preset,
        file: Option<(String, String)>,
        overrides: Vec<String>,
    ) -> PyResult<Self> {
        let text = file.as_ref().map(|(name, text)| ConfigText { name, text });
        let mut config = config::load(preset, text, &overrides).map_err(errors::config)?;
        hdvib_io::read::resolve_speed_file(&mut config).map_err(errors::io)?;
        Ok(PyConfig {
            preset,
            file,
            overrides,
            config,
        })
    }

    /// Where the config came from, as `run.json` records it.
    pub fn provenance(&self) -> Provenance {
        Provenance {
            preset: self.preset.name().to_string(),
            config_file: self.file.as_ref().map(|(name, _)| name.clone()),
            overrides: self.overrides.clone(),
        }
    }
}

fn preset_named(name: &str) -> PyResult<Preset> {
    Preset::from_name(name).map_err(errors::config)
}

/// The deepest nesting of lists, tuples and dicts that a config value may have: a plain value
/// is depth 0, `[1.0]` depth 1, `[{"kind": "tooth"}]` (a `faults` entry) depth 2. No key of
/// the config needs more than 2; the bound stops a self-referential list
/// (`l = [1.0]; l.append(l)`) or a deep nesting from exhausting the stack.
pub const MAX_VALUE_DEPTH: usize = 16;

/// The most list, tuple and dict elements (dict entries) that one config value may hold in all,
/// nested ones counted too: a value that large could only come by mistake, and would otherwise
/// be spelled out as a `--set` literal of hundreds of megabytes before any check.
pub const MAX_VALUE_ELEMENTS: usize = 100_000;

/// The walk of one value by [`literal`]: its key (for messages) and the elements still allowed.
struct Walk<'k> {
    key: &'k str,
    elements_left: usize,
}

impl Walk<'_> {
    /// Takes `n` more elements at nesting `depth` (of the container holding them), or the
    /// error naming the key and the bound.
    fn take(&mut self, n: usize, depth: usize) -> PyResult<()> {
        if depth > MAX_VALUE_DEPTH {
            return Err(errors::config(format!(
                "config value for {}: lists/dicts nested more than {MAX_VALUE_DEPTH} deep (a \
                 list that contains itself?); no config key takes more than 2 levels",
                self.key
            )));
        }
        match self.elements_left.checked_sub(n) {
            Some(left) => {
                self.elements_left = left;
                Ok(())
            }
            None => Err(errors::config(format!(
                "config value for {}: more than {MAX_VALUE_ELEMENTS} list/dict elements in all; \
                 a config value holds at most {MAX_VALUE_ELEMENTS}",
                self.key
            ))),
        }
    }
}

/// A Python value as the TOML literal the command line's `--set key=VALUE` would receive:
/// `True`/`False` as `true`/`false`, integers in decimal, floats by `repr` (which reads back
/// exactly; `inf` and `nan` as TOML spells them), strings quoted and escaped, lists and tuples
/// as arrays, dicts as inline tables (`[{"kind": "tooth", ...}]` for `faults`). At most
/// [`MAX_VALUE_DEPTH`] levels of nesting and [`MAX_VALUE_ELEMENTS`] elements in all (a
/// `ValueError` naming `key` beyond them).
fn literal(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    let mut walk = Walk {
        key,
        elements_left: MAX_VALUE_ELEMENTS,
    };
    literal_at(&mut walk, value, 0)
}

/// [`literal`] of `value` at nesting `depth` (0 for the value itself).
fn literal_at(walk: &mut Walk<'_>, value: &Bound<'_, PyAny>, depth: usize) -> PyResult<String> {
    if value.is_instance_of::<PyBool>() {
        return Ok(if value.is_truthy()? { "true" } else { "false" }.to_string());
    }
    if value.is_instance_of::<PyInt>() {
        return Ok(value.str()?.to_string());
    }
    if value.is_instance_of::<PyFloat>() {
        let x: f64 = value.extract()?;
        return Ok(if x.is_nan() {
            "nan".to_string()
        } else {
            // Python's repr is the shortest text that reads back exactly, valid TOML:
            // 250000.0, 1e-05, 1e+16, inf, -inf.
            value.repr()?.to_string()
        });
    }
    if let Ok(s) = value.downcast::<PyString>() {
        return Ok(toml::Value::String(s.to_cow()?.into_owned()).to_string());
    }
    if let Ok(d) = value.downcast::<PyDict>() {
        // An inline table (a [[faults]] entry): keys quoted as TOML keys. The size is checked
        // before any entry is written.
        walk.take(d.len(), depth + 1)?;
        let parts = d
            .iter()
            .map(|(k, v)| {
                let key: String = k.extract()?;
                Ok(format!(
                    "{} = {}",
                    toml::Value::String(key),
                    literal_at(walk, &v, depth + 1)?
                ))
            })
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(format!("{{ {} }}", parts.join(", ")));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        walk.take(value.len()?, depth + 1)?;
        let parts = value
            .try_iter()?
            .map(|item| literal_at(walk, &item?, depth + 1))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(format!("[{}]", parts.join(", ")));
    }
    // numpy scalars and other numbers: an integer if it is one (`__index__`), else a float.
    if value.hasattr("__index__")? {
        if let Ok(i) = value.extract::<i64>() {
            return Ok(i.to_string());
        }
    }
    if let Ok(x) = value.extract::<f64>() {
        return literal_at(walk, &PyFloat::new(value.py(), x).into_any(), depth);
    }
    Err(PyTypeError::new_err(format!(
        "config value for {}: must be a bool, int, float, str or a list of them, not {}",
        walk.key,
        value.get_type().name()?
    )))
}

/// The value at the dotted `key` of `table`.
fn lookup<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let mut parts = key.split('.');
    let mut value = table.get(parts.next()?)?;
    for p in parts {
        value = value.as_table()?.get(p)?;
    }
    Some(value)
}

#[pymethods]
impl PyConfig {
    /// The preset `preset` (default `exp1`), nothing laid over it.
    #[new]
    #[pyo3(signature = (preset = "exp1"))]
    fn new(preset: &str) -> PyResult<Self> {
        Self::load(preset_named(preset)?, None, Vec::new())
    }

    /// The built-in preset `name` (`exp1` .. `exp4`, see `hdvib.presets()`).
    #[staticmethod]
    #[pyo3(name = "preset")]
    fn from_preset(name: &str) -> PyResult<Self> {
        Self::load(preset_named(name)?, None, Vec::new())
    }

    /// A TOML config laid over `preset` (default `exp1`), like `--config FILE`: `path_or_text`
    /// is read as a file if it names an existing one (a `str` or `os.PathLike`), else taken as
    /// TOML text (named `<text>` in messages and in `run.json`). Any subset of the keys of
    /// `to_toml()` may be given.
    #[staticmethod]
    #[pyo3(signature = (path_or_text, preset = "exp1"))]
    fn from_toml(path_or_text: &Bound<'_, PyAny>, preset: &str) -> PyResult<Self> {
        let preset = preset_named(preset)?;
        let given: String = if let Ok(s) = path_or_text.downcast::<PyString>() {
            s.to_cow()?.into_owned()
        } else {
            let os = path_or_text.py().import("os")?;
            os.call_method1("fspath", (path_or_text,))?.extract()?
        };
        let is_path_like = !path_or_text.is_instance_of::<PyString>()
            || (!given.contains(['\n', '=', '[']) && given.trim_end().ends_with(".toml"));
        let file = if Path::new(&given).is_file() || is_path_like {
            let limit = hdvib_io::text::CONFIG_TEXT_LIMIT;
            let text = hdvib_io::text::read_text(Path::new(&given), limit)
                .map_err(|e| errors::config(format!("cannot read config file {given}: {e}")))?;
            (given, text)
        } else {
            (TEXT_NAME.to_string(), given)
        };
        Self::load(preset, Some(file), Vec::new())
    }

    /// Sets one key, like `--set key=value`: `value` is written as a TOML literal (see the
    /// package docs) and the config reloaded and checked exactly as the command line does, so a
    /// bad key or value raises `ConfigError` with its message and leaves the config unchanged.
    /// Returns this config, so calls chain: `Config.preset("exp1").set("simulation.periods", 1)`.
    fn set<'py>(
        mut slf: PyRefMut<'py, Self>,
        key: &str,
        value: &Bound<'py, PyAny>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let argument = format!("{key}={}", literal(key, value)?);
        let mut overrides = slf.overrides.clone();
        overrides.push(argument);
        *slf = Self::load(slf.preset, slf.file.clone(), overrides)?;
        Ok(slf)
    }

    /// The value of a dotted key (`mesh.stiffness`) or section (`mesh`, a dict) as a Python
    /// value; `KeyError` if the config has no such key.
    fn get(&self, py: Python<'_>, key: &str) -> PyResult<PyObject> {
        let table = config::to_table(&self.config);
        match lookup(&table, key) {
            Some(v) => convert::toml(py, v),
            None => Err(PyKeyError::new_err(format!(
                "{key:?} is not a key of the config; its sections are {} (see Config.keys())",
                table.keys().cloned().collect::<Vec<_>>().join(", ")
            ))),
        }
    }

    /// Every dotted key of the config (sections included), in file order.
    fn keys(&self) -> Vec<String> {
        config::keys_of(&config::to_table(&self.config))
    }

    /// The complete configuration as commented TOML, exactly as `hdvib config show` prints it
    /// with the same preset, file and overrides: every key with its meaning, unit, default and
    /// source. `Config.from_toml(cfg.to_toml())` reads it back.
    fn to_toml(&self) -> String {
        let header = config::show_header(
            self.preset,
            self.file.as_ref().map(|(name, _)| name.as_str()),
            &self.overrides,
        );
        config::render_commented(&self.config, &header)
    }

    /// Where the config came from, as `run.json` records it: a dict of `preset` (its name),
    /// `config_file` (the path or `<text>`, or None) and `overrides` (the `key=value` strings).
    #[getter(provenance)]
    fn provenance_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.provenance();
        let d = PyDict::new(py);
        d.set_item("preset", p.preset)?;
        d.set_item("config_file", p.config_file)?;
        d.set_item("overrides", p.overrides)?;
        Ok(d)
    }

    /// An independent copy (`set` changes a config in place).
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    fn __repr__(&self) -> String {
        let mut s = format!("Config(preset={:?}", self.preset.name());
        if let Some((name, _)) = &self.file {
            s.push_str(&format!(", config_file={name:?}"));
        }
        if !self.overrides.is_empty() {
            s.push_str(&format!(", overrides={:?}", self.overrides));
        }
        s.push(')');
        s
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .downcast::<PyConfig>()
            .is_ok_and(|o| o.borrow().config == self.config)
    }
}

/// The built-in presets: a dict of name to description, in order (`exp1` first, the default).
#[pyfunction]
pub fn presets(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for p in Preset::ALL {
        d.set_item(p.name(), p.description())?;
    }
    Ok(d)
}

/// Registers `Config` and `presets`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyConfig>()?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    Ok(())
}
