//! Shared emission helpers: literals, types, identifiers, formatting and operation counting.
//!
//! In: numbers and names decided by the derivation phase. Out: `TokenStream`s and formatted
//! source text. Invariants:
//!
//! * A float literal round-trips exactly: it is the shortest decimal that parses back to the
//!   same `f64` (or, in single precision, the same `f32` after rounding the `f64` once), and it
//!   always carries an `_f64`/`_f32` suffix so no literal depends on type inference.
//! * A name taken from the model (the crate's package name) goes through
//!   [`ident::snake_case`], which makes it a legal identifier.
//! * Operation counts are computed from the same [`LinearCombination`]s that produce the
//!   tokens, so the count printed by `plantc inspect` is the count of the emitted code.

pub mod ident;
pub mod linear;

use std::ops::{Add, AddAssign};
use std::str::FromStr;

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use crate::Float;

/// The Rust type name of `float` as tokens (`f64` or `f32`).
pub fn float_type(float: Float) -> TokenStream {
    match float {
        Float::F64 => quote!(f64),
        Float::F32 => quote!(f32),
    }
}

/// The text of a suffixed literal for a finite, non-negative `value`, e.g. `0.1_f64`,
/// `1e-5_f32`, `2.0_f64`. Negative values are the caller's business (emit a subtraction or a
/// unary minus), so that literals never carry a sign token.
fn suffixed_magnitude_text(value: f64, float: Float) -> String {
    let digits = match float {
        // `{:?}` prints the shortest representation that round-trips, always with a `.` or an
        // exponent, so the result is a float literal on its own.
        Float::F64 => format!("{value:?}"),
        Float::F32 => format!("{:?}", value as f32),
    };
    let suffix = match float {
        Float::F64 => "_f64",
        Float::F32 => "_f32",
    };
    format!("{digits}{suffix}")
}

/// A float literal for `value` as an expression (a leading unary minus for negative values).
///
/// Invariant: `value` is finite; the derivation phase guarantees it (a non-finite coefficient
/// is rejected there as a diagnostic).
pub fn float_literal(value: f64, float: Float) -> TokenStream {
    let magnitude = magnitude_literal(value.abs(), float);
    if value.is_sign_negative() && value != 0.0 {
        quote!(-#magnitude)
    } else {
        magnitude
    }
}

/// The literal for a non-negative magnitude.
pub fn magnitude_literal(value: f64, float: Float) -> TokenStream {
    let text = suffixed_magnitude_text(value.abs(), float);
    match Literal::from_str(&text) {
        Ok(literal) => quote!(#literal),
        // `{:?}` of a finite float plus a suffix is always a valid literal; this arm exists so
        // that a bug shows as a compile error in the generated code rather than a panic here.
        Err(_) => quote!(compile_error!("plantc emitted an invalid float literal")),
    }
}

/// True when the identifier `name` occurs anywhere in `tokens`.
pub fn uses_identifier(tokens: &TokenStream, name: &str) -> bool {
    tokens.clone().into_iter().any(|tree| match tree {
        proc_macro2::TokenTree::Ident(identifier) => identifier == name,
        proc_macro2::TokenTree::Group(group) => uses_identifier(&group.stream(), name),
        _ => false,
    })
}

/// `let _ = name;` for every parameter in `parameters` that `body` does not use.
///
/// A coefficient that is exactly zero is not emitted, so for some models a step function
/// does not need one of its inputs (the model observer ignores the rotor velocity when the
/// first coupling has no damping); the public signature stays the same for every model, and
/// this keeps the generated code free of unused-variable warnings.
pub fn discard_unused(parameters: &[&str], body: &TokenStream) -> TokenStream {
    let mut statements = TokenStream::new();
    for parameter in parameters {
        if !uses_identifier(body, parameter) {
            let identifier = ident::fixed(parameter);
            statements.extend(quote!(let _ = #identifier;));
        }
    }
    statements
}

/// Outer doc attributes for `text`, word-wrapped at 96 columns so the generated source stays
/// readable (each line becomes one `///` line).
pub fn doc_attributes(text: &str) -> TokenStream {
    let mut lines: Vec<String> = Vec::new();
    for paragraph in text.split('\n') {
        let mut line = String::new();
        for word in paragraph.split_whitespace() {
            if !line.is_empty() && line.chars().count() + word.chars().count() + 1 > 96 {
                lines.push(std::mem::take(&mut line));
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
        lines.push(line);
    }
    let lines = lines.into_iter().map(|line| {
        if line.is_empty() {
            line
        } else {
            format!(" {line}")
        }
    });
    quote!(#(#[doc = #lines])*)
}

/// A number for prose (docs, README text): six significant digits, no float noise.
pub fn human_number(value: f64) -> String {
    let magnitude = value.abs();
    if magnitude != 0.0 && !(1e-3..1e6).contains(&magnitude) {
        let text = format!("{value:.5e}");
        // Trim trailing zeros of the mantissa: 2.09000e-5 → 2.09e-5.
        match text.split_once('e') {
            Some((mantissa, exponent)) if mantissa.contains('.') => {
                format!(
                    "{}e{exponent}",
                    mantissa.trim_end_matches('0').trim_end_matches('.')
                )
            }
            _ => text,
        }
    } else {
        let text = format!("{value:.6}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            text
        }
    }
}

/// Formats a token stream of items with prettyplease.
///
/// An error here means the emitter produced tokens that are not a Rust file: a bug in plantc.
pub fn format_items(tokens: TokenStream) -> Result<String, String> {
    let file: syn::File = syn::parse2(tokens).map_err(|error| error.to_string())?;
    Ok(prettyplease::unparse(&file))
}

/// Floating-point operations of straight-line generated code.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct OperationCount {
    /// Additions and subtractions.
    pub additions: usize,
    /// Multiplications.
    pub multiplications: usize,
    /// Divisions.
    pub divisions: usize,
    /// Comparisons, `min`/`max`/`clamp` and selections on floats.
    pub comparisons: usize,
    /// Sines and cosines (manipulator joint angles; chains need none).
    pub sines_cosines: usize,
}

impl OperationCount {
    /// Additions, multiplications, divisions, sines and cosines together, the
    /// figure published tools report as flops (comparisons are not counted).
    pub fn flops(&self) -> usize {
        self.additions + self.multiplications + self.divisions + self.sines_cosines
    }
}

impl Add for OperationCount {
    type Output = OperationCount;
    fn add(self, other: OperationCount) -> OperationCount {
        OperationCount {
            additions: self.additions + other.additions,
            multiplications: self.multiplications + other.multiplications,
            divisions: self.divisions + other.divisions,
            comparisons: self.comparisons + other.comparisons,
            sines_cosines: self.sines_cosines + other.sines_cosines,
        }
    }
}

impl AddAssign for OperationCount {
    fn add_assign(&mut self, other: OperationCount) {
        *self = *self + other;
    }
}

/// A sum `constant + Σ coefficient · variable` to emit, where each variable is an expression
/// already bound to a name (a local, a field or a constant-index array element).
///
/// Emission drops exact zero coefficients, writes a coefficient of ±1 as a plain addition or
/// subtraction, and folds negative coefficients into subtractions, so `a − 0.5 x` costs one
/// multiplication and one subtraction.
#[derive(Debug, Clone, Default)]
pub struct LinearCombination {
    terms: Vec<(f64, TokenStream)>,
    constant: f64,
}

impl LinearCombination {
    /// An empty sum (value 0).
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `coefficient · variable`.
    pub fn term(mut self, coefficient: f64, variable: TokenStream) -> Self {
        self.terms.push((coefficient, variable));
        self
    }

    /// Adds `coefficient · variable` in place.
    pub fn push(&mut self, coefficient: f64, variable: TokenStream) {
        self.terms.push((coefficient, variable));
    }

    /// Adds a constant.
    pub fn plus_constant(mut self, constant: f64) -> Self {
        self.constant += constant;
        self
    }

    /// Emits the sum and adds its cost to `count`.
    ///
    /// The terms are added as a balanced binary tree, not left to right: a sum of `n` terms
    /// then has a dependency depth of `⌈log₂ n⌉` additions instead of `n − 1`, which matters
    /// because an observer step is latency-bound (each step's state feeds the next). The
    /// number of operations is the same; the rounding differs by a few ulps.
    pub fn emit(&self, float: Float, count: &mut OperationCount) -> TokenStream {
        let mut signed_terms: Vec<SignedTerm> = Vec::new();
        for (coefficient, variable) in &self.terms {
            if *coefficient == 0.0 {
                continue;
            }
            let magnitude = coefficient.abs();
            let (tokens, compound) = if magnitude == 1.0 {
                (variable.clone(), false)
            } else {
                count.multiplications += 1;
                let literal = magnitude_literal(magnitude, float);
                (quote!(#literal * #variable), false)
            };
            signed_terms.push(SignedTerm {
                negative: coefficient.is_sign_negative(),
                tokens,
                compound,
            });
        }
        if self.constant != 0.0 {
            signed_terms.push(SignedTerm {
                negative: self.constant.is_sign_negative(),
                tokens: magnitude_literal(self.constant.abs(), float),
                compound: false,
            });
        }
        if signed_terms.is_empty() {
            return magnitude_literal(0.0, float);
        }
        let root = sum_tree(signed_terms, count);
        match (root.negative, root.compound) {
            (false, _) => root.tokens,
            (true, false) => {
                let tokens = root.tokens;
                quote!(-#tokens)
            }
            (true, true) => {
                let tokens = root.tokens;
                quote!(-(#tokens))
            }
        }
    }
}

/// A term or partial sum with its sign pulled out.
struct SignedTerm {
    negative: bool,
    tokens: TokenStream,
    /// True when the tokens are a sum (it needs parentheses on the right of `−` or `+`).
    compound: bool,
}

/// Adds `terms` as a balanced tree; the result's sign is pulled out as in [`SignedTerm`].
fn sum_tree(mut terms: Vec<SignedTerm>, count: &mut OperationCount) -> SignedTerm {
    if terms.len() == 1 {
        if let Some(term) = terms.pop() {
            return term;
        }
    }
    let right_terms = terms.split_off(terms.len() / 2);
    let left = sum_tree(terms, count);
    let right = sum_tree(right_terms, count);
    count.additions += 1;
    // Products bind tighter than sums, so only a right-hand sum needs parentheses; the tree's
    // shape is kept exactly because `+` and `−` associate to the left.
    let parenthesised = |term: &SignedTerm| {
        let tokens = &term.tokens;
        if term.compound {
            quote!((#tokens))
        } else {
            tokens.clone()
        }
    };
    let (negative, tokens) = match (left.negative, right.negative) {
        (false, false) => {
            let (l, r) = (&left.tokens, parenthesised(&right));
            (false, quote!(#l + #r))
        }
        (false, true) => {
            let (l, r) = (&left.tokens, parenthesised(&right));
            (false, quote!(#l - #r))
        }
        (true, false) => {
            let (r, l) = (&right.tokens, parenthesised(&left));
            (false, quote!(#r - #l))
        }
        (true, true) => {
            let (l, r) = (&left.tokens, parenthesised(&right));
            (true, quote!(#l + #r))
        }
    };
    SignedTerm {
        negative,
        tokens,
        compound: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(tokens: TokenStream) -> String {
        tokens.to_string()
    }

    #[test]
    fn literals_round_trip_exactly() {
        for value in [
            0.1,
            1.0,
            1e-5,
            123456.789,
            2.0_f64.sqrt(),
            (-20.0_f64).exp(),
            1e300,
        ] {
            let literal = suffixed_magnitude_text(value, Float::F64);
            let digits = literal.trim_end_matches("_f64");
            assert_eq!(digits.parse::<f64>().ok(), Some(value), "{literal}");
        }
        let value = 0.951_229_424_500_714_f64;
        let literal = suffixed_magnitude_text(value, Float::F32);
        let digits = literal.trim_end_matches("_f32");
        assert_eq!(digits.parse::<f32>().ok(), Some(value as f32), "{literal}");
    }

    #[test]
    fn literals_are_suffixed_float_literals() {
        assert_eq!(text(float_literal(2.0, Float::F64)), "2.0_f64");
        assert_eq!(text(float_literal(1e-5, Float::F32)), "1e-5_f32");
        assert_eq!(text(float_literal(-0.5, Float::F64)), "- 0.5_f64");
        assert_eq!(text(float_literal(-0.0, Float::F64)), "0.0_f64");
    }

    #[test]
    fn unused_parameters_are_discarded_explicitly() {
        let body = quote!(let y = 2.0 * a + f(b[0]););
        assert!(uses_identifier(&body, "b"));
        assert_eq!(
            discard_unused(&["a", "b", "c"], &body).to_string(),
            "let _ = c ;"
        );
    }

    #[test]
    fn human_numbers_drop_float_noise() {
        assert_eq!(human_number(2.0900000000000003e-5), "2.09e-5");
        assert_eq!(human_number(0.0406), "0.0406");
        assert_eq!(human_number(100.0), "100");
        assert_eq!(human_number(1.458), "1.458");
        assert_eq!(human_number(0.0), "0");
    }

    #[test]
    fn docs_wrap_into_several_lines() {
        let words = "word ".repeat(40);
        let tokens = doc_attributes(&words).to_string();
        assert_eq!(tokens.matches("doc").count(), 3);
    }

    #[test]
    fn linear_combination_folds_signs_ones_and_zeros() {
        let mut count = OperationCount::default();
        let sum = LinearCombination::new()
            .term(1.0, quote!(a))
            .term(0.0, quote!(b))
            .term(-0.5, quote!(c))
            .term(-1.0, quote!(d))
            .plus_constant(-2.0)
            .emit(Float::F64, &mut count);
        assert_eq!(text(sum), "a - 0.5_f64 * c - (d + 2.0_f64)");
        assert_eq!(
            count,
            OperationCount {
                additions: 3,
                multiplications: 1,
                ..Default::default()
            }
        );
    }

    #[test]
    fn long_sums_are_balanced_trees() {
        let mut count = OperationCount::default();
        let sum = LinearCombination::new()
            .term(1.0, quote!(a))
            .term(2.0, quote!(b))
            .term(1.0, quote!(c))
            .term(-1.0, quote!(d))
            .emit(Float::F64, &mut count);
        assert_eq!(text(sum), "a + 2.0_f64 * b + (c - d)");
        let mut count = OperationCount::default();
        let all_negative = LinearCombination::new()
            .term(-1.0, quote!(a))
            .term(-1.0, quote!(b))
            .emit(Float::F64, &mut count);
        assert_eq!(text(all_negative), "- (a + b)");
        assert_eq!(count.additions, 1);
    }

    #[test]
    fn empty_linear_combination_is_zero() {
        let mut count = OperationCount::default();
        let sum = LinearCombination::new()
            .term(0.0, quote!(a))
            .emit(Float::F32, &mut count);
        assert_eq!(text(sum), "0.0_f32");
        assert_eq!(count, OperationCount::default());
    }

    #[test]
    fn leading_negative_term_is_a_negation() {
        let mut count = OperationCount::default();
        let sum = LinearCombination::new()
            .term(-3.0, quote!(x))
            .emit(Float::F64, &mut count);
        assert_eq!(text(sum), "- 3.0_f64 * x");
        // A negation is a sign flip, not an addition.
        assert_eq!(count.additions, 0);
    }
}
