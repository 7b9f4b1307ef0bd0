//! Calibration: fitting the model's parameters to a user's own records (`hdvib fit`;
//! docs/model.md §16).
//!
//! - [`spec`]: the fit spec (base model, records, parameters, objective) parsed from TOML;
//! - [`params`]: a parameter's key in the config and its scaling;
//! - [`measure`]: lines and band levels read from a record of finite length;
//! - [`forward`]: the forward model, the steady state's line amplitudes;
//! - [`problem`]: the records and parameters checked against the model, and the weighted
//!   residuals of a parameter point;
//! - [`solve`]: bounded Levenberg-Marquardt from several starts, finite-difference Jacobians
//!   in parallel;
//! - [`identify`]: standard errors, correlation, singular values and each parameter's
//!   identifiability verdict;
//! - [`result`]: what a fit reports (`fit.json`).

pub mod forward;
pub mod identify;
pub mod measure;
pub mod params;
pub mod problem;
pub mod result;
pub mod solve;
pub mod spec;

pub use problem::{FitProblem, RecordData};
pub use result::FitResult;
pub use solve::{FitEvent, FitOptions};
pub use spec::FitSpec;

/// Why a fit could not be set up or run. Every variant names what to fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// A key of the spec is missing, unknown or invalid.
    #[error("{source_name}: {}{message}", if key.is_empty() { String::new() } else { format!("{key}: ") })]
    Spec {
        /// The spec's file name.
        source_name: String,
        /// The key, e.g. `params."mesh.stiffness".min` (empty for the whole spec).
        key: String,
        /// What is wrong and what is valid.
        message: String,
    },
    /// A record cannot be used (unreadable, empty, not finite, too short, no speed).
    #[error("{source_name}: records[{index}] ({path}): {message}")]
    Record {
        /// The spec's file name.
        source_name: String,
        /// Position in `[[records]]`.
        index: usize,
        /// The record's path as written.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The model cannot be evaluated at the start point.
    #[error("{source_name}: the model at the start point, records[{index}]: {message}")]
    Model {
        /// The spec's file name.
        source_name: String,
        /// Position in `[[records]]`.
        index: usize,
        /// Why.
        message: String,
    },
}
