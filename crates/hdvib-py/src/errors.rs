//! The exceptions of the package. The classes live in Python (`hdvib/errors.py`, where multiple
//! inheritance is plain: `ConfigError(HdvibError, ValueError)`); the bindings raise them by name
//! with the one-line messages of the command line.

use std::path::Path;

use pyo3::prelude::*;
use pyo3::types::PyType;

/// Which exception of `hdvib.errors` to raise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `ConfigError`: a config key, value, file or preset that is not valid.
    Config,
    /// `SignalError`: a signal that cannot be read or analysed.
    Signal,
    /// `OptionError`: an argument of a function out of range (a window, tooth counts, a speed).
    Option,
    /// `SimulationError`: a simulation or analysis that failed on valid input.
    Simulation,
    /// `OutputError`: an output that cannot be written.
    Output,
}

impl Kind {
    /// The class name in `hdvib.errors`.
    fn class_name(self) -> &'static str {
        match self {
            Kind::Config => "ConfigError",
            Kind::Signal => "SignalError",
            Kind::Option => "OptionError",
            Kind::Simulation => "SimulationError",
            Kind::Output => "OutputError",
        }
    }
}

/// The exception `kind` with `message` (if the class cannot be found, the import error).
pub fn error(kind: Kind, message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::with_gil(|py| {
        let class = py
            .import("hdvib.errors")
            .and_then(|m| m.getattr(kind.class_name()))
            .and_then(|c| Ok(c.downcast_into::<PyType>()?));
        match class {
            Ok(class) => PyErr::from_type(class, message),
            Err(e) => e,
        }
    })
}

/// A `ConfigError` of a library error.
pub fn config(e: impl std::fmt::Display) -> PyErr {
    error(Kind::Config, e.to_string())
}

/// An `OptionError` with `message`.
pub fn option(message: impl Into<String>) -> PyErr {
    error(Kind::Option, message)
}

/// The exception of an error of `hdvib-io`: a `SignalError` for what cannot be read, an
/// `OutputError` for what cannot be written.
pub fn io(e: hdvib_io::Error) -> PyErr {
    match e {
        hdvib_io::Error::Read(m) => error(Kind::Signal, m),
        hdvib_io::Error::Write(m) => error(Kind::Output, m),
    }
}

/// The exception of a simulation error, in the terms of the config
/// ([`hdvib::config::explain`]): a `ConfigError` for a `[simulation]` setting at fault, a
/// `SimulationError` otherwise.
pub fn simulate(e: &hdvib::SimulateError) -> PyErr {
    let message = hdvib::config::explain(e);
    let kind = match e {
        hdvib::SimulateError::Option(_) => Kind::Config,
        hdvib::SimulateError::Integration {
            error:
                hdvib::IntegrationError::Unstable { .. } | hdvib::IntegrationError::Setting { .. },
            ..
        } => Kind::Config,
        _ => Kind::Simulation,
    };
    error(kind, message)
}

/// A message of `hdvib-io` (written in the command line's terms) in the terms of a Python call:
/// `--force` becomes `force=True`, `--resume` `resume=True`, `--shard K/N` `shard="K/N"` and
/// `--out` `out_name` (the call's argument naming the directory, e.g. `out` or `dir`). The
/// directory `path`, wherever the message shows it, is kept as it is, whatever it holds.
pub fn python_terms(message: &str, out_name: &str, path: &Path) -> String {
    let shown = path.display().to_string();
    if shown.is_empty() {
        return keywords(message, out_name);
    }
    message
        .split(shown.as_str())
        .map(|piece| keywords(piece, out_name))
        .collect::<Vec<_>>()
        .join(&shown)
}

/// [`python_terms`] of a piece of a message that does not show the directory.
fn keywords(text: &str, out_name: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find("--") {
        let before = rest[..at].chars().next_back().or(out.chars().next_back());
        let starts_word = before.is_none_or(char::is_whitespace);
        out.push_str(&rest[..at]);
        let after = &rest[at + 2..];
        let len = after
            .find(|c: char| !(c.is_ascii_lowercase() || c == '-'))
            .unwrap_or(after.len());
        let flag = &after[..len];
        let tail = &after[len..];
        rest = tail;
        if !starts_word {
            out.push_str("--");
            out.push_str(flag);
            continue;
        }
        match flag {
            "force" => out.push_str("force=True"),
            "resume" => out.push_str("resume=True"),
            "out" => out.push_str(out_name),
            "shard" if tail.starts_with(' ') => {
                let value = &tail[1..];
                let end = value
                    .find(|c: char| c.is_whitespace() || matches!(c, ',' | ';' | ')'))
                    .unwrap_or(value.len());
                out.push_str(&format!("shard=\"{}\"", &value[..end]));
                rest = &value[end..];
            }
            _ => {
                out.push_str("--");
                out.push_str(flag);
            }
        }
    }
    out.push_str(rest);
    out
}
