//! The `--set key=value` overrides: a value's text as TOML, set at its dotted key.

use toml::{Table, Value};

use crate::error::ConfigError;

/// Parses a `--set` value: TOML syntax if it parses (numbers, arrays, quoted strings, booleans);
/// else a number that TOML does not spell but a user may (`.5`, `5.`: a float); else the bare
/// text as a string (so `operation.load=cyclic` works without quotes). A number beyond the range
/// of a float (`1e400`; TOML reads none) is an error, not a string.
fn parse_override_value(text: &str) -> Result<Value, String> {
    if let Some(v) = format!("v = {text}")
        .parse::<Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
    {
        return Ok(v);
    }
    let trimmed = text.trim();
    if let Ok(x) = trimmed.parse::<f64>() {
        let spelled_infinite = trimmed
            .trim_start_matches(['+', '-'])
            .to_ascii_lowercase()
            .starts_with("inf");
        if x.is_finite() {
            return Ok(Value::Float(x));
        }
        if !spelled_infinite && !x.is_nan() {
            return Err(format!(
                "{}: beyond the range of a float (magnitude at most {})",
                crate::error::echo(trimmed),
                crate::error::approx(f64::MAX)
            ));
        }
    }
    Ok(Value::String(trimmed.to_string()))
}

pub(super) fn apply_override(table: &mut Table, argument: &str) -> Result<String, ConfigError> {
    let bad = |message: String| ConfigError::Override {
        argument: argument.to_string(),
        message,
    };
    let (key, value) = argument
        .split_once('=')
        .ok_or_else(|| bad("expected key=value, e.g. mesh.stiffness=3e5".to_string()))?;
    let key = key.trim();
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(bad(format!(
            "{key:?} is not a dotted key like simulation.periods"
        )));
    }
    let mut node = table;
    for (i, part) in parts[..parts.len() - 1].iter().enumerate() {
        let entry = node
            .entry(part.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        node = match entry {
            Value::Table(t) => t,
            _ => {
                return Err(bad(format!(
                    "{} is a value, not a section",
                    parts[..=i].join(".")
                )))
            }
        };
    }
    node.insert(
        parts[parts.len() - 1].to_string(),
        parse_override_value(value).map_err(bad)?,
    );
    Ok(key.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{tidy, ECHO_CHARS};
    use crate::{IntegrationError, SimulateError};

    #[test]
    fn numbers_toml_does_not_spell_are_read_or_refused() {
        assert_eq!(parse_override_value(".5"), Ok(Value::Float(0.5)));
        assert_eq!(parse_override_value("-.25"), Ok(Value::Float(-0.25)));
        assert_eq!(parse_override_value("5."), Ok(Value::Float(5.0)));
        let e = parse_override_value("1e400").unwrap_err();
        assert!(e.starts_with("1e400: beyond the range of a float"), "{e}");
        // TOML's own spellings and bare words are as before.
        assert_eq!(parse_override_value("inf"), Ok(Value::Float(f64::INFINITY)));
        assert_eq!(parse_override_value("3e5"), Ok(Value::Float(3e5)));
        assert_eq!(
            parse_override_value("cyclic"),
            Ok(Value::String("cyclic".into()))
        );
    }

    #[test]
    fn echoed_values_and_floats_are_short() {
        let long = "a".repeat(50_000);
        let e = ConfigError::invalid("mesh.stiffness", long.as_str(), "a number").to_string();
        assert_eq!(
            e,
            format!("mesh.stiffness = {}…: a number", &long[..ECHO_CHARS - 1])
        );
        let m =
            tidy("invalid type: floating point `1000000000000000000000000000000`, expected u32");
        assert_eq!(m, "invalid type: floating point `1e30`, expected u32");
        let e = ConfigError::invalid("operation.load", "a\nb", "x").to_string();
        assert_eq!(e, "operation.load = a\\nb: x");
    }

    #[test]
    fn a_non_finite_linear_part_names_no_setting() {
        let e = SimulateError::Integration {
            subsystem: "translational",
            error: IntegrationError::Setting {
                setting: crate::integrate::eabm6::LINEAR_PART,
                value: "not finite".into(),
                expected: "finite entries".into(),
            },
        };
        let m = crate::config::explain(&e);
        assert!(
            m.starts_with("EABM6: the translational system's averaged linear part is not finite"),
            "{m}"
        );
        assert!(
            !m.contains("simulation.linear part") && !m.contains("finite entries"),
            "{m}"
        );
    }
}
