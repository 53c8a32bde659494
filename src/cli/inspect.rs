//! `plantc inspect`.

use std::process::ExitCode;

/// Arguments of `plantc inspect`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `plantc inspect`.
pub fn run(_args: &Args) -> ExitCode {
    eprintln!("plantc inspect: not implemented yet");
    ExitCode::FAILURE
}
