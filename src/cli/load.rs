//! Reading and compiling a model file for any subcommand.
//!
//! In: a path. Out: a [`Loaded`] model with its source map and text, or the exit code to
//! return after the problem was reported on stderr. The file is read with the front end's size
//! limit ([`plantc_dsl::MAX_SOURCE_BYTES`]) and an idle limit ([`super::input`]). IO errors
//! are one line; invalid UTF-8 and
//! every compile diagnostic are rendered with `file:line:col` and the source line, in colour
//! only when stderr is a terminal. Warnings of a model that compiles are rendered too.

use std::io::IsTerminal;
use std::path::Path;
use std::process::ExitCode;

use plantc_dsl::{Diagnostic, SourceMap, diag, ir};

/// A model that compiled without errors.
#[derive(Debug)]
pub struct Loaded {
    /// The checked model.
    pub model: ir::Model,
    /// Where each parameter was written.
    pub source_map: SourceMap,
    /// The path as the user wrote it, for messages.
    pub path_display: String,
    /// The model text (what the source map's spans index).
    pub source: String,
    /// The warnings (already printed).
    pub warnings: Vec<Diagnostic>,
}

/// Why a model did not load.
#[derive(Debug)]
pub enum LoadError {
    /// The file could not be read (already reported).
    Io,
    /// The model had this many errors (already reported).
    Invalid(ErrorCount),
}

/// How many errors a model had, as its summary line says it: the errors shown, and whether
/// the front end's cap dropped more (its E0005 note says how many).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ErrorCount {
    shown: usize,
    capped: bool,
}

impl ErrorCount {
    /// The errors of `diagnostics` (the cap's own E0005 not counted as one).
    pub fn of(diagnostics: &[Diagnostic]) -> Self {
        let is_cap = |d: &Diagnostic| d.code == plantc_dsl::codes::TOO_MANY_ERRORS;
        ErrorCount {
            shown: diagnostics
                .iter()
                .filter(|d| d.is_error() && !is_cap(d))
                .count(),
            capped: diagnostics.iter().any(is_cap),
        }
    }
}

impl std::fmt::Display for ErrorCount {
    /// `1 error`, `3 errors`, or `more than 100 errors` when the cap dropped some.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let more = if self.capped { "more than " } else { "" };
        let plural = if self.shown == 1 && !self.capped {
            ""
        } else {
            "s"
        };
        write!(f, "{more}{} error{plural}", self.shown)
    }
}

/// Renders diagnostics to stderr, in colour when stderr is a terminal.
pub fn print_diagnostics(diagnostics: &[Diagnostic], path_display: &str, source: &str) {
    if diagnostics.is_empty() {
        return;
    }
    let color = std::io::stderr().is_terminal();
    crate::err!("{}", diag::render(diagnostics, path_display, source, color));
}

/// Reads and compiles `path`, reporting every problem on stderr and naming the file `shown`
/// in every message (`plantc demo` reads its model from a staging directory that becomes
/// `shown`; every other command shows the path as given).
pub fn load_as(path: &Path, shown: &Path) -> Result<Loaded, LoadError> {
    let path_display = shown.display().to_string();
    let bytes = match super::input::read_limited(path, plantc_dsl::MAX_SOURCE_BYTES as u64) {
        Ok(bytes) => bytes,
        Err(message) => {
            crate::errln!("error: {message}");
            return Err(LoadError::Io);
        }
    };
    let (source, compiled) = plantc_dsl::compile_bytes(&bytes);
    print_diagnostics(&compiled.diagnostics, &path_display, &source);
    match compiled.model {
        Some(model) => Ok(Loaded {
            model,
            source_map: compiled.source_map,
            path_display,
            source,
            warnings: compiled.diagnostics,
        }),
        None => Err(LoadError::Invalid(ErrorCount::of(&compiled.diagnostics))),
    }
}

/// [`load_as`] for subcommands that only need to stop on failure: the failure becomes exit
/// code 1 with a summary line.
pub fn load_model(path: &Path) -> Result<Loaded, ExitCode> {
    load_model_as(path, path)
}

/// [`load_model`], naming the file `shown` in every message ([`load_as`]).
pub fn load_model_as(path: &Path, shown: &Path) -> Result<Loaded, ExitCode> {
    load_as(path, shown).map_err(|error| {
        if let LoadError::Invalid(count) = error {
            crate::errln!("error: {}: {count}", shown.display());
        }
        ExitCode::FAILURE
    })
}

/// `"chain"` or `"manipulator"`.
pub fn plant_kind(model: &ir::Model) -> &'static str {
    match model.plant {
        ir::Plant::Chain(_) => "chain",
        ir::Plant::Manipulator(_) => "manipulator",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plantc_dsl::{Span, codes};

    #[test]
    fn the_error_count_says_when_the_cap_dropped_errors() {
        let error = || Diagnostic::error(codes::UNKNOWN_PROPERTY, "an error", Span::default());
        let warning = Diagnostic::warning(codes::UNUSED_LET, "a warning", Span::default());
        assert_eq!(ErrorCount::of(&[error()]).to_string(), "1 error");
        assert_eq!(
            ErrorCount::of(&[error(), warning, error()]).to_string(),
            "2 errors"
        );
        let compiled = plantc_dsl::compile(
            &(String::from("chain \"x\" {\n") + &"q = 1;\n".repeat(300) + "}\n"),
        );
        assert_eq!(
            ErrorCount::of(&compiled.diagnostics).to_string(),
            "more than 100 errors"
        );
    }
}
