//! `reproduce()`: the paper's experiments run and compared with the paper, as the summary of
//! `hdvib reproduce` (its `summary.json` without the list of files: this writes none).

use std::sync::Mutex;
use std::time::Instant;

use hdvib::reproduce::{Observer, ReproduceError, ReproduceOptions};
use pyo3::prelude::*;

use crate::convert;
use crate::errors::{self, Kind};
use crate::run::SIGNAL_CHECK;

/// Stops the run at a signal (Ctrl-C): checked at most every [`SIGNAL_CHECK`], and only on the
/// calling thread, which Python's handlers run on (so within the experiments, which run on
/// worker threads, a signal takes effect when they end).
struct Signals {
    main: std::thread::ThreadId,
    last: Mutex<Instant>,
    error: Mutex<Option<PyErr>>,
}

impl Observer for Signals {
    fn cancelled(&self) -> bool {
        if let Ok(error) = self.error.lock() {
            if error.is_some() {
                return true;
            }
        }
        if std::thread::current().id() != self.main {
            return false;
        }
        let due = self.last.lock().is_ok_and(|mut last| {
            let due = last.elapsed() >= SIGNAL_CHECK;
            if due {
                *last = Instant::now();
            }
            due
        });
        if !due {
            return false;
        }
        match Python::with_gil(|py| py.check_signals()) {
            Ok(()) => false,
            Err(e) => {
                if let Ok(mut error) = self.error.lock() {
                    *error = Some(e);
                }
                true
            }
        }
    }
}

/// The paper's experiments (Exp. 1-4 of Table 5) simulated, analysed and compared with the paper
/// and the theory, with the theory line spectra, the contact stiffnesses, the modal analysis
/// and the carriers' origins: what `hdvib reproduce` finds, as the dict its `summary.json`
/// holds (`hdvib_version`, `mode`, `wall_time_s` in s, `parameters`, `experiments`,
/// `decoupling`, `modes`, `roller_orders`, `carrier_origins`, `disagreements`), without the
/// `files` of the report (this writes none). `quick`: 4 response periods per experiment instead
/// of 10 (default `False`, as `hdvib reproduce`; a quick run takes some 3 s). Ctrl-C raises
/// `KeyboardInterrupt` (during the experiments, once they end). Errors: `SimulationError`.
#[pyfunction]
#[pyo3(signature = (quick = false))]
pub fn reproduce(py: Python<'_>, quick: bool) -> PyResult<PyObject> {
    let signals = Signals {
        main: std::thread::current().id(),
        last: Mutex::new(Instant::now()),
        error: Mutex::new(None),
    };
    let options = ReproduceOptions { quick };
    let result = py.allow_threads(|| hdvib::reproduce::reproduce(&options, &signals));
    let interrupt = signals.error.into_inner().ok().flatten();
    let r = match (result, interrupt) {
        (_, Some(e)) => return Err(e),
        (Ok(r), None) => r,
        (Err(ReproduceError::Cancelled), None) => {
            return Err(errors::error(Kind::Simulation, "reproduce was stopped"))
        }
        (Err(e), None) => return Err(errors::error(Kind::Simulation, e.to_string())),
    };
    let value = serde_json::to_value(&r.summary)
        .map_err(|e| errors::error(Kind::Simulation, e.to_string()))?;
    convert::json(py, &value)
}

/// Adds `reproduce` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(reproduce, m)?)?;
    Ok(())
}
