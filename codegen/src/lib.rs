//! `plantc-codegen`: from a checked [`plantc_dsl::ir::Model`] to specialised `no_std` Rust.
//!
//! ```text
//! ir::Model --derive (discretisation, symbolic dynamics)--> coefficients and expression DAGs
//!           --emit (quote!)--> TokenStream --prettyplease--> source text
//! ```
//!
//! Invariant: the emitter never reports user errors. Everything a user can get wrong is
//! diagnosed by the derivation phase, with a span from the model's [`plantc_dsl::SourceMap`];
//! a failure after that is a bug in plantc.

/// Floating-point type of the generated code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Float {
    /// `f64` (the default).
    #[default]
    F64,
    /// `f32`, for single-precision FPUs.
    F32,
}

/// What to emit and how.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EmitOptions {
    /// Floating-point type.
    pub float: Float,
    /// Emit a file for `include!` (no inner attributes) instead of a crate's `lib.rs`.
    pub module: bool,
    /// The model path as the user gave it, for the `@generated` header (never made absolute,
    /// so output does not depend on the working directory).
    pub model_path: String,
    /// Also emit the `*_batch` dynamics functions (`LANES` states per call) of a manipulator,
    /// for identification and offline analysis. Off by default: they multiply the generated
    /// crate's build time (see `manipulator::batch`); a chain model ignores it.
    pub batch: bool,
}

pub mod assemble;
pub mod chain;
pub mod derive;
pub mod discretize;
pub mod emit;
pub mod faults;
pub mod loops;
pub mod manipulator;
pub mod realize;
pub mod symbolic;

pub use assemble::{Generated, generate, operation_counts};
pub use derive::{Derivation, derive};

use plantc_dsl::ir::{Model, Plant};
use plantc_dsl::{Diagnostic, SourceMap};
use proc_macro2::TokenStream;

/// Derives and emits the plant-specific items (constants, types, functions) of `model`,
/// without the file header or crate attributes.
///
/// Errors are user errors found while deriving (an unstable discretisation, an unobservable
/// observer, …), located through `source_map`.
pub fn emit_items(
    model: &Model,
    source_map: &SourceMap,
    options: &EmitOptions,
) -> Result<TokenStream, Vec<Diagnostic>> {
    match &model.plant {
        Plant::Chain(chain_plant) => chain::emit(model, chain_plant, source_map, options),
        Plant::Manipulator(arm) => manipulator::emit(model, arm, source_map, options),
    }
}
