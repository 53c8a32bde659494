//! Every model in `models/` compiles without errors (models added later are covered too).

use std::path::PathBuf;

/// Every `.plant` file under `models/`, in subdirectories too, except `models/fail/`.
fn model_files() -> Vec<PathBuf> {
    let mut pending = vec![PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models")];
    let mut files = Vec::new();
    while let Some(directory) = pending.pop() {
        for entry in std::fs::read_dir(&directory).expect("models directory") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                if path.file_name().is_some_and(|name| name != "fail") {
                    pending.push(path);
                }
            } else if path
                .extension()
                .is_some_and(|extension| extension == "plant")
            {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

#[test]
fn every_model_compiles_without_errors() {
    let files = model_files();
    assert!(
        files.len() >= 2,
        "expected the example models, found {files:?}"
    );
    let mut failures = Vec::new();
    for path in &files {
        let source = std::fs::read_to_string(path).expect("readable model");
        let compiled = plantc_dsl::compile(&source);
        if compiled.model.is_none() {
            let name = path.display().to_string();
            failures.push(plantc_dsl::diag::render(
                &compiled.diagnostics,
                &name,
                &source,
                false,
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_example_models_have_no_warnings() {
    for name in ["three-inertia.plant", "two-link-arm.plant"] {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../models")
            .join(name);
        let source = std::fs::read_to_string(&path).expect("readable model");
        let compiled = plantc_dsl::compile(&source);
        let rendered = plantc_dsl::diag::render(&compiled.diagnostics, name, &source, false);
        assert!(compiled.diagnostics.is_empty(), "{rendered}");
    }
}

#[test]
fn the_language_reference_examples_compile() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/LANGUAGE.md");
    let text = std::fs::read_to_string(path).expect("docs/LANGUAGE.md");
    let examples: Vec<&str> = text
        .split("```text\n")
        .skip(1)
        .filter_map(|block| block.split("```").next())
        .filter(|block| block.starts_with("chain ") || block.starts_with("manipulator "))
        .collect();
    assert_eq!(examples.len(), 2, "one chain and one manipulator example");
    for example in examples {
        let compiled = plantc_dsl::compile(example);
        let rendered =
            plantc_dsl::diag::render(&compiled.diagnostics, "LANGUAGE.md", example, false);
        assert!(compiled.diagnostics.is_empty(), "{rendered}");
    }
}
