//! Value checks shared by the config sections ([`crate::parameters`]) and the simulation
//! options ([`crate::simulate::SimOptions`]): each says what is wrong with a value, and the caller
//! names the key or option it came from.

use crate::error::{ConfigError, MessageValue, OptionError};

/// A value that failed a check: the value as it would be written, and what would be valid.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Invalid {
    pub value: String,
    pub expected: String,
}

impl Invalid {
    /// The failure of `value`, which should be `expected`.
    pub fn new(value: impl MessageValue, expected: impl Into<String>) -> Self {
        Invalid {
            value: value.message_value(),
            expected: expected.into(),
        }
    }

    /// As the error of config key `key`.
    pub fn at(self, key: &str) -> ConfigError {
        ConfigError::Invalid {
            key: key.to_string(),
            value: self.value,
            expected: self.expected,
            source_name: None,
            related: Vec::new(),
        }
    }

    /// As the error of option `option`.
    pub fn option(self, option: &'static str) -> OptionError {
        OptionError {
            option,
            value: self.value,
            expected: self.expected,
        }
    }
}

/// `v`, if finite.
pub(crate) fn finite(v: f64) -> Result<f64, Invalid> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Invalid::new(v, "must be a finite number"))
    }
}

/// Ok if `v` is finite and > 0 (`unit` names the unit in the message).
pub(crate) fn positive(v: f64, unit: &str) -> Result<(), Invalid> {
    if finite(v)? > 0.0 {
        Ok(())
    } else {
        Err(Invalid::new(v, format!("must be > 0 ({unit})")))
    }
}

/// Ok if `v` is finite and >= 0.
pub(crate) fn non_negative(v: f64, unit: &str) -> Result<(), Invalid> {
    if finite(v)? >= 0.0 {
        Ok(())
    } else {
        Err(Invalid::new(v, format!("must be >= 0 ({unit})")))
    }
}
