//! Emission of the joint-space acceleration controller with disturbance compensation.
//!
//! In: the arm with its `controller acceleration` gains and its disturbance observer (and, if
//! requested, its torque estimator, which runs alongside). Out: `JointReference`, `JointControlOutput` and `AccelerationController` with `const fn new()`,
//! `reset()` and one `step(&mut self, measurement, reference) -> output` per control period,
//! implementing the runtime's reference definition
//! (`plantc_runtime::manipulator::control::JointAccelerationController`), per joint:
//!
//! ```text
//! τ̂_dis = DisturbanceObserver(K_tn I, q̇)
//! q̈_ref = q̈_cmd + K_v (q̇_cmd − q̇) + K_p (q_cmd − q)
//! I_ref = clamp((J_n q̈_ref + τ̂_dis)/K_tn, −I_max, I_max)
//! ```
//!
//! With `τ̂_dis ≈ K_tn I − J_n q̈` each joint then behaves as its nominal inertia following
//! `q̈_ref`. A joint without a current limit (`I_max = ∞`) is not clamped.
//!
//! A measurement outside the bounds of [`super::control::faults`], or a step that computes a
//! non-finite current before the clamp or estimate, is a fault: the state stays as it was and
//! the last valid output is returned with `fault` set.

use plantc_dsl::ir::{Joint, Manipulator};
use proc_macro2::{Literal, TokenStream};
use quote::quote;

use crate::Float;
use crate::emit::{float_literal, float_type};

/// The controller items, or nothing when the model lacks the acceleration controller or the
/// disturbance observer it needs.
pub fn emit_acceleration_controller(arm: &Manipulator, float: Float) -> TokenStream {
    let (Some(gains), Some(_)) = (&arm.acceleration, &arm.observers.disturbance) else {
        return TokenStream::new();
    };
    let float_type = float_type(float);
    let zero = float_literal(0.0, float);
    let unsaturated = arm.joints.iter().enumerate().map(|(index, joint)| {
        let i = Literal::usize_unsuffixed(index);
        let kp = float_literal(gains.kp.get(index).copied().unwrap_or(0.0), float);
        let kv = float_literal(gains.kv.get(index).copied().unwrap_or(0.0), float);
        let nominal_inertia = float_literal(joint.motor_or_placeholder().nominal_inertia, float);
        let numerator = quote! {
            #nominal_inertia
                * (reference.acceleration[#i]
                    + #kv * (reference.velocity[#i] - measurement.velocities[#i])
                    + #kp * (reference.position[#i] - measurement.positions[#i]))
                + disturbance[#i]
        };
        unsaturated_current(joint, numerator, float)
    });
    let saturated = saturated_currents(arm, float);
    let has_estimator = arm.observers.reaction_torque.is_some();
    let (estimator_field, estimator_new, estimator_step, estimate_field, estimate_value) =
        if has_estimator {
            (
                quote!(torque_estimator: TorqueEstimator,),
                quote!(torque_estimator: TorqueEstimator::new(),),
                quote! {
                    let torque_estimate = self.torque_estimator.advance(
                        &measurement.positions,
                        &measurement.velocities,
                        &measurement.currents,
                    );
                },
                quote! {
                    /// The torque estimator's output at this sample.
                    pub torque_estimate: TorqueEstimate,
                },
                quote!(torque_estimate,),
            )
        } else {
            Default::default()
        };
    let (estimate_rest, estimate_finite) = if has_estimator {
        (
            quote! {
                torque_estimate: TorqueEstimate {
                    external_torque: [#zero; DOF],
                    acceleration: [#zero; DOF],
                },
            },
            quote! {
                && all_finite(&torque_estimate.external_torque)
                && all_finite(&torque_estimate.acceleration)
            },
        )
    } else {
        Default::default()
    };
    let step = super::control::faults::hold_on_fault(
        &quote!(JointMeasurement),
        &quote!(JointReference),
        &quote!(JointControlOutput),
    );
    quote! {
        /// Joint-space reference of one sample.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct JointReference {
            /// `q_cmd`, rad (m).
            pub position: [#float_type; DOF],
            /// `q̇_cmd`, rad/s (m/s).
            pub velocity: [#float_type; DOF],
            /// `q̈_cmd`, rad/s² (m/s²).
            pub acceleration: [#float_type; DOF],
        }

        /// What the acceleration controller computed at one sample.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct JointControlOutput {
            /// Motor current references, A, saturated at each motor's current limit.
            pub current_reference: [#float_type; DOF],
            /// Disturbance estimate `τ̂_dis`, N·m (N).
            pub disturbance: [#float_type; DOF],
            #estimate_field
            /// True when this sample was rejected: a measurement outside `POSITION_BOUND`,
            /// `VELOCITY_BOUND` or `MEASURED_CURRENT_BOUNDS` (NaN and ±∞ included), or a
            /// non-finite value computed from it or from the reference. The output is then
            /// the last valid one (all zero before the first), the state did not advance, and
            /// the next valid sample continues as if this one had never come.
            pub fault: bool,
        }

        impl JointControlOutput {
            /// The output held before the first valid sample: zero currents and estimates.
            const AT_REST: Self = Self {
                current_reference: [#zero; DOF],
                disturbance: [#zero; DOF],
                #estimate_rest
                fault: false,
            };
        }

        /// Joint-space acceleration controller with disturbance compensation:
        /// `I_ref = clamp((J_n (q̈_cmd + K_v (q̇_cmd − q̇) + K_p (q_cmd − q)) + τ̂_dis)/K_tn, ±I_max)`.
        /// The first valid sample after `new` or `reset` starts every observer from that
        /// sample (`τ̂_dis = K_tn I`), so on the reference the current flowing is commanded on.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct AccelerationController {
            disturbance_observer: DisturbanceObserver,
            #estimator_field
            last_output: JointControlOutput,
        }

        impl Default for AccelerationController {
            fn default() -> Self {
                Self::new()
            }
        }

        impl AccelerationController {
            /// Every observer state zero, not started.
            pub const fn new() -> Self {
                AccelerationController {
                    disturbance_observer: DisturbanceObserver::new(),
                    #estimator_new
                    last_output: JointControlOutput::AT_REST,
                }
            }

            /// Zeroes every observer state; the next valid sample starts them again.
            pub fn reset(&mut self) {
                *self = Self::new();
            }

            #step

            /// The step proper; `None` when it computed a non-finite value, and the caller
            /// then restores the state it saved before.
            fn advance(&mut self, measurement: &JointMeasurement, reference: &JointReference) -> Option<JointControlOutput> {
                let disturbance = self.disturbance_observer.advance(&measurement.currents, &measurement.velocities);
                #estimator_step
                let unsaturated: [#float_type; DOF] = [#(#unsaturated),*];
                let finite = all_finite(&unsaturated) && all_finite(&disturbance) #estimate_finite;
                if !finite {
                    return None;
                }
                self.last_output = JointControlOutput {
                    current_reference: #saturated,
                    disturbance,
                    #estimate_value
                    fault: false,
                };
                Some(self.last_output)
            }
        }
    }
}

/// `JointMeasurement`, what the acceleration controller measures at one sample.
pub fn emit_joint_measurement(float: Float) -> TokenStream {
    let float_type = float_type(float);
    quote! {
        /// Measured joint quantities at one sample.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct JointMeasurement {
            /// Joint positions, rad (m).
            pub positions: [#float_type; DOF],
            /// Joint velocities, rad/s (m/s).
            pub velocities: [#float_type; DOF],
            /// Motor currents, A.
            pub currents: [#float_type; DOF],
        }
    }
}

/// `torque / K_tn` of `joint` for the joint torque `torque` (a sum without outer parentheses).
pub fn unsaturated_current(joint: &Joint, torque: TokenStream, float: Float) -> TokenStream {
    divided(
        torque,
        joint.motor_or_placeholder().nominal_torque_constant,
        float,
    )
}

/// The array `[clamp(unsaturated[i], ±I_max,i), …]` of current references from the local
/// `unsaturated`, without the clamp for a motor that has no current limit.
pub fn saturated_currents(arm: &Manipulator, float: Float) -> TokenStream {
    let currents = arm.joints.iter().enumerate().map(|(index, joint)| {
        let i = Literal::usize_unsuffixed(index);
        let limit = joint.motor_or_placeholder().current_limit;
        if limit.is_finite() {
            let limit = float_literal(limit, float);
            quote!(unsaturated[#i].clamp(-#limit, #limit))
        } else {
            quote!(unsaturated[#i])
        }
    });
    quote!([#(#currents),*])
}

/// `(numerator) / divisor`, or just `numerator` for a divisor of exactly 1. `numerator` is a
/// sum without outer parentheses; the caller parenthesises the result where it needs to.
pub fn divided(numerator: TokenStream, divisor: f64, float: Float) -> TokenStream {
    if divisor == 1.0 {
        numerator
    } else {
        let divisor = float_literal(divisor, float);
        quote!((#numerator) / #divisor)
    }
}

/// `factor · value`, or just `value` for a factor of exactly 1; `value` must be an operand (an
/// atom or parenthesised), and the product binds like one in a sum.
pub fn scaled(factor: f64, value: TokenStream, float: Float) -> TokenStream {
    if factor == 1.0 {
        value
    } else {
        let factor = float_literal(factor, float);
        quote!(#factor * #value)
    }
}
