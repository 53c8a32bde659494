//! The integration tests of plantc-tests, one binary: the generated code of every model
//! (compiled in by the build script as `plantc_tests::generated` and its siblings) against the
//! runtime, the firmware-grade claims, the generated crate as a dependency, URDF imports and
//! the repository's own references. One binary instead of one per file: each binary linked the
//! optimised runtime and generated code again, and the files' tests now share both cores
//! (ARCHITECTURE.md, "Build times"). Run one file's tests with a filter:
//! `cargo test -p plantc-tests --test integration chain_lockstep::`.

#[macro_use]
mod manipulator_control_driver;

mod chain_lockstep;
mod chain_loop_analysis;
mod chain_single_precision;
mod chain_variants;
mod controller_faults;
mod firmware_grade;
mod generated_crate;
mod manipulator_control_force;
mod manipulator_control_lockstep;
mod manipulator_differential;
mod manipulator_observers;
mod references;
mod urdf_import;
