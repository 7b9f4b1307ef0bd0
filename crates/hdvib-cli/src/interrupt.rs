//! Interrupts: SIGINT, SIGTERM and SIGHUP (the terminal closed) stop a run cleanly. The first
//! one is remembered and every long loop stops at it: a simulation's progress callback, the steps
//! of `reproduce`, and in the analysis commands ([`check`]) each step between library calls (each
//! `--band` zoom, each plot and table written); the command's staging directory is then dropped
//! (removed) and `main` prints one line and exits with 128 + the signal number (130 for SIGINT,
//! 143 for SIGTERM, 129 for SIGHUP). A second signal ends the process at once, leaving the
//! staging directory for the next run into the same target to remove.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

use anyhow::{bail, Result};
use hdvib_io::staging::Staging;

struct Flags {
    /// Set by the first signal.
    stop: Arc<AtomicBool>,
    /// Which signal it was.
    signal: Arc<AtomicUsize>,
}

static FLAGS: OnceLock<Flags> = OnceLock::new();

/// Installs the handlers (once, at start-up). Failing to install them leaves the default
/// behaviour (the process dies; the next run removes its staging directory).
pub fn install() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        let flags = FLAGS.get_or_init(|| Flags {
            stop: Arc::new(AtomicBool::new(false)),
            signal: Arc::new(AtomicUsize::new(0)),
        });
        for sig in [SIGINT, SIGTERM, SIGHUP] {
            // A second signal, with the flag already set, exits at once.
            let _ = signal_hook::flag::register_conditional_shutdown(
                sig,
                128 + sig,
                Arc::clone(&flags.stop),
            );
            let _ = signal_hook::flag::register_usize(sig, Arc::clone(&flags.signal), sig as usize);
            let _ = signal_hook::flag::register(sig, Arc::clone(&flags.stop));
        }
    }
}

/// The signal received, if any.
pub fn received() -> Option<i32> {
    let flags = FLAGS.get()?;
    flags
        .stop
        .load(Ordering::Relaxed)
        .then(|| flags.signal.load(Ordering::Relaxed) as i32)
}

/// The name of signal `sig`.
pub fn name(sig: i32) -> &'static str {
    match sig {
        1 => "SIGHUP",
        2 => "SIGINT",
        15 => "SIGTERM",
        _ => "a signal",
    }
}

/// An error if a signal was received: the analysis commands call it between their steps, so a
/// signal stops them within one step.
pub fn check() -> Result<()> {
    if let Some(sig) = received() {
        bail!("interrupted by {}", name(sig));
    }
    Ok(())
}

/// Commits `staging` unless a signal arrived (then it is dropped, and so removed).
pub fn commit(staging: Staging) -> Result<()> {
    check()?;
    Ok(staging.commit()?)
}

/// A progress callback that only stops the run at a signal.
pub fn progress(_: hdvib::simulate::Progress) -> std::ops::ControlFlow<()> {
    if received().is_some() {
        std::ops::ControlFlow::Break(())
    } else {
        std::ops::ControlFlow::Continue(())
    }
}
