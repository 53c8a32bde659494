//! Reference controllers: the joint-space acceleration controller with disturbance
//! compensation and the workspace hybrid force/position controller (docs/THEORY.md §8.3, §10).
//!
//! In: per sample a [`JointMeasurement`] and a reference. Out: motor current references,
//! saturated at each motor's current limit, plus the estimates the controller used. The first
//! step starts every observer from its measurement ([`super::observers`]), so with the arm on
//! its reference the first current command is the current that was flowing.
//!
//! # Joint-space acceleration control (IR `AccelerationController`)
//!
//! ```text
//! q̈_ref = q̈_cmd + K_v (q̇_cmd − q̇) + K_p (q_cmd − q)
//! I_ref = clamp((J_n q̈_ref + τ̂_dis)/K_tn, −I_max, I_max)
//! ```
//!
//! With `τ̂_dis ≈ τ_dis = K_tn I − J_n q̈` the joint behaves as the nominal inertia
//! `J_n q̈ = J_n q̈_ref`: the disturbance observer cancels gravity, coupling and friction.
//!
//! # Workspace hybrid force/position control (IR `ForceController`)
//!
//! Task rows: the union of the force and position axes, ordered `x y z rx ry rz`; `J_t` is
//! those rows of the tool Jacobian (`m × n`), `λ` the singularity damping, and
//! `J# = J_tᵀ (J_t J_tᵀ + λ² 1)⁻¹` the damped least-squares inverse (used always, so the
//! control law is continuous; away from singularities it differs from `J_t⁻¹` by a relative
//! `λ²/σ²`). Per sample:
//!
//! ```text
//! F̂     = J#ᵀ τ̂_ext = (J_t J_tᵀ + λ² 1)⁻¹ J_t τ̂_ext     force the tool exerts on the environment
//! near_singular = σ_min(J_t) ≤ λ      (i.e. J_t J_tᵀ − λ² 1 is not positive definite)
//! e     = x_cmd − x (translation rows),  ½ Σ_c r_c × r_cmd,c (rotation rows, r_c columns of R)
//! ẍ_ref = S_p (K_p e − K_v J_t q̇) + S_f (K_f (F_cmd − F̂) − K_vf J_t q̇)
//! q̈_ref = J# (ẍ_ref − (J̇ q̇)_t)
//! ```
//!
//! `K_vf` is the model's `force_damping` (0 gives the law of Murakami, Yu & Ohnishi (1993); docs/THEORY.md §10.3). Without it a
//! force axis is a double integrator driven by the force error: in free space, or whenever the
//! estimate matches the command, any velocity along it persists, so the tool drifts off a
//! surface before a force step and then hits it.
//!
//! then the per-joint final stage above with that `q̈_ref`. `S_p`, `S_f` select the position
//! and force rows. A redundant arm (`n > m`) gets no null-space control: its self-motion is
//! left to the disturbance-compensated joints, which hold it only through friction.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};
use plantc_dsl::ir::{ForceController, Model, TaskAxis};

use super::Arm;
use super::observers::{DisturbanceObserver, TorqueEstimate, TorqueEstimator};

/// The controlled task axes: force ∪ position axes, in Jacobian row order.
pub fn task_axes(force: &ForceController) -> Vec<TaskAxis> {
    let mut axes: Vec<TaskAxis> = force
        .force_axes
        .iter()
        .chain(&force.position_axes)
        .copied()
        .collect();
    axes.sort();
    axes.dedup();
    axes
}

/// The rows `axes` of a 6 × n Jacobian.
pub fn task_jacobian(jacobian: &DMatrix<f64>, axes: &[TaskAxis]) -> DMatrix<f64> {
    DMatrix::from_fn(axes.len(), jacobian.ncols(), |row, column| {
        jacobian[(axes[row].jacobian_row(), column)]
    })
}

/// `J_t J_tᵀ + λ² 1`, the matrix both damped solves use.
fn damped_gram(task_jacobian: &DMatrix<f64>, damping: f64) -> DMatrix<f64> {
    let rows = task_jacobian.nrows();
    task_jacobian * task_jacobian.transpose() + DMatrix::identity(rows, rows) * (damping * damping)
}

/// `σ_min(J_t) ≤ λ`: the damped inverse departs strongly from the exact one.
pub fn is_near_singular(task_jacobian: &DMatrix<f64>, damping: f64) -> bool {
    let rows = task_jacobian.nrows();
    let shifted = task_jacobian * task_jacobian.transpose()
        - DMatrix::identity(rows, rows) * (damping * damping);
    shifted.cholesky().is_none()
}

/// `F̂ = (J_t J_tᵀ + λ² 1)⁻¹ J_t τ̂_ext`, and whether `J_t` is near a singularity.
pub fn task_force_estimate(
    task_jacobian: &DMatrix<f64>,
    external_torque: &DVector<f64>,
    damping: f64,
) -> (DVector<f64>, bool) {
    let right_hand_side = task_jacobian * external_torque;
    // λ > 0 makes the damped Gram matrix positive definite, so the factorisation succeeds;
    // a zero vector is returned only if the IR invariant λ > 0 were broken.
    let force = damped_gram(task_jacobian, damping).cholesky().map_or_else(
        || DVector::zeros(task_jacobian.nrows()),
        |factor| factor.solve(&right_hand_side),
    );
    (force, is_near_singular(task_jacobian, damping))
}

/// `J# v = J_tᵀ (J_t J_tᵀ + λ² 1)⁻¹ v`.
pub fn damped_inverse_apply(
    task_jacobian: &DMatrix<f64>,
    vector: &DVector<f64>,
    damping: f64,
) -> DVector<f64> {
    damped_gram(task_jacobian, damping).cholesky().map_or_else(
        || DVector::zeros(task_jacobian.ncols()),
        |factor| task_jacobian.transpose() * factor.solve(vector),
    )
}

/// Orientation error `½ Σ_c r_c × r_cmd,c` (zero when `rotation == command`).
pub fn orientation_error(rotation: &Matrix3<f64>, command: &Matrix3<f64>) -> Vector3<f64> {
    (0..3).fold(Vector3::zeros(), |sum, column| {
        sum + 0.5 * rotation.column(column).cross(&command.column(column))
    })
}

/// Measured joint quantities at one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct JointMeasurement {
    /// Joint positions, rad (m).
    pub positions: Vec<f64>,
    /// Joint velocities, rad/s (m/s).
    pub velocities: Vec<f64>,
    /// Motor currents, A.
    pub currents: Vec<f64>,
}

/// `I_ref = clamp((J_n q̈_ref + τ̂_dis)/K_tn, ±I_max)` for every joint.
pub fn current_reference(
    arm: &Arm,
    acceleration_reference: &DVector<f64>,
    disturbance: &DVector<f64>,
) -> DVector<f64> {
    DVector::from_fn(arm.dof(), |joint_idx, _| {
        let motor = &arm.joints()[joint_idx].motor;
        let unsaturated = (motor.nominal_inertia * acceleration_reference[joint_idx]
            + disturbance[joint_idx])
            / motor.nominal_torque_constant;
        unsaturated.clamp(-motor.current_limit, motor.current_limit)
    })
}

/// Joint-space reference of one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct JointReference {
    /// `q_cmd`, rad (m).
    pub position: Vec<f64>,
    /// `q̇_cmd`, rad/s (m/s).
    pub velocity: Vec<f64>,
    /// `q̈_cmd`, rad/s² (m/s²).
    pub acceleration: Vec<f64>,
}

/// What the joint controller computed at one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct JointControlOutput {
    /// Current references, A.
    pub current_reference: DVector<f64>,
    /// `τ̂_dis`, N·m (N).
    pub disturbance: DVector<f64>,
    /// Torque estimator output, when the model asks for one.
    pub torque_estimate: Option<TorqueEstimate>,
}

/// Why a controller cannot be built for a model.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MissingPart(pub String);

/// Joint-space acceleration controller with DOB compensation (and, if the model asks for
/// one, the torque estimator running alongside).
#[derive(Debug, Clone, PartialEq)]
pub struct JointAccelerationController {
    disturbance_observer: DisturbanceObserver,
    torque_estimator: Option<TorqueEstimator>,
    kp: Vec<f64>,
    kv: Vec<f64>,
}

impl JointAccelerationController {
    /// Needs the model's disturbance observer and acceleration controller.
    pub fn new(
        model: &Model,
        arm: &Arm,
        manipulator: &plantc_dsl::ir::Manipulator,
    ) -> Result<Self, MissingPart> {
        let observer = manipulator.observers.disturbance.as_ref().ok_or_else(|| {
            MissingPart("a disturbance observer (observer disturbance { … })".into())
        })?;
        let gains = manipulator.acceleration.as_ref().ok_or_else(|| {
            MissingPart("an acceleration controller (controller acceleration { … })".into())
        })?;
        Ok(JointAccelerationController {
            disturbance_observer: DisturbanceObserver::new(
                arm,
                observer,
                model.sample_time,
                model.discretization,
            ),
            torque_estimator: manipulator
                .observers
                .reaction_torque
                .as_ref()
                .map(|observer| {
                    TorqueEstimator::new(arm, observer, model.sample_time, model.discretization)
                }),
            kp: gains.kp.clone(),
            kv: gains.kv.clone(),
        })
    }

    /// One control period.
    pub fn step(
        &mut self,
        arm: &Arm,
        measurement: &JointMeasurement,
        reference: &JointReference,
    ) -> JointControlOutput {
        let disturbance =
            self.disturbance_observer
                .step(arm, &measurement.currents, &measurement.velocities);
        let torque_estimate = self.torque_estimator.as_mut().map(|estimator| {
            estimator.step(
                arm,
                &measurement.positions,
                &measurement.velocities,
                &measurement.currents,
            )
        });
        let acceleration_reference = DVector::from_fn(arm.dof(), |joint_idx, _| {
            reference.acceleration[joint_idx]
                + self.kv[joint_idx]
                    * (reference.velocity[joint_idx] - measurement.velocities[joint_idx])
                + self.kp[joint_idx]
                    * (reference.position[joint_idx] - measurement.positions[joint_idx])
        });
        JointControlOutput {
            current_reference: current_reference(arm, &acceleration_reference, &disturbance),
            disturbance,
            torque_estimate,
        }
    }
}

/// Task-space reference of one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskReference {
    /// Tool position command, m (base frame).
    pub position: Vector3<f64>,
    /// Tool orientation command.
    pub rotation: Matrix3<f64>,
    /// Force command `[f; moment]` the tool should exert on the environment, N (N·m), base
    /// frame; only the force axes are used.
    pub force: Vector6<f64>,
}

/// What the hybrid controller computed at one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceControlOutput {
    /// Current references, A.
    pub current_reference: DVector<f64>,
    /// `τ̂_dis`, N·m (N).
    pub disturbance: DVector<f64>,
    /// The torque estimator's output.
    pub torque_estimate: TorqueEstimate,
    /// `F̂` on the task rows (see [`HybridForceController::axes`]).
    pub force_estimate: DVector<f64>,
    /// Whether the damped inverse was far from the exact one (`σ_min(J_t) ≤ λ`).
    pub near_singular: bool,
}

/// Workspace hybrid force/position controller.
#[derive(Debug, Clone, PartialEq)]
pub struct HybridForceController {
    disturbance_observer: DisturbanceObserver,
    torque_estimator: TorqueEstimator,
    gains: ForceController,
    axes: Vec<TaskAxis>,
}

impl HybridForceController {
    /// Needs the model's disturbance observer, torque estimator and force controller.
    pub fn new(
        model: &Model,
        arm: &Arm,
        manipulator: &plantc_dsl::ir::Manipulator,
    ) -> Result<Self, MissingPart> {
        let disturbance = manipulator.observers.disturbance.as_ref().ok_or_else(|| {
            MissingPart("a disturbance observer (observer disturbance { … })".into())
        })?;
        let reaction = manipulator
            .observers
            .reaction_torque
            .as_ref()
            .ok_or_else(|| {
                MissingPart("a torque estimator (observer reaction_torque { … })".into())
            })?;
        let gains = manipulator
            .force
            .as_ref()
            .ok_or_else(|| MissingPart("a force controller (controller force { … })".into()))?;
        Ok(HybridForceController {
            disturbance_observer: DisturbanceObserver::new(
                arm,
                disturbance,
                model.sample_time,
                model.discretization,
            ),
            torque_estimator: TorqueEstimator::new(
                arm,
                reaction,
                model.sample_time,
                model.discretization,
            ),
            axes: task_axes(gains),
            gains: gains.clone(),
        })
    }

    /// The task rows, in the order of [`ForceControlOutput::force_estimate`].
    pub fn axes(&self) -> &[TaskAxis] {
        &self.axes
    }

    /// One control period (law in the module docs).
    pub fn step(
        &mut self,
        arm: &Arm,
        measurement: &JointMeasurement,
        reference: &TaskReference,
    ) -> ForceControlOutput {
        let positions = &measurement.positions;
        let velocities = &measurement.velocities;
        let disturbance = self
            .disturbance_observer
            .step(arm, &measurement.currents, velocities);
        let torque_estimate =
            self.torque_estimator
                .step(arm, positions, velocities, &measurement.currents);
        // One forward-kinematics pass serves the Jacobian, the pose and `J̇ q̇`.
        let frames = arm.link_frames(positions);
        let jacobian = arm.tool_jacobian_from_frames(&frames);
        let task_rows = task_jacobian(&jacobian, &self.axes);
        let damping = self.gains.singularity_damping;
        let (force_estimate, near_singular) =
            task_force_estimate(&task_rows, &torque_estimate.external_torque, damping);
        let (tool_position, tool_rotation) = arm.tool_pose_from_frames(&frames);
        let rotation_error = orientation_error(&tool_rotation, &reference.rotation);
        let task_velocity = &task_rows * DVector::from_column_slice(velocities);
        let velocity_product = arm.tool_jacobian_dot_qd_from_frames(&frames, velocities);
        let task_acceleration = DVector::from_fn(self.axes.len(), |row, _| {
            let axis = self.axes[row];
            let jacobian_row = axis.jacobian_row();
            let command = if self.gains.force_axes.contains(&axis) {
                self.gains.kf * (reference.force[jacobian_row] - force_estimate[row])
                    - self.gains.force_damping * task_velocity[row]
            } else {
                let error = if jacobian_row < 3 {
                    reference.position[jacobian_row] - tool_position[jacobian_row]
                } else {
                    rotation_error[jacobian_row - 3]
                };
                self.gains.kp * error - self.gains.kv * task_velocity[row]
            };
            command - velocity_product[jacobian_row]
        });
        let acceleration_reference = damped_inverse_apply(&task_rows, &task_acceleration, damping);
        ForceControlOutput {
            current_reference: current_reference(arm, &acceleration_reference, &disturbance),
            disturbance,
            torque_estimate,
            force_estimate,
            near_singular,
        }
    }
}
