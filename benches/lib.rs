//! plantc's benchmarks; the library is empty, the benchmarks are the bench targets beside it:
//!
//! ```sh
//! cargo bench -p plantc-benches --bench controller  # generated controller and observer steps vs the runtime, ns/step
//! cargo bench -p plantc-benches --bench dynamics    # manipulator dynamics, ns per state (`-- --instructions`: callgrind)
//! cargo bench -p plantc-benches --bench simulate    # simulated seconds per wall second
//! ```
