//! `plantc demo`.

use std::process::ExitCode;

/// Arguments of `plantc demo`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `plantc demo`.
pub fn run(_args: &Args) -> ExitCode {
    eprintln!("plantc demo: not implemented yet");
    ExitCode::FAILURE
}
