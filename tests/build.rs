//! Generates code for every model in `models/` and makes it available to the tests.
//!
//! For each `models/*.plant` (the corpus; `models/fail/` and subdirectories are not included)
//! the model is compiled with `plantc_dsl`, and `plantc_codegen::generate` emits it in module
//! mode twice, in double and in single precision (with the opt-in `*_batch` functions, which
//! the differential tests and the dynamics bench call), into `OUT_DIR/f64/<name>.rs` and
//! `OUT_DIR/f32/<name>.rs`, where `<name>` is the model's name in snake_case. The file
//! `OUT_DIR/generated_modules.rs` then declares
//!
//! ```text
//! pub mod generated     { pub mod <name> { include!(…/f64/<name>.rs) } … }
//! pub mod generated_f32 { pub mod <name> { include!(…/f32/<name>.rs) } … }
//! ```
//!
//! which `src/lib.rs` includes. The harness does not care about the plant kind: a manipulator
//! module holds whatever `plantc_codegen` emits for it.
//!
//! For every manipulator a third module, `generated_platform::<name>`
//! (`OUT_DIR/platform/<name>.rs`), is the double-precision code with its embedded
//! `sin_cos_each` replaced by one that calls the platform's `f64::sin_cos` per angle: the
//! baseline `benches/dynamics.rs` measures the embedded routine against.
//!
//! So that adding a model adds tests, the same file defines two exported macros that call a
//! test-writing macro once per model: `for_each_chain_model!(callback)` expands to
//! `callback!(<name>, "<file>.plant", [<blocks>]);` for every chain, where `<blocks>` lists the
//! generated blocks the model has (`disturbance`, `reaction_torque`, `position`, `model`,
//! `controller`), and `for_each_manipulator_model!(callback)` to
//! `callback!(<name>, "<file>.plant");` for every manipulator, and
//! `for_each_manipulator_controller_model!(callback)` to
//! `callback!(<name>, "<file>.plant", [<controllers>]);` for every manipulator with a
//! generated controller, where `<controllers>` lists `acceleration` (`AccelerationController`)
//! and `force` (the hybrid `Controller`) as the model has them.
//!
//! The robots vendored under `tests/urdf/` are imported with `plantc_urdf` as listed in
//! [`IMPORTS`] and generated in double precision only, as `plantc_tests::imported::<name>`,
//! so the tests can compare the generated dynamics of an imported URDF with the runtime and
//! with the hand-written models (the generated code is the expensive part of the build, so
//! only what those tests call is compiled).
//!
//! A model that does not compile or generate fails the build with its rendered diagnostics;
//! warnings become `cargo:warning=` lines.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use plantc_codegen::{EmitOptions, Float};

fn main() -> ExitCode {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let models_directory = manifest.join("..").join("models");
    let out_directory = PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_default());
    for watched in [
        "../models",
        "../codegen/src",
        "../dsl/src",
        "../urdf/src",
        "urdf",
    ] {
        println!("cargo:rerun-if-changed={watched}");
    }
    match generate_all(&models_directory, &out_directory) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("{message}");
            ExitCode::FAILURE
        }
    }
}

/// Imported robots: module name, URDF under `tests/urdf/`, `--tip`, `--exclude`.
const IMPORTS: [(&str, &str, &str, &[&str]); 3] = [
    ("panda", "panda.urdf", "panda_link8", &["panda_hand"]),
    ("ur5", "ur5_robot.urdf", "tool0", &[]),
    ("kinova", "kinova.urdf", "j2s6s200_end_effector", &[]),
];

/// Imports every robot of [`IMPORTS`] and generates it into `OUT_DIR/imported/<name>.rs`;
/// returns the declarations of `pub mod imported`.
fn import_all(urdf_directory: &Path, out_directory: &Path) -> Result<String, String> {
    std::fs::create_dir_all(out_directory.join("imported")).map_err(|error| error.to_string())?;
    let mut declarations = String::from(
        "/// Code generated in double precision for the robots imported from `tests/urdf/`.\npub mod imported {\n",
    );
    for (module, file, tip, exclude) in IMPORTS {
        let shown = format!("tests/urdf/{file}");
        let source = std::fs::read_to_string(urdf_directory.join(file))
            .map_err(|error| format!("cannot read {shown}: {error}"))?;
        let options = plantc_urdf::Options {
            tip: Some(tip.to_owned()),
            exclude: exclude.iter().map(|link| (*link).to_owned()).collect(),
            ..plantc_urdf::Options::default()
        };
        let imported = plantc_urdf::import(&source, file, &options, "tests/build.rs");
        let Some(text) = imported.model else {
            return Err(plantc_dsl::diag::render(
                &imported.diagnostics,
                &shown,
                &source,
                false,
            ));
        };
        let compiled = plantc_dsl::compile(&text);
        let Some(model) = compiled.model else {
            return Err(format!("{shown}: the imported model does not compile"));
        };
        let options = EmitOptions {
            float: Float::F64,
            module: true,
            model_path: shown.clone(),
            batch: false,
        };
        let generated = plantc_codegen::generate(&model, &compiled.source_map, &options)
            .map_err(|diagnostics| plantc_dsl::diag::render(&diagnostics, &shown, &text, false))?;
        let target = out_directory.join("imported").join(format!("{module}.rs"));
        std::fs::write(&target, generated.lib_rs)
            .map_err(|error| format!("cannot write {}: {error}", target.display()))?;
        let _ = writeln!(
            declarations,
            "    /// Generated from `{shown}` imported with `--tip {tip}`."
        );
        let _ = writeln!(
            declarations,
            "    #[allow(clippy::excessive_precision, clippy::unreadable_literal)]"
        );
        let _ = writeln!(declarations, "    pub mod {module} {{");
        let _ = writeln!(
            declarations,
            "        include!(concat!(env!(\"OUT_DIR\"), \"/imported/{module}.rs\"));"
        );
        let _ = writeln!(declarations, "    }}");
    }
    declarations.push_str("}\n");
    Ok(declarations)
}

fn model_files(directory: &Path) -> Result<Vec<PathBuf>, String> {
    let entries = std::fs::read_dir(directory)
        .map_err(|error| format!("cannot list {}: {error}", directory.display()))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|entry| entry.path())
        .filter(|path| {
            path.is_file()
                && path
                    .extension()
                    .is_some_and(|extension| extension == "plant")
        })
        .collect();
    files.sort();
    Ok(files)
}

fn generate_all(models_directory: &Path, out_directory: &Path) -> Result<(), String> {
    let mut failures = String::new();
    let mut modules: Vec<String> = Vec::new();
    let mut chain_calls = String::new();
    let mut manipulator_calls = String::new();
    let mut manipulator_controller_calls = String::new();
    let mut platform_modules: Vec<String> = Vec::new();
    for float in ["f64", "f32", "platform"] {
        std::fs::create_dir_all(out_directory.join(float)).map_err(|error| error.to_string())?;
    }
    for path in model_files(models_directory)? {
        let file_name = path
            .file_name()
            .map(|name| name.to_string_lossy().into_owned())
            .unwrap_or_default();
        let shown = format!("models/{file_name}");
        let source = std::fs::read_to_string(&path)
            .map_err(|error| format!("cannot read {shown}: {error}"))?;
        let compiled = plantc_dsl::compile(&source);
        report_warnings(&compiled.diagnostics, &shown);
        let Some(model) = compiled.model else {
            failures.push_str(&plantc_dsl::diag::render(
                &compiled.diagnostics,
                &shown,
                &source,
                false,
            ));
            continue;
        };
        let module_name = plantc_codegen::emit::ident::snake_case(&model.name);
        if modules.contains(&module_name) {
            let _ = writeln!(
                failures,
                "{shown}: a second model is called `{}`",
                model.name
            );
            continue;
        }
        for (float, folder) in [(Float::F64, "f64"), (Float::F32, "f32")] {
            let options = EmitOptions {
                float,
                module: true,
                model_path: shown.clone(),
                // The differential tests and the dynamics bench call the batch functions.
                batch: true,
            };
            match plantc_codegen::generate(&model, &compiled.source_map, &options) {
                Ok(generated) => {
                    if float == Float::F64 {
                        report_warnings(&generated.warnings, &shown);
                    }
                    let target = out_directory.join(folder).join(format!("{module_name}.rs"));
                    std::fs::write(&target, &generated.lib_rs)
                        .map_err(|error| format!("cannot write {}: {error}", target.display()))?;
                    let is_arm = matches!(model.plant, plantc_dsl::ir::Plant::Manipulator(_));
                    if float == Float::F64 && is_arm {
                        let baseline = with_platform_sin_cos(&generated.lib_rs)
                            .map_err(|message| format!("{shown}: {message}"))?;
                        let target = out_directory
                            .join("platform")
                            .join(format!("{module_name}.rs"));
                        std::fs::write(&target, baseline).map_err(|error| {
                            format!("cannot write {}: {error}", target.display())
                        })?;
                        platform_modules.push(module_name.clone());
                    }
                }
                Err(diagnostics) => {
                    failures.push_str(&plantc_dsl::diag::render(
                        &diagnostics,
                        &shown,
                        &source,
                        false,
                    ));
                }
            }
        }
        match &model.plant {
            plantc_dsl::ir::Plant::Chain(chain) => {
                let observers = &chain.observers;
                let blocks: Vec<&str> = [
                    (observers.disturbance.is_some(), "disturbance"),
                    (observers.reaction_torque.is_some(), "reaction_torque"),
                    (observers.position.is_some(), "position"),
                    (observers.model.is_some(), "model"),
                    (chain.pid.is_some(), "controller"),
                ]
                .into_iter()
                .filter_map(|(present, name)| present.then_some(name))
                .collect();
                let _ = writeln!(
                    chain_calls,
                    "        $callback!({module_name}, \"{file_name}\", [{}]);",
                    blocks.join(", ")
                );
            }
            plantc_dsl::ir::Plant::Manipulator(arm) => {
                let _ = writeln!(
                    manipulator_calls,
                    "        $callback!({module_name}, \"{file_name}\");"
                );
                let controllers: Vec<&str> = [
                    (
                        arm.acceleration.is_some() && arm.observers.disturbance.is_some(),
                        "acceleration",
                    ),
                    (arm.force.is_some(), "force"),
                ]
                .into_iter()
                .filter_map(|(present, name)| present.then_some(name))
                .collect();
                if !controllers.is_empty() {
                    let _ = writeln!(
                        manipulator_controller_calls,
                        "        $callback!({module_name}, \"{file_name}\", [{}]);",
                        controllers.join(", ")
                    );
                }
            }
        }
        modules.push(module_name);
    }
    if !failures.is_empty() {
        return Err(format!(
            "plantc-tests: models in models/ do not generate:\n{failures}"
        ));
    }
    let mut declarations = String::new();
    for (parent, folder, description, members) in [
        (
            "generated",
            "f64",
            "Code generated in double precision for every model in `models/`.",
            &modules,
        ),
        (
            "generated_f32",
            "f32",
            "Code generated in single precision for every model in `models/`.",
            &modules,
        ),
        (
            "generated_platform",
            "platform",
            "The double-precision code of every manipulator in `models/`, calling the \
             platform's `f64::sin_cos` instead of the embedded routine (a benchmark baseline).",
            &platform_modules,
        ),
    ] {
        let _ = writeln!(declarations, "/// {description}");
        if parent == "generated_platform" {
            let _ = writeln!(declarations, "#[allow(dead_code)]");
        }
        let _ = writeln!(declarations, "pub mod {parent} {{");
        for module in members {
            let _ = writeln!(declarations, "    /// Generated from the model `{module}`.");
            let _ = writeln!(
                declarations,
                "    #[allow(clippy::excessive_precision, clippy::unreadable_literal)]"
            );
            let _ = writeln!(declarations, "    pub mod {module} {{");
            let _ = writeln!(
                declarations,
                "        include!(concat!(env!(\"OUT_DIR\"), \"/{folder}/{module}.rs\"));"
            );
            let _ = writeln!(declarations, "    }}");
        }
        let _ = writeln!(declarations, "}}");
    }
    for (name, calls, shape) in [
        (
            "for_each_chain_model",
            &chain_calls,
            "`$callback!(<module>, \"<file>.plant\", [<blocks>]);`",
        ),
        (
            "for_each_manipulator_model",
            &manipulator_calls,
            "`$callback!(<module>, \"<file>.plant\");`",
        ),
        (
            "for_each_manipulator_controller_model",
            &manipulator_controller_calls,
            "`$callback!(<module>, \"<file>.plant\", [<controllers>]);`",
        ),
    ] {
        let _ = writeln!(
            declarations,
            "/// Expands to {shape} once per model of this kind in `models/`."
        );
        let _ = writeln!(declarations, "#[macro_export]");
        let _ = writeln!(declarations, "macro_rules! {name} {{");
        let _ = writeln!(declarations, "    ($callback:ident) => {{");
        declarations.push_str(calls);
        let _ = writeln!(declarations, "    }};");
        let _ = writeln!(declarations, "}}");
    }
    declarations.push_str(&import_all(
        &models_directory.join("../tests/urdf"),
        out_directory,
    )?);
    let target = out_directory.join("generated_modules.rs");
    std::fs::write(&target, declarations)
        .map_err(|error| format!("cannot write {}: {error}", target.display()))
}

/// The header of the embedded routine's definition in generated double-precision code.
const EMBEDDED_SIN_COS: &str =
    "fn sin_cos_each<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {";

/// `lib_rs` with its embedded `sin_cos_each` renamed (and unused) and a platform one added.
fn with_platform_sin_cos(lib_rs: &str) -> Result<String, String> {
    if lib_rs.matches(EMBEDDED_SIN_COS).count() != 1 {
        return Err(format!(
            "the generated code does not define `{EMBEDDED_SIN_COS}` exactly once"
        ));
    }
    // The renamed routine is unused; the module declaration allows that.
    let renamed = lib_rs.replacen(
        EMBEDDED_SIN_COS,
        &EMBEDDED_SIN_COS.replace("sin_cos_each", "sin_cos_embedded"),
        1,
    );
    Ok(format!(
        "{renamed}\n/// The platform's sine and cosine, one angle at a time.\n\
         #[inline]\n{EMBEDDED_SIN_COS}\n    let sines_cosines = x.map(f64::sin_cos);\n    \
         (sines_cosines.map(|pair| pair.0), sines_cosines.map(|pair| pair.1))\n}}\n"
    ))
}

fn report_warnings(diagnostics: &[plantc_dsl::Diagnostic], shown: &str) {
    for diagnostic in diagnostics
        .iter()
        .filter(|diagnostic| !diagnostic.is_error())
    {
        println!(
            "cargo:warning={shown}: {} [{}]",
            diagnostic.message, diagnostic.code
        );
    }
}
