//! Snapshots: the IR of every model in `models/`, the rendered diagnostics of every invalid
//! model in `models/fail/` and of every model in `models/warn/`, accepted with a warning.
//!
//! The IR is recorded as JSON (numbers in SI, infinities as `null`); the diagnostics are the
//! colourless rendering a user sees, with `file:line:col`, the underlined span, the message
//! and the help line.

use std::path::Path;

/// `models/<relative>` for a path found by the glob, with `/` separators on every platform.
fn display_name(path: &Path) -> String {
    let parts: Vec<String> = path
        .components()
        .map(|part| part.as_os_str().to_string_lossy().into_owned())
        .collect();
    let start = parts.iter().rposition(|part| part == "models").unwrap_or(0);
    parts[start..].join("/")
}

#[test]
fn ir_of_every_model() {
    insta::glob!("../../models", "{*.plant,scaling/*.plant}", |path| {
        let source = std::fs::read_to_string(path).expect("readable model");
        let compiled = plantc_dsl::compile(&source);
        let name = display_name(path);
        let rendered = plantc_dsl::diag::render(&compiled.diagnostics, &name, &source, false);
        let model = compiled.model.unwrap_or_else(|| panic!("{rendered}"));
        let json = serde_json::to_string_pretty(&model).expect("the IR serialises");
        insta::assert_snapshot!(json);
    });
}

#[test]
fn diagnostics_of_every_invalid_model() {
    insta::glob!("../../models", "fail/*.plant", |path| {
        let bytes = std::fs::read(path).expect("readable file");
        let (source, compiled) = plantc_dsl::compile_bytes(&bytes);
        let name = display_name(path);
        assert!(
            compiled.model.is_none(),
            "{name} compiled, but it is in models/fail/"
        );
        assert!(
            plantc_dsl::diag::has_errors(&compiled.diagnostics),
            "{name}: no error reported"
        );
        for diagnostic in compiled
            .diagnostics
            .iter()
            .filter(|diagnostic| diagnostic.is_error())
        {
            assert!(
                diagnostic.help.is_some(),
                "{name}: `{}` has no help line",
                diagnostic.message
            );
        }
        let rendered = plantc_dsl::diag::render(&compiled.diagnostics, &name, &source, false);
        insta::assert_snapshot!(rendered);
    });
}

#[test]
fn diagnostics_of_every_warned_model() {
    insta::glob!("../../models", "warn/*.plant", |path| {
        let source = std::fs::read_to_string(path).expect("readable model");
        let compiled = plantc_dsl::compile(&source);
        let name = display_name(path);
        let rendered = plantc_dsl::diag::render(&compiled.diagnostics, &name, &source, false);
        assert!(compiled.model.is_some(), "{name} is rejected:\n{rendered}");
        assert!(
            !compiled.diagnostics.is_empty(),
            "{name}: no warning, but it is in models/warn/"
        );
        for diagnostic in &compiled.diagnostics {
            assert!(
                diagnostic.help.is_some(),
                "{name}: `{}` has no help line",
                diagnostic.message
            );
        }
        insta::assert_snapshot!(rendered);
    });
}
