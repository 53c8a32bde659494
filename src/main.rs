//! The `plantc` command-line tool.

use std::process::ExitCode;

fn main() -> ExitCode {
    plantc::cli::run(std::env::args_os())
}
