//! Exact partial derivatives of `M(q)`, its time derivative `Ṁ`, and the Christoffel
//! Coriolis matrix `C(q, q̇)`.
//!
//! # Method (exact, no finite differences)
//!
//! From the composite-rigid-body form `M_ij = s_iᵀ I^C_l s_j` (`l = max(i, j)`, see
//! [`super::dynamics`]) every factor is a body-fixed quantity, and a change of `q_k` moves
//! all bodies `b ≥ k` rigidly with the spatial velocity `s_k` per unit `q_k`. Hence
//! (Featherstone §2.9–2.13, [`super::spatial`]):
//!
//! ```text
//! ∂s_i/∂q_k   = crm(s_k) s_i                           if k < i, else 0
//!               (s_i is fixed to link i − 1, and crm(s_i) s_i = 0)
//! ∂I^C_l/∂q_k = crf(s_k) I^C_m − I^C_m crm(s_k),        m = max(l, k)
//!               (only bodies b ≥ k move; the sum over b ≥ max(l, k) is I^C_m)
//! ∂M_ij/∂q_k  = (∂s_i)ᵀ I^C_l s_j + s_iᵀ (∂I^C_l) s_j + s_iᵀ I^C_l ∂s_j
//! ```
//!
//! The rotor terms `N² J_r` are constant. Then, with the Christoffel symbols
//! `c_ijk = ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i)`:
//!
//! ```text
//! C_ij = Σ_k c_ijk q̇_k,     Ṁ = Σ_k (∂M/∂q_k) q̇_k
//! ```
//!
//! so `(Ṁ − 2C)_ij = Σ_k (∂M_jk/∂q_i − ∂M_ik/∂q_j) q̇_k`, skew-symmetric by construction, and
//! `C q̇` equals the Newton–Euler Coriolis torque (checked in the tests, which also compare
//! every `∂M/∂q_k` with central differences of `M`).

use nalgebra::DMatrix;

use super::Arm;
use super::spatial::{force_cross, motion_cross};

impl Arm {
    /// `∂M/∂q_k` for every `k` (n matrices of n × n).
    pub fn mass_matrix_partial_derivatives(&self, q: &[f64]) -> Vec<DMatrix<f64>> {
        let frames = self.link_frames(q);
        let motion_vectors = self.joint_motion_vectors(&frames);
        let composite = self.composite_inertias(&frames);
        let n_joints = self.dof();
        (0..n_joints)
            .map(|moving_joint| {
                let moving = &motion_vectors[moving_joint];
                let motion_cross_moving = motion_cross(moving);
                let force_cross_moving = force_cross(moving);
                let motion_vector_derivatives: Vec<_> = motion_vectors
                    .iter()
                    .enumerate()
                    .map(|(joint_idx, vector)| {
                        if moving_joint < joint_idx {
                            motion_cross_moving * vector
                        } else {
                            nalgebra::Vector6::zeros()
                        }
                    })
                    .collect();
                DMatrix::from_fn(n_joints, n_joints, |row, column| {
                    let outer = row.max(column);
                    let moved = outer.max(moving_joint);
                    let composite_derivative = force_cross_moving * composite[moved]
                        - composite[moved] * motion_cross_moving;
                    motion_vector_derivatives[row].dot(&(composite[outer] * motion_vectors[column]))
                        + motion_vectors[row].dot(&(composite_derivative * motion_vectors[column]))
                        + motion_vectors[row]
                            .dot(&(composite[outer] * motion_vector_derivatives[column]))
                })
            })
            .collect()
    }

    /// `Ṁ(q, q̇) = Σ_k (∂M/∂q_k) q̇_k`.
    pub fn mass_matrix_time_derivative(&self, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
        let n_joints = self.dof();
        self.mass_matrix_partial_derivatives(q).iter().zip(qd).fold(
            DMatrix::zeros(n_joints, n_joints),
            |sum, (partial, &velocity)| sum + partial * velocity,
        )
    }

    /// The Christoffel Coriolis matrix `C(q, q̇)`, `C_ij = Σ_k c_ijk q̇_k`.
    pub fn coriolis_matrix(&self, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
        let partials = self.mass_matrix_partial_derivatives(q);
        let n_joints = self.dof();
        DMatrix::from_fn(n_joints, n_joints, |row, column| {
            (0..n_joints)
                .map(|k| {
                    0.5 * (partials[k][(row, column)] + partials[column][(row, k)]
                        - partials[row][(column, k)])
                        * qd[k]
                })
                .sum()
        })
    }
}
