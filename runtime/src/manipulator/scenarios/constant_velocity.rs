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
//! Summary (each name ends in its unit: `nm` N·m, `rad`, `rad_per_s`; `n`, `m`, `m_per_s` for a
//! prismatic joint; the fit uses samples from [`SETTLE_TIME`] after the ramp on):
//! `joint_number`, `velocity_command_rad_per_s`, `fit_samples`, `fit_span_rad` (distance the
//! joint travelled inside the fit window), `gravity_amplitude_fit_nm`,
//! `gravity_amplitude_true_nm`, `gravity_amplitude_error_relative`, `gravity_phase_fit_rad`,
//! `gravity_phase_true_rad`, `friction_fit_nm`, `friction_true_nm`, `friction_error_nm`,
//! `friction_error_relative`, `disturbance_error_rms_nm` and `disturbance_error_max_nm` (DOB
//! estimate vs the true `K_tn I − J_n q̈`), `disturbance_error_rms_vs_prediction_nm`,
//! `velocity_error_rms_rad_per_s`.

use std::f64::consts::PI;

use plantc_dsl::ir::{JointKind, Manipulator, Model};

use super::joint_motion::{JointMotion, one_joint_moving};
use super::{Arms, JointUnits, tracking_plot, unit_suffix};
use crate::friction::friction_torque;
use crate::manipulator::Arm;
use crate::manipulator::analysis::fit_sinusoid_with_offset;
use crate::metrics::{max_abs_error, rms, rms_error};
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
    // The truth's friction and gravity are what the fit is compared with.
    let moving = &arms.truth.joints()[joint_idx];
    let units = JointUnits::of(moving.kind);
    let joint = &manipulator.joints[joint_idx].name;
    let columns: Vec<(String, String)> = [
        ("position_command", units.position),
        ("velocity_command", units.velocity),
        ("disturbance_estimate", units.effort),
        ("disturbance_true", units.effort),
        ("disturbance_predicted", units.effort),
    ]
    .iter()
    .map(|(suffix, unit)| (format!("{joint}.{suffix}"), (*unit).to_owned()))
    .collect();

    let (gravity_cosine, gravity_sine) = true_gravity_coefficients(arms.truth, &plan);
    let friction_true = friction_torque(&moving.friction, plan.velocity);
    let nominal = &arm.joints()[joint_idx].motor;
    let mut fit = FitSamples::default();
    let motion = JointMotion {
        model,
        arms,
        manipulator,
        initial_positions: &plan.initial_positions,
        duration,
        options,
    };
    let trace = motion.run(
        &columns,
        |time| one_joint_moving(&plan.initial_positions, joint_idx, plan.reference(time)),
        |period| {
            let simulation = period.simulation;
            let disturbance_true = nominal.nominal_torque_constant
                * simulation.currents()[joint_idx]
                - nominal.nominal_inertia * simulation.accelerations()[joint_idx];
            let moving_position = simulation.positions()[joint_idx];
            let disturbance_predicted = match moving.kind {
                JointKind::Revolute => {
                    gravity_cosine * moving_position.cos() + gravity_sine * moving_position.sin()
                }
                JointKind::Prismatic => gravity_cosine,
            } + friction_true;
            let disturbance_estimate = period.output.disturbance[joint_idx];
            if plan.in_fit_window(period.time) {
                fit.angles.push(period.measurement.positions[joint_idx]);
                fit.estimates.push(disturbance_estimate);
                fit.truths.push(disturbance_true);
                fit.predictions.push(disturbance_predicted);
                fit.velocity_errors
                    .push(simulation.velocities()[joint_idx] - plan.velocity);
            }
            vec![
                period.reference.position[joint_idx],
                period.reference.velocity[joint_idx],
                disturbance_estimate,
                disturbance_true,
                disturbance_predicted,
            ]
        },
    )?;

    let (position, velocity, effort) = (
        unit_suffix(units.position),
        unit_suffix(units.velocity),
        unit_suffix(units.effort),
    );
    let mut summary = Summary::new();
    summary.insert("joint_number".into(), (joint_idx + 1) as f64);
    summary.insert(format!("velocity_command_{velocity}"), plan.velocity);
    summary.insert("fit_samples".into(), fit.angles.len() as f64);
    if let (Some(first), Some(last)) = (fit.angles.first(), fit.angles.last()) {
        summary.insert(format!("fit_span_{position}"), (last - first).abs());
    }
    summary.insert(format!("friction_true_{effort}"), friction_true);
    if !fit.angles.is_empty() {
        summary.insert(
            format!("disturbance_error_rms_{effort}"),
            rms_error(&fit.estimates, &fit.truths),
        );
        summary.insert(
            format!("disturbance_error_max_{effort}"),
            max_abs_error(&fit.estimates, &fit.truths),
        );
        summary.insert(
            format!("disturbance_error_rms_vs_prediction_{effort}"),
            rms_error(&fit.estimates, &fit.predictions),
        );
        summary.insert(
            format!("velocity_error_rms_{velocity}"),
            rms(&fit.velocity_errors),
        );
    }
    insert_fit(
        &mut summary,
        moving.kind,
        &fit,
        (gravity_cosine, gravity_sine),
        friction_true,
    );
    Ok(Outcome {
        trace,
        summary,
        plots: plots(joint, &units),
    })
}

/// The samples of the fit window.
#[derive(Default)]
struct FitSamples {
    angles: Vec<f64>,
    estimates: Vec<f64>,
    truths: Vec<f64>,
    predictions: Vec<f64>,
    velocity_errors: Vec<f64>,
}

/// The figures of a constant-velocity run of `joint`.
fn plots(joint: &str, units: &JointUnits) -> Vec<PlotSpec> {
    let disturbance_true = format!("{joint}.disturbance_true");
    vec![
        PlotSpec {
            file_name: "disturbance.png".into(),
            title: format!("{joint} disturbance: estimate vs truth vs A cos(q + phi) + f"),
            y_label: format!("torque [{}]", units.effort),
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
        tracking_plot(joint, "velocity", units.velocity),
        tracking_plot(joint, "position", units.position),
    ]
}

/// Adds the least-squares fit and its comparison with the truth, when the window allows it.
fn insert_fit(
    summary: &mut Summary,
    kind: JointKind,
    samples: &FitSamples,
    (gravity_cosine, gravity_sine): (f64, f64),
    friction_true: f64,
) {
    let (angles, estimates) = (&samples.angles, &samples.estimates);
    if angles.len() < MIN_FIT_SAMPLES {
        return;
    }
    let effort = unit_suffix(JointUnits::of(kind).effort);
    let friction_fit = match kind {
        JointKind::Revolute => {
            let Some(fit) = fit_sinusoid_with_offset(angles, estimates) else {
                return;
            };
            let amplitude_true = gravity_cosine.hypot(gravity_sine);
            summary.insert(format!("gravity_amplitude_fit_{effort}"), fit.amplitude);
            summary.insert(format!("gravity_amplitude_true_{effort}"), amplitude_true);
            if amplitude_true > 0.0 {
                summary.insert(
                    "gravity_amplitude_error_relative".into(),
                    (fit.amplitude - amplitude_true).abs() / amplitude_true,
                );
            }
            summary.insert("gravity_phase_fit_rad".into(), fit.phase);
            summary.insert(
                "gravity_phase_true_rad".into(),
                (-gravity_sine).atan2(gravity_cosine),
            );
            fit.offset
        }
        JointKind::Prismatic => {
            // A constant gravity force cannot be told apart from friction at one velocity, so
            // the friction figure is the mean estimate minus the model's gravity force.
            let mean = estimates.iter().sum::<f64>() / estimates.len() as f64;
            summary.insert(format!("gravity_constant_true_{effort}"), gravity_cosine);
            mean - gravity_cosine
        }
    };
    summary.insert(format!("friction_fit_{effort}"), friction_fit);
    summary.insert(
        format!("friction_error_{effort}"),
        (friction_fit - friction_true).abs(),
    );
    if friction_true != 0.0 {
        summary.insert(
            "friction_error_relative".into(),
            (friction_fit - friction_true).abs() / friction_true.abs(),
        );
    }
}
