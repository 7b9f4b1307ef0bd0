//! Checking a config's values, and simulation errors in the terms of the config's keys.

use crate::error::{ConfigError, IntegrationError, OptionError, SimulateError};
use crate::parameters::Config;
use crate::simulate::SimOptions;

/// Checks every value of `config`: the physical model's sections ([`Config::validate_model`])
/// and the `[simulation]` section's own settings ([`SimOptions::validate`], named by their keys).
///
/// What depends on the model as well (a sample rate that cannot resolve its highest excitation
/// line, a record of fewer than two samples, an unstable RK4 step) is checked when a simulation
/// is planned ([`crate::Model::plan`]); [`explain`] names their keys.
pub fn validate(config: &Config) -> Result<(), ConfigError> {
    config.validate_model()?;
    SimOptions::from(&config.simulation)
        .validate()
        .map_err(option_error)
}

/// An option error as the error of its `[simulation]` key.
fn option_error(e: OptionError) -> ConfigError {
    ConfigError::Invalid {
        key: format!("simulation.{}", e.option),
        value: e.value,
        expected: e.expected,
        source_name: None,
        related: Vec::new(),
    }
}

/// A simulation error in the terms of the config that set it up: the `[simulation]` key of an
/// option at fault, and what to change for a failed integration (one line).
pub fn explain(error: &SimulateError) -> String {
    match error {
        SimulateError::Option(e) => option_error(e.clone()).to_string(),
        SimulateError::Model { .. } | SimulateError::Limit(_) | SimulateError::Sink(_) => {
            error.to_string()
        }
        SimulateError::NotPeriodic { .. } => error
            .to_string()
            .replace("raise settle", "raise simulation.settle")
            .replace("(repeat_period", "(simulation.repeat_period")
            .replace(
                "the periodicity_tolerance",
                "simulation.periodicity_tolerance",
            ),
        SimulateError::Integration { subsystem, error } => match error {
            IntegrationError::Unstable {
                method,
                step,
                mode_hz,
                omega_h,
                limit,
                steps,
                steps_needed,
            } => {
                let (key, short) = if *method == "ABM6" {
                    ("simulation.abm6_substeps", "abm6_substeps")
                } else {
                    ("simulation.substeps", "substeps")
                };
                ConfigError::invalid(
                key,
                *steps,
                format!(
                    "{method} with step {step:.3e} s is unstable for the {} mode at {mode_hz:.0} Hz \
                     (omega h = {omega_h:.2} > {limit}); use {short} >= {steps_needed}",
                    if *subsystem == "coupled" {
                        "highest"
                    } else {
                        subsystem
                    }
                ),
            )
            .to_string()
            }
            IntegrationError::Grows {
                step,
                time,
                growth,
                steps,
                steps_needed,
                ..
            } => {
                let what = format!(
                    "EABM6 with step {step:.3e} s grows by a factor {growth:.9} per step on the \
                     {subsystem} system frozen at t = {time:.4e} s"
                );
                match steps_needed {
                    Some(n) => ConfigError::invalid(
                        "simulation.eabm6_substeps",
                        *steps,
                        format!(
                            "{what} (its stiffness there is too far from the mean); use \
                             eabm6_substeps >= {n}, or 0 to choose"
                        ),
                    ),
                    // No step count helps: the model, not the setting, is at fault.
                    None => ConfigError::invalid(
                        "simulation.method",
                        "\"eabm6\"",
                        format!(
                            "{what}, and no eabm6_substeps up to {steps} helps: the model's \
                             stiffness or damping there is too far from its mean (a mesh, roller \
                             or support value far beyond the drive's?); use method = \"abm6\" or \
                             \"rk4\""
                        ),
                    ),
                }
                .to_string()
            }
            IntegrationError::NonFinite { time, state, value } => format!(
                "integration blew up at t = {time:.6e} s: state `{state}` = {value} (reduce the \
                 step: raise simulation.substeps, abm6_substeps or eabm6_substeps, or tighten \
                 simulation.rtol/atol for dopri5; or check the model's values)"
            ),
            IntegrationError::StepUnderflow { time, step } => format!(
                "adaptive step size underflow at t = {time:.6e} s (h = {step:.3e} s): the problem \
                 is too stiff for simulation.rtol/atol; loosen them or use method = \"rk4\""
            ),
            // EABM6's matrices of the model: no setting of the method, the model's values.
            IntegrationError::Setting {
                setting: crate::integrate::eabm6::LINEAR_PART,
                value,
                ..
            } => format!(
                "EABM6: the {subsystem} system's averaged linear part is {value}: a model value \
                 (a stiffness, damping or mass) is too extreme for it; check them, or use \
                 simulation.method = \"abm6\" or \"rk4\""
            ),
            IntegrationError::Setting {
                setting,
                value,
                expected,
            } => option_error(OptionError {
                option: setting,
                value: value.clone(),
                expected: expected.clone(),
            })
            .to_string(),
            IntegrationError::Stopped { .. } => error.to_string(),
        },
    }
}
