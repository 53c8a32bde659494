//! What every fuzz target asserts of the diagnostics it gets back, whatever the input: each
//! one is located inside the text it refers to (so it renders as `file:line:col` with the
//! source line), and rendering it does not panic.

use plantc_dsl::{Diagnostic, diag};

/// Panics unless every label of every diagnostic is a range inside `text` that starts and
/// ends on a character boundary, and the diagnostics render.
pub fn assert_located(diagnostics: &[Diagnostic], text: &str) {
    for diagnostic in diagnostics {
        for label in std::iter::once(&diagnostic.primary).chain(&diagnostic.secondary) {
            let span = label.span;
            assert!(
                span.start <= span.end && span.end <= text.len(),
                "{span:?} outside the {}-byte text: {diagnostic:?}",
                text.len()
            );
            assert!(
                text.is_char_boundary(span.start) && text.is_char_boundary(span.end),
                "{span:?} splits a character: {diagnostic:?}"
            );
        }
    }
    let _ = diag::render(diagnostics, "fuzz.input", text, false);
}

/// Panics unless `diagnostics` hold an error.
pub fn assert_has_error(diagnostics: &[Diagnostic]) {
    assert!(
        diag::has_errors(diagnostics),
        "rejected without an error: {diagnostics:?}"
    );
}
