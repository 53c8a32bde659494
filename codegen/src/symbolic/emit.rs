//! Emission of a DAG as straight-line Rust.
//!
//! In: an [`Arena`], the output ids of one function, the float type and the [`Evaluation`]
//! (one state, or `LANES` states at once). Out: `let` statements for exactly the non-trivial
//! nodes reachable from the outputs, in arena (= topological) order, and one expression per
//! output. Constants and symbols are inlined where used (a constant never gets a binding, a
//! symbol reads `q[i]`, `qd[i]` or `qdd[i]`), so the emitted code is dead-code free and every
//! binding is used at least once.
//!
//! Sines and cosines: in [`Evaluation::Scalar`] every sine and cosine of a joint position comes
//! from one call at the top of the body,
//! `let (sines, cosines) = sin_cos_each([q[0], q[1], …]);`, destructured as
//! `let [sin_q0, _, …] = sines;` and `let [cos_q0, cos_q1, …] = cosines;`, so that the
//! one routine evaluates all of them in a single vectorised pass (an unneeded one is `_`); a
//! sine or cosine of any other argument gets its own one-element call where first needed. In
//! [`Evaluation::Lanes`] each argument is already a vector of `LANES` values and gets
//! `let (sin_q0, cos_q0) = Lanes::sin_cos(q[0]);` where first needed. The caller puts
//! `sin_cos_each` (and, for lanes, the `Lanes` type) in scope: the manipulator emitter embeds
//! them from [`crate::manipulator::trigonometry`], which needs only `core`.
//!
//! Names: `sin_q{i}` / `cos_q{i}` for the sine and cosine of a joint position (so a reader
//! sees that each is computed once), `sin_t{k}` / `cos_t{k}` for other arguments, `t{k}` for
//! the k-th other binding. Literals come from [`crate::emit::float_literal`] (suffixed, exact).

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use std::collections::BTreeMap;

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

/// What one evaluation of the emitted body computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Evaluation {
    /// One state: every binding is a float, every input `q[i]` a float.
    Scalar,
    /// `LANES` states at once: every binding, every input `q[i]` and every constant
    /// (`Lanes::splat(c)`) is a private `Lanes` vector with the arithmetic operators, and
    /// every output is a `[float; LANES]` array.
    Lanes,
}

/// Emits `outputs` of `arena` as straight-line code over `float`.
pub fn emit_body(
    arena: &Arena,
    outputs: &[ExprId],
    float: Float,
    evaluation: Evaluation,
) -> EmittedBody {
    let needed = reachable(arena, outputs);
    let mut references: Vec<Option<TokenStream>> = vec![None; arena.len()];
    let mut statements = Vec::new();
    let mut temporary_count = 0usize;
    let trigonometric = trigonometric_pairs(arena, &needed);
    if evaluation == Evaluation::Scalar {
        statements.extend(joint_sin_cos_statement(
            arena,
            &trigonometric,
            float,
            &mut references,
        ));
    }
    for (index, node) in arena.nodes().iter().enumerate() {
        if !needed[index] {
            continue;
        }
        if let Node::Sin(argument) | Node::Cos(argument) = *node {
            if references[index].is_some() {
                // Bound together with its partner by an earlier call.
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
            let [sine, cosine] = pair.bind(&stem, &mut references);
            let argument = references[argument.index()].clone().unwrap_or_default();
            statements.push(match evaluation {
                Evaluation::Scalar => {
                    quote!(let ([#sine], [#cosine]) = sin_cos_each([#argument]);)
                }
                Evaluation::Lanes => quote!(let (#sine, #cosine) = Lanes::sin_cos(#argument);),
            });
            continue;
        }
        let operand = |id: ExprId| references[id.index()].clone().unwrap_or_default();
        let expression = match *node {
            Node::Constant(bits) => {
                let literal = float_literal(f64::from_bits(bits), float);
                references[index] = Some(match evaluation {
                    Evaluation::Scalar => literal,
                    Evaluation::Lanes => quote!(Lanes::splat(#literal)),
                });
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
        .map(|&id| {
            let reference = references[id.index()].clone().unwrap_or_default();
            match (evaluation, arena.constant_value(id)) {
                (Evaluation::Scalar, _) => reference,
                (Evaluation::Lanes, Some(value)) => {
                    let literal = float_literal(value, float);
                    quote!([#literal; LANES])
                }
                (Evaluation::Lanes, None) => quote!(#reference.0),
            }
        })
        .collect();
    EmittedBody {
        statements,
        outputs,
    }
}

/// The one `sin_cos_each` call for every sine and cosine of a joint position, in joint order
/// (none when the body needs none); binds their names in `references`.
///
/// In double precision an odd number of angles (three or more) gets one more, `0.0`, whose
/// results are discarded: LLVM vectorises the routine's loop across pairs of angles only for
/// an even length (SSE2 holds two doubles), and for an odd one runs it one angle at a time
/// (the disassembly of the UR5's five-angle call is a scalar loop, of its six-angle call
/// straight-line two-wide code). A single angle stays alone, where a vector of two costs as
/// many instructions as the scalar routine. `f32` is never padded: a single-precision FPU
/// (the firmware targets) has no vectors, so a padded angle would cost its full price.
fn joint_sin_cos_statement(
    arena: &Arena,
    trigonometric: &BTreeMap<ExprId, TrigonometricPair>,
    float: Float,
    references: &mut [Option<TokenStream>],
) -> Option<TokenStream> {
    let mut joints: Vec<(usize, ExprId, TrigonometricPair)> = trigonometric
        .iter()
        .filter_map(|(&argument, &pair)| match arena.node(argument) {
            Node::Symbol(symbol) if symbol.vector == InputVector::Position => {
                Some((symbol.index, argument, pair))
            }
            _ => None,
        })
        .collect();
    if joints.is_empty() {
        return None;
    }
    joints.sort_by_key(|&(joint, _, _)| joint);
    let mut sines = Vec::new();
    let mut cosines = Vec::new();
    let mut arguments = Vec::new();
    for (joint, _, pair) in joints {
        let [sine, cosine] = pair.bind(&format!("q{joint}"), references);
        sines.push(sine);
        cosines.push(cosine);
        let element = Literal::usize_unsuffixed(joint);
        arguments.push(quote!(q[#element]));
    }
    if float == Float::F64 && arguments.len() >= 3 && arguments.len() % 2 == 1 {
        sines.push(quote!(_));
        cosines.push(quote!(_));
        arguments.push(float_literal(0.0, float));
    }
    // A side none of whose elements is needed is not destructured at all.
    let destructure = |name: TokenStream, names: &[TokenStream]| {
        if names.iter().all(|name| name.to_string() == "_") {
            (quote!(_), TokenStream::new())
        } else {
            (name.clone(), quote!(let [#(#names),*] = #name;))
        }
    };
    let (sines_name, sines) = destructure(quote!(sines), &sines);
    let (cosines_name, cosines) = destructure(quote!(cosines), &cosines);
    Some(quote! {
        let (#sines_name, #cosines_name) = sin_cos_each([#(#arguments),*]);
        #sines
        #cosines
    })
}

/// The reachable sine and cosine nodes of one argument.
#[derive(Debug, Clone, Copy, Default)]
struct TrigonometricPair {
    sin: Option<ExprId>,
    cos: Option<ExprId>,
}

impl TrigonometricPair {
    /// The pattern names `sin_{stem}` and `cos_{stem}` (`_` for a node not needed), recorded as
    /// the references of the nodes.
    fn bind(self, stem: &str, references: &mut [Option<TokenStream>]) -> [TokenStream; 2] {
        [("sin", self.sin), ("cos", self.cos)].map(|(prefix, id)| match id {
            Some(id) => {
                let name = Ident::new(&format!("{prefix}_{stem}"), Span::call_site());
                references[id.index()] = Some(quote!(#name));
                quote!(#name)
            }
            None => quote!(_),
        })
    }
}

fn trigonometric_pairs(arena: &Arena, needed: &[bool]) -> BTreeMap<ExprId, TrigonometricPair> {
    let mut pairs: BTreeMap<ExprId, TrigonometricPair> = BTreeMap::new();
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
