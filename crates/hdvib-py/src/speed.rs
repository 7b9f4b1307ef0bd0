//! `hdvib.speed`: the input speed of a record without a tachometer
//! (hdvib::diagnostics::speed_track, docs/model.md §17.3).

use hdvib::diagnostics::speed_track::{estimate_speed_profile, SpeedError, SpeedOptions};
use numpy::PyArrayMethods;
use pyo3::prelude::*;

use crate::analysis::signal;
use crate::convert;
use crate::errors::{self, Kind};

/// The instantaneous input speed of the signal `x` (sampled at `fs` Hz), as `hdvib speed --json`
/// prints it: a dict of `time_s` (s, the STFT segments' centres) and `rpm` (1-D arrays), then
/// `order`, `order_hz` (the followed order's frequency, Hz), `amplitude` (its amplitude, the
/// signal's unit), `ridge_hz` (before the phase refinement), `prominence_db`, `guard_moved`
/// (the fraction of the strongest ridge's frequency followed instead, or None), `segment`,
/// `hop`, `jump_penalty`, `bandwidth_hz`, `band_hz`.
///
/// `order`: the order K of the input frequency followed (default 2, the carrier C0 with n = 2);
/// `near_hz`: a frequency near which it starts (default: the strongest ridge); `min_hz`,
/// `max_hz`: the search band (default near_hz/4 to 4 near_hz, else two bins to 1000 Hz);
/// `segment`: samples per STFT segment (default the largest power of two within 0.2 s);
/// `penalty`: the ridge's jump penalty, nepers per bin² (1); `bandwidth_hz`: the phase
/// demodulation's −6 dB bandwidth (one bin); `guard`: the wrong-harmonic guard's ratio (0.01; 0
/// turns it off). Raises `SignalError` (a record too short, an order above Nyquist, no ridge)
/// or `OptionError` (an option out of range).
#[pyfunction]
#[pyo3(signature = (x, fs, order = None, near_hz = None, min_hz = None, max_hz = None, segment = None, penalty = None, bandwidth_hz = None, guard = None))]
#[allow(clippy::too_many_arguments)]
pub fn speed(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    fs: f64,
    order: Option<f64>,
    near_hz: Option<f64>,
    min_hz: Option<f64>,
    max_hz: Option<f64>,
    segment: Option<usize>,
    penalty: Option<f64>,
    bandwidth_hz: Option<f64>,
    guard: Option<f64>,
) -> PyResult<PyObject> {
    let options = SpeedOptions {
        order,
        near_hz,
        min_hz,
        max_hz,
        segment_length: segment,
        jump_penalty: penalty,
        bandwidth_hz,
        guard_ratio: guard,
        ..Default::default()
    };
    let x = signal(x)?;
    let readonly = x.readonly();
    let samples = readonly.as_slice()?;
    let p = py
        .allow_threads(|| estimate_speed_profile(samples, fs, &options))
        .map_err(|e| match e {
            SpeedError::Parameter { .. } => errors::option(e.to_string()),
            other => errors::error(Kind::Signal, other.to_string()),
        })?;
    let value = serde_json::json!({
        "time_s": p.time_s,
        "rpm": p.rpm,
        "order": p.order,
        "order_hz": p.order_hz,
        "amplitude": p.amplitude,
        "ridge_hz": p.ridge_hz,
        "prominence_db": p.prominence_db,
        "guard_moved": p.guard_moved,
        "segment": p.segment_length,
        "hop": p.hop,
        "jump_penalty": p.jump_penalty,
        "bandwidth_hz": p.bandwidth_hz,
        "band_hz": p.band_hz,
    });
    convert::json(py, &value)
}

/// Adds `speed` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(speed, m)?)?;
    Ok(())
}
