//! The one place where model names become Rust identifiers.
//!
//! In: any name the model language accepts (letters, digits, `_`, `-`, possibly starting with
//! a digit, possibly a Rust keyword). Out: a valid, non-raw Rust identifier in snake_case or
//! CamelCase. Invariants: the result matches `[A-Za-z_][A-Za-z0-9_]*`, is never a keyword, and
//! is the same for the same input (no counters, no hashing).

use proc_macro2::{Ident, Span};

/// Words Rust reserves in edition 2024 (strict and reserved keywords).
const KEYWORDS: &[&str] = &[
    "Self", "abstract", "as", "async", "await", "become", "box", "break", "const", "continue",
    "crate", "do", "dyn", "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if",
    "impl", "in", "let", "loop", "macro", "match", "mod", "move", "mut", "override", "priv", "pub",
    "ref", "return", "self", "static", "struct", "super", "trait", "true", "try", "type", "typeof",
    "union", "unsafe", "unsized", "use", "virtual", "where", "while", "yield",
];

/// Splits `name` into lower-case words at `-`, `_`, spaces, other punctuation and
/// lower-to-upper case changes.
fn words(name: &str) -> Vec<String> {
    let mut words = Vec::new();
    let mut current = String::new();
    let mut previous_lower_or_digit = false;
    for character in name.chars() {
        if character.is_ascii_alphanumeric() {
            if character.is_ascii_uppercase() && previous_lower_or_digit && !current.is_empty() {
                words.push(std::mem::take(&mut current));
            }
            current.push(character.to_ascii_lowercase());
            previous_lower_or_digit = character.is_ascii_lowercase() || character.is_ascii_digit();
        } else {
            if !current.is_empty() {
                words.push(std::mem::take(&mut current));
            }
            previous_lower_or_digit = false;
        }
    }
    if !current.is_empty() {
        words.push(current);
    }
    words
}

/// Makes `candidate` a legal identifier: a leading digit or an empty name gets a prefix, a
/// keyword gets a trailing underscore.
fn legalize(candidate: String, prefix: &str) -> String {
    let mut text = candidate;
    if text.is_empty() || text.starts_with(|c: char| c.is_ascii_digit()) {
        text = format!("{prefix}{text}");
    }
    if KEYWORDS.contains(&text.as_str()) {
        text.push('_');
    }
    text
}

/// The snake_case identifier text for `name` (`three-inertia` → `three_inertia`).
pub fn snake_case(name: &str) -> String {
    legalize(words(name).join("_"), "m_")
}

/// An identifier chosen by plantc itself (already legal), e.g. `state`.
pub fn fixed(name: &str) -> Ident {
    Ident::new(name, Span::call_site())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_names_become_snake_identifiers() {
        assert_eq!(snake_case("three-inertia"), "three_inertia");
        assert_eq!(snake_case("TwoLinkArm"), "two_link_arm");
        assert_eq!(snake_case("m1"), "m1");
    }

    #[test]
    fn illegal_names_are_made_legal() {
        assert_eq!(snake_case("2dof"), "m_2dof");
        assert_eq!(snake_case("type"), "type_");
        assert_eq!(snake_case("gen"), "gen_");
        assert_eq!(snake_case("--"), "m_");
        for name in ["2dof", "type", "--", "a b", "é"] {
            // Ident::new panics on an illegal identifier, so constructing proves legality.
            let _ = fixed(&snake_case(name));
        }
    }
}
