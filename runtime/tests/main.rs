//! The integration tests of plantc-runtime, one binary (ARCHITECTURE.md, "Build times"): the
//! physics, sensors, observers, dynamics and scenarios of the reference simulator. Run one
//! file's tests with a filter: `cargo test -p plantc-runtime --test integration chain_physics::`.

mod chain_fixtures;
mod chain_observer_accuracy;
mod chain_observers;
mod chain_physics;
mod chain_scenarios;
mod declared_sensors;
mod manipulator_dynamics;
mod manipulator_kinematics;
mod manipulator_observers;
mod manipulator_scenarios;
