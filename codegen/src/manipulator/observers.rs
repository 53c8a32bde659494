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
//! Each one-state block `ẋ = −g x + bᵀu`, `y = c x + dᵀu` is discretised as the runtime does:
//! ZOH `Φ = e^{−g Ts}`, `Γ = (1 − Φ)/g · b`, `c' = c`, `d' = d`; Tustin
//! `W = 1/(1 + g Ts/2)`, `Φ = W (1 − g Ts/2)`, `Γ = W Ts b`, `c' = c W`,
//! `d' = d + c W Ts/2 · b`. Step order: output `y[k] = c' x[k] + d'ᵀ u[k]`, then
//! `x[k+1] = Φ x[k] + Γᵀ u[k]`.

use plantc_dsl::ir::{Discretization, JointObserver, Manipulator};
use proc_macro2::{Literal, TokenStream};
use quote::quote;

use crate::Float;
use crate::emit::{LinearCombination, OperationCount, float_type};

/// A discretised one-state block: `y = output x + Σ feedthrough·u`, `x⁺ = transition x + Σ input·u`.
#[derive(Debug, Clone, PartialEq)]
struct FirstOrderBlock {
    transition: f64,
    input: Vec<f64>,
    output: f64,
    feedthrough: Vec<f64>,
}

impl FirstOrderBlock {
    fn new(
        bandwidth: f64,
        input: &[f64],
        output: f64,
        feedthrough: &[f64],
        sample_time: f64,
        method: Discretization,
    ) -> Self {
        match method {
            Discretization::Zoh => {
                let transition = (-bandwidth * sample_time).exp();
                let scale = (1.0 - transition) / bandwidth;
                FirstOrderBlock {
                    transition,
                    input: input.iter().map(|gain| gain * scale).collect(),
                    output,
                    feedthrough: feedthrough.to_vec(),
                }
            }
            Discretization::Tustin => {
                let w = 1.0 / (1.0 + 0.5 * bandwidth * sample_time);
                FirstOrderBlock {
                    transition: w * (1.0 - 0.5 * bandwidth * sample_time),
                    input: input.iter().map(|gain| w * sample_time * gain).collect(),
                    output: output * w,
                    feedthrough: feedthrough
                        .iter()
                        .zip(input)
                        .map(|(direct, gain)| direct + output * w * 0.5 * sample_time * gain)
                        .collect(),
                }
            }
        }
    }

    /// `(y, x⁺)` expressions for the state `state` and inputs `inputs`.
    fn emit(
        &self,
        state: TokenStream,
        inputs: &[TokenStream],
        float: Float,
    ) -> (TokenStream, TokenStream) {
        let mut count = OperationCount::default();
        let mut output = LinearCombination::new().term(self.output, state.clone());
        let mut next = LinearCombination::new().term(self.transition, state);
        for ((input, direct), gain) in inputs.iter().zip(&self.feedthrough).zip(&self.input) {
            output.push(*direct, input.clone());
            next.push(*gain, input.clone());
        }
        (output.emit(float, &mut count), next.emit(float, &mut count))
    }
}

/// `u = [v, q̇]`: `b = [g, g² J_n]`, `c = 1`, `d = [0, −g J_n]`.
fn observer_filter(
    bandwidth: f64,
    nominal_inertia: f64,
    sample_time: f64,
    method: Discretization,
) -> FirstOrderBlock {
    let velocity_gain = bandwidth * nominal_inertia;
    FirstOrderBlock::new(
        bandwidth,
        &[bandwidth, bandwidth * velocity_gain],
        1.0,
        &[0.0, -velocity_gain],
        sample_time,
        method,
    )
}

/// `s g/(s + g)`: `b = [g]`, `c = −g`, `d = [g]`.
fn pseudo_derivative(bandwidth: f64, sample_time: f64, method: Discretization) -> FirstOrderBlock {
    FirstOrderBlock::new(
        bandwidth,
        &[bandwidth],
        -bandwidth,
        &[bandwidth],
        sample_time,
        method,
    )
}

fn element(index: usize) -> Literal {
    Literal::usize_unsuffixed(index)
}

/// The observer types the model requests (nothing when it requests none).
pub fn emit_observers(
    arm: &Manipulator,
    sample_time: f64,
    method: Discretization,
    float: Float,
) -> TokenStream {
    let mut items = TokenStream::new();
    if let Some(observer) = &arm.observers.disturbance {
        items.extend(disturbance_observer(
            arm,
            observer,
            sample_time,
            method,
            float,
        ));
    }
    if let Some(observer) = &arm.observers.reaction_torque {
        items.extend(torque_estimator(arm, observer, sample_time, method, float));
    }
    items
}

fn disturbance_observer(
    arm: &Manipulator,
    observer: &JointObserver,
    sample_time: f64,
    method: Discretization,
    float: Float,
) -> TokenStream {
    let float_type = float_type(float);
    let mut estimates = Vec::new();
    let mut next_states = Vec::new();
    for (index, joint) in arm.joints.iter().enumerate() {
        let i = element(index);
        let bandwidth = observer.bandwidth.get(index).copied().unwrap_or(1.0);
        let filter = observer_filter(bandwidth, joint.motor.nominal_inertia, sample_time, method);
        let torque = super::acceleration::scaled(
            joint.motor.nominal_torque_constant,
            quote!(currents[#i]),
            float,
        );
        let inputs = [torque, quote!(velocities[#i])];
        let (estimate, next) = filter.emit(quote!(state[#i]), &inputs, float);
        estimates.push(estimate);
        next_states.push(next);
    }
    let zero = crate::emit::float_literal(0.0, float);
    quote! {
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
                let state = self.state;
                let estimate = [#(#estimates),*];
                self.state = [#(#next_states),*];
                estimate
            }
        }
    }
}

fn torque_estimator(
    arm: &Manipulator,
    observer: &JointObserver,
    sample_time: f64,
    method: Discretization,
    float: Float,
) -> TokenStream {
    let float_type = float_type(float);
    let mut accelerations = Vec::new();
    let mut next_differentiator = Vec::new();
    let mut estimates = Vec::new();
    let mut next_filter = Vec::new();
    for (index, joint) in arm.joints.iter().enumerate() {
        let i = element(index);
        let bandwidth = observer.bandwidth.get(index).copied().unwrap_or(1.0);
        let differentiator = pseudo_derivative(bandwidth, sample_time, method);
        let (acceleration, next) = differentiator.emit(
            quote!(differentiator_state[#i]),
            &[quote!(velocities[#i])],
            float,
        );
        accelerations.push(acceleration);
        next_differentiator.push(next);
        let filter = observer_filter(bandwidth, joint.motor.nominal_inertia, sample_time, method);
        let (estimate, next) = filter.emit(
            quote!(filter_state[#i]),
            &[quote!(model_input[#i]), quote!(velocities[#i])],
            float,
        );
        estimates.push(estimate);
        next_filter.push(next);
    }
    let model_inputs = arm.joints.iter().enumerate().map(|(index, joint)| {
        let i = element(index);
        let torque = super::acceleration::scaled(
            joint.motor.nominal_torque_constant,
            quote!(currents[#i]),
            float,
        );
        let nominal_inertia = crate::emit::float_literal(joint.motor.nominal_inertia, float);
        quote!(#torque - (model[#i] - #nominal_inertia * acceleration[#i]) - friction[#i])
    });
    let zero = crate::emit::float_literal(0.0, float);
    quote! {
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
                let differentiator_state = self.differentiator_state;
                let acceleration = [#(#accelerations),*];
                self.differentiator_state = [#(#next_differentiator),*];
                // τ̂_int + M_ii q̈̂ is the inverse dynamics at q̈̂.
                let model = inverse_dynamics(positions, velocities, &acceleration);
                let friction = friction_torque(velocities);
                let model_input = [#(#model_inputs),*];
                let filter_state = self.filter_state;
                let external_torque = [#(#estimates),*];
                self.filter_state = [#(#next_filter),*];
                TorqueEstimate { external_torque, acceleration }
            }
        }
    }
}
