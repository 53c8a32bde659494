//! Command-line front end: argument parsing and one module per subcommand.
//!
//! Invariants: no subcommand panics on user input; every failure is a rendered diagnostic or a
//! one-line message on stderr and a non-zero exit code. Everything printed goes through
//! [`console`] (a closed pipe or a full device is an exit status, never a panic), and every
//! file written goes through an [`output::OutputSet`] (a complete set or nothing).

mod analyze;
mod check;
mod closed_loop;
pub mod console;
mod demo;
mod generate;
mod identify;
mod import;
mod input;
mod inspect;
mod load;
pub mod output;
mod simulate;

use std::ffi::OsString;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Top-level arguments.
#[derive(Debug, Parser)]
#[command(
    name = "plantc",
    version,
    about = "Compile mechanical-plant models into no_std Rust observers and controllers"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Validate a model and report every error and warning.
    Check(check::Args),
    /// Print derived facts about a model (modes, parameters, operation counts).
    Inspect(inspect::Args),
    /// Run a scenario in the reference simulator and write traces, a summary and plots.
    Simulate(simulate::Args),
    /// Identify a model's parameters from logged experiments; writes identified.plant,
    /// report.json and plots.
    Identify(identify::Args),
    /// Write Bode plots of a chain's PID loop (margins marked), its sensitivity and each
    /// observer's estimate over truth, with analysis.json.
    Analyze(analyze::Args),
    /// Generate a no_std Rust crate (or module) from a model.
    Generate(generate::Args),
    /// Run the built-in demonstration on the bundled three-inertia chain.
    Demo(demo::Args),
    /// Import a robot description (`plantc import urdf ROBOT.urdf -o robot.plant`).
    Import(import::Args),
}

/// Parses `args` and runs the chosen subcommand.
pub fn run(args: impl IntoIterator<Item = OsString>) -> ExitCode {
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(error) => {
            // clap renders usage errors and --help itself; it never panics here.
            let _ = error.print();
            return if error.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let code = match cli.command {
        Command::Check(args) => check::run(&args),
        Command::Inspect(args) => inspect::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Analyze(args) => analyze::run(&args),
        Command::Generate(args) => generate::run(&args),
        Command::Identify(args) => identify::run(&args),
        Command::Demo(args) => demo::run(&args),
        Command::Import(args) => import::run(&args),
    };
    console::finish(code)
}
