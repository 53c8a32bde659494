//! A terminal progress bar for long simulation runs.
//!
//! In: fractions of a run done, from [`crate::scenario::RunOptions::progress`]. Out: an
//! indicatif bar on stderr, drawn only when stderr is a terminal, so that pipes, files and
//! test harnesses never see control characters.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Resolution of the bar: the fraction done is shown in steps of 1/1000.
const STEPS: u64 = 1000;

/// A progress bar that is silent unless stderr is a terminal.
#[derive(Debug)]
pub struct TerminalProgress {
    bar: Option<ProgressBar>,
}

impl TerminalProgress {
    /// A bar labelled `label`, or a silent one when stderr is not a terminal.
    pub fn new(label: &str) -> Self {
        if !std::io::stderr().is_terminal() {
            return TerminalProgress { bar: None };
        }
        let bar = ProgressBar::with_draw_target(Some(STEPS), ProgressDrawTarget::stderr());
        if let Ok(style) =
            ProgressStyle::with_template("{msg} [{bar:40}] {percent:>3}% ({eta} left)")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(label.to_owned());
        TerminalProgress { bar: Some(bar) }
    }

    /// Whether anything is drawn.
    pub fn is_visible(&self) -> bool {
        self.bar.is_some()
    }

    /// Shows `fraction` (0 to 1) done.
    pub fn update(&self, fraction: f64) {
        if let Some(bar) = &self.bar {
            bar.set_position((fraction.clamp(0.0, 1.0) * STEPS as f64) as u64);
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
