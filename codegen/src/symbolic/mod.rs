//! The symbolic expression engine used to derive manipulator dynamics.
//!
//! ```text
//! derivation code --Arena::add/mul/sin...--> hash-consed DAG (simplified on construction)
//!     --count_operations--> OperationCount        --evaluate--> numbers (tests, cross-checks)
//!     --emit_body--> `let` bindings in topological order, dead-code free
//!     --Differentiator--> partial derivatives in the same DAG
//! ```
//!
//! [`arena`] states the invariants (operands precede users, hash-consing, canonical operand
//! order) and the simplification rules; [`vector`] adds 3-vector and 3×3 matrix helpers used by
//! the recursive dynamics algorithms.

pub mod arena;
pub mod count;
pub mod derivative;
pub mod emit;
pub mod evaluate;
pub mod vector;

pub use arena::{Arena, ExprId, InputVector, Node, Symbol};
pub use count::{count_operations, reachable};
pub use derivative::Differentiator;
pub use emit::{EmittedBody, Evaluation, emit_body};
pub use evaluate::{Inputs, evaluate, evaluate_all};
