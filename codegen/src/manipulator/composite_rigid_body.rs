//! Composite-rigid-body algorithm (Walker & Orin; Featherstone's CRBA) over the DAG.
//!
//! In: a [`PreparedArm`] and its joint transforms. Out: the joint-space mass matrix `M(q)`,
//! rotor inertias `N² J_r` on the diagonal.
//!
//! Each composite body `i` (links `i..n` rigidly locked together) is kept in link-`i`
//! coordinates as ten numbers: mass `m`, first moment `h` about the frame origin and rotational
//! inertia `I` about the origin. Adding a child composite with `(m, h, I)` in child coordinates,
//! child origin `r` and rotation `R` in the parent frame (parallel-axis theorem for a shift of
//! the reference point by `r`, with `h' = R h`):
//!
//! ```text
//! m_p += m,   h_p += h' + m r,
//! I_p += R I Rᵀ + m ((r·r) 1 − r rᵀ) + 2 (r·h') 1 − r h'ᵀ − h' rᵀ
//! ```
//!
//! The force a unit motion of joint `i` asks of composite `i`, about the link-`i` origin:
//! revolute (`ω = a`): `n = I a`, `f = a × h`; prismatic (`v = a`): `n = h × a`, `f = m a`.
//! `M_ii = aᵀ n` (or `aᵀ f`) plus `N² J_r`; carrying `(f, n)` to the parent frames
//! (`f ← R f`, `n ← R n + r × (R f)`) gives `M_ji = M_ij` for every ancestor `j` by the same
//! projection. Only the upper triangle is built; the lower one is the same nodes.

use plantc_dsl::ir::JointKind;

use super::kinematics::JointTransform;
use super::prepared::PreparedArm;
use crate::symbolic::vector::{self, Mat3, Vec3};
use crate::symbolic::{Arena, ExprId};

/// Mass, first moment and rotational inertia of a (composite) body about its frame origin.
#[derive(Debug, Clone, Copy)]
pub struct Composite {
    /// Mass `m`, kg.
    pub mass: ExprId,
    /// First moment `h` about the frame origin, kg·m.
    pub first_moment: Vec3,
    /// Rotational inertia `I` about the frame origin, kg·m².
    pub inertia: Mat3,
}

/// Whether the mass matrix includes the reflected rotor inertias `N² J_r` on its diagonal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RotorInertia {
    /// `M` of the whole drive train (what `mass_matrix` returns).
    Included,
    /// The links alone (what the interactive torque's self-inertia term needs).
    Excluded,
}

/// The mass matrix `M(q)`, row-major.
pub fn mass_matrix(
    arena: &mut Arena,
    arm: &PreparedArm,
    transforms: &[JointTransform],
    rotor_inertia: RotorInertia,
) -> Vec<Vec<ExprId>> {
    let dof = arm.dof();
    let composites = composite_bodies(arena, arm, transforms);
    let zero = arena.zero();
    let mut matrix = vec![vec![zero; dof]; dof];
    for index in 0..dof {
        let composite = composites[index];
        let transform = &transforms[index];
        let axis = transform.axis;
        let (mut force, mut moment) = match transform.kind {
            JointKind::Revolute => (
                vector::cross(arena, axis, composite.first_moment),
                vector::mat_vec(arena, &composite.inertia, axis),
            ),
            JointKind::Prismatic => (
                vector::scale(arena, composite.mass, axis),
                vector::cross(arena, composite.first_moment, axis),
            ),
        };
        let diagonal = project(arena, transform, force, moment);
        matrix[index][index] = match rotor_inertia {
            RotorInertia::Included => {
                let rotor = arena.constant(arm.joints[index].reflected_rotor_inertia);
                arena.add(diagonal, rotor)
            }
            RotorInertia::Excluded => diagonal,
        };
        for ancestor in (0..index).rev() {
            let child_transform = &transforms[ancestor + 1];
            let force_parent = child_transform.to_parent(arena, force);
            let moment_rotated = child_transform.to_parent(arena, moment);
            let lever_moment = vector::cross(arena, child_transform.translation, force_parent);
            force = force_parent;
            moment = vector::add(arena, moment_rotated, lever_moment);
            let entry = project(arena, &transforms[ancestor], force, moment);
            matrix[ancestor][index] = entry;
            matrix[index][ancestor] = entry;
        }
    }
    matrix
}

/// `s_jᵀ (n, f)` for the motion subspace of joint `j`.
fn project(arena: &mut Arena, transform: &JointTransform, force: Vec3, moment: Vec3) -> ExprId {
    match transform.kind {
        JointKind::Revolute => vector::dot(arena, transform.axis, moment),
        JointKind::Prismatic => vector::dot(arena, transform.axis, force),
    }
}

/// Composite body `i` (links `i..n`) in link-`i` coordinates, for every `i`.
pub fn composite_bodies(
    arena: &mut Arena,
    arm: &PreparedArm,
    transforms: &[JointTransform],
) -> Vec<Composite> {
    let dof = arm.dof();
    let mut composites: Vec<Composite> = arm
        .joints
        .iter()
        .map(|joint| Composite {
            mass: arena.constant(joint.mass),
            first_moment: vector::constant_vector(arena, joint.first_moment),
            inertia: vector::constant_matrix(arena, joint.inertia_about_origin),
        })
        .collect();
    for child in (1..dof).rev() {
        let carried = carry_to_parent(arena, composites[child], &transforms[child]);
        let parent = &mut composites[child - 1];
        let mass = arena.add(parent.mass, carried.mass);
        let first_moment = vector::add(arena, parent.first_moment, carried.first_moment);
        let inertia = [0, 1, 2].map(|row| {
            [0, 1, 2]
                .map(|column| arena.add(parent.inertia[row][column], carried.inertia[row][column]))
        });
        composites[child - 1] = Composite {
            mass,
            first_moment,
            inertia,
        };
    }
    composites
}

/// A composite given in child coordinates, re-expressed about the parent origin in parent axes.
fn carry_to_parent(
    arena: &mut Arena,
    composite: Composite,
    transform: &JointTransform,
) -> Composite {
    let r = transform.translation;
    let mass = composite.mass;
    let rotated_moment = transform.to_parent(arena, composite.first_moment);
    let rotated_inertia = rotate_symmetric(arena, composite.inertia, transform);
    let shifted_mass_moment = vector::scale(arena, mass, r);
    let first_moment = vector::add(arena, rotated_moment, shifted_mass_moment);
    let r_dot_r = vector::dot(arena, r, r);
    let r_dot_h = vector::dot(arena, r, rotated_moment);
    let two = arena.constant(2.0);
    let twice_r_dot_h = arena.mul(two, r_dot_h);
    let mut inertia = rotated_inertia;
    for row in 0..3 {
        for column in row..3 {
            // m ((r·r) δ − r rᵀ) + 2 (r·h') δ − r h'ᵀ − h' rᵀ, entry (row, column).
            let outer = arena.mul(r[row], r[column]);
            let point_mass = if row == column {
                arena.sub(r_dot_r, outer)
            } else {
                arena.neg(outer)
            };
            let point_mass_term = arena.mul(mass, point_mass);
            let cross_left = arena.mul(r[row], rotated_moment[column]);
            let cross_right = arena.mul(rotated_moment[row], r[column]);
            let cross_sum = arena.add(cross_left, cross_right);
            let first_moment_term = if row == column {
                arena.sub(twice_r_dot_h, cross_sum)
            } else {
                arena.neg(cross_sum)
            };
            let shift = arena.add(point_mass_term, first_moment_term);
            let entry = arena.add(rotated_inertia[row][column], shift);
            inertia[row][column] = entry;
            inertia[column][row] = entry;
        }
    }
    Composite {
        mass,
        first_moment,
        inertia,
    }
}

/// `R I Rᵀ` with `R = R_o R_a(q)`, applied in two stages and keeping the result symmetric.
fn rotate_symmetric(arena: &mut Arena, inertia: Mat3, transform: &JointTransform) -> Mat3 {
    let once = congruence(arena, &transform.joint_rotation, &inertia);
    congruence(arena, &transform.origin_rotation, &once)
}

/// `R S Rᵀ` for symmetric `S`, computing the upper triangle only.
fn congruence(arena: &mut Arena, rotation: &Mat3, symmetric: &Mat3) -> Mat3 {
    // `S Rᵀ` column j is `S r_j` with `r_j` the j-th row of R.
    let products: Vec<Vec3> = (0..3)
        .map(|column| vector::mat_vec(arena, symmetric, rotation[column]))
        .collect();
    let mut result = *symmetric;
    for row in 0..3 {
        for column in row..3 {
            let entry = vector::dot(arena, rotation[row], products[column]);
            result[row][column] = entry;
            result[column][row] = entry;
        }
    }
    result
}
