//! The Christoffel-form Coriolis matrix by an `O(n²)` recursion in link frames.
//!
//! In: a [`PreparedArm`], its joint transforms and the symbolic velocities. Out: `C(q, q̇)`,
//! the same matrix as [`super::coriolis`] (the definition
//! `C_ij = Σ_k ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i) q̇_k`), without differentiating `M`.
//!
//! Spatial notation (Featherstone): a motion `(ω, v)` (angular velocity, velocity of the frame
//! origin), a force `(n, f)` (moment about the origin, force); `m₁ × m₂` and `m ×* f` the
//! motion and force cross products; `s_j` the axis of joint `j` (`(a, 0)` revolute, `(0, a)`
//! prismatic), `v_k` the velocity of link `k`, `I_k` its spatial inertia. With
//! `M = Σ_k J_kᵀ I_k J_k`, Echeandia & Wensing (2021, "Numerical methods to compute the
//! Coriolis matrix and Christoffel symbols for rigid-body systems") show that
//!
//! ```text
//! C = Σ_k J_kᵀ (I_k J̇_k + B_k J_k),   B_k = ½ (İ_k + (I_k v_k) ×̄*),   (h ×̄*) s = s ×* h
//! ```
//!
//! is exactly the Christoffel form (`İ_k = v_k ×* I_k − I_k v_k ×` the inertial time
//! derivative; `B_k + B_kᵀ = İ_k` gives `Ṁ = C + Cᵀ`, `B_k v_k = v_k ×* I_k v_k` gives the
//! Newton–Euler bias). For a serial chain the column of joint `j` in `J_k` is `s_j` for
//! `k ≥ j`, and `J̇_k` has `ṡ_j = v_j × s_j`, so with the composite inertia `I^c_m = Σ_{k≥m} I_k`
//! and the composite momentum `H_m = Σ_{k≥m} I_k v_k`:
//!
//! ```text
//! P_m = I^c_m s_m                               (the composite-rigid-body force of M)
//! K_m = İ^c_m s_m = v_m ×* P_m − I^c_m ṡ_m + (d/dt I^c_m)_local s_m
//! X_m = s_m ×* H_m
//! F_m = I^c_m ṡ_m + ½ (K_m + X_m),   Q_m = B^cᵀ_m s_m = ½ (K_m − X_m)
//! C_im = s_iᵀ F_m           (i ≤ m),        C_mj = ṡ_jᵀ P_m + s_jᵀ Q_m     (j < m)
//! ```
//!
//! with `F_m`, `P_m`, `Q_m` carried as forces from frame `m` to frame `i` or `j`. The local time
//! derivative of the composite's ten parameters is one directional-derivative sweep (along
//! `q̇`) over the composite-body DAG, which has `O(n)` nodes. Everything else is `O(n)` per
//! joint pair, so the whole matrix costs `O(n²)`.

use plantc_dsl::ir::JointKind;

use super::composite_rigid_body::{Composite, composite_bodies};
use super::kinematics::JointTransform;
use super::prepared::PreparedArm;
use crate::symbolic::vector::{self, Vec3};
use crate::symbolic::{Arena, Differentiator, ExprId, Symbol};

/// A spatial motion `(ω, v)` or force `(n, f)` in one link frame.
type Spatial = (Vec3, Vec3);

fn spatial_add(arena: &mut Arena, a: Spatial, b: Spatial) -> Spatial {
    (vector::add(arena, a.0, b.0), vector::add(arena, a.1, b.1))
}

fn spatial_sub(arena: &mut Arena, a: Spatial, b: Spatial) -> Spatial {
    (vector::sub(arena, a.0, b.0), vector::sub(arena, a.1, b.1))
}

fn spatial_scale(arena: &mut Arena, factor: ExprId, a: Spatial) -> Spatial {
    (
        vector::scale(arena, factor, a.0),
        vector::scale(arena, factor, a.1),
    )
}

/// `I (ω, v) = (I_o ω + h × v, m v + ω × h)` for mass `m`, first moment `h`, inertia `I_o`.
fn inertia_times(arena: &mut Arena, body: &Composite, motion: Spatial) -> Spatial {
    let (omega, velocity) = motion;
    let rotational = vector::mat_vec(arena, &body.inertia, omega);
    let coupling = vector::cross(arena, body.first_moment, velocity);
    let linear = vector::scale(arena, body.mass, velocity);
    let swept = vector::cross(arena, omega, body.first_moment);
    (
        vector::add(arena, rotational, coupling),
        vector::add(arena, linear, swept),
    )
}

/// `(ω, v) ×* (n, f) = (ω × n + v × f, ω × f)`.
fn force_cross(arena: &mut Arena, motion: Spatial, force: Spatial) -> Spatial {
    let angular = vector::cross(arena, motion.0, force.0);
    let linear = vector::cross(arena, motion.1, force.1);
    (
        vector::add(arena, angular, linear),
        vector::cross(arena, motion.0, force.1),
    )
}

/// A force in link coordinates re-expressed about the parent origin in parent axes.
fn force_to_parent(arena: &mut Arena, transform: &JointTransform, force: Spatial) -> Spatial {
    let linear = transform.to_parent(arena, force.1);
    let rotated = transform.to_parent(arena, force.0);
    let lever = vector::cross(arena, transform.translation, linear);
    (vector::add(arena, rotated, lever), linear)
}

/// The joint's motion axis `s` in its own frame.
fn axis(arena: &mut Arena, transform: &JointTransform) -> Spatial {
    let zero = vector::zero_vector(arena);
    match transform.kind {
        JointKind::Revolute => (transform.axis, zero),
        JointKind::Prismatic => (zero, transform.axis),
    }
}

/// `mᵀ f = ω·n + v·f`.
fn pairing(arena: &mut Arena, motion: Spatial, force: Spatial) -> ExprId {
    let angular = vector::dot(arena, motion.0, force.0);
    let linear = vector::dot(arena, motion.1, force.1);
    arena.add(angular, linear)
}

/// `(m₁ × m₂)` for `m₂ = s`: `(ω × s_ω, ω × s_v + v × s_ω)`.
fn motion_cross(arena: &mut Arena, motion: Spatial, other: Spatial) -> Spatial {
    let angular = vector::cross(arena, motion.0, other.0);
    let first = vector::cross(arena, motion.0, other.1);
    let second = vector::cross(arena, motion.1, other.0);
    (angular, vector::add(arena, first, second))
}

/// Link velocities `(ω_i, v_i)` in link frames.
fn link_velocities(
    arena: &mut Arena,
    transforms: &[JointTransform],
    qd: &[ExprId],
) -> Vec<Spatial> {
    let zero = vector::zero_vector(arena);
    let mut parent: Spatial = (zero, zero);
    let mut velocities = Vec::with_capacity(transforms.len());
    for (index, transform) in transforms.iter().enumerate() {
        let swept = vector::cross(arena, parent.0, transform.translation);
        let origin_velocity = vector::add(arena, parent.1, swept);
        let omega = transform.to_link(arena, parent.0);
        let velocity = transform.to_link(arena, origin_velocity);
        let joint_rate = vector::scale(arena, qd[index], transform.axis);
        let own = match transform.kind {
            JointKind::Revolute => (vector::add(arena, omega, joint_rate), velocity),
            JointKind::Prismatic => (omega, vector::add(arena, velocity, joint_rate)),
        };
        velocities.push(own);
        parent = own;
    }
    velocities
}

/// `C(q, q̇)`, row-major, by the recursion in the module docs.
pub fn recursive_coriolis_matrix(
    arena: &mut Arena,
    arm: &PreparedArm,
    transforms: &[JointTransform],
    qd: &[ExprId],
) -> Vec<Vec<ExprId>> {
    let dof = arm.dof();
    let composites = composite_bodies(arena, arm, transforms);
    let velocities = link_velocities(arena, transforms, qd);
    // d/dt of each composite's parameters in its own frame: one sweep along q̇.
    let seeds = (0..dof).map(|k| (Symbol::position(k), qd[k])).collect();
    let mut tangent = Differentiator::along(seeds);
    let mut composite_rates = Vec::with_capacity(dof);
    for composite in &composites {
        let first_moment = composite
            .first_moment
            .map(|entry| tangent.derivative(arena, entry));
        let inertia = composite
            .inertia
            .map(|row| row.map(|entry| tangent.derivative(arena, entry)));
        composite_rates.push(Composite {
            mass: arena.zero(),
            first_moment,
            inertia,
        });
    }
    // Composite momenta H_m = I_m v_m + carried H_{m+1}.
    let mut momenta: Vec<Spatial> = Vec::with_capacity(dof);
    let mut carried: Option<Spatial> = None;
    for index in (0..dof).rev() {
        let joint = &arm.joints[index];
        let own_body = Composite {
            mass: arena.constant(joint.mass),
            first_moment: vector::constant_vector(arena, joint.first_moment),
            inertia: vector::constant_matrix(arena, joint.inertia_about_origin),
        };
        let mut momentum = inertia_times(arena, &own_body, velocities[index]);
        if let Some(child) = carried {
            momentum = spatial_add(arena, momentum, child);
        }
        carried = Some(force_to_parent(arena, &transforms[index], momentum));
        momenta.push(momentum);
    }
    momenta.reverse();

    let axes: Vec<Spatial> = transforms
        .iter()
        .map(|transform| axis(arena, transform))
        .collect();
    let axis_rates: Vec<Spatial> = (0..dof)
        .map(|index| motion_cross(arena, velocities[index], axes[index]))
        .collect();
    let half = arena.constant(0.5);
    let zero = arena.zero();
    let mut coriolis = vec![vec![zero; dof]; dof];
    for m in 0..dof {
        let (axis_m, rate_m) = (axes[m], axis_rates[m]);
        let composite_force = inertia_times(arena, &composites[m], axis_m);
        let inertia_rate_force = inertia_times(arena, &composite_rates[m], axis_m);
        let transported = force_cross(arena, velocities[m], composite_force);
        let inertia_on_rate = inertia_times(arena, &composites[m], rate_m);
        let partial = spatial_sub(arena, transported, inertia_on_rate);
        let inertia_derivative = spatial_add(arena, partial, inertia_rate_force);
        let momentum_term = force_cross(arena, axis_m, momenta[m]);
        let sum = spatial_add(arena, inertia_derivative, momentum_term);
        let half_sum = spatial_scale(arena, half, sum);
        let mut column_force = spatial_add(arena, inertia_on_rate, half_sum);
        let difference = spatial_sub(arena, inertia_derivative, momentum_term);
        let mut row_force = spatial_scale(arena, half, difference);
        let mut mass_force = composite_force;
        coriolis[m][m] = pairing(arena, axis_m, column_force);
        for j in (0..m).rev() {
            let child = &transforms[j + 1];
            column_force = force_to_parent(arena, child, column_force);
            row_force = force_to_parent(arena, child, row_force);
            mass_force = force_to_parent(arena, child, mass_force);
            coriolis[j][m] = pairing(arena, axes[j], column_force);
            let through_rate = pairing(arena, axis_rates[j], mass_force);
            let through_axis = pairing(arena, axes[j], row_force);
            coriolis[m][j] = arena.add(through_rate, through_axis);
        }
    }
    coriolis
}
