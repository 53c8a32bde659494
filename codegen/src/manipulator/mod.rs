//! Code generation for serial manipulators.

use plantc_dsl::ir::{Manipulator, Model};
use plantc_dsl::{Diagnostic, SourceMap};
use proc_macro2::TokenStream;

use crate::EmitOptions;

/// Emits the manipulator's dynamics terms, observers and controllers.
pub fn emit(
    _model: &Model,
    _arm: &Manipulator,
    _source_map: &SourceMap,
    _options: &EmitOptions,
) -> Result<TokenStream, Vec<Diagnostic>> {
    Ok(TokenStream::new())
}
