//! Emission of the chain's observers as `no_std` structs with `new`, `reset` and `step`.
//!
//! In: the [`ChainDesign`] blocks. Out: one struct per observer and the cost of its `step`.
//! Every struct holds its state in an array of compile-time length, starts at zero, and its
//! `step` follows the step order of ARCHITECTURE.md (output from the current state, then
//! advance). Coefficients are literals folded at compile time; exact zeros are skipped.
//!
//! Realisation. Each observer is emitted in one of two forms, chosen by the operation count of
//! the emitted code (the modal form must save [`MODAL_MINIMUM_SAVING`]): the coordinates it was
//! derived in, where exact zeros are skipped (the recursive observer's `Φ` is block lower
//! triangular; the model observer's measurement row has two non-zeros and its outputs are
//! states), or a modal form from [`crate::realize`], accepted only when its transform is well
//! conditioned. The recursive observer of a chain with identical couplings has repeated,
//! defective poles (`−k/B` and the double `−g_d` per mass), whose eigenvector matrix is
//! singular, so it keeps the derivation coordinates; the model observer's modal form saves
//! little on the models in `models/` (its measurement row has one non-zero), below the
//! threshold.

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use super::design::{
    ChainDesign, DisturbanceDesign, ModelObserverDesign, PositionDesign, ReactionTorqueDesign,
};
use super::friction::emit_friction_function;
use crate::Float;
use crate::discretize::DiscreteSystem;
use crate::emit::{
    LinearCombination, OperationCount, discard_unused, doc_attributes, float_literal, float_type,
    human_number, ident, linear,
};

/// Fraction of the operations a modal form must save to be emitted instead of the derivation
/// coordinates. The modal transform costs accuracy (rounding grows with its condition number:
/// the three-inertia model observer agreed with the runtime to 1e-11 instead of 1e-13) and, at
/// the 10 % saving it offers there, measured no speed-up (22.1 vs 21.5 ns per controller step;
/// the step is latency-bound, not operation-bound), so a small saving is not worth it.
pub const MODAL_MINIMUM_SAVING: f64 = 0.2;

/// True when `modal` saves at least [`MODAL_MINIMUM_SAVING`] of the operations of `original`.
fn modal_is_worth_it(modal: &OperationCount, original: &OperationCount) -> bool {
    (modal.flops() as f64) <= (1.0 - MODAL_MINIMUM_SAVING) * original.flops() as f64
}

/// A zero-initialised state array literal of length `n`.
fn zero_state(n: usize, float: Float) -> TokenStream {
    let zero = float_literal(0.0, float);
    let length = Literal::usize_unsuffixed(n);
    quote!([#zero; #length])
}

/// `new`, `reset` and `Default` for a struct whose fields are `state: [T; n]` and
/// `last_estimate`, whose value at rest is `rest`.
fn state_constructors(
    name: &proc_macro2::Ident,
    n: usize,
    rest: &TokenStream,
    float: Float,
) -> TokenStream {
    let zero = zero_state(n, float);
    constructors(name, &quote!(state: #zero, last_estimate: #rest))
}

/// `new` (the struct literal of the initial `fields`), `reset` and `Default` for `name`.
fn constructors(name: &proc_macro2::Ident, fields: &TokenStream) -> TokenStream {
    quote! {
        impl #name {
            /// Creates the observer with its state at zero.
            pub const fn new() -> Self {
                Self { #fields }
            }

            /// Sets the state back to zero, as after [`Self::new`].
            pub fn reset(&mut self) {
                *self = Self::new();
            }
        }

        impl ::core::default::Default for #name {
            fn default() -> Self {
                Self::new()
            }
        }
    }
}

/// The range test of a current and a rotor velocity (`current`, `motor_velocity`).
fn current_and_velocity_in_range() -> TokenStream {
    quote! {
        (-MEASURED_CURRENT_BOUND..=MEASURED_CURRENT_BOUND).contains(&current)
            && (-MOTOR_VELOCITY_BOUND..=MOTOR_VELOCITY_BOUND).contains(&motor_velocity)
    }
}

/// The comparisons of an observer's checked `step` beyond its step proper (which the
/// controller runs unchecked): the range tests of its inputs and the estimate's finiteness.
pub fn guard_cost(observer: GuardedObserver, n_masses: usize) -> OperationCount {
    let comparisons = match observer {
        // Two per bounded input, one finiteness test of the estimate.
        GuardedObserver::CurrentAndVelocity => 2 + 2 + 1,
        // Position and velocity bounds, the reaction torque's finiteness, every position's.
        GuardedObserver::Position => 2 + 2 + 1 + n_masses,
        // The reaction torque's finiteness, then position's and velocity's.
        GuardedObserver::RigidMotion => 1 + 2,
    };
    OperationCount {
        comparisons,
        ..OperationCount::default()
    }
}

/// The input signatures of the chain's observers, for [`guard_cost`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GuardedObserver {
    /// `step(current, motor_velocity)`: the disturbance and reaction-torque observers.
    CurrentAndVelocity,
    /// `step(motor_position, motor_velocity, reaction_torque)`: the position observers.
    Position,
    /// `step(reaction_torque)`: the rigid-motion estimator.
    RigidMotion,
}

/// The public `step` around the unchecked `advance` (same parameters, `arguments` their
/// names): a sample failing `in_range`, or one whose estimate fails `finite` (an expression of
/// `estimate`), leaves the state as it was and returns the last valid estimate
/// (ARCHITECTURE.md "Controllers under faults").
fn guarded_step(
    doc: &TokenStream,
    parameters: &TokenStream,
    arguments: &TokenStream,
    in_range: &TokenStream,
    finite: &TokenStream,
    output: &TokenStream,
) -> TokenStream {
    quote! {
        #doc
        ///
        /// A faulty sample — an input outside `MEASURED_CURRENT_BOUND`, `MOTOR_VELOCITY_BOUND`
        /// or `MOTOR_POSITION_BOUND` as it applies, NaN or ±∞, or one from which the step
        /// computes a non-finite estimate — changes nothing and returns the last valid
        /// estimate (zero before the first).
        #[inline]
        pub fn step(&mut self, #parameters) -> #output {
            if #in_range {
                let saved = *self;
                let estimate = self.advance(#arguments);
                if #finite {
                    self.last_estimate = estimate;
                    return estimate;
                }
                *self = saved;
            }
            self.last_estimate
        }
    }
}

/// The disturbance observer.
pub fn emit_disturbance_observer(
    design: &DisturbanceDesign,
    float: Float,
) -> (TokenStream, OperationCount) {
    let scalar = float_type(float);
    let name = ident::fixed("DisturbanceObserver");
    let mut count = OperationCount::default();
    let step = linear::emit_step(
        &design.system,
        &quote!(self.state),
        &[quote!(current), quote!(motor_velocity)],
        &[ident::fixed("disturbance")],
        float,
        &mut count,
    );
    let doc = format!(
        " Disturbance observer (plantc docs/THEORY.md §3.2): `d̂ = LPF_g(k_to·i + g·J_mo·ω) − g·J_mo·ω` with bandwidth \
         g = {} rad/s, nominal torque constant k_to = {} N·m/A and nominal rotor inertia J_mo = {} kg·m², \
         discretised exactly at compile time.",
        human_number(design.bandwidth),
        human_number(design.nominal_torque_constant),
        human_number(design.nominal_inertia)
    );
    let doc = doc_attributes(doc.trim());
    let zero = float_literal(0.0, float);
    let constructors = state_constructors(&name, design.system.n_states(), &zero, float);
    let state_type = state_array_type(design.system.n_states(), float);
    let discarded = discard_unused(&["current", "motor_velocity"], &step);
    let public_step = guarded_step(
        &quote! {
            /// One control period: takes the motor current in A and the rotor velocity in rad/s
            /// measured at this sample, and returns the estimated total disturbance torque in N·m.
        },
        &quote!(current: #scalar, motor_velocity: #scalar),
        &quote!(current, motor_velocity),
        &current_and_velocity_in_range(),
        &quote!(estimate.is_finite()),
        &scalar,
    );
    let tokens = quote! {
        #doc
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct #name {
            state: #state_type,
            last_estimate: #scalar,
        }

        #constructors

        impl #name {
            #public_step

            /// The step proper, unchecked (the controller checks its measurement first).
            #[inline]
            fn advance(&mut self, current: #scalar, motor_velocity: #scalar) -> #scalar {
                #discarded
                #step
                disturbance
            }
        }
    };
    (tokens, count)
}

fn state_array_type(n: usize, float: Float) -> TokenStream {
    let scalar = float_type(float);
    let length = Literal::usize_unsuffixed(n);
    quote!([#scalar; #length])
}

/// The reaction-torque observer and the friction function it uses; the count includes the
/// friction evaluation.
pub fn emit_reaction_torque_observer(
    design: &ReactionTorqueDesign,
    float: Float,
) -> (TokenStream, OperationCount) {
    let scalar = float_type(float);
    let name = ident::fixed("ReactionTorqueObserver");
    let (friction_function, mut count) = emit_friction_function(&design.friction, float);
    let velocity_step = linear::emit_step(
        &design.friction_velocity,
        &quote!(self.friction_velocity_state),
        &[quote!(motor_velocity)],
        &[ident::fixed("friction_velocity")],
        float,
        &mut count,
    );
    let step = linear::emit_step(
        &design.system,
        &quote!(self.state),
        &[quote!(current), quote!(motor_velocity), quote!(friction)],
        &[ident::fixed("reaction_torque")],
        float,
        &mut count,
    );
    let doc = format!(
        " Reaction-torque observer (plantc docs/THEORY.md §3.3): `τ̂ = LPF_g(k̂_t·i + g·Ĵ·ω − f̂(ω)) − g·Ĵ·ω` with bandwidth \
         g = {} rad/s, identified torque constant k̂_t = {} N·m/A and rotor inertia Ĵ = {} kg·m²; the identified \
         friction f̂ ([`identified_friction_torque`]) is subtracted inside the filter so every term has the same lag. \
         The friction is evaluated at `ω_f = LPF_g(ω)`, the measured velocity through a first-order filter of the \
         same bandwidth: one encoder count can move the differenced velocity by more than the Coulomb ramp is wide, \
         and the ramp would turn that quantisation into a bias (docs/THEORY.md §3.3).",
        human_number(design.bandwidth),
        human_number(design.torque_constant),
        human_number(design.inertia)
    );
    let doc = doc_attributes(doc.trim());
    let zero = float_literal(0.0, float);
    let state_zero = zero_state(design.system.n_states(), float);
    let velocity_zero = zero_state(design.friction_velocity.n_states(), float);
    let constructors = constructors(
        &name,
        &quote!(state: #state_zero, friction_velocity_state: #velocity_zero, last_estimate: #zero),
    );
    let state_type = state_array_type(design.system.n_states(), float);
    let velocity_state_type = state_array_type(design.friction_velocity.n_states(), float);
    let discarded = discard_unused(&["current"], &step);
    let public_step = guarded_step(
        &quote! {
            /// One control period: takes the motor current in A and the rotor velocity in rad/s
            /// measured at this sample, and returns the estimated reaction torque of the chain on
            /// the rotor in N·m.
        },
        &quote!(current: #scalar, motor_velocity: #scalar),
        &quote!(current, motor_velocity),
        &current_and_velocity_in_range(),
        &quote!(estimate.is_finite()),
        &scalar,
    );
    let tokens = quote! {
        #friction_function

        #doc
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct #name {
            state: #state_type,
            friction_velocity_state: #velocity_state_type,
            last_estimate: #scalar,
        }

        #constructors

        impl #name {
            #public_step

            /// The step proper, unchecked (the controller checks its measurement first).
            #[inline]
            fn advance(&mut self, current: #scalar, motor_velocity: #scalar) -> #scalar {
                #discarded
                #velocity_step
                let friction = identified_friction_torque(friction_velocity);
                #step
                reaction_torque
            }
        }
    };
    (tokens, count)
}

/// Names `position_0 … position_{n−1}` of the output locals.
fn position_locals(n: usize) -> Vec<proc_macro2::Ident> {
    (0..n)
        .map(|index| format_ident!("position_{}", index))
        .collect()
}

/// The recursive position observer.
pub fn emit_position_observer(
    design: &PositionDesign,
    chain: &ChainDesign,
    float: Float,
) -> (TokenStream, OperationCount) {
    let name = ident::fixed("PositionObserver");
    let outputs = position_locals(chain.mass_names.len());
    let inputs = [quote!(motor_position), quote!(reaction_torque)];
    let mut count = OperationCount::default();
    let mut step = linear::emit_step(
        &design.system,
        &quote!(self.state),
        &inputs,
        &outputs,
        float,
        &mut count,
    );
    let mut realisation = "in the coordinates of the derivation (block lower triangular; a modal form was \
                           rejected as ill-conditioned or not cheaper, see `plantc_codegen::realize`)"
        .to_owned();
    if let Some((modal, condition)) = &design.modal {
        let mut modal_count = OperationCount::default();
        let modal_step = linear::emit_step(
            modal,
            &quote!(self.state),
            &inputs,
            &outputs,
            float,
            &mut modal_count,
        );
        if modal_is_worth_it(&modal_count, &count) {
            (step, count) = (modal_step, modal_count);
            realisation =
                format!("in modal coordinates (transform condition number {condition:.1})");
        }
    }
    let doc = format!(
        " The recursive position observer of Khalil, Kunt & Šabanović (2010), eqs. 21–24, as corrected in plantc docs/THEORY.md §5.1: from the rotor position and \
         the estimated reaction torque, `θ_c = θ_(c−1) − τ_c/(B_c s + k_c)` and `τ_(c+1) = τ_c − J_c D(s)² θ_c` \
         with the filtered derivative `D(s) = s·g_d/(s + g_d)`, g_d = {} rad/s, realised as one linear system \
         with {} and discretised as a whole ({}: the inputs are taken as samples of continuous signals, so the fast pole −k/B \
         is folded exactly and answers the current sample, without a sample of delay); emitted {realisation}.",
        human_number(design.derivative_bandwidth),
        if design.system.n_states() == 1 {
            "1 state".to_owned()
        } else {
            format!("{} states", design.system.n_states())
        },
        design.discretization_name
    );
    let doc = doc_attributes(doc.trim());
    let tokens = position_observer_type(
        &name,
        doc,
        design.system.n_states(),
        " (not used by this observer; kept so that both position observers share one signature)",
        quote!(#step [#(#outputs),*]),
        float,
    );
    (tokens, count)
}

/// A position observer type: `struct NAME { state }`, its constructors and the common
/// `step(motor_position, motor_velocity, reaction_torque) -> [_; N_MASSES]` whose body is
/// `body` (statements ending in the returned array). `velocity_note` is added to the step's
/// documentation of the velocity argument.
fn position_observer_type(
    name: &proc_macro2::Ident,
    doc: TokenStream,
    n_states: usize,
    velocity_note: &str,
    body: TokenStream,
    float: Float,
) -> TokenStream {
    let scalar = float_type(float);
    let zero = float_literal(0.0, float);
    let constructors = state_constructors(name, n_states, &quote!([#zero; N_MASSES]), float);
    let state_type = state_array_type(n_states, float);
    let discarded = discard_unused(
        &["motor_position", "motor_velocity", "reaction_torque"],
        &body,
    );
    let step_doc = doc_attributes(&format!(
        "One control period: takes the rotor position in rad, the rotor velocity in rad/s{velocity_note} \
         and the estimated reaction torque in N·m, and returns the estimated position of every mass \
         in rad, from the rotor outwards."
    ));
    let public_step = guarded_step(
        &step_doc,
        &quote!(motor_position: #scalar, motor_velocity: #scalar, reaction_torque: #scalar),
        &quote!(motor_position, motor_velocity, reaction_torque),
        &quote! {
            (-MOTOR_POSITION_BOUND..=MOTOR_POSITION_BOUND).contains(&motor_position)
                && (-MOTOR_VELOCITY_BOUND..=MOTOR_VELOCITY_BOUND).contains(&motor_velocity)
                && reaction_torque.is_finite()
        },
        &quote!(estimate.iter().all(|position| position.is_finite())),
        &quote!([#scalar; N_MASSES]),
    );
    quote! {
        #doc
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct #name {
            state: #state_type,
            last_estimate: [#scalar; N_MASSES],
        }

        #constructors

        impl #name {
            #public_step

            /// The step proper, unchecked (the controller checks its measurement first).
            #[inline]
            fn advance(&mut self, motor_position: #scalar, motor_velocity: #scalar, reaction_torque: #scalar) -> [#scalar; N_MASSES] {
                #discarded
                #body
            }
        }
    }
}

/// The model observer: the modal realisation when the design has one and it costs fewer
/// operations, otherwise the current-estimator form in physical coordinates.
pub fn emit_model_observer(
    design: &ModelObserverDesign,
    chain: &ChainDesign,
    float: Float,
) -> (TokenStream, OperationCount) {
    let structured = emit_model_observer_current_estimator(design, chain, float);
    match &design.modal {
        Some((modal, condition)) => {
            let candidate = emit_model_observer_modal(design, modal, *condition, chain, float);
            if modal_is_worth_it(&candidate.1, &structured.1) {
                candidate
            } else {
                structured
            }
        }
        None => structured,
    }
}

/// The model observer as one modal block (see [`super::design::closed_loop_observer`]).
fn emit_model_observer_modal(
    design: &ModelObserverDesign,
    modal: &DiscreteSystem,
    condition: f64,
    chain: &ChainDesign,
    float: Float,
) -> (TokenStream, OperationCount) {
    let name = ident::fixed("ModelObserver");
    let n_states = modal.n_states();
    let outputs = position_locals(chain.mass_names.len());
    let mut count = OperationCount::default();
    let step = linear::emit_step(
        modal,
        &quote!(self.state),
        &[
            quote!(motor_position),
            quote!(motor_velocity),
            quote!(reaction_torque),
        ],
        &outputs,
        float,
        &mut count,
    );
    let doc = format!(
        "Model-based chain observer: a {n_states}-state model of the masses driven by the rotor position and \
         velocity, with the reaction-torque observer's low-pass as its last state, corrected by the estimated \
         reaction torque (compared with that low-passed model torque) through the gain L in current-estimator form. {}. \
         Realised in modal coordinates (real 1 × 1 and 2 × 2 blocks of the error dynamics, spectral radius {:.6}; \
         transform condition number {:.1}), which needs fewer operations than the physical coordinates.",
        design.method_description, design.error_spectral_radius, condition
    );
    let doc = doc_attributes(&doc);
    let tokens = position_observer_type(
        &name,
        doc,
        n_states,
        "",
        quote!(#step [#(#outputs),*]),
        float,
    );
    (tokens, count)
}

/// The model observer in current-estimator form.
fn emit_model_observer_current_estimator(
    design: &ModelObserverDesign,
    chain: &ChainDesign,
    float: Float,
) -> (TokenStream, OperationCount) {
    let name = ident::fixed("ModelObserver");
    let plant: &DiscreteSystem = &design.plant;
    let n_states = plant.n_states();
    let n_masses = chain.mass_names.len();
    let inputs = [quote!(motor_position), quote!(motor_velocity)];
    let mut count = OperationCount::default();
    let index = |i: usize| Literal::usize_unsuffixed(i);

    // innovation = τ̂ − (C x⁻ + D u)
    let mut innovation = LinearCombination::new().term(1.0, quote!(reaction_torque));
    for column in 0..n_states {
        let i = index(column);
        innovation.push(-plant.c[(0, column)], quote!(prior[#i]));
    }
    for (column, input) in inputs.iter().enumerate() {
        innovation.push(-plant.d[(0, column)], input.clone());
    }
    let innovation = innovation.emit(float, &mut count);

    // Outputs: the positions of x̂ = x⁻ + L·innovation.
    let positions: Vec<TokenStream> = (0..n_masses)
        .map(|row| {
            let i = index(row);
            LinearCombination::new()
                .term(1.0, quote!(prior[#i]))
                .term(design.gain[row], quote!(innovation))
                .emit(float, &mut count)
        })
        .collect();

    // x⁻ ← Φ x̂ + Γ u = Φ x⁻ + (Φ L)·innovation + Γ u. The same operations as forming x̂
    // first, but `Φ x⁻` no longer waits for the innovation, which shortens the dependency
    // chain from one step's state to the next.
    let phi_gain = &plant.phi * &design.gain;
    let next: Vec<TokenStream> = (0..n_states)
        .map(|row| {
            let mut combination = LinearCombination::new();
            for column in 0..n_states {
                let i = index(column);
                combination.push(plant.phi[(row, column)], quote!(prior[#i]));
            }
            for (column, input) in inputs.iter().enumerate() {
                combination.push(plant.gamma[(row, column)], input.clone());
            }
            // The innovation is the last value of the step to be ready, so it is added at the
            // root of the sum rather than deep inside it.
            let rest = combination.emit(float, &mut count);
            let correction = phi_gain[row];
            if correction == 0.0 {
                return rest;
            }
            count.multiplications += 1;
            count.additions += 1;
            let magnitude = crate::emit::magnitude_literal(correction.abs(), float);
            if correction < 0.0 {
                quote!(#rest - #magnitude * innovation)
            } else {
                quote!(#rest + #magnitude * innovation)
            }
        })
        .collect();

    let doc = format!(
        " Model-based chain observer: a {n_states}-state model of the masses (positions, then velocities) driven by \
         the rotor position and velocity, and the reaction-torque observer's low-pass `ż = g (τ_1 − z)` of the \
         shaft torque as the last state. The estimated reaction torque is compared with `z`, which carries the \
         same lag, and corrects the state through the gain L in current-estimator form. {}. Error-dynamics \
         spectral radius {:.6}.",
        design.method_description, design.error_spectral_radius
    );
    let doc = doc_attributes(doc.trim());
    let body = quote! {
        let prior = self.state;
        let innovation = #innovation;
        self.state = [#(#next),*];
        [#(#positions),*]
    };
    let tokens = position_observer_type(&name, doc, n_states, "", body, float);
    (tokens, count)
}

/// The rigid-motion estimator (docs/THEORY.md §4.4).
pub fn emit_rigid_motion_estimator(
    system: &DiscreteSystem,
    chain: &ChainDesign,
    float: Float,
) -> (TokenStream, OperationCount) {
    let scalar = float_type(float);
    let name = ident::fixed("RigidMotionEstimator");
    let mut count = OperationCount::default();
    let step = linear::emit_step(
        system,
        &quote!(self.state),
        &[quote!(reaction_torque)],
        &[ident::fixed("position"), ident::fixed("velocity")],
        float,
        &mut count,
    );
    let doc = format!(
        " Rigid-motion estimator (Khalil, Kunt & Šabanović (2010), eq. 18; plantc docs/THEORY.md §4.4): `Θ̂ = (1/ΣJ) ∬ τ̂_reac dt dt + c_2 t + c_3` with ΣJ = {} kg·m², \
         the inertia of all masses; the estimated motion of the chain as one rigid body, for identification \
         manoeuvres that do not excite the flexible modes. The double integral of the held torque is exact.",
        human_number(chain.total_mass_inertia)
    );
    let doc = doc_attributes(doc.trim());
    let zero = float_literal(0.0, float);
    let discarded = discard_unused(&["reaction_torque"], &step);
    let tokens = quote! {
        /// Position and velocity of the chain moving as one rigid body.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct RigidMotion {
            /// Position Θ̂ in rad.
            pub position: #scalar,
            /// Velocity dΘ̂/dt in rad/s.
            pub velocity: #scalar,
        }

        #doc
        ///
        /// A non-finite reaction torque, or one from which the step computes a non-finite
        /// estimate, changes nothing and returns the last valid estimate (the origin at rest
        /// before the first).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct #name {
            state: [#scalar; 2],
            last_estimate: RigidMotion,
        }

        impl #name {
            /// Creates the estimator at rest at the origin (`c_2 = c_3 = 0`).
            pub const fn new() -> Self {
                Self { state: [#zero; 2], last_estimate: RigidMotion { position: #zero, velocity: #zero } }
            }

            /// Sets the estimate back to rest at the origin, as after [`Self::new`].
            pub fn reset(&mut self) {
                *self = Self::new();
            }

            /// Sets the integration constants: the current position in rad (`c_3`) and velocity
            /// in rad/s (`c_2`).
            pub fn set(&mut self, position: #scalar, velocity: #scalar) {
                self.state = [position, velocity];
            }

            /// One control period: takes the estimated reaction torque in N·m and returns the
            /// rigid-motion estimate at this sample, then integrates the torque over the period.
            /// A faulty sample (see the type's docs) changes nothing and returns the last
            /// valid estimate.
            #[inline]
            pub fn step(&mut self, reaction_torque: #scalar) -> RigidMotion {
                if reaction_torque.is_finite() {
                    let saved = *self;
                    let estimate = self.advance(reaction_torque);
                    if estimate.position.is_finite() && estimate.velocity.is_finite() {
                        self.last_estimate = estimate;
                        return estimate;
                    }
                    *self = saved;
                }
                self.last_estimate
            }

            /// The step proper, unchecked.
            #[inline]
            fn advance(&mut self, reaction_torque: #scalar) -> RigidMotion {
                #discarded
                #step
                RigidMotion { position, velocity }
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
