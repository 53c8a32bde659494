//! `force-step` and `force-sine`: sensorless workspace force control against a wall
//! (Murakami, Yu & Ohnishi (1993), §IV-C; docs/THEORY.md §10).
//!
//! Set-up, generic over any arm whose force controller has a translational force axis `e`
//! (the first one listed):
//!
//! * Configuration: the joint positions that maximise `σ_min(J_t)` over a fixed, seeded set
//!   of 400 random candidates within the joint limits (revolute joints also within ±2 rad),
//!   so the task Jacobian is well conditioned; the geometry does not depend on the run seed.
//! * Wall: normal `+e` through the tool's initial position (touching, no force), stiffness
//!   `k = ω_f²/K_f` and damping `b = 2 ζ ω_f / K_f` with `ω_f = g_min/4` (`g_min` the lowest
//!   torque-estimator bandwidth) and `ζ =` [`WALL_DAMPING_RATIO`] (a moderately damped
//!   surface): the force loop `δ̈ = K_f(F_cmd − k δ − b δ̇) − K_vf δ̇` then has its natural
//!   frequency a quarter of the estimator's bandwidth and the damping ratio
//!   `ζ + K_vf/(2 ω_f)`, `K_vf` the controller's `force_damping`.
//! * Force command `F_cmd = −F(t) e` (the robot pushes into the wall along `−e`, `−y` for the
//!   two-link arm). Step: `F = 0` before [`START_TIME`], [`FORCE_LEVEL`] after. Sine: a
//!   smooth ramp to [`FORCE_LEVEL`] over [`SINE_RAMP`], then
//!   `FORCE_LEVEL + SINE_AMPLITUDE sin(2π f (t − t_s))`.
//! * Position axes hold the initial pose; in `force-step` the first translational position
//!   axis also moves by [`POSITION_MOVE`] in its positive direction (`+x` for the two-link
//!   arm) between [`MOVE_START`] and `MOVE_START + MOVE_DURATION` (cosine profile).
//!
//! Summary (each name ends in its unit: `n` N, `m`, `s`; `_relative` figures are ratios):
//! `wall_stiffness_n_per_m`, `wall_damping_n_s_per_m`, `commanded_amplitude_n` (the step
//! height, the sine amplitude), `force_correlation` (estimate vs true contact force; for the
//! step from the step time on, for the sine after the transient), `force_estimate_rms_error_n`,
//! `force_estimate_max_error_n` and `force_estimate_rms_error_relative` (÷ the commanded
//! amplitude) after the transient ([`TRANSIENT`] after the step, or after the sine starts),
//! `force_tracking_rms_error_n` (true vs commanded) and its relative value,
//! `position_rms_error_m` on the translational position axes, and `near_singular_fraction`;
//! the step adds `settling_time_5pct_s` (true force within 5 % of the step),
//! `overshoot_percent` and `final_force_true_n`.

use std::f64::consts::PI;

use nalgebra::{Unit, Vector3, Vector6};
use plantc_dsl::ir::{JointKind, Manipulator, Model, TaskAxis};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{
    Arms, joint_columns, joint_row, numerical_failure, report_progress, trace_with_columns,
};
use crate::manipulator::Arm;
use crate::manipulator::control::{
    ForceControlOutput, HybridForceController, JointMeasurement, TaskReference, task_axes,
    task_jacobian,
};
use crate::manipulator::environment::Wall;
use crate::manipulator::simulation::ArmSimulation;
use crate::metrics::{correlation, max_abs_error, rms, rms_error, step_response};
use crate::scenario::{Outcome, PlotSpec, RunOptions, ScenarioError, Series};
use crate::trace::Summary;

/// Default duration of `force-step`, s.
pub const STEP_DEFAULT_DURATION: f64 = 1.5;
/// Default duration of `force-sine`, s.
pub const SINE_DEFAULT_DURATION: f64 = 3.0;
/// Time the force command starts, s (the observers settle from zero state before).
pub const START_TIME: f64 = 0.2;
/// Step height / sine mean, N.
pub const FORCE_LEVEL: f64 = 10.0;
/// Ramp to the sine's mean, s.
pub const SINE_RAMP: f64 = 0.3;
/// Sine amplitude, N.
pub const SINE_AMPLITUDE: f64 = 5.0;
/// Sine frequency, Hz.
pub const SINE_FREQUENCY: f64 = 1.0;
/// Time after the step (or the sine start) excluded from the error figures, s.
pub const TRANSIENT: f64 = 0.3;
/// Position move of the first translational position axis in `force-step`, m.
pub const POSITION_MOVE: f64 = 0.02;
/// Start of that move, s.
pub const MOVE_START: f64 = 0.6;
/// Length of that move, s.
pub const MOVE_DURATION: f64 = 0.6;

/// Which force reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profile {
    /// `force-step`.
    Step,
    /// `force-sine`.
    Sine,
}

impl Profile {
    /// The commanded amplitude the error figures are relative to, N: the step height or the
    /// sine amplitude.
    pub fn amplitude(self) -> f64 {
        match self {
            Profile::Step => FORCE_LEVEL,
            Profile::Sine => SINE_AMPLITUDE,
        }
    }
}

/// Start of the sinusoidal part, s.
const SINE_START: f64 = START_TIME + SINE_RAMP;

/// `½(1 − cos(π s))` for `s ∈ [0, 1]`, clamped outside.
pub fn smooth_unit_step(fraction: f64) -> f64 {
    0.5 * (1.0 - (PI * fraction.clamp(0.0, 1.0)).cos())
}

/// Force magnitude pushed into the wall at `time`, N.
pub fn force_magnitude(profile: Profile, time: f64) -> f64 {
    match profile {
        Profile::Step => {
            if time < START_TIME {
                0.0
            } else {
                FORCE_LEVEL
            }
        }
        Profile::Sine => {
            if time < SINE_START {
                FORCE_LEVEL * smooth_unit_step((time - START_TIME) / SINE_RAMP)
            } else {
                FORCE_LEVEL
                    + SINE_AMPLITUDE * (2.0 * PI * SINE_FREQUENCY * (time - SINE_START)).sin()
            }
        }
    }
}

/// Start of the window the error figures use, s.
pub fn error_window_start(profile: Profile) -> f64 {
    match profile {
        Profile::Step => START_TIME + TRANSIENT,
        Profile::Sine => SINE_START + TRANSIENT,
    }
}

/// Start of the window the correlation uses, s: the step time, or the error window's start.
pub fn correlation_window_start(profile: Profile) -> f64 {
    match profile {
        Profile::Step => START_TIME,
        Profile::Sine => error_window_start(profile),
    }
}

/// The configuration with the best-conditioned task Jacobian among seeded candidates.
pub fn working_configuration(arm: &Arm, manipulator: &Manipulator, axes: &[TaskAxis]) -> Vec<f64> {
    let mut random = ChaCha8Rng::seed_from_u64(0x00f0_7ce5);
    let ranges: Vec<(f64, f64)> = manipulator
        .joints
        .iter()
        .map(|joint| {
            let (lower, upper) = match joint.kind {
                JointKind::Revolute => (-2.0, 2.0),
                JointKind::Prismatic => (-0.1, 0.1),
            };
            joint.limits.map_or((lower, upper), |limits| {
                (limits.lower.max(lower), limits.upper.min(upper))
            })
        })
        .collect();
    let mut best = (f64::NEG_INFINITY, vec![0.0; arm.dof()]);
    for _ in 0..400 {
        let candidate: Vec<f64> = ranges
            .iter()
            .map(|&(lower, upper)| {
                if upper > lower {
                    random.random_range(lower..upper)
                } else {
                    lower
                }
            })
            .collect();
        let rows = task_jacobian(&arm.tool_jacobian(&candidate), axes);
        let smallest = rows.svd(false, false).singular_values.min();
        if smallest > best.0 {
            best = (smallest, candidate);
        }
    }
    best.1
}

/// Damping ratio the wall alone gives the force loop (module docs).
pub const WALL_DAMPING_RATIO: f64 = 0.3;

/// The wall for the force loop: see the module docs.
pub fn wall_for(
    force_axis_row: usize,
    tool_position: &Vector3<f64>,
    lowest_bandwidth: f64,
    force_gain: f64,
) -> Wall {
    let loop_frequency = lowest_bandwidth / 4.0;
    Wall {
        normal: Unit::new_unchecked(Vector3::from_fn(|row, _| {
            if row == force_axis_row { 1.0 } else { 0.0 }
        })),
        surface_point: *tool_position,
        stiffness: loop_frequency * loop_frequency / force_gain,
        damping: 2.0 * WALL_DAMPING_RATIO * loop_frequency / force_gain,
    }
}

/// The hybrid force/position law a force scenario closes its loop with, called once per
/// period with that period's measurement and task reference.
///
/// `plantc simulate` runs the runtime's [`HybridForceController`] ([`run`]); another
/// implementation of the model's law (the generated `Controller`, in the tests) runs through
/// the very same set-up, sensors and trace with [`run_with`], so the two closed loops can be
/// compared sample by sample. The scenario records and applies the output's
/// `current_reference`, `force_estimate` (on the task rows of [`task_axes`], in that order)
/// and `near_singular`.
pub trait ForceLaw {
    /// One control period.
    fn step(
        &mut self,
        measurement: &JointMeasurement,
        reference: &TaskReference,
    ) -> ForceControlOutput;
}

/// The runtime's reference controller of the model's arm, as a [`ForceLaw`].
struct ReferenceLaw<'a> {
    arm: &'a Arm,
    controller: HybridForceController,
}

impl ForceLaw for ReferenceLaw<'_> {
    fn step(
        &mut self,
        measurement: &JointMeasurement,
        reference: &TaskReference,
    ) -> ForceControlOutput {
        self.controller.step(self.arm, measurement, reference)
    }
}

/// Runs `force-step` or `force-sine` for `duration` seconds with the runtime's reference
/// controller.
pub fn run(
    model: &Model,
    arms: Arms<'_>,
    manipulator: &Manipulator,
    profile: Profile,
    duration: f64,
    options: &RunOptions,
) -> Result<Outcome, ScenarioError> {
    let controller = HybridForceController::new(model, arms.model, manipulator)
        .map_err(|missing| ScenarioError::Unsupported(format!("the model has no {}", missing.0)))?;
    let mut law = ReferenceLaw {
        arm: arms.model,
        controller,
    };
    run_with(
        model,
        arms,
        manipulator,
        profile,
        duration,
        options,
        &mut law,
    )
}

/// [`run`] with `law` in place of the runtime's reference controller (see [`ForceLaw`]).
pub fn run_with(
    model: &Model,
    arms: Arms<'_>,
    manipulator: &Manipulator,
    profile: Profile,
    duration: f64,
    options: &RunOptions,
    law: &mut dyn ForceLaw,
) -> Result<Outcome, ScenarioError> {
    let unsupported =
        |what: &str| ScenarioError::Unsupported(format!("force scenarios need {what}"));
    let gains = manipulator
        .force
        .as_ref()
        .ok_or_else(|| unsupported("a force controller"))?;
    let estimator = manipulator
        .observers
        .reaction_torque
        .as_ref()
        .ok_or_else(|| unsupported("a torque estimator"))?;
    let force_axis = *gains
        .force_axes
        .iter()
        .find(|axis| matches!(axis, TaskAxis::X | TaskAxis::Y | TaskAxis::Z))
        .ok_or_else(|| unsupported("a translational force axis"))?;
    if gains.kf <= 0.0 {
        return Err(unsupported("a positive force gain kf"));
    }
    let arm = arms.model;
    let axes = task_axes(gains);
    let initial_positions = working_configuration(arm, manipulator, &axes);
    let (initial_tool_position, initial_tool_rotation) = arm.tool_pose(&initial_positions);
    // The wall touches the simulated tool (the truth's, which may stand elsewhere).
    let (true_tool_position, _) = arms.truth.tool_pose(&initial_positions);
    let force_row = force_axis.jacobian_row();
    let lowest_bandwidth = estimator
        .bandwidth
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let wall = wall_for(force_row, &true_tool_position, lowest_bandwidth, gains.kf);
    let moving_axis = gains
        .position_axes
        .iter()
        .copied()
        .filter(|axis| matches!(axis, TaskAxis::X | TaskAxis::Y | TaskAxis::Z))
        .min();
    let translational_position_rows: Vec<usize> = gains
        .position_axes
        .iter()
        .map(|&axis| axis.jacobian_row())
        .filter(|&row| row < 3)
        .collect();
    let mut simulation = ArmSimulation::new(
        arms.truth,
        &initial_positions,
        model.sample_time,
        options.realistic_sensors,
        options.seed,
    );
    simulation.set_wall(Some(wall));

    let force_name = force_axis.name();
    let mut columns: Vec<(String, String)> = vec![("time".into(), "s".into())];
    columns.extend(joint_columns(manipulator));
    for name in ["x", "y", "z"] {
        columns.push((format!("tool_{name}_true"), "m".into()));
        columns.push((format!("tool_{name}_command"), "m".into()));
    }
    for &axis in &axes {
        let unit = if axis.jacobian_row() < 3 { "N" } else { "N*m" };
        columns.push((format!("force_{}_estimate", axis.name()), unit.into()));
    }
    columns.push((format!("force_{force_name}_true"), "N".into()));
    columns.push((format!("force_{force_name}_command"), "N".into()));
    columns.push(("wall_penetration".into(), "m".into()));
    columns.push(("near_singular".into(), "1".into()));
    let mut trace = trace_with_columns(&columns);

    let force_estimate_index = axes
        .iter()
        .position(|&axis| axis == force_axis)
        .unwrap_or(0);
    let total_steps = (duration / model.sample_time).round() as usize;
    let window_start = error_window_start(profile);
    let correlation_start = correlation_window_start(profile);
    let mut times = Vec::new();
    let (mut estimates, mut truths, mut commands) = (Vec::new(), Vec::new(), Vec::new());
    let mut position_errors = Vec::new();
    let mut near_singular_count = 0usize;
    for step in 0..total_steps {
        let time = step as f64 * model.sample_time;
        let measurement = simulation.measure();
        let mut position_command = initial_tool_position;
        if profile == Profile::Step {
            if let Some(axis) = moving_axis {
                position_command[axis.jacobian_row()] +=
                    POSITION_MOVE * smooth_unit_step((time - MOVE_START) / MOVE_DURATION);
            }
        }
        let force_command = -force_magnitude(profile, time);
        let mut force_vector = Vector6::zeros();
        force_vector[force_row] = force_command;
        let reference = TaskReference {
            position: position_command,
            rotation: initial_tool_rotation,
            force: force_vector,
        };
        let output = law.step(&measurement, &reference);
        let true_positions = simulation.positions();
        let true_velocities = simulation.velocities();
        let (tool_position, _) = arms.truth.tool_pose(&true_positions);
        let contact = simulation.tool_contact_force();
        let mut row = vec![time];
        row.extend(joint_row(
            &measurement,
            &true_positions,
            &true_velocities,
            output.current_reference.as_slice(),
        ));
        for axis_row in 0..3 {
            row.extend([tool_position[axis_row], position_command[axis_row]]);
        }
        row.extend(output.force_estimate.iter().copied());
        row.extend([
            contact[force_row],
            force_command,
            wall.penetration(&tool_position),
            if output.near_singular { 1.0 } else { 0.0 },
        ]);
        trace.push(row);
        near_singular_count += usize::from(output.near_singular);
        if time >= correlation_start {
            times.push(time);
            estimates.push(output.force_estimate[force_estimate_index]);
            truths.push(contact[force_row]);
            commands.push(force_command);
            if time >= window_start {
                for &axis_row in &translational_position_rows {
                    position_errors.push(tool_position[axis_row] - position_command[axis_row]);
                }
            }
        }
        simulation
            .advance(&output.current_reference)
            .map_err(numerical_failure)?;
        report_progress(options, step, total_steps);
    }

    let summary = summarise(
        profile,
        &times,
        &estimates,
        &truths,
        &commands,
        &position_errors,
        near_singular_count,
        total_steps,
        &wall,
    );
    let force_true = format!("force_{force_name}_true");
    let force_true_series =
        || Series::truth(&force_true, format!("contact force {force_name}, true"));
    let mut plots = vec![
        PlotSpec {
            file_name: "force-estimate.png".into(),
            title: "Contact force: sensorless estimate vs truth".into(),
            y_label: "force [N]".into(),
            series: vec![
                force_true_series(),
                Series::estimate(
                    format!("force_{force_name}_estimate"),
                    format!("contact force {force_name}, sensorless estimate"),
                    &force_true,
                ),
            ],
        },
        PlotSpec {
            file_name: "force-response.png".into(),
            title: "Contact force: reference vs response".into(),
            y_label: "force [N]".into(),
            series: vec![
                force_true_series(),
                Series::reference(
                    format!("force_{force_name}_command"),
                    format!("contact force {force_name}, reference"),
                ),
            ],
        },
    ];
    if let Some(axis) = moving_axis {
        let name = axis.name();
        plots.push(PlotSpec {
            file_name: "position-response.png".into(),
            title: format!("Tool {name}: reference vs response"),
            y_label: "position [m]".into(),
            series: vec![
                Series::truth(format!("tool_{name}_true"), format!("tool {name}, true")),
                Series::reference(
                    format!("tool_{name}_command"),
                    format!("tool {name}, reference"),
                ),
            ],
        });
    }
    Ok(Outcome {
        trace,
        summary,
        plots,
    })
}

#[allow(clippy::too_many_arguments)]
fn summarise(
    profile: Profile,
    times: &[f64],
    estimates: &[f64],
    truths: &[f64],
    commands: &[f64],
    position_errors: &[f64],
    near_singular_count: usize,
    total_steps: usize,
    wall: &Wall,
) -> Summary {
    let window_start = error_window_start(profile);
    let steady: Vec<usize> = (0..times.len())
        .filter(|&index| times[index] >= window_start)
        .collect();
    let pick = |values: &[f64]| {
        steady
            .iter()
            .map(|&index| values[index])
            .collect::<Vec<f64>>()
    };
    let (steady_estimates, steady_truths, steady_commands) =
        (pick(estimates), pick(truths), pick(commands));
    let amplitude = profile.amplitude();
    let mut summary = Summary::new();
    summary.insert("wall_stiffness_n_per_m".into(), wall.stiffness);
    summary.insert("wall_damping_n_s_per_m".into(), wall.damping);
    summary.insert("commanded_amplitude_n".into(), amplitude);
    summary.insert("samples_after_transient".into(), steady.len() as f64);
    summary.insert(
        "near_singular_fraction".into(),
        near_singular_count as f64 / total_steps.max(1) as f64,
    );
    let correlation_value = correlation(estimates, truths);
    if correlation_value.is_finite() {
        summary.insert("force_correlation".into(), correlation_value);
    }
    if !steady.is_empty() {
        let estimate_rms = rms_error(&steady_estimates, &steady_truths);
        let tracking_rms = rms_error(&steady_truths, &steady_commands);
        summary.insert("force_estimate_rms_error_n".into(), estimate_rms);
        summary.insert(
            "force_estimate_rms_error_relative".into(),
            estimate_rms / amplitude,
        );
        summary.insert(
            "force_estimate_max_error_n".into(),
            max_abs_error(&steady_estimates, &steady_truths),
        );
        summary.insert("force_tracking_rms_error_n".into(), tracking_rms);
        summary.insert(
            "force_tracking_rms_error_relative".into(),
            tracking_rms / amplitude,
        );
    }
    if !position_errors.is_empty() {
        summary.insert("position_rms_error_m".into(), rms(position_errors));
    }
    if profile == Profile::Step && !truths.is_empty() {
        let target = -FORCE_LEVEL;
        let response = step_response(times, truths, (0.0, target), START_TIME, 0.05);
        if let Some(settle) = response.settling_time {
            summary.insert("settling_time_5pct_s".into(), settle);
        }
        summary.insert("overshoot_percent".into(), response.overshoot_percent);
        if let Some(&last) = truths.last() {
            summary.insert("final_force_true_n".into(), last);
        }
    }
    summary
}
