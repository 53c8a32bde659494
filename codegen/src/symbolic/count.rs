//! Reachability and operation counts over a DAG.
//!
//! In: an [`Arena`] and the output ids of one generated function. Out: the set of nodes those
//! outputs depend on ([`reachable`]) and how many arithmetic operations evaluating exactly
//! those nodes once costs (an [`OperationCount`] with no comparisons). Constants and symbols cost nothing; a negation counts
//! as one add/sub (the simplifier absorbs most of them into subtractions). Because the arena is
//! hash-consed, a shared subexpression is counted once, which is what the emitted code does.

use super::arena::{Arena, ExprId, Node};
use crate::emit::OperationCount;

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
pub fn count_operations(arena: &Arena, outputs: &[ExprId]) -> OperationCount {
    let needed = reachable(arena, outputs);
    let mut count = OperationCount::default();
    for (node, needed) in arena.nodes().iter().zip(needed) {
        if !needed {
            continue;
        }
        match node {
            Node::Constant(_) | Node::Symbol(_) => {}
            Node::Add(..) | Node::Sub(..) | Node::Neg(_) => count.additions += 1,
            Node::Mul(..) => count.multiplications += 1,
            Node::Div(..) => count.divisions += 1,
            Node::Sin(_) | Node::Cos(_) => count.sines_cosines += 1,
        }
    }
    count
}
