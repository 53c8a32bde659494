//! `joint-step-jN`: the step response of joint `N`'s loop — the model's DOB-based acceleration
//! controller, a position step of joint `N`, every other joint held.
//!
//! Timeline: the arm is held for [`HOLD_TIME`] (the observers start from zero state), then the
//! position reference of joint `N` steps by `Δ`; the velocity and acceleration references stay
//! 0, as an operator's step command would. Held positions as in
//! [`super::constant_velocity::Plan`]. The step `Δ` is 0.1 rad (5 mm for a prismatic joint),
//! smaller when a quarter of the joint's usable range is smaller, and smaller when the first
//! period's acceleration demand `k_p Δ` would need more than half of the torque the motor
//! has left over gravity (`J_n k_p Δ ≤ ½ (K_tn I_max − |g_N|)`), so the response is the linear
//! loop's and not the current limit's.
//!
//! With an ideal disturbance observer the loop of joint `N` is `ë + k_v ė + k_p e = 0`; the
//! summary puts the ideal continuous response's figures, computed with the same definitions,
//! beside the simulated ones. The difference is what the observer's lag, the sample time, the
//! sensors and the coupling to the held joints cost.
//!
//! Summary (units end the names; `m` and `n` for a prismatic joint): `joint_number`,
//! `step_rad`, `settled`, `settling_time_2pct_s` (when settled), `settling_time_predicted_2pct_s`,
//! `overshoot_percent`, `overshoot_predicted_percent`, `steady_state_error_rad` (mean of the
//! last 10 % of the run), `held_joints_deviation_max_rad` (largest motion of a held joint of
//! the stepped joint's kind from its held position after the step), `current_peak_a` (of the stepped joint's current reference).
//!
//! On hardware: the same experiment is a step of one joint's position command with the others
//! holding, logged at the control rate; compare the settling time with
//! `settling_time_predicted_2pct_s` before raising the gains.

use plantc_dsl::ir::{JointKind, Manipulator, Model};

use super::constant_velocity::{HOLD_TIME, Plan};
use super::joint_motion::{JointMotion, one_joint_moving};
use super::{Arms, JointUnits, tracking_plot, unit_suffix};
use crate::manipulator::Arm;
use crate::metrics::step_response;
use crate::scenario::{Outcome, PlotSpec, RunOptions, ScenarioError, Series};
use crate::trace::Summary;

/// Settling band, as a fraction of the step.
pub const SETTLING_BAND: f64 = 0.02;
/// Shortest response simulated after the step, s.
pub const MIN_RESPONSE_TIME: f64 = 1.0;
/// Longest default response simulated after the step, s.
pub const MAX_RESPONSE_TIME: f64 = 30.0;

/// The step of one joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Index of the stepped joint.
    pub joint_idx: usize,
    /// Held positions of every joint before the step, rad (m).
    pub initial_positions: Vec<f64>,
    /// The step `Δ`, rad (m).
    pub size: f64,
    /// `k_p` of the stepped joint, 1/s².
    pub kp: f64,
    /// `k_v` of the stepped joint, 1/s.
    pub kv: f64,
}

impl Step {
    /// The step of joint `joint_idx` (module docs). `None` without an acceleration controller.
    pub fn new(arm: &Arm, manipulator: &Manipulator, joint_idx: usize) -> Option<Self> {
        let gains = manipulator.acceleration.as_ref()?;
        let (kp, kv) = (gains.kp[joint_idx], gains.kv[joint_idx]);
        let plan = Plan::new(arm, manipulator, joint_idx);
        let joint = &arm.joints()[joint_idx];
        let nominal: f64 = match joint.kind {
            JointKind::Revolute => 0.1,
            JointKind::Prismatic => 0.005,
        };
        let motor = &joint.motor;
        let peak = motor.nominal_torque_constant * motor.current_limit;
        let gravity = arm.gravity_torque(&plan.initial_positions)[joint_idx].abs();
        let headroom = (peak - gravity).max(0.1 * peak);
        let affordable = 0.5 * headroom / (motor.nominal_inertia * kp);
        let size = nominal.min(0.25 * plan.span).min(affordable);
        let mut initial_positions = plan.initial_positions;
        initial_positions[joint_idx] = plan.start + 0.5 * plan.span - 0.5 * size;
        Some(Step {
            joint_idx,
            initial_positions,
            size,
            kp,
            kv,
        })
    }

    /// Hold, then four ideal settling times (at least [`MIN_RESPONSE_TIME`], at most
    /// [`MAX_RESPONSE_TIME`]), s.
    pub fn default_duration(&self) -> f64 {
        let times: Vec<f64> = (0..=20_000)
            .map(|k| k as f64 * MAX_RESPONSE_TIME / 20_000.0)
            .collect();
        let ideal: Vec<f64> = times.iter().map(|&t| self.ideal_response(t)).collect();
        let predicted = step_response(&times, &ideal, (0.0, 1.0), 0.0, SETTLING_BAND);
        let response = predicted
            .settling_time
            .map_or(MAX_RESPONSE_TIME, |settling| {
                (4.0 * settling).clamp(MIN_RESPONSE_TIME, MAX_RESPONSE_TIME)
            });
        HOLD_TIME + response
    }

    /// `(q_cmd, q̇_cmd, q̈_cmd)` of the stepped joint at `time`.
    pub fn reference(&self, time: f64) -> (f64, f64, f64) {
        let start = self.initial_positions[self.joint_idx];
        if time < HOLD_TIME {
            (start, 0.0, 0.0)
        } else {
            (start + self.size, 0.0, 0.0)
        }
    }

    /// The ideal loop's unit step response `1 − e(t)/Δ`, `t` seconds after the step:
    /// `ë + k_v ė + k_p e = 0` from `e(0) = Δ`, `ė(0) = 0`.
    pub fn ideal_response(&self, t: f64) -> f64 {
        let (kp, kv) = (self.kp, self.kv);
        let discriminant = kv * kv - 4.0 * kp;
        let error = if discriminant.abs() <= 1e-9 * kv * kv {
            let omega = 0.5 * kv;
            (-omega * t).exp() * (1.0 + omega * t)
        } else if discriminant < 0.0 {
            let (sigma, omega) = (0.5 * kv, 0.5 * (-discriminant).sqrt());
            (-sigma * t).exp() * ((omega * t).cos() + sigma / omega * (omega * t).sin())
        } else {
            let root = discriminant.sqrt();
            let (fast, slow) = (0.5 * (-kv - root), 0.5 * (-kv + root));
            (fast * (slow * t).exp() - slow * (fast * t).exp()) / (fast - slow)
        };
        1.0 - error
    }
}

/// Runs the step of joint `joint_idx` for `duration` seconds.
pub fn run(
    model: &Model,
    arms: Arms<'_>,
    manipulator: &Manipulator,
    joint_idx: usize,
    duration: f64,
    options: &RunOptions,
) -> Result<Outcome, ScenarioError> {
    let step = Step::new(arms.model, manipulator, joint_idx).ok_or_else(|| {
        ScenarioError::Unsupported(
            "the model has no acceleration controller (controller acceleration { … })".into(),
        )
    })?;
    let kinds: Vec<JointKind> = arms.model.joints().iter().map(|joint| joint.kind).collect();
    let units = JointUnits::of(kinds[joint_idx]);
    let joint = &manipulator.joints[joint_idx].name;
    let columns = vec![(
        format!("{joint}.position_command"),
        units.position.to_owned(),
    )];
    let mut times = Vec::new();
    let mut positions = Vec::new();
    let mut held_deviation = 0.0f64;
    let mut current_peak = 0.0f64;
    let motion = JointMotion {
        model,
        arms,
        manipulator,
        initial_positions: &step.initial_positions,
        duration,
        options,
    };
    let trace = motion.run(
        &columns,
        |time| one_joint_moving(&step.initial_positions, joint_idx, step.reference(time)),
        |period| {
            let true_positions = period.simulation.positions();
            times.push(period.time);
            positions.push(true_positions[joint_idx]);
            for (other, (&position, &held)) in true_positions
                .iter()
                .zip(&step.initial_positions)
                .enumerate()
            {
                if other != joint_idx
                    && kinds[other] == kinds[joint_idx]
                    && period.time >= HOLD_TIME
                {
                    held_deviation = held_deviation.max((position - held).abs());
                }
            }
            current_peak = current_peak.max(period.output.current_reference[joint_idx].abs());
            vec![period.reference.position[joint_idx]]
        },
    )?;
    let summary = summarize(
        &step,
        &units,
        &times,
        &positions,
        held_deviation,
        current_peak,
    );
    let plots = vec![
        tracking_plot(joint, "position", units.position),
        PlotSpec {
            file_name: "current.png".into(),
            title: format!("{joint} motor current"),
            y_label: "current [A]".into(),
            series: vec![
                Series::measured(
                    format!("{joint}.current"),
                    format!("{joint} current, measured"),
                ),
                Series::reference(
                    format!("{joint}.current_reference"),
                    format!("{joint} current reference"),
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

/// The summary figures of one step (module docs).
fn summarize(
    step: &Step,
    units: &JointUnits,
    times: &[f64],
    positions: &[f64],
    held_deviation: f64,
    current_peak: f64,
) -> Summary {
    let position = unit_suffix(units.position);
    let start = step.initial_positions[step.joint_idx];
    let levels = (start, start + step.size);
    let ideal: Vec<f64> = times
        .iter()
        .map(|&t| start + step.size * step.ideal_response((t - HOLD_TIME).max(0.0)))
        .collect();
    let simulated = step_response(times, positions, levels, HOLD_TIME, SETTLING_BAND);
    let predicted = step_response(times, &ideal, levels, HOLD_TIME, SETTLING_BAND);
    let mut summary = Summary::new();
    summary.insert("joint_number".into(), (step.joint_idx + 1) as f64);
    summary.insert(format!("step_{position}"), step.size);
    summary.insert(
        "settled".into(),
        f64::from(u8::from(simulated.settling_time.is_some())),
    );
    if let Some(settling) = simulated.settling_time {
        summary.insert("settling_time_2pct_s".into(), settling);
    }
    if let Some(settling) = predicted.settling_time {
        summary.insert("settling_time_predicted_2pct_s".into(), settling);
    }
    summary.insert("overshoot_percent".into(), simulated.overshoot_percent);
    summary.insert(
        "overshoot_predicted_percent".into(),
        predicted.overshoot_percent,
    );
    summary.insert(
        format!("steady_state_error_{position}"),
        simulated.steady_state_error.abs(),
    );
    summary.insert(
        format!("held_joints_deviation_max_{position}"),
        held_deviation,
    );
    summary.insert("current_peak_a".into(), current_peak);
    summary
}
