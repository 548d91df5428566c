//! Upload progress: a trait the HTTP body reader reports to, a silent implementation and an
//! indicatif bar that only draws when stderr is a terminal.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// Receives the progress of one upload. Called from the thread that sends the body.
pub trait Progress: Sync {
    /// A (new) attempt starts sending `total` bytes.
    fn start(&self, total: u64);
    /// `sent` bytes of the current attempt are sent.
    fn advance(&self, sent: u64);
    /// The upload is over (successfully or not).
    fn finish(&self);
}

/// Reports nothing.
pub struct NoProgress;

impl Progress for NoProgress {
    fn start(&self, _total: u64) {}
    fn advance(&self, _sent: u64) {}
    fn finish(&self) {}
}

/// A progress bar on stderr; hidden when stderr is not a terminal (pipes, CI, tests).
pub struct TerminalProgress {
    bar: ProgressBar,
}

impl TerminalProgress {
    pub fn new(label: &str) -> Self {
        let target = if std::io::stderr().is_terminal() {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        let bar = ProgressBar::with_draw_target(Some(0), target);
        let style = ProgressStyle::with_template(
            "{prefix} [{bar:30}] {bytes}/{total_bytes} ({bytes_per_sec})",
        )
        .map(|style| style.progress_chars("=> "))
        .unwrap_or_else(|_| ProgressStyle::default_bar());
        bar.set_style(style);
        bar.set_prefix(label.to_owned());
        TerminalProgress { bar }
    }
}

impl Progress for TerminalProgress {
    fn start(&self, total: u64) {
        self.bar.set_length(total);
        self.bar.set_position(0);
    }
    fn advance(&self, sent: u64) {
        self.bar.set_position(sent);
    }
    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
