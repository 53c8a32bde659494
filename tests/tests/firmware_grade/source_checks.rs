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

/// Every double-precision construct in the tokens of `lib_rs` (comments and doc strings
/// excluded): the identifier `f64` (a type, a cast `as f64`, a path such as
/// `core::f64::consts`) and every float literal that is not suffixed `_f32` (an unsuffixed
/// literal can be inferred as `f64`). With neither, no expression of the crate can have type
/// `f64`, so a single-precision crate computes in `f32` from end to end.
pub fn double_precision_problems(lib_rs: &str) -> Vec<String> {
    let tokens = match lib_rs.parse::<TokenStream>() {
        Ok(tokens) => tokens,
        Err(error) => return vec![format!("src/lib.rs does not tokenise: {error}")],
    };
    let mut problems = Vec::new();
    collect_double_precision(tokens, &mut problems);
    problems.sort();
    problems.dedup();
    problems
}

fn collect_double_precision(tokens: TokenStream, problems: &mut Vec<String>) {
    for token in tokens {
        match token {
            TokenTree::Ident(identifier) if identifier == "f64" => {
                problems.push("the code names `f64`".to_owned());
            }
            TokenTree::Literal(literal) => {
                let text = literal.to_string();
                let numeric = text.starts_with(|c: char| c.is_ascii_digit());
                let radix =
                    text.starts_with("0x") || text.starts_with("0b") || text.starts_with("0o");
                let float = numeric
                    && !radix
                    && (text.contains('.')
                        || text.contains(['e', 'E'])
                        || text.ends_with("f64")
                        || text.ends_with("f32"));
                if float && !text.ends_with("f32") {
                    problems.push(format!("the float literal `{text}` is not suffixed `_f32`"));
                }
            }
            TokenTree::Group(group) => collect_double_precision(group.stream(), problems),
            TokenTree::Ident(_) | TokenTree::Punct(_) => {}
        }
    }
}
