//! Code generation for flexible drive chains.
//!
//! In: a checked chain model. Out: the items of the generated API (issue 4): `SAMPLE_TIME`,
//! `N_MASSES`, `MASS_NAMES`, `Measurement`, the observers that the model requests
//! (`DisturbanceObserver`, `ReactionTorqueObserver` with `identified_friction_torque` and the
//! `RigidMotionEstimator`, `PositionObserver`, `ModelObserver`) and, with a PID, `Controller`
//! and `ControlOutput`; plus the operation count of every `step`.
//!
//! The pipeline is [`design::design`] (all derivations and checks; user errors stop here) and
//! then emission, which cannot fail.

pub mod analysis;
pub mod design;
pub mod emit_controller;
pub mod emit_observers;
pub mod friction;
pub mod gains;
pub mod readme;
pub mod systems;

#[cfg(test)]
pub(crate) mod test_models;

use plantc_dsl::ir::{Chain, Model};
use plantc_dsl::{Diagnostic, SourceMap};
use proc_macro2::{Literal, TokenStream};
use quote::quote;

use crate::emit::{OperationCount, float_literal, float_type};
use crate::{EmitOptions, Float};
use emit_observers::GuardedObserver;

/// The cost of one generated function per call.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct FunctionOperationCount {
    /// The function, e.g. `Controller::step`.
    pub function: String,
    /// Its floating-point operations per call, including the functions it calls.
    pub count: OperationCount,
}

/// Emitted items and their operation counts.
pub struct ChainEmission {
    /// The items.
    pub tokens: TokenStream,
    /// Cost of every `step`.
    pub counts: Vec<FunctionOperationCount>,
}

/// Emits the chain's observers and controller.
pub fn emit(
    model: &Model,
    chain: &Chain,
    source_map: &SourceMap,
    options: &EmitOptions,
) -> Result<TokenStream, Vec<Diagnostic>> {
    let design = design::design(model, chain, source_map)?;
    Ok(emit_design(&design, options.float).tokens)
}

/// Emits the items of a finished design.
pub fn emit_design(design: &design::ChainDesign, float: Float) -> ChainEmission {
    let scalar = float_type(float);
    let n_masses = Literal::usize_unsuffixed(design.mass_names.len());
    let sample_time = float_literal(design.sample_time, float);
    let names = &design.mass_names;
    let sample_time_doc = format!(
        " Control period in seconds ({} s): call every `step` once per period.",
        design.sample_time
    );
    let mut tokens = quote! {
        #[doc = #sample_time_doc]
        pub const SAMPLE_TIME: #scalar = #sample_time;
        /// Number of lumped masses driven by the motor (the rotor is not counted).
        pub const N_MASSES: usize = #n_masses;
        /// Names of the masses as the model writes them, from the rotor outwards; position
        /// arrays use this order.
        pub const MASS_NAMES: [&str; N_MASSES] = [#(#names),*];
    };
    tokens.extend(emit_controller::emit_measurement(float));
    tokens.extend(emit_controller::emit_measurement_bounds(design, float));
    let mut counts = Vec::new();
    let mut record = |function: &str, count: OperationCount| {
        counts.push(FunctionOperationCount {
            function: function.to_owned(),
            count,
        });
    };
    let mut disturbance_cost = OperationCount::default();
    let mut reaction_cost = OperationCount::default();
    let mut position_cost = OperationCount::default();
    let mut model_cost = OperationCount::default();
    // An observer's own `step` checks its inputs; the controller runs the unchecked step
    // proper, so its cost adds the observers' costs without their guards.
    let n_masses = design.mass_names.len();
    let guard = |observer| emit_observers::guard_cost(observer, n_masses);
    if let Some(block) = &design.disturbance {
        let (items, count) = emit_observers::emit_disturbance_observer(block, float);
        tokens.extend(items);
        record(
            "DisturbanceObserver::step",
            count + guard(GuardedObserver::CurrentAndVelocity),
        );
        disturbance_cost = count;
    }
    if let Some(block) = &design.reaction_torque {
        let (items, count) = emit_observers::emit_reaction_torque_observer(block, float);
        tokens.extend(items);
        record(
            "ReactionTorqueObserver::step",
            count + guard(GuardedObserver::CurrentAndVelocity),
        );
        reaction_cost = count;
    }
    if let Some(system) = &design.rigid_motion {
        let (items, count) = emit_observers::emit_rigid_motion_estimator(system, design, float);
        tokens.extend(items);
        record(
            "RigidMotionEstimator::step",
            count + guard(GuardedObserver::RigidMotion),
        );
    }
    if let Some(block) = &design.position {
        let (items, count) = emit_observers::emit_position_observer(block, design, float);
        tokens.extend(items);
        record(
            "PositionObserver::step",
            count + guard(GuardedObserver::Position),
        );
        position_cost = count;
    }
    if let Some(block) = &design.model {
        let (items, count) = emit_observers::emit_model_observer(block, design, float);
        tokens.extend(items);
        record(
            "ModelObserver::step",
            count + guard(GuardedObserver::Position),
        );
        model_cost = count;
    }
    if let Some(pid) = &design.pid {
        let (items, own) = emit_controller::emit_controller(design, pid, float);
        tokens.extend(items);
        record(
            "Controller::step",
            own + disturbance_cost + reaction_cost + position_cost + model_cost,
        );
    }
    ChainEmission { tokens, counts }
}
