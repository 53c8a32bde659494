//! `plantc import urdf` on arbitrary bytes, with the default reduction (the root as base, the
//! only leaf as tool).
//!
//! Asserts: no panic; a model text exactly when no error; every diagnostic located in the
//! URDF; an emitted model compiles without error.
//!
//! Seeds: `tests/urdf/` (three vendored robots).

#![no_main]

use libfuzzer_sys::fuzz_target;
use plantc_fuzz::assert_located;
use plantc_urdf::Options;

fuzz_target!(|bytes: &[u8]| {
    let (text, imported) =
        plantc_urdf::import_bytes(bytes, "fuzz.urdf", &Options::default(), "fuzz");
    assert_eq!(
        imported.model.is_some(),
        !plantc_dsl::diag::has_errors(&imported.diagnostics),
        "{:?}",
        imported.diagnostics
    );
    assert_located(&imported.diagnostics, &text);
    if let Some(model) = &imported.model {
        let compiled = plantc_dsl::compile(model);
        assert!(
            compiled.model.is_some(),
            "{:?}\n{model}",
            compiled.diagnostics
        );
    }
});
