//! Emission of the generated manipulator controller: per-joint disturbance observer, torque
//! estimator, task-space reaction-force estimate and the workspace hybrid force/position
//! controller with disturbance-compensated acceleration control (docs/THEORY.md §10, Murakami, Yu & Ohnishi (1993)).
//!
//! In: a checked manipulator model with a force controller (the front end guarantees the
//! disturbance observer and the torque estimator it needs), its source map and the emit
//! options. Out: `TASK_ROWS`, `TASK_JACOBIAN_ROWS`, `Measurement`, `Reference`,
//! `ControlOutput` and `Controller` (`const fn new()`, `reset()`, one `step()` per control
//! period), or nothing for a model without a force controller. The generated code runs the
//! generated `DisturbanceObserver` and `TorqueEstimator` ([`super::observers`]) and calls the
//! generated `tool_kinematics` by name, once per step (pose, Jacobian and `J̇ q̇` from one
//! pass that shares their sines, cosines and rotations); it is `no_std`,
//! allocation-free, `unsafe`-free and panic-free (constant indices, or loops over `DOF` and
//! `TASK_ROWS` indexing arrays of exactly those lengths; the only division by a runtime value
//! is guarded, see [`linear_algebra`]).
//!
//! # The step, exactly as the runtime reference defines it
//!
//! (`plantc_runtime::manipulator::control::HybridForceController` and
//! `plantc_runtime::manipulator::observers`; lockstep tests hold the two to 1e-9 relative.)
//! Per joint `i` with nominal `J_n`, `K_tn`, current limit `I_max`; at sample `k`:
//!
//! ```text
//! τ̂_dis   = DisturbanceObserver::step(I, q̇)              (super::observers)
//! τ̂_ext   = TorqueEstimator::step(q, q̇, I)                (super::observers, docs/THEORY.md §9)
//! J_t     = rows TASK_JACOBIAN_ROWS of tool_jacobian(q)   (force ∪ position axes, x y z rx ry rz)
//! G       = J_t J_tᵀ + λ² 1                              (λ: singularity_damping)
//! F̂       = G⁻¹ J_t τ̂_ext  = J#ᵀ τ̂_ext,  J# = J_tᵀ G⁻¹   (force the tool exerts, task rows)
//! e_r     = x_cmd − x (translation rows), ½ Σ_c r_c × r_cmd,c (rotation rows)
//! ẍ_ref,r = K_f (F_cmd − F̂)_r − K_vf (J_t q̇)_r − (J̇q̇)_r   (force rows)
//!         = K_p e_r − K_v (J_t q̇)_r − (J̇q̇)_r              (position rows)
//! q̈_ref   = J# ẍ_ref = J_tᵀ G⁻¹ ẍ_ref
//! I_ref,i = clamp((J_n q̈_ref,i + τ̂_dis,i)/K_tn, −I_max, I_max)
//! near_singular = J_t J_tᵀ − λ² 1 is not positive definite   (σ_min(J_t) ≤ λ)
//! ```
//!
//! `K_vf` is the model's `force_damping`; with `K_vf = 0` its term is not emitted (the law of
//! Murakami, Yu & Ohnishi (1993)).
//!
//! Why the damped inverse is used always: it keeps the law continuous across the flag, and
//! away from singularities it differs from `J_t⁻¹` by a relative `λ²/σ²`. Why this cancels the
//! plant: with `τ̂_dis ≈ K_tn I − J_n q̈` each joint behaves as its nominal inertia following
//! `q̈_ref`, so the task rows follow `ẍ_ref`; with `τ̂_ext ≈ Jᵀ F_robot` (the model terms are
//! subtracted inside the estimator's filter) `F̂ ≈ F_robot` on the task rows.
//!
//! Should the damped system ever fail to factorise (only for a non-finite Jacobian, since
//! `G ⪰ λ² 1`), the force estimate and the joint acceleration reference are zero for that
//! sample and `near_singular` is raised, instead of dividing by zero.
//!
//! Faults ([`faults`]): a measurement outside `POSITION_BOUND`, `VELOCITY_BOUND` or
//! `MEASURED_CURRENT_BOUNDS`, or a step that computes a non-finite current before the clamp,
//! estimate or reference, leaves every observer as it was and returns the last valid output
//! with `fault` set; the next valid sample continues as if the faulty one had never come.
//! The start from the first measurement is part of the observers' step, so a faulty first
//! sample leaves them unstarted and the first valid one starts them.

pub mod faults;
pub mod feasibility;
pub mod linear_algebra;
#[cfg(test)]
pub(crate) mod test_arms;
#[cfg(test)]
mod tests;

use plantc_dsl::ir::{ForceController, Manipulator, TaskAxis};
use plantc_dsl::{Diagnostic, SourceMap};
use proc_macro2::{Literal, TokenStream};
use quote::quote;

use crate::EmitOptions;
use crate::emit::{float_literal, float_type};

/// How one task row is controlled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowLaw {
    /// `K_f (F_cmd − F̂)`.
    Force,
    /// `K_p e − K_v ẋ` with a translational error.
    Translation,
    /// `K_p e − K_v ω` with the orientation error.
    Rotation,
}

/// One controlled task row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TaskRow {
    /// The axis.
    pub axis: TaskAxis,
    /// Its row in the tool Jacobian.
    pub jacobian_row: usize,
    /// Force or position control.
    pub law: RowLaw,
}

/// The task rows: force ∪ position axes in Jacobian row order, each under force control if it
/// is a force axis (the front end makes the two lists disjoint).
pub fn task_rows(force: &ForceController) -> Vec<TaskRow> {
    let mut axes: Vec<TaskAxis> = force
        .force_axes
        .iter()
        .chain(&force.position_axes)
        .copied()
        .collect();
    axes.sort();
    axes.dedup();
    axes.into_iter()
        .map(|axis| {
            let jacobian_row = axis.jacobian_row();
            let law = if force.force_axes.contains(&axis) {
                RowLaw::Force
            } else if jacobian_row < 3 {
                RowLaw::Translation
            } else {
                RowLaw::Rotation
            };
            TaskRow {
                axis,
                jacobian_row,
                law,
            }
        })
        .collect()
}

/// An internal-error diagnostic: the front end must have rejected what reached this point.
fn internal_error(message: &str, source_map: &SourceMap) -> Vec<Diagnostic> {
    vec![Diagnostic::error(
        crate::assemble::INTERNAL_ERROR,
        format!("{message}; this is a bug in plantc"),
        source_map.locate("controller.force"),
    )]
}

/// Emits the controller items for `arm` (nothing without a force controller).
///
/// Errors: force axes the arm cannot act along ([`feasibility`], a user error located at the
/// force controller); a force controller without its observers (an internal error: the front
/// end rejects it). The `Controller` runs the generated `DisturbanceObserver` and
/// `TorqueEstimator` ([`super::observers`]), whose own emission reports non-finite
/// coefficients.
pub fn emit_controllers(
    arm: &Manipulator,
    source_map: &SourceMap,
    options: &EmitOptions,
) -> Result<TokenStream, Vec<Diagnostic>> {
    let Some(gains) = &arm.force else {
        return Ok(TokenStream::new());
    };
    if arm.observers.disturbance.is_none() || arm.observers.reaction_torque.is_none() {
        return Err(internal_error(
            "the force controller reached code generation without its disturbance observer \
             and torque estimator",
            source_map,
        ));
    }
    feasibility::check_force_axes(arm, source_map)?;
    let float = options.float;
    let f = float_type(float);
    let zero = float_literal(0.0, float);
    let unsaturated = arm.joints.iter().enumerate().map(|(index, joint)| {
        let i = Literal::usize_unsuffixed(index);
        let demanded = super::acceleration::scaled(
            joint.motor_or_placeholder().nominal_inertia,
            quote!(acceleration_reference[#i]),
            float,
        );
        super::acceleration::unsaturated_current(joint, quote!(#demanded + disturbance[#i]), float)
    });
    let saturated = super::acceleration::saturated_currents(arm, float);
    let step = faults::hold_on_fault(
        &quote!(Measurement),
        &quote!(Reference),
        &quote!(ControlOutput),
    );
    let rows = task_rows(gains);
    let n_rows = Literal::usize_unsuffixed(rows.len());
    let jacobian_rows: Vec<Literal> = rows
        .iter()
        .map(|row| Literal::usize_unsuffixed(row.jacobian_row))
        .collect();
    let (kp, kv, kf) = (
        float_literal(gains.kp, float),
        float_literal(gains.kv, float),
        float_literal(gains.kf, float),
    );
    let force_damping = (gains.force_damping != 0.0).then(|| {
        let gain = float_literal(gains.force_damping, float);
        move |row: &Literal| quote!(- #gain * task_velocity[#row])
    });
    let needs_translation = rows.iter().any(|row| row.law == RowLaw::Translation);
    let needs_rotation = rows.iter().any(|row| row.law == RowLaw::Rotation);
    let task_accelerations = rows.iter().enumerate().map(|(index, row)| {
        let r = Literal::usize_unsuffixed(index);
        let a = Literal::usize_unsuffixed(row.jacobian_row);
        match row.law {
            RowLaw::Force => {
                let damping = force_damping.as_ref().map(|term| term(&r));
                quote! {
                    #kf * (reference.force[#a] - force_estimate[#r]) #damping - jacobian_dot_qd[#a]
                }
            }
            RowLaw::Translation => quote! {
                #kp * (reference.position[#a] - tool_position[#a])
                    - #kv * task_velocity[#r] - jacobian_dot_qd[#a]
            },
            RowLaw::Rotation => {
                let e = Literal::usize_unsuffixed(row.jacobian_row - 3);
                quote! {
                    #kp * rotation_error[#e] - #kv * task_velocity[#r] - jacobian_dot_qd[#a]
                }
            }
        }
    });
    // The pose fields no row uses are left to `..`; see `kinematics` below for their cost.
    let position_field = needs_translation.then(|| quote!(position: tool_position,));
    let rotation_field = needs_rotation.then(|| quote!(rotation: tool_rotation,));
    let rotation_error = needs_rotation.then(|| {
        quote!(let rotation_error = Self::orientation_error(&tool_rotation, &reference.rotation);)
    });
    // One fused pass instead of `tool_pose`, `tool_jacobian` and `tool_jacobian_dot_qd`. The
    // optimiser may keep `tool_kinematics` out of line (the Cortex-M4 firmware of
    // docs/FIRMWARE.md does), and then the pose entries no row uses are computed all the
    // same; they cost little, since the Jacobian and `J̇ q̇` need the same rotations: the
    // whole pose adds 1 of 34 flops on models/two-link-arm.plant, 3 of 123 on the three-DOF
    // arm, 13 of 431 on the Panda and 17 of 375 on the UR5.
    let kinematics = quote! {
        let ToolKinematics { #position_field #rotation_field jacobian, jacobian_dot_qd, .. } =
            tool_kinematics(positions, velocities);
    };
    let uses_task_velocity = needs_translation || needs_rotation || force_damping.is_some();
    // With no task rows at all the reference has nothing to command.
    let reference_unused = if rows.is_empty() {
        quote!(let _ = reference;)
    } else {
        TokenStream::new()
    };
    let task_velocity = if uses_task_velocity {
        quote!(let task_velocity = Self::task_rows_times(&task_jacobian, velocities);)
    } else {
        TokenStream::new()
    };
    let damping_squared = float_literal(gains.singularity_damping.powi(2), float);
    let negative_damping_squared = float_literal(-gains.singularity_damping.powi(2), float);
    let damping = float_literal(gains.singularity_damping, float);
    let axis_names: Vec<&str> = rows.iter().map(|row| row.axis.name()).collect();
    let task_rows_doc = crate::emit::doc_attributes(&format!(
        "Number of task rows of the hybrid controller: the force and position axes \
         `[{}]`, in this order.",
        axis_names.join(", ")
    ));
    let force_names: Vec<&str> = gains.force_axes.iter().map(|&axis| axis.name()).collect();
    let position_names: Vec<&str> = gains
        .position_axes
        .iter()
        .map(|&axis| axis.name())
        .collect();
    let controller_doc = crate::emit::doc_attributes(&format!(
        "Workspace hybrid force/position controller: force control along `[{}]`, position \
         control along `[{}]`, with per-joint disturbance observers, the torque estimator and \
         the damped task-space inverse (λ = {}); plantc docs/THEORY.md §10.",
        force_names.join(", "),
        position_names.join(", "),
        crate::emit::human_number(gains.singularity_damping),
    ));
    let helpers = linear_algebra::emit_linear_algebra(float, needs_rotation);
    Ok(quote! {
        #task_rows_doc
        pub const TASK_ROWS: usize = #n_rows;

        /// Row of `tool_jacobian` (`0 1 2` = `vx vy vz`, `3 4 5` = `wx wy wz`) of each task row.
        pub const TASK_JACOBIAN_ROWS: [usize; TASK_ROWS] = [#(#jacobian_rows),*];

        /// Damping `λ` of the task-space inverse `J_tᵀ (J_t J_tᵀ + λ² 1)⁻¹` (units of the
        /// Jacobian rows: m/rad for translation, 1 for rotation).
        pub const SINGULARITY_DAMPING: #f = #damping;

        /// Measured joint quantities at one sample.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Measurement {
            /// Joint positions, rad (m for prismatic joints).
            pub positions: [#f; DOF],
            /// Joint velocities, rad/s (m/s).
            pub velocities: [#f; DOF],
            /// Motor currents, A.
            pub currents: [#f; DOF],
        }

        /// Task-space reference of one sample (base frame).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Reference {
            /// Tool origin position command, m (used on the translational position axes).
            pub position: [#f; 3],
            /// Tool orientation command, row-major like `tool_pose` (used on the rotational
            /// position axes).
            pub rotation: [[#f; 3]; 3],
            /// Force and moment the tool should exert on the environment, `[fx, fy, fz, mx, my,
            /// mz]` in N and N·m (used on the force axes).
            pub force: [#f; 6],
        }

        /// What the controller computed at one sample.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct ControlOutput {
            /// Motor current references, A, saturated at each motor's current limit.
            pub current_reference: [#f; DOF],
            /// Disturbance estimate `τ̂_dis`, N·m (N).
            pub disturbance: [#f; DOF],
            /// External (reaction) torque estimate `τ̂_ext`, N·m (N).
            pub external_torque: [#f; DOF],
            /// The torque estimator's acceleration over the last periods
            /// `q̈̃ = (q̇[k] − q̇[k−1])/Ts`, rad/s² (m/s²).
            pub acceleration_estimate: [#f; DOF],
            /// Joint acceleration reference `q̈_ref` handed to the joints, rad/s² (m/s²).
            pub acceleration_reference: [#f; DOF],
            /// Reaction-force estimate `F̂` on the task rows (order of `TASK_JACOBIAN_ROWS`),
            /// N on translational rows, N·m on rotational rows: what the tool exerts.
            pub force_estimate: [#f; TASK_ROWS],
            /// The damped inverse departs strongly from the exact one (`σ_min(J_t) ≤ λ`, a
            /// singularity is near), or the damped system could not be factorised.
            pub near_singular: bool,
            /// True when this sample was rejected: a measurement outside `POSITION_BOUND`,
            /// `VELOCITY_BOUND` or `MEASURED_CURRENT_BOUNDS` (NaN and ±∞ included), or a
            /// non-finite value computed from it or from the reference. The output is then
            /// the last valid one (all zero before the first), no observer advanced, and the
            /// next valid sample continues as if this one had never come.
            pub fault: bool,
        }

        impl ControlOutput {
            /// The output held before the first valid sample: zero currents and estimates.
            const AT_REST: Self = Self {
                current_reference: [#zero; DOF],
                disturbance: [#zero; DOF],
                external_torque: [#zero; DOF],
                acceleration_estimate: [#zero; DOF],
                acceleration_reference: [#zero; DOF],
                force_estimate: [#zero; TASK_ROWS],
                near_singular: false,
                fault: false,
            };
        }

        #controller_doc
        ///
        /// Every observer state is zero after `new` and `reset`, and the first valid sample
        /// after either starts every observer from that sample (plantc ARCHITECTURE.md
        /// "Discrete-time conventions"): the disturbance estimate is then `K_tn I`, so the
        /// current flowing is commanded on, and the force estimate is the model's at rest.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Controller {
            disturbance_observer: DisturbanceObserver,
            torque_estimator: TorqueEstimator,
            last_output: ControlOutput,
        }

        impl Default for Controller {
            fn default() -> Self {
                Self::new()
            }
        }

        impl Controller {
            /// Every observer state zero, not started.
            pub const fn new() -> Self {
                Controller {
                    disturbance_observer: DisturbanceObserver::new(),
                    torque_estimator: TorqueEstimator::new(),
                    last_output: ControlOutput::AT_REST,
                }
            }

            /// Zeroes every observer state; the next valid sample starts them again.
            pub fn reset(&mut self) {
                *self = Self::new();
            }

            #step

            /// The step proper; `None` when it computed a non-finite value, and the caller
            /// then restores the state it saved before.
            fn advance(&mut self, measurement: &Measurement, reference: &Reference) -> Option<ControlOutput> {
                let positions = &measurement.positions;
                let velocities = &measurement.velocities;
                let currents = &measurement.currents;
                #reference_unused
                let disturbance = self.disturbance_observer.advance(currents, velocities);
                let TorqueEstimate { external_torque, acceleration: acceleration_estimate } =
                    self.torque_estimator.advance(positions, velocities, currents);
                #kinematics
                let task_jacobian: [[#f; DOF]; TASK_ROWS] = [#(jacobian[#jacobian_rows]),*];
                let gram = Self::gram(&task_jacobian);
                let damped = Self::ldl_factor(&Self::shifted(gram, #damping_squared));
                let near_singular =
                    Self::ldl_factor(&Self::shifted(gram, #negative_damping_squared)).is_none();
                let force_estimate = match &damped {
                    Some((lower, diagonal)) => Self::ldl_solve(
                        lower,
                        diagonal,
                        &Self::task_rows_times(&task_jacobian, &external_torque),
                    ),
                    None => [#zero; TASK_ROWS],
                };
                #rotation_error
                #task_velocity
                let task_acceleration: [#f; TASK_ROWS] = [#(#task_accelerations),*];
                let acceleration_reference = match &damped {
                    Some((lower, diagonal)) => Self::task_rows_transpose_times(
                        &task_jacobian,
                        &Self::ldl_solve(lower, diagonal, &task_acceleration),
                    ),
                    None => [#zero; DOF],
                };
                let unsaturated: [#f; DOF] = [#(#unsaturated),*];
                let finite = all_finite(&unsaturated)
                    && all_finite(&disturbance)
                    && all_finite(&external_torque)
                    && all_finite(&acceleration_estimate)
                    && all_finite(&acceleration_reference)
                    && all_finite(&force_estimate);
                if !finite {
                    return None;
                }
                self.last_output = ControlOutput {
                    current_reference: #saturated,
                    disturbance,
                    external_torque,
                    acceleration_estimate,
                    acceleration_reference,
                    force_estimate,
                    near_singular: near_singular || damped.is_none(),
                    fault: false,
                };
                Some(self.last_output)
            }
        }

        #helpers
    })
}
