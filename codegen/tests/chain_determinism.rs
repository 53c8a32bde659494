//! Determinism of the generated chain crate: byte-identical output across runs and working
//! directories. Alone in its own test binary because it changes the process's working
//! directory.

use std::path::Path;

use plantc_codegen::{EmitOptions, Float, generate};
use plantc_dsl::ir::Model;
use plantc_dsl::{Compiled, SourceMap};

fn compile(source: &str) -> (Model, SourceMap) {
    let Compiled {
        model,
        source_map,
        diagnostics,
    } = plantc_dsl::compile(source);
    let model = model.unwrap_or_else(|| panic!("model does not compile: {diagnostics:?}"));
    (model, source_map)
}

fn options(path: &str, float: Float, module: bool) -> EmitOptions {
    EmitOptions {
        float,
        module,
        model_path: path.to_owned(),
    }
}

fn three_inertia_source() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/three-inertia.plant");
    std::fs::read_to_string(path).expect("three-inertia model")
}

#[test]
fn generation_is_deterministic_and_independent_of_the_working_directory() {
    let source = three_inertia_source();
    let first = {
        let (model, source_map) = compile(&source);
        generate(
            &model,
            &source_map,
            &options("models/three-inertia.plant", Float::F64, false),
        )
        .expect("generates")
    };
    let here = std::env::current_dir().expect("cwd");
    let elsewhere = std::env::temp_dir();
    std::env::set_current_dir(&elsewhere).expect("chdir");
    let second = {
        let (model, source_map) = compile(&source);
        generate(
            &model,
            &source_map,
            &options("models/three-inertia.plant", Float::F64, false),
        )
        .expect("generates")
    };
    std::env::set_current_dir(&here).expect("chdir back");
    assert_eq!(first, second);
    assert!(
        !first.lib_rs.contains(&*here.to_string_lossy()),
        "an absolute path leaked into the output"
    );
}
