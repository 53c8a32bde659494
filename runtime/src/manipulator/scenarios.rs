//! Named manipulator scenarios: what `plantc simulate MODEL --scenario NAME` runs for an arm.
//!
//! In: a model, its manipulator, a scenario name and [`RunOptions`]. Out: an [`Outcome`]
//! (trace with units, summary figures, plots) or a [`ScenarioError`].
//!
//! * `constant-velocity-jN` (`N` = 1 … number of joints): joint `N` moves at constant
//!   velocity under DOB-based acceleration control while the others are held; the
//!   disturbance estimate is compared with the truth and with the predicted
//!   `A cos(q + φ) + f(ω)`, and `[cos q, sin q, 1]` is fitted to it (docs/THEORY.md §11). See
//!   [`constant_velocity`].
//! * `force-step`: a force step against a wall normal to the first translational force axis
//!   (pushing along its negative direction, `−y` for the two-link arm) with position control
//!   on the position axes (a `+x` move). See [`force`].
//! * `force-sine`: the same wall, a sinusoidal force reference.
//! * `constant-velocity-sweep-jN`: the identification experiment of Murakami, Yu & Ohnishi §C (Fig. 8, Tables
//!   II–III): joint `N` moves at every velocity of a list, both signs, the others held; the
//!   log `plantc identify --experiment constant-velocity` reads. See [`velocity_sweep`].
//!
//! Trace columns shared by every scenario, per joint `<j>` (the joint's name): `<j>.position`,
//! `<j>.velocity`, `<j>.current` (what the sensors measured: the names of the identification
//! log format, so a trace is a log as it is), `<j>.position_true`, `<j>.velocity_true` and
//! `<j>.current_reference` (the command held over the next period).
//!
//! The simulated plant may be another model's of the same structure (`plantc simulate
//! --truth`, [`run_against`]); observers, controllers and every experiment come from the model.
//!
//! A model runs the subset [`list_for`] returns: constant-velocity tests need a disturbance
//! observer and an acceleration controller, force scenarios a force controller, a torque
//! estimator and a translational force axis.

pub mod constant_velocity;
pub mod force;
pub mod velocity_sweep;

use plantc_dsl::ir::{Manipulator, Model, TaskAxis};

use super::Arm;
use crate::scenario::{Outcome, RunOptions, ScenarioError, ScenarioInfo};

/// Scenario names of the constant-velocity tests of joints 1 … 12 (names must be `'static`).
const CONSTANT_VELOCITY_NAMES: [&str; 12] = [
    "constant-velocity-j1",
    "constant-velocity-j2",
    "constant-velocity-j3",
    "constant-velocity-j4",
    "constant-velocity-j5",
    "constant-velocity-j6",
    "constant-velocity-j7",
    "constant-velocity-j8",
    "constant-velocity-j9",
    "constant-velocity-j10",
    "constant-velocity-j11",
    "constant-velocity-j12",
];

const CONSTANT_VELOCITY_DESCRIPTION: &str = "move one joint at constant velocity, hold the others; fit gravity amplitude and friction to the disturbance estimate";

/// Scenario names of the velocity sweeps of joints 1 … 12.
const SWEEP_NAMES: [&str; 12] = [
    "constant-velocity-sweep-j1",
    "constant-velocity-sweep-j2",
    "constant-velocity-sweep-j3",
    "constant-velocity-sweep-j4",
    "constant-velocity-sweep-j5",
    "constant-velocity-sweep-j6",
    "constant-velocity-sweep-j7",
    "constant-velocity-sweep-j8",
    "constant-velocity-sweep-j9",
    "constant-velocity-sweep-j10",
    "constant-velocity-sweep-j11",
    "constant-velocity-sweep-j12",
];

const SWEEP_DESCRIPTION: &str = "identification experiment: one joint at every velocity of a list, both signs, the others held (gravity, friction table)";

/// `force-step` entry.
pub const FORCE_STEP: ScenarioInfo = ScenarioInfo {
    name: "force-step",
    description: "sensorless force step against a wall along the force axis, position control on the position axes",
    duration: force::STEP_DEFAULT_DURATION,
};

/// `force-sine` entry.
pub const FORCE_SINE: ScenarioInfo = ScenarioInfo {
    name: "force-sine",
    description: "sensorless sinusoidal force reference against a wall along the force axis",
    duration: force::SINE_DEFAULT_DURATION,
};

/// Every scenario name this module knows (constant-velocity tests for up to 12 joints and
/// both force scenarios), with nominal durations. A particular model runs the subset
/// [`list_for`] returns, whose durations are that model's defaults.
pub fn list() -> Vec<ScenarioInfo> {
    CONSTANT_VELOCITY_NAMES
        .iter()
        .map(|&name| ScenarioInfo {
            name,
            description: CONSTANT_VELOCITY_DESCRIPTION,
            duration: constant_velocity::NOMINAL_DURATION,
        })
        .chain(SWEEP_NAMES.iter().map(|&name| ScenarioInfo {
            name,
            description: SWEEP_DESCRIPTION,
            duration: constant_velocity::NOMINAL_DURATION,
        }))
        .chain([FORCE_STEP, FORCE_SINE])
        .collect()
}

/// The scenarios `manipulator` can run, with their default durations.
pub fn list_for(manipulator: &Manipulator) -> Vec<ScenarioInfo> {
    let arm = Arm::new(manipulator);
    let mut scenarios = Vec::new();
    if manipulator.observers.disturbance.is_some() && manipulator.acceleration.is_some() {
        for (joint_idx, &name) in CONSTANT_VELOCITY_NAMES.iter().enumerate().take(arm.dof()) {
            scenarios.push(ScenarioInfo {
                name,
                description: CONSTANT_VELOCITY_DESCRIPTION,
                duration: constant_velocity::Plan::new(&arm, manipulator, joint_idx)
                    .default_duration(),
            });
        }
        for (joint_idx, &name) in SWEEP_NAMES.iter().enumerate().take(arm.dof()) {
            scenarios.push(ScenarioInfo {
                name,
                description: SWEEP_DESCRIPTION,
                duration: velocity_sweep::Sweep::new(&arm, manipulator, joint_idx).duration(),
            });
        }
    }
    if force_scenarios_supported(manipulator) {
        scenarios.push(FORCE_STEP);
        scenarios.push(FORCE_SINE);
    }
    scenarios
}

fn force_scenarios_supported(manipulator: &Manipulator) -> bool {
    manipulator.observers.disturbance.is_some()
        && manipulator.observers.reaction_torque.is_some()
        && manipulator.force.as_ref().is_some_and(|force| {
            force
                .force_axes
                .iter()
                .any(|axis| matches!(axis, TaskAxis::X | TaskAxis::Y | TaskAxis::Z))
        })
}

/// Runs scenario `name` on `arm` (the manipulator of `model`).
pub fn run(
    model: &Model,
    arm: &Manipulator,
    name: &str,
    options: &RunOptions,
) -> Result<Outcome, ScenarioError> {
    run_against(model, arm, arm, name, options)
}

/// Runs scenario `name` with the observers and controllers of `arm` (the manipulator of
/// `model`) on the plant `true_arm`, of the same structure (see
/// [`crate::scenario::truth`]).
pub fn run_against(
    model: &Model,
    arm: &Manipulator,
    true_arm: &Manipulator,
    name: &str,
    options: &RunOptions,
) -> Result<Outcome, ScenarioError> {
    let available = list_for(arm);
    let Some(info) = available.iter().find(|info| info.name == name) else {
        let known_anywhere = list().iter().any(|info| info.name == name);
        return Err(if known_anywhere {
            ScenarioError::Unsupported(format!(
                "scenario `{name}` needs a joint, observer or controller this model does not have; it can run: {}",
                available
                    .iter()
                    .map(|info| info.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        } else {
            ScenarioError::Unknown {
                name: name.to_owned(),
                known: available.iter().map(|info| info.name).collect(),
            }
        });
    };
    let duration = match options.duration {
        None => info.duration,
        Some(duration) if duration.is_finite() && duration > 0.0 && duration <= 3600.0 => duration,
        Some(duration) => {
            return Err(ScenarioError::BadOption(format!(
                "duration must be a positive number of seconds up to 3600, got {duration}"
            )));
        }
    };
    if duration < 10.0 * model.sample_time {
        return Err(ScenarioError::BadOption(format!(
            "duration {duration} s is shorter than ten sample periods ({} s)",
            10.0 * model.sample_time
        )));
    }
    let arms = Arms {
        model: &Arm::new(arm),
        truth: &Arm::new(true_arm),
    };
    if let Some(joint_idx) = CONSTANT_VELOCITY_NAMES
        .iter()
        .position(|&known| known == name)
    {
        return constant_velocity::run(model, arms, arm, joint_idx, duration, options);
    }
    if let Some(joint_idx) = SWEEP_NAMES.iter().position(|&known| known == name) {
        return velocity_sweep::run(model, arms, arm, joint_idx, duration, options);
    }
    let profile = if name == FORCE_STEP.name {
        force::Profile::Step
    } else {
        force::Profile::Sine
    };
    force::run(model, arms, arm, profile, duration, options)
}

/// The arm the controllers are built from and the arm that is simulated.
#[derive(Clone, Copy)]
pub struct Arms<'a> {
    /// The model's arm: observers, controllers and the experiment's design.
    pub model: &'a Arm,
    /// The simulated plant (the model's own arm unless a truth is given).
    pub truth: &'a Arm,
}

/// The per-joint trace columns (module docs): `(name, unit)`.
pub(crate) fn joint_columns(manipulator: &Manipulator) -> Vec<(String, String)> {
    let mut columns = Vec::new();
    for joint in &manipulator.joints {
        let (position, velocity, _) = joint_units(joint.kind);
        let name = &joint.name;
        columns.push((format!("{name}.position"), position.into()));
        columns.push((format!("{name}.velocity"), velocity.into()));
        columns.push((format!("{name}.current"), "A".into()));
        columns.push((format!("{name}.position_true"), position.into()));
        columns.push((format!("{name}.velocity_true"), velocity.into()));
        columns.push((format!("{name}.current_reference"), "A".into()));
    }
    columns
}

/// The values of [`joint_columns`] for one period.
pub(crate) fn joint_row(
    measurement: &crate::manipulator::control::JointMeasurement,
    true_positions: &[f64],
    true_velocities: &[f64],
    current_reference: &[f64],
) -> Vec<f64> {
    let mut row = Vec::with_capacity(6 * true_positions.len());
    for joint_idx in 0..true_positions.len() {
        row.extend([
            measurement.positions[joint_idx],
            measurement.velocities[joint_idx],
            measurement.currents[joint_idx],
            true_positions[joint_idx],
            true_velocities[joint_idx],
            current_reference[joint_idx],
        ]);
    }
    row
}

/// Column headers as owned strings, turned into a [`crate::trace::Trace`].
pub(crate) fn trace_with_columns(columns: &[(String, String)]) -> crate::trace::Trace {
    crate::trace::Trace::new(
        columns
            .iter()
            .map(|(name, unit)| (name.as_str(), unit.as_str())),
    )
}

/// Unit of a joint's position, velocity and effort.
pub(crate) fn joint_units(
    kind: plantc_dsl::ir::JointKind,
) -> (&'static str, &'static str, &'static str) {
    match kind {
        plantc_dsl::ir::JointKind::Revolute => ("rad", "rad/s", "N*m"),
        plantc_dsl::ir::JointKind::Prismatic => ("m", "m/s", "N"),
    }
}

/// Reports progress every 1 % of `total_steps`.
pub(crate) fn report_progress(options: &RunOptions, step: usize, total_steps: usize) {
    if let Some(progress) = options.progress {
        let stride = (total_steps / 100).max(1);
        if step % stride == 0 || step + 1 == total_steps {
            progress((step + 1) as f64 / total_steps as f64);
        }
    }
}

/// A `ScenarioError` for a simulation that failed numerically.
pub(crate) fn numerical_failure(error: impl std::fmt::Display) -> ScenarioError {
    ScenarioError::Unsupported(format!("the simulation failed numerically: {error}"))
}
