//! `plantc-build`: generate plantc observers and controllers from model files in a build
//! script, in the style of `prost-build`.
//!
//! ```no_run
//! // build.rs
//! fn main() -> Result<(), Box<dyn std::error::Error>> {
//!     plantc_build::Builder::new()
//!         .float(plantc_build::Float::F32) // default F64
//!         .batch(false) // default: no manipulator `*_batch` functions
//!         .compile(&["models/drive.plant"])?; // writes $OUT_DIR/drive.rs
//!     Ok(())
//! }
//! ```
//!
//! ```ignore
//! // src/lib.rs of the firmware crate
//! #![no_std]
//! include!(concat!(env!("OUT_DIR"), "/drive.rs"));
//! ```
//!
//! What [`Builder::compile`] does, for each model path (relative paths are relative to the
//! package root, where cargo runs build scripts):
//!
//! * prints `cargo::rerun-if-changed=<path>`, before anything can fail, so that fixing a
//!   broken model reruns the build script (and, as with any `rerun-if-changed`, cargo then
//!   reruns it only when a listed file changes);
//! * compiles the model and generates it in module mode: the items of the crate
//!   `plantc generate` writes, without inner attributes, so the file can be `include!`d;
//! * prints every warning as `cargo::warning=` lines, rendered as `plantc check` renders it;
//! * writes `<OUT_DIR>/<name>.rs`, `<name>` being the snake_case of the file stem
//!   (`three-inertia.plant` → `three_inertia.rs`), atomically and only when its text changed.
//!
//! A model with an error fails the build: [`Error`]'s `Display` and `Debug` are the rendered
//! diagnostics, `file:line:col` and the underlined source line, exactly as `plantc check`
//! prints them, so `fn main() -> Result<(), Box<dyn Error>>` shows them in cargo's output.
//! Nothing is written unless every model generates.
//!
//! The generated text depends only on the model text, the options and plantc's version:
//! the `@generated` header names the model path as given when it is relative and only the file
//! name when it is absolute, so output is identical on every machine and in every directory.
//!
//! [`generate_module`] is the step without cargo's side effects, for tests (snapshot the
//! generated text) and for `plantc-macros`, whose `plant!` expands to the same items.

use std::fmt;
use std::path::{Path, PathBuf};

use plantc_codegen::EmitOptions;
use plantc_codegen::assemble::header_model_path;
use plantc_codegen::emit::ident::snake_case;
use plantc_dsl::{Diagnostic, diag};

pub use plantc_codegen::Float;

/// Configures and runs code generation from a build script; see the crate docs.
#[derive(Debug, Clone, Default)]
pub struct Builder {
    float: Float,
    batch: bool,
    out_dir: Option<PathBuf>,
}

impl Builder {
    /// Double precision, no batch functions, output into `$OUT_DIR`.
    pub fn new() -> Self {
        Self::default()
    }

    /// The floating-point type of the generated code (default [`Float::F64`]).
    pub fn float(&mut self, float: Float) -> &mut Self {
        self.float = float;
        self
    }

    /// Also generates a manipulator's `*_batch` dynamics functions (`LANES` states per call,
    /// for identification and offline analysis; default `false`). They are the largest items
    /// of the generated code and multiply its optimised build time; a chain model ignores
    /// this.
    pub fn batch(&mut self, batch: bool) -> &mut Self {
        self.batch = batch;
        self
    }

    /// Writes into `directory` instead of `$OUT_DIR` (created if missing).
    pub fn out_dir(&mut self, directory: impl Into<PathBuf>) -> &mut Self {
        self.out_dir = Some(directory.into());
        self
    }

    /// Generates every model of `models` into the output directory; see the crate docs.
    ///
    /// Errors: a model that cannot be read or has errors (every model's diagnostics are in
    /// the one error), two models whose files have the same snake_case stem, no `OUT_DIR`
    /// and no [`Builder::out_dir`], or a file that cannot be written.
    pub fn compile(&self, models: &[impl AsRef<Path>]) -> Result<(), Error> {
        for model in models {
            println!("cargo::rerun-if-changed={}", model.as_ref().display());
        }
        let directory = match &self.out_dir {
            Some(directory) => directory.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or_else(|| {
                    Error::new(
                        "error: OUT_DIR is not set; call plantc_build::Builder::compile from a \
                     build script or set Builder::out_dir",
                    )
                })?,
        };
        let mut modules: Vec<Module> = Vec::new();
        let mut failures = String::new();
        for model in models {
            let path = model.as_ref();
            match generate_module(path, &path.display().to_string(), self.float, self.batch) {
                Ok(module) => {
                    for line in module.warnings.lines().filter(|line| !line.is_empty()) {
                        println!("cargo::warning={line}");
                    }
                    if let Some(first) = modules.iter().find(|other| other.name == module.name) {
                        failures.push_str(&format!(
                            "error: {} and {} would both be written to {}.rs; rename one\n",
                            first.shown, module.shown, module.name
                        ));
                    }
                    modules.push(module);
                }
                Err(error) => failures.push_str(&error.message),
            }
        }
        if !failures.is_empty() {
            return Err(Error::new(failures));
        }
        std::fs::create_dir_all(&directory).map_err(|error| {
            Error::new(format!(
                "error: cannot create {}: {error}",
                directory.display()
            ))
        })?;
        for module in &modules {
            let target = directory.join(format!("{}.rs", module.name));
            write_if_changed(&target, &module.code).map_err(|error| {
                Error::new(format!("error: cannot write {}: {error}", target.display()))
            })?;
        }
        Ok(())
    }
}

/// One model generated as an `include!`-able module.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Module {
    /// The snake_case of the model file's stem; the Builder writes `<name>.rs`.
    pub name: String,
    /// The model path as shown in diagnostics and the `@generated` header.
    pub shown: String,
    /// The module text, starting with the `@generated` header line.
    pub code: String,
    /// Every warning, rendered as `plantc check` renders it; empty when there is none.
    pub warnings: String,
}

/// Reads the model at `path` and generates it in module mode with `float` arithmetic, with a
/// manipulator's `*_batch` functions when `batch` is set ([`Builder::batch`]).
///
/// `shown` is the path as the user wrote it: diagnostics name it, and the `@generated`
/// header names it when it is relative (only its file name when it is absolute). On failure
/// the [`Error`] holds the rendered diagnostics and a summary line, as `plantc check` prints
/// them.
pub fn generate_module(
    path: &Path,
    shown: &str,
    float: Float,
    batch: bool,
) -> Result<Module, Error> {
    let bytes = std::fs::read(path)
        .map_err(|error| Error::new(format!("error: cannot read {shown}: {error}\n")))?;
    let (source, compiled) = plantc_dsl::compile_bytes(&bytes);
    let Some(model) = compiled.model else {
        return Err(model_error(&compiled.diagnostics, shown, &source));
    };
    let options = EmitOptions {
        float,
        module: true,
        model_path: header_model_path(Path::new(shown)),
        batch,
    };
    let generated = plantc_codegen::generate(&model, &compiled.source_map, &options)
        .map_err(|diagnostics| model_error(&diagnostics, shown, &source))?;
    let mut warnings = compiled.diagnostics;
    warnings.extend(generated.warnings);
    let stem = path
        .file_stem()
        .map(|stem| stem.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(Module {
        name: snake_case(&stem),
        shown: shown.to_owned(),
        code: generated.lib_rs,
        warnings: diag::render(&warnings, shown, &source, false),
    })
}

/// The rendered diagnostics and `plantc check`'s summary line.
fn model_error(diagnostics: &[Diagnostic], shown: &str, source: &str) -> Error {
    let errors = diagnostics.iter().filter(|d| d.is_error()).count();
    Error::new(format!(
        "{}error: {shown}: {errors} error{}\n",
        diag::render(diagnostics, shown, source, false),
        if errors == 1 { "" } else { "s" }
    ))
}

/// Writes `contents` to `path` through a temporary sibling and a rename, so a reader never
/// sees a half-written file; leaves the file (and its modification time) alone when it
/// already holds `contents`.
fn write_if_changed(path: &Path, contents: &str) -> std::io::Result<()> {
    if std::fs::read(path).is_ok_and(|existing| existing == contents.as_bytes()) {
        return Ok(());
    }
    let mut staging = path.as_os_str().to_owned();
    staging.push(".partial");
    let staging = PathBuf::from(staging);
    std::fs::write(&staging, contents)?;
    std::fs::rename(&staging, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&staging);
    })
}

/// Why generation failed: the rendered diagnostics or a one-line message, each ending in a
/// newline. `Display` and `Debug` both print it as it is, so a build script that returns it
/// from `main` (or unwraps it) shows it in cargo's output unchanged.
pub struct Error {
    message: String,
}

impl Error {
    fn new(message: impl Into<String>) -> Self {
        let mut message = message.into();
        if !message.ends_with('\n') {
            message.push('\n');
        }
        Error { message }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        formatter.write_str(&self.message)
    }
}

impl fmt::Debug for Error {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        // `fn main() -> Result<_, Box<dyn Error>>` prints the error with `Debug`.
        formatter.write_str(&self.message)
    }
}

impl std::error::Error for Error {}
