//! A spinner on standard error with the elapsed time, for the commands that work for more than
//! a few seconds (`diagnose`, `synth --levels`): the user sees that something runs and which
//! stage. Hidden when standard error is not a terminal, so scripts, pipes and tests see
//! nothing of it.

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::Duration;

/// A running spinner; cleared from the terminal when dropped.
pub(crate) struct Spinner(ProgressBar);

impl Spinner {
    /// Start a spinner showing `msg`.
    pub(crate) fn start(msg: &str) -> Self {
        let pb = if std::io::stderr().is_terminal() {
            ProgressBar::new_spinner()
        } else {
            ProgressBar::hidden()
        };
        if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
            pb.set_style(style);
        }
        pb.set_message(msg.to_string());
        pb.enable_steady_tick(Duration::from_millis(120));
        Spinner(pb)
    }

    /// Show the next stage.
    pub(crate) fn stage(&self, msg: &str) {
        self.0.set_message(msg.to_string());
    }
}

impl Drop for Spinner {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}
