//! The integration tests of plantc-identify, one binary (ARCHITECTURE.md, "Build times"):
//! round trips from simulated logs back to the model, bad logs, and closed loops run with the
//! identified model. Run one file's tests with a filter:
//! `cargo test -p plantc-identify --test integration closed_loop::`.

mod common;

mod arm_round_trip;
mod bad_data;
mod chain_round_trip;
mod closed_loop;
