//! The continuous-time linear systems behind every chain observer and controller.
//!
//! In: a checked [`Chain`]. Out: [`ContinuousSystem`]s with documented input and output
//! orders; [`crate::discretize`] turns them into the discrete blocks that are emitted.
//!
//! Notation (docs/THEORY.md §1.1): node 0 is the rotor, node `c` (1-based) is `masses[c − 1]`;
//! coupling `c` joins node `c − 1` to node `c` with stiffness `k_c` and damping `B_c`, and
//! carries `τ_c = B_c(θ̇_{c−1} − θ̇_c) + k_c(θ_{c−1} − θ_c)`. Mass `c` obeys
//! `J_c θ̈_c = τ_c − τ_{c+1}` with `τ_{n+1} = 0`.
//!
//! * **Disturbance observer**, inputs `(i, ω)`: `ẋ = −g x + g(k_to i + g J_mo ω)`,
//!   `d̂ = x − g J_mo ω`.
//! * **Reaction-torque observer**, inputs `(i, ω, f̂(ω_f))`: `ẋ = −g x + g(k̂_t i + g Ĵ ω − f̂)`,
//!   `τ̂ = x − g Ĵ ω`. The friction enters as a third input evaluated each sample, so the
//!   block stays linear; its velocity `ω_f` comes from the **friction-velocity filter**,
//!   input `ω`, output `ω_f`: `ẋ_f = −g x_f + g ω`, `ω_f = x_f` (the same bandwidth `g`;
//!   docs/THEORY.md §3.3).
//! * **Recursive position observer**, inputs `(θ_m, τ̂)`, outputs `θ̂_1 … θ̂_n`:
//!   `τ_1 = τ̂`, deflection `e_c = τ_c/(B_c s + k_c)` (a state with `ė_c = (τ_c − k_c e_c)/B_c`
//!   when `B_c > 0`, the static `τ_c/k_c` otherwise), `θ_c = θ_{c−1} − e_c`,
//!   `τ_{c+1} = τ_c − J_c D(s)² θ_c` with `D(s) = s g_d/(s + g_d)` realised by two filter
//!   states per mass: `ż₁ = g_d(θ_c − z₁)`, `v = g_d(θ_c − z₁)`, `ż₂ = g_d(v − z₂)`,
//!   `a = g_d(v − z₂) = D(s)² θ_c`. The last mass needs no acceleration (`τ_{n+1}` is not
//!   used), so it has no filter states. States are ordered coupling by coupling, which makes
//!   `A` block lower triangular.
//! * **Model observer**, states `(θ_1 … θ_n, θ̇_1 … θ̇_n, z)`, inputs `(θ_m, θ̇_m)`: the masses
//!   driven by the rotor motion, and the reaction-torque observer's own low-pass as the last
//!   state, `ż = g(τ_1 − z)` with `τ_1 = B_1(θ̇_m − θ̇_1) + k_1(θ_m − θ_1)` and `g` the
//!   reaction-torque observer's bandwidth. The measurement is `z`: the observer compares
//!   `τ̂_reac ≈ LPF_g(τ_1)` with the same filter applied to its own `τ_1`, not with `τ_1`
//!   itself, which would ignore the estimate's lag of `1/g` (at modes near `g` that lag is
//!   as large as the flexible motion). A second input matrix carries an unknown torque on
//!   every mass (`B_w`, column `c` = `1/J_c` on `θ̈_c`, zero on `z`) for the Kalman design.
//! * **PID derivative filter**, input `θ̂`, output `ė`: `ż = g_d(θ̂ − z)`, `ė = −g_d(θ̂ − z)`.
//! * **Rigid-motion estimator** (docs/THEORY.md §4.4), input `τ̂`, outputs `(Θ̂, Θ̂̇)`: the double
//!   integrator `Θ̈ = τ̂ / Σ_c J_c`.

use nalgebra::{DMatrix, DVector};
use plantc_dsl::ir::{Chain, DisturbanceObserver, ReactionTorqueObserver};

use crate::discretize::ContinuousSystem;

/// The disturbance observer's filter, inputs `(i, ω)`, output `d̂`.
pub fn disturbance_observer(observer: &DisturbanceObserver) -> ContinuousSystem {
    let g = observer.bandwidth;
    let inertia = observer.nominal_inertia;
    ContinuousSystem {
        a: DMatrix::from_element(1, 1, -g),
        b: DMatrix::from_row_slice(
            1,
            2,
            &[g * observer.nominal_torque_constant, g * g * inertia],
        ),
        c: DMatrix::from_element(1, 1, 1.0),
        d: DMatrix::from_row_slice(1, 2, &[0.0, -g * inertia]),
    }
}

/// The reaction-torque observer's filter, inputs `(i, ω, f̂(ω))`, output `τ̂`.
pub fn reaction_torque_observer(observer: &ReactionTorqueObserver) -> ContinuousSystem {
    let g = observer.bandwidth;
    let inertia = observer.inertia;
    ContinuousSystem {
        a: DMatrix::from_element(1, 1, -g),
        b: DMatrix::from_row_slice(1, 3, &[g * observer.torque_constant, g * g * inertia, -g]),
        c: DMatrix::from_element(1, 1, 1.0),
        d: DMatrix::from_row_slice(1, 3, &[0.0, -g * inertia, 0.0]),
    }
}

/// The reaction-torque observer's friction-velocity filter `g/(s + g)`, input `ω`, output the
/// velocity `ω_f` its friction is evaluated at.
pub fn friction_velocity_filter(observer: &ReactionTorqueObserver) -> ContinuousSystem {
    let g = observer.bandwidth;
    ContinuousSystem {
        a: DMatrix::from_element(1, 1, -g),
        b: DMatrix::from_element(1, 1, g),
        c: DMatrix::from_element(1, 1, 1.0),
        d: DMatrix::zeros(1, 1),
    }
}

/// A signal of the recursive observer as a linear function of its states and its two inputs.
#[derive(Debug, Clone)]
struct Signal {
    states: DVector<f64>,
    inputs: [f64; 2],
}

impl Signal {
    fn zero(n_states: usize) -> Self {
        Signal {
            states: DVector::zeros(n_states),
            inputs: [0.0; 2],
        }
    }

    fn state(n_states: usize, index: usize) -> Self {
        let mut signal = Self::zero(n_states);
        signal.states[index] = 1.0;
        signal
    }

    fn input(n_states: usize, index: usize) -> Self {
        let mut signal = Self::zero(n_states);
        signal.inputs[index] = 1.0;
        signal
    }

    fn scaled(&self, factor: f64) -> Self {
        Signal {
            states: &self.states * factor,
            inputs: [self.inputs[0] * factor, self.inputs[1] * factor],
        }
    }

    fn minus(&self, other: &Signal) -> Self {
        Signal {
            states: &self.states - &other.states,
            inputs: [
                self.inputs[0] - other.inputs[0],
                self.inputs[1] - other.inputs[1],
            ],
        }
    }
}

/// Number of states of the recursive position observer of `chain`.
pub fn recursive_observer_state_count(chain: &Chain) -> usize {
    let deflection_states = chain
        .couplings
        .iter()
        .filter(|coupling| coupling.damping > 0.0)
        .count();
    deflection_states + 2 * chain.masses.len().saturating_sub(1)
}

/// The recursive position observer, inputs `(θ_m, τ̂)`, outputs `θ̂_1 … θ̂_n`.
pub fn recursive_position_observer(chain: &Chain, derivative_bandwidth: f64) -> ContinuousSystem {
    let n_states = recursive_observer_state_count(chain);
    let n_masses = chain.masses.len();
    let g = derivative_bandwidth;
    let mut a = DMatrix::<f64>::zeros(n_states, n_states);
    let mut b = DMatrix::<f64>::zeros(n_states, 2);
    let mut c = DMatrix::<f64>::zeros(n_masses, n_states);
    let mut d = DMatrix::<f64>::zeros(n_masses, 2);
    let mut set_derivative = |index: usize, derivative: &Signal| {
        a.row_mut(index).copy_from(&derivative.states.transpose());
        b[(index, 0)] = derivative.inputs[0];
        b[(index, 1)] = derivative.inputs[1];
    };

    let mut next_state = 0;
    let mut previous_position = Signal::input(n_states, 0);
    let mut torque = Signal::input(n_states, 1);
    for (mass_index, (mass, coupling)) in chain.masses.iter().zip(&chain.couplings).enumerate() {
        let deflection = if coupling.damping > 0.0 {
            let index = next_state;
            next_state += 1;
            let deflection = Signal::state(n_states, index);
            let rate = torque
                .minus(&deflection.scaled(coupling.stiffness))
                .scaled(1.0 / coupling.damping);
            set_derivative(index, &rate);
            deflection
        } else {
            torque.scaled(1.0 / coupling.stiffness)
        };
        let position = previous_position.minus(&deflection);
        c.row_mut(mass_index)
            .copy_from(&position.states.transpose());
        d[(mass_index, 0)] = position.inputs[0];
        d[(mass_index, 1)] = position.inputs[1];
        if mass_index + 1 < n_masses {
            let (first, second) = (next_state, next_state + 1);
            next_state += 2;
            let velocity = position.minus(&Signal::state(n_states, first)).scaled(g);
            set_derivative(first, &velocity);
            let acceleration = velocity.minus(&Signal::state(n_states, second)).scaled(g);
            set_derivative(second, &acceleration);
            torque = torque.minus(&acceleration.scaled(mass.inertia));
        }
        previous_position = position;
    }
    ContinuousSystem { a, b, c, d }
}

/// The model observer's plant: `(A, B, C, D)` with the filtered shaft torque `z` as the only
/// output, and the process-noise input matrix `B_w`; `filter_bandwidth` is the
/// reaction-torque observer's `g`.
pub fn model_observer_plant(
    chain: &Chain,
    filter_bandwidth: f64,
) -> (ContinuousSystem, DMatrix<f64>) {
    let n = chain.masses.len();
    let n_states = 2 * n + 1;
    let filter = 2 * n;
    let mut a = DMatrix::<f64>::zeros(n_states, n_states);
    let mut b = DMatrix::<f64>::zeros(n_states, 2);
    let mut noise = DMatrix::<f64>::zeros(n_states, n);
    for mass_index in 0..n {
        a[(mass_index, n + mass_index)] = 1.0;
        let inverse_inertia = 1.0 / chain.masses[mass_index].inertia;
        noise[(n + mass_index, mass_index)] = inverse_inertia;
        // Coupling `mass_index` pulls this mass towards its inner neighbour (the rotor input
        // for the first mass); coupling `mass_index + 1` towards its outer neighbour.
        let inner = &chain.couplings[mass_index];
        let row = n + mass_index;
        a[(row, mass_index)] -= inner.stiffness * inverse_inertia;
        a[(row, n + mass_index)] -= inner.damping * inverse_inertia;
        if mass_index == 0 {
            b[(row, 0)] += inner.stiffness * inverse_inertia;
            b[(row, 1)] += inner.damping * inverse_inertia;
        } else {
            a[(row, mass_index - 1)] += inner.stiffness * inverse_inertia;
            a[(row, n + mass_index - 1)] += inner.damping * inverse_inertia;
        }
        if let Some(outer) = chain
            .couplings
            .get(mass_index + 1)
            .filter(|_| mass_index + 1 < n)
        {
            a[(row, mass_index)] -= outer.stiffness * inverse_inertia;
            a[(row, n + mass_index)] -= outer.damping * inverse_inertia;
            a[(row, mass_index + 1)] += outer.stiffness * inverse_inertia;
            a[(row, n + mass_index + 1)] += outer.damping * inverse_inertia;
        }
    }
    // ż = g (τ_1 − z), τ_1 = k_1 (θ_m − θ_1) + B_1 (θ̇_m − θ̇_1).
    let first = &chain.couplings[0];
    let g = filter_bandwidth;
    a[(filter, 0)] = -g * first.stiffness;
    a[(filter, n)] = -g * first.damping;
    a[(filter, filter)] = -g;
    b[(filter, 0)] = g * first.stiffness;
    b[(filter, 1)] = g * first.damping;
    let mut c = DMatrix::<f64>::zeros(1, n_states);
    c[(0, filter)] = 1.0;
    let d = DMatrix::zeros(1, 2);
    (ContinuousSystem { a, b, c, d }, noise)
}

/// The PID's derivative filter, input `θ̂`, output `ė`.
pub fn pid_derivative_filter(derivative_bandwidth: f64) -> ContinuousSystem {
    let g = derivative_bandwidth;
    ContinuousSystem {
        a: DMatrix::from_element(1, 1, -g),
        b: DMatrix::from_element(1, 1, g),
        c: DMatrix::from_element(1, 1, g),
        d: DMatrix::from_element(1, 1, -g),
    }
}

/// The rigid-motion double integrator, input `τ̂`, outputs `(Θ̂, Θ̂̇)`.
pub fn rigid_motion(total_inertia: f64) -> ContinuousSystem {
    ContinuousSystem {
        a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
        b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / total_inertia]),
        c: DMatrix::identity(2, 2),
        d: DMatrix::zeros(2, 1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chain::test_models::three_inertia_chain;
    use approx::assert_relative_eq;

    /// Static gain `−C A⁻¹ B + D` of a system with invertible `A`.
    fn dc_gain(system: &ContinuousSystem) -> DMatrix<f64> {
        let inverse = system.a.clone().try_inverse().expect("invertible");
        &system.d - &system.c * inverse * &system.b
    }

    #[test]
    fn recursive_observer_at_rest_gives_static_deflections() {
        // At DC the filtered derivatives vanish, so every coupling carries τ̂ and
        // θ_c = θ_m − τ̂ Σ_{j≤c} 1/k_j.
        let chain = three_inertia_chain();
        let system = recursive_position_observer(&chain, 2000.0);
        assert_eq!(system.a.nrows(), 3 + 4);
        let gain = dc_gain(&system);
        let mut compliance = 0.0;
        for (mass_index, coupling) in chain.couplings.iter().enumerate() {
            compliance += 1.0 / coupling.stiffness;
            assert_relative_eq!(gain[(mass_index, 0)], 1.0, max_relative = 1e-9);
            assert_relative_eq!(gain[(mass_index, 1)], -compliance, max_relative = 1e-9);
        }
    }

    #[test]
    fn recursive_observer_is_block_lower_triangular() {
        let system = recursive_position_observer(&three_inertia_chain(), 2000.0);
        for row in 0..system.a.nrows() {
            for column in row + 1..system.a.ncols() {
                assert_eq!(system.a[(row, column)], 0.0, "A[{row}][{column}]");
            }
        }
    }

    #[test]
    fn model_plant_conserves_momentum_and_filters_the_first_coupling() {
        // With the rotor clamped at the origin the only external torque is τ_1, so
        // Σ J_c θ̈_c = τ_1: the inertia-weighted sum of the acceleration rows equals the
        // filter row divided by g (ż = g τ_1 − g z).
        let chain = three_inertia_chain();
        let g = 100.0;
        let (plant, noise) = model_observer_plant(&chain, g);
        let n = chain.masses.len();
        assert_eq!(plant.a.nrows(), 2 * n + 1);
        for column in 0..2 * n {
            let weighted: f64 = (0..n)
                .map(|mass| chain.masses[mass].inertia * plant.a[(n + mass, column)])
                .sum();
            assert_relative_eq!(weighted, plant.a[(2 * n, column)] / g, epsilon = 1e-12);
        }
        assert_relative_eq!(plant.a[(2 * n, 2 * n)], -g);
        assert_eq!(plant.c[(0, 2 * n)], 1.0);
        assert_eq!(plant.d.iter().filter(|value| **value != 0.0).count(), 0);
        assert_relative_eq!(noise[(n, 0)] * chain.masses[0].inertia, 1.0);
        assert_eq!(
            noise
                .row(2 * n)
                .iter()
                .filter(|value| **value != 0.0)
                .count(),
            0
        );
    }

    #[test]
    fn model_plant_rigid_motion_is_an_equilibrium() {
        // All masses at the rotor's position and speed: no spring or damper is loaded, so the
        // shaft torque and its filtered value stay at zero.
        let chain = three_inertia_chain();
        let (plant, _) = model_observer_plant(&chain, 100.0);
        let n = chain.masses.len();
        let mut state = DVector::<f64>::zeros(2 * n + 1);
        for mass in 0..n {
            state[mass] = 0.7;
            state[n + mass] = -1.3;
        }
        let input = DVector::from_row_slice(&[0.7, -1.3]);
        let derivative = &plant.a * &state + &plant.b * &input;
        for row in n..=2 * n {
            assert_relative_eq!(derivative[row], 0.0, epsilon = 1e-9);
        }
        let measurement = &plant.c * &state + &plant.d * &input;
        assert_relative_eq!(measurement[0], 0.0, epsilon = 1e-12);
    }
}
