//! Snapshots: the IR of every model in `models/`, the rendered diagnostics of every invalid
//! model in `models/fail/` and of every model in `models/warn/`, accepted with a warning.
//!
//! The IR is recorded as JSON (numbers in SI, infinities as `null`); the diagnostics are the
//! colourless rendering a user sees, with `file:line:col`, the underlined span, the message
//! and the help line.

use std::path::{Path, PathBuf};

/// A model file: its path, its snapshot suffix and the name diagnostics show it under.
struct ModelFile {
    path: PathBuf,
    suffix: String,
    shown: String,
}

/// The `.plant` files directly in each of `models/<root>/<subdirectory>`, sorted. The suffix is
/// the path below `models/<root>` with `/` written `__` (the names of the snapshots on record);
/// the shown name is `models/…` with `/` on every platform.
fn plant_files(root: &str, subdirectories: &[&str]) -> Vec<ModelFile> {
    let root_directory = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../models")
        .join(root);
    let join = |parts: &[&str]| {
        parts
            .iter()
            .filter(|part| !part.is_empty())
            .copied()
            .collect::<Vec<_>>()
            .join("/")
    };
    let mut files = Vec::new();
    for subdirectory in subdirectories {
        let directory = root_directory.join(subdirectory);
        for entry in std::fs::read_dir(&directory)
            .unwrap_or_else(|error| panic!("{}: {error}", directory.display()))
        {
            let path = entry.expect("directory entry").path();
            if path
                .extension()
                .is_none_or(|extension| extension != "plant")
            {
                continue;
            }
            let name = path.file_name().expect("a file name").to_string_lossy();
            let relative = join(&[subdirectory, &name]);
            files.push(ModelFile {
                suffix: relative.replace('/', "__"),
                shown: join(&["models", root, &relative]),
                path,
            });
        }
    }
    files.sort_by(|a, b| a.path.cmp(&b.path));
    assert!(!files.is_empty(), "no models in models/{root}");
    files
}

#[test]
fn ir_of_every_model() {
    for ModelFile {
        path,
        suffix,
        shown: name,
    } in plant_files("", &["", "scaling"])
    {
        let source = std::fs::read_to_string(&path).expect("readable model");
        let compiled = plantc_dsl::compile(&source);
        let rendered = plantc_dsl::diag::render(&compiled.diagnostics, &name, &source, false);
        let model = compiled.model.unwrap_or_else(|| panic!("{rendered}"));
        let json = serde_json::to_string_pretty(&model).expect("the IR serialises");
        insta::with_settings!({ snapshot_suffix => suffix, input_file => &path }, {
            insta::assert_snapshot!(json);
        });
    }
}

#[test]
fn diagnostics_of_every_invalid_model() {
    for ModelFile {
        path,
        suffix,
        shown: name,
    } in plant_files("fail", &[""])
    {
        let bytes = std::fs::read(&path).expect("readable file");
        let (source, compiled) = plantc_dsl::compile_bytes(&bytes);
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
        insta::with_settings!({ snapshot_suffix => suffix, input_file => &path }, {
            insta::assert_snapshot!(rendered);
        });
    }
}

#[test]
fn diagnostics_of_every_warned_model() {
    for ModelFile {
        path,
        suffix,
        shown: name,
    } in plant_files("warn", &[""])
    {
        let source = std::fs::read_to_string(&path).expect("readable model");
        let compiled = plantc_dsl::compile(&source);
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
        insta::with_settings!({ snapshot_suffix => suffix, input_file => &path }, {
            insta::assert_snapshot!(rendered);
        });
    }
}
