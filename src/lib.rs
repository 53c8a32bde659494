//! `plantc`: compiles declarative mechanical-plant models into specialised, allocation-free
//! `no_std` Rust observers and controllers.
//!
//! This crate is the command-line tool and a thin facade over the workspace crates:
//! [`plantc_dsl`] (model language → IR), [`plantc_codegen`] (IR → Rust) and
//! [`plantc_runtime`] (IR → reference simulation).

pub mod cli;

pub use plantc_codegen as codegen;
pub use plantc_dsl as dsl;
pub use plantc_runtime as runtime;
