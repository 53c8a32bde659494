//! `plantc generate`.

use std::process::ExitCode;

/// Arguments of `plantc generate`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `plantc generate`.
pub fn run(_args: &Args) -> ExitCode {
    eprintln!("plantc generate: not implemented yet");
    ExitCode::FAILURE
}
