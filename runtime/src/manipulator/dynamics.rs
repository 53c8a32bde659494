//! Rigid-body dynamics: recursive Newton–Euler, composite rigid body, forward dynamics.
//!
//! In: `q`, `q̇`, `q̈` or joint efforts. Out: the terms of
//! `M(q) q̈ + C(q, q̇) q̇ + g(q) + τ_f(q̇) = τ + Jᵀ F_ext` (see the parent module).
//!
//! Definitions (these are the definitions generated code must match, issue 5's API):
//!
//! * `inverse_dynamics(q, q̇, q̈) = M q̈ + C q̇ + g` — no friction, rotor inertia included.
//! * `gravity_torque(q) = inverse_dynamics(q, 0, 0)`.
//! * `coriolis_torque(q, q̇) = inverse_dynamics(q, q̇, 0) − g(q)`.
//! * `friction_torque(q̇)_i = f_i(q̇_i)` with the IR friction model of joint `i`.
//! * `interactive_torque(q, q̇, q̈)_i = Σ_{j≠i} M_ij q̈_j + (C q̇)_i + g_i
//!   = inverse_dynamics(q, q̇, q̈)_i − M_ii q̈_i`.
//!
//! # Recursive Newton–Euler (base-frame vectors)
//!
//! The outward pass is [`Arm::link_motions`] with base acceleration `−g` (gravity enters as
//! an upward acceleration of the base). The centre of mass of link `i` then accelerates by
//! `a_c = a_i + α_i × r_c + ω_i × (ω_i × r_c)`, `r_c = c_i − p_i`. Inward, with `f_i`, `n_i`
//! the force and the moment about `p_i` that link `i − 1` exerts on link `i`:
//!
//! ```text
//! f_i = m_i a_c + f_{i+1}
//! n_i = I_i α_i + ω_i × (I_i ω_i) + r_c × m_i a_c + n_{i+1} + (p_{i+1} − p_i) × f_{i+1}
//! τ_i = a_i · n_i (revolute) or a_i · f_i (prismatic),  plus N_i² J_r,i q̈_i
//! ```
//!
//! with `I_i = R_i I_link R_iᵀ` the link inertia about its centre of mass in base axes.
//!
//! # Composite rigid body (Plücker vectors at the base origin, see [`super::spatial`])
//!
//! In base coordinates the spatial inertias of the bodies simply add, so the composite
//! inertia of the subtree from link `i` outwards is `I^C_i = Σ_{b ≥ i} I_O,b`, and with the
//! joint motion vectors `s_i = [a_i; p_i × a_i]` (revolute) or `[0; a_i]` (prismatic):
//!
//! ```text
//! M_ij = s_iᵀ I^C_{max(i,j)} s_j + δ_ij N_i² J_r,i
//! ```
//!
//! Forward dynamics solves `M q̈ = τ − (C q̇ + g) − τ_f + Jᵀ F_ext` by Cholesky
//! factorisation, `C q̇ + g` being one Newton–Euler pass with `q̈ = 0`.

use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};
use plantc_dsl::ir::JointKind;

use super::Arm;
use super::kinematics::LinkFrame;
use super::spatial::{motion_vector, spatial_inertia};
use crate::friction::friction_torque as ir_friction_torque;

/// Why forward dynamics could not be computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DynamicsError {
    /// `M(q)` is not positive definite (a massless distal chain without rotor inertia).
    SingularMassMatrix,
}

impl std::fmt::Display for DynamicsError {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DynamicsError::SingularMassMatrix => {
                write!(
                    formatter,
                    "the joint-space mass matrix is not positive definite"
                )
            }
        }
    }
}

impl std::error::Error for DynamicsError {}

impl Arm {
    /// Base-frame motion vector `s_i` of every joint (see the module docs).
    pub fn joint_motion_vectors(&self, frames: &[LinkFrame]) -> Vec<Vector6<f64>> {
        frames
            .iter()
            .zip(&self.joints)
            .map(|(frame, joint)| match joint.kind {
                JointKind::Revolute => {
                    motion_vector(&frame.joint_axis, &frame.position.cross(&frame.joint_axis))
                }
                JointKind::Prismatic => motion_vector(&Vector3::zeros(), &frame.joint_axis),
            })
            .collect()
    }

    /// Spatial inertia at the base origin of every link, in base coordinates.
    pub fn link_spatial_inertias(&self, frames: &[LinkFrame]) -> Vec<Matrix6<f64>> {
        frames
            .iter()
            .zip(&self.links)
            .map(|(frame, link)| {
                let center = frame.position + frame.rotation * link.center_of_mass;
                let inertia = frame.rotation * link.inertia * frame.rotation.transpose();
                spatial_inertia(link.mass, &center, &inertia)
            })
            .collect()
    }

    /// Composite inertias `I^C_i = Σ_{b ≥ i} I_O,b`.
    pub fn composite_inertias(&self, frames: &[LinkFrame]) -> Vec<Matrix6<f64>> {
        let mut composite = self.link_spatial_inertias(frames);
        for link_idx in (0..composite.len().saturating_sub(1)).rev() {
            let outer = composite[link_idx + 1];
            composite[link_idx] += outer;
        }
        composite
    }

    /// Joint-space mass matrix `M(q)` (n × n) by the composite-rigid-body algorithm,
    /// reflected rotor inertias included.
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        self.mass_matrix_from_frames(&self.link_frames(q))
    }

    /// [`Arm::mass_matrix`] from already computed link frames.
    pub fn mass_matrix_from_frames(&self, frames: &[LinkFrame]) -> DMatrix<f64> {
        let motion_vectors = self.joint_motion_vectors(frames);
        let composite = self.composite_inertias(frames);
        let n_joints = self.dof();
        // For i ≤ j the outer index is j, so column j needs only F_j = I^C_j s_j.
        let composite_forces: Vec<Vector6<f64>> = (0..n_joints)
            .map(|column| composite[column] * motion_vectors[column])
            .collect();
        DMatrix::from_fn(n_joints, n_joints, |row, column| {
            let (inner, outer) = (row.min(column), row.max(column));
            let rotor = if row == column {
                self.joints[row].reflected_rotor_inertia
            } else {
                0.0
            };
            motion_vectors[inner].dot(&composite_forces[outer]) + rotor
        })
    }

    /// `M q̈ + C q̇ + g` by recursive Newton–Euler (no friction).
    pub fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> DVector<f64> {
        self.newton_euler(q, qd, qdd, &(-self.gravity))
    }

    /// Newton–Euler with an arbitrary base acceleration (`−g` for the physical arm).
    fn newton_euler(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        base_acceleration: &Vector3<f64>,
    ) -> DVector<f64> {
        self.newton_euler_from_frames(&self.link_frames(q), qd, qdd, base_acceleration)
    }

    /// [`Arm::newton_euler`] from already computed link frames.
    fn newton_euler_from_frames(
        &self,
        frames: &[LinkFrame],
        qd: &[f64],
        qdd: &[f64],
        base_acceleration: &Vector3<f64>,
    ) -> DVector<f64> {
        debug_assert_eq!(qd.len(), self.dof(), "joint velocity length");
        debug_assert_eq!(qdd.len(), self.dof(), "joint acceleration length");
        let motions = self.link_motions(frames, qd, qdd, base_acceleration);
        let n_joints = self.dof();
        let mut torque = DVector::zeros(n_joints);
        let mut outer_force = Vector3::zeros();
        let mut outer_moment = Vector3::zeros();
        let mut outer_position = Vector3::zeros();
        for link_idx in (0..n_joints).rev() {
            let frame = &frames[link_idx];
            let motion = &motions[link_idx];
            let link = &self.links[link_idx];
            let center_offset = frame.rotation * link.center_of_mass;
            let omega = motion.angular_velocity;
            let center_acceleration = motion.origin_acceleration
                + motion.angular_acceleration.cross(&center_offset)
                + omega.cross(&omega.cross(&center_offset));
            let inertia = frame.rotation * link.inertia * frame.rotation.transpose();
            let inertial_force = link.mass * center_acceleration;
            let force = inertial_force + outer_force;
            // Beyond the last link `outer_force` is zero, so the lever there does not matter.
            let lever_to_outer = outer_position - frame.position;
            let moment = inertia * motion.angular_acceleration
                + omega.cross(&(inertia * omega))
                + center_offset.cross(&inertial_force)
                + outer_moment
                + lever_to_outer.cross(&outer_force);
            let joint = &self.joints[link_idx];
            let structural = match joint.kind {
                JointKind::Revolute => frame.joint_axis.dot(&moment),
                JointKind::Prismatic => frame.joint_axis.dot(&force),
            };
            torque[link_idx] = structural + joint.reflected_rotor_inertia * qdd[link_idx];
            outer_force = force;
            outer_moment = moment;
            outer_position = frame.position;
        }
        torque
    }

    /// Gravity torque `g(q) = inverse_dynamics(q, 0, 0)`.
    pub fn gravity_torque(&self, q: &[f64]) -> DVector<f64> {
        let zeros = vec![0.0; self.dof()];
        self.inverse_dynamics(q, &zeros, &zeros)
    }

    /// Coriolis and centrifugal torque `C(q, q̇) q̇ = inverse_dynamics(q, q̇, 0) − g(q)`,
    /// computed as one Newton–Euler pass without gravity.
    pub fn coriolis_torque(&self, q: &[f64], qd: &[f64]) -> DVector<f64> {
        let zeros = vec![0.0; self.dof()];
        self.newton_euler(q, qd, &zeros, &Vector3::zeros())
    }

    /// Joint friction `f_i(q̇_i)` of every joint (IR friction model).
    pub fn friction_torque(&self, qd: &[f64]) -> DVector<f64> {
        DVector::from_iterator(
            self.dof(),
            self.joints
                .iter()
                .zip(qd)
                .map(|(joint, &velocity)| ir_friction_torque(&joint.friction, velocity)),
        )
    }

    /// Interactive torque `τ_int,i = Σ_{j≠i} M_ij q̈_j + (C q̇)_i + g_i`.
    pub fn interactive_torque(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> DVector<f64> {
        let full = self.inverse_dynamics(q, qd, qdd);
        let mass_matrix = self.mass_matrix(q);
        DVector::from_fn(self.dof(), |joint_idx, _| {
            full[joint_idx] - mass_matrix[(joint_idx, joint_idx)] * qdd[joint_idx]
        })
    }

    /// `q̈ = M⁻¹(τ − C q̇ − g − τ_f + Jᵀ F_ext)` with `tau` the motor efforts and
    /// `external_wrench` the wrench on the robot at the tool origin.
    pub fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        external_wrench: &Vector6<f64>,
    ) -> Result<DVector<f64>, DynamicsError> {
        self.forward_dynamics_from_frames(&self.link_frames(q), qd, tau, external_wrench)
    }

    /// [`Arm::forward_dynamics`] from already computed link frames (the simulator computes
    /// them once per derivative evaluation).
    pub fn forward_dynamics_from_frames(
        &self,
        frames: &[LinkFrame],
        qd: &[f64],
        tau: &[f64],
        external_wrench: &Vector6<f64>,
    ) -> Result<DVector<f64>, DynamicsError> {
        let zeros = vec![0.0; self.dof()];
        let bias = self.newton_euler_from_frames(frames, qd, &zeros, &(-self.gravity));
        let mut right_hand_side = DVector::from_column_slice(tau) - bias - self.friction_torque(qd);
        if external_wrench.iter().any(|&value| value != 0.0) {
            right_hand_side += self.tool_jacobian_from_frames(frames).transpose() * external_wrench;
        }
        self.mass_matrix_from_frames(frames)
            .cholesky()
            .map(|factor| factor.solve(&right_hand_side))
            .ok_or(DynamicsError::SingularMassMatrix)
    }
}
