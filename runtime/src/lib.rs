//! `plantc-runtime`: the generic reference simulator that generated code is checked against.
//!
//! It reads the IR only and never calls `plantc-codegen`: the two computing the same thing by
//! different routes is what makes the generated code trustworthy.

pub mod friction;
pub mod scenario;
pub mod trace;
pub mod manipulator;
