//! Standard output, and the report it prints kept as a file.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use hdvib_io::manifest::file;
use hdvib_io::write::write_json;

/// Prints `text` to standard output; a closed pipe (as in `hdvib features ... | head`) ends the
/// output quietly instead of failing.
pub fn print(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(e).context("cannot write to standard output")
        }
        _ => Ok(()),
    }
}

/// Prints `report` as pretty JSON (with `json`) or as the text `table` makes of it.
pub fn report<T: serde::Serialize>(
    json: bool,
    report: &T,
    table: impl FnOnce(&T) -> String,
) -> Result<()> {
    if json {
        print(&format!("{}\n", serde_json::to_string_pretty(report)?))
    } else {
        print(&table(report))
    }
}

/// Writes `report` to `<dir>/<name>` as the JSON `--json` prints, and returns its entry for the
/// manifest's `files`.
pub fn report_file<T: serde::Serialize>(
    dir: &Path,
    name: &str,
    report: &T,
) -> Result<serde_json::Value> {
    write_json(&dir.join(name), &serde_json::to_value(report)?)?;
    Ok(file(name, "the report printed by --json"))
}
