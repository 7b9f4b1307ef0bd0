//! The analyses: `read`, `features`, `analyze`, `spectrum`, `envelope`, `indicators`, `orders`,
//! `modes`, `theory`, `stiffness`. Each
//! returns what the matching command writes as JSON (`--json`, or its JSON file), as Python
//! values by the rule of [`crate::convert`].

use std::path::PathBuf;

use hdvib::analysis::{
    analyze as run_analysis, analyze_envelope, condition_indicators, envelope_features,
    AnalysisError, AnalyzeOptions, EnvelopeBand, EnvelopeOptions, Speed,
};
use hdvib::features::{feature_lines, FeatureOptions};
use hdvib::kinematics::{FixedPart, Kinematics};
use hdvib::signal::{find_peaks, PeakOptions, SignalError, Window};
use hdvib::theory::spectra::{Direction, TheoryOptions};
use hdvib::{limits, Model};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::config::PyConfig;
use crate::convert;
use crate::errors::{self, Kind};

/// `x` as a contiguous 1-D float64 array (converted by `numpy.ascontiguousarray` if it is not
/// one already; no copy if it is).
pub(crate) fn signal<'py>(x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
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
            format!("x has shape {shape:?}: a signal is a 1-D array of samples"),
        ));
    }
    Ok(array.downcast_into::<PyArray1<f64>>()?)
}

/// The window named `name`.
fn window(name: &str) -> PyResult<Window> {
    name.parse::<Window>()
        .map_err(|e| errors::option(format!("window: {e}")))
}

/// The fixed part named `name`: `flexspline` or `circular-spline` (`circular_spline`).
pub(crate) fn fixed(name: &str) -> PyResult<FixedPart> {
    match name {
        "flexspline" => Ok(FixedPart::Flexspline),
        "circular-spline" | "circular_spline" => Ok(FixedPart::CircularSpline),
        other => Err(errors::option(format!(
            "fixed {other:?}: expected \"flexspline\" or \"circular-spline\""
        ))),
    }
}

/// Refuses a speed unless positive and at most the config's limit, rpm.
fn check_rpm(rpm: f64) -> PyResult<()> {
    if !(rpm.is_finite() && rpm > 0.0 && rpm <= limits::SPEED_RPM) {
        return Err(errors::option(format!(
            "rpm = {}: must be a positive number of revolutions per minute, at most {}",
            hdvib::error::number(rpm),
            hdvib::error::number(limits::SPEED_RPM)
        )));
    }
    Ok(())
}

/// Tooth counts `(nf, nc)` with `0 < nf < nc <= 10000`.
pub(crate) fn teeth(teeth: (i64, i64)) -> PyResult<(u32, u32)> {
    let (nf, nc) = teeth;
    if nf <= 0 || nc <= nf || nc > i64::from(limits::TEETH) {
        return Err(errors::option(format!(
            "teeth = ({nf}, {nc}): must be (NF, NC) with 0 < NF < NC <= {}, e.g. (200, 202)",
            limits::TEETH
        )));
    }
    Ok((nf as u32, nc as u32))
}

/// Reads one channel of a signal file, as `hdvib spectrum FILE --channel C --fs HZ` does: an
/// hdvib run (its directory or `run.json`; channel a name, default `yf.acc`), `.npy` (1-D or a
/// column of a 2-D array; `fs` required), `.csv` (a column by name or index; the rate from `fs`
/// or a `time` column) or `.wav` (PCM or float, any channel count). `channel` may be a str or
/// an int. The samples are brought into the physical unit as `--scale`, `--full-scale` and
/// `--sensitivity` do: `scale` physical units per count (of integer PCM; per stored value of
/// other files), or `full_scale` the value at a WAV's full scale, then divided by
/// `sensitivity` (volts per unit: a number, or text such as `"100mV/g"`); without a scale, a
/// WAV that hdvib wrote is read by the `run.json` beside it. Returns `(x, fs)`: the samples as
/// a float64 array and the sample rate in Hz. Raises `SignalError` with the command line's
/// message.
#[pyfunction]
#[pyo3(signature = (path, channel = None, fs = None, scale = None, full_scale = None, sensitivity = None))]
pub fn read<'py>(
    py: Python<'py>,
    path: PathBuf,
    channel: Option<&Bound<'py, PyAny>>,
    fs: Option<f64>,
    scale: Option<f64>,
    full_scale: Option<f64>,
    sensitivity: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
    let channel = match channel {
        None => None,
        Some(c) if c.is_instance_of::<PyString>() => Some(c.extract::<String>()?),
        Some(c) => Some(c.str()?.to_string()),
    };
    use hdvib_io::read::{Scale, Scaling, Sensitivity};
    if scale.is_some() && full_scale.is_some() {
        return Err(errors::io(hdvib_io::Error::Read(
            "scale and full_scale: give one".to_string(),
        )));
    }
    let sensitivity = match sensitivity {
        None => None,
        Some(s) => Some(Sensitivity::parse(&s.str()?.to_string()).map_err(errors::io)?),
    };
    let scaling = Scaling {
        scale: match (scale, full_scale) {
            (Some(x), _) => Some(Scale::PerCount(x)),
            (None, Some(x)) => Some(Scale::FullScale(x)),
            (None, None) => None,
        },
        sensitivity,
        unit: None,
    };
    let signal = py
        .allow_threads(|| {
            hdvib_io::read::read_signal_scaled(&path, channel.as_deref(), fs, &scaling)
        })
        .map_err(errors::io)?;
    Ok((PyArray1::from_vec(py, signal.samples), signal.sample_rate))
}

/// The feature frequencies of a drive, as `hdvib features --json` prints them: a dict of `fn`,
/// `fc` (the output frequency) and `mesh_hz` (Hz) and `lines`, a list of dicts
/// `{family, n, k, hz}` (families `C0`, `C-`, `C+` with their `±k fc` sidebands, `odd`, `fc`,
/// `mesh`).
///
/// `rpm`: input speed (rpm); `teeth`: `(nf, nc)`; `fixed`: `"flexspline"` (default; the
/// paper's rig) or `"circular-spline"`; `orders`: highest order n of fn (10); `sidebands`:
/// K of `±k fc`, k = 1..K, and of the output harmonics (6: `hdvib::analysis::DEFAULT_SIDEBANDS`,
/// as `analyze`); `mesh_harmonics` (2); `faults`: a `Config` whose `faults` (and `rollers.orbit`) add the fault families (`tooth`, `crack`,
/// `BPFO`, `BPFI`, `BSF`, `cage`; docs/model.md §13.5) with `fault_harmonics` harmonics (5) and
/// `fault_sidebands` sidebands of their modulation (6), as `hdvib features --faults`.
#[pyfunction]
#[pyo3(signature = (rpm, teeth = (200, 202), fixed = "flexspline", orders = 10, sidebands = hdvib::analysis::DEFAULT_SIDEBANDS, mesh_harmonics = 2, faults = None, fault_harmonics = 5, fault_sidebands = 6))]
#[allow(clippy::too_many_arguments)]
pub fn features(
    py: Python<'_>,
    rpm: f64,
    teeth: (i64, i64),
    fixed: &str,
    orders: u32,
    sidebands: u32,
    mesh_harmonics: u32,
    faults: Option<PyRef<'_, PyConfig>>,
    fault_harmonics: u32,
    fault_sidebands: u32,
) -> PyResult<PyObject> {
    check_rpm(rpm)?;
    let (nf, nc) = self::teeth(teeth)?;
    let fixed_part = self::fixed(fixed)?;
    let k = Kinematics::new(nf, nc, fixed_part, Kinematics::rpm_to_hz(rpm));
    let options = FeatureOptions {
        max_order: orders,
        sidebands,
        mesh_harmonics,
    };
    options
        .validate()
        .map_err(|e| errors::option(e.to_string()))?;
    let fault_lines = fault_families(
        faults.as_deref(),
        (nf, nc),
        fixed_part,
        fault_harmonics,
        fault_sidebands,
    )?
    .all_lines(k.input_hz);
    let set = py.allow_threads(|| feature_lines(&k, options).with_lines(fault_lines));
    convert::json(py, &serde_json::to_value(&set).unwrap_or_default())
}

/// The fault families of the config `faults` (none if `None`), as `--faults` gives them; an
/// error if they would list too many lines.
fn fault_families(
    faults: Option<&PyConfig>,
    teeth: (u32, u32),
    fixed: FixedPart,
    harmonics: u32,
    sidebands: u32,
) -> PyResult<hdvib::analysis::FaultFamilies> {
    let families = faults.map_or_else(Default::default, |c| {
        let c = &c.config;
        hdvib::faults::families(
            &c.faults,
            c.rollers.orbit.as_ref(),
            c.rollers.count,
            (teeth, fixed),
            harmonics.min(1000),
            sidebands.min(1000),
        )
    });
    families
        .validate()
        .map_err(|e| errors::option(fault_lines_message(&e)))?;
    Ok(families)
}

/// The message of too many fault lines, in the terms of the Python arguments.
fn fault_lines_message(e: &hdvib::features::FaultLinesError) -> String {
    e.to_string()
        .replace("--fault-harmonics", "fault_harmonics")
        .replace("--fault-sidebands", "fault_sidebands")
}

/// The exception of an analysis error, named by the Python arguments.
fn analysis_error(e: AnalysisError) -> PyErr {
    match e {
        AnalysisError::Option { .. } => errors::option(e.to_string()),
        AnalysisError::NoCarrier { .. } => {
            errors::error(Kind::Signal, format!("estimate_speed: {e}"))
        }
        AnalysisError::Features(e) => errors::option(format!("orders/sidebands: {e}")),
        AnalysisError::FaultLines(e) => errors::option(fault_lines_message(&e)),
        AnalysisError::Signal(e) => errors::error(Kind::Signal, e.to_string()),
        AnalysisError::Unresolvable { .. } => errors::error(
            Kind::Signal,
            e.to_string().replace("`hdvib spectrum`", "hdvib.spectrum"),
        ),
    }
}

/// Matches the spectral peaks of the signal `x` (sampled at `fs` Hz) to the feature
/// frequencies of a drive, as `hdvib analyze --json` reports it: a dict of `fn`, `fc` (Hz),
/// `speed_estimated`, `matched` (a list of `{family, n, k, predicted_hz, measured_hz,
/// amplitude, evidence}`: only matches that pass the test of their frequency uncertainty,
/// docs/model.md §9.16), `unmatched` (`{hz, amplitude}`, strongest first), `energy_share`
/// (carriers, odd orders, output harmonics, mesh band, other), `amplitude_unit`,
/// `amplitude_convention` (a sinusoid of amplitude A reads A), `resolution`, and when there are
/// any `clusters` (peaks of lines the record cannot resolve), `rejected`, `coincidences`,
/// `warnings`.
///
/// `teeth`: `(nf, nc)`; `rpm`: the input speed, or `estimate_speed=True` to find it from the
/// carriers (within ±2 % of `rpm_near` if given, else fn in 1..200 Hz); `fixed` as for
/// `features`; `window` (`"hann"`, `"rectangular"`, `"hamming"`, `"blackman-harris"`,
/// `"flat-top"`); `tolerance_hz` (default: each peak's own, 4 standard deviations); `orders`
/// (default: the even order covering the highest detected peak, at least 10, at most 20); `sidebands` (6); `unit`: the signal's unit, reported
/// as `amplitude_unit`; `faults`: a `Config` whose faults' families are matched too
/// (`fault_harmonics` 5, `fault_sidebands` 6), as `hdvib analyze --faults`.
#[pyfunction]
#[pyo3(signature = (x, fs, teeth = (200, 202), rpm = None, estimate_speed = false, rpm_near = None, fixed = "flexspline", window = "hann", tolerance_hz = None, orders = None, sidebands = hdvib::analysis::DEFAULT_SIDEBANDS, unit = None, faults = None, fault_harmonics = 5, fault_sidebands = 6))]
#[allow(clippy::too_many_arguments)]
pub fn analyze(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    fs: f64,
    teeth: (i64, i64),
    rpm: Option<f64>,
    estimate_speed: bool,
    rpm_near: Option<f64>,
    fixed: &str,
    window: &str,
    tolerance_hz: Option<f64>,
    orders: Option<u32>,
    sidebands: u32,
    unit: Option<String>,
    faults: Option<PyRef<'_, PyConfig>>,
    fault_harmonics: u32,
    fault_sidebands: u32,
) -> PyResult<PyObject> {
    let speed = match (rpm, estimate_speed) {
        (Some(_), true) => {
            return Err(errors::option(
                "rpm and estimate_speed=True: give one of them, not both",
            ))
        }
        (Some(rpm), false) => {
            if rpm_near.is_some() {
                return Err(errors::option(
                    "rpm_near: only with estimate_speed=True (rpm gives the speed)",
                ));
            }
            Speed::Rpm(rpm)
        }
        (None, true) => Speed::Estimate { near_rpm: rpm_near },
        (None, false) => {
            return Err(errors::option(
                "the input speed is needed: give rpm, or estimate_speed=True",
            ))
        }
    };
    let options = AnalyzeOptions {
        teeth: self::teeth(teeth)?,
        fixed: self::fixed(fixed)?,
        speed,
        window: self::window(window)?,
        tolerance_hz,
        orders,
        sidebands,
        faults: fault_families(
            faults.as_deref(),
            self::teeth(teeth)?,
            self::fixed(fixed)?,
            fault_harmonics,
            fault_sidebands,
        )?,
    };
    let x = signal(x)?;
    let readonly = x.readonly();
    let samples = readonly.as_slice()?;
    let mut analysis = py
        .allow_threads(|| run_analysis(samples, fs, &options))
        .map_err(analysis_error)?;
    analysis.report.amplitude_unit = unit;
    convert::json(
        py,
        &serde_json::to_value(&analysis.report).unwrap_or_default(),
    )
}

/// The amplitude spectrum of the signal `x` (sampled at `fs` Hz) and its peaks, as
/// `hdvib spectrum` writes them (`spectrum.npy`, `peaks.csv`): a dict of `frequency_hz` and
/// `amplitude` (float64 arrays; one-sided, a sinusoid of amplitude A reads A, the mean removed),
/// `frequency_step` (Hz), `amplitude_convention`, and `peaks`: a dict of arrays `frequency_hz`,
/// `amplitude`, `floor`, `above_floor_db`, `prominence_db` (refined peaks, default detection).
///
/// `window`: `"hann"` (default), `"rectangular"`, `"hamming"`, `"blackman-harris"`,
/// `"flat-top"`; `welch`: Welch-average segments of this many samples (50 % overlap) instead of
/// one spectrum of the record.
#[pyfunction]
#[pyo3(signature = (x, fs, window = "hann", welch = None))]
pub fn spectrum(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    fs: f64,
    window: &str,
    welch: Option<usize>,
) -> PyResult<PyObject> {
    let window = self::window(window)?;
    let x = signal(x)?;
    let readonly = x.readonly();
    let samples = readonly.as_slice()?;
    let value = py
        .allow_threads(|| {
            let s = hdvib::analysis::spectrum_of(samples, fs, window, welch)?;
            let peaks = find_peaks(&s, &PeakOptions::default());
            Ok(hdvib_io::report::spectrum(&s, &peaks))
        })
        .map_err(|e: SignalError| match e {
            SignalError::Parameter {
                name: "segment_length",
                value,
                expected,
            } => errors::option(format!("welch = {value}: {expected}")),
            SignalError::SegmentTooLong { segment, record } => errors::error(
                Kind::Signal,
                format!("welch = {segment}: longer than the record of {record} samples"),
            ),
            other => errors::error(Kind::Signal, other.to_string()),
        })?;
    convert::json(py, &value)
}

/// The kinematics of a drive of `teeth` at `rpm`, for matching (`None` without `rpm`).
fn drive(teeth: (i64, i64), fixed: &str, rpm: Option<f64>) -> PyResult<Option<Kinematics>> {
    let Some(rpm) = rpm else {
        return Ok(None);
    };
    check_rpm(rpm)?;
    let (nf, nc) = self::teeth(teeth)?;
    Ok(Some(Kinematics::new(
        nf,
        nc,
        self::fixed(fixed)?,
        Kinematics::rpm_to_hz(rpm),
    )))
}

/// Envelope analysis of the signal `x` (sampled at `fs` Hz), as `hdvib envelope --json` reports
/// it: a dict of `band` (`[lo, hi]` Hz, the -6 dB edges), `taper_hz`, `auto`, `band_kurtosis`,
/// `band_warning` (with `auto=True`: why no band was found, else `None`),
/// `peaks` (a list of `{hz, amplitude}`, strongest first), `matched` (`{family, n, k,
/// predicted_hz, measured_hz, amplitude}`), `unmatched`, `tolerance_hz`, `frequency_step`,
/// `amplitude_unit`, `amplitude_convention` (an envelope `1 + m cos 2π fm t` reads `m` at `fm`);
/// plus `frequency_hz` and `amplitude`, the envelope spectrum (float64 arrays), and `kurtogram`
/// (with `auto=True`: `sample_rate`, `record_length`, `levels` (a list of `{level, bands,
/// band_width_hz, samples, kurtosis}`) and `best`; else `None`).
///
/// `band`: `(lo, hi)` Hz with `0 <= lo < hi <= fs/2`, or `auto=True` for the band of largest
/// spectral kurtosis (the fast kurtogram up to `levels`, default `log2(len(x)) - 7`, at most
/// 10); `taper`: the width of each raised-cosine band edge, a fraction of the band (0.1);
/// `window` of the envelope spectrum (`"hann"`); with `rpm` (and `teeth`, `fixed`, `orders` as
/// for `analyze`) the peaks are matched to the drive's lines; `tolerance_hz` (default two bins);
/// `unit`: the signal's unit, reported as `amplitude_unit`. `max_hz`: with `auto`, choose among
/// the bands that end at or below it (Hz; e.g. a sensor's anti-alias cutoff). `faults`: a `Config`
/// whose faults' families (`fault_harmonics` 5, `fault_sidebands` 6) are matched too, as
/// `hdvib envelope --faults`; with them and `auto` but no `levels`, the kurtogram's finest bands
/// are 3 times the largest fault frequency wide.
#[pyfunction]
#[pyo3(signature = (x, fs, band = None, auto = false, levels = None, taper = hdvib::signal::DEFAULT_TAPER, window = "hann", teeth = (200, 202), rpm = None, fixed = "flexspline", orders = 10, tolerance_hz = None, unit = None, max_hz = None, faults = None, fault_harmonics = 5, fault_sidebands = 6))]
#[allow(clippy::too_many_arguments)]
pub fn envelope(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    fs: f64,
    band: Option<(f64, f64)>,
    auto: bool,
    levels: Option<u32>,
    taper: f64,
    window: &str,
    teeth: (i64, i64),
    rpm: Option<f64>,
    fixed: &str,
    orders: u32,
    tolerance_hz: Option<f64>,
    unit: Option<String>,
    max_hz: Option<f64>,
    faults: Option<PyRef<'_, PyConfig>>,
    fault_harmonics: u32,
    fault_sidebands: u32,
) -> PyResult<PyObject> {
    let band = match (band, auto) {
        (Some((low_hz, high_hz)), false) => {
            if levels.is_some() {
                return Err(errors::option("levels: only with auto=True"));
            }
            EnvelopeBand::Given { low_hz, high_hz }
        }
        (None, true) => EnvelopeBand::Auto {
            max_level: levels,
            max_hz,
        },
        _ => {
            return Err(errors::option(
                "give band=(lo, hi) in Hz, or auto=True for the kurtogram's band (one of them)",
            ))
        }
    };
    let lines = match drive(teeth, fixed, rpm)? {
        Some(k) => {
            let (nf, nc) = self::teeth(teeth)?;
            let families = fault_families(
                faults.as_deref(),
                (nf, nc),
                self::fixed(fixed)?,
                fault_harmonics,
                fault_sidebands,
            )?;
            Some(
                envelope_features(&k, orders)
                    .map_err(analysis_error)?
                    .with_lines(families.envelope_lines(k.input_hz)),
            )
        }
        None => None,
    };
    // As hdvib envelope: with fault lines and no levels, the finest bands pass the faults.
    let band = match band {
        EnvelopeBand::Auto {
            max_level: None,
            max_hz,
        } => EnvelopeBand::Auto {
            max_level: lines
                .as_ref()
                .and_then(|set| hdvib::analysis::kurtogram_level_for_faults(set, fs)),
            max_hz,
        },
        other => other,
    };
    let options = EnvelopeOptions {
        taper,
        window: self::window(window)?,
        tolerance_hz,
        ..EnvelopeOptions::new(band)
    };
    let x = signal(x)?;
    let readonly = x.readonly();
    let samples = readonly.as_slice()?;
    let mut analysis = py
        .allow_threads(|| analyze_envelope(samples, fs, &options, lines.as_ref()))
        .map_err(analysis_error)?;
    analysis.report.amplitude_unit = unit;
    let mut value = serde_json::to_value(&analysis.report).unwrap_or_default();
    value["frequency_hz"] = analysis.spectrum.frequencies().into();
    value["amplitude"] = analysis.spectrum.amplitude.clone().into();
    value["kurtogram"] = serde_json::to_value(&analysis.kurtogram).unwrap_or_default();
    convert::json(py, &value)
}

/// The condition indicators of the signal `x`, as `hdvib indicators --json` prints them: a dict
/// of `samples`, `mean`, `rms` (of the samples as given), `peak` (max |x|), `crest_factor`,
/// `kurtosis` (Pearson's: 3 for Gaussian noise), `skewness`, `sideband_ratios` (with `rpm`: a
/// list of `{family, n, carrier_hz, carrier_amplitude, sidebands_found, amplitude_ratio
/// (Σ A_k / A_0), energy_ratio (Σ A_k² / A_0²)}` for each carrier the spectrum shows),
/// `tolerance_hz` and `amplitude_unit`.
///
/// `fs` (Hz) is needed only for the sideband ratios, which are measured when `rpm` is given (with
/// `teeth`, `fixed`, `orders`, `sidebands` (6) as for `analyze`, on a `window` spectrum, matched
/// within `tolerance_hz`, default two bins); the record must resolve fc.
///
/// With `shaft` (`"wave"`, `"output"`, `"flexspline"`, `"circular"`), as
/// `hdvib indicators --shaft --json`: also the gear metrics of that shaft's time-synchronous
/// average (as `tsa` computes it, with `fs`, `angle` or `rpm` or `tacho` with `ppr` (`rpm`
/// gives the TSA's speed only without `angle` and `tacho`),
/// `revolutions`, `points_per_rev`, `carrier_harmonics`, `shaft_harmonics`): the keys `fm0`,
/// `fm4`, `m6a`, `m8a`, `na4`, `nb4`, `er`, `sideband_index`, `sideband_level_factor` (None
/// where undefined) and `tsa`, a dict of the average's zero-order figures (`shaft`,
/// `revolutions`, `points_per_rev`, `rms`, `kurtosis`, `crest_factor`, `peak`,
/// `peak_to_peak`, `sideband_order`, `nb4_band`, `records`, `notes`; docs/model.md §17.2).
/// `history`: the run's earlier records for NA4's and NB4's run-ensemble normalisation, oldest
/// first, each a dict that `tsa` returned for it (or its `tsa` array; same shaft and points
/// per revolution).
#[pyfunction]
#[pyo3(signature = (x, fs = None, teeth = (200, 202), rpm = None, fixed = "flexspline", orders = 10, sidebands = hdvib::analysis::DEFAULT_SIDEBANDS, window = "hann", tolerance_hz = None, unit = None, *, shaft = None, angle = None, tacho = None, ppr = None, revolutions = None, points_per_rev = None, carrier_harmonics = hdvib::diagnostics::tsa::DEFAULT_CARRIER_HARMONICS, shaft_harmonics = hdvib::diagnostics::tsa::DEFAULT_SHAFT_HARMONICS, history = None))]
#[allow(clippy::too_many_arguments)]
pub fn indicators(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    fs: Option<f64>,
    teeth: (i64, i64),
    rpm: Option<f64>,
    fixed: &str,
    orders: u32,
    sidebands: u32,
    window: &str,
    tolerance_hz: Option<f64>,
    unit: Option<String>,
    shaft: Option<&str>,
    angle: Option<&Bound<'_, PyAny>>,
    tacho: Option<&Bound<'_, PyAny>>,
    ppr: Option<u32>,
    revolutions: Option<usize>,
    points_per_rev: Option<usize>,
    carrier_harmonics: usize,
    shaft_harmonics: usize,
    history: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyObject> {
    if shaft.is_none()
        && (angle.is_some()
            || tacho.is_some()
            || ppr.is_some()
            || revolutions.is_some()
            || points_per_rev.is_some()
            || history.is_some())
    {
        return Err(errors::option(
            "angle, tacho, ppr, revolutions, points_per_rev and history: only with shaft= (the \
             gear metrics of that shaft's TSA)",
        ));
    }
    if shaft.is_some() && fs.is_none() {
        return Err(errors::option(
            "shaft given without fs: the shaft's TSA needs the sample rate",
        ));
    }
    let lines = match (drive(teeth, fixed, rpm)?, fs) {
        (None, _) => None,
        (Some(_), None) => {
            return Err(errors::option(
                "rpm given without fs: the sideband ratios need the sample rate",
            ))
        }
        (Some(k), Some(fs)) => {
            let options = FeatureOptions {
                max_order: orders,
                sidebands,
                mesh_harmonics: 2,
            };
            options
                .validate()
                .map_err(|e| errors::option(format!("orders/sidebands: {e}")))?;
            Some((fs, feature_lines(&k, options)))
        }
    };
    let window = self::window(window)?;
    let x = signal(x)?;
    let readonly = x.readonly();
    let samples = readonly.as_slice()?;
    let mut report = py
        .allow_threads(|| {
            condition_indicators(
                samples,
                lines.as_ref().map(|(fs, l)| (*fs, l)),
                window,
                tolerance_hz,
            )
        })
        .map_err(analysis_error)?;
    report.amplitude_unit = unit;
    let Some(shaft) = shaft else {
        return convert::json(py, &serde_json::to_value(&report).unwrap_or_default());
    };
    let args = crate::tsa::AverageArgs {
        shaft,
        angle,
        // rpm gives the TSA's speed unless angle or tacho does (then it only matches carriers).
        rpm: rpm.filter(|_| angle.is_none() && tacho.is_none()),
        tacho,
        ppr,
        teeth,
        fixed,
        revolutions,
        points_per_rev,
        carrier_harmonics,
        shaft_harmonics,
    };
    let a = crate::tsa::average(py, samples, fs.unwrap_or_default(), &args)?;
    let value = crate::tsa::gear_report(py, &report, &a, history)?;
    convert::json(py, &value)
}

/// The model of a config (validated, contact models resolved), without the GIL.
fn model_of(py: Python<'_>, config: &PyConfig) -> PyResult<Model> {
    let c = config.config.clone();
    py.allow_threads(|| Model::new(&c)).map_err(errors::config)
}

/// The modes of the time-averaged model of `config`, as `hdvib modes --json` prints them (and
/// `modes.json` holds): `dof_names`, `masses` (kg, kg·m²), `stiffness_over_mass` (1/s², a 9×9
/// array) and `damping_over_mass` (1/s), `units`, and `modes`: a list of dicts (natural_hz and
/// damped_hz in Hz, damping_ratio, eigenvalues `[re, im]` in 1/s, shape (9×2: re, im per DoF),
/// energy_share, dominant, description, kind, whirl, residual).
#[pyfunction]
pub fn modes(py: Python<'_>, config: PyRef<'_, PyConfig>) -> PyResult<PyObject> {
    let model = model_of(py, &config)?;
    drop(config);
    let value = py
        .allow_threads(|| {
            let linear = model.linear_model()?;
            let modes = linear.modes();
            Ok::<_, hdvib::modal::LinearModelError>(hdvib_io::report::modes(&linear, &modes))
        })
        .map_err(|e| errors::error(Kind::Simulation, e.to_string()))?;
    convert::json(py, &value)
}

/// The paper's line spectra (Sec. 4.3, Fig. 10-11) for the drive of `config`, as `theory.json`
/// of `hdvib theory` holds them: `fn`, `fc` (Hz), `mesh_angle` (rad), `direction`,
/// `convention`, and `spectra`: for each of kfc, e, s, xe, f1, kwfy (kwfx with `direction="x"`),
/// c2, f2, f3 a dict of `unit`, `meaning` and `lines` (a list of dicts `{hz, amplitude,
/// phase_rad, input_order, output_order, family, n, k}`). `direction`: `"y"` (default, the
/// accelerometer's axis) or `"x"`.
#[pyfunction]
#[pyo3(signature = (config, direction = "y"))]
pub fn theory(py: Python<'_>, config: PyRef<'_, PyConfig>, direction: &str) -> PyResult<PyObject> {
    let direction = match direction {
        "y" => Direction::Y,
        "x" => Direction::X,
        other => {
            return Err(errors::option(format!(
                "direction {other:?}: expected \"y\" or \"x\""
            )))
        }
    };
    let model = model_of(py, &config)?;
    drop(config);
    let options = TheoryOptions {
        direction,
        ..TheoryOptions::default()
    };
    let value = py
        .allow_threads(|| model.theory(&options).map(|t| hdvib_io::report::theory(&t)))
        .map_err(|e| errors::error(Kind::Simulation, e.to_string()))?;
    convert::json(py, &value)
}

/// The contact models' equivalent stiffnesses for `config`, as `stiffness.json` of
/// `hdvib stiffness` holds them: `mesh` (the meshing force model's inputs, per-tooth forces,
/// force_x, force_y (N), moment (N·m), stiffness kfc (N/m), angle alpha_fc (rad), radius r_fc
/// (m), and the config's given values) and `rollers` (undeformed radius and mean deflection (m),
/// and for the `stiffness` and `literal` forms the Eq. 16 series of x, y, tau in N/m).
#[pyfunction]
pub fn stiffness(py: Python<'_>, config: PyRef<'_, PyConfig>) -> PyResult<PyObject> {
    let c = config.config.clone();
    drop(config);
    let value = py
        .allow_threads(|| {
            hdvib::model::stiffness_report(&c).map(|r| hdvib_io::report::stiffness(&c, &r))
        })
        .map_err(errors::config)?;
    convert::json(py, &value)
}

/// The shaft angle at every sample for `orders`: given (`angle`, rad), from a constant `rpm`, or
/// from a tacho pulse train `tacho` with `ppr` pulses per revolution (one of them).
pub(crate) fn shaft_angle(
    angle: Option<&Bound<'_, PyAny>>,
    rpm: Option<f64>,
    tacho: Option<&Bound<'_, PyAny>>,
    ppr: Option<u32>,
    samples: usize,
    fs: f64,
) -> PyResult<Vec<f64>> {
    let given = [angle.is_some(), rpm.is_some(), tacho.is_some()];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(errors::option(
            "give the input shaft's angle as one of angle= (rad at every sample), rpm= (a \
             constant speed) or tacho= with ppr= (a pulse train)",
        ));
    }
    if let Some(a) = angle {
        return Ok(signal(a)?.readonly().as_slice()?.to_vec());
    }
    if let Some(rpm) = rpm {
        if !(rpm.is_finite() && rpm != 0.0 && rpm.abs() <= limits::SPEED_RPM) {
            return Err(errors::option(format!(
                "rpm = {}: must be a nonzero number of revolutions per minute, at most {} in size",
                hdvib::error::number(rpm),
                hdvib::error::number(limits::SPEED_RPM)
            )));
        }
        return Ok(hdvib::signal::angle_at_constant_speed(rpm, samples, fs));
    }
    let ppr = match ppr {
        Some(n) if (1..=1_000_000).contains(&n) => n,
        other => {
            return Err(errors::option(format!(
                "ppr = {}: a tacho needs a whole number of pulses per revolution, 1 to 1000000",
                other.map_or_else(|| "None".to_string(), |n| n.to_string())
            )))
        }
    };
    let pulses = signal(tacho.expect("one of the three is given"))?;
    let pulses = pulses.readonly();
    hdvib::signal::angle_from_tacho(pulses.as_slice()?, fs, ppr)
        .map_err(|e| errors::error(Kind::Signal, format!("tacho: {e}")))
}

/// Order analysis of the signal `x` (sampled at `fs` Hz), as `hdvib orders --json` reports it:
/// a dict of `ratio`, `output_order`, `revolutions`, `samples_per_rev`, `max_order`, `min_rpm`,
/// `max_rpm`, `tolerance_order`, `direction`, `speed_power`, `matched` (a list of `{family, n,
/// k, predicted_order, measured_order, amplitude}`), `unmatched` (`{order, amplitude}`,
/// strongest first), `amplitude_unit`, `amplitude_convention`; plus `order` and `amplitude`, the
/// order spectrum (float64 arrays).
///
/// The input shaft's angle is one of `angle` (rad at every sample, unwrapped, e.g. a run's
/// `w.angle`), `rpm` (a constant speed) or `tacho` (a 0/1 or TTL-like pulse train sampled with
/// `x`) with `ppr` pulses per revolution. `teeth`, `fixed` as for `features`; `max_order` (20):
/// the highest order, carriers matched for even n up to it; `samples_per_rev` (default 4 ×
/// `max_order`); `window` ("hann"); `tolerance` (orders, default two bins); `sidebands` (6);
/// `prominence` (6 dB); `direction`: "monotone" (the default: the whole record, which must turn
/// one way), "forward" or "reverse" (only that direction's strokes, joined); `speed_power` (0):
/// refer amplitudes to the top speed by `(top / speed)^P`, 2 for an acceleration, with samples
/// below `min_speed` (0.05) of the top speed left out; `unit` as for `analyze`.
#[pyfunction]
#[pyo3(signature = (x, fs, angle = None, rpm = None, tacho = None, ppr = None, teeth = (200, 202), fixed = "flexspline", max_order = 20.0, samples_per_rev = None, window = "hann", tolerance = None, sidebands = hdvib::analysis::DEFAULT_SIDEBANDS, prominence = 6.0, direction = "monotone", speed_power = 0.0, min_speed = 0.05, unit = None))]
#[allow(clippy::too_many_arguments)]
pub fn orders(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    fs: f64,
    angle: Option<&Bound<'_, PyAny>>,
    rpm: Option<f64>,
    tacho: Option<&Bound<'_, PyAny>>,
    ppr: Option<u32>,
    teeth: (i64, i64),
    fixed: &str,
    max_order: f64,
    samples_per_rev: Option<usize>,
    window: &str,
    tolerance: Option<f64>,
    sidebands: u32,
    prominence: f64,
    direction: &str,
    speed_power: f64,
    min_speed: f64,
    unit: Option<String>,
) -> PyResult<PyObject> {
    use hdvib::analysis::{analyze_orders, OrderAnalysisOptions, OrderError};
    use hdvib::signal::{Direction as Travel, OrderOptions};
    let direction = match direction {
        "monotone" => Travel::Monotone,
        "forward" => Travel::Forward,
        "reverse" => Travel::Reverse,
        other => {
            return Err(errors::option(format!(
                "direction {other:?}: expected \"monotone\", \"forward\" or \"reverse\""
            )))
        }
    };
    if !(prominence.is_finite() && prominence >= 0.0) {
        return Err(errors::option(format!(
            "prominence = {}: must be a finite number of dB >= 0",
            hdvib::error::number(prominence)
        )));
    }
    let mut order = OrderOptions::new(max_order);
    if let Some(n) = samples_per_rev {
        order.samples_per_rev = n;
    }
    order.direction = direction;
    order.speed_power = speed_power;
    order.min_speed_fraction = min_speed;
    let options = OrderAnalysisOptions {
        teeth: self::teeth(teeth)?,
        fixed: self::fixed(fixed)?,
        order,
        window: self::window(window)?,
        tolerance,
        sidebands,
        peaks: PeakOptions {
            min_prominence_db: prominence,
            ..Default::default()
        },
    };
    let x = signal(x)?;
    let readonly = x.readonly();
    let samples = readonly.as_slice()?;
    let angle = shaft_angle(angle, rpm, tacho, ppr, samples.len(), fs)?;
    let mut analysis = py
        .allow_threads(|| analyze_orders(samples, &angle, fs, &options))
        .map_err(|e| match e {
            OrderError::Analysis(e) => analysis_error(e),
            OrderError::Signal(SignalError::Parameter {
                name,
                value,
                expected,
            }) => {
                let name = match name {
                    "min_speed_fraction" => "min_speed",
                    other => other,
                };
                errors::option(format!("{name} = {value}: {expected}"))
            }
            other => errors::error(Kind::Signal, other.to_string()),
        })?;
    analysis.report.amplitude_unit = unit;
    let mut value = serde_json::to_value(&analysis.report).unwrap_or_default();
    value["order"] = analysis.spectrum.frequencies().into();
    value["amplitude"] = analysis.spectrum.amplitude.clone().into();
    convert::json(py, &value)
}

/// Registers the analyses.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(features, m)?)?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(spectrum, m)?)?;
    m.add_function(wrap_pyfunction!(envelope, m)?)?;
    m.add_function(wrap_pyfunction!(indicators, m)?)?;
    m.add_function(wrap_pyfunction!(orders, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(theory, m)?)?;
    m.add_function(wrap_pyfunction!(stiffness, m)?)?;
    Ok(())
}
