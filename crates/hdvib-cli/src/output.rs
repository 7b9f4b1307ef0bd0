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
