//! Emission of the chain's sensorless controller and the types around it.
//!
//! In: the [`ChainDesign`]. Out: `Measurement`, `ControlOutput` and `Controller`, whose `step`
//! follows ARCHITECTURE.md "Chain controller step" and "Sensorless PID":
//!
//! ```text
//! d̂ = DOB(i, ω)            τ̂ = RTOB(i, ω)
//! θ̂ = position observers(θ_m, ω, τ̂), the PID uses the chosen one's target mass
//! first step after new/reset: z ← θ̂            (bumpless start)
//! e = r − θ̂                ė = C_f z + D_f θ̂    (ZOH: −g_d(θ̂ − z)), then z ← Φ_f z + Γ_f θ̂
//! u = k_p e + k_i I + k_d ė + d̂/k_to
//! i_ref = clamp(u, −i_max, i_max)
//! I ← I + Ts e  unless (u was clipped and e·u > 0)   (conditional-integration anti-windup)
//! ```
//!
//! "Clipped" is tested as `u ∉ [−i_max, i_max]`, which is `i_ref ≠ u` without comparing
//! floats for equality. Without a current limit there is no clamp and the integrator always
//! runs; without a disturbance observer the compensation term and `disturbance` are zero.
//!
//! Faults (ARCHITECTURE.md "Controllers under faults", bounds in [`crate::faults`]): a
//! measurement outside `MEASURED_CURRENT_BOUND`, `MOTOR_VELOCITY_BOUND` or
//! `MOTOR_POSITION_BOUND` (NaN and ±∞ included), or a step that computes a non-finite `u`,
//! estimate, filter state or integral, leaves the controller exactly as it was (it is saved
//! before the step and restored) and returns the
//! last valid output with `fault` set; the next valid sample continues as if the faulty one
//! had never come.

use plantc_dsl::ir::PositionEstimator;
use proc_macro2::{Literal, TokenStream};
use quote::quote;

use super::design::{ChainDesign, PidDesign};
use crate::emit::{
    LinearCombination, OperationCount, doc_attributes, float_literal, float_type, human_number,
    ident,
};
use crate::{Float, faults};

/// `Measurement` (always emitted for chains).
pub fn emit_measurement(float: Float) -> TokenStream {
    let scalar = float_type(float);
    quote! {
        /// What the drive measures at each sample: nothing on the chain side.
        #[derive(Debug, Clone, Copy, PartialEq, Default)]
        pub struct Measurement {
            /// Motor current in A.
            pub current: #scalar,
            /// Rotor position in rad.
            pub motor_position: #scalar,
            /// Rotor velocity in rad/s.
            pub motor_velocity: #scalar,
        }
    }
}

/// `ControlOutput` and `Controller`, with the cost of one `Controller::step` excluding the
/// observers it calls (the caller adds theirs).
pub fn emit_controller(
    design: &ChainDesign,
    pid: &PidDesign,
    float: Float,
) -> (TokenStream, OperationCount) {
    let scalar = float_type(float);
    let mut count = OperationCount::default();
    let zero = float_literal(0.0, float);

    let mut fields = TokenStream::new();
    let mut initial = TokenStream::new();
    let mut observer_steps = TokenStream::new();
    let mut output_fields = TokenStream::new();
    let mut output_values = TokenStream::new();
    let mut finite_checks = TokenStream::new();
    let n_masses = design.mass_names.len();
    let mut rest_values = TokenStream::new();

    if design.disturbance.is_some() {
        fields.extend(quote!(disturbance_observer: DisturbanceObserver,));
        initial.extend(quote!(disturbance_observer: DisturbanceObserver::new(),));
        observer_steps.extend(quote! {
            let disturbance = self.disturbance_observer.advance(measurement.current, measurement.motor_velocity);
        });
    } else {
        observer_steps.extend(quote!(let disturbance = #zero;));
    }
    if design.reaction_torque.is_some() {
        fields.extend(quote!(reaction_torque_observer: ReactionTorqueObserver,));
        initial.extend(quote!(reaction_torque_observer: ReactionTorqueObserver::new(),));
        observer_steps.extend(quote! {
            let reaction_torque = self.reaction_torque_observer.advance(measurement.current, measurement.motor_velocity);
        });
    }
    if design.position.is_some() {
        fields.extend(quote!(position_observer: PositionObserver,));
        initial.extend(quote!(position_observer: PositionObserver::new(),));
        observer_steps.extend(quote! {
            let recursive_positions = self.position_observer.advance(measurement.motor_position, measurement.motor_velocity, reaction_torque);
        });
        output_fields.extend(quote! {
            /// Every mass position in rad from the recursive position observer.
            pub recursive_positions: [#scalar; N_MASSES],
        });
        output_values.extend(quote!(recursive_positions,));
        finite_checks.extend(all_finite(quote!(recursive_positions), n_masses));
        rest_values.extend(quote!(recursive_positions: [#zero; N_MASSES],));
    }
    if design.model.is_some() {
        fields.extend(quote!(model_observer: ModelObserver,));
        initial.extend(quote!(model_observer: ModelObserver::new(),));
        observer_steps.extend(quote! {
            let model_positions = self.model_observer.advance(measurement.motor_position, measurement.motor_velocity, reaction_torque);
        });
        output_fields.extend(quote! {
            /// Every mass position in rad from the model observer.
            pub model_positions: [#scalar; N_MASSES],
        });
        output_values.extend(quote!(model_positions,));
        finite_checks.extend(all_finite(quote!(model_positions), n_masses));
        rest_values.extend(quote!(model_positions: [#zero; N_MASSES],));
    }
    let chosen = match pid.estimator {
        PositionEstimator::Recursive => quote!(recursive_positions),
        PositionEstimator::Model => quote!(model_positions),
    };
    let target = Literal::usize_unsuffixed(pid.target);

    let filter = &pid.derivative_filter;
    // With a zero gain the derivative or the integral does not enter the command, so its local
    // is not emitted (the filter and the integrator still run, so `reset` and the bumpless start
    // mean the same thing for every model).
    let error_rate = if pid.kd != 0.0 {
        let value = LinearCombination::new()
            .term(filter.c[(0, 0)], quote!(filter_state))
            .term(filter.d[(0, 0)], quote!(estimate))
            .emit(float, &mut count);
        quote!(let error_rate = #value;)
    } else {
        TokenStream::new()
    };
    let integral = if pid.ki != 0.0 {
        quote!(let integral = self.integral;)
    } else {
        TokenStream::new()
    };
    let next_filter_state = LinearCombination::new()
        .term(filter.phi[(0, 0)], quote!(filter_state))
        .term(filter.gamma[(0, 0)], quote!(estimate))
        .emit(float, &mut count);
    count.additions += 1; // e = r − θ̂
    let mut command = LinearCombination::new()
        .term(pid.kp, quote!(error))
        .term(pid.ki, quote!(integral))
        .term(pid.kd, quote!(error_rate));
    if let Some(gain) = pid.compensation_gain {
        command.push(gain, quote!(disturbance));
    }
    let command = command.emit(float, &mut count);

    let sample_time = float_literal(design.sample_time, float);
    let position_arrays =
        usize::from(design.position.is_some()) + usize::from(design.model.is_some());
    // The range test (two comparisons per slot) and one finiteness test per computed value.
    count.comparisons += 6 + 5 + position_arrays * design.mass_names.len();
    let saturation = if pid.current_limit.is_finite() {
        let limit = float_literal(pid.current_limit, float);
        let negative_limit = float_literal(-pid.current_limit, float);
        count.comparisons += 5;
        count.multiplications += 1;
        count.additions += 1;
        quote! {
            let current_ref = unsaturated.clamp(#negative_limit, #limit);
            let saturated = !(#negative_limit..=#limit).contains(&unsaturated);
            if !(saturated && error * unsaturated > #zero) {
                self.integral += #sample_time * error;
            }
        }
    } else {
        count.multiplications += 1;
        count.additions += 1;
        quote! {
            let current_ref = unsaturated;
            let saturated = false;
            self.integral += #sample_time * error;
        }
    };

    let target_name = &design.mass_names[pid.target];
    let doc = format!(
        " Sensorless PID control of mass `{target_name}` (Khalil, Kunt & Šabanović (2010), eqs. 25–26; plantc docs/THEORY.md §6) with disturbance compensation, current \
         saturation at ±{} A, conditional-integration anti-windup, a derivative of the estimate filtered at {} rad/s \
         and a bumpless start: k_p = {} A/rad, k_i = {} A/(rad·s), k_d = {} A·s/rad. Call [`Controller::step`] once \
         per sample time.",
        human_number(pid.current_limit),
        human_number(pid.derivative_bandwidth),
        human_number(pid.kp),
        human_number(pid.ki),
        human_number(pid.kd)
    );
    let doc = doc_attributes(doc.trim());
    let target_doc = doc_attributes(&format!(
        "Index of the controlled mass (`{target_name}`) in the position arrays."
    ));
    let target_index = Literal::usize_unsuffixed(pid.target);
    let name = ident::fixed("Controller");
    let tokens = quote! {
        #target_doc
        pub const TARGET_MASS: usize = #target_index;

        /// What [`Controller::step`] computes in one control period.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct ControlOutput {
            /// Current command in A, after saturation.
            pub current_ref: #scalar,
            /// True when the command was clipped at the current limit.
            pub saturated: bool,
            /// Estimated disturbance torque on the rotor in N·m (zero without a disturbance observer).
            pub disturbance: #scalar,
            /// Estimated reaction torque of the chain on the rotor in N·m.
            pub reaction_torque: #scalar,
            /// Every mass position in rad from the observer the PID uses, from the rotor outwards.
            pub positions: [#scalar; N_MASSES],
            #output_fields
            /// True when this sample was rejected: a measurement outside the bounds above (NaN
            /// and ±∞ included), or a non-finite value computed from it or from the reference.
            /// The output is then the last valid one (all zero before the first), the
            /// controller's state did not advance, and the next valid sample continues as if
            /// this one had never come.
            pub fault: bool,
        }

        impl ControlOutput {
            /// The output held before the first valid sample: zero current, every estimate zero.
            const AT_REST: Self = Self {
                current_ref: #zero,
                saturated: false,
                disturbance: #zero,
                reaction_torque: #zero,
                positions: [#zero; N_MASSES],
                #rest_values
                fault: false,
            };
        }

        #doc
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct #name {
            #fields
            filter_state: #scalar,
            integral: #scalar,
            started: bool,
            last_output: ControlOutput,
        }

        impl #name {
            /// Creates the controller with every observer at rest and the integrator empty.
            pub const fn new() -> Self {
                Self {
                    #initial
                    filter_state: #zero,
                    integral: #zero,
                    started: false,
                    last_output: ControlOutput::AT_REST,
                }
            }

            /// Returns to the state after [`Self::new`]; the next step starts bumplessly.
            pub fn reset(&mut self) {
                *self = Self::new();
            }

            /// One control period: takes this sample's measurement and the position reference
            /// of the controlled mass in rad, and returns the current command and the estimates.
            ///
            /// A faulty sample (see [`ControlOutput::fault`]) changes nothing and returns the
            /// last valid output, its command already inside the current limit, with `fault`
            /// set; no reset is needed afterwards.
            #[inline]
            pub fn step(&mut self, measurement: &Measurement, reference: #scalar) -> ControlOutput {
                if Self::in_range(measurement) {
                    let saved = *self;
                    if let Some(output) = self.advance(measurement, reference) {
                        return output;
                    }
                    *self = saved;
                }
                ControlOutput { fault: true, ..self.last_output }
            }

            /// True when every slot of `measurement` lies inside its bound (false for NaN).
            fn in_range(measurement: &Measurement) -> bool {
                (-MEASURED_CURRENT_BOUND..=MEASURED_CURRENT_BOUND).contains(&measurement.current)
                    && (-MOTOR_VELOCITY_BOUND..=MOTOR_VELOCITY_BOUND).contains(&measurement.motor_velocity)
                    && (-MOTOR_POSITION_BOUND..=MOTOR_POSITION_BOUND).contains(&measurement.motor_position)
            }

            /// The step proper; `None` when it computed a non-finite value, and the caller
            /// then restores the state it saved before.
            #[inline]
            fn advance(&mut self, measurement: &Measurement, reference: #scalar) -> Option<ControlOutput> {
                #observer_steps
                let positions = #chosen;
                let estimate = positions[#target];
                if !self.started {
                    self.filter_state = estimate;
                    self.started = true;
                }
                let error = reference - estimate;
                let filter_state = self.filter_state;
                #error_rate
                self.filter_state = #next_filter_state;
                #integral
                let unsaturated = #command;
                #saturation
                let finite = unsaturated.is_finite()
                    && disturbance.is_finite()
                    && reaction_torque.is_finite()
                    && self.filter_state.is_finite()
                    && self.integral.is_finite()
                    #finite_checks;
                if !finite {
                    return None;
                }
                self.last_output = ControlOutput {
                    current_ref,
                    saturated,
                    disturbance,
                    reaction_torque,
                    positions,
                    #output_values
                    fault: false,
                };
                Some(self.last_output)
            }
        }

        impl ::core::default::Default for #name {
            fn default() -> Self {
                Self::new()
            }
        }
    };
    (tokens, count)
}

/// The measurement bounds (values from [`crate::faults`]) every chain observer's `step` and
/// the controller's `step` check, emitted once per crate.
pub fn emit_measurement_bounds(design: &ChainDesign, float: Float) -> TokenStream {
    let scalar = float_type(float);
    let current_bound =
        faults::bound_literal(faults::measured_current_bound(design.current_limit), float);
    let velocity_bound = faults::bound_literal(faults::velocity_bound(design.sample_time), float);
    let position_bound = faults::bound_literal(faults::POSITION_BOUND, float);
    quote! {
        /// Largest accepted `|current|` of a measurement, A: twice the current limit (`MAX`,
        /// that is finiteness only, without a limit). Beyond it the sample is a fault.
        pub const MEASURED_CURRENT_BOUND: #scalar = #current_bound;
        /// Largest accepted `|motor_velocity|`, rad/s: `π/SAMPLE_TIME`, half a turn per
        /// sample, beyond which the sampled position aliases. Beyond it the sample is a fault.
        pub const MOTOR_VELOCITY_BOUND: #scalar = #velocity_bound;
        /// Largest accepted `|motor_position|`, rad (10⁶ rad, 159 155 turns). Beyond it the
        /// sample is a fault.
        pub const MOTOR_POSITION_BOUND: #scalar = #position_bound;
    }
}

/// `&& array[0].is_finite() && …` for every entry of an array of `length`, straight-line.
fn all_finite(array: TokenStream, length: usize) -> TokenStream {
    (0..length)
        .map(|index| {
            let index = Literal::usize_unsuffixed(index);
            quote!(&& #array[#index].is_finite())
        })
        .collect()
}
