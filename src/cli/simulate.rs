//! `plantc simulate`.

use std::process::ExitCode;

/// Arguments of `plantc simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `plantc simulate`.
pub fn run(_args: &Args) -> ExitCode {
    eprintln!("plantc simulate: not implemented yet");
    ExitCode::FAILURE
}
