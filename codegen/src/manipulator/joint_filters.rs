//! The two per-joint filter banks the generated manipulator observers are made of: the
//! disturbance observer and the torque estimator's low-pass, emitted into `DisturbanceObserver`
//! and `TorqueEstimator` by [`super::observers`] (the hybrid `Controller` runs those types).
//!
//! In: the arm (nominal inertia `J_n` and torque constant `K_tn` of every motor), the
//! bandwidths `g` of the two observers, the sample time `Ts` and the model's discretisation.
//! Out: for each bank a [`DiscreteSystem`] with one state per joint, and the statements of one
//! step emitted by [`crate::emit::linear::emit_step`] (outputs `y[k]` first, then
//! `x[k+1]`, ARCHITECTURE.md "Discrete-time conventions").
//!
//! Each bank is the block-diagonal stack of one first-order block per joint `i`, written as a
//! continuous system `ẋ = A x + B u`, `y = C x + D u` and discretised by
//! [`crate::discretize::discretize`] (ZOH or Tustin), so the generated code follows the same
//! definitions as every other generated filter:
//!
//! ```text
//! disturbance observer   u = [I; q̇]:  ẋ_i = −g_i x_i + g_i K_tn,i I_i + g_i² J_n,i q̇_i
//!                                     τ̂_dis,i = x_i − g_i J_n,i q̇_i
//! estimator low-pass     u = [v]:     ẋ_i = −g_i x_i + g_i v_i,   τ̂_ext,i = x_i
//! ```
//!
//! The disturbance observer is `LPF_g(K_tn I + g J_n q̇) − g J_n q̇ = LPF_g(K_tn I − J_n q̈)`
//! without differentiating the velocity (docs/THEORY.md §3.2). The estimator low-pass filters the model
//! input `v[k]`, which describes the periods that end at sample `k` (its acceleration is
//! `q̈̃[k] = (q̇[k] − q̇[k−1])/Ts`, its current the mean `(I[k] + I[k−1])/2` of the last two
//! measured currents, each the current held over the period before it): with ZOH the bank is
//! the step-invariant `g/(s + g)` with `v[k]` held over the period ending at `k`, so its output
//! is the state after the update, `C' = C Φ`, `D' = C Γ + D`, and `τ̂_ext[k] = e^{−gTs} τ̂_ext[k−1]
//! + (1 − e^{−gTs}) v[k]`; Tustin's bilinear form already has no delay. Invariant: every
//! `g > 0` (IR), so every pole `−g` is stable and the discrete systems exist; a non-finite
//! coefficient (absurd `g Ts`) is still reported, as an error.

use nalgebra::DMatrix;
use plantc_dsl::ir::{Discretization, JointObserver, Manipulator};
use plantc_dsl::{Diagnostic, SourceMap};
use proc_macro2::{Ident, TokenStream};
use quote::quote;

use crate::Float;
use crate::discretize::{ContinuousSystem, DiscreteSystem, DiscretizeError, discretize};
use crate::emit::OperationCount;
use crate::emit::ident::fixed;
use crate::emit::linear::{emit_equilibrium, emit_step};

/// Which of the two filter banks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FilterBank {
    /// `τ̂_dis` from the motor currents and joint velocities.
    DisturbanceObserver,
    /// `τ̂_ext` from the torque estimator's model input `v`, with its bandwidths.
    EstimatorLowPass,
}

/// Bandwidth of joint `joint_index`, falling back to the first one listed (the IR guarantees
/// one per joint; the fallback only keeps a malformed IR from panicking).
fn bandwidth(observer: &JointObserver, joint_index: usize) -> f64 {
    observer
        .bandwidth
        .get(joint_index)
        .or_else(|| observer.bandwidth.first())
        .copied()
        .unwrap_or(1.0)
}

/// The continuous block-diagonal system of `bank` for `arm` (module docs).
pub fn continuous_bank(
    arm: &Manipulator,
    observer: &JointObserver,
    bank: FilterBank,
) -> ContinuousSystem {
    let n = arm.joints.len();
    let inputs = match bank {
        FilterBank::EstimatorLowPass => n,
        FilterBank::DisturbanceObserver => 2 * n,
    };
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, inputs);
    let mut c = DMatrix::zeros(n, n);
    let mut d = DMatrix::zeros(n, inputs);
    for (index, joint) in arm.joints.iter().enumerate() {
        let g = bandwidth(observer, index);
        a[(index, index)] = -g;
        c[(index, index)] = 1.0;
        match bank {
            FilterBank::EstimatorLowPass => b[(index, index)] = g,
            FilterBank::DisturbanceObserver => {
                let nominal_inertia = joint.motor_or_placeholder().nominal_inertia;
                b[(index, index)] = g * joint.motor_or_placeholder().nominal_torque_constant;
                b[(index, n + index)] = g * g * nominal_inertia;
                d[(index, n + index)] = -g * nominal_inertia;
            }
        }
    }
    ContinuousSystem { a, b, c, d }
}

/// The discretised bank.
pub fn discrete_bank(
    arm: &Manipulator,
    observer: &JointObserver,
    bank: FilterBank,
    sample_time: f64,
    method: Discretization,
) -> Result<DiscreteSystem, DiscretizeError> {
    let system = discretize(&continuous_bank(arm, observer, bank), sample_time, method)?;
    Ok(match (bank, method) {
        // The output after the update (module docs).
        (FilterBank::EstimatorLowPass, Discretization::Zoh) => DiscreteSystem {
            c: &system.c * &system.phi,
            d: &system.c * &system.gamma + &system.d,
            ..system
        },
        _ => system,
    })
}

/// The located error of a bank whose coefficients are not finite.
fn not_finite(source_map: &SourceMap, path: &str) -> Vec<Diagnostic> {
    vec![
        Diagnostic::error(
            plantc_dsl::codes::NOT_FINITE,
            "the observer's discrete coefficients are not finite numbers",
            source_map.locate(path),
        )
        .with_help("check the bandwidth and the sample time"),
    ]
}

/// [`discrete_bank`] with a failure reported as a located diagnostic at `path`.
pub fn located_discrete_bank(
    arm: &Manipulator,
    observer: &JointObserver,
    bank: FilterBank,
    sample_time: f64,
    method: Discretization,
    source_map: &SourceMap,
    path: &str,
) -> Result<DiscreteSystem, Vec<Diagnostic>> {
    discrete_bank(arm, observer, bank, sample_time, method)
        .map_err(|_| not_finite(source_map, path))
}

/// The statement that starts `bank` (its states in `state_place`) at its equilibrium for the
/// step's inputs held constant, `x = (I − Φ)⁻¹ Γ u` (ARCHITECTURE.md "Discrete-time
/// conventions", start from the first measurement); a located error at `path` when that gain is
/// not finite (`g Ts` so small that `1 − Φ` rounds to zero).
pub fn located_bank_start(
    system: &DiscreteSystem,
    bank: FilterBank,
    state_place: &TokenStream,
    float: Float,
    source_map: &SourceMap,
    path: &str,
) -> Result<TokenStream, Vec<Diagnostic>> {
    let gain = system
        .equilibrium_gain()
        .ok_or_else(|| not_finite(source_map, path))?;
    Ok(emit_equilibrium(
        &gain,
        state_place,
        &bank_inputs(bank, system.n_states()),
        float,
        &mut OperationCount::default(),
    ))
}

/// Input expressions of `bank`, in the column order of its `B` and `D`: the step's
/// `currents` and `velocities` parameters, or the local array `model_input`.
fn bank_inputs(bank: FilterBank, n: usize) -> Vec<TokenStream> {
    let indices = (0..n).map(proc_macro2::Literal::usize_unsuffixed);
    match bank {
        FilterBank::DisturbanceObserver => {
            let velocity_inputs = indices.clone().map(|i| quote!(velocities[#i]));
            indices
                .map(|i| quote!(currents[#i]))
                .chain(velocity_inputs)
                .collect()
        }
        FilterBank::EstimatorLowPass => indices.map(|i| quote!(model_input[#i])).collect(),
    }
}

/// One step of `bank` whose states live in `state_place` (an array of length `DOF`): the
/// statements, which bind the per-joint outputs to `#output_0`, … and then advance the state,
/// and the array expression `[#output_0, …]` of the outputs.
pub fn emit_bank_step(
    system: &DiscreteSystem,
    bank: FilterBank,
    state_place: &TokenStream,
    output: &str,
    float: Float,
    count: &mut OperationCount,
) -> (TokenStream, TokenStream) {
    let n = system.n_states();
    let outputs: Vec<Ident> = (0..n).map(|i| fixed(&format!("{output}_{i}"))).collect();
    let step = emit_step(
        system,
        state_place,
        &bank_inputs(bank, n),
        &outputs,
        float,
        count,
    );
    (step, quote!([#(#outputs),*]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manipulator::control::test_arms::two_link_arm;

    /// The scalar first-order formulas of the runtime's reference block, for comparison.
    fn scalar_block(
        bandwidth: f64,
        input: &[f64],
        output: f64,
        feedthrough: &[f64],
        sample_time: f64,
        method: Discretization,
    ) -> (f64, Vec<f64>, f64, Vec<f64>) {
        match method {
            Discretization::Zoh => {
                let transition = (-bandwidth * sample_time).exp();
                let scale = (1.0 - transition) / bandwidth;
                (
                    transition,
                    input.iter().map(|gain| gain * scale).collect(),
                    output,
                    feedthrough.to_vec(),
                )
            }
            Discretization::Tustin => {
                let w = 1.0 / (1.0 + 0.5 * bandwidth * sample_time);
                (
                    w * (1.0 - 0.5 * bandwidth * sample_time),
                    input.iter().map(|gain| w * sample_time * gain).collect(),
                    output * w,
                    feedthrough
                        .iter()
                        .zip(input)
                        .map(|(direct, gain)| direct + output * w * 0.5 * sample_time * gain)
                        .collect(),
                )
            }
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-13 * a.abs().max(b.abs()).max(1.0)
    }

    #[test]
    fn banks_match_the_scalar_block_formulas_for_both_methods() {
        let (model, _) = two_link_arm();
        let plantc_dsl::ir::Plant::Manipulator(arm) = &model.plant else {
            panic!("two-link arm is a manipulator");
        };
        let observer = JointObserver {
            bandwidth: vec![200.0, 350.0],
        };
        for method in [Discretization::Zoh, Discretization::Tustin] {
            let system = discrete_bank(
                arm,
                &observer,
                FilterBank::DisturbanceObserver,
                1e-3,
                method,
            )
            .expect("discretises");
            for (i, joint) in arm.joints.iter().enumerate() {
                let g = observer.bandwidth[i];
                let (jn, ktn) = (
                    joint.motor_or_placeholder().nominal_inertia,
                    joint.motor_or_placeholder().nominal_torque_constant,
                );
                let (phi, gamma, c, d) = scalar_block(
                    g,
                    &[g * ktn, g * g * jn],
                    1.0,
                    &[0.0, -g * jn],
                    1e-3,
                    method,
                );
                assert!(close(system.phi[(i, i)], phi), "{method:?} Φ joint {i}");
                assert!(close(system.gamma[(i, i)], gamma[0]));
                assert!(close(system.gamma[(i, 2 + i)], gamma[1]));
                assert!(close(system.c[(i, i)], c));
                assert!(close(system.d[(i, i)], d[0]));
                assert!(close(system.d[(i, 2 + i)], d[1]));
                // Joints do not couple: the off-diagonal blocks are exact zeros.
                let other = 1 - i;
                assert_eq!(system.phi[(i, other)], 0.0);
                assert_eq!(system.gamma[(i, other)], 0.0);
                assert_eq!(system.gamma[(i, 2 + other)], 0.0);
            }
            let low_pass =
                discrete_bank(arm, &observer, FilterBank::EstimatorLowPass, 1e-3, method)
                    .expect("discretises");
            for i in 0..2 {
                let g = observer.bandwidth[i];
                let (phi, gamma, c, d) = match method {
                    // Output after the update: y[k] = Φ x[k] + Γ v[k].
                    Discretization::Zoh => {
                        let (phi, gamma, _, _) = scalar_block(g, &[g], 1.0, &[0.0], 1e-3, method);
                        (phi, gamma[0], phi, gamma[0])
                    }
                    Discretization::Tustin => {
                        let (phi, gamma, c, d) = scalar_block(g, &[g], 1.0, &[0.0], 1e-3, method);
                        (phi, gamma[0], c, d[0])
                    }
                };
                assert!(close(low_pass.phi[(i, i)], phi));
                assert!(close(low_pass.gamma[(i, i)], gamma));
                assert!(close(low_pass.c[(i, i)], c));
                assert!(close(low_pass.d[(i, i)], d));
                // Unit DC gain and no delay: the response to a unit step at k = 0 is 1 − Φ^{k+1}
                // (ZOH) and starts at once.
                let dc_gain = low_pass.d[(i, i)]
                    + low_pass.c[(i, i)] * low_pass.gamma[(i, i)] / (1.0 - low_pass.phi[(i, i)]);
                assert!(close(dc_gain, 1.0), "{method:?} DC gain {dc_gain}");
                assert!(low_pass.d[(i, i)] > 0.0);
            }
        }
    }

    #[test]
    fn disturbance_observer_of_a_constant_torque_converges_to_it() {
        // At rest (q̇ = 0) with a constant current, τ̂_dis → K_tn I: the filter's DC gain is 1.
        let (model, _) = two_link_arm();
        let plantc_dsl::ir::Plant::Manipulator(arm) = &model.plant else {
            panic!("two-link arm is a manipulator");
        };
        let observer = JointObserver {
            bandwidth: vec![200.0, 200.0],
        };
        let system = discrete_bank(
            arm,
            &observer,
            FilterBank::DisturbanceObserver,
            1e-3,
            Discretization::Zoh,
        )
        .expect("discretises");
        let mut state = [0.0; 2];
        let current = [1.5, -0.5];
        let mut estimate = [0.0; 2];
        for _ in 0..200 {
            for i in 0..2 {
                estimate[i] = system.c[(i, i)] * state[i];
                state[i] = system.phi[(i, i)] * state[i] + system.gamma[(i, i)] * current[i];
            }
        }
        for (i, joint) in arm.joints.iter().enumerate() {
            let expected = joint.motor_or_placeholder().nominal_torque_constant * current[i];
            assert!((estimate[i] - expected).abs() < 1e-12 * expected.abs().max(1.0));
        }
    }
}
