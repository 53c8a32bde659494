//! A small numeric interpreter for the DAG.
//!
//! In: an [`Arena`] and the values of its symbols. Out: the value of every node (one forward
//! pass in arena order, valid because operands precede users). This is how the engine and the
//! symbolic dynamics are tested without compiling generated code, and how the Lagrangian
//! cross-check compares two derivations numerically.

use super::arena::{Arena, ExprId, InputVector, Node, Symbol};

/// Values of the three input arrays.
#[derive(Debug, Clone, Copy)]
pub struct Inputs<'a> {
    /// `q`.
    pub position: &'a [f64],
    /// `qd`.
    pub velocity: &'a [f64],
    /// `qdd`.
    pub acceleration: &'a [f64],
}

impl Inputs<'_> {
    fn value(&self, symbol: Symbol) -> f64 {
        let vector = match symbol.vector {
            InputVector::Position => self.position,
            InputVector::Velocity => self.velocity,
            InputVector::Acceleration => self.acceleration,
        };
        // A symbol outside the given inputs reads as NaN so that a test notices it.
        vector.get(symbol.index).copied().unwrap_or(f64::NAN)
    }
}

/// The value of every node of `arena` for the given inputs.
pub fn evaluate_all(arena: &Arena, inputs: Inputs<'_>) -> Vec<f64> {
    let mut values: Vec<f64> = Vec::with_capacity(arena.len());
    for node in arena.nodes() {
        let value_of = |id: ExprId| values[id.index()];
        let value = match *node {
            Node::Constant(bits) => f64::from_bits(bits),
            Node::Symbol(symbol) => inputs.value(symbol),
            Node::Add(a, b) => value_of(a) + value_of(b),
            Node::Sub(a, b) => value_of(a) - value_of(b),
            Node::Mul(a, b) => value_of(a) * value_of(b),
            Node::Div(a, b) => value_of(a) / value_of(b),
            Node::Neg(a) => -value_of(a),
            Node::Sin(a) => value_of(a).sin(),
            Node::Cos(a) => value_of(a).cos(),
        };
        values.push(value);
    }
    values
}

/// The values of `outputs` for the given inputs.
pub fn evaluate(arena: &Arena, outputs: &[ExprId], inputs: Inputs<'_>) -> Vec<f64> {
    let values = evaluate_all(arena, inputs);
    outputs.iter().map(|id| values[id.index()]).collect()
}
