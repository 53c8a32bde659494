//! Reachability and operation counts over a DAG.
//!
//! In: an [`Arena`] and the output ids of one generated function. Out: the set of nodes those
//! outputs depend on ([`reachable`]) and how many arithmetic operations evaluating exactly
//! those nodes once costs ([`OpCount`]). Constants and symbols cost nothing; a negation counts
//! as one add/sub (the simplifier absorbs most of them into subtractions). Because the arena is
//! hash-consed, a shared subexpression is counted once, which is what the emitted code does.

use super::arena::{Arena, ExprId, Node};

/// Operation counts of one generated function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct OpCount {
    /// Multiplications.
    pub mul: usize,
    /// Additions, subtractions and negations.
    pub add: usize,
    /// Divisions.
    pub div: usize,
    /// Sines and cosines.
    pub sin_cos: usize,
    /// Square roots.
    pub sqrt: usize,
}

impl OpCount {
    /// All floating-point operations together (the figure published tools report as flops).
    pub fn total(&self) -> usize {
        self.mul + self.add + self.div + self.sin_cos + self.sqrt
    }
}

impl std::ops::Add for OpCount {
    type Output = OpCount;

    fn add(self, other: OpCount) -> OpCount {
        OpCount {
            mul: self.mul + other.mul,
            add: self.add + other.add,
            div: self.div + other.div,
            sin_cos: self.sin_cos + other.sin_cos,
            sqrt: self.sqrt + other.sqrt,
        }
    }
}

/// `reachable[i]` is true when node `i` is needed to compute one of `outputs`.
pub fn reachable(arena: &Arena, outputs: &[ExprId]) -> Vec<bool> {
    let mut needed = vec![false; arena.len()];
    for output in outputs {
        needed[output.index()] = true;
    }
    // Operands precede their users, so one backward sweep finds every dependency.
    for index in (0..arena.len()).rev() {
        if needed[index] {
            for operand in arena.nodes()[index].operands() {
                needed[operand.index()] = true;
            }
        }
    }
    needed
}

/// Counts the operations needed to evaluate `outputs`, each shared node once.
pub fn count_operations(arena: &Arena, outputs: &[ExprId]) -> OpCount {
    let needed = reachable(arena, outputs);
    let mut count = OpCount::default();
    for (node, needed) in arena.nodes().iter().zip(needed) {
        if !needed {
            continue;
        }
        match node {
            Node::Constant(_) | Node::Symbol(_) => {}
            Node::Add(..) | Node::Sub(..) | Node::Neg(_) => count.add += 1,
            Node::Mul(..) => count.mul += 1,
            Node::Div(..) => count.div += 1,
            Node::Sin(_) | Node::Cos(_) => count.sin_cos += 1,
            Node::Sqrt(_) => count.sqrt += 1,
        }
    }
    count
}
