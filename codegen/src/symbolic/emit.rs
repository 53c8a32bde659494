//! Emission of a DAG as straight-line Rust.
//!
//! In: an [`Arena`], the output ids of one function and the float type. Out: `let` statements
//! for exactly the non-trivial nodes reachable from the outputs, in arena (= topological)
//! order, and one expression per output. Constants and symbols are inlined where used (a
//! constant never gets a binding, a symbol reads `q[i]`, `qd[i]` or `qdd[i]`), so the emitted
//! code is dead-code free and every binding is used at least once.
//!
//! Sines and cosines of the same argument come from one call
//! `let (sin_x, cos_x) = sin_cos(x);` (`sin_cos_f32` in single precision), placed where the
//! first of the two is needed; the caller puts a function of that name in scope (the
//! manipulator emitter embeds `sin_cos_support.rs`, which needs only `core`).
//!
//! Names: `sin_q{i}` / `cos_q{i}` for the sine and cosine of a joint position (so a reader
//! sees that each is computed once), `sin_t{k}` / `cos_t{k}` for other arguments, `t{k}` for
//! the k-th other binding. Literals come from [`crate::emit::float_literal`] (suffixed, exact).

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use std::collections::HashMap;

use super::arena::{Arena, ExprId, InputVector, Node};
use super::count::reachable;
use crate::Float;
use crate::emit::float_literal;

/// The `let` statements and output expressions of one function body.
#[derive(Debug, Clone)]
pub struct EmittedBody {
    /// `let name = expression;`, in dependency order.
    pub statements: Vec<TokenStream>,
    /// One expression per requested output.
    pub outputs: Vec<TokenStream>,
}

/// Emits `outputs` of `arena` as straight-line code over `float`.
pub fn emit_body(arena: &Arena, outputs: &[ExprId], float: Float) -> EmittedBody {
    let needed = reachable(arena, outputs);
    let mut references: Vec<Option<TokenStream>> = vec![None; arena.len()];
    let mut statements = Vec::new();
    let mut temporary_count = 0usize;
    let trigonometric = trigonometric_pairs(arena, &needed);
    let sin_cos = match float {
        Float::F64 => quote!(sin_cos),
        Float::F32 => quote!(sin_cos_f32),
    };
    for (index, node) in arena.nodes().iter().enumerate() {
        if !needed[index] {
            continue;
        }
        if let Node::Sin(argument) | Node::Cos(argument) = *node {
            if references[index].is_some() {
                // Bound together with its partner by an earlier `sin_cos` call.
                continue;
            }
            let pair = trigonometric.get(&argument).copied().unwrap_or_default();
            let stem = match arena.node(argument) {
                Node::Symbol(symbol) if symbol.vector == InputVector::Position => {
                    format!("q{}", symbol.index)
                }
                _ => {
                    temporary_count += 1;
                    format!("t{}", temporary_count - 1)
                }
            };
            let mut names = Vec::new();
            for (prefix, id) in [("sin", pair.sin), ("cos", pair.cos)] {
                match id {
                    Some(id) => {
                        let name = Ident::new(&format!("{prefix}_{stem}"), Span::call_site());
                        references[id.index()] = Some(quote!(#name));
                        names.push(quote!(#name));
                    }
                    None => names.push(quote!(_)),
                }
            }
            let argument = references[argument.index()].clone().unwrap_or_default();
            statements.push(quote!(let (#(#names),*) = #sin_cos(#argument);));
            continue;
        }
        let operand = |id: ExprId| references[id.index()].clone().unwrap_or_default();
        let expression = match *node {
            Node::Constant(bits) => {
                references[index] = Some(float_literal(f64::from_bits(bits), float));
                continue;
            }
            Node::Symbol(symbol) => {
                let array = match symbol.vector {
                    InputVector::Position => quote!(q),
                    InputVector::Velocity => quote!(qd),
                    InputVector::Acceleration => quote!(qdd),
                };
                let element = Literal::usize_unsuffixed(symbol.index);
                references[index] = Some(quote!(#array[#element]));
                continue;
            }
            Node::Add(a, b) => {
                let (a, b) = (operand(a), operand(b));
                quote!(#a + #b)
            }
            Node::Sub(a, b) => {
                let (a, b) = (operand(a), operand(b));
                quote!(#a - #b)
            }
            Node::Mul(a, b) => {
                let (a, b) = (operand(a), operand(b));
                quote!(#a * #b)
            }
            Node::Div(a, b) => {
                let (a, b) = (operand(a), operand(b));
                quote!(#a / #b)
            }
            Node::Neg(a) => {
                let a = operand(a);
                quote!(-#a)
            }
            // Handled above, together with the partner of the same argument.
            Node::Sin(_) | Node::Cos(_) => continue,
        };
        let name = Ident::new(&format!("t{temporary_count}"), Span::call_site());
        temporary_count += 1;
        statements.push(quote!(let #name = #expression;));
        references[index] = Some(quote!(#name));
    }
    let outputs = outputs
        .iter()
        .map(|id| references[id.index()].clone().unwrap_or_default())
        .collect();
    EmittedBody {
        statements,
        outputs,
    }
}

/// The reachable sine and cosine nodes of one argument.
#[derive(Debug, Clone, Copy, Default)]
struct TrigonometricPair {
    sin: Option<ExprId>,
    cos: Option<ExprId>,
}

fn trigonometric_pairs(arena: &Arena, needed: &[bool]) -> HashMap<ExprId, TrigonometricPair> {
    let mut pairs: HashMap<ExprId, TrigonometricPair> = HashMap::new();
    for (index, node) in arena.nodes().iter().enumerate() {
        if !needed[index] {
            continue;
        }
        match *node {
            Node::Sin(argument) => {
                pairs.entry(argument).or_default().sin = Some(arena.id_at(index))
            }
            Node::Cos(argument) => {
                pairs.entry(argument).or_default().cos = Some(arena.id_at(index))
            }
            _ => {}
        }
    }
    pairs
}
