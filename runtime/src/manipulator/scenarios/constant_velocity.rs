//! `constant-velocity-jN`: the gravity and friction measurement of Murakami, Yu & Ohnishi (1993), §II-C
//! (docs/THEORY.md §11).
//!
//! Joint `N` is driven through most of its range at constant velocity `ω` by the DOB-based
//! acceleration controller; every other joint is held at `0` (or the middle of its limits
//! when they exclude 0). Timeline: hold for [`HOLD_TIME`] (the observers start from zero
//! state), a smooth velocity ramp `ω (1 − cos(π τ/T))/2` of length [`RAMP_TIME`], then
//! constant velocity until the sweep ends.
//!
//! With `q̈ = 0` the disturbance of the moving revolute joint is
//! `τ_dis = g_N(q) + f_N(ω) + (C q̇)_N` and `(C q̇)_N = ½ ∂M_NN/∂q_N ω² = 0` (`M_NN` does not
//! depend on `q_N` in a serial chain), so `τ_dis = A cos(q_N + φ) + f_N(ω)`: the gravity torque
//! of one joint is exactly `a cos q_N + b sin q_N` (the potential is affine in the entries of
//! `Rot(axis, q_N)`), with `a = g_N(q_N = 0)` and `b = g_N(q_N = π/2)` — that is the truth the
//! fit is compared with. A prismatic joint's gravity torque is constant, so only the constant
//! `g_N + f_N(ω)` is fitted.
//!
//! Summary (SI units; the fit uses samples from [`SETTLE_TIME`] after the ramp on):
//! `fit_samples`, `fit_span` (distance the joint travelled inside the fit window),
//! `gravity_amplitude_fit/true/relative_error`, `gravity_phase_fit/true`,
//! `friction_fit/true/error`, `disturbance_rms_error` and `disturbance_max_error` (DOB estimate
//! vs the true `K_tn I − J_n q̈`), `disturbance_rms_error_vs_prediction`,
//! `velocity_rms_error`.

use std::f64::consts::PI;

use plantc_dsl::ir::{JointKind, Manipulator, Model};

use super::{
    Arms, joint_columns, joint_row, joint_units, numerical_failure, report_progress,
    trace_with_columns,
};
use crate::friction::friction_torque;
use crate::manipulator::Arm;
use crate::manipulator::analysis::{fit_sinusoid_with_offset, max_abs_error, rms, rms_error};
use crate::manipulator::control::{JointAccelerationController, JointReference};
use crate::manipulator::simulation::ArmSimulation;
use crate::scenario::{Outcome, PlotSpec, RunOptions, ScenarioError, Series};
use crate::trace::Summary;

/// Time the arm is held before the ramp, s.
pub const HOLD_TIME: f64 = 0.2;
/// Length of the velocity ramp, s.
pub const RAMP_TIME: f64 = 0.3;
/// Time after the ramp before samples enter the fit, s.
pub const SETTLE_TIME: f64 = 0.1;
/// Default duration of a full-turn sweep at 1 rad/s (the actual default depends on the
/// joint's limits and velocity, see [`Plan::default_duration`]), s.
pub const NOMINAL_DURATION: f64 = HOLD_TIME + RAMP_TIME + 2.0 * PI - 0.5 * RAMP_TIME;
/// Fewest samples the fit accepts.
pub const MIN_FIT_SAMPLES: usize = 50;

/// Where and how fast the moving joint goes.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Index of the moving joint.
    pub joint_idx: usize,
    /// Constant velocity `ω`, rad/s (m/s).
    pub velocity: f64,
    /// Position of the moving joint at the start, rad (m).
    pub start: f64,
    /// Distance travelled, rad (m).
    pub span: f64,
    /// Initial (and held) positions of all joints.
    pub initial_positions: Vec<f64>,
}

/// A usable sub-range `[lower, upper]` of a joint: 90 % of its limits, or the given default.
fn usable_range(arm: &Arm, manipulator: &Manipulator, joint_idx: usize) -> (f64, f64) {
    let default = match arm.joints()[joint_idx].kind {
        JointKind::Revolute => (-PI, PI),
        JointKind::Prismatic => (-0.1, 0.1),
    };
    manipulator.joints[joint_idx]
        .limits
        .map_or(default, |limits| {
            let margin = 0.05 * (limits.upper - limits.lower);
            (limits.lower + margin, limits.upper - margin)
        })
}

impl Plan {
    /// The plan for joint `joint_idx`.
    pub fn new(arm: &Arm, manipulator: &Manipulator, joint_idx: usize) -> Self {
        let initial_positions: Vec<f64> = (0..arm.dof())
            .map(|other| {
                let (lower, upper) = usable_range(arm, manipulator, other);
                if lower <= 0.0 && 0.0 <= upper {
                    0.0
                } else {
                    0.5 * (lower + upper)
                }
            })
            .collect();
        let (lower, upper) = usable_range(arm, manipulator, joint_idx);
        let (nominal_velocity, full_turn): (f64, f64) = match arm.joints()[joint_idx].kind {
            JointKind::Revolute => (1.0, 2.0 * PI),
            JointKind::Prismatic => (0.05, f64::INFINITY),
        };
        let velocity_limit = manipulator.joints[joint_idx]
            .limits
            .and_then(|limits| limits.velocity);
        let velocity =
            velocity_limit.map_or(nominal_velocity, |limit| nominal_velocity.min(0.5 * limit));
        let span = (upper - lower).min(full_turn);
        let start = 0.5 * (lower + upper) - 0.5 * span;
        let mut positions = initial_positions;
        positions[joint_idx] = start;
        Plan {
            joint_idx,
            velocity,
            start,
            span,
            initial_positions: positions,
        }
    }

    /// Hold, ramp, and the constant-velocity part up to the end of the span, s.
    pub fn default_duration(&self) -> f64 {
        HOLD_TIME + RAMP_TIME + (self.span - 0.5 * self.velocity * RAMP_TIME) / self.velocity
    }

    /// `(q_cmd, q̇_cmd, q̈_cmd)` of the moving joint at `time`.
    pub fn reference(&self, time: f64) -> (f64, f64, f64) {
        let since_hold = time - HOLD_TIME;
        let omega = self.velocity;
        if since_hold <= 0.0 {
            (self.start, 0.0, 0.0)
        } else if since_hold < RAMP_TIME {
            let phase = PI * since_hold / RAMP_TIME;
            (
                self.start + omega * (0.5 * since_hold - RAMP_TIME / (2.0 * PI) * phase.sin()),
                0.5 * omega * (1.0 - phase.cos()),
                0.5 * omega * PI / RAMP_TIME * phase.sin(),
            )
        } else {
            (
                self.start + omega * (0.5 * RAMP_TIME + (since_hold - RAMP_TIME)),
                omega,
                0.0,
            )
        }
    }

    /// Whether a sample at `time` enters the fit.
    pub fn in_fit_window(&self, time: f64) -> bool {
        time >= HOLD_TIME + RAMP_TIME + SETTLE_TIME
    }
}

/// The true gravity sinusoid of the moving joint with the others at their held positions:
/// `(a, b)` of `a cos q + b sin q`.
fn true_gravity_coefficients(arm: &Arm, plan: &Plan) -> (f64, f64) {
    let mut q = plan.initial_positions.clone();
    q[plan.joint_idx] = 0.0;
    let cosine = arm.gravity_torque(&q)[plan.joint_idx];
    q[plan.joint_idx] = 0.5 * PI;
    let sine = arm.gravity_torque(&q)[plan.joint_idx];
    (cosine, sine)
}

/// Runs the test of joint `joint_idx` for `duration` seconds.
pub fn run(
    model: &Model,
    arms: Arms<'_>,
    manipulator: &Manipulator,
    joint_idx: usize,
    duration: f64,
    options: &RunOptions,
) -> Result<Outcome, ScenarioError> {
    let arm = arms.model;
    let plan = Plan::new(arm, manipulator, joint_idx);
    let mut controller = JointAccelerationController::new(model, arm, manipulator)
        .map_err(|missing| ScenarioError::Unsupported(format!("the model has no {}", missing.0)))?;
    let mut simulation = ArmSimulation::new(
        arms.truth,
        &plan.initial_positions,
        model.sample_time,
        options.realistic_sensors,
        options.seed,
    );
    let n_joints = arm.dof();
    // The truth's friction and gravity are what the fit is compared with.
    let moving = &arms.truth.joints()[joint_idx];
    let (position_unit, velocity_unit, effort_unit) = joint_units(moving.kind);
    let number = joint_idx + 1;
    let joint_name = &manipulator.joints[joint_idx].name;
    let mut columns: Vec<(String, String)> = vec![("time".into(), "s".into())];
    columns.extend(joint_columns(manipulator));
    for (suffix, unit) in [
        ("position_command", position_unit),
        ("velocity_command", velocity_unit),
        ("disturbance_estimate", effort_unit),
        ("disturbance_true", effort_unit),
        ("disturbance_predicted", effort_unit),
    ] {
        columns.push((format!("{joint_name}.{suffix}"), unit.into()));
    }
    let mut trace = trace_with_columns(&columns);

    let (gravity_cosine, gravity_sine) = true_gravity_coefficients(arms.truth, &plan);
    let friction_true = friction_torque(&moving.friction, plan.velocity);
    let total_steps = (duration / model.sample_time).round() as usize;
    let mut fit_angles = Vec::new();
    let mut fit_estimates = Vec::new();
    let mut fit_truths = Vec::new();
    let mut fit_predictions = Vec::new();
    let mut fit_velocity_errors = Vec::new();
    for step in 0..total_steps {
        let time = step as f64 * model.sample_time;
        let measurement = simulation.measure();
        let (position_command, velocity_command, acceleration_command) = plan.reference(time);
        let mut reference = JointReference {
            position: plan.initial_positions.clone(),
            velocity: vec![0.0; n_joints],
            acceleration: vec![0.0; n_joints],
        };
        reference.position[joint_idx] = position_command;
        reference.velocity[joint_idx] = velocity_command;
        reference.acceleration[joint_idx] = acceleration_command;
        let output = controller.step(arm, &measurement, &reference);
        let true_positions = simulation.positions();
        let true_velocities = simulation.velocities();
        let true_accelerations = simulation.accelerations();
        let held_current = simulation.currents()[joint_idx];
        let nominal = &arm.joints()[joint_idx].motor;
        let disturbance_true = nominal.nominal_torque_constant * held_current
            - nominal.nominal_inertia * true_accelerations[joint_idx];
        let moving_position = true_positions[joint_idx];
        let disturbance_predicted = match moving.kind {
            JointKind::Revolute => {
                gravity_cosine * moving_position.cos() + gravity_sine * moving_position.sin()
            }
            JointKind::Prismatic => gravity_cosine,
        } + friction_true;
        let disturbance_estimate = output.disturbance[joint_idx];
        let mut row = vec![time];
        row.extend(joint_row(
            &measurement,
            &true_positions,
            &true_velocities,
            output.current_reference.as_slice(),
        ));
        row.extend([
            position_command,
            velocity_command,
            disturbance_estimate,
            disturbance_true,
            disturbance_predicted,
        ]);
        trace.push(row);
        if plan.in_fit_window(time) {
            fit_angles.push(measurement.positions[joint_idx]);
            fit_estimates.push(disturbance_estimate);
            fit_truths.push(disturbance_true);
            fit_predictions.push(disturbance_predicted);
            fit_velocity_errors.push(true_velocities[joint_idx] - plan.velocity);
        }
        simulation
            .advance(&output.current_reference)
            .map_err(numerical_failure)?;
        report_progress(options, step, total_steps);
    }

    let mut summary = Summary::new();
    summary.insert("joint".into(), number as f64);
    summary.insert("velocity_command".into(), plan.velocity);
    summary.insert("fit_samples".into(), fit_angles.len() as f64);
    if let (Some(first), Some(last)) = (fit_angles.first(), fit_angles.last()) {
        summary.insert("fit_span".into(), (last - first).abs());
    }
    summary.insert("friction_true".into(), friction_true);
    if !fit_angles.is_empty() {
        summary.insert(
            "disturbance_rms_error".into(),
            rms_error(&fit_estimates, &fit_truths),
        );
        summary.insert(
            "disturbance_max_error".into(),
            max_abs_error(&fit_estimates, &fit_truths),
        );
        summary.insert(
            "disturbance_rms_error_vs_prediction".into(),
            rms_error(&fit_estimates, &fit_predictions),
        );
        summary.insert("velocity_rms_error".into(), rms(&fit_velocity_errors));
    }
    insert_fit(
        &mut summary,
        moving.kind,
        &fit_angles,
        &fit_estimates,
        (gravity_cosine, gravity_sine),
        friction_true,
    );
    let joint = joint_name;
    let disturbance_true = format!("{joint}.disturbance_true");
    let plots = vec![
        PlotSpec {
            file_name: "disturbance.png".into(),
            title: format!("{joint} disturbance: estimate vs truth vs A cos(q + phi) + f"),
            y_label: format!("torque [{effort_unit}]"),
            series: vec![
                Series::truth(&disturbance_true, format!("{joint} disturbance, true")),
                Series::reference(
                    format!("{joint}.disturbance_predicted"),
                    format!("{joint} gravity and friction, A cos(q + phi) + f"),
                ),
                Series::estimate(
                    format!("{joint}.disturbance_estimate"),
                    format!("{joint} disturbance, observer estimate"),
                    &disturbance_true,
                ),
            ],
        },
        PlotSpec {
            file_name: "velocity.png".into(),
            title: format!("{joint} velocity: reference vs response"),
            y_label: format!("velocity [{velocity_unit}]"),
            series: vec![
                Series::truth(
                    format!("{joint}.velocity_true"),
                    format!("{joint} velocity"),
                ),
                Series::reference(
                    format!("{joint}.velocity_command"),
                    format!("{joint} velocity reference"),
                ),
            ],
        },
        PlotSpec {
            file_name: "position.png".into(),
            title: format!("{joint} position: reference vs response"),
            y_label: format!("position [{position_unit}]"),
            series: vec![
                Series::truth(
                    format!("{joint}.position_true"),
                    format!("{joint} position"),
                ),
                Series::reference(
                    format!("{joint}.position_command"),
                    format!("{joint} position reference"),
                ),
            ],
        },
    ];
    Ok(Outcome {
        trace,
        summary,
        plots,
    })
}

/// Adds the least-squares fit and its comparison with the truth, when the window allows it.
fn insert_fit(
    summary: &mut Summary,
    kind: JointKind,
    angles: &[f64],
    estimates: &[f64],
    (gravity_cosine, gravity_sine): (f64, f64),
    friction_true: f64,
) {
    if angles.len() < MIN_FIT_SAMPLES {
        return;
    }
    let friction_fit = match kind {
        JointKind::Revolute => {
            let Some(fit) = fit_sinusoid_with_offset(angles, estimates) else {
                return;
            };
            let amplitude_true = gravity_cosine.hypot(gravity_sine);
            summary.insert("gravity_amplitude_fit".into(), fit.amplitude);
            summary.insert("gravity_amplitude_true".into(), amplitude_true);
            if amplitude_true > 0.0 {
                summary.insert(
                    "gravity_amplitude_relative_error".into(),
                    (fit.amplitude - amplitude_true).abs() / amplitude_true,
                );
            }
            summary.insert("gravity_phase_fit".into(), fit.phase);
            summary.insert(
                "gravity_phase_true".into(),
                (-gravity_sine).atan2(gravity_cosine),
            );
            fit.offset
        }
        JointKind::Prismatic => {
            // A constant gravity force cannot be told apart from friction at one velocity, so
            // the friction figure is the mean estimate minus the model's gravity force.
            let mean = estimates.iter().sum::<f64>() / estimates.len() as f64;
            summary.insert("gravity_constant_true".into(), gravity_cosine);
            mean - gravity_cosine
        }
    };
    summary.insert("friction_fit".into(), friction_fit);
    summary.insert(
        "friction_error".into(),
        (friction_fit - friction_true).abs(),
    );
    if friction_true != 0.0 {
        summary.insert(
            "friction_relative_error".into(),
            (friction_fit - friction_true).abs() / friction_true.abs(),
        );
    }
}
