//! `vold_kalman`: the Vold-Kalman order-tracking filter of `hdvib orders --vk` on NumPy arrays
//! (docs/model.md §17.4).

use hdvib::diagnostics::vold_kalman::{vold_kalman as track, VkOptions};
use hdvib::signal::SignalError;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::analysis::{shaft_angle, signal};
use crate::errors::{self, Kind};

/// Tracks `orders` of the input shaft in the signal `x` (sampled at `fs` Hz) with the
/// second-generation Vold-Kalman filter, all at once, as `hdvib orders --vk` does.
///
/// The shaft is one of `angle` (rad at every sample, unwrapped), `rpm` (a constant speed, or an
/// array of the speed at every sample, rpm, integrated to the angle) or `tacho` with `ppr`.
/// `bandwidth_hz` (1.0): the full −3 dB bandwidth of each order's filter, Hz; `differences` (1):
/// the order of the structural equation's differences, 1 or 2.
///
/// Returns a dict: `orders`, a list of `{order, time_s, amplitude, phase, waveform}` (float64
/// arrays, one value per sample: a component `A cos(k θ + φ)` reads amplitude `A`, phase `φ` in
/// rad), and `bandwidth_hz`, `differences`, `weighting` (the factor r), `sample_rate`.
#[pyfunction]
#[pyo3(signature = (x, fs, orders, angle = None, rpm = None, tacho = None, ppr = None, bandwidth_hz = 1.0, differences = 1))]
#[allow(clippy::too_many_arguments)]
pub fn vold_kalman(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    fs: f64,
    orders: Vec<f64>,
    angle: Option<&Bound<'_, PyAny>>,
    rpm: Option<&Bound<'_, PyAny>>,
    tacho: Option<&Bound<'_, PyAny>>,
    ppr: Option<u32>,
    bandwidth_hz: f64,
    differences: u32,
) -> PyResult<PyObject> {
    let x = signal(x)?;
    let readonly = x.readonly();
    let samples = readonly.as_slice()?;
    // rpm: a number (constant speed) or an array (the speed at every sample).
    let (constant, varying) = match rpm {
        Some(r) if r.extract::<f64>().is_ok() => (Some(r.extract::<f64>()?), None),
        Some(r) => (None, Some(r)),
        None => (None, None),
    };
    let angle = match varying {
        Some(r) => {
            if angle.is_some() || tacho.is_some() {
                return Err(errors::option(
                    "give the input shaft's angle as one of angle=, rpm= or tacho= with ppr=",
                ));
            }
            let r = signal(r)?;
            let r = r.readonly();
            let r = r.as_slice()?;
            if r.len() != samples.len() {
                return Err(errors::option(format!(
                    "rpm has {} values: give one per sample of x ({}), or a number",
                    r.len(),
                    samples.len()
                )));
            }
            hdvib::signal::angle_from_speed(r, fs)
                .map_err(|e| errors::error(Kind::Signal, format!("rpm: {e}")))?
        }
        None => shaft_angle(angle, constant, tacho, ppr, samples.len(), fs)?,
    };
    let options = VkOptions {
        bandwidth_hz,
        differences,
    };
    let vk = py
        .allow_threads(|| track(samples, &angle, fs, &orders, &options))
        .map_err(|e| match e {
            SignalError::Parameter {
                name,
                value,
                expected,
            } => errors::option(format!("{name} = {value}: {expected}")),
            other => errors::error(Kind::Signal, other.to_string()),
        })?;
    let n = samples.len();
    let time: Vec<f64> = (0..n).map(|j| j as f64 / fs).collect();
    let list = PyList::empty(py);
    for o in vk.orders {
        let d = PyDict::new(py);
        d.set_item("order", o.order)?;
        d.set_item("time_s", PyArray1::from_vec(py, time.clone()))?;
        d.set_item("amplitude", PyArray1::from_vec(py, o.amplitude))?;
        d.set_item("phase", PyArray1::from_vec(py, o.phase))?;
        d.set_item("waveform", PyArray1::from_vec(py, o.waveform))?;
        list.append(d)?;
    }
    let out = PyDict::new(py);
    out.set_item("orders", list)?;
    out.set_item("bandwidth_hz", vk.bandwidth_hz)?;
    out.set_item("differences", vk.differences)?;
    out.set_item("weighting", vk.weighting)?;
    out.set_item("sample_rate", vk.sample_rate)?;
    Ok(out.into_any().unbind())
}

/// Registers `vold_kalman`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(vold_kalman, m)?)?;
    Ok(())
}
