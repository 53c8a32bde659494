//! `plantc-macros`: the [`plant!`] macro, which expands to the observers and controllers
//! plantc generates from a model file, at compile time.
//!
//! ```ignore
//! #![no_std]
//! plantc_macros::plant!("models/drive.plant");                // f64
//! mod single {
//!     plantc_macros::plant!("models/drive.plant", float = f32);
//! }
//! mod offline {
//!     // A manipulator's `*_batch` functions too (see `plantc_build::Builder::batch`).
//!     plantc_macros::plant!("models/arm.plant", batch = true);
//! }
//! ```
//!
//! The expansion is the same items [`plantc_build::Builder`] writes for `include!` (both call
//! [`plantc_build::generate_module`]), so a build script and the macro are interchangeable.
//! The path is relative to the crate's `CARGO_MANIFEST_DIR`.
//!
//! **Rebuilds.** Stable Rust has no API for a procedural macro to declare the files it reads,
//! so the expansion also holds `const _: &[u8] = include_bytes!("<absolute model path>");`.
//! `include_bytes!` puts the model file into the crate's dependency information, so cargo
//! recompiles the crate, and so re-expands the macro, whenever the model changes. The constant
//! is unnamed and unused: it adds nothing to the compiled crate. The absolute path appears only
//! in that line, never in the generated items.
//!
//! **Diagnostics.** A model error becomes a `compile_error!` whose message is the rendered
//! diagnostic exactly as `plantc check` prints it (`file:line:col`, the source line
//! underlined, the help line). A warning becomes a compiler warning at the macro call (through
//! a deprecated, unnamed constant, the only warning a procedural macro can raise on stable),
//! whose note is the rendered warning.

use std::path::{Path, PathBuf};

use proc_macro2::{Span, TokenStream};
use quote::quote;
use syn::parse::{Parse, ParseStream};
use syn::{Ident, LitBool, LitStr, Token};

use plantc_build::Float;

/// Expands to the items plantc generates from a model file; see the crate docs.
///
/// `plant!("path/to/model.plant")` generates in double precision,
/// `plant!("path/to/model.plant", float = f32)` in single precision, and
/// `batch = true` adds a manipulator's `*_batch` functions (both options in any order). The
/// path is relative to `CARGO_MANIFEST_DIR`.
#[proc_macro]
pub fn plant(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    let manifest_directory =
        PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    match syn::parse::<Arguments>(input) {
        Ok(arguments) => expand(&arguments, &manifest_directory).into(),
        Err(error) => error.to_compile_error().into(),
    }
}

/// `"<path>"` and the optional `, float = f32 | f64` and `, batch = true | false`, each at
/// most once, with an optional trailing comma.
struct Arguments {
    path: LitStr,
    float: Float,
    batch: bool,
}

/// What the options other than the path may be.
const OPTIONS_HELP: &str = "the options are `float = f32 | f64` and `batch = true | false`";

impl Parse for Arguments {
    fn parse(input: ParseStream<'_>) -> syn::Result<Self> {
        let path: LitStr = input.parse()?;
        let mut float = None;
        let mut batch = None;
        while input.parse::<Option<Token![,]>>()?.is_some() && !input.is_empty() {
            let key: Ident = input.parse()?;
            input.parse::<Token![=]>()?;
            let duplicate = match key.to_string().as_str() {
                "float" => {
                    let value: Ident = input.parse()?;
                    let parsed = match value.to_string().as_str() {
                        "f64" => Float::F64,
                        "f32" => Float::F32,
                        other => {
                            return Err(syn::Error::new(
                                value.span(),
                                format!("`float` is `f32` or `f64`, not `{other}`"),
                            ));
                        }
                    };
                    float.replace(parsed).is_some()
                }
                "batch" => {
                    let value: LitBool = input.parse().map_err(|error| {
                        syn::Error::new(error.span(), "`batch` is `true` or `false`")
                    })?;
                    batch.replace(value.value).is_some()
                }
                _ => {
                    return Err(syn::Error::new(
                        key.span(),
                        format!("unknown option `{key}`; {OPTIONS_HELP}"),
                    ));
                }
            };
            if duplicate {
                return Err(syn::Error::new(
                    key.span(),
                    format!("`{key}` is given twice"),
                ));
            }
        }
        if !input.is_empty() {
            return Err(input.error(format!(
                "expected `plant!(\"model.plant\")` or `plant!(\"model.plant\", float = f32)`; \
                 {OPTIONS_HELP}"
            )));
        }
        Ok(Arguments {
            path,
            float: float.unwrap_or_default(),
            batch: batch.unwrap_or_default(),
        })
    }
}

/// The expansion for `arguments` in a crate rooted at `manifest_directory`.
fn expand(arguments: &Arguments, manifest_directory: &Path) -> TokenStream {
    let shown = arguments.path.value();
    let path = manifest_directory.join(&shown);
    let Some(absolute) = path.to_str() else {
        return compile_error(&format!(
            "the model path {} is not valid UTF-8, which `include_bytes!` needs to track it",
            path.display()
        ));
    };
    let tracking = quote! { const _: &[u8] = ::core::include_bytes!(#absolute); };
    let module =
        match plantc_build::generate_module(&path, &shown, arguments.float, arguments.batch) {
            Ok(module) => module,
            Err(error) if path.is_file() => {
                let error = compile_error(&error.to_string());
                return quote! { #tracking #error };
            }
            Err(error) => return compile_error(&error.to_string()),
        };
    let items: TokenStream = match module.code.parse() {
        Ok(items) => items,
        Err(error) => {
            return compile_error(&format!(
                "plantc generated code that does not tokenize ({error}); this is a bug in plantc"
            ));
        }
    };
    let warning = (!module.warnings.is_empty()).then(|| {
        let note = format!("plantc: {}", module.warnings.trim_end());
        quote! {
            const _: () = {
                #[deprecated(note = #note)]
                #[allow(non_upper_case_globals)]
                const plantc_model_warning: () = ();
                plantc_model_warning
            };
        }
    });
    quote! { #tracking #warning #items }
}

fn compile_error(message: &str) -> TokenStream {
    syn::Error::new(Span::call_site(), message).to_compile_error()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arguments(text: &str) -> syn::Result<Arguments> {
        syn::parse_str(text)
    }

    #[test]
    fn arguments_are_a_path_and_optional_float_and_batch() {
        let plain = arguments("\"models/a.plant\"").expect("parses");
        assert_eq!(plain.path.value(), "models/a.plant");
        assert_eq!(plain.float, Float::F64);
        let single = arguments("\"a.plant\", float = f32,").expect("parses");
        assert_eq!(single.float, Float::F32);
        assert_eq!(arguments("\"a.plant\",").expect("parses").float, Float::F64);
        assert!(!plain.batch);
        let both = arguments("\"a.plant\", batch = true, float = f32").expect("parses");
        assert!(both.batch);
        assert_eq!(both.float, Float::F32);
        for (bad, expected) in [
            (
                "\"a.plant\", float = f16",
                "`float` is `f32` or `f64`, not `f16`",
            ),
            ("\"a.plant\", precision = f32", "unknown option `precision`"),
            ("\"a.plant\", batch = yes", "`batch` is `true` or `false`"),
            (
                "\"a.plant\", float = f32, float = f64",
                "`float` is given twice",
            ),
            ("\"a.plant\" f32", "expected `plant!(\"model.plant\")`"),
            ("models", "expected string literal"),
        ] {
            let message = match arguments(bad) {
                Ok(_) => panic!("{bad} parsed"),
                Err(error) => error.to_string(),
            };
            assert!(message.contains(expected), "{bad}: {message}");
        }
    }

    fn model_directory(model: &str) -> tempfile::TempDir {
        let directory = tempfile::tempdir().expect("temp dir");
        let source = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../models")
            .join(model);
        std::fs::create_dir_all(directory.path().join("models")).expect("mkdir");
        std::fs::copy(source, directory.path().join("models").join(model)).expect("copy");
        directory
    }

    fn expansion(directory: &Path, text: &str) -> String {
        expand(&arguments(text).expect("parses"), directory).to_string()
    }

    #[test]
    fn the_expansion_tracks_the_model_and_is_the_builders_module() {
        let directory = model_directory("two-inertia.plant");
        let text = expansion(
            directory.path(),
            "\"models/two-inertia.plant\", float = f32",
        );
        let path = directory.path().join("models/two-inertia.plant");
        let module =
            plantc_build::generate_module(&path, "models/two-inertia.plant", Float::F32, false)
                .expect("generates");
        let items: TokenStream = module.code.parse().expect("tokenizes");
        let tracking = format!(
            "const _ : & [u8] = :: core :: include_bytes ! ({:?}) ;",
            path.to_str().expect("utf-8")
        );
        // Between the tracking and the Builder's items: the model's warnings, if it has any.
        let warning = text
            .strip_prefix(&tracking)
            .and_then(|rest| rest.strip_suffix(&items.to_string()))
            .unwrap_or_else(|| panic!("not the tracking, then the Builder's items:\n{text}"))
            .trim();
        assert_eq!(warning.is_empty(), module.warnings.is_empty(), "{warning}");
        if !warning.is_empty() {
            assert!(warning.contains("# [deprecated (note = \"plantc: warning["));
        }
    }

    #[test]
    fn expansions_are_the_same_in_every_directory_but_for_the_tracked_path() {
        let first = model_directory("two-inertia.plant");
        let second = model_directory("two-inertia.plant");
        let strip = |directory: &Path, text: String| {
            let absolute = directory.to_str().expect("utf-8").to_owned();
            let stripped = text.replace(&absolute, "<manifest>");
            assert_eq!(
                stripped.matches("<manifest>").count(),
                1,
                "the absolute path is only in the include_bytes! line"
            );
            stripped
        };
        let call = "\"models/two-inertia.plant\"";
        assert_eq!(
            strip(first.path(), expansion(first.path(), call)),
            strip(second.path(), expansion(second.path(), call))
        );
    }

    #[test]
    fn a_model_error_is_a_compile_error_with_the_rendered_diagnostic() {
        let directory = model_directory("two-inertia.plant");
        let path = directory.path().join("models/two-inertia.plant");
        let text = std::fs::read_to_string(&path).expect("read");
        std::fs::write(&path, text.replacen("sample_time = ", "sample_time = -", 1))
            .expect("write");
        let expanded = expansion(directory.path(), "\"models/two-inertia.plant\"");
        assert!(
            expanded.contains("include_bytes"),
            "a broken model is still tracked"
        );
        assert!(expanded.contains("compile_error"), "{expanded}");
        assert!(
            expanded.contains("models/two-inertia.plant:"),
            "no file:line:col in {expanded}"
        );
        assert!(
            !expanded.contains("pub struct"),
            "items emitted for a broken model"
        );
    }

    #[test]
    fn a_missing_model_is_one_compile_error_and_no_include() {
        let directory = tempfile::tempdir().expect("temp dir");
        let expanded = expansion(directory.path(), "\"models/absent.plant\"");
        assert!(
            expanded.contains("cannot read models/absent.plant"),
            "{expanded}"
        );
        assert!(!expanded.contains("include_bytes"), "{expanded}");
    }
}
