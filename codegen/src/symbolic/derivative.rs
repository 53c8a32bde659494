//! Forward-mode symbolic differentiation on the DAG.
//!
//! In: an [`Arena`], an expression and a [`Symbol`] (or a direction: a rate per symbol). Out:
//! an expression for the partial (or directional) derivative, built in the same arena (so it shares every subexpression with the original,
//! e.g. `∂ sin(q0)/∂q0` reuses the node `cos(q0)`). Derivatives are memoised per symbol in a
//! [`Differentiator`], so differentiating many outputs with respect to one symbol visits each
//! node once. Nodes that do not depend on the symbol have derivative exactly 0 and fold away.
//!
//! Rules: `(a ± b)' = a' ± b'`, `(ab)' = a'b + ab'`, `(a/b)' = (a'b − ab')/b²`,
//! `(sin a)' = a' cos a`, `(cos a)' = −a' sin a`, `(√a)' = a'/(2√a)`.

use std::collections::HashMap;

use super::arena::{Arena, ExprId, Node, Symbol};

/// Memoised derivatives along one direction of the symbols.
#[derive(Debug, Clone)]
pub struct Differentiator {
    /// `(symbol, its derivative)`; a symbol not listed has derivative 0, a `None` means 1.
    seeds: Vec<(Symbol, Option<ExprId>)>,
    memo: HashMap<ExprId, ExprId>,
}

impl Differentiator {
    /// Differentiates with respect to `symbol` (the partial derivative).
    pub fn new(symbol: Symbol) -> Self {
        Differentiator {
            seeds: vec![(symbol, None)],
            memo: HashMap::new(),
        }
    }

    /// The directional derivative `Σ_s ∂/∂s · ṡ` for the given `(s, ṡ)` pairs, e.g. the time
    /// derivative along the motion with `s = q_k`, `ṡ = q̇_k` (one sweep instead of one per
    /// symbol).
    pub fn along(seeds: Vec<(Symbol, ExprId)>) -> Self {
        Differentiator {
            seeds: seeds
                .into_iter()
                .map(|(symbol, rate)| (symbol, Some(rate)))
                .collect(),
            memo: HashMap::new(),
        }
    }

    /// `∂ expr / ∂ symbol`.
    pub fn derivative(&mut self, arena: &mut Arena, expr: ExprId) -> ExprId {
        // Iterative over the arena order below `expr`: operands precede users, so visiting ids
        // in increasing order guarantees operands' derivatives exist when a node needs them.
        let needed = super::count::reachable(arena, &[expr]);
        for (index, _) in needed
            .iter()
            .enumerate()
            .take(expr.index() + 1)
            .filter(|(_, needed)| **needed)
        {
            let id = arena.id_at(index);
            if self.memo.contains_key(&id) {
                continue;
            }
            let derivative = self.node_derivative(arena, id);
            self.memo.insert(id, derivative);
        }
        self.memo
            .get(&expr)
            .copied()
            .unwrap_or_else(|| arena.zero())
    }

    fn of(&self, arena: &mut Arena, id: ExprId) -> ExprId {
        match self.memo.get(&id) {
            Some(&derivative) => derivative,
            None => arena.zero(),
        }
    }

    fn node_derivative(&self, arena: &mut Arena, id: ExprId) -> ExprId {
        match arena.node(id) {
            Node::Constant(_) => arena.zero(),
            Node::Symbol(symbol) => match self.seeds.iter().find(|(seed, _)| *seed == symbol) {
                Some((_, Some(rate))) => *rate,
                Some((_, None)) => arena.one(),
                None => arena.zero(),
            },
            Node::Add(a, b) => {
                let (da, db) = (self.of(arena, a), self.of(arena, b));
                arena.add(da, db)
            }
            Node::Sub(a, b) => {
                let (da, db) = (self.of(arena, a), self.of(arena, b));
                arena.sub(da, db)
            }
            Node::Neg(a) => {
                let da = self.of(arena, a);
                arena.neg(da)
            }
            Node::Mul(a, b) => {
                let (da, db) = (self.of(arena, a), self.of(arena, b));
                let left = arena.mul(da, b);
                let right = arena.mul(a, db);
                arena.add(left, right)
            }
            Node::Div(a, b) => {
                let (da, db) = (self.of(arena, a), self.of(arena, b));
                let left = arena.mul(da, b);
                let right = arena.mul(a, db);
                let numerator = arena.sub(left, right);
                let denominator = arena.mul(b, b);
                arena.div(numerator, denominator)
            }
            Node::Sin(a) => {
                let da = self.of(arena, a);
                let cos = arena.cos(a);
                arena.mul(da, cos)
            }
            Node::Cos(a) => {
                let da = self.of(arena, a);
                let sin = arena.sin(a);
                let product = arena.mul(da, sin);
                arena.neg(product)
            }
        }
    }
}
