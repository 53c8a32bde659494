//! `constant-velocity-sweep-jN`: the gravity and friction identification experiment of Murakami, Yu & Ohnishi
//! §C (Fig. 8, Tables II–III) — joint `N` runs at every velocity of a list, both signs, while
//! the others are held — recorded as the log `plantc identify --experiment constant-velocity`
//! reads.
//!
//! Design (from the model, as on hardware):
//! * Velocities: the non-zero speeds of the joint's friction table up to its velocity limit,
//!   ascending, so that every measured point lands on a row of the table; without a table
//!   `{0.05, 0.1, 0.2, 0.5, 1, 2} × u` (`u` = 1 rad/s, or 0.05 m/s for a prismatic joint)
//!   up to the limit.
//! * Every speed `v` is run twice, `+v` then `−v`, each a segment: cosine ramp from rest
//!   ([`RAMP_TIME`]), cruise at constant velocity, cosine ramp back to rest, pause
//!   ([`SWEEP_PAUSE`]). The `−v` segment returns the joint to where `+v` started.
//! * Cruise: over the joint's whole usable range (a full turn at most; range and held
//!   positions as in [`super::constant_velocity::Plan`]) when that takes at most
//!   [`FULL_SPAN_TIME`] — these segments determine the gravity sinusoid — else for
//!   [`SLOW_CRUISE_TIME`] from the start of the range; the slow segments need only the friction
//!   constant once the gravity is known from the fast ones.
//! * Control: the model's DOB-based acceleration controller tracks the profile; the arm starts
//!   held for [`HOLD_TIME`].
//!
//! Summary: `joint_number`, `segments`, `velocity_error_rms_relative_max` (largest RMS of `q̇ − v` over a
//! cruise after [`SETTLE_TIME`], relative to `|v|`), and for a revolute joint the truth's
//! gravity sinusoid with the others held, `gravity_amplitude_true_nm` and `gravity_phase_true_rad`
//! (`A cos(q + φ)`), for comparison with what identification finds.

use std::f64::consts::PI;

use plantc_dsl::ir::{JointKind, Manipulator, Model};

use super::constant_velocity::{HOLD_TIME, Plan, RAMP_TIME, SETTLE_TIME};
use super::joint_motion::{JointMotion, one_joint_moving};
use super::{Arms, JointUnits, tracking_plot};
use crate::manipulator::Arm;
use crate::metrics::rms;
use crate::scenario::{Outcome, PlotSpec, RunOptions, ScenarioError, Series};
use crate::trace::Summary;

/// Longest cruise over the whole range, s; slower speeds cruise for [`SLOW_CRUISE_TIME`].
pub const FULL_SPAN_TIME: f64 = 8.0;
/// Cruise of the slow segments, s.
pub const SLOW_CRUISE_TIME: f64 = 4.0;
/// Rest between segments, s.
pub const SWEEP_PAUSE: f64 = 0.1;
/// Speeds of a joint without a friction table, in units of 1 rad/s (0.05 m/s prismatic).
pub const DEFAULT_SPEEDS: [f64; 6] = [0.05, 0.1, 0.2, 0.5, 1.0, 2.0];

/// One run at constant velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// When its ramp starts, s.
    pub start_time: f64,
    /// Where the joint is then, rad (m).
    pub start_position: f64,
    /// The cruise velocity, rad/s (m/s).
    pub velocity: f64,
    /// Time at constant velocity, s.
    pub cruise: f64,
}

impl Segment {
    /// Ramp up, cruise and ramp down, s.
    pub fn length(&self) -> f64 {
        2.0 * RAMP_TIME + self.cruise
    }

    /// `(q, q̇, q̈)` at `since` seconds into the segment (clamped to it).
    fn at(&self, since: f64) -> (f64, f64, f64) {
        let v = self.velocity;
        let since = since.clamp(0.0, self.length());
        let ramp_phase = |tau: f64| PI * tau / RAMP_TIME;
        if since < RAMP_TIME {
            let phase = ramp_phase(since);
            (
                self.start_position + v * (0.5 * since - RAMP_TIME / (2.0 * PI) * phase.sin()),
                0.5 * v * (1.0 - phase.cos()),
                0.5 * v * PI / RAMP_TIME * phase.sin(),
            )
        } else if since < RAMP_TIME + self.cruise {
            (
                self.start_position + v * (0.5 * RAMP_TIME + since - RAMP_TIME),
                v,
                0.0,
            )
        } else {
            let tau = since - RAMP_TIME - self.cruise;
            let phase = ramp_phase(tau);
            (
                self.start_position
                    + v * (0.5 * RAMP_TIME
                        + self.cruise
                        + 0.5 * tau
                        + RAMP_TIME / (2.0 * PI) * phase.sin()),
                0.5 * v * (1.0 + phase.cos()),
                -0.5 * v * PI / RAMP_TIME * phase.sin(),
            )
        }
    }

    /// Whether `time` is in the cruise, at least [`SETTLE_TIME`] after the ramp.
    pub fn is_settled_cruise(&self, time: f64) -> bool {
        let since = time - self.start_time;
        since >= RAMP_TIME + SETTLE_TIME && since < RAMP_TIME + self.cruise
    }
}

/// The whole experiment of one joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Index of the moving joint.
    pub joint_idx: usize,
    /// Held positions of every joint (the moving one's: where it starts).
    pub initial_positions: Vec<f64>,
    /// The segments in time order.
    pub segments: Vec<Segment>,
}

impl Sweep {
    /// The sweep of joint `joint_idx` (module docs).
    pub fn new(arm: &Arm, manipulator: &Manipulator, joint_idx: usize) -> Self {
        let plan = Plan::new(arm, manipulator, joint_idx);
        let unit = match arm.joints()[joint_idx].kind {
            JointKind::Revolute => 1.0,
            JointKind::Prismatic => 0.05,
        };
        let joint = &manipulator.joints[joint_idx];
        let limit = joint
            .limits
            .and_then(|limits| limits.velocity)
            .unwrap_or(f64::INFINITY);
        let mut speeds: Vec<f64> = match &joint.friction.table {
            Some(table) => table.velocity.iter().map(|v| v.abs()).collect(),
            None => DEFAULT_SPEEDS.iter().map(|v| v * unit).collect(),
        };
        speeds.retain(|speed| *speed > 0.0 && *speed <= limit);
        speeds.sort_by(f64::total_cmp);
        speeds.dedup();
        let mut segments = Vec::new();
        let mut time = HOLD_TIME;
        for speed in speeds {
            let full = plan.span / speed - RAMP_TIME;
            let cruise = if full > 0.0 && full <= FULL_SPAN_TIME {
                full
            } else {
                SLOW_CRUISE_TIME
            };
            for velocity in [speed, -speed] {
                let start_position = if velocity > 0.0 {
                    plan.start
                } else {
                    plan.start + speed * (RAMP_TIME + cruise)
                };
                segments.push(Segment {
                    start_time: time,
                    start_position,
                    velocity,
                    cruise,
                });
                time += 2.0 * RAMP_TIME + cruise + SWEEP_PAUSE;
            }
        }
        Sweep {
            joint_idx,
            initial_positions: plan.initial_positions,
            segments,
        }
    }

    /// The whole experiment, s.
    pub fn duration(&self) -> f64 {
        self.segments.last().map_or(HOLD_TIME, |last| {
            last.start_time + last.length() + SWEEP_PAUSE
        })
    }

    /// `(q_cmd, q̇_cmd, q̈_cmd)` of the moving joint at `time`.
    pub fn reference(&self, time: f64) -> (f64, f64, f64) {
        let start = self.initial_positions[self.joint_idx];
        let current = self
            .segments
            .iter()
            .rev()
            .find(|segment| segment.start_time <= time);
        match current {
            None => (start, 0.0, 0.0),
            Some(segment) => segment.at(time - segment.start_time),
        }
    }
}

/// Runs the sweep of joint `joint_idx` for `duration` seconds.
pub fn run(
    model: &Model,
    arms: Arms<'_>,
    manipulator: &Manipulator,
    joint_idx: usize,
    duration: f64,
    options: &RunOptions,
) -> Result<Outcome, ScenarioError> {
    let sweep = Sweep::new(arms.model, manipulator, joint_idx);
    let kind = arms.model.joints()[joint_idx].kind;
    let units = JointUnits::of(kind);
    let joint = &manipulator.joints[joint_idx].name;
    let columns: Vec<(String, String)> = [
        ("position_command", units.position),
        ("velocity_command", units.velocity),
        ("disturbance_estimate", units.effort),
    ]
    .iter()
    .map(|(suffix, unit)| (format!("{joint}.{suffix}"), (*unit).to_owned()))
    .collect();
    let mut velocity_errors: Vec<Vec<f64>> = vec![Vec::new(); sweep.segments.len()];
    let motion = JointMotion {
        model,
        arms,
        manipulator,
        initial_positions: &sweep.initial_positions,
        duration,
        options,
    };
    let trace = motion.run(
        &columns,
        |time| one_joint_moving(&sweep.initial_positions, joint_idx, sweep.reference(time)),
        |period| {
            let velocity = period.simulation.velocities()[joint_idx];
            for (segment, errors) in sweep.segments.iter().zip(&mut velocity_errors) {
                if segment.is_settled_cruise(period.time) {
                    errors.push((velocity - segment.velocity) / segment.velocity);
                }
            }
            vec![
                period.reference.position[joint_idx],
                period.reference.velocity[joint_idx],
                period.output.disturbance[joint_idx],
            ]
        },
    )?;
    let mut summary = Summary::new();
    summary.insert("joint_number".into(), (joint_idx + 1) as f64);
    summary.insert("segments".into(), sweep.segments.len() as f64);
    let worst = velocity_errors
        .iter()
        .filter(|errors| !errors.is_empty())
        .map(|errors| rms(errors))
        .fold(0.0, f64::max);
    summary.insert("velocity_error_rms_relative_max".into(), worst);
    if kind == JointKind::Revolute {
        let mut q = sweep.initial_positions.clone();
        q[joint_idx] = 0.0;
        let cosine = arms.truth.gravity_torque(&q)[joint_idx];
        q[joint_idx] = 0.5 * PI;
        let sine = arms.truth.gravity_torque(&q)[joint_idx];
        summary.insert("gravity_amplitude_true_nm".into(), cosine.hypot(sine));
        summary.insert("gravity_phase_true_rad".into(), (-sine).atan2(cosine));
    }
    let plots = vec![
        tracking_plot(joint, "velocity", units.velocity),
        PlotSpec {
            file_name: "disturbance.png".into(),
            title: format!("{joint} disturbance estimate"),
            y_label: format!("torque [{}]", units.effort),
            series: vec![Series::reference(
                format!("{joint}.disturbance_estimate"),
                format!("{joint} disturbance, observer estimate"),
            )],
        },
        tracking_plot(joint, "position", units.position),
    ];
    Ok(Outcome {
        trace,
        summary,
        plots,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_pair_of_segments_returns_to_its_start_and_the_profile_is_continuous() {
        let segment = Segment {
            start_time: 1.0,
            start_position: 0.5,
            velocity: 2.0,
            cruise: 1.5,
        };
        let (end, end_velocity, _) = segment.at(segment.length());
        assert!((end - (0.5 + 2.0 * (RAMP_TIME + 1.5))).abs() < 1e-12);
        assert!(end_velocity.abs() < 1e-12);
        let step = 1e-6;
        for since in [RAMP_TIME, RAMP_TIME + 1.5] {
            let (before, before_velocity, _) = segment.at(since - step);
            let (after, after_velocity, _) = segment.at(since + step);
            assert!((after - before - 2.0 * 2.0 * step).abs() < 1e-9);
            assert!((after_velocity - before_velocity).abs() < 1e-6);
        }
    }
}
