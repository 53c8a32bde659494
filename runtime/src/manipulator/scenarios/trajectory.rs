//! `trajectory`: every joint at once follows a smooth point-to-point move and back under the
//! model's DOB-based acceleration controller — the tracking test of the whole arm, where the
//! joints' coupling (inertia, Coriolis and gravity the observers must reject) is at work.
//!
//! Profile: from the held positions of [`super::constant_velocity::Plan`] (every joint at 0,
//! or the middle of its limits when they exclude 0), each joint moves by `Δ_j` along a
//! minimum-jerk (quintic) path `q = q₀ + Δ s(τ)`, `s = 10τ³ − 15τ⁴ + 6τ⁵`, `τ = t/T`, rests
//! for [`DWELL_TIME`], returns the same way and rests again. `Δ_j` is 0.5 rad (20 mm
//! prismatic), at most a quarter of the joint's usable range, with alternating signs from
//! joint to joint so that the coupling does not cancel; `T` is at least [`MIN_MOVE_TIME`] and
//! long enough that the peak velocity `15 Δ / (8 T)` stays within half of every joint's
//! velocity limit. Position, velocity and acceleration references are the path's exact
//! derivatives.
//!
//! Summary (units end the names; `m` for a prismatic joint): `move_time_s`, per joint
//! `<joint>.displacement_rad` (`Δ_j`), `<joint>.tracking_error_rms_rad` and `<joint>.tracking_error_max_rad` (true position −
//! reference, over the whole run), `<joint>.current_peak_a`.
//!
//! On hardware: command the same quintic moves (the trace's `<joint>.position_command`,
//! `velocity_command` and `acceleration_command` columns are the references sample by sample)
//! and compare the logged tracking errors with these figures.

use plantc_dsl::ir::{JointKind, Manipulator, Model};

use super::constant_velocity::{HOLD_TIME, Plan};
use super::joint_motion::JointMotion;
use super::{Arms, JointUnits, tracking_plot, unit_suffix};
use crate::manipulator::Arm;
use crate::manipulator::control::JointReference;
use crate::metrics::rms;
use crate::scenario::{Outcome, RunOptions, ScenarioError};
use crate::trace::Summary;

/// Shortest move, s.
pub const MIN_MOVE_TIME: f64 = 1.0;
/// Rest after each move, s.
pub const DWELL_TIME: f64 = 0.5;
/// `max_τ ṡ(τ)` of the minimum-jerk path: the peak velocity is this times `Δ / T`.
const PEAK_VELOCITY_FACTOR: f64 = 15.0 / 8.0;

/// The out-and-back move of every joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Where every joint starts and ends, rad (m).
    pub initial_positions: Vec<f64>,
    /// `Δ_j`, rad (m).
    pub displacements: Vec<f64>,
    /// `T`, s.
    pub move_time: f64,
}

impl Trajectory {
    /// The trajectory of `arm` (module docs).
    pub fn new(arm: &Arm, manipulator: &Manipulator) -> Self {
        let mut initial_positions = Vec::with_capacity(arm.dof());
        let mut displacements = Vec::with_capacity(arm.dof());
        let mut move_time = MIN_MOVE_TIME;
        for joint_idx in 0..arm.dof() {
            let plan = Plan::new(arm, manipulator, joint_idx);
            let nominal: f64 = match arm.joints()[joint_idx].kind {
                JointKind::Revolute => 0.5,
                JointKind::Prismatic => 0.02,
            };
            let size = nominal.min(0.25 * plan.span);
            let sign = if joint_idx % 2 == 0 { 1.0 } else { -1.0 };
            initial_positions.push(plan.initial_positions[joint_idx]);
            // Keep the move inside the usable range: start from the held position when the
            // move fits on its side, else move the other way.
            let centre = plan.start + 0.5 * plan.span;
            let held = plan.initial_positions[joint_idx];
            let fits = (held + sign * size - centre).abs() <= 0.5 * plan.span;
            displacements.push(if fits { sign * size } else { -sign * size });
            if let Some(limit) = manipulator.joints[joint_idx]
                .limits
                .and_then(|limits| limits.velocity)
            {
                move_time = move_time.max(PEAK_VELOCITY_FACTOR * size / (0.5 * limit));
            }
        }
        Trajectory {
            initial_positions,
            displacements,
            move_time,
        }
    }

    /// Hold, move out, dwell, move back, dwell, s.
    pub fn duration(&self) -> f64 {
        HOLD_TIME + 2.0 * (self.move_time + DWELL_TIME)
    }

    /// The reference of every joint at `time`.
    pub fn reference(&self, time: f64) -> JointReference {
        let period = self.move_time + DWELL_TIME;
        let since = time - HOLD_TIME;
        // (progress along the path, its time derivatives per unit Δ), and where the move starts.
        let (moving, origin, direction) = if since < 0.0 {
            (None, 0.0, 1.0)
        } else if since < period {
            (Some(since), 0.0, 1.0)
        } else {
            (Some(since - period), 1.0, -1.0)
        };
        let (s, ds, dds) = match moving {
            Some(t) if t < self.move_time => minimum_jerk(t / self.move_time),
            Some(_) => (1.0, 0.0, 0.0),
            None => (0.0, 0.0, 0.0),
        };
        let scale = 1.0 / self.move_time;
        let mut reference = JointReference {
            position: Vec::with_capacity(self.displacements.len()),
            velocity: Vec::with_capacity(self.displacements.len()),
            acceleration: Vec::with_capacity(self.displacements.len()),
        };
        for (&start, &delta) in self.initial_positions.iter().zip(&self.displacements) {
            reference
                .position
                .push(start + delta * (origin + direction * s));
            reference.velocity.push(delta * direction * ds * scale);
            reference
                .acceleration
                .push(delta * direction * dds * scale * scale);
        }
        reference
    }
}

/// `(s, ds/dτ, d²s/dτ²)` of the minimum-jerk path at `τ ∈ [0, 1]`.
fn minimum_jerk(tau: f64) -> (f64, f64, f64) {
    let (t2, t3) = (tau * tau, tau * tau * tau);
    (
        t3 * (10.0 - 15.0 * tau + 6.0 * t2),
        30.0 * t2 * (1.0 - 2.0 * tau + t2),
        60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2),
    )
}

/// Runs the trajectory for `duration` seconds.
pub fn run(
    model: &Model,
    arms: Arms<'_>,
    manipulator: &Manipulator,
    duration: f64,
    options: &RunOptions,
) -> Result<Outcome, ScenarioError> {
    let trajectory = Trajectory::new(arms.model, manipulator);
    let units: Vec<JointUnits> = arms
        .model
        .joints()
        .iter()
        .map(|joint| JointUnits::of(joint.kind))
        .collect();
    let mut columns = Vec::new();
    for (joint, units) in manipulator.joints.iter().zip(&units) {
        let name = &joint.name;
        columns.push((
            format!("{name}.position_command"),
            units.position.to_owned(),
        ));
        columns.push((
            format!("{name}.velocity_command"),
            units.velocity.to_owned(),
        ));
        columns.push((
            format!("{name}.acceleration_command"),
            format!("{}^2", units.velocity),
        ));
    }
    let dof = arms.model.dof();
    let mut errors: Vec<Vec<f64>> = vec![Vec::new(); dof];
    let mut current_peaks = vec![0.0f64; dof];
    let motion = JointMotion {
        model,
        arms,
        manipulator,
        initial_positions: &trajectory.initial_positions,
        duration,
        options,
    };
    let trace = motion.run(
        &columns,
        |time| trajectory.reference(time),
        |period| {
            let positions = period.simulation.positions();
            let mut row = Vec::with_capacity(3 * dof);
            for joint_idx in 0..dof {
                errors[joint_idx].push(positions[joint_idx] - period.reference.position[joint_idx]);
                current_peaks[joint_idx] =
                    current_peaks[joint_idx].max(period.output.current_reference[joint_idx].abs());
                row.extend([
                    period.reference.position[joint_idx],
                    period.reference.velocity[joint_idx],
                    period.reference.acceleration[joint_idx],
                ]);
            }
            row
        },
    )?;
    let mut summary = Summary::new();
    summary.insert("move_time_s".into(), trajectory.move_time);
    for (joint_idx, joint) in manipulator.joints.iter().enumerate() {
        let (name, position) = (&joint.name, unit_suffix(units[joint_idx].position));
        let joint_errors = &errors[joint_idx];
        summary.insert(
            format!("{name}.displacement_{position}"),
            trajectory.displacements[joint_idx],
        );
        summary.insert(
            format!("{name}.tracking_error_rms_{position}"),
            rms(joint_errors),
        );
        summary.insert(
            format!("{name}.tracking_error_max_{position}"),
            joint_errors
                .iter()
                .fold(0.0f64, |worst, e| worst.max(e.abs())),
        );
        summary.insert(format!("{name}.current_peak_a"), current_peaks[joint_idx]);
    }
    let plots = manipulator
        .joints
        .iter()
        .zip(&units)
        .map(|(joint, units)| {
            let mut plot = tracking_plot(&joint.name, "position", units.position);
            plot.file_name = format!("{}-position.png", joint.name);
            plot
        })
        .collect();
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
    fn the_minimum_jerk_path_is_smooth_at_both_ends_and_its_derivatives_agree() {
        assert_eq!(minimum_jerk(0.0), (0.0, 0.0, 0.0));
        let (end, end_velocity, end_acceleration) = minimum_jerk(1.0);
        assert!((end - 1.0).abs() < 1e-15 && end_velocity.abs() < 1e-12);
        assert!(end_acceleration.abs() < 1e-12);
        let (_, peak, _) = minimum_jerk(0.5);
        assert!((peak - PEAK_VELOCITY_FACTOR).abs() < 1e-12);
        let h = 1e-6;
        for tau in [0.1, 0.37, 0.5, 0.83] {
            let (before, before_velocity, _) = minimum_jerk(tau - h);
            let (after, after_velocity, _) = minimum_jerk(tau + h);
            let (_, velocity, acceleration) = minimum_jerk(tau);
            assert!(((after - before) / (2.0 * h) - velocity).abs() < 1e-8);
            assert!(((after_velocity - before_velocity) / (2.0 * h) - acceleration).abs() < 1e-6);
        }
    }
}
