//! Models the front end accepts but whose nominal closed loop is unstable
//! (`models/fail/loop/`): the derivation `check`, `inspect` and `generate` share rejects each
//! with `E0600`, located at the controller block, with a help line; the rendered diagnostics
//! are snapshots.

mod model_files;

use model_files::{file_name, plant_files};

#[test]
fn every_unstable_loop_is_rejected_at_its_controller() {
    let files = plant_files("fail/loop");
    assert!(!files.is_empty(), "no models in models/fail/loop/");
    for path in files {
        let source = std::fs::read_to_string(&path).expect("readable model");
        let file_name = file_name(&path);
        let name = format!("models/fail/loop/{file_name}");
        let compiled = plantc_dsl::compile(&source);
        let model = compiled.model.unwrap_or_else(|| {
            panic!(
                "{name} does not compile: {}",
                plantc_dsl::diag::render(&compiled.diagnostics, &name, &source, false)
            )
        });
        let errors =
            plantc_codegen::derive(&model, &compiled.source_map, plantc_codegen::Float::F64)
                .err()
                .unwrap_or_else(|| panic!("{name}: the derivation accepts it"));
        assert_eq!(errors.len(), 1, "{name}: {errors:?}");
        let error = &errors[0];
        assert_eq!(error.code, plantc_dsl::codes::UNSTABLE_LOOP, "{name}");
        assert!(error.help.is_some(), "{name}: no help line");
        let controller = source.find("controller pid").expect("a controller block");
        assert_eq!(
            error.primary.span.start, controller,
            "{name}: not at the controller"
        );
        let rendered = plantc_dsl::diag::render(&errors, &name, &source, false);
        insta::with_settings!({ snapshot_suffix => file_name, input_file => &path }, {
            insta::assert_snapshot!(rendered);
        });
    }
}
