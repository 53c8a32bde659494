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
//! * `joint-step-jN`: a position step of joint `N`, the others held; settling time and
//!   overshoot against the ideal loop `ë + k_v ė + k_p e = 0`. See [`joint_step`].
//! * `trajectory`: every joint follows a minimum-jerk move out and back at once; tracking
//!   errors per joint. See [`trajectory`].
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
//! A force scenario can also close its loop with another implementation of the model's force
//! law than the runtime's ([`run_with_force_law`]), through the very same set-up.
//!
//! A model runs the subset [`list_for`] returns: constant-velocity tests, sweeps, joint steps
//! and the trajectory need a disturbance observer and an acceleration controller, force scenarios a force controller, a torque
//! estimator and a translational force axis.

pub mod constant_velocity;
pub mod force;
mod joint_motion;
pub mod joint_step;
pub mod trajectory;
pub mod velocity_sweep;

use plantc_dsl::ir::{JointKind, Manipulator, Model, TaskAxis};

use super::Arm;
use crate::scenario::{Outcome, PlotSpec, RunOptions, ScenarioError, ScenarioInfo, Series};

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

/// Scenario names of the joint steps of joints 1 … 12.
const STEP_NAMES: [&str; 12] = [
    "joint-step-j1",
    "joint-step-j2",
    "joint-step-j3",
    "joint-step-j4",
    "joint-step-j5",
    "joint-step-j6",
    "joint-step-j7",
    "joint-step-j8",
    "joint-step-j9",
    "joint-step-j10",
    "joint-step-j11",
    "joint-step-j12",
];

const STEP_DESCRIPTION: &str = "position step of one joint under acceleration control, the others held; settling and overshoot against the ideal loop";

/// `trajectory` entry (nominal duration: a one-second move out and back).
pub const TRAJECTORY: ScenarioInfo = ScenarioInfo {
    name: "trajectory",
    description: "every joint follows a minimum-jerk move out and back under acceleration control; tracking errors per joint",
    duration: constant_velocity::HOLD_TIME
        + 2.0 * (trajectory::MIN_MOVE_TIME + trajectory::DWELL_TIME),
};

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

/// Every scenario name this module knows (the per-joint scenarios for up to 12 joints, the
/// trajectory and both force scenarios), with nominal durations. A particular model runs the subset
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
        .chain(STEP_NAMES.iter().map(|&name| ScenarioInfo {
            name,
            description: STEP_DESCRIPTION,
            duration: constant_velocity::HOLD_TIME + joint_step::MIN_RESPONSE_TIME,
        }))
        .chain([TRAJECTORY, FORCE_STEP, FORCE_SINE])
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
        for (joint_idx, &name) in STEP_NAMES.iter().enumerate().take(arm.dof()) {
            if let Some(step) = joint_step::Step::new(&arm, manipulator, joint_idx) {
                scenarios.push(ScenarioInfo {
                    name,
                    description: STEP_DESCRIPTION,
                    duration: step.default_duration(),
                });
            }
        }
        scenarios.push(ScenarioInfo {
            duration: trajectory::Trajectory::new(&arm, manipulator).duration(),
            ..TRAJECTORY
        });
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
    let duration = checked_duration(model, arm, name, options)?;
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
    if let Some(joint_idx) = STEP_NAMES.iter().position(|&known| known == name) {
        return joint_step::run(model, arms, arm, joint_idx, duration, options);
    }
    if name == TRAJECTORY.name {
        return trajectory::run(model, arms, arm, duration, options);
    }
    let profile = if name == FORCE_STEP.name {
        force::Profile::Step
    } else {
        force::Profile::Sine
    };
    force::run(model, arms, arm, profile, duration, options)
}

/// Runs the force scenario `name` (`force-step` or `force-sine`) on `arm` exactly as [`run`]
/// does, but with `law` closing the loop instead of the runtime's reference controller: the
/// hook through which another implementation of the model's hybrid force/position law (the
/// generated `Controller`) runs the very same set-up, so that its trace can be compared with
/// the reference run's sample by sample (see [`force::ForceLaw`]).
pub fn run_with_force_law(
    model: &Model,
    arm: &Manipulator,
    name: &str,
    options: &RunOptions,
    law: &mut dyn force::ForceLaw,
) -> Result<Outcome, ScenarioError> {
    let duration = checked_duration(model, arm, name, options)?;
    let profile = if name == FORCE_STEP.name {
        force::Profile::Step
    } else if name == FORCE_SINE.name {
        force::Profile::Sine
    } else {
        return Err(ScenarioError::Unsupported(format!(
            "`{name}` is not a force scenario; a force law runs `{}` or `{}`",
            FORCE_STEP.name, FORCE_SINE.name
        )));
    };
    let model_arm = Arm::new(arm);
    let arms = Arms {
        model: &model_arm,
        truth: &model_arm,
    };
    force::run_with(model, arms, arm, profile, duration, options, law)
}

/// The duration scenario `name` runs for on `arm`: the option's, or the model's default;
/// an error if `arm` cannot run `name` or the duration is out of range.
fn checked_duration(
    model: &Model,
    arm: &Manipulator,
    name: &str,
    options: &RunOptions,
) -> Result<f64, ScenarioError> {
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
    Ok(duration)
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
        let JointUnits {
            position, velocity, ..
        } = JointUnits::of(joint.kind);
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

/// The units of a joint's position, velocity and effort, as trace columns write them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct JointUnits {
    pub position: &'static str,
    pub velocity: &'static str,
    pub effort: &'static str,
}

impl JointUnits {
    /// `rad`, `rad/s`, `N*m` for a revolute joint; `m`, `m/s`, `N` for a prismatic one.
    pub(crate) fn of(kind: JointKind) -> Self {
        match kind {
            JointKind::Revolute => JointUnits {
                position: "rad",
                velocity: "rad/s",
                effort: "N*m",
            },
            JointKind::Prismatic => JointUnits {
                position: "m",
                velocity: "m/s",
                effort: "N",
            },
        }
    }
}

/// The suffix of a summary figure in `unit`: `N*m` → `nm`, `rad/s` → `rad_per_s`, `A` → `a`
/// (the convention of every scenario's summary: the unit ends the name).
pub(crate) fn unit_suffix(unit: &str) -> String {
    unit.to_lowercase().replace('*', "").replace('/', "_per_")
}

/// The "reference vs response" figure of one joint's `quantity` (`position` or `velocity`),
/// drawn from the columns `<joint>.<quantity>_true` and `<joint>.<quantity>_command`.
pub(crate) fn tracking_plot(joint: &str, quantity: &str, unit: &str) -> PlotSpec {
    PlotSpec {
        file_name: format!("{quantity}.png"),
        title: format!("{joint} {quantity}: reference vs response"),
        y_label: format!("{quantity} [{unit}]"),
        series: vec![
            Series::truth(
                format!("{joint}.{quantity}_true"),
                format!("{joint} {quantity}"),
            ),
            Series::reference(
                format!("{joint}.{quantity}_command"),
                format!("{joint} {quantity} reference"),
            ),
        ],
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
