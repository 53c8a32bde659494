//! `plantc check` on arbitrary bytes: the front end (UTF-8, parse, evaluate, lower, check)
//! and, for a model that compiles, the derivation `check` and `generate` run
//! (`plantc_codegen::derive`: discretisation, observer gains, loop analysis, emission).
//!
//! Asserts: no panic; a model exactly when no error; every diagnostic located in the text;
//! a derivation that fails says why with an error.
//!
//! Seeds: `models/` (valid models) and `models/fail/` (one rejection each).

#![no_main]

use libfuzzer_sys::fuzz_target;
use plantc_fuzz::{assert_has_error, assert_located};

fuzz_target!(|bytes: &[u8]| {
    let (text, compiled) = plantc_dsl::compile_bytes(bytes);
    assert_eq!(
        compiled.model.is_some(),
        !plantc_dsl::diag::has_errors(&compiled.diagnostics),
        "{:?}",
        compiled.diagnostics
    );
    assert_located(&compiled.diagnostics, &text);
    let Some(model) = &compiled.model else {
        return;
    };
    match plantc_codegen::derive(model, &compiled.source_map, plantc_codegen::Float::F64) {
        Ok(derivation) => assert_located(&derivation.warnings, &text),
        Err(diagnostics) => {
            assert_has_error(&diagnostics);
            assert_located(&diagnostics, &text);
        }
    }
});
