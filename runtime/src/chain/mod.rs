//! The lumped flexible drive chain (docs/THEORY.md §4): the plant, and plain reference
//! implementations of every chain observer and controller the IR can request.
//!
//! In: a checked [`plantc_dsl::ir::Chain`] (and the model's sample time and discretisation).
//! Out: a continuous-time plant to integrate ([`plant`], stepped per control period by
//! [`simulation`]), discrete-time blocks that follow the step conventions of ARCHITECTURE.md
//! "Discrete-time conventions" exactly ([`lti`], [`observers`], [`position_observer`],
//! [`model_observer`], [`pid`], [`controller`]), the closed-loop run that records a trace
//! ([`run`], with its runaway guard [`watch`]), the summary figures computed from it
//! ([`crate::metrics`]), and the example models built in Rust ([`fixtures`]).
//!
//! Everything here uses dynamically sized nalgebra matrices and builds each block the
//! straightforward way (assemble the continuous system, discretise it with the matrix
//! exponential), so that it can serve as the oracle the generated code is checked against.

pub mod controller;
pub mod fixtures;
pub mod lti;
pub mod model_observer;
pub mod observers;
pub mod pid;
pub mod plant;
pub mod position_observer;
pub mod run;
pub mod simulation;
pub mod watch;
