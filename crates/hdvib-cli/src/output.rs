//! Standard output.

use std::io::Write;

use anyhow::{Context, Result};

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
