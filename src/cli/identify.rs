//! `plantc identify MODEL --experiment KIND LOG.csv... -o DIR`.
//!
//! Reads the model and the logs, runs the experiment's identification
//! ([`plantc_identify::identify`]), prints the table of estimates and writes, into `DIR`:
//! `identified.plant` (the model with each identified value rewritten in place),
//! `report.json` and the experiment's PNG figures.
//!
//! Exit codes: 0 on success (warnings, e.g. a parameter the data do not determine, are
//! printed and listed in the report); 1 when the model does not load, a log cannot be read or
//! is bad data (every problem is a diagnostic located at the log's line and column, or at the
//! model's parameter), the data do not determine the parameters, or the output cannot be
//! written; 2 for unusable options (clap's usage errors, a malformed `--column`, a negative
//! `--current-lag`).
//!
//! Invariants: nothing panics on any input; on any error nothing is written. The outputs
//! are one [`OutputSet`]: `DIR` is replaced as a whole when it is missing, empty or holds the
//! results of an earlier `plantc identify` ([`is_previous_identification`]); anything else only
//! with `--force`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::input::read_limited;
use super::output::{Found, OutputSet, Policy, holds_only_results, json_has_field};

use plantc_dsl::diag;
use plantc_identify::{Experiment, Identification, LogInput, Options, Origin, Request};
use plantc_runtime::progress::TerminalProgress;

use super::load::{load_model, print_diagnostics};

/// Arguments of `plantc identify`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The model file (its values are the prior).
    #[arg(value_name = "MODEL")]
    pub model: PathBuf,
    /// The experiment the logs record.
    #[arg(long, value_name = "KIND", value_parser = ["free-run", "rigid-motion", "excitation", "constant-velocity"])]
    pub experiment: String,
    /// The CSV logs of the experiment (several are identified together).
    #[arg(value_name = "LOG.csv", required = true)]
    pub logs: Vec<PathBuf>,
    /// Output directory (created if missing; replaced when it holds earlier results).
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    pub output: PathBuf,
    /// Read log column NAME from the header HEADER (repeatable), e.g. `current=I_motor`.
    #[arg(long = "column", value_name = "NAME=HEADER")]
    pub columns: Vec<String>,
    /// Samples by which the logged current lags its time stamp: 0.5 for the mean current of
    /// the period ending at the sample (plantc simulate, most drives), 0 for an instantaneous
    /// sample.
    #[arg(
        long,
        value_name = "SAMPLES",
        default_value_t = 0.5,
        allow_negative_numbers = true
    )]
    pub current_lag: f64,
    /// Write an estimate only if its standard error is below this fraction of it.
    #[arg(long, value_name = "FRACTION", default_value_t = 0.25)]
    pub max_relative_error: f64,
    /// Replace whatever the output directory holds.
    #[arg(long)]
    pub force: bool,
}

/// Exit code of unusable options.
const USAGE: u8 = 2;

/// Largest log read, bytes (a 10-minute log at 1 kHz with forty columns is about 250 MB).
const MAX_LOG_BYTES: u64 = 1 << 30;

/// Runs `plantc identify`.
pub fn run(args: &Args) -> ExitCode {
    let options = match options(args) {
        Ok(options) => options,
        Err(message) => {
            crate::errln!("error: {message}");
            return ExitCode::from(USAGE);
        }
    };
    let Some(experiment) = Experiment::from_name(&args.experiment) else {
        crate::errln!("error: unknown experiment `{}`", args.experiment);
        return ExitCode::from(USAGE);
    };
    let loaded = match load_model(&args.model) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let inputs: Vec<&Path> = std::iter::once(args.model.as_path())
        .chain(args.logs.iter().map(PathBuf::as_path))
        .collect();
    let policy = Policy {
        what: "plantc identify result",
        is_previous: is_previous_identification,
        force: args.force,
        inputs: &inputs,
    };
    let set = match OutputSet::directory(&args.output, &policy) {
        Ok(set) => set,
        Err(error) => {
            crate::errln!("error: {error}");
            return ExitCode::FAILURE;
        }
    };
    let mut logs = Vec::new();
    for path in &args.logs {
        match read_limited(path, MAX_LOG_BYTES) {
            Ok(bytes) => logs.push(LogInput {
                name: path.display().to_string(),
                bytes,
            }),
            Err(message) => {
                crate::errln!("error: {message}");
                return ExitCode::FAILURE;
            }
        }
    }
    let progress = TerminalProgress::new(&format!("identify {}", experiment.name()));
    let report = |fraction: f64| progress.update(fraction);
    let request = Request {
        model: &loaded.model,
        source_map: &loaded.source_map,
        source: &loaded.source,
        experiment,
        logs: &logs,
        options: &options,
        progress: progress.is_visible().then_some(&report as &dyn Fn(f64)),
    };
    let result = plantc_identify::identify(&request);
    progress.finish();
    let identification = match result {
        Ok(identification) => identification,
        Err(problems) => {
            print_located(&problems, &loaded.path_display, &loaded.source, &logs);
            let errors = problems.iter().filter(|p| p.diagnostic.is_error()).count();
            crate::errln!(
                "error: nothing written: {errors} problem{} with the data",
                if errors == 1 { "" } else { "s" }
            );
            return ExitCode::FAILURE;
        }
    };
    print_located(
        &identification.findings.warnings,
        &loaded.path_display,
        &loaded.source,
        &logs,
    );
    crate::out!("{}", identification.table);
    match write_outputs(set, &identification) {
        Ok(written) => {
            for name in written {
                crate::outln!("wrote {}", args.output.join(name).display());
            }
            ExitCode::SUCCESS
        }
        Err(message) => {
            crate::errln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

/// The options, or why they are unusable.
fn options(args: &Args) -> Result<Options, String> {
    let mut column_map = Vec::new();
    for mapping in &args.columns {
        let Some((name, header)) = mapping.split_once('=') else {
            return Err(format!(
                "--column takes NAME=HEADER (e.g. current=I_motor), got `{mapping}`"
            ));
        };
        let (name, header) = (name.trim(), header.trim());
        if name.is_empty() || header.is_empty() {
            return Err(format!(
                "--column `{mapping}`: both NAME and HEADER are needed"
            ));
        }
        column_map.push((name.to_owned(), header.to_owned()));
    }
    if !(args.current_lag.is_finite() && (0.0..=2.0).contains(&args.current_lag)) {
        return Err(format!(
            "--current-lag must be between 0 and 2 samples, got {}",
            args.current_lag
        ));
    }
    if !(args.max_relative_error.is_finite() && args.max_relative_error > 0.0) {
        return Err(format!(
            "--max-relative-error must be a positive fraction, got {}",
            args.max_relative_error
        ));
    }
    Ok(Options {
        column_map,
        current_lag: args.current_lag,
        max_relative_error: args.max_relative_error,
    })
}

/// Renders diagnostics located in the model or in one of the logs.
fn print_located(
    problems: &[plantc_identify::Located],
    model_name: &str,
    model_source: &str,
    logs: &[LogInput],
) {
    for problem in problems {
        let diagnostic = std::slice::from_ref(&problem.diagnostic);
        match problem.origin {
            Origin::Model => print_diagnostics(diagnostic, model_name, model_source),
            Origin::Log(index) => match logs.get(index) {
                Some(log) => {
                    let text = plantc_identify::log::text_of(&log.bytes);
                    print_diagnostics(diagnostic, &log.name, &text);
                }
                None => crate::err!("{}", diag::render(diagnostic, "log", "", false)),
            },
        }
    }
}

/// The names of the files an identification writes besides its figures.
const FILES: [&str; 2] = ["identified.plant", "report.json"];

/// True when `directory` holds the results of an earlier `plantc identify`: its
/// `report.json` names an experiment and nothing but that, `identified.plant` and PNG figures
/// is there.
pub fn is_previous_identification(directory: &Path) -> bool {
    holds_only_results(directory, |name, path| match name {
        "report.json" if json_has_field(path, "experiment") => Found::Ours,
        _ if FILES.contains(&name) && path.is_file() => Found::Allowed,
        _ if name.ends_with(".png") && path.is_file() => Found::Allowed,
        _ => Found::Foreign,
    })
}

/// Writes every output into `set` and commits it; returns the names written.
fn write_outputs(set: OutputSet, identification: &Identification) -> Result<Vec<String>, String> {
    let mut written = Vec::new();
    let mut write = |name: &str, contents: &[u8]| {
        set.write(name, contents)
            .map_err(|error| error.to_string())?;
        written.push(name.to_owned());
        Ok::<(), String>(())
    };
    write(FILES[0], identification.identified_plant.as_bytes())?;
    let report = serde_json::to_string_pretty(&identification.report)
        .map_err(|error| format!("cannot encode the report: {error}"))?;
    write(FILES[1], format!("{report}\n").as_bytes())?;
    for figure in &identification.findings.figures {
        let png = figure.render().map_err(|error| error.to_string())?;
        write(figure.file_name(), &png)?;
    }
    set.commit().map_err(|error| error.to_string())?;
    Ok(written)
}
