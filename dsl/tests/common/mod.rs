//! Helpers shared by the front end's integration tests.

use plantc_dsl::{compile, ir};

/// The codes of all diagnostics of `source`, in source order.
pub fn codes_of(source: &str) -> Vec<&'static str> {
    compile(source)
        .diagnostics
        .iter()
        .map(|diagnostic| diagnostic.code)
        .collect()
}

/// The checked model of `source`; panics with the rendered diagnostics if it does not compile.
pub fn model(source: &str) -> ir::Model {
    let compiled = compile(source);
    let rendered = plantc_dsl::diag::render(&compiled.diagnostics, "t.plant", source, false);
    compiled.model.unwrap_or_else(|| panic!("{rendered}"))
}
