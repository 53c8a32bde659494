//! Determinism of the generated chain crate: byte-identical output across runs and working
//! directories. Alone in its own test binary because it changes the process's working
//! directory.

use plantc_codegen::{Float, generate};

mod chain_common;

use chain_common::{compile, options, three_inertia_source};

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
