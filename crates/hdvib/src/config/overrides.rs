//! The `--set key=value` overrides: a value's text as TOML, set at its dotted key.

use toml::{Table, Value};

use crate::error::ConfigError;

/// Parses a `--set` value: TOML syntax if it parses (numbers, arrays, quoted strings, booleans),
/// else the bare text as a string (so `operation.load=cyclic` works without quotes).
fn parse_override_value(text: &str) -> Value {
    format!("v = {text}")
        .parse::<Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Value::String(text.trim().to_string()))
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
        parse_override_value(value),
    );
    Ok(key.to_string())
}
