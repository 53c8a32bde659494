//! `plantc check MODEL...`: compile and derive each model and report every error and warning.
//!
//! Each model goes through the front end and then through [`plantc_codegen::derive`], the
//! derivation `generate` runs (discretisation, observer gains, the closed-loop analysis), so
//! `check` accepts exactly what `generate` accepts and reports the same warnings.
//!
//! Prints `ok: <path> (<kind> "<name>", N warnings)` for each valid model, or the rendered
//! diagnostics and `error: <path>: N errors`. Exits 0 when every model is valid, 1 otherwise.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::load::{ErrorCount, LoadError, load_as, plant_kind, print_diagnostics};

/// Arguments of `plantc check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Model files to check.
    #[arg(required = true, value_name = "MODEL")]
    pub models: Vec<PathBuf>,
}

/// Runs `plantc check`.
pub fn run(args: &Args) -> ExitCode {
    // Every model is checked, also after a failure.
    let failures = args
        .models
        .iter()
        .filter(|path| !check_one(path, path))
        .count();
    if failures == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

/// Checks the model at `path`, naming it `shown` in messages (`plantc demo` checks its model
/// in a staging directory that becomes `shown`); true when it is valid.
pub fn check_one(path: &Path, shown: &Path) -> bool {
    let loaded = match load_as(path, shown) {
        Ok(loaded) => loaded,
        Err(LoadError::Invalid(count)) => {
            crate::errln!("error: {}: {count}", shown.display());
            return false;
        }
        Err(LoadError::Io) => return false,
    };
    let derived = plantc_codegen::derive(
        &loaded.model,
        &loaded.source_map,
        plantc_codegen::Float::F64,
    );
    let derivation_warnings = match derived {
        Ok(derivation) => derivation.warnings,
        Err(diagnostics) => {
            print_diagnostics(&diagnostics, &loaded.path_display, &loaded.source);
            let count = ErrorCount::of(&diagnostics);
            crate::errln!("error: {}: {count}", loaded.path_display);
            return false;
        }
    };
    print_diagnostics(&derivation_warnings, &loaded.path_display, &loaded.source);
    let warnings = loaded.warnings.len() + derivation_warnings.len();
    crate::outln!(
        "ok: {} ({} \"{}\", {warnings} warning{})",
        loaded.path_display,
        plant_kind(&loaded.model),
        loaded.model.name,
        if warnings == 1 { "" } else { "s" }
    );
    true
}
