//! Emission of the per-joint observers: `DisturbanceObserver` and `TorqueEstimator`.
//!
//! In: the arm, its requested observers, the sample time and discretisation. Out: two `Copy`
//! structs with `const fn new()`, `reset()` and `step()`, whose coefficients are computed here
//! at compile time. They implement exactly the discrete definitions of the runtime's reference
//! observers (`plantc_runtime::manipulator::observers`, ARCHITECTURE.md "Discrete-time
//! conventions"): per joint `i` with nominal `J_n`, `K_tn` and bandwidth `g`,
//!
//! ```text
//! disturbance observer:  u = [K_tn I, q̇],  ẋ = −g x + g K_tn I + g² J_n q̇,  τ̂_dis = x − g J_n q̇
//! torque estimator:      q̈̂ = s g/(s + g) q̇      (ẋ_a = −g x_a + g q̇,  q̈̂ = −g x_a + g q̇)
//!                        v = K_tn I − τ̂_int − (M_ii − J_n) q̈̂ − f(q̇)
//!                        ẋ = −g x + g v + g² J_n q̇,  τ̂_ext = x − g J_n q̇
//! ```
//!
//! Since `τ̂_int,i + M_ii q̈̂_i` is the inverse dynamics `(M q̈̂ + C q̇ + g)_i`, the model term
//! is emitted as `inverse_dynamics(q, q̇, q̈̂)_i − J_n q̈̂_i`: one Newton–Euler pass instead of
//! the interactive torque plus a mass matrix.
//!
//! The filters are the banks of [`super::joint_filters`], discretised by
//! [`crate::discretize`] like every other generated block; the hybrid `Controller` is emitted
//! from the same banks.

use plantc_dsl::ir::{JointObserver, Manipulator, Model};
use plantc_dsl::{Diagnostic, SourceMap};
use proc_macro2::TokenStream;
use quote::quote;

use super::joint_filters::{BankInputs, FilterBank, emit_bank_step, located_discrete_bank};
use crate::Float;
use crate::emit::{OperationCount, float_type};

/// The observer types the model requests (nothing when it requests none).
pub fn emit_observers(
    model: &Model,
    arm: &Manipulator,
    source_map: &SourceMap,
    float: Float,
) -> Result<TokenStream, Vec<Diagnostic>> {
    let mut items = TokenStream::new();
    if let Some(observer) = &arm.observers.disturbance {
        items.extend(disturbance_observer(
            model, arm, observer, source_map, float,
        )?);
    }
    if let Some(observer) = &arm.observers.reaction_torque {
        items.extend(torque_estimator(model, arm, observer, source_map, float)?);
    }
    Ok(items)
}

/// The discretised `bank` of `observer`, errors located at the observer's bandwidth.
fn bank(
    model: &Model,
    arm: &Manipulator,
    observer: &JointObserver,
    bank: FilterBank,
    source_map: &SourceMap,
    observer_name: &str,
) -> Result<crate::discretize::DiscreteSystem, Vec<Diagnostic>> {
    located_discrete_bank(
        arm,
        observer,
        bank,
        model.sample_time,
        model.discretization,
        source_map,
        &format!("observer.{observer_name}.bandwidth"),
    )
}

/// The step's inputs: the `currents` and `velocities` parameters.
fn parameter_inputs() -> BankInputs {
    BankInputs {
        currents: quote!(currents),
        velocities: quote!(velocities),
    }
}

fn disturbance_observer(
    model: &Model,
    arm: &Manipulator,
    observer: &JointObserver,
    source_map: &SourceMap,
    float: Float,
) -> Result<TokenStream, Vec<Diagnostic>> {
    let float_type = float_type(float);
    let system = bank(
        model,
        arm,
        observer,
        FilterBank::DisturbanceObserver,
        source_map,
        "disturbance",
    )?;
    let (step, estimate) = emit_bank_step(
        &system,
        FilterBank::DisturbanceObserver,
        &quote!(self.state),
        &parameter_inputs(),
        "estimate",
        float,
        &mut OperationCount::default(),
    );
    let zero = crate::emit::float_literal(0.0, float);
    Ok(quote! {
        /// Per-joint disturbance observers `τ̂_dis = LPF_g(K_tn I − J_n q̈)` (MATH.md §3), realised
        /// without an acceleration: `ẋ = −g x + g (K_tn I + g J_n q̇)`, `τ̂_dis = x − g J_n q̇`,
        /// discretised at compile time. State zero after `new` and `reset`.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct DisturbanceObserver {
            state: [#float_type; DOF],
        }

        impl Default for DisturbanceObserver {
            fn default() -> Self {
                Self::new()
            }
        }

        impl DisturbanceObserver {
            /// All states zero.
            pub const fn new() -> Self {
                DisturbanceObserver { state: [#zero; DOF] }
            }

            /// Zeroes every state.
            pub fn reset(&mut self) {
                self.state = [#zero; DOF];
            }

            /// `τ̂_dis[k]` (N·m, N) from the motor currents (A) and joint velocities (rad/s, m/s)
            /// of sample `k`; then advances to `k + 1`.
            pub fn step(&mut self, currents: &[#float_type; DOF], velocities: &[#float_type; DOF]) -> [#float_type; DOF] {
                #step
                #estimate
            }
        }
    })
}

fn torque_estimator(
    model: &Model,
    arm: &Manipulator,
    observer: &JointObserver,
    source_map: &SourceMap,
    float: Float,
) -> Result<TokenStream, Vec<Diagnostic>> {
    let float_type = float_type(float);
    let mut count = OperationCount::default();
    let differentiator = bank(
        model,
        arm,
        observer,
        FilterBank::PseudoDifferentiator,
        source_map,
        "reaction_torque",
    )?;
    let filter = bank(
        model,
        arm,
        observer,
        FilterBank::TorqueEstimatorFilter,
        source_map,
        "reaction_torque",
    )?;
    let (differentiator_step, accelerations) = emit_bank_step(
        &differentiator,
        FilterBank::PseudoDifferentiator,
        &quote!(self.differentiator_state),
        &parameter_inputs(),
        "acceleration",
        float,
        &mut count,
    );
    let (filter_step, external_torques) = emit_bank_step(
        &filter,
        FilterBank::TorqueEstimatorFilter,
        &quote!(self.filter_state),
        &parameter_inputs(),
        "external_torque",
        float,
        &mut count,
    );
    let model_inputs = arm.joints.iter().enumerate().map(|(index, joint)| {
        let i = proc_macro2::Literal::usize_unsuffixed(index);
        let torque = super::acceleration::scaled(
            joint.motor.nominal_torque_constant,
            quote!(currents[#i]),
            float,
        );
        let nominal_inertia = crate::emit::float_literal(joint.motor.nominal_inertia, float);
        quote!(#torque - (model[#i] - #nominal_inertia * acceleration[#i]) - friction[#i])
    });
    let zero = crate::emit::float_literal(0.0, float);
    Ok(quote! {
        /// One sample of the torque estimator.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct TorqueEstimate {
            /// External (reaction) torque estimate `τ̂_ext`, N·m (N).
            pub external_torque: [#float_type; DOF],
            /// Acceleration estimate `q̈̂`, rad/s² (m/s²).
            pub acceleration: [#float_type; DOF],
        }

        /// Per-joint torque estimators (reaction-torque observers, MATH.md §3): the interactive
        /// torque, the self-inertia variation `(M_ii − J_n) q̈̂` and the friction are subtracted
        /// inside the filter, with `q̈̂` the pseudo-derivative `s g/(s + g)` of the velocity.
        /// State zero after `new` and `reset`.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct TorqueEstimator {
            differentiator_state: [#float_type; DOF],
            filter_state: [#float_type; DOF],
        }

        impl Default for TorqueEstimator {
            fn default() -> Self {
                Self::new()
            }
        }

        impl TorqueEstimator {
            /// All states zero.
            pub const fn new() -> Self {
                TorqueEstimator { differentiator_state: [#zero; DOF], filter_state: [#zero; DOF] }
            }

            /// Zeroes every state.
            pub fn reset(&mut self) {
                *self = Self::new();
            }

            /// The estimate at sample `k` from the joint positions (rad, m), velocities (rad/s,
            /// m/s) and motor currents (A); then advances to `k + 1`.
            pub fn step(
                &mut self,
                positions: &[#float_type; DOF],
                velocities: &[#float_type; DOF],
                currents: &[#float_type; DOF],
            ) -> TorqueEstimate {
                #differentiator_step
                let acceleration = #accelerations;
                // τ̂_int + M_ii q̈̂ is the inverse dynamics at q̈̂.
                let model = inverse_dynamics(positions, velocities, &acceleration);
                let friction = friction_torque(velocities);
                let model_input = [#(#model_inputs),*];
                #filter_step
                TorqueEstimate { external_torque: #external_torques, acceleration }
            }
        }
    })
}
