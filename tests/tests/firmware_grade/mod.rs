//! The firmware-grade claims about generated code, each proven for every model in
//! `models/*.plant` (chains and manipulators) in both precisions.
//!
//! In: the model corpus, compiled with `plantc_dsl::compile` and emitted in crate mode with
//! `plantc_codegen::generate` under the model path `models/<file>`. Out: pass or a failure that
//! names the model, the precision and the offending text or symbol.
//!
//! # No panic path, proven at link time
//!
//! Each generated crate is written to a temporary directory; beside it a `#![no_std]` `cdylib`
//! wrapper crate (path dependency on the generated crate) exports one `extern "C"` function per
//! public function and method of the generated API. The wrapper is produced from the generated
//! `lib.rs` itself, parsed with `syn`: every `pub fn`, every `pub fn` of an inherent `impl` of a
//! public type and every method of a trait `impl` on a public type gets an export taking the
//! receiver, every argument (with the generated signature's own types) and an out-pointer for
//! the result, so all inputs arrive through arguments and pointers and nothing can be
//! constant-folded, and every result is stored through a pointer and cannot be discarded. A
//! public function the generator cannot wrap (generic, `async`, `unsafe`) fails the test rather
//! than being skipped, so the wrapper follows the generated API as it grows.
//!
//! The wrappers are the members of one cargo workspace (a model's two precisions are two
//! packages, `<model>-plant` and `<model>-plant-f32`), built with one `cargo build --release`:
//! `panic = "abort"`, `opt-level = 3`, `lto = true`,
//! `codegen-units = 1`, `overflow-checks = true` (stricter than the default release profile:
//! firmware often keeps overflow checks, and the claim must hold there too), `strip = "none"`.
//! Each wrapper's panic handler loops and is `#[inline(never)]`.
//!
//! Why the check is sound. A panic in `core` or in generated code reaches the panic handler
//! only through one of `core`'s panic entry points (`core::panicking::panic_fmt`,
//! `panic_bounds_check`, `panic_const_*`, `core::slice::index::slice_index_fail`,
//! `core::option::unwrap_failed`, …), all `#[inline(never)]` and `#[cold]` in the prebuilt
//! `core`; the entry point calls the handler. Fat LTO keeps only code reachable from the
//! exported functions (a `cdylib` exports nothing else), so
//!
//! * a panic path reachable from an export keeps its entry point as a function, and calls the
//!   handler, which, being `#[inline(never)]`, keeps its own symbol
//!   (`__rustc::rust_begin_unwind`): absence of both proves absence of the path;
//! * the converse can only err on the safe side: a symbol present but unreachable would fail
//!   the test, never pass it.
//!
//! The test therefore asserts that no symbol of the library (mangled or demangled, as `nm`
//! lists them) contains `panic`, `rust_begin_unwind`, `unwrap_failed`, `expect_failed`,
//! `_fail` or `slice_index`. Without `#[inline(never)]` on the handler, absence of the handler
//! symbol alone is vacuous: LTO inlines the handler into `panic_fmt` and its symbol disappears
//! even while a panic path is live (observed with rustc 1.95); the `core` entry points still
//! betray such a path, and the handler symbol becomes a second, independent witness only
//! because of `#[inline(never)]`.
//!
//! The check is shown not to be vacuous: fixture crates, each the generated two-link-arm crate
//! plus one documented public function that panics on some input (a slice indexed with a
//! runtime index, a runtime sub-slice range, `Option::unwrap` on a runtime search, an integer
//! division by a runtime divisor, an integer addition under overflow checks), go through the
//! same wrapper generator, workspace, profile and check, which must report both the handler
//! symbol and a `core` entry point for each of them. Every library must also export every
//! function the generator wrapped, so an empty library cannot pass. `nm` (binutils) is
//! required: without it the test fails with a message saying so.
//!
//! The claim is exactly "no panic path survives optimisation at this profile on this target":
//! a debug build may keep bounds and overflow checks that LLVM proves dead here.
//!
//! # No allocation, no `std`, no `unsafe`, documented
//!
//! The generated `lib.rs` carries `#![no_std]`, `#![forbid(unsafe_code)]` and
//! `#![deny(missing_docs)]` as inner attributes (so an undocumented public item or an `unsafe`
//! block fails the build, which the wrapper build performs with `-D warnings`); its token
//! stream (comments and doc strings excluded) holds no identifier `std`, `alloc` or `unsafe`
//! and no `extern crate`; its `Cargo.toml` declares no dependency a default build compiles
//! (an `optional = true` one, such as `libm` behind a feature, is allowed). Building the crate
//! for the wrappers, under its own `#![no_std]`, also proves it calls no floating-point
//! function `core` lacks (`f64::sin` and friends live in `std`).
//!
//! # Single precision is single precision
//!
//! A crate generated with `--float f32` (with or without `--batch`) contains no double-precision construct: its tokens
//! hold no identifier `f64` (type, cast `as f64`, path such as `core::f64::consts`) and no
//! float literal without the `_f32` suffix (an unsuffixed literal may be inferred as `f64`).
//! Without those no expression can have type `f64`, so the crate computes in `f32` from end to
//! end and a single-precision FPU (Cortex-M4F) runs it without software floating point. The
//! test also shows that the check catches each of those constructs.
//!
//! # Deterministic
//!
//! Two generations in one process are byte-identical; a second process (this test binary run
//! again, in an empty temporary working directory, with another time zone and locale and a
//! fresh hash seed) generates the same bytes; the output contains no absolute path (the
//! workspace, the working directory, the temporary and home directories) and no date- or
//! time-of-day-like text, and its header names the model by the path it was given.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use plantc_codegen::{EmitOptions, Float, Generated};

/// Both precisions, with the name used in directory and crate names.
const PRECISIONS: [(Float, &str); 2] = [(Float::F64, "f64"), (Float::F32, "f32")];

/// Environment variable that turns [`determinism_child_process_entry_point`] into the child
/// process of the cross-process determinism check: it names the file to write the corpus to.
const CHILD_OUTPUT_VARIABLE: &str = "PLANTC_FIRMWARE_GRADE_DETERMINISM_OUTPUT";

/// Fragments no symbol of a wrapper library may contain (see the module docs).
const PANIC_SYMBOL_FRAGMENTS: [&str; 6] = [
    "panic",
    "rust_begin_unwind",
    "unwrap_failed",
    "expect_failed",
    "_fail",
    "slice_index",
];

/// One model of the corpus generated in one precision.
struct GeneratedModel {
    /// File name in `models/`, e.g. `three-inertia.plant`.
    model_file_name: String,
    /// `f64` or `f32`.
    precision_name: &'static str,
    /// What `plantc_codegen::generate` returned.
    generated: Generated,
}

impl GeneratedModel {
    /// A directory and crate-name-safe label, e.g. `three-inertia-f32`.
    fn label(&self) -> String {
        let stem = self.model_file_name.trim_end_matches(".plant");
        format!("{stem}-{}", self.precision_name)
    }
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the tests crate lives in the workspace")
        .to_path_buf()
}

/// File names of `models/*.plant`, sorted (subdirectories such as `fail/` are not included).
fn corpus_model_file_names() -> Vec<String> {
    let directory = workspace_root().join("models");
    let mut names: Vec<String> = std::fs::read_dir(&directory)
        .unwrap_or_else(|error| panic!("cannot list {}: {error}", directory.display()))
        .filter_map(Result::ok)
        .map(|entry| entry.path())
        .filter(|path| path.is_file() && path.extension().is_some_and(|ext| ext == "plant"))
        .filter_map(|path| Some(path.file_name()?.to_string_lossy().into_owned()))
        .collect();
    names.sort();
    assert!(
        names.len() >= 2,
        "the corpus in {} is unexpectedly small: {names:?}",
        directory.display()
    );
    names
}

fn generate_model(model_file_name: &str, float: Float, batch: bool) -> Generated {
    let text = std::fs::read_to_string(workspace_root().join("models").join(model_file_name))
        .unwrap_or_else(|error| panic!("{model_file_name}: {error}"));
    let compiled = plantc_dsl::compile(&text);
    let model_path = format!("models/{model_file_name}");
    let Some(model) = compiled.model else {
        panic!(
            "{model_file_name} does not compile:\n{}",
            plantc_dsl::diag::render(&compiled.diagnostics, &model_path, &text, false)
        );
    };
    let options = EmitOptions {
        float,
        module: false,
        model_path: model_path.clone(),
        batch,
    };
    plantc_codegen::generate(&model, &compiled.source_map, &options).unwrap_or_else(|errors| {
        panic!(
            "{model_file_name} does not generate:\n{}",
            plantc_dsl::diag::render(&errors, &model_path, &text, false)
        )
    })
}

/// Every corpus model in both precisions, in a fixed order.
fn generate_corpus() -> Vec<GeneratedModel> {
    let mut corpus = Vec::new();
    for model_file_name in corpus_model_file_names() {
        for (float, precision_name) in PRECISIONS {
            let generated = generate_model(&model_file_name, float, false);
            corpus.push(GeneratedModel {
                model_file_name: model_file_name.clone(),
                precision_name,
                generated,
            });
        }
    }
    corpus
}

/// [`generate_corpus`], once per test process (generation is deterministic, which the
/// determinism tests below check against fresh generations).
fn corpus() -> &'static [GeneratedModel] {
    static CORPUS: std::sync::OnceLock<Vec<GeneratedModel>> = std::sync::OnceLock::new();
    CORPUS.get_or_init(generate_corpus)
}

/// The corpus as one text, every file delimited by its label and byte length, for comparing
/// generations byte for byte.
fn serialise_corpus(corpus: &[GeneratedModel]) -> String {
    let mut text = String::new();
    for entry in corpus {
        let generated = &entry.generated;
        for (file, contents) in [
            ("package name", &generated.package_name),
            ("src/lib.rs", &generated.lib_rs),
            ("Cargo.toml", &generated.cargo_toml),
            ("README.md", &generated.readme),
        ] {
            let _ = writeln!(text, "=== {} {file} {}", entry.label(), contents.len());
            text.push_str(contents);
            text.push('\n');
        }
    }
    text
}

/// Source-level checks of a generated crate: crate attributes, identifiers, dependencies.
mod source_checks;

/// The wrapper generator: `extern "C"` exports for every public function of a generated API.
mod wrapper;

/// Writes the generated crates and their wrappers, builds them once, inspects the libraries.
mod link_check;

#[test]
fn generated_crates_are_no_std_allocation_free_unsafe_free_and_documented() {
    for entry in corpus() {
        let label = entry.label();
        let problems = source_checks::firmware_source_problems(&entry.generated);
        assert!(
            problems.is_empty(),
            "{label}: the generated crate is not firmware-grade:\n  {}",
            problems.join("\n  ")
        );
    }
}

/// A single-precision crate holds no double-precision arithmetic: no `f64` type, cast or
/// path and no float literal that could be inferred as `f64`, so a target with a
/// single-precision FPU only (Cortex-M4F) runs it without software floating point.
#[test]
fn single_precision_crates_contain_no_double_precision() {
    let mut checked = 0;
    for entry in corpus()
        .iter()
        .filter(|entry| entry.precision_name == "f32")
    {
        let problems = source_checks::double_precision_problems(&entry.generated.lib_rs);
        assert!(
            problems.is_empty(),
            "{}: double precision in a single-precision crate:\n  {}",
            entry.label(),
            problems.join("\n  ")
        );
        checked += 1;
    }
    // The opt-in batch functions too.
    for model_file_name in corpus_model_file_names() {
        let generated = generate_model(&model_file_name, Float::F32, true);
        let problems = source_checks::double_precision_problems(&generated.lib_rs);
        assert!(
            problems.is_empty(),
            "{model_file_name} with batch functions: double precision in a single-precision \
             crate:\n  {}",
            problems.join("\n  ")
        );
        checked += usize::from(generated.lib_rs.contains("_batch("));
    }
    assert!(
        checked >= 4,
        "the corpus has single-precision crates, with and without batch functions, to check"
    );
    // The check sees each way double precision can enter.
    for (code, what) in [
        ("fn f(x: f32) -> f32 { (x as f64) as f32 }", "a cast"),
        (
            "fn f(x: f32) -> f32 { x * 1.5_f64 as f32 }",
            "a suffixed literal",
        ),
        (
            "fn f() -> f32 { let half = 0.5; half as f32 }",
            "an unsuffixed literal",
        ),
        (
            "fn f() -> f32 { let big = 1e3; big as f32 }",
            "an exponent literal",
        ),
        ("fn f() -> f32 { ::core::f64::consts::PI as f32 }", "a path"),
        (
            "fn f() -> f32 { 2f64 as f32 }",
            "an integer-looking literal",
        ),
    ] {
        assert!(
            !source_checks::double_precision_problems(code).is_empty(),
            "the check misses {what}: {code}"
        );
    }
    assert!(
        source_checks::double_precision_problems(
            "/// 0.5 in a doc, f64 in prose\nfn f(x: f32) -> f32 { x * 0.5_f32 + 2e-3_f32 + (0x7f as f32) }"
        )
        .is_empty()
    );
}

#[test]
fn generation_is_byte_identical_within_a_process_and_free_of_paths_and_timestamps() {
    let second = generate_corpus();
    assert_eq!(corpus().len(), second.len());
    for (one, other) in corpus().iter().zip(&second) {
        assert_eq!(one.label(), other.label());
        assert!(
            one.generated == other.generated,
            "{}: two generations differ",
            one.label()
        );
    }
    let mut forbidden_paths = vec![
        workspace_root().to_string_lossy().into_owned(),
        std::env::temp_dir().to_string_lossy().into_owned(),
    ];
    if let Ok(working_directory) = std::env::current_dir() {
        forbidden_paths.push(working_directory.to_string_lossy().into_owned());
    }
    if let Some(home) = std::env::var_os("HOME") {
        forbidden_paths.push(home.to_string_lossy().into_owned());
    }
    forbidden_paths.retain(|path| path.len() > 1);
    for entry in corpus() {
        let generated = &entry.generated;
        let header = format!(
            "// @generated by plantc {} from models/{}. Do not edit.\n",
            plantc_codegen::assemble::PLANTC_VERSION,
            entry.model_file_name
        );
        assert!(
            generated.lib_rs.starts_with(&header),
            "{}: the header is not {header:?}",
            entry.label()
        );
        for (file, contents) in [
            ("src/lib.rs", &generated.lib_rs),
            ("Cargo.toml", &generated.cargo_toml),
            ("README.md", &generated.readme),
        ] {
            for path in &forbidden_paths {
                assert!(
                    !contents.contains(path.as_str()),
                    "{} {file} contains the machine path {path}",
                    entry.label()
                );
            }
            if let Some(stamp) = source_checks::first_timestamp_like_text(contents) {
                panic!(
                    "{} {file} contains timestamp-like text {stamp:?}",
                    entry.label()
                );
            }
        }
    }
}

/// The other half of [`generation_is_identical_in_another_process_and_working_directory`]:
/// when [`CHILD_OUTPUT_VARIABLE`] is set, generates the corpus and writes it to that file.
/// In an ordinary test run the variable is unset and this test does nothing.
#[test]
fn determinism_child_process_entry_point() {
    let Some(output) = std::env::var_os(CHILD_OUTPUT_VARIABLE) else {
        return;
    };
    std::fs::write(&output, serialise_corpus(&generate_corpus()))
        .unwrap_or_else(|error| panic!("cannot write {}: {error}", Path::new(&output).display()));
}

/// The test name of [`determinism_child_process_entry_point`] as the test harness knows it:
/// its module path without the crate's name.
fn child_test_name() -> String {
    let module = module_path!()
        .split_once("::")
        .map_or("", |(_, below_crate)| below_crate);
    format!("{module}::determinism_child_process_entry_point")
}

#[test]
fn generation_is_identical_in_another_process_and_working_directory() {
    let scratch = tempfile::tempdir().expect("temp dir");
    let working_directory = scratch.path().join("elsewhere");
    std::fs::create_dir_all(&working_directory).expect("mkdir");
    let output = scratch.path().join("corpus.txt");
    let this_test_binary = std::env::current_exe().expect("the test binary's path");
    let child = Command::new(this_test_binary)
        .args(["--exact", &child_test_name(), "--test-threads=1"])
        .current_dir(&working_directory)
        .env(CHILD_OUTPUT_VARIABLE, &output)
        .env("TZ", "Pacific/Kiritimati")
        .env("LC_ALL", "de_DE.UTF-8")
        .env("SOURCE_DATE_EPOCH", "0")
        .output()
        .expect("the test binary runs again");
    assert!(
        child.status.success(),
        "the child process failed:\n{}\n{}",
        String::from_utf8_lossy(&child.stdout),
        String::from_utf8_lossy(&child.stderr)
    );
    let from_child = std::fs::read_to_string(&output).expect("the child wrote the corpus");
    let here = serialise_corpus(corpus());
    assert!(
        from_child == here,
        "generation differs between processes and working directories (first difference at \
         byte {})",
        from_child
            .bytes()
            .zip(here.bytes())
            .position(|(a, b)| a != b)
            .unwrap_or(from_child.len().min(here.len()))
    );
}

#[test]
fn no_panic_path_survives_link_time_optimisation_of_any_generated_crate() {
    let started = Instant::now();
    let scratch = tempfile::tempdir().expect("temp dir");
    let report = link_check::build_and_inspect(scratch.path(), corpus());
    println!(
        "firmware_grade: {} wrapper libraries ({} exported calls) and {} panicking fixtures \
         built and inspected in {:.1} s",
        report.wrappers_checked,
        report.exported_calls,
        report.fixtures_checked,
        started.elapsed().as_secs_f64()
    );
}

/// The wrapper generator itself: every public function and method of a small API is exported,
/// `Self` is resolved, results go through an out-pointer, and a generic function is refused.
#[test]
fn the_wrapper_generator_covers_every_public_function_and_refuses_what_it_cannot_wrap() {
    let api = r"
        pub const N: usize = 2;
        pub struct Observer { state: f64 }
        struct Private;
        impl Private { pub fn hidden() -> f64 { 0.0 } }
        impl Observer {
            pub const fn new() -> Self { Self { state: 0.0 } }
            pub fn step(&mut self, input: f64) -> [f64; N] { [input, self.state] }
            fn private_method(&self) {}
        }
        impl ::core::default::Default for Observer { fn default() -> Self { Self::new() } }
        pub fn pose(q: &[f64; N]) -> ([f64; 3], [[f64; 3]; 3]) { todo!() }
        fn private_free() {}
    ";
    let wrapper = wrapper::wrapper_source(api).expect("wraps");
    assert_eq!(
        wrapper.exported_functions,
        [
            "firmware_grade_observer_new",
            "firmware_grade_observer_step",
            "firmware_grade_observer_as_default_default",
            "firmware_grade_pose",
        ]
    );
    let compact: String = wrapper.source.split_whitespace().collect();
    assert!(
        compact.contains("out:&mutObserver){*out=Observer::new();}"),
        "{compact}"
    );
    assert!(
        compact.contains("(state:&mutObserver,argument_0:f64,out:&mut[f64;N])"),
        "{compact}"
    );
    assert!(compact.contains("<Observeras::core::default::Default>::default()"));
    assert!(
        compact.contains("out:&mut([f64;3],[[f64;3];3])"),
        "{compact}"
    );
    assert!(!compact.contains("hidden") && !compact.contains("private_method"));
    let refused = wrapper::wrapper_source("pub fn generic<T>(value: T) -> T { value }");
    assert!(refused.is_err_and(|message| message.contains("generic")));
}

/// The source checks are not vacuous: each mutation of a real generated crate that breaks a
/// claim is reported, prose in doc comments is not code, and timestamps are recognised.
#[test]
fn the_source_checks_detect_every_violation_they_claim_to() {
    let good = generate_model("two-link-arm.plant", Float::F64, false);
    assert_eq!(
        source_checks::firmware_source_problems(&good),
        Vec::<String>::new()
    );
    let problems_of = |lib_rs: String, cargo_toml: &str| {
        let mutated = Generated {
            lib_rs,
            cargo_toml: cargo_toml.to_owned(),
            ..good.clone()
        };
        source_checks::firmware_source_problems(&mutated)
    };
    let appended = |code: &str| format!("{}\n{code}\n", good.lib_rs);
    for (lib_rs, expected) in [
        (good.lib_rs.replace("#![no_std]\n", ""), "#![no_std]"),
        (
            good.lib_rs.replace("#![forbid(unsafe_code)]\n", ""),
            "unsafe_code",
        ),
        (
            good.lib_rs.replace("#![deny(missing_docs)]\n", ""),
            "missing_docs",
        ),
        (appended("extern crate alloc;"), "extern crate"),
        (appended("use alloc::vec::Vec;"), "`alloc`"),
        (
            appended("fn f() -> ::std::string::String { todo!() }"),
            "`std`",
        ),
        (
            appended("fn g(p: *const u8) -> u8 { unsafe { *p } }"),
            "`unsafe`",
        ),
    ] {
        let problems = problems_of(lib_rs, &good.cargo_toml);
        assert!(
            problems.iter().any(|problem| problem.contains(expected)),
            "{expected} not reported: {problems:?}"
        );
    }
    let prose = appended(
        "/// Unlike `std::f64::sin`, no `alloc::` and nothing `unsafe`.\npub const X: u8 = 0;",
    );
    assert_eq!(problems_of(prose, &good.cargo_toml), Vec::<String>::new());
    let with_dependency = good
        .cargo_toml
        .replace("[dependencies]\n", "[dependencies]\nheapless = \"0.8\"\n");
    let problems = problems_of(good.lib_rs.clone(), &with_dependency);
    assert!(
        problems.iter().any(|problem| problem.contains("heapless")),
        "{problems:?}"
    );
    let optional = good.cargo_toml.replace(
        "[dependencies]\n",
        "[dependencies]\nlibm = { version = \"0.2\", optional = true }\n",
    );
    assert_eq!(
        problems_of(good.lib_rs.clone(), &optional),
        Vec::<String>::new()
    );
    let build_dependency = format!("{}\n[build-dependencies]\n", good.cargo_toml);
    let problems = problems_of(good.lib_rs.clone(), &build_dependency);
    assert!(
        problems
            .iter()
            .any(|problem| problem.contains("build-dependencies")),
        "{problems:?}"
    );

    let stamp = source_checks::first_timestamp_like_text;
    assert_eq!(stamp("built on 2026-12-12 at 07:03:09"), Some("2026-12-12"));
    assert_eq!(stamp("built at 07:03:09 UTC"), Some("07:03:09"));
    assert_eq!(
        stamp("SAMPLE_TIME: f64 = 0.001_f64; 1e-3; IEEE RA-L 2019; [[f64; 3]; 3]"),
        None
    );
}
