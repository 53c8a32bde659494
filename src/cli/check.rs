//! `plantc check`.

use std::process::ExitCode;

/// Arguments of `plantc check`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `plantc check`.
pub fn run(_args: &Args) -> ExitCode {
    eprintln!("plantc check: not implemented yet");
    ExitCode::FAILURE
}
