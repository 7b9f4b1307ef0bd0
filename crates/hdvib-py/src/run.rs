//! `hdvib.simulate` and `hdvib.Run`: a simulation in memory ([`hdvib::Model::simulate`]) whose
//! record numpy takes over without a copy, and written on request exactly as
//! `hdvib simulate --out DIR` writes it.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use hdvib::simulate::{Progress, RecordPlan, RunSummary, SimOptions};
use hdvib::{Channel, Model};
use hdvib_io::manifest::Provenance;
use hdvib_io::run::{simulation_manifest, DataFormat, Dtype, RunFiles, RunWriter};
use hdvib_io::staging::Staging;
use hdvib_io::write::write_json;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PySlice, PyString};
use pyo3::IntoPyObjectExt;

use crate::config::PyConfig;
use crate::convert;
use crate::errors::{self, Kind};

/// How often, at most, a running simulation takes the GIL to look for a signal (Ctrl-C).
pub(crate) const SIGNAL_CHECK: Duration = Duration::from_millis(50);

/// Runs `work` on a worker thread with the GIL released, while this (the calling, main) thread
/// watches for Ctrl-C every [`SIGNAL_CHECK`]: Python runs signal handlers only there. At a
/// signal the flag that `work` is handed is set (the work polls it and ends early) and, once the
/// work has ended, the signal's error is returned. Otherwise the worker's result, `Err` if it
/// panicked.
pub(crate) fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&std::sync::atomic::AtomicBool) -> T + Send,
) -> PyResult<std::thread::Result<T>> {
    use std::sync::atomic::{AtomicBool, Ordering};
    let stop = AtomicBool::new(false);
    let mut interrupt: Option<PyErr> = None;
    let result = py.allow_threads(|| {
        std::thread::scope(|s| {
            let worker = s.spawn(|| work(&stop));
            while !worker.is_finished() {
                std::thread::sleep(SIGNAL_CHECK);
                if interrupt.is_none() {
                    if let Err(e) = Python::with_gil(|py| py.check_signals()) {
                        interrupt = Some(e);
                        stop.store(true, Ordering::Relaxed);
                    }
                }
            }
            worker.join()
        })
    });
    match interrupt {
        Some(e) => Err(e),
        None => Ok(result),
    }
}

/// The channels asked for: `None` for all 27, a comma-separated string, or a sequence of names.
fn parse_channels(channels: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Channel>> {
    let Some(channels) = channels else {
        return Ok(Channel::all());
    };
    let list: String = if let Ok(s) = channels.downcast::<PyString>() {
        s.to_cow()?.into_owned()
    } else {
        channels
            .try_iter()?
            .map(|c| c?.extract::<String>())
            .collect::<PyResult<Vec<_>>>()?
            .join(",")
    };
    Channel::parse_list(&list).map_err(|e| errors::config(format!("channels: {e}")))
}

/// A progress bar on standard error (hidden unless `shown`).
pub(crate) fn bar(shown: bool) -> ProgressBar {
    if !shown {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} simulating [{bar:40}] {percent:>3}% {elapsed}<{eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar
}

/// Simulates the model of `config` in memory and returns the record as a `Run`.
///
/// `channels`: `None` (all 27: `DOF.QUANTITY` for DoF `xw yw tw xf yf tf xc yc tc` and quantity
/// `disp vel acc`), a comma-separated string or a list of names (also `w.angle`, `w.speed`,
/// `tacho`, and `sensor.acc`, the housing accelerometer of `[housing]` and `[sensor]`,
/// docs/model.md §14). `progress=True` shows a bar on
/// standard error. `max_steps` refuses a run estimated to take more integration steps (settling
/// included; default 1e10, as `hdvib simulate --max-steps`).
///
/// The GIL is released while the model integrates; Ctrl-C (SIGINT) stops the run within about
/// 50 ms of integration and raises `KeyboardInterrupt`. Errors: `ConfigError` (a config or
/// channel that is not valid), `SimulationError` (the run failed, or is over a limit).
#[pyfunction]
#[pyo3(signature = (config, channels = None, progress = false, max_steps = 1e10))]
pub fn simulate(
    py: Python<'_>,
    config: PyRef<'_, PyConfig>,
    channels: Option<&Bound<'_, PyAny>>,
    progress: bool,
    max_steps: f64,
) -> PyResult<Run> {
    let channels = parse_channels(channels)?;
    let cfg = config.config.clone();
    let provenance = config.provenance();
    drop(config);
    let model = py
        .allow_threads(|| Model::new(&cfg))
        .map_err(errors::config)?;
    let mut options = SimOptions::from(&model.config().simulation);
    options.limits.max_steps = max_steps;
    let bar = bar(progress);
    let mut interrupt: Option<PyErr> = None;
    let start = Instant::now();
    let result = py.allow_threads(|| {
        let mut last_check = Instant::now();
        let mut on_progress = |p: Progress| {
            bar.set_length(p.total);
            bar.set_position(p.done);
            if last_check.elapsed() >= SIGNAL_CHECK {
                last_check = Instant::now();
                if let Err(e) = Python::with_gil(|py| py.check_signals()) {
                    interrupt = Some(e);
                    return ControlFlow::Break(());
                }
            }
            ControlFlow::Continue(())
        };
        model.simulate(&options, &channels, &mut on_progress)
    });
    let wall_time_s = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    if let Some(e) = interrupt {
        return Err(e);
    }
    let response = result.map_err(|e| errors::simulate(&e))?;
    let (plan, channels, data, stats) = (
        response.plan,
        response.channels,
        response.data,
        response.stats,
    );
    // The column-major record becomes a (channels, samples) C-order array, and its transpose the
    // (samples, channels) F-order view: numpy owns the Vec, nothing is copied.
    let flat = PyArray1::from_vec(py, data);
    let view = flat
        .into_any()
        .call_method1("reshape", ((channels.len(), plan.samples),))?
        .getattr("T")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("write", false)?;
    view.call_method("setflags", (), Some(&kwargs))?;
    Ok(Run {
        data: view.unbind(),
        model,
        provenance,
        summary: RunSummary {
            plan,
            channels,
            stats,
        },
        wall_time_s,
    })
}

/// A simulation's record, in memory.
///
/// `data` is the float64 array of shape `(samples, channels)`: row k is the state at
/// `t0 + k / sample_rate`, columns are `channels` in order, in SI units (`units`). It is the
/// library's record itself, taken over by numpy without a copy: Fortran-ordered (each channel a
/// contiguous column; `data.T` is C-ordered) and read-only (`data.copy()` to change it).
/// `run["yf.acc"]` is one column, a view. `save(dir)` writes what `hdvib simulate --out dir`
/// writes.
#[pyclass(module = "hdvib", frozen)]
pub struct Run {
    data: Py<PyAny>,
    model: Model,
    provenance: Provenance,
    summary: RunSummary,
    wall_time_s: f64,
}

impl Run {
    fn plan(&self) -> &RecordPlan {
        &self.summary.plan
    }

    fn manifest_value(&self, files: &RunFiles) -> serde_json::Value {
        simulation_manifest(
            &self.model,
            &self.provenance,
            &self.summary,
            files,
            self.wall_time_s,
        )
    }
}

#[pymethods]
impl Run {
    /// The record: float64, shape `(samples, channels)`, Fortran order, read-only, no copy of
    /// the library's record.
    #[getter]
    fn data(&self, py: Python<'_>) -> Py<PyAny> {
        self.data.clone_ref(py)
    }

    /// The channel names, in column order (e.g. `yf.acc`).
    #[getter]
    fn channels(&self) -> Vec<String> {
        self.summary.channels.iter().map(Channel::name).collect()
    }

    /// The unit of each channel, in column order (m, m/s, m/s^2, rad, rad/s, rad/s^2).
    #[getter]
    fn units(&self) -> Vec<&'static str> {
        self.summary.channels.iter().map(Channel::unit).collect()
    }

    /// Sample rate, Hz.
    #[getter]
    fn sample_rate(&self) -> f64 {
        self.plan().sample_rate
    }

    /// Time of the first sample, s (the settling time on the sample grid).
    #[getter]
    fn t0(&self) -> f64 {
        self.plan().t0
    }

    /// Record length `samples / sample_rate`, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.plan().duration
    }

    /// Number of samples (rows of `data`).
    #[getter]
    fn samples(&self) -> usize {
        self.plan().samples
    }

    /// True when the record holds whole response periods on whole samples (a leakage-free
    /// spectrum).
    #[getter]
    fn synchronous(&self) -> bool {
        self.plan().synchronous
    }

    /// The time of each sample, s: `(first + k) / sample_rate` for sample k (a new float64 array,
    /// as the `time` column of `response.csv`).
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let plan = self.plan();
        let first = plan.first_sample as f64;
        let t: Vec<f64> = (0..plan.samples)
            .map(|k| (first + k as f64) / plan.sample_rate)
            .collect();
        PyArray1::from_vec(py, t)
    }

    /// The manifest that `run.json` of `save(dir)` holds (with the default npy format and no
    /// WAV), as a dict: version, provenance, the full config and its resolution, the record's
    /// timing, channels, kinematics, integration statistics, files and wall time (of the
    /// integration, s).
    #[getter]
    fn manifest(&self, py: Python<'_>) -> PyResult<PyObject> {
        let files = RunFiles {
            format: DataFormat::Npy,
            wav: None,
            dtype: Dtype::F64,
            adc: None,
        };
        convert::json(py, &self.manifest_value(&files))
    }

    /// Writes the run into the directory `dir` exactly as `hdvib simulate --out dir` would:
    /// `response.npy` (or `response.csv` with `format="csv"`), `<wav>.wav` with `wav="yf.acc"`
    /// (that channel as mono WAV: 32-bit float, or int16/int24 PCM for `sensor.acc`), and
    /// `run.json`. Written atomically (a staging directory renamed into place); an existing
    /// non-empty `dir` is refused unless `force` and it holds an earlier hdvib output (the
    /// message says `force=True`, not the command line's `--force`). `dtype="f32"` writes the data file in float32 (as
    /// `hdvib simulate --dtype f32`). Raises `OutputError` (or `ConfigError` for a bad `wav`,
    /// `OptionError` for a bad `format` or `dtype`).
    #[pyo3(signature = (dir, format = "npy", wav = None, force = false, dtype = "f64"))]
    fn save(
        &self,
        py: Python<'_>,
        dir: PathBuf,
        format: &str,
        wav: Option<&str>,
        force: bool,
        dtype: &str,
    ) -> PyResult<()> {
        let dtype = match dtype {
            "f64" => Dtype::F64,
            "f32" => Dtype::F32,
            other => {
                return Err(errors::option(format!(
                    "dtype {other:?}: expected \"f64\" or \"f32\""
                )))
            }
        };
        let format = match format {
            "npy" => DataFormat::Npy,
            "csv" => DataFormat::Csv,
            other => {
                return Err(errors::option(format!(
                    "format {other:?}: expected \"npy\" or \"csv\""
                )))
            }
        };
        let wav = wav
            .map(Channel::parse)
            .transpose()
            .map_err(|e| errors::config(format!("wav: {e}")))?;
        let files = RunFiles {
            format,
            wav,
            dtype,
            adc: None,
        }
        .with_adc_of(&self.model);
        let channels = &self.summary.channels;
        let plan = *self.plan();
        files
            .check(channels, plan.sample_rate)
            .map_err(errors::io)?;
        let manifest = self.manifest_value(&files);
        let data = self.data.bind(py);
        // The F-ordered (samples, channels) array: its memory is the columns one after another.
        let base = data.getattr("T")?.downcast_into::<numpy::PyArray2<f64>>()?;
        let readonly = base.readonly();
        let flat = readonly.as_slice()?;
        let n = plan.samples;
        py.allow_threads(|| -> hdvib_io::Result<()> {
            let columns: Vec<&[f64]> = (0..channels.len())
                .map(|j| &flat[j * n..(j + 1) * n])
                .collect();
            let staging = Staging::new(&dir, force)?;
            let mut writer = RunWriter::create(staging.dir(), &files, channels, &plan)?;
            hdvib::simulate::Sink::write(&mut writer, 0, &columns)
                .map_err(hdvib_io::Error::Write)?;
            writer.finish()?;
            write_json(&staging.path("run.json"), &manifest)?;
            staging.commit()
        })
        .map_err(|e| match e {
            hdvib_io::Error::Write(m) => {
                errors::error(Kind::Output, errors::python_terms(&m, "dir", &dir))
            }
            e => errors::io(e),
        })
    }

    /// The column of the channel `name` (e.g. `"yf.acc"`): a view into `data`, no copy.
    /// `KeyError` naming the recorded channels if it was not recorded.
    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<PyObject> {
        let position = Channel::parse(name)
            .ok()
            .and_then(|c| self.summary.channels.iter().position(|x| *x == c));
        match position {
            Some(j) => self
                .data
                .bind(py)
                .get_item((PySlice::full(py), j))?
                .into_py_any(py),
            None => Err(PyKeyError::new_err(format!(
                "{name:?} is not a channel of this run; its channels are {}",
                self.channels().join(", ")
            ))),
        }
    }

    fn __contains__(&self, name: &str) -> bool {
        Channel::parse(name).is_ok_and(|c| self.summary.channels.contains(&c))
    }

    /// Number of samples.
    fn __len__(&self) -> usize {
        self.plan().samples
    }

    fn __repr__(&self) -> String {
        let plan = self.plan();
        format!(
            "Run(samples={}, channels={}, sample_rate={}, t0={}, duration={}, preset={:?})",
            plan.samples,
            self.summary.channels.len(),
            plan.sample_rate,
            plan.t0,
            plan.duration,
            self.provenance.preset
        )
    }
}

/// Registers `simulate` and `Run`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Run>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    Ok(())
}
