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
//! torque estimator:      q̈̃[k] = (q̇[k] − q̇[k−1])/Ts
//!                        v[k] = K_tn (I[k] + I[k−1])/2 − τ̂_int − M_ii q̈̃ − f(q̇)
//!                        τ̂_ext = Q v,  Q the low-pass g/(s + g) without delay
//!                        (ZOH: τ̂_ext[k] = e^{−gTs} τ̂_ext[k−1] + (1 − e^{−gTs}) v[k])
//! ```
//!
//! Both start from their first measurement (ARCHITECTURE.md "Discrete-time conventions"): the
//! first `step` after `new`/`reset` sets the disturbance observer's states to their
//! equilibrium for that sample's inputs (`τ̂_dis[0] = K_tn I[0]`), and the estimator's
//! `q̇[−1] = q̇[0]`, `I[−1] = I[0]` and its low-pass to the equilibrium for `v[0]`
//! (`τ̂_ext[0] = v[0]`); the runtime's reference does the same by its own arithmetic.
//!
//! Every acceleration-dependent term goes through the same filter, and the currents are those
//! that drove the acceleration `q̈̃` (the runtime module explains both). Since
//! `τ̂_int,i + M_ii q̈̃_i` is the inverse dynamics `(M q̈̃ + C q̇ + g)_i`, the model term is
//! emitted as `inverse_dynamics(q, q̇, q̈̃)_i`: one Newton–Euler pass instead of the interactive
//! torque plus a mass matrix.
//!
//! The filters and the estimator's input signals are those of [`super::joint_filters`],
//! discretised by [`crate::discretize`] like every other generated block; the hybrid
//! `Controller` is emitted from the same pieces.

use plantc_dsl::ir::{JointObserver, Manipulator, Model};
use plantc_dsl::{Diagnostic, SourceMap};
use proc_macro2::TokenStream;
use quote::quote;

use super::joint_filters::{FilterBank, emit_bank_step, located_bank_start, located_discrete_bank};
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

/// The source path errors about `observer_name` are located at: its bandwidth.
fn bandwidth_path(observer_name: &str) -> String {
    format!("observer.{observer_name}.bandwidth")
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
        &bandwidth_path(observer_name),
    )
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
        "estimate",
        float,
        &mut OperationCount::default(),
    );
    let start = located_bank_start(
        &system,
        FilterBank::DisturbanceObserver,
        &quote!(self.state),
        float,
        source_map,
        &bandwidth_path("disturbance"),
    )?;
    let zero = crate::emit::float_literal(0.0, float);
    Ok(quote! {
        /// Per-joint disturbance observers `τ̂_dis = LPF_g(K_tn I − J_n q̈)` (plantc docs/THEORY.md §8.2), realised
        /// without an acceleration: `ẋ = −g x + g (K_tn I + g J_n q̇)`, `τ̂_dis = x − g J_n q̇`,
        /// discretised at compile time. State zero after `new` and `reset`; the first `step`
        /// after either starts from its own sample (each state at its equilibrium for that
        /// sample held constant), so the first estimate is `K_tn I`, not a velocity transient.
        ///
        /// A sample outside `VELOCITY_BOUND` or `MEASURED_CURRENT_BOUNDS` (NaN and ±∞
        /// included), or one from which the step computes a non-finite estimate, is a fault:
        /// the state stays as it was and `step` returns the last valid estimate (zero before
        /// the first), as every controller `step` does.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct DisturbanceObserver {
            state: [#float_type; DOF],
            started: bool,
            last_estimate: [#float_type; DOF],
        }

        impl Default for DisturbanceObserver {
            fn default() -> Self {
                Self::new()
            }
        }

        impl DisturbanceObserver {
            /// All states zero, not started.
            pub const fn new() -> Self {
                DisturbanceObserver { state: [#zero; DOF], started: false, last_estimate: [#zero; DOF] }
            }

            /// Zeroes every state; the next `step` starts from its sample again.
            pub fn reset(&mut self) {
                *self = Self::new();
            }

            /// `τ̂_dis[k]` (N·m, N) from the motor currents (A) and joint velocities (rad/s, m/s)
            /// of sample `k`; then advances to `k + 1`. The first call after `new` or `reset`
            /// starts every state at its equilibrium for this sample. A faulty sample (see the
            /// type's docs) changes nothing and returns the last valid estimate.
            pub fn step(&mut self, currents: &[#float_type; DOF], velocities: &[#float_type; DOF]) -> [#float_type; DOF] {
                if velocities_in_range(velocities) && currents_in_range(currents) {
                    let saved = *self;
                    let estimate = self.advance(currents, velocities);
                    if all_finite(&estimate) {
                        self.last_estimate = estimate;
                        return estimate;
                    }
                    *self = saved;
                }
                self.last_estimate
            }

            /// The step proper, unchecked (the controllers check their measurement first).
            fn advance(&mut self, currents: &[#float_type; DOF], velocities: &[#float_type; DOF]) -> [#float_type; DOF] {
                if !self.started {
                    self.start(currents, velocities);
                }
                #step
                #estimate
            }

            /// Sets every state to its equilibrium for `currents` and `velocities` held
            /// constant, so that this sample's estimate is `K_tn I`.
            fn start(&mut self, currents: &[#float_type; DOF], velocities: &[#float_type; DOF]) {
                #start
                self.started = true;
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
    let filter = bank(
        model,
        arm,
        observer,
        FilterBank::EstimatorLowPass,
        source_map,
        "reaction_torque",
    )?;
    let (filter_step, external_torques) = emit_bank_step(
        &filter,
        FilterBank::EstimatorLowPass,
        &quote!(self.filter_state),
        "external_torque",
        float,
        &mut count,
    );
    let filter_start = located_bank_start(
        &filter,
        FilterBank::EstimatorLowPass,
        &quote!(self.filter_state),
        float,
        source_map,
        &bandwidth_path("reaction_torque"),
    )?;
    let rate = crate::emit::float_literal(1.0 / model.sample_time, float);
    let indices: Vec<proc_macro2::Literal> = (0..arm.joints.len())
        .map(proc_macro2::Literal::usize_unsuffixed)
        .collect();
    let accelerations = indices
        .iter()
        .map(|i| quote!((velocities[#i] - self.previous_velocities[#i]) * #rate));
    let model_inputs = arm.joints.iter().zip(&indices).map(|(joint, i)| {
        // K_tn (I[k] + I[k−1])/2: the motor torque over the periods q̈̃ spans.
        let torque = super::acceleration::scaled(
            0.5 * joint.motor_or_placeholder().nominal_torque_constant,
            quote!((currents[#i] + self.previous_currents[#i])),
            float,
        );
        quote!(#torque - model[#i] - friction[#i])
    });
    let zero = crate::emit::float_literal(0.0, float);
    Ok(quote! {
        /// One sample of the torque estimator.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct TorqueEstimate {
            /// External (reaction) torque estimate `τ̂_ext`, N·m (N).
            pub external_torque: [#float_type; DOF],
            /// Acceleration over the last periods `q̈̃ = (q̇[k] − q̇[k−1])/Ts`, rad/s² (m/s²).
            pub acceleration: [#float_type; DOF],
        }

        /// Per-joint torque estimators (reaction-torque observers, plantc docs/THEORY.md §9): the motor
        /// torque less the inverse dynamics `M q̈̃ + C q̇ + g` (the interactive torque and the
        /// self-inertia term) and the friction, all through one low-pass `g/(s + g)` per joint;
        /// `q̈̃` is the velocity difference over the last period and the current the mean of the
        /// last two measured, which drove it. State zero after `new` and `reset`; the first
        /// `step` after either starts from its own sample: the previous velocities and currents
        /// are that sample's, and the low-pass sits at its equilibrium for that sample's model
        /// input.
        ///
        /// A sample outside `POSITION_BOUND`, `VELOCITY_BOUND` or `MEASURED_CURRENT_BOUNDS`
        /// (NaN and ±∞ included), or one from which the step computes a non-finite estimate,
        /// is a fault: the state stays as it was and `step` returns the last valid estimate
        /// (zero before the first), as every controller `step` does.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct TorqueEstimator {
            previous_velocities: [#float_type; DOF],
            previous_currents: [#float_type; DOF],
            filter_state: [#float_type; DOF],
            started: bool,
            last_estimate: TorqueEstimate,
        }

        impl Default for TorqueEstimator {
            fn default() -> Self {
                Self::new()
            }
        }

        impl TorqueEstimator {
            /// All states zero, not started.
            pub const fn new() -> Self {
                TorqueEstimator {
                    previous_velocities: [#zero; DOF],
                    previous_currents: [#zero; DOF],
                    filter_state: [#zero; DOF],
                    started: false,
                    last_estimate: TorqueEstimate {
                        external_torque: [#zero; DOF],
                        acceleration: [#zero; DOF],
                    },
                }
            }

            /// Zeroes every state; the next `step` starts from its sample again.
            pub fn reset(&mut self) {
                *self = Self::new();
            }

            /// The estimate at sample `k` from the joint positions (rad, m), velocities (rad/s,
            /// m/s) and motor currents (A, each the current held over the period before the
            /// sample); then advances to `k + 1`. The first call after `new` or `reset` starts
            /// from this sample (see the type's docs). A faulty sample (see the type's docs)
            /// changes nothing and returns the last valid estimate.
            pub fn step(
                &mut self,
                positions: &[#float_type; DOF],
                velocities: &[#float_type; DOF],
                currents: &[#float_type; DOF],
            ) -> TorqueEstimate {
                if joint_samples_in_range(positions, velocities, currents) {
                    let saved = *self;
                    let estimate = self.advance(positions, velocities, currents);
                    if all_finite(&estimate.external_torque) && all_finite(&estimate.acceleration) {
                        self.last_estimate = estimate;
                        return estimate;
                    }
                    *self = saved;
                }
                self.last_estimate
            }

            /// The step proper, unchecked (the controllers check their measurement first).
            fn advance(
                &mut self,
                positions: &[#float_type; DOF],
                velocities: &[#float_type; DOF],
                currents: &[#float_type; DOF],
            ) -> TorqueEstimate {
                let starting = !self.started;
                if starting {
                    self.previous_velocities = *velocities;
                    self.previous_currents = *currents;
                }
                let acceleration = [#(#accelerations),*];
                // τ̂_int + M_ii q̈̃ is the inverse dynamics at q̈̃.
                let model = inverse_dynamics(positions, velocities, &acceleration);
                let friction = friction_torque(velocities);
                let model_input = [#(#model_inputs),*];
                if starting {
                    #filter_start
                    self.started = true;
                }
                #filter_step
                self.previous_velocities = *velocities;
                self.previous_currents = *currents;
                TorqueEstimate { external_torque: #external_torques, acceleration }
            }
        }
    })
}
