//! The speed table file a config may name (`operation.speed = { table_file = "..." }`), read
//! into the config's inline table.

use crate::{Error, Result};

/// Reads a `{ table_file = "path.csv" }` speed profile into an inline table (`operation.speed`,
/// docs/model.md §1.1): rows `time_s,rpm`, an optional header line of names, `#` comments and
/// blank lines skipped. A relative path is resolved against the current directory. The table's own
/// checks (from time 0, rising) then apply as for an inline one. Other speeds are left alone.
pub fn resolve_speed_file(config: &mut hdvib::Config) -> Result<()> {
    let hdvib::parameters::Speed::TableFile(path) = &config.operation.speed else {
        return Ok(());
    };
    let path = path.clone();
    let points = read_speed_table(path.as_ref(), "operation.speed: cannot read table_file")?;
    config.operation.speed = hdvib::parameters::Speed::Table(points);
    hdvib::config::validate(config).map_err(|e| Error::Read(format!("{path}: {e}")))?;
    Ok(())
}

/// Reads a speed table file: rows `time_s,rpm` (two numbers each), an optional header line of
/// names, `#` comments and blank lines skipped; at most 1e6 rows. The values are not checked
/// (the caller's use decides what is valid). Errors name the file and line; a file that
/// cannot be read is reported as `{cannot_read} {path}: {why}`.
pub fn read_speed_table(path: &str, cannot_read: &str) -> Result<Vec<[f64; 2]>> {
    let text = crate::text::read_text(path.as_ref(), crate::text::TABLE_TEXT_LIMIT)
        .map_err(|e| Error::Read(format!("{cannot_read} {path}: {e}")))?;
    let mut points = Vec::new();
    let mut first = true;
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let header_allowed = std::mem::replace(&mut first, false);
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let parsed: Option<Vec<f64>> = fields.iter().map(|f| f.parse().ok()).collect();
        match parsed {
            Some(v) if v.len() == 2 => points.push([v[0], v[1]]),
            None if header_allowed => continue, // a header
            _ => {
                return Err(Error::Read(format!(
                    "{path}:{}: expected two numbers time_s,rpm, found {line:?}",
                    i + 1
                )))
            }
        }
        if points.len() > 1_000_000 {
            return Err(Error::Read(format!("{path}: more than 1e6 rows")));
        }
    }
    Ok(points)
}
