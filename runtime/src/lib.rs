//! `plantc-runtime`: the generic reference simulator that generated code is checked against.
//!
//! It reads the IR only and never calls `plantc-codegen`: the two computing the same thing by
//! different routes is what makes the generated code trustworthy.

pub mod bode;
pub mod chain;
pub mod divergence;
pub mod friction;
pub mod integrate;
pub mod manipulator;
pub mod metrics;
pub mod plot;
pub mod progress;
pub mod scenario;
pub mod sensors;
pub mod trace;
