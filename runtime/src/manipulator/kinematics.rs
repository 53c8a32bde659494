//! Forward kinematics, the tool Jacobian and `J̇ q̇`.
//!
//! In: joint positions `q` (and velocities `qd`). Out: base-frame poses of every link frame
//! and of the tool frame, the geometric Jacobian of the tool frame origin and the
//! velocity-product acceleration `J̇ q̇`.
//!
//! # Link frames
//!
//! With `(R_{i−1}, p_{i−1})` the pose of the parent link (the identity for the base) and the
//! joint origin `(R_o, t_o)`:
//!
//! ```text
//! revolute:   R_i = R_{i−1} R_o Rot(axis, q_i),  p_i = p_{i−1} + R_{i−1} t_o
//! prismatic:  R_i = R_{i−1} R_o,                 p_i = p_{i−1} + R_{i−1} t_o + a_i q_i
//! a_i = R_{i−1} R_o axis     (the base-frame joint axis; unchanged by the joint's own motion)
//! ```
//!
//! # Geometric Jacobian of a point `x` fixed to link `L`
//!
//! Rows `vx vy vz wx wy wz`; column `j ≤ L` is `[a_j × (x − p_j); a_j]` for a revolute joint
//! and `[a_j; 0]` for a prismatic one; columns `j > L` are zero.
//!
//! # `J̇ q̇`, by a route independent of the Jacobian
//!
//! The tool acceleration is `ẍ = J q̈ + J̇ q̇`, so `J̇ q̇` is the tool's acceleration when
//! `q̈ = 0` and the base is at rest. [`Arm::link_motions`] computes link accelerations by the
//! outward Newton–Euler recursion (derivation in its docs); the tool origin `x` on link `L`
//! then has `ẍ = a_L + α_L × r + ω_L × (ω_L × r)` with `r = x − p_L`, and angular acceleration
//! `α_L`.

use nalgebra::{DMatrix, Matrix3, Vector3, Vector6};
use plantc_dsl::ir::JointKind;

use super::Arm;

/// Pose of a link frame in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkFrame {
    /// Rotation from the link frame to the base frame.
    pub rotation: Matrix3<f64>,
    /// Position of the link frame origin, m.
    pub position: Vector3<f64>,
    /// Base-frame unit axis `a_i` of the joint that moves this link.
    pub joint_axis: Vector3<f64>,
}

/// Velocity and acceleration of one link frame (base-frame vectors).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkMotion {
    /// Angular velocity `ω_i`, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// Angular acceleration `α_i`, rad/s².
    pub angular_acceleration: Vector3<f64>,
    /// Linear acceleration of the link frame origin `p_i`, m/s².
    pub origin_acceleration: Vector3<f64>,
}

impl Arm {
    /// Base-frame poses of all link frames at `q` (length `n`).
    pub fn link_frames(&self, q: &[f64]) -> Vec<LinkFrame> {
        debug_assert_eq!(q.len(), self.dof(), "joint position length");
        let mut frames = Vec::with_capacity(self.dof());
        let mut parent_rotation = Matrix3::identity();
        let mut parent_position = Vector3::zeros();
        for (joint_idx, joint) in self.joints.iter().enumerate() {
            let frame_rotation_at_zero = parent_rotation * joint.origin_rotation;
            let joint_axis = frame_rotation_at_zero * joint.axis.into_inner();
            let mut position = parent_position + parent_rotation * joint.origin_translation;
            if joint.kind == JointKind::Prismatic {
                position += joint_axis * q[joint_idx];
            }
            let rotation =
                frame_rotation_at_zero * self.joint_motion_rotation(joint_idx, q[joint_idx]);
            frames.push(LinkFrame {
                rotation,
                position,
                joint_axis,
            });
            parent_rotation = rotation;
            parent_position = position;
        }
        frames
    }

    /// Base-frame position of the tool frame origin (m) and rotation of the tool frame.
    pub fn tool_pose(&self, q: &[f64]) -> (Vector3<f64>, Matrix3<f64>) {
        self.tool_pose_from_frames(&self.link_frames(q))
    }

    /// [`Arm::tool_pose`] from already computed link frames.
    pub fn tool_pose_from_frames(&self, frames: &[LinkFrame]) -> (Vector3<f64>, Matrix3<f64>) {
        let link = &frames[self.tool_link];
        (
            link.position + link.rotation * self.tool_translation,
            link.rotation * self.tool_rotation,
        )
    }

    /// Geometric Jacobian (6 × n) of the base-frame point `point` fixed to link `link_idx`.
    pub fn point_jacobian(
        &self,
        frames: &[LinkFrame],
        link_idx: usize,
        point: &Vector3<f64>,
    ) -> DMatrix<f64> {
        let mut jacobian = DMatrix::zeros(6, self.dof());
        for (joint_idx, frame) in frames.iter().enumerate().take(link_idx + 1) {
            let axis = frame.joint_axis;
            let (linear, angular) = match self.joints[joint_idx].kind {
                JointKind::Revolute => (axis.cross(&(point - frame.position)), axis),
                JointKind::Prismatic => (axis, Vector3::zeros()),
            };
            jacobian
                .fixed_view_mut::<3, 1>(0, joint_idx)
                .copy_from(&linear);
            jacobian
                .fixed_view_mut::<3, 1>(3, joint_idx)
                .copy_from(&angular);
        }
        jacobian
    }

    /// Geometric Jacobian (6 × n) of the tool frame origin, rows `vx vy vz wx wy wz`.
    pub fn tool_jacobian(&self, q: &[f64]) -> DMatrix<f64> {
        self.tool_jacobian_from_frames(&self.link_frames(q))
    }

    /// [`Arm::tool_jacobian`] from already computed link frames.
    pub fn tool_jacobian_from_frames(&self, frames: &[LinkFrame]) -> DMatrix<f64> {
        let (tool_position, _) = self.tool_pose_from_frames(frames);
        self.point_jacobian(frames, self.tool_link, &tool_position)
    }

    /// Outward Newton–Euler recursion: velocities and accelerations of every link frame
    /// for `(q, q̇, q̈)` when the base origin accelerates by `base_acceleration` (pass `−g`
    /// to include gravity, as the inverse dynamics does).
    ///
    /// With `r = p_i − p_{i−1}` (`p_{−1} = 0`, `ω_{−1} = α_{−1} = 0`, `a_{−1}` the base
    /// acceleration):
    ///
    /// ```text
    /// revolute:  ω_i = ω_{i−1} + a_i q̇_i
    ///            α_i = α_{i−1} + a_i q̈_i + ω_{i−1} × a_i q̇_i
    ///            a_i = a_{i−1} + α_{i−1} × r + ω_{i−1} × (ω_{i−1} × r)
    /// prismatic: ω_i = ω_{i−1},  α_i = α_{i−1}
    ///            a_i = a_{i−1} + α_{i−1} × r + ω_{i−1} × (ω_{i−1} × r)
    ///                  + 2 ω_{i−1} × a_i q̇_i + a_i q̈_i
    /// ```
    ///
    /// The prismatic terms follow from `r = R_{i−1} t_o + a_i q_i` with `a_i` rotating with the
    /// parent link: `ṙ = ω × r + a q̇`, `r̈ = α × r + ω × (ω × r) + 2 ω × a q̇ + a q̈`.
    pub fn link_motions(
        &self,
        frames: &[LinkFrame],
        qd: &[f64],
        qdd: &[f64],
        base_acceleration: &Vector3<f64>,
    ) -> Vec<LinkMotion> {
        let mut motions = Vec::with_capacity(self.dof());
        let mut parent = LinkMotion {
            angular_velocity: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
            origin_acceleration: *base_acceleration,
        };
        let mut parent_position = Vector3::zeros();
        for (joint_idx, frame) in frames.iter().enumerate() {
            let axis = frame.joint_axis;
            let offset = frame.position - parent_position;
            let omega = parent.angular_velocity;
            let mut origin_acceleration = parent.origin_acceleration
                + parent.angular_acceleration.cross(&offset)
                + omega.cross(&omega.cross(&offset));
            let motion = match self.joints[joint_idx].kind {
                JointKind::Revolute => LinkMotion {
                    angular_velocity: omega + axis * qd[joint_idx],
                    angular_acceleration: parent.angular_acceleration
                        + axis * qdd[joint_idx]
                        + omega.cross(&(axis * qd[joint_idx])),
                    origin_acceleration,
                },
                JointKind::Prismatic => {
                    origin_acceleration +=
                        2.0 * omega.cross(&(axis * qd[joint_idx])) + axis * qdd[joint_idx];
                    LinkMotion {
                        angular_velocity: omega,
                        angular_acceleration: parent.angular_acceleration,
                        origin_acceleration,
                    }
                }
            };
            motions.push(motion);
            parent = motion;
            parent_position = frame.position;
        }
        motions
    }

    /// `J̇(q, q̇) q̇` of the tool frame origin (rows as [`Arm::tool_jacobian`]), computed as
    /// the tool acceleration at `q̈ = 0` without gravity.
    pub fn tool_jacobian_dot_qd(&self, q: &[f64], qd: &[f64]) -> Vector6<f64> {
        self.tool_jacobian_dot_qd_from_frames(&self.link_frames(q), qd)
    }

    /// [`Arm::tool_jacobian_dot_qd`] from already computed link frames.
    pub fn tool_jacobian_dot_qd_from_frames(
        &self,
        frames: &[LinkFrame],
        qd: &[f64],
    ) -> Vector6<f64> {
        let zeros = vec![0.0; self.dof()];
        let motions = self.link_motions(frames, qd, &zeros, &Vector3::zeros());
        let (tool_position, _) = self.tool_pose_from_frames(frames);
        let link_motion = &motions[self.tool_link];
        let offset = tool_position - frames[self.tool_link].position;
        let omega = link_motion.angular_velocity;
        let linear = link_motion.origin_acceleration
            + link_motion.angular_acceleration.cross(&offset)
            + omega.cross(&omega.cross(&offset));
        let angular = link_motion.angular_acceleration;
        Vector6::new(
            linear.x, linear.y, linear.z, angular.x, angular.y, angular.z,
        )
    }
}
