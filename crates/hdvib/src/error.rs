//! Error types of the library: small enums whose fields name the key, value or time at fault.

use thiserror::Error;

/// A problem with a configuration: its syntax, a key, or a value.
///
/// Every variant renders as one line that names where the problem is (file, key) and what would be
/// valid, so a command-line tool can print it as it is.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// The TOML text could not be parsed.
    #[error(
        "{source_name}: TOML syntax error at line {line}, column {column}: {}",
        tidy(message)
    )]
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
    #[error("{source_name}: key `{}`: {}", echo(key), tidy(message))]
    Key {
        /// Where the key came from (a file name, or `--set`).
        source_name: String,
        /// Dotted path of the key, e.g. `mesh.stiffness`.
        key: String,
        /// What is wrong and what is expected.
        message: String,
    },
    /// A `--set key=value` argument that is not of that form.
    #[error("--set {}: {}", echo(&format!("{argument:?}")), tidy(message))]
    Override {
        /// The argument as given.
        argument: String,
        /// What is wrong.
        message: String,
    },
    /// A value of the right type that is physically impossible or inconsistent.
    #[error(
        "{}{key} = {}: {}",
        .source_name.as_deref().map(|s| format!("{s}: ")).unwrap_or_default(),
        echo(value),
        tidy(expected)
    )]
    Invalid {
        /// Dotted path of the key, e.g. `cam.mass`.
        key: String,
        /// The offending value, as it would be written in TOML (numbers in short form).
        value: String,
        /// What would be valid.
        expected: String,
        /// Where the value came from (a file name, `--set`, or a preset), where known.
        source_name: Option<String>,
        /// Other keys the check compares this one with (`drive.minor_semi_axis` for a major
        /// semi-axis that must exceed it): the error comes from the first of `key` and these
        /// that the user set.
        related: Vec<String>,
    },
    /// An unknown preset name.
    #[error("unknown preset {}: valid presets are {valid}", echo(&format!("{name:?}")))]
    UnknownPreset {
        /// The name asked for.
        name: String,
        /// The valid names, comma separated.
        valid: String,
    },
}

impl ConfigError {
    /// Shorthand for [`ConfigError::Invalid`] (of no known source).
    pub fn invalid(key: &str, value: impl MessageValue, expected: impl Into<String>) -> Self {
        ConfigError::Invalid {
            key: key.to_string(),
            value: value.message_value(),
            expected: expected.into(),
            source_name: None,
            related: Vec::new(),
        }
    }

    /// This error, if an [`ConfigError::Invalid`], as one that compares its key with `keys`.
    pub fn involving(mut self, keys: &[&str]) -> Self {
        if let ConfigError::Invalid { related, .. } = &mut self {
            related.extend(keys.iter().map(|k| k.to_string()));
        }
        self
    }

    /// This error, if an [`ConfigError::Invalid`] of no known source yet, with its source: the
    /// `user_source` (a file or `--set`) of the first of its key and related keys that the user
    /// set, else the `default_source` of its key (a preset).
    pub fn from_source(
        self,
        user_source: impl Fn(&str) -> Option<String>,
        default_source: impl FnOnce(&str) -> String,
    ) -> Self {
        match self {
            ConfigError::Invalid {
                key,
                value,
                expected,
                source_name: None,
                related,
            } => ConfigError::Invalid {
                source_name: Some(
                    std::iter::once(&key)
                        .chain(&related)
                        .find_map(|k| user_source(k))
                        .unwrap_or_else(|| default_source(&key)),
                ),
                key,
                value,
                expected,
                related,
            },
            other => other,
        }
    }
}

/// The most characters of a value (a config value, a `--set` argument, a key) that a message
/// echoes: a longer one is cut to its first [`ECHO_CHARS`] - 1 characters and an ellipsis.
pub const ECHO_CHARS: usize = 80;

/// The most characters of a whole free-text part of a message (a parser's message, what would
/// be valid) after [`tidy`]; none of the library's own is longer.
pub const MESSAGE_CHARS: usize = 400;

/// `text` cut to `max` characters (the last an ellipsis) if it is longer, its control characters
/// (newlines, tabs) escaped so that it stays on one line.
fn clip(text: &str, max: usize) -> String {
    let escaped: String = text
        .chars()
        .flat_map(|c| {
            if c.is_control() {
                c.escape_default().collect::<Vec<_>>()
            } else {
                vec![c]
            }
        })
        .collect();
    if escaped.chars().count() <= max {
        return escaped;
    }
    let mut cut: String = escaped.chars().take(max.saturating_sub(1)).collect();
    cut.push('…');
    cut
}

/// A value as a message echoes it: on one line, at most [`ECHO_CHARS`] characters.
pub fn echo(text: &str) -> String {
    clip(text, ECHO_CHARS)
}

/// A free-text part of a message (the TOML parser's, or what would be valid) made fit for one
/// line: the deserializer's `floating point `1000…000`` (a float in full, up to 300 digits) as
/// [`number`] prints it, every run of more than [`ECHO_CHARS`] non-blank characters (an echoed
/// value) cut like [`echo`], and the whole at most [`MESSAGE_CHARS`] characters.
pub fn tidy(message: &str) -> String {
    const FLOAT: &str = "floating point `";
    let mut text = String::with_capacity(message.len().min(4 * MESSAGE_CHARS));
    let mut rest = message;
    while let Some(at) = rest.find(FLOAT) {
        let (before, after) = rest.split_at(at + FLOAT.len());
        text.push_str(before);
        match after.find('`') {
            Some(end) => {
                let digits = &after[..end];
                match digits.parse::<f64>() {
                    Ok(x) => text.push_str(&number(x)),
                    Err(_) => text.push_str(digits),
                }
                rest = &after[end..];
            }
            None => rest = after,
        }
    }
    text.push_str(rest);
    let mut out = String::with_capacity(text.len().min(4 * MESSAGE_CHARS));
    let mut word = String::new();
    for c in text.chars() {
        if c == ' ' {
            out.push_str(&echo(&word));
            word.clear();
            out.push(' ');
        } else {
            word.push(c);
        }
    }
    out.push_str(&echo(&word));
    clip(&out, MESSAGE_CHARS)
}

/// A number as messages print it: the shortest form that reads back exactly, with an exponent
/// when it is large or small (`1e308`, `2.5e-9`, `0.031`, `241890`), never a hundred digits.
pub fn number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-3..1e6).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// An estimate as messages print it: three significant digits (`6.14e17`, `20.7`, `0.0125`).
pub fn approx(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let exponent = x.abs().log10().floor();
    if !(-3.0..6.0).contains(&exponent) {
        return format!("{x:.2e}");
    }
    let scale = 10f64.powf(2.0 - exponent);
    number((x * scale).round() / scale)
}

/// A number as messages print it when it may be a long computed value: [`number`] if that is
/// short (at most 14 characters: `102400`, `1.99998046875`), else [`approx`] (`6.21e20`).
pub fn brief(x: f64) -> String {
    let exact = number(x);
    if exact.len() <= 14 {
        exact
    } else {
        approx(x)
    }
}

/// A value as an error message shows it: numbers by [`number`], text as it is.
pub trait MessageValue {
    /// The value's text.
    fn message_value(&self) -> String;
}

impl MessageValue for f64 {
    fn message_value(&self) -> String {
        number(*self)
    }
}

macro_rules! message_value_by_display {
    ($($t:ty),*) => {
        $(impl MessageValue for $t {
            fn message_value(&self) -> String {
                self.to_string()
            }
        })*
    };
}

message_value_by_display!(u32, u64, usize, i32, i64, &str, String);

/// A failure of a time integration, in the integrator's own terms.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IntegrationError {
    /// The state stopped being finite: the integration blew up.
    #[error(
        "integration blew up at t = {time:.6e} s: state `{state}` = {value} (the step is too \
         large for the system's fastest mode, or the system is unstable)"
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
        "adaptive step size underflow at t = {time:.6e} s (h = {step:.3e} s): the problem is too \
         stiff for the tolerances"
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
    /// A fixed step beyond the method's stability limit for the system's fastest mode.
    #[error(
        "{method} with step {step:.3e} s is unstable for a mode at {mode_hz:.0} Hz (omega h = \
         {omega_h:.2} > {limit}); use {steps_needed} or more steps per sample"
    )]
    Unstable {
        /// The method, e.g. `RK4`.
        method: &'static str,
        /// The step, s.
        step: f64,
        /// The fastest mode's frequency, Hz.
        mode_hz: f64,
        /// `ω h` of that mode.
        omega_h: f64,
        /// The method's limit of `ω h`.
        limit: f64,
        /// The steps per sample given.
        steps: u32,
        /// The fewest steps per sample that are stable.
        steps_needed: f64,
    },
    /// An exponential method's step for which the explicit part makes the recurrence grow: on
    /// the system frozen at an instant, one step multiplies some solution by more than 1.
    #[error(
        "{method} with step {step:.3e} s grows by a factor {growth:.9} per step on the system \
         frozen at t = {time:.4e} s (its stiffness there is too far from the mean for the step); \
         {}",
        match steps_needed {
            Some(n) => format!("use {n} or more steps per sample"),
            None => format!("no step count up to {steps} per sample is stable"),
        }
    )]
    Grows {
        /// The method, e.g. `EABM6`.
        method: &'static str,
        /// The step, s.
        step: f64,
        /// The instant whose frozen system grows most, s.
        time: f64,
        /// The largest modulus of an eigenvalue of one step's recurrence there.
        growth: f64,
        /// The steps per sample given (or the most tried when none was stable).
        steps: u32,
        /// The fewest steps per sample that do not grow, if any up to the most tried.
        steps_needed: Option<u32>,
    },
    /// A setting of the method out of its range.
    #[error("{setting} = {value}: {expected}")]
    Setting {
        /// The setting, e.g. `substeps` or `rtol`.
        setting: &'static str,
        /// Its value as given.
        value: String,
        /// What would be valid.
        expected: String,
    },
}

/// A simulation option that is invalid, or that does not suit the model (a sample rate that
/// cannot resolve its excitation, a record without samples), in the options' own terms: `option`
/// is a field of [`crate::simulate::SimOptions`], named like the config key of the `[simulation]`
/// section it comes from.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{option} = {value}: {expected}")]
pub struct OptionError {
    /// The option, e.g. `sample_rate`.
    pub option: &'static str,
    /// Its value, as it would be written in TOML.
    pub value: String,
    /// What would be valid.
    pub expected: String,
}

impl OptionError {
    /// An [`OptionError`] of `option` at `value`.
    pub fn new(
        option: &'static str,
        value: impl std::fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        OptionError {
            option,
            value: value.to_string(),
            expected: expected.into(),
        }
    }
}

/// Any error of a simulation: options that do not suit the model, or a failed integration.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimulateError {
    /// An option is invalid, or does not suit the model.
    #[error(transparent)]
    Option(#[from] OptionError),
    /// The model cannot be integrated: its time-averaged stiffness has no finite eigenvalues
    /// (a model built with [`crate::Model::unvalidated`] from extreme values, say).
    #[error(
        "the {subsystem} subsystem's time-averaged stiffness has no finite eigenvalues: {reason}"
    )]
    Model {
        /// Which subsystem.
        subsystem: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The run would exceed a limit on its work or memory ([`crate::simulate::Limits`]).
    #[error("{0}")]
    Limit(String),
    /// The sink that received the samples failed (e.g. a full disk).
    #[error("{0}")]
    Sink(String),
    /// The response is not periodic after the settling, so one repeat unit of it may not stand
    /// for the record ([`crate::simulate::SimOptions::repeat_period`]).
    #[error(
        "the response is not periodic after {settle} s of settling: {channel} changes by \
         {defect:.2e} of its peak over one repeat unit ({unit_s} s), more than the \
         periodicity_tolerance of {tolerance:e}; raise settle or integrate the whole record \
         (repeat_period = false)"
    )]
    NotPeriodic {
        /// The channel with the largest defect.
        channel: String,
        /// Its defect `|x(t0 + unit) − x(t0)| / max |x|`.
        defect: f64,
        /// The tolerance it exceeds.
        tolerance: f64,
        /// The settling time, s.
        settle: f64,
        /// The repeat unit, s.
        unit_s: f64,
    },
    /// The integration of one subsystem failed.
    #[error("{}", integration_message(subsystem, error))]
    Integration {
        /// Which subsystem was integrated: `translational`, `torsional`, or `coupled` (both as
        /// one system).
        subsystem: &'static str,
        /// What failed.
        error: IntegrationError,
    },
}

fn integration_message(subsystem: &str, error: &IntegrationError) -> String {
    match error {
        IntegrationError::Unstable {
            method,
            step,
            mode_hz,
            omega_h,
            limit,
            steps_needed,
            ..
        } => {
            format!(
            "{method} with step {step:.3e} s is unstable for the {} mode at {mode_hz:.0} Hz (omega h = \
             {omega_h:.2} > {limit}); use {steps_needed} or more steps per sample",
            if subsystem == "coupled" { "highest" } else { subsystem }
        )
        }
        other => other.to_string(),
    }
}
