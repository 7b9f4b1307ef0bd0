//! Error types of the library: small enums whose fields name the key, value or time at fault.

use thiserror::Error;

/// A problem with a configuration: its syntax, a key, or a value.
///
/// Every variant renders as one line that names where the problem is (file, key) and what would be
/// valid, so a command-line tool can print it as it is.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// The TOML text could not be parsed.
    #[error("{source_name}: TOML syntax error at line {line}, column {column}: {message}")]
    Syntax {
        /// Where the text came from (a file name, or `--set`).
        source_name: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// The parser's message.
        message: String,
    },
    /// A key that does not exist, or whose value has the wrong type.
    #[error("{source_name}: key `{key}`: {message}")]
    Key {
        /// Where the key came from (a file name, or `--set`).
        source_name: String,
        /// Dotted path of the key, e.g. `mesh.stiffness`.
        key: String,
        /// What is wrong and what is expected.
        message: String,
    },
    /// A `--set key=value` argument that is not of that form.
    #[error("--set {argument:?}: {message}")]
    Override {
        /// The argument as given.
        argument: String,
        /// What is wrong.
        message: String,
    },
    /// A value of the right type that is physically impossible or inconsistent.
    #[error("{key} = {value}: {expected}")]
    Invalid {
        /// Dotted path of the key, e.g. `cam.mass`.
        key: String,
        /// The offending value, as it would be written in TOML.
        value: String,
        /// What would be valid.
        expected: String,
    },
    /// An unknown preset name.
    #[error("unknown preset {name:?}: valid presets are {valid}")]
    UnknownPreset {
        /// The name asked for.
        name: String,
        /// The valid names, comma separated.
        valid: String,
    },
}

impl ConfigError {
    /// Shorthand for [`ConfigError::Invalid`].
    pub fn invalid(key: &str, value: impl std::fmt::Display, expected: impl Into<String>) -> Self {
        ConfigError::Invalid {
            key: key.to_string(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }
}

/// A failure of a time integration.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IntegrationError {
    /// The state stopped being finite: the integration blew up.
    #[error(
        "integration blew up at t = {time:.6e} s: state `{state}` = {value} \
         (reduce the step: raise simulation.substeps, or use method = \"dopri5\")"
    )]
    NonFinite {
        /// Time at which the non-finite value was seen, s.
        time: f64,
        /// Name of the first non-finite state component.
        state: String,
        /// Its value (NaN or ±inf), or the first non-finite value seen.
        value: f64,
    },
    /// The adaptive step size fell below what floating point can resolve.
    #[error(
        "adaptive step size underflow at t = {time:.6e} s (h = {step:.3e} s): \
         the problem is too stiff for rtol/atol; loosen them or use method = \"rk4\""
    )]
    StepUnderflow {
        /// Time at which it happened, s.
        time: f64,
        /// The step size, s.
        step: f64,
    },
    /// The integration was stopped by its observer (e.g. a cancelled progress callback).
    #[error("integration stopped by the caller at t = {time:.6e} s")]
    Stopped {
        /// Time at which it stopped, s.
        time: f64,
    },
}

/// Any error of a simulation: a bad configuration or a failed integration.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimulateError {
    /// The configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The integration failed.
    #[error(transparent)]
    Integration(#[from] IntegrationError),
}
