//! Helpers shared by the chain integration tests of the code generator.

use std::path::Path;

use plantc_codegen::{EmitOptions, Float};
use plantc_dsl::ir::Model;
use plantc_dsl::{Compiled, SourceMap};

/// The checked model of `source`; panics with the diagnostics if it does not compile.
pub fn compile(source: &str) -> (Model, SourceMap) {
    let Compiled {
        model,
        source_map,
        diagnostics,
    } = plantc_dsl::compile(source);
    let model = model.unwrap_or_else(|| panic!("model does not compile: {diagnostics:?}"));
    (model, source_map)
}

/// Emission options with the given header path, precision and mode.
pub fn options(path: &str, float: Float, module: bool) -> EmitOptions {
    EmitOptions {
        float,
        module,
        model_path: path.to_owned(),
        batch: false,
    }
}

/// The text of `models/three-inertia.plant`.
pub fn three_inertia_source() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/three-inertia.plant");
    std::fs::read_to_string(path).expect("three-inertia model")
}
