//! Progress bars on standard error: shown for work that lasts, hidden with `--quiet`.

use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A bar that appears only once the work has lasted a second (a short run prints nothing), unless
/// `quiet`.
pub struct DelayedBar {
    bar: ProgressBar,
    start: Instant,
    shown: bool,
    quiet: bool,
}

impl DelayedBar {
    /// A bar labelled `what` (e.g. `simulating`).
    pub fn new(what: &str, quiet: bool) -> Self {
        Self::styled(
            &format!("{{spinner}} {what} [{{bar:40}}] {{percent:>3}}% {{elapsed}}<{{eta}}"),
            quiet,
        )
    }

    /// A bar labelled `what` with a message after it ([`DelayedBar::message`]), e.g. how the
    /// search is going.
    pub fn with_message(what: &str, quiet: bool) -> Self {
        Self::styled(
            &format!("{{spinner}} {what} [{{bar:30}}] {{percent:>3}}% {{elapsed}} {{msg}}"),
            quiet,
        )
    }

    fn styled(template: &str, quiet: bool) -> Self {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template(template)
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        DelayedBar {
            bar,
            start: Instant::now(),
            shown: false,
            quiet,
        }
    }

    /// `done` of `total` units are done.
    pub fn update(&mut self, done: u64, total: u64) {
        if !self.quiet && !self.shown && self.start.elapsed() > Duration::from_secs(1) {
            self.bar.set_length(total);
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown = true;
        }
        self.bar.set_position(done);
    }

    /// Sets the message a bar of [`DelayedBar::with_message`] shows.
    pub fn message(&self, text: String) {
        self.bar.set_message(text);
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// A bar of `steps` named steps, on standard error unless `quiet`.
pub fn steps(steps: u64, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(Some(steps), ProgressDrawTarget::stderr());
    b.set_style(
        ProgressStyle::with_template("{spinner} reproduce [{bar:30}] {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    b
}
