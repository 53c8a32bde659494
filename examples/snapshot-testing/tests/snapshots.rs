//! Snapshot tests of generated code with `insta`: the module the build script compiled in
//! (`plantc-build`), and the crate `plantc generate` writes. `cargo insta review` (or
//! `INSTA_UPDATE=always cargo test`) records a change; CI runs with `INSTA_UPDATE=no` and
//! fails on any difference. The generated text depends only on the model, the options and the
//! plantc version, never on the machine or the directory, so the snapshots hold everywhere.

use std::path::Path;
use std::process::ExitCode;

/// Exactly the text `build.rs` wrote and `src/lib.rs` compiled in.
const BUILT_MODULE: &str = include_str!(concat!(env!("OUT_DIR"), "/drive.rs"));

#[test]
fn the_builders_module_is_unchanged() {
    insta::assert_snapshot!("builder_drive_f32", BUILT_MODULE);
}

#[test]
fn the_builders_module_is_what_generate_module_returns() {
    // The same generation without cargo's side effects, for tests that build their own input.
    let module = plantc_build::generate_module(
        Path::new("models/drive.plant"),
        "models/drive.plant",
        plantc_build::Float::F32,
        false,
    )
    .expect("the model generates");
    assert_eq!(module.code, BUILT_MODULE);
}

#[test]
fn the_cli_crate_is_unchanged() {
    let output = tempfile::tempdir().expect("temp dir");
    let directory = output.path().join("drive-plant");
    let arguments = [
        "plantc",
        "generate",
        "models/drive.plant",
        "-o",
        directory.to_str().expect("UTF-8 temp path"),
    ];
    assert_eq!(
        plantc::cli::run(arguments.map(Into::into)),
        ExitCode::SUCCESS
    );
    for file in ["Cargo.toml", "src/lib.rs"] {
        let text = std::fs::read_to_string(directory.join(file)).expect("generated file");
        insta::assert_snapshot!(format!("cli_drive_{file}"), text);
    }
}
