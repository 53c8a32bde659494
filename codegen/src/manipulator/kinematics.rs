//! Joint transforms, forward kinematics, the tool Jacobian and `J̇ q̇`, over the DAG.
//!
//! In: a [`PreparedArm`] and the symbolic joint positions (and velocities). Out: expressions.
//!
//! Frames (as the IR defines them): the frame of link `i` is its parent's frame (link `i − 1`,
//! or the base) moved by the constant origin `(R_o, t_o)` and then by the joint motion. So a
//! point `p_i` of link `i` has parent coordinates
//!
//! ```text
//! revolute:   p_parent = R_o R_a(q) p_i + t_o
//! prismatic:  p_parent = R_o (p_i + a q) + t_o
//! ```
//!
//! with the rotation about unit axis `a` written (Rodrigues) as
//! `R_a(q) = cos q (1 − a aᵀ) + sin q [a]× + a aᵀ`; for an axis along a coordinate direction
//! the constant matrices are exact zeros and ones, so e.g. `R_z(q)` costs nothing but `sin q`
//! and `cos q`. Rotations are applied in two stages (`R_o` then `R_a`) instead of forming
//! `R_o R_a`, which is never more expensive and much cheaper when `R_o` is a permutation.
//!
//! Geometric Jacobian of the tool origin `p_t` in the base frame, column `j`, with `z_j` the
//! joint axis and `o_j` the joint frame origin in base coordinates:
//! revolute `[z_j × (p_t − o_j); z_j]`, prismatic `[z_j; 0]`; joints beyond the tool's link
//! give zero columns.
//!
//! `J̇ q̇` is the tool's spatial acceleration at `q̈ = 0` without gravity: the angular
//! acceleration `ω̇` and the classical linear acceleration of the tool origin
//! `a_o + ω̇ × r_t + ω × (ω × r_t)`, from the Newton–Euler forward recursion in link frames,
//! then rotated to the base frame.

use plantc_dsl::ir::JointKind;

use super::newton_euler::forward_motion;
use super::prepared::{PreparedArm, PreparedJoint};
use crate::symbolic::vector::{self, Mat3, Vec3};
use crate::symbolic::{Arena, ExprId, Symbol};

/// The symbolic transform parent link → link `i`.
#[derive(Debug, Clone, Copy)]
pub struct JointTransform {
    /// Constant origin rotation `R_o`.
    pub origin_rotation: Mat3,
    /// Joint rotation `R_a(q)` (identity for a prismatic joint).
    pub joint_rotation: Mat3,
    /// Link origin in parent coordinates (`t_o`, plus `R_o a q` for a prismatic joint).
    pub translation: Vec3,
    /// Joint axis in link coordinates (constant).
    pub axis: Vec3,
    /// Revolute or prismatic.
    pub kind: JointKind,
}

impl JointTransform {
    /// Link-frame coordinates → parent-frame coordinates of a free vector.
    pub fn to_parent(&self, arena: &mut Arena, v: Vec3) -> Vec3 {
        let rotated = vector::mat_vec(arena, &self.joint_rotation, v);
        vector::mat_vec(arena, &self.origin_rotation, rotated)
    }

    /// Parent-frame coordinates → link-frame coordinates of a free vector.
    pub fn to_link(&self, arena: &mut Arena, v: Vec3) -> Vec3 {
        let rotated = vector::mat_t_vec(arena, &self.origin_rotation, v);
        vector::mat_t_vec(arena, &self.joint_rotation, rotated)
    }

    /// The full rotation `R_o R_a(q)` (used by base-frame forward kinematics).
    pub fn rotation(&self, arena: &mut Arena) -> Mat3 {
        vector::mat_mul(arena, &self.origin_rotation, &self.joint_rotation)
    }
}

/// Transforms of every joint at the symbolic positions `q[i]`.
pub fn joint_transforms(arena: &mut Arena, arm: &PreparedArm) -> Vec<JointTransform> {
    arm.joints
        .iter()
        .enumerate()
        .map(|(index, joint)| {
            let q = arena.symbol(Symbol::position(index));
            joint_transform(arena, joint, q)
        })
        .collect()
}

fn joint_transform(arena: &mut Arena, joint: &PreparedJoint, q: ExprId) -> JointTransform {
    let origin_rotation = vector::constant_matrix(arena, joint.origin_rotation);
    let origin_translation = vector::constant_vector(arena, joint.origin_translation);
    let axis = vector::constant_vector(arena, joint.axis);
    let identity =
        vector::constant_matrix(arena, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    match joint.kind {
        JointKind::Revolute => JointTransform {
            origin_rotation,
            joint_rotation: axis_rotation(arena, joint.axis, q),
            translation: origin_translation,
            axis,
            kind: joint.kind,
        },
        JointKind::Prismatic => {
            let offset = vector::scale(arena, q, axis);
            let offset_in_parent = vector::mat_vec(arena, &origin_rotation, offset);
            JointTransform {
                origin_rotation,
                joint_rotation: identity,
                translation: vector::add(arena, origin_translation, offset_in_parent),
                axis,
                kind: joint.kind,
            }
        }
    }
}

/// `R_a(q) = cos q (1 − a aᵀ) + sin q [a]× + a aᵀ`.
fn axis_rotation(arena: &mut Arena, axis: [f64; 3], q: ExprId) -> Mat3 {
    let sin = arena.sin(q);
    let cos = arena.cos(q);
    let cross = [
        [0.0, -axis[2], axis[1]],
        [axis[2], 0.0, -axis[0]],
        [-axis[1], axis[0], 0.0],
    ];
    [0, 1, 2].map(|row| {
        [0, 1, 2].map(|column| {
            let outer = axis[row] * axis[column];
            let identity = if row == column { 1.0 } else { 0.0 };
            let cos_factor = arena.constant(identity - outer);
            let sin_factor = arena.constant(cross[row][column]);
            let cos_term = arena.mul(cos_factor, cos);
            let sin_term = arena.mul(sin_factor, sin);
            let constant = arena.constant(outer);
            let varying = arena.add(cos_term, sin_term);
            arena.add(varying, constant)
        })
    })
}

/// Pose of every link frame in the base frame: `(origin, rotation)` per link.
pub fn link_poses(arena: &mut Arena, transforms: &[JointTransform]) -> Vec<(Vec3, Mat3)> {
    let mut poses: Vec<(Vec3, Mat3)> = Vec::with_capacity(transforms.len());
    let mut origin = vector::zero_vector(arena);
    let mut rotation =
        vector::constant_matrix(arena, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    for transform in transforms {
        let offset = vector::mat_vec(arena, &rotation, transform.translation);
        origin = vector::add(arena, origin, offset);
        let joint_frame = vector::mat_mul(arena, &rotation, &transform.origin_rotation);
        rotation = vector::mat_mul(arena, &joint_frame, &transform.joint_rotation);
        poses.push((origin, rotation));
    }
    poses
}

/// Tool origin and rotation in the base frame.
pub fn tool_pose(arena: &mut Arena, arm: &PreparedArm, poses: &[(Vec3, Mat3)]) -> (Vec3, Mat3) {
    let (link_origin, link_rotation) = poses[arm.tool.link];
    let tool_offset = vector::constant_vector(arena, arm.tool.translation);
    let offset = vector::mat_vec(arena, &link_rotation, tool_offset);
    let origin = vector::add(arena, link_origin, offset);
    let tool_rotation = vector::constant_matrix(arena, arm.tool.rotation);
    (
        origin,
        vector::mat_mul(arena, &link_rotation, &tool_rotation),
    )
}

/// The geometric tool Jacobian, `columns[j] = [v; ω]` for joint `j`.
///
/// The levers `p_t − o_j` are accumulated from the tool backwards,
/// `p_t − o_j = (p_t − o_{j+1}) + R_{0j} t_{j+1}`, from the same base-frame offsets the forward
/// kinematics adds up; this needs neither the joint origins nor the tool position themselves,
/// and sparse offsets (a translation along one axis) fold into fewer additions.
pub fn tool_jacobian(arena: &mut Arena, arm: &PreparedArm) -> Vec<[ExprId; 6]> {
    let transforms = joint_transforms(arena, arm);
    let identity =
        vector::constant_matrix(arena, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    // rotations[j] = R_0j (link frame j in base axes); offsets[j] = o_j − o_{j−1} in base axes.
    let mut rotations = Vec::with_capacity(arm.dof());
    let mut offsets = Vec::with_capacity(arm.dof());
    let mut axes = Vec::with_capacity(arm.dof());
    let mut parent_rotation = identity;
    for transform in &transforms {
        offsets.push(vector::mat_vec(
            arena,
            &parent_rotation,
            transform.translation,
        ));
        let joint_frame = vector::mat_mul(arena, &parent_rotation, &transform.origin_rotation);
        // The joint rotation leaves its own axis fixed, so z_j = R_parent R_o a.
        axes.push(vector::mat_vec(arena, &joint_frame, transform.axis));
        parent_rotation = vector::mat_mul(arena, &joint_frame, &transform.joint_rotation);
        rotations.push(parent_rotation);
    }
    let zero = arena.zero();
    let mut columns = vec![[zero; 6]; arm.dof()];
    let tool_offset = vector::constant_vector(arena, arm.tool.translation);
    let mut lever = vector::mat_vec(arena, &rotations[arm.tool.link], tool_offset);
    for index in (0..=arm.tool.link).rev() {
        let axis = axes[index];
        columns[index] = match transforms[index].kind {
            JointKind::Revolute => {
                let linear = vector::cross(arena, axis, lever);
                [linear[0], linear[1], linear[2], axis[0], axis[1], axis[2]]
            }
            JointKind::Prismatic => [axis[0], axis[1], axis[2], zero, zero, zero],
        };
        lever = vector::add(arena, lever, offsets[index]);
    }
    columns
}

/// `J̇(q, q̇) q̇` of the tool: `[linear acceleration; angular acceleration]` in the base frame.
pub fn tool_jacobian_dot_qd(arena: &mut Arena, arm: &PreparedArm) -> [ExprId; 6] {
    let transforms = joint_transforms(arena, arm);
    let qd: Vec<ExprId> = (0..arm.dof())
        .map(|index| arena.symbol(Symbol::velocity(index)))
        .collect();
    let qdd = vec![arena.zero(); arm.dof()];
    let no_gravity = vector::zero_vector(arena);
    let motion = forward_motion(arena, &transforms, &qd, &qdd, no_gravity);
    let tool_link = &motion[arm.tool.link];
    let lever = vector::constant_vector(arena, arm.tool.translation);
    let tangential = vector::cross(arena, tool_link.angular_acceleration, lever);
    let swept = vector::cross(arena, tool_link.angular_velocity, lever);
    let centripetal = vector::cross(arena, tool_link.angular_velocity, swept);
    let relative = vector::add(arena, tangential, centripetal);
    let linear_local = vector::add(arena, tool_link.linear_acceleration, relative);
    let poses = link_poses(arena, &transforms);
    let rotation = poses[arm.tool.link].1;
    let linear = vector::mat_vec(arena, &rotation, linear_local);
    let angular = vector::mat_vec(arena, &rotation, tool_link.angular_acceleration);
    [
        linear[0], linear[1], linear[2], angular[0], angular[1], angular[2],
    ]
}
