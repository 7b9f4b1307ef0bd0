//! Calibration: the binding behind `hdvib.fit` (`python/hdvib/_fit.py`), which fits a spec's
//! parameters to its records as `hdvib fit` does: the spec parsed by
//! [`hdvib::fit::FitSpec::parse`], its files read by [`hdvib_io::fit::load_held`] (records the
//! caller passes as arrays are not read), the fit [`hdvib::fit::FitProblem::fit`]'s.

use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

use hdvib::fit::spec::RecordSpec;
use hdvib::fit::{FitError, FitEvent, FitOptions, FitProblem, FitSpec, RecordData};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use toml::{Table, Value};

use crate::config::{PyConfig, MAX_VALUE_DEPTH, MAX_VALUE_ELEMENTS};
use crate::convert;
use crate::errors::{self, Kind};
use crate::run::interruptible;

/// The name of a spec given as a dict, in messages.
const DICT_NAME: &str = "<dict>";
/// The `path` a record given as an array stands under, in messages and the report.
const ARRAY_PATH: &str = "<array>";

/// The exception of a fit error: `ConfigError` for a spec key, `SignalError` for a record that
/// cannot be used, `SimulationError` for a model that cannot be evaluated.
fn fit_error(e: FitError) -> PyErr {
    let kind = match e {
        FitError::Spec { .. } => Kind::Config,
        FitError::Record { .. } => Kind::Signal,
        FitError::Model { .. } => Kind::Simulation,
    };
    errors::error(kind, e.to_string())
}

/// A `ConfigError` naming the spec `source` and its `key`, as [`FitError::Spec`] reads.
fn spec_error(source: &str, key: &str, message: impl std::fmt::Display) -> PyErr {
    errors::error(Kind::Config, format!("{source}: {key}: {message}"))
}

/// The walk of a spec dict by [`toml_of`]: the elements still allowed.
struct Walk {
    elements_left: usize,
}

/// A Python value of a spec dict as a TOML value: booleans, integers, floats and strings as
/// themselves (numpy scalars too), lists and tuples as arrays, dicts (string keys) as tables;
/// `None` entries of a dict are left out (as if not given). `key` names the value in messages
/// (`records[0].fs`).
fn toml_of(walk: &mut Walk, key: &str, value: &Bound<'_, PyAny>, depth: usize) -> PyResult<Value> {
    if depth > MAX_VALUE_DEPTH {
        return Err(PyTypeError::new_err(format!(
            "spec value for {key}: nested more than {MAX_VALUE_DEPTH} deep (a list that \
             contains itself?)"
        )));
    }
    let mut take = |n: usize| match walk.elements_left.checked_sub(n) {
        Some(left) => {
            walk.elements_left = left;
            Ok(())
        }
        None => Err(PyTypeError::new_err(format!(
            "spec value for {key}: more than {MAX_VALUE_ELEMENTS} list/dict elements in all"
        ))),
    };
    if value.is_instance_of::<PyBool>() {
        return Ok(Value::Boolean(value.is_truthy()?));
    }
    if value.is_instance_of::<PyInt>() {
        return value.extract::<i64>().map(Value::Integer).map_err(|_| {
            errors::error(
                Kind::Config,
                format!("{DICT_NAME}: {key}: {} does not fit in 64 bits", value),
            )
        });
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(value.extract()?));
    }
    if let Ok(s) = value.downcast::<PyString>() {
        return Ok(Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = value.downcast::<PyDict>() {
        take(d.len())?;
        let mut table = Table::new();
        for (k, v) in d.iter() {
            let name: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!("spec key in {key}: must be a str, not {k:?}"))
            })?;
            if v.is_none() {
                continue;
            }
            let inner = if key.is_empty() {
                name.clone()
            } else {
                format!("{key}.{name}")
            };
            table.insert(name, toml_of(walk, &inner, &v, depth + 1)?);
        }
        return Ok(Value::Table(table));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        take(value.len()?)?;
        let items = value
            .try_iter()?
            .enumerate()
            .map(|(i, item)| toml_of(walk, &format!("{key}[{i}]"), &item?, depth + 1))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(Value::Array(items));
    }
    // numpy scalars and other numbers: an integer if it is one (`__index__`), else a float.
    if value.hasattr("__index__")? {
        if let Ok(i) = value.extract::<i64>() {
            return Ok(Value::Integer(i));
        }
    }
    if let Ok(x) = value.extract::<f64>() {
        return Ok(Value::Float(x));
    }
    Err(PyTypeError::new_err(format!(
        "spec value for {key}: must be a bool, int, float, str, list or dict, not {}",
        value.get_type().name()?
    )))
}

/// The spec given as a path or a dict: its name in messages, its TOML text, and the directory
/// its relative paths are relative to (the spec file's, or the current directory for a dict).
fn spec_source(spec: &Bound<'_, PyAny>) -> PyResult<(String, String, PathBuf)> {
    if let Ok(d) = spec.downcast::<PyDict>() {
        let mut walk = Walk {
            elements_left: MAX_VALUE_ELEMENTS,
        };
        let table = match toml_of(&mut walk, "", d.as_any(), 0)? {
            Value::Table(t) => t,
            _ => unreachable!("a dict converts to a table"),
        };
        let text = toml::to_string(&table).map_err(|e| spec_error(DICT_NAME, "", e))?;
        return Ok((DICT_NAME.to_string(), text, PathBuf::new()));
    }
    if !(spec.is_instance_of::<PyString>() || spec.hasattr("__fspath__")?) {
        return Err(PyTypeError::new_err(format!(
            "spec_or_dict: the path of a fit spec (str or os.PathLike) or a dict of its keys, \
             not {}",
            spec.get_type().name()?
        )));
    }
    let path: PathBuf = spec.extract()?;
    let text =
        hdvib_io::text::read_text(&path, hdvib_io::text::CONFIG_TEXT_LIMIT).map_err(|e| {
            errors::error(
                Kind::Config,
                format!("cannot read fit spec {}: {e}", path.display()),
            )
        })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    Ok((path.display().to_string(), text, dir))
}

/// One entry of `records`.
enum Given {
    /// An array of samples (the channel's SI unit) and its sample rate, Hz, if given.
    Samples(Vec<f64>, Option<f64>),
    /// A file read in place of the spec's `path` (absolute).
    File(PathBuf),
}

/// A record array as a float64 vector (copied; `numpy.ascontiguousarray` converts lists).
fn samples_of(source: &str, index: usize, x: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let py = x.py();
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    let array = py
        .import("numpy")?
        .call_method("ascontiguousarray", (x,), Some(&kwargs))?;
    let shape: Vec<usize> = array.getattr("shape")?.extract()?;
    if shape.len() != 1 {
        return Err(errors::error(
            Kind::Signal,
            format!(
                "{source}: records[{index}]: an array of shape {shape:?}; a record is a 1-D \
                 array of samples"
            ),
        ));
    }
    let array = array.downcast_into::<PyArray1<f64>>()?;
    let readonly = array.readonly();
    Ok(readonly.as_slice()?.to_vec())
}

/// The entries of `records` for the spec named `source`: a path (str or os.PathLike), an
/// array, or `(array, sample_rate)`.
fn given_records(source: &str, records: &Bound<'_, PyAny>) -> PyResult<Vec<Given>> {
    if records.is_instance_of::<PyString>() || !records.hasattr("__len__")? {
        return Err(PyTypeError::new_err(
            "records: a list with one entry per [[records]] of the spec (an array, \
             (array, sample_rate) or a path)",
        ));
    }
    let cwd = std::env::current_dir().unwrap_or_default();
    let mut out = Vec::new();
    for (i, entry) in records.try_iter()?.enumerate() {
        let entry = entry?;
        if entry.is_instance_of::<PyString>() || entry.hasattr("__fspath__")? {
            let path: PathBuf = entry.extract()?;
            out.push(Given::File(cwd.join(path)));
        } else if let Ok(t) = entry.downcast::<PyTuple>() {
            if t.len() != 2 {
                return Err(PyTypeError::new_err(format!(
                    "records[{i}]: a tuple of {} items; expected (array, sample_rate)",
                    t.len()
                )));
            }
            let fs: f64 = t.get_item(1)?.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "records[{i}]: the sample rate of (array, sample_rate) must be a number, Hz"
                ))
            })?;
            out.push(Given::Samples(
                samples_of(source, i, &t.get_item(0)?)?,
                Some(fs),
            ));
        } else {
            out.push(Given::Samples(samples_of(source, i, &entry)?, None));
        }
    }
    Ok(out)
}

/// The records given for the spec's `count` entries: an error unless one per entry.
fn check_count(source: &str, given: usize, count: usize) -> PyResult<()> {
    if given == count {
        return Ok(());
    }
    Err(spec_error(
        source,
        "records",
        format!("{given} given for the spec's {count} [[records]] entries"),
    ))
}

/// The spec's text (named `source`) with each given record's `path` replaced: a file's by its
/// path, an array's by [`ARRAY_PATH`] (a record given as an array needs no `path`). The text
/// unchanged if it is not TOML or has no list of records (its parse then says why).
fn with_given_paths(source: &str, text: &str, given: &[Given]) -> PyResult<String> {
    let Ok(mut table) = text.parse::<Table>() else {
        return Ok(text.to_string());
    };
    let Some(Value::Array(records)) = table.get_mut("records") else {
        return Ok(text.to_string());
    };
    check_count(source, given.len(), records.len())?;
    for (record, g) in records.iter_mut().zip(given) {
        if let Value::Table(t) = record {
            let path = match g {
                Given::File(p) => p.display().to_string(),
                Given::Samples(..) => ARRAY_PATH.to_string(),
            };
            t.insert("path".to_string(), Value::String(path));
        }
    }
    Ok(toml::to_string(&table).unwrap_or_else(|_| text.to_string()))
}

/// The keys of a `[[records]]` entry that say how a file's stored values become the channel's
/// unit, and which of its columns holds them: they do not apply to an array.
fn file_keys(r: &RecordSpec) -> Option<&'static str> {
    let u = &r.units;
    [
        ("scale", u.scale.is_some()),
        ("full_scale", u.full_scale.is_some()),
        ("sensitivity", u.sensitivity.is_some()),
        ("unit", u.unit.is_some()),
        ("column", r.column.is_some()),
    ]
    .into_iter()
    .find_map(|(k, set)| set.then_some(k))
}

/// The records held in memory (one `Some` per array of `given`), their sample rates resolved:
/// `(array, sample_rate)`'s, else the spec's `fs`.
fn held(spec: &FitSpec, given: Vec<Given>) -> PyResult<Vec<Option<RecordData>>> {
    let source = &spec.source_name;
    check_count(source, given.len(), spec.records.len())?;
    given
        .into_iter()
        .zip(&spec.records)
        .enumerate()
        .map(|(i, (g, r))| match g {
            Given::File(_) => Ok(None),
            Given::Samples(samples, rate) => {
                if let Some(k) = file_keys(r) {
                    return Err(spec_error(
                        source,
                        &format!("records[{i}].{k}"),
                        format!(
                            "applies to a record read from a file; records[{i}] is given as \
                             an array, in the channel's SI unit: remove {k}"
                        ),
                    ));
                }
                let spec_fs = r.units.sample_rate;
                let sample_rate = match (rate, spec_fs) {
                    (Some(a), Some(b)) if a != b => {
                        return Err(spec_error(
                            source,
                            &format!("records[{i}].fs"),
                            format!(
                                "{b} Hz, but records[{i}] is given with sample rate {a} Hz: \
                                 give one"
                            ),
                        ))
                    }
                    (Some(a), _) => a,
                    (None, Some(b)) => b,
                    (None, None) => {
                        return Err(spec_error(
                            source,
                            &format!("records[{i}].fs"),
                            format!(
                                "missing: records[{i}] is given as an array, whose sample rate \
                                 (Hz) is the spec's fs or given as (array, sample_rate)"
                            ),
                        ))
                    }
                };
                Ok(Some(RecordData {
                    samples,
                    sample_rate,
                }))
            }
        })
        .collect()
}

/// The fitted config as a `Config`: the base (preset, base config file, the spec's `set`) with
/// the fitted keys set, so that `set` on it starts from the fitted model.
fn fitted(problem: &FitProblem, values: &[f64]) -> PyResult<PyConfig> {
    let config = problem
        .fitted_config(values)
        .map_err(|e| errors::error(Kind::Simulation, format!("the fitted config: {e}")))?;
    let table = hdvib::config::to_table(&config);
    let mut overrides: Vec<String> = problem
        .spec
        .set
        .iter()
        .map(|(k, v)| hdvib::sweep::override_string(k, v))
        .collect();
    for p in &problem.params {
        // A list element is set as its whole list (an override names a key, not an element).
        let key = p.path.parts.join(".");
        let mut value = Some(&table);
        let mut found = None;
        for (i, part) in p.path.parts.iter().enumerate() {
            let v = value.and_then(|t| t.get(part));
            if i + 1 == p.path.parts.len() {
                found = v;
            } else {
                value = v.and_then(Value::as_table);
            }
        }
        if let Some(v) = found {
            let o = hdvib::sweep::override_string(&key, v);
            if !overrides.contains(&o) {
                overrides.push(o);
            }
        }
    }
    let preset = match problem.spec.base {
        hdvib::fit::spec::Base::Preset(p) => p,
        hdvib::fit::spec::Base::File(_) => hdvib::Preset::Exp1,
    };
    let py_config = PyConfig::load(preset, problem.config_text.clone(), overrides)?;
    if py_config.config != config {
        return Err(errors::error(
            Kind::Simulation,
            "the fitted config does not read back from its overrides (bug)",
        ));
    }
    Ok(py_config)
}

/// Why the fit's thread failed (turned into an exception once it has ended, on the calling
/// thread).
enum Failure {
    /// The spec's files could not be read.
    Io(hdvib_io::Error),
    /// The spec, a record or the model is not valid.
    Fit(FitError),
}

/// A progress bar of the starts on standard error (hidden if `quiet`).
fn bar(quiet: bool, starts: usize) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(starts as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{spinner} fitting [{bar:30}] start {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar
}

/// Fits the spec `spec` (a path, or a dict of its keys) to its records (`records`: `None` to
/// read the spec's files, else one entry per `[[records]]`: an array in the channel's SI unit,
/// `(array, sample_rate)`, or a path read in place of the spec's `path`). Returns the report
/// (what `fit.json` holds, as Python values), the fitted `Config`, and the notes of reading the
/// records. The GIL is released; Ctrl-C stops the fit and raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (spec, records = None, quiet = true))]
pub fn _fit(
    py: Python<'_>,
    spec: &Bound<'_, PyAny>,
    records: Option<&Bound<'_, PyAny>>,
    quiet: bool,
) -> PyResult<(PyObject, PyConfig, Vec<String>)> {
    let (name, text, dir) = spec_source(spec)?;
    let given = records.map(|r| given_records(&name, r)).transpose()?;
    let text = match &given {
        Some(g) => with_given_paths(&name, &text, g)?,
        None => text,
    };
    let parsed = FitSpec::parse(&name, &text).map_err(fit_error)?;
    let held = match given {
        Some(g) => self::held(&parsed, g)?,
        None => vec![None; parsed.records.len()],
    };
    let bar = bar(quiet, parsed.starts);
    let outcome = interruptible(py, |stop| -> Result<_, Failure> {
        let inputs = hdvib_io::fit::load_held(parsed, text, &dir, held).map_err(Failure::Io)?;
        let problem = FitProblem::new(inputs.spec, inputs.config_text, inputs.records)
            .map_err(Failure::Fit)?;
        let observe = |e: FitEvent| match e {
            FitEvent::Start { index, .. } => bar.set_position(index as u64),
            FitEvent::Evaluation {
                evaluation,
                best_cost,
                ..
            } => bar.set_message(format!(
                "evaluation {evaluation}, best cost {best_cost:.4e}"
            )),
            FitEvent::Statistics => bar.set_message("statistics"),
        };
        let result = problem
            .fit(&FitOptions::default(), &[], &observe, &|| {
                stop.load(Ordering::Relaxed)
            })
            .map_err(Failure::Fit)?;
        Ok((problem, result, inputs.notes))
    });
    bar.finish_and_clear();
    let outcome = outcome?;
    let (problem, result, notes) = outcome
        .map_err(|_| errors::error(Kind::Simulation, "a fit thread panicked (bug)"))?
        .map_err(|e| match e {
            Failure::Io(e) => errors::io(e),
            Failure::Fit(e) => fit_error(e),
        })?;
    let values: Vec<f64> = result.params.iter().map(|p| p.value).collect();
    let config = fitted(&problem, &values)?;
    let report = serde_json::to_value(&result)
        .map_err(|e| errors::error(Kind::Simulation, e.to_string()))?;
    Ok((convert::json(py, &report)?, config, notes))
}

/// Registers `_fit`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_fit, m)?)?;
    Ok(())
}
