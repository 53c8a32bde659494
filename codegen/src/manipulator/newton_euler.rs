//! Recursive Newton–Euler inverse dynamics over the DAG (Luh, Walker & Paul), in link frames.
//!
//! In: the joint transforms, symbolic `q̇`, `q̈` (each entry may be the constant 0, which folds
//! whole terms away) and the base's linear acceleration (`−g` to include gravity, 0 without).
//! Out: joint efforts `τ`.
//!
//! Symbols: `ω_i`, `ω̇_i` angular velocity / acceleration of link `i`, `a_i` the linear
//! acceleration of its frame origin, all in link-`i` coordinates; `R = R_o R_a(q_i)` and `r`
//! the rotation and origin of link `i` in its parent's frame; `a` the joint axis; `m`, `h = m c`,
//! `I_o` the link's mass, first moment and inertia about its origin (see [`super::prepared`]).
//!
//! Forward, from the base (`ω = ω̇ = 0`, `a = −g`, which adds gravity to every link at once):
//!
//! ```text
//! a_p'  = a_p + ω̇_p × r + ω_p × (ω_p × r)            (parent frame)
//! revolute:   ω_i = Rᵀω_p + a q̇_i
//!             ω̇_i = Rᵀω̇_p + (Rᵀω_p) × a q̇_i + a q̈_i
//!             a_i = Rᵀ a_p'
//! prismatic:  ω_i = Rᵀω_p,  ω̇_i = Rᵀω̇_p
//!             a_i = Rᵀ a_p' + 2 ω_i × a q̇_i + a q̈_i
//! ```
//!
//! Link wrench about its origin (momentum rate of a rigid body in a moving frame):
//!
//! ```text
//! F_i = m a_i + ω̇_i × h + ω_i × (ω_i × h)
//! N_i = I_o ω̇_i + ω_i × (I_o ω_i) + h × a_i
//! ```
//!
//! Backward, from the tip: `f_i = F_i + R_{i+1} f_{i+1}`,
//! `n_i = N_i + R_{i+1} n_{i+1} + r_{i+1} × (R_{i+1} f_{i+1})`, and
//! `τ_i = aᵀ n_i` (revolute) or `aᵀ f_i` (prismatic), plus the reflected rotor inertia
//! `N² J_r q̈_i` so that the result is `M q̈ + C q̇ + g` with `M` including `N² J_r` on its
//! diagonal (the rotor's own gyroscopic torque is neglected, as that `M` implies).

use plantc_dsl::ir::JointKind;

use super::kinematics::JointTransform;
use super::prepared::PreparedArm;
use crate::symbolic::vector::{self, Vec3};
use crate::symbolic::{Arena, ExprId};

/// Motion of one link in its own frame.
#[derive(Debug, Clone, Copy)]
pub struct LinkMotion {
    /// `ω_i`.
    pub angular_velocity: Vec3,
    /// `ω̇_i`.
    pub angular_acceleration: Vec3,
    /// `a_i`, the linear acceleration of the link frame origin.
    pub linear_acceleration: Vec3,
}

/// The forward recursion: motion of every link.
pub fn forward_motion(
    arena: &mut Arena,
    transforms: &[JointTransform],
    qd: &[ExprId],
    qdd: &[ExprId],
    base_linear_acceleration: Vec3,
) -> Vec<LinkMotion> {
    let zero = vector::zero_vector(arena);
    let mut parent = LinkMotion {
        angular_velocity: zero,
        angular_acceleration: zero,
        linear_acceleration: base_linear_acceleration,
    };
    let mut motions = Vec::with_capacity(transforms.len());
    for (index, transform) in transforms.iter().enumerate() {
        let r = transform.translation;
        let tangential = vector::cross(arena, parent.angular_acceleration, r);
        let swept = vector::cross(arena, parent.angular_velocity, r);
        let centripetal = vector::cross(arena, parent.angular_velocity, swept);
        let relative = vector::add(arena, tangential, centripetal);
        let origin_acceleration_parent = vector::add(arena, parent.linear_acceleration, relative);
        let carried_angular_velocity = transform.to_link(arena, parent.angular_velocity);
        let carried_angular_acceleration = transform.to_link(arena, parent.angular_acceleration);
        let carried_linear_acceleration = transform.to_link(arena, origin_acceleration_parent);
        let joint_velocity = vector::scale(arena, qd[index], transform.axis);
        let joint_acceleration = vector::scale(arena, qdd[index], transform.axis);
        let motion = match transform.kind {
            JointKind::Revolute => {
                let coupling = vector::cross(arena, carried_angular_velocity, joint_velocity);
                let with_coupling = vector::add(arena, carried_angular_acceleration, coupling);
                LinkMotion {
                    angular_velocity: vector::add(arena, carried_angular_velocity, joint_velocity),
                    angular_acceleration: vector::add(arena, with_coupling, joint_acceleration),
                    linear_acceleration: carried_linear_acceleration,
                }
            }
            JointKind::Prismatic => {
                let coriolis = vector::cross(arena, carried_angular_velocity, joint_velocity);
                let two = arena.constant(2.0);
                let twice_coriolis = vector::scale(arena, two, coriolis);
                let sliding = vector::add(arena, twice_coriolis, joint_acceleration);
                LinkMotion {
                    angular_velocity: carried_angular_velocity,
                    angular_acceleration: carried_angular_acceleration,
                    linear_acceleration: vector::add(arena, carried_linear_acceleration, sliding),
                }
            }
        };
        motions.push(motion);
        parent = motion;
    }
    motions
}

/// What the backward recursion includes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NewtonEulerTerms {
    /// Base acceleration `−g` (gravity) instead of 0.
    pub gravity: bool,
    /// The reflected rotor inertia term `N² J_r q̈_i`.
    pub rotor_inertia: bool,
}

/// `τ = RNEA(q, q̇, q̈)` with the selected terms.
pub fn newton_euler(
    arena: &mut Arena,
    arm: &PreparedArm,
    transforms: &[JointTransform],
    qd: &[ExprId],
    qdd: &[ExprId],
    terms: NewtonEulerTerms,
) -> Vec<ExprId> {
    let base_acceleration = if terms.gravity {
        vector::constant_vector(arena, arm.gravity.map(|component| -component))
    } else {
        vector::zero_vector(arena)
    };
    let motions = forward_motion(arena, transforms, qd, qdd, base_acceleration);
    let mut torques = vec![arena.zero(); arm.dof()];
    let mut child_force: Option<(Vec3, Vec3)> = None;
    for index in (0..arm.dof()).rev() {
        let joint = &arm.joints[index];
        let motion = motions[index];
        let mass = arena.constant(joint.mass);
        let first_moment = vector::constant_vector(arena, joint.first_moment);
        let inertia = vector::constant_matrix(arena, joint.inertia_about_origin);

        let linear = vector::scale(arena, mass, motion.linear_acceleration);
        let tangential = vector::cross(arena, motion.angular_acceleration, first_moment);
        let swept = vector::cross(arena, motion.angular_velocity, first_moment);
        let centripetal = vector::cross(arena, motion.angular_velocity, swept);
        let relative = vector::add(arena, tangential, centripetal);
        let mut force = vector::add(arena, linear, relative);

        let angular_momentum_rate = vector::mat_vec(arena, &inertia, motion.angular_acceleration);
        let angular_momentum = vector::mat_vec(arena, &inertia, motion.angular_velocity);
        let gyroscopic = vector::cross(arena, motion.angular_velocity, angular_momentum);
        let offset = vector::cross(arena, first_moment, motion.linear_acceleration);
        let rotational = vector::add(arena, angular_momentum_rate, gyroscopic);
        let mut moment = vector::add(arena, rotational, offset);

        if let Some((child_force_parent, child_moment_parent)) = child_force {
            force = vector::add(arena, force, child_force_parent);
            moment = vector::add(arena, moment, child_moment_parent);
        }

        let transform = &transforms[index];
        let effort_vector = match transform.kind {
            JointKind::Revolute => moment,
            JointKind::Prismatic => force,
        };
        let mut torque = vector::dot(arena, transform.axis, effort_vector);
        if terms.rotor_inertia && joint.reflected_rotor_inertia != 0.0 {
            let rotor = arena.constant(joint.reflected_rotor_inertia);
            let rotor_torque = arena.mul(rotor, qdd[index]);
            torque = arena.add(torque, rotor_torque);
        }
        torques[index] = torque;

        // Express this link's wrench in the parent's frame, about the parent's origin.
        let force_parent = transform.to_parent(arena, force);
        let moment_rotated = transform.to_parent(arena, moment);
        let lever_moment = vector::cross(arena, transform.translation, force_parent);
        let moment_parent = vector::add(arena, moment_rotated, lever_moment);
        child_force = Some((force_parent, moment_parent));
    }
    torques
}
