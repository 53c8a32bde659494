//! The measurement bounds and checks both manipulator controllers share (values from
//! [`crate::faults`]).
//!
//! Out: `MEASURED_CURRENT_BOUNDS`, `VELOCITY_BOUND`, `POSITION_BOUND` and the private
//! range tests (`velocities_in_range`, `currents_in_range`, and, where a torque estimator or a
//! controller uses it, `joint_samples_in_range`) and `all_finite`, emitted once per crate when
//! the arm has an observer or a controller. A controller's `step` calls
//! `joint_samples_in_range` before touching its state, saves the state, runs the step proper
//! and restores the saved state unless every computed value passed `all_finite` (see
//! [`hold_on_fault`]); each observer's own `step` does the same on its inputs and returns its
//! last valid estimate on a fault. The controllers run their observers' unchecked step
//! proper, since they have checked the sample already.

use plantc_dsl::ir::Manipulator;
use proc_macro2::TokenStream;
use quote::quote;

use crate::faults;
use crate::{Float, emit::float_type};

/// The shared bounds and checks for `arm` at the control period `sample_time`; the
/// three-slot test only when `whole_samples` (something checks a position).
pub fn emit_fault_support(
    arm: &Manipulator,
    sample_time: f64,
    whole_samples: bool,
    float: Float,
) -> TokenStream {
    let f = float_type(float);
    let current_bounds = arm.joints.iter().map(|joint| {
        faults::bound_literal(
            faults::measured_current_bound(joint.motor_or_placeholder().current_limit),
            float,
        )
    });
    let velocity_bound = faults::bound_literal(faults::velocity_bound(sample_time), float);
    let position_bound = faults::bound_literal(faults::POSITION_BOUND, float);
    let whole_sample_test = if whole_samples {
        quote! {
            /// True when every joint's position, velocity and current lies inside its bound
            /// (false for NaN).
            fn joint_samples_in_range(positions: &[#f; DOF], velocities: &[#f; DOF], currents: &[#f; DOF]) -> bool {
                positions.iter().all(|position| (-POSITION_BOUND..=POSITION_BOUND).contains(position))
                    && velocities_in_range(velocities)
                    && currents_in_range(currents)
            }
        }
    } else {
        TokenStream::new()
    };
    quote! {
        /// Largest accepted `|currents[i]|` of a measurement, A: twice joint `i`'s current
        /// limit (`MAX`, that is finiteness only, without a limit). Beyond it the sample is a
        /// fault.
        pub const MEASURED_CURRENT_BOUNDS: [#f; DOF] = [#(#current_bounds),*];
        /// Largest accepted `|velocities[i]|`, rad/s (m/s): `π/SAMPLE_TIME`, half a turn per
        /// sample, beyond which the sampled position aliases. Beyond it the sample is a fault.
        pub const VELOCITY_BOUND: #f = #velocity_bound;
        /// Largest accepted `|positions[i]|`, rad (m): 10⁶. Beyond it the sample is a fault.
        pub const POSITION_BOUND: #f = #position_bound;

        /// True when every joint's velocity lies inside `VELOCITY_BOUND` (false for NaN).
        fn velocities_in_range(velocities: &[#f; DOF]) -> bool {
            velocities.iter().all(|velocity| (-VELOCITY_BOUND..=VELOCITY_BOUND).contains(velocity))
        }

        /// True when every joint's measured current lies inside its bound (false for NaN).
        fn currents_in_range(currents: &[#f; DOF]) -> bool {
            currents
                .iter()
                .zip(&MEASURED_CURRENT_BOUNDS)
                .all(|(current, bound)| (-*bound..=*bound).contains(current))
        }

        #whole_sample_test

        /// True when every entry of `values` is finite.
        fn all_finite<const N: usize>(values: &[#f; N]) -> bool {
            values.iter().all(|value| value.is_finite())
        }
    }
}

/// The public `step` of a controller whose step proper is `advance` (returning `None` on a
/// non-finite value) and whose last valid output is `last_output`: a faulty sample leaves the
/// state as it was and returns the last valid output with `fault` set.
pub fn hold_on_fault(
    measurement_type: &TokenStream,
    reference_type: &TokenStream,
    output_type: &TokenStream,
) -> TokenStream {
    quote! {
        /// One control period: the current references for sample `k` from the measurement of
        /// sample `k`; then every observer advances to `k + 1`.
        ///
        /// A faulty sample (see the output's `fault`) changes nothing and returns the last
        /// valid output, its currents already inside the limits, with `fault` set; the next
        /// valid sample continues as if it had never come, without a reset.
        pub fn step(&mut self, measurement: &#measurement_type, reference: &#reference_type) -> #output_type {
            if joint_samples_in_range(&measurement.positions, &measurement.velocities, &measurement.currents) {
                let saved = *self;
                if let Some(output) = self.advance(measurement, reference) {
                    return output;
                }
                *self = saved;
            }
            #output_type { fault: true, ..self.last_output }
        }
    }
}
