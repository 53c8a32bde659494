//! Code generation for flexible drive chains.

use plantc_dsl::ir::{Chain, Model};
use plantc_dsl::{Diagnostic, SourceMap};
use proc_macro2::TokenStream;

use crate::EmitOptions;

/// Emits the chain's observers and controller.
pub fn emit(
    _model: &Model,
    _chain: &Chain,
    _source_map: &SourceMap,
    _options: &EmitOptions,
) -> Result<TokenStream, Vec<Diagnostic>> {
    Ok(TokenStream::new())
}
