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
//! The wrappers of one precision are the members of one cargo workspace, built with one
//! `cargo build --release` (two workspaces, because a model's two precisions are two packages of
//! one name, which one lock file cannot hold; one shared target directory): `panic = "abort"`, `opt-level = 3`, `lto = true`,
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

fn generate_model(model_file_name: &str, float: Float) -> Generated {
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
            let generated = generate_model(&model_file_name, float);
            corpus.push(GeneratedModel {
                model_file_name: model_file_name.clone(),
                precision_name,
                generated,
            });
        }
    }
    corpus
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
mod source_checks {
    use plantc_codegen::Generated;
    use proc_macro2::{TokenStream, TokenTree};

    /// Every way `generated` falls short of the source-level claims (see the module docs);
    /// empty when it meets them all.
    pub fn firmware_source_problems(generated: &Generated) -> Vec<String> {
        let mut problems = Vec::new();
        let trimmed_lines: Vec<&str> = generated.lib_rs.lines().map(str::trim).collect();
        for attribute in [
            "#![no_std]",
            "#![forbid(unsafe_code)]",
            "#![deny(missing_docs)]",
        ] {
            if !trimmed_lines.contains(&attribute) {
                problems.push(format!("the crate attribute `{attribute}` is missing"));
            }
        }
        match generated.lib_rs.parse::<TokenStream>() {
            Err(error) => problems.push(format!("src/lib.rs does not tokenise: {error}")),
            Ok(tokens) => {
                let mut identifiers = Vec::new();
                collect_identifiers(tokens, &mut identifiers);
                for forbidden in ["std", "alloc", "unsafe"] {
                    if identifiers.iter().any(|identifier| identifier == forbidden) {
                        problems.push(format!("the code names `{forbidden}`"));
                    }
                }
                if identifiers
                    .windows(2)
                    .any(|pair| pair[0] == "extern" && pair[1] == "crate")
                {
                    problems.push("the code has an `extern crate`".to_owned());
                }
            }
        }
        problems.extend(dependency_problems(&generated.cargo_toml));
        problems
    }

    /// Identifiers of `tokens`, in order, descending into groups. Comments and doc strings
    /// are not identifiers (doc comments become string literals), so prose cannot trip this.
    fn collect_identifiers(tokens: TokenStream, identifiers: &mut Vec<String>) {
        for token in tokens {
            match token {
                TokenTree::Ident(identifier) => identifiers.push(identifier.to_string()),
                TokenTree::Group(group) => collect_identifiers(group.stream(), identifiers),
                TokenTree::Punct(_) | TokenTree::Literal(_) => {}
            }
        }
    }

    /// A dependency that a default build compiles: a line of `[dependencies]` that is not
    /// `optional = true` (the issue allows `libm` behind a feature), or any other dependency
    /// table.
    fn dependency_problems(cargo_toml: &str) -> Vec<String> {
        let mut problems = Vec::new();
        let mut in_dependencies = false;
        for line in cargo_toml.lines().map(str::trim) {
            if line.starts_with('[') {
                in_dependencies = line == "[dependencies]";
                if !in_dependencies && line.contains("dependencies") {
                    problems.push(format!("Cargo.toml has the table {line}"));
                }
            } else if in_dependencies
                && !line.is_empty()
                && !line.starts_with('#')
                && !line.replace(' ', "").contains("optional=true")
            {
                problems.push(format!("Cargo.toml declares the dependency `{line}`"));
            }
        }
        problems
    }

    /// The first date-like (`dddd-dd-dd`) or time-of-day-like (`dd:dd:dd`) text in `text`.
    pub fn first_timestamp_like_text(text: &str) -> Option<&str> {
        let bytes = text.as_bytes();
        (0..bytes.len()).find_map(|start| {
            ["dddd-dd-dd", "dd:dd:dd"].iter().find_map(|pattern| {
                let pattern = pattern.as_bytes();
                let candidate = bytes.get(start..start + pattern.len())?;
                let matches = pattern.iter().zip(candidate).all(|(&want, &have)| {
                    if want == b'd' {
                        have.is_ascii_digit()
                    } else {
                        want == have
                    }
                });
                // The match is ASCII, so both ends are character boundaries.
                matches.then(|| &text[start..start + pattern.len()])
            })
        })
    }
}

/// The wrapper generator: `extern "C"` exports for every public function of a generated API.
mod wrapper {
    use std::fmt::Write as _;

    use quote::ToTokens;
    use syn::{FnArg, ImplItem, Item, ReturnType, Signature, Type, Visibility};

    /// Export functions for one generated `lib.rs`, to be placed in a crate that has
    /// `use generated::*;` in scope.
    pub struct WrapperSource {
        /// The `#[unsafe(no_mangle)] pub extern "C" fn …` items.
        pub source: String,
        /// Their symbol names, in source order.
        pub exported_functions: Vec<String>,
    }

    /// Exports for every `pub fn`, every `pub fn` of an inherent `impl` of a public type and
    /// every method of a trait `impl` on a public type in `lib_rs`. Errors name a public
    /// function that cannot be wrapped (generic, `async`, `unsafe`, `impl Trait` argument).
    pub fn wrapper_source(lib_rs: &str) -> Result<WrapperSource, String> {
        let file = syn::parse_file(lib_rs).map_err(|error| format!("does not parse: {error}"))?;
        let public_types: Vec<String> = file
            .items
            .iter()
            .filter_map(|item| match item {
                Item::Struct(structure) if is_public(&structure.vis) => {
                    Some(structure.ident.to_string())
                }
                Item::Enum(enumeration) if is_public(&enumeration.vis) => {
                    Some(enumeration.ident.to_string())
                }
                _ => None,
            })
            .collect();
        let mut wrapper = WrapperSource {
            source: String::new(),
            exported_functions: Vec::new(),
        };
        for item in &file.items {
            match item {
                Item::Fn(function) if is_public(&function.vis) => {
                    let name = function.sig.ident.to_string();
                    let export = format!("firmware_grade_{name}");
                    push_export(&mut wrapper, &export, &function.sig, &name, None)?;
                }
                Item::Impl(implementation) => {
                    let Type::Path(self_path) = &*implementation.self_ty else {
                        continue;
                    };
                    let Some(type_name) = self_path.path.get_ident().map(ToString::to_string)
                    else {
                        continue;
                    };
                    if !public_types.contains(&type_name) {
                        continue;
                    }
                    if !implementation.generics.params.is_empty() {
                        return Err(format!("the impl block of `{type_name}` is generic"));
                    }
                    let type_snake = snake_case(&type_name);
                    let trait_path = implementation.trait_.as_ref().map(|(_, path, _)| path);
                    for impl_item in &implementation.items {
                        let ImplItem::Fn(method) = impl_item else {
                            continue;
                        };
                        let method_name = method.sig.ident.to_string();
                        let (export, callee) = match trait_path {
                            None if !is_public(&method.vis) => continue,
                            None => (
                                format!("firmware_grade_{type_snake}_{method_name}"),
                                format!("{type_name}::{method_name}"),
                            ),
                            Some(path) => {
                                let trait_snake = path
                                    .segments
                                    .last()
                                    .map(|segment| snake_case(&segment.ident.to_string()))
                                    .unwrap_or_default();
                                (
                                    format!(
                                        "firmware_grade_{type_snake}_as_{trait_snake}_{method_name}"
                                    ),
                                    format!(
                                        "<{type_name} as {}>::{method_name}",
                                        path.to_token_stream()
                                    ),
                                )
                            }
                        };
                        push_export(
                            &mut wrapper,
                            &export,
                            &method.sig,
                            &callee,
                            Some(&type_name),
                        )?;
                    }
                }
                _ => {}
            }
        }
        Ok(wrapper)
    }

    fn is_public(visibility: &Visibility) -> bool {
        matches!(visibility, Visibility::Public(_))
    }

    /// Appends the export `export` that calls `callee` with the signature `signature`; the
    /// receiver becomes `state`, argument `i` becomes `argument_i` (same type), and a result
    /// is written through `out: &mut Result` (a result holding a reference goes to
    /// `core::hint::black_box` instead, which the optimiser cannot see through either).
    fn push_export(
        wrapper: &mut WrapperSource,
        export: &str,
        signature: &Signature,
        callee: &str,
        self_type: Option<&str>,
    ) -> Result<(), String> {
        let name = &signature.ident;
        if !signature.generics.params.is_empty() {
            return Err(format!(
                "`{name}` is generic; no wrapper without choosing types"
            ));
        }
        if signature.asyncness.is_some()
            || signature.unsafety.is_some()
            || signature.variadic.is_some()
            || signature.abi.is_some()
        {
            return Err(format!("`{name}` is async, unsafe, variadic or foreign"));
        }
        let resolve = |tokens: &dyn ToTokens| {
            let text = tokens.to_token_stream().to_string();
            match self_type {
                Some(type_name) => replace_identifier(&text, "Self", type_name),
                None => text,
            }
        };
        let mut parameters = Vec::new();
        let mut arguments = Vec::new();
        let mut typed_arguments = 0_usize;
        for input in &signature.inputs {
            match input {
                FnArg::Receiver(receiver) => {
                    parameters.push(format!("state: {}", resolve(&receiver.ty)));
                    arguments.push("state".to_owned());
                }
                FnArg::Typed(typed) => {
                    let parameter_type = resolve(&typed.ty);
                    if has_identifier(&parameter_type, "impl") {
                        return Err(format!("`{name}` takes an `impl Trait` argument"));
                    }
                    let argument = format!("argument_{typed_arguments}");
                    typed_arguments += 1;
                    parameters.push(format!("{argument}: {parameter_type}"));
                    arguments.push(argument);
                }
            }
        }
        let call = format!("{callee}({})", arguments.join(", "));
        let body = match &signature.output {
            ReturnType::Default => format!("{call};"),
            ReturnType::Type(_, result) if matches!(**result, Type::Never(_)) => call,
            ReturnType::Type(_, result) => {
                let result_type = resolve(result);
                if result_type.contains('&') {
                    format!("::core::hint::black_box({call});")
                } else {
                    parameters.push(format!("out: &mut {result_type}"));
                    format!("*out = {call};")
                }
            }
        };
        let _ = writeln!(
            wrapper.source,
            "#[unsafe(no_mangle)]\npub extern \"C\" fn {export}({}) {{\n    {body}\n}}",
            parameters.join(", ")
        );
        wrapper.exported_functions.push(export.to_owned());
        Ok(())
    }

    fn is_identifier_character(character: char) -> bool {
        character.is_alphanumeric() || character == '_'
    }

    /// `text` with every whole-identifier occurrence of `from` replaced by `to`.
    fn replace_identifier(text: &str, from: &str, to: &str) -> String {
        let mut result = String::with_capacity(text.len());
        let mut rest = text;
        while let Some(position) = rest.find(from) {
            let before = rest[..position].chars().next_back();
            let after = rest[position + from.len()..].chars().next();
            result.push_str(&rest[..position]);
            if before.is_some_and(is_identifier_character)
                || after.is_some_and(is_identifier_character)
            {
                result.push_str(from);
            } else {
                result.push_str(to);
            }
            rest = &rest[position + from.len()..];
        }
        result.push_str(rest);
        result
    }

    fn has_identifier(text: &str, identifier: &str) -> bool {
        replace_identifier(text, identifier, "\u{0}").contains('\u{0}')
    }

    /// `DisturbanceObserver` → `disturbance_observer`.
    fn snake_case(camel: &str) -> String {
        let mut snake = String::new();
        for (index, character) in camel.chars().enumerate() {
            if character.is_uppercase() && index > 0 {
                snake.push('_');
            }
            snake.extend(character.to_lowercase());
        }
        snake
    }
}

/// Writes the generated crates and their wrappers, builds them once, inspects the libraries.
mod link_check {
    use std::fmt::Write as _;
    use std::path::{Path, PathBuf};
    use std::process::Command;

    use plantc_codegen::Generated;

    use super::{GeneratedModel, PANIC_SYMBOL_FRAGMENTS, wrapper};

    /// What [`build_and_inspect`] checked.
    pub struct LinkReport {
        /// Wrapper libraries of generated crates found free of panic paths.
        pub wrappers_checked: usize,
        /// Exported calls into generated code, over all wrappers.
        pub exported_calls: usize,
        /// Deliberately panicking fixtures the check detected.
        pub fixtures_checked: usize,
    }

    /// The release profile of the wrapper workspace (see the module docs).
    const WRAPPER_PROFILE: &str = "[profile.release]\n\
        panic = \"abort\"\n\
        opt-level = 3\n\
        lto = true\n\
        codegen-units = 1\n\
        overflow-checks = true\n\
        debug-assertions = false\n\
        debug = false\n\
        strip = \"none\"\n";

    /// Deliberately panicking functions, each appended to the generated two-link-arm crate to
    /// make one fixture crate, one a line: the fixture's name, then the parameters, result and
    /// body of its `pub fn deliberately_panicking`.
    const DELIBERATE_PANICS: &str = "
        runtime-slice-index (values: &[f64; 4], index: usize) -> f64 { values[index] }
        runtime-sub-slice (v: &[f64; 4], start: usize, end: usize) -> f64 { v[start..end][0] }
        option-unwrap (v: &[f64; 4], limit: f64) -> usize { v.iter().position(|x| *x > limit).unwrap() }
        integer-division (dividend: i32, divisor: i32) -> i32 { dividend / divisor }
        integer-overflow (left: i32, right: i32) -> i32 { left + right }";

    /// The corpus entry the fixtures extend.
    const FIXTURE_BASE_LABEL: &str = "two-link-arm-f64";

    /// One member of a wrapper workspace.
    struct Member {
        /// The workspace directory: one per precision, since the two precisions of a model
        /// are two packages of the same name, which one lock file cannot hold.
        workspace: PathBuf,
        package: String,
        exported_functions: Vec<String>,
        deliberate_panic: Option<&'static str>,
    }

    /// The fixture crates: the generated crate of [`FIXTURE_BASE_LABEL`], renamed, plus one
    /// documented public function from [`DELIBERATE_PANICS`] each.
    fn fixtures(corpus: &[GeneratedModel]) -> Vec<(String, &'static str, Generated)> {
        let Some(base) = corpus
            .iter()
            .find(|entry| entry.label() == FIXTURE_BASE_LABEL)
        else {
            panic!("the corpus has no {FIXTURE_BASE_LABEL} to build the panicking fixtures from");
        };
        let base = &base.generated;
        DELIBERATE_PANICS
            .lines()
            .filter_map(|line| line.trim().split_once(' '))
            .map(|(name, function)| {
                let package_name = format!("fixture-{name}");
                let mut generated = base.clone();
                let _ = write!(
                    generated.lib_rs,
                    "\n/// Panics on some input, to show the check detects it.\n\
                     pub fn deliberately_panicking{function}\n"
                );
                generated.cargo_toml = base.cargo_toml.replace(
                    &format!("name = \"{}\"", base.package_name),
                    &format!("name = \"{package_name}\""),
                );
                generated.package_name = package_name;
                (format!("fixture-{name}"), name, generated)
            })
            .collect()
    }

    /// Writes `corpus` and the fixtures under `root/generated`, one wrapper each under
    /// `root/wrappers-<precision>`, builds each wrapper workspace once (one shared target
    /// directory) and asserts the module docs' claims on every library.
    pub fn build_and_inspect(root: &Path, corpus: &[GeneratedModel]) -> LinkReport {
        let fixtures = fixtures(corpus);
        let crates =
            corpus
                .iter()
                .map(|entry| (entry.label(), entry.precision_name, None, &entry.generated))
                .chain(fixtures.iter().map(|(label, name, generated)| {
                    (label.clone(), "f64", Some(*name), generated)
                }));
        let mut members = Vec::new();
        for (label, precision_name, deliberate_panic, generated) in crates {
            let crate_directory = root.join("generated").join(&label);
            write_file(&crate_directory.join("Cargo.toml"), &generated.cargo_toml);
            write_file(&crate_directory.join("src/lib.rs"), &generated.lib_rs);
            write_file(&crate_directory.join("README.md"), &generated.readme);
            let exports = wrapper::wrapper_source(&generated.lib_rs).unwrap_or_else(|message| {
                panic!("{label}: cannot wrap the generated API: {message}")
            });
            assert!(
                !exports.exported_functions.is_empty(),
                "{label}: the generated API has no public function"
            );
            let workspace = root.join(format!("wrappers-{precision_name}"));
            let package = format!("firmware-grade-{label}");
            let member_directory = workspace.join(&package);
            write_file(
                &member_directory.join("Cargo.toml"),
                &wrapper_manifest(&package, &generated.package_name, &label),
            );
            write_file(
                &member_directory.join("src/lib.rs"),
                &format!("{}{}", wrapper_crate_prelude(), exports.source),
            );
            members.push(Member {
                workspace,
                package,
                exported_functions: exports.exported_functions,
                deliberate_panic,
            });
        }
        let mut workspaces: Vec<&PathBuf> =
            members.iter().map(|member| &member.workspace).collect();
        workspaces.sort();
        workspaces.dedup();
        for workspace in workspaces {
            let member_list: Vec<String> = members
                .iter()
                .filter(|member| &member.workspace == workspace)
                .map(|member| format!("    \"{}\",", member.package))
                .collect();
            write_file(
                &workspace.join("Cargo.toml"),
                &format!(
                    "[workspace]\nresolver = \"2\"\nmembers = [\n{}\n]\n\n{WRAPPER_PROFILE}",
                    member_list.join("\n")
                ),
            );
            build_workspace(workspace, &root.join("target"));
        }

        let mut report = LinkReport {
            wrappers_checked: 0,
            exported_calls: 0,
            fixtures_checked: 0,
        };
        for member in &members {
            let library = root.join("target/release").join(format!(
                "{}{}{}",
                std::env::consts::DLL_PREFIX,
                member.package.replace('-', "_"),
                std::env::consts::DLL_SUFFIX
            ));
            let exported = defined_dynamic_symbols(&library);
            for function in &member.exported_functions {
                assert!(
                    exported.contains(function),
                    "{}: the library does not export {function}; the check would be vacuous",
                    member.package
                );
            }
            let panic_symbols = panic_symbol_lines(&library);
            match member.deliberate_panic {
                None => {
                    assert!(
                        panic_symbols.is_empty(),
                        "{}: a panic path survives link-time optimisation; symbols:\n  {}",
                        member.package,
                        panic_symbols.join("\n  ")
                    );
                    report.wrappers_checked += 1;
                    report.exported_calls += member.exported_functions.len();
                }
                Some(fixture) => {
                    let handler = panic_symbols
                        .iter()
                        .any(|line| line.contains("rust_begin_unwind"));
                    let entry_point = panic_symbols
                        .iter()
                        .any(|line| line.contains("core::") && !line.contains("rust_begin_unwind"));
                    assert!(
                        handler && entry_point,
                        "fixture {fixture}: the check missed a deliberate panic (handler symbol \
                         found: {handler}, core entry point found: {entry_point}); symbols:\n  {}",
                        panic_symbols.join("\n  ")
                    );
                    report.fixtures_checked += 1;
                }
            }
        }
        assert_eq!(report.fixtures_checked, fixtures.len());
        assert_eq!(
            report.fixtures_checked, 5,
            "every deliberate panic was built and checked"
        );
        report
    }

    fn write_file(path: &Path, contents: &str) {
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .unwrap_or_else(|error| panic!("cannot create {}: {error}", parent.display()));
        }
        std::fs::write(path, contents)
            .unwrap_or_else(|error| panic!("cannot write {}: {error}", path.display()));
    }

    /// Crate attributes, the glob import of the generated crate and the looping,
    /// never-inlined panic handler.
    fn wrapper_crate_prelude() -> String {
        "//! Link-time proof fixture: exports every public function of a generated crate.\n\
         #![no_std]\n\
         // References to Rust types in `extern \"C\"` signatures: only pointers cross the\n\
         // boundary, and nothing calls these functions from C.\n\
         #![allow(improper_ctypes_definitions)]\n\
         #[allow(unused_imports)]\n\
         use generated::*;\n\
         \n\
         #[panic_handler]\n\
         #[inline(never)]\n\
         fn firmware_grade_panic_handler(_: &::core::panic::PanicInfo<'_>) -> ! {\n    \
             loop {}\n\
         }\n\n"
            .to_owned()
    }

    fn wrapper_manifest(package: &str, generated_package: &str, generated_label: &str) -> String {
        format!(
            "[package]\nname = \"{package}\"\nversion = \"0.1.0\"\nedition = \"2024\"\n\
             publish = false\n\n[lib]\npath = \"src/lib.rs\"\ncrate-type = [\"cdylib\"]\n\n\
             [dependencies]\ngenerated = {{ package = \"{generated_package}\", path = \
             \"../../generated/{generated_label}\" }}\n"
        )
    }

    fn build_workspace(workspace: &Path, target_directory: &Path) {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
        let build = Command::new(&cargo)
            .args(["build", "--release", "--offline", "--quiet", "--workspace"])
            .current_dir(workspace)
            .env("CARGO_TARGET_DIR", target_directory)
            .env("RUSTFLAGS", "-D warnings")
            .env_remove("CARGO_ENCODED_RUSTFLAGS")
            .env_remove("CARGO_BUILD_RUSTFLAGS")
            .output()
            .unwrap_or_else(|error| panic!("cannot run {cargo}: {error}"));
        assert!(
            build.status.success(),
            "the wrapper workspace does not build:\n{}",
            String::from_utf8_lossy(&build.stderr)
        );
    }

    /// Runs `nm` with `arguments` on `library`; fails the test loudly when `nm` is missing.
    fn nm(arguments: &[&str], library: &Path) -> String {
        let output = Command::new("nm")
            .args(arguments)
            .arg(library)
            .output()
            .unwrap_or_else(|error| {
                panic!(
                    "`nm` (GNU binutils) cannot be run ({error}). It is required to prove that \
                     generated code has no panic path; install binutils. This test does not pass \
                     without it."
                )
            });
        assert!(
            output.status.success(),
            "nm {arguments:?} {} failed:\n{}",
            library.display(),
            String::from_utf8_lossy(&output.stderr)
        );
        String::from_utf8_lossy(&output.stdout).into_owned()
    }

    /// Names of the functions `library` exports.
    fn defined_dynamic_symbols(library: &Path) -> Vec<String> {
        nm(&["--dynamic", "--defined-only"], library)
            .lines()
            .filter_map(|line| line.split_whitespace().last().map(str::to_owned))
            .collect()
    }

    /// Every symbol-table line of `library`, mangled or demangled, naming a panic entry point
    /// or the panic handler.
    fn panic_symbol_lines(library: &Path) -> Vec<String> {
        let mut lines: Vec<String> = [nm(&[], library), nm(&["--demangle"], library)]
            .iter()
            .flat_map(|listing| listing.lines())
            .filter(|line| {
                PANIC_SYMBOL_FRAGMENTS
                    .iter()
                    .any(|fragment| line.contains(fragment))
            })
            .map(str::to_owned)
            .collect();
        lines.sort();
        lines.dedup();
        lines
    }
}

#[test]
fn generated_crates_are_no_std_allocation_free_unsafe_free_and_documented() {
    for entry in generate_corpus() {
        let label = entry.label();
        let problems = source_checks::firmware_source_problems(&entry.generated);
        assert!(
            problems.is_empty(),
            "{label}: the generated crate is not firmware-grade:\n  {}",
            problems.join("\n  ")
        );
    }
}

#[test]
fn generation_is_byte_identical_within_a_process_and_free_of_paths_and_timestamps() {
    let first = generate_corpus();
    let second = generate_corpus();
    for (one, other) in first.iter().zip(&second) {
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
    for entry in &first {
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

#[test]
fn generation_is_identical_in_another_process_and_working_directory() {
    let scratch = tempfile::tempdir().expect("temp dir");
    let working_directory = scratch.path().join("elsewhere");
    std::fs::create_dir_all(&working_directory).expect("mkdir");
    let output = scratch.path().join("corpus.txt");
    let this_test_binary = std::env::current_exe().expect("the test binary's path");
    let child = Command::new(this_test_binary)
        .args([
            "--exact",
            "determinism_child_process_entry_point",
            "--test-threads=1",
        ])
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
    let here = serialise_corpus(&generate_corpus());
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
    let corpus = generate_corpus();
    let report = link_check::build_and_inspect(scratch.path(), &corpus);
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
    let good = generate_model("two-link-arm.plant", Float::F64);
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
