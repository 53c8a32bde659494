//! The chain plant `M θ̈ + C θ̇ + K θ = b i − e₀ f(θ̇₀) + τ_ext(t)` as an ODE.
//!
//! In: an [`ir::Chain`]. Out: [`ChainPlant`], the matrices of the equation above, and
//! [`ChainDynamics`], the [`OdeSystem`] for one control period with the current held.
//!
//! Nodes `0..=n`: node 0 is the rotor, node `j + 1` is `masses[j]`; coupling `c` of the IR
//! (`couplings[c]`) joins node `c` to node `c + 1` and carries
//! `τ_{c+1} = B(θ̇_c − θ̇_{c+1}) + k(θ_c − θ_{c+1})` (docs/THEORY.md §1.1 numbers couplings from 1).
//!
//! * `M = diag(J_m, J_1, …, J_n)`;
//! * `K`, `C` tridiagonal: each coupling adds `[[k, −k], [−k, k]]` (resp. `B`) on its two nodes;
//! * `b = k_t e₀`, with the current first saturated: `i = clamp(i_cmd, −i_max, i_max)`;
//! * rotor friction `f(ω) = D ω + F_c · clamp(ω / v_s, −1, 1) + table(ω)` acts on node 0 only.
//!   The Coulomb term is the IR's linear ramp through zero (full level at `|ω| = v_s`, the
//!   model's `coulomb_smoothing`), not `sign(ω)`: the right-hand side stays Lipschitz, so the
//!   integrators converge at their nominal order and a resting rotor does not chatter;
//! * `τ_ext` are optional external torques, functions of time, on any node, positive in the
//!   direction of positive `θ` (a load opposing motion is a negative external torque).
//!
//! State vector `x = (θ₀, …, θ_n, θ̇₀, …, θ̇_n)`, length `2(n + 1)`. Because `M` is diagonal,
//! `θ̈ = M⁻¹(…)` is a division per node. Energy `E = ½ θ̇ᵀ M θ̇ + ½ θᵀ K θ` is conserved when
//! `C = 0`, friction is zero, and no current or external torque acts.

use nalgebra::{DMatrix, DVector};
use plantc_dsl::ir;

use crate::friction::friction_torque;
use crate::integrate::OdeSystem;

/// An external torque on one node: `torque(t)` in N·m.
pub struct ExternalTorque {
    /// Node index: 0 for the rotor, `j + 1` for `masses[j]`.
    pub node: usize,
    /// Torque as a function of time, N·m.
    pub torque: Box<dyn Fn(f64) -> f64 + Send + Sync>,
}

impl std::fmt::Debug for ExternalTorque {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter
            .debug_struct("ExternalTorque")
            .field("node", &self.node)
            .finish_non_exhaustive()
    }
}

/// The chain's equation of motion in matrix form.
#[derive(Debug)]
pub struct ChainPlant {
    /// Node inertias `diag(M)`, kg·m².
    pub inertias: DVector<f64>,
    /// Stiffness matrix `K`, N·m/rad.
    pub stiffness: DMatrix<f64>,
    /// Damping matrix `C`, N·m·s/rad.
    pub damping: DMatrix<f64>,
    /// Torque constant `k_t` (the only non-zero entry of `b`), N·m/A.
    pub torque_constant: f64,
    /// Current limit, A (may be infinite).
    pub current_limit: f64,
    /// Rotor friction.
    pub friction: ir::Friction,
    /// External torques.
    pub external_torques: Vec<ExternalTorque>,
}

impl ChainPlant {
    /// The plant of `chain`, with no external torque.
    pub fn new(chain: &ir::Chain) -> Self {
        let node_count = chain.masses.len() + 1;
        let mut inertias = DVector::zeros(node_count);
        inertias[0] = chain.actuator.inertia;
        for (index, mass) in chain.masses.iter().enumerate() {
            inertias[index + 1] = mass.inertia;
        }
        let mut stiffness = DMatrix::zeros(node_count, node_count);
        let mut damping = DMatrix::zeros(node_count, node_count);
        for (index, coupling) in chain.couplings.iter().enumerate() {
            for (matrix, value) in [
                (&mut stiffness, coupling.stiffness),
                (&mut damping, coupling.damping),
            ] {
                matrix[(index, index)] += value;
                matrix[(index + 1, index + 1)] += value;
                matrix[(index, index + 1)] -= value;
                matrix[(index + 1, index)] -= value;
            }
        }
        ChainPlant {
            inertias,
            stiffness,
            damping,
            torque_constant: chain.actuator.torque_constant,
            current_limit: chain.actuator.current_limit,
            friction: chain.actuator.friction.clone(),
            external_torques: Vec::new(),
        }
    }

    /// The same plant with every coupling removed (stiffness and damping zero): the rotor runs
    /// free and the masses stay where they are, as when the drive is uncoupled from its load.
    pub fn decoupled(mut self) -> Self {
        self.stiffness.fill(0.0);
        self.damping.fill(0.0);
        self
    }

    /// Number of nodes `n + 1` (rotor included).
    pub fn node_count(&self) -> usize {
        self.inertias.len()
    }

    /// Length of the state vector, `2(n + 1)`.
    pub fn state_dimension(&self) -> usize {
        2 * self.node_count()
    }

    /// The current that actually flows for a command: clamped to the limit.
    pub fn saturate(&self, current_command: f64) -> f64 {
        current_command.clamp(-self.current_limit, self.current_limit)
    }

    /// The sum of the external torques on `node` at `time`, N·m.
    pub fn external_torque(&self, node: usize, time: f64) -> f64 {
        self.external_torques
            .iter()
            .filter(|external| external.node == node)
            .map(|external| (external.torque)(time))
            .sum()
    }

    /// Torque carried by IR coupling `coupling` (between nodes `coupling` and `coupling + 1`).
    /// `coupling_torque(state, 0)` is the reaction torque `τ_reac = τ_1`.
    pub fn coupling_torque(&self, state: &DVector<f64>, coupling: usize) -> f64 {
        let nodes = self.node_count();
        let stiffness = -self.stiffness[(coupling, coupling + 1)];
        let damping = -self.damping[(coupling, coupling + 1)];
        stiffness * (state[coupling] - state[coupling + 1])
            + damping * (state[nodes + coupling] - state[nodes + coupling + 1])
    }

    /// The rotor's total disturbance `d = k_to i − J_mo θ̈_m` (docs/THEORY.md §3.1) for the
    /// nominal inertia `J_mo` and torque constant `k_to`, with `θ̈_m` the rotor's acceleration
    /// at `state` and `time` while `current` flows, N·m. With the plant's own values it is
    /// `τ_reac + f(ω_m) − τ_ext,0`.
    pub fn disturbance(
        &self,
        state: &DVector<f64>,
        time: f64,
        current: f64,
        (nominal_inertia, nominal_torque_constant): (f64, f64),
    ) -> f64 {
        let load = self.coupling_torque(state, 0)
            + friction_torque(&self.friction, state[self.node_count()])
            - self.external_torque(0, time);
        let acceleration = (self.torque_constant * current - load) / self.inertias[0];
        nominal_torque_constant * current - nominal_inertia * acceleration
    }

    /// Mechanical energy `½ θ̇ᵀ M θ̇ + ½ θᵀ K θ`, J.
    pub fn energy(&self, state: &DVector<f64>) -> f64 {
        let nodes = self.node_count();
        let positions = state.rows(0, nodes);
        let velocities = state.rows(nodes, nodes);
        let kinetic: f64 = velocities
            .iter()
            .zip(self.inertias.iter())
            .map(|(v, j)| 0.5 * j * v * v)
            .sum();
        let potential = 0.5 * (positions.transpose() * &self.stiffness * positions)[(0, 0)];
        kinetic + potential
    }

    /// Inertia-weighted centre `Θ = Σ_{j≥1} J_j θ_j / Σ_{j≥1} J_j` of the masses (rotor
    /// excluded), the quantity the rigid-motion estimator estimates (docs/THEORY.md §4.4).
    pub fn rigid_position(&self, state: &DVector<f64>) -> f64 {
        let nodes = self.node_count();
        let total: f64 = self.inertias.rows(1, nodes - 1).sum();
        (1..nodes)
            .map(|node| self.inertias[node] * state[node])
            .sum::<f64>()
            / total
    }

    /// Undamped natural frequencies `ω` of `K v = ω² M v`, rad/s, ascending; the first is
    /// the rigid mode (0 up to rounding). Computed as the eigenvalues of the symmetric
    /// `M^{−1/2} K M^{−1/2}`.
    pub fn natural_frequencies(&self) -> Vec<f64> {
        let inverse_sqrt = DMatrix::from_diagonal(&self.inertias.map(|j| 1.0 / j.sqrt()));
        let symmetric = &inverse_sqrt * &self.stiffness * &inverse_sqrt;
        // The front end rejects a chain whose modes cannot be computed, so a checked model
        // always has them; an unchecked one gets none rather than a hang.
        let mut frequencies: Vec<f64> = plantc_dsl::numeric::symmetric_eigen(symmetric)
            .map(|eigen| {
                eigen
                    .eigenvalues
                    .iter()
                    .map(|l| l.max(0.0).sqrt())
                    .collect()
            })
            .unwrap_or_default();
        frequencies.sort_by(f64::total_cmp);
        frequencies
    }

    /// The fastest rate of the plant's dynamics, rad/s: the highest natural frequency, the
    /// largest damping rate `C_jj / J_j`, and the rotor friction's slope over its inertia
    /// (`(D + F_c / v_s) / J_m`, the Coulomb ramp is a stiff term of the ODE).
    pub fn fastest_rate(&self) -> f64 {
        let modes = self.natural_frequencies().last().copied().unwrap_or(0.0);
        let damping = (0..self.node_count())
            .map(|node| self.damping[(node, node)] / self.inertias[node])
            .fold(0.0, f64::max);
        let friction = &self.friction;
        let ramp = if friction.coulomb_smoothing_velocity > 0.0 {
            friction.coulomb.abs() / friction.coulomb_smoothing_velocity
        } else {
            0.0
        };
        let friction = (friction.viscous.abs() + ramp) / self.inertias[0];
        modes.max(damping).max(friction)
    }

    /// The most the plant's motion can reach within `duration` from rest, when no node takes
    /// more than `external_peaks[node]` N·m of external torque (see [`MotionBounds`]).
    pub fn motion_bounds(&self, duration: f64, external_peaks: &[f64]) -> MotionBounds {
        let nodes = self.node_count();
        let table_peak = self.friction.table.as_ref().map_or(0.0, |table| {
            table
                .torque
                .iter()
                .fold(0.0, |peak: f64, t| peak.max(t.abs()))
        });
        let motor_torque = self.torque_constant.abs() * self.current_limit;
        // d√E/dt ≤ Σ_j τ_j / √(2 J_j), with τ_j the largest torque that can feed node j.
        let feed = |node: usize| {
            let external = external_peaks.get(node).copied().unwrap_or(0.0);
            if node == 0 {
                motor_torque + table_peak + external
            } else {
                external
            }
        };
        let energy_root_rate: f64 = (0..nodes)
            .map(|node| feed(node) / (2.0 * self.inertias[node]).sqrt())
            .sum();
        let energy_root = energy_root_rate * duration;
        let velocity: Vec<f64> = (0..nodes)
            .map(|node| (2.0 / self.inertias[node]).sqrt() * energy_root)
            .collect();
        let angle = velocity.iter().map(|v| 0.5 * v * duration).collect();
        let coupling_torque: Vec<f64> = (0..nodes - 1)
            .map(|coupling| {
                let stiffness = -self.stiffness[(coupling, coupling + 1)];
                let damping = -self.damping[(coupling, coupling + 1)];
                (2.0 * stiffness.abs()).sqrt() * energy_root
                    + damping.abs() * (velocity[coupling] + velocity[coupling + 1])
            })
            .collect();
        let disturbance = coupling_torque.first().copied().unwrap_or(0.0)
            + self.friction.viscous.abs() * velocity[0]
            + self.friction.coulomb.abs()
            + table_peak
            + external_peaks.first().copied().unwrap_or(0.0);
        MotionBounds {
            angle,
            velocity,
            coupling_torque,
            disturbance,
            motor_torque,
        }
    }

    /// The ODE for one period with the (already saturated) current `current` held.
    pub fn dynamics(&self, current: f64) -> ChainDynamics<'_> {
        ChainDynamics {
            plant: self,
            current,
        }
    }

    /// Writes `θ̈` for `state` at `time` with current `current` into `accelerations`.
    fn accelerations(
        &self,
        time: f64,
        state: &DVector<f64>,
        current: f64,
        accelerations: &mut [f64],
    ) {
        let nodes = self.node_count();
        let positions = state.rows(0, nodes);
        let velocities = state.rows(nodes, nodes);
        for (node, acceleration) in accelerations.iter_mut().enumerate().take(nodes) {
            let mut torque = 0.0;
            // K and C are tridiagonal; only the neighbours contribute.
            let first = node.saturating_sub(1);
            let last = (node + 1).min(nodes - 1);
            for other in first..=last {
                torque -= self.stiffness[(node, other)] * positions[other]
                    + self.damping[(node, other)] * velocities[other];
            }
            *acceleration = torque;
        }
        accelerations[0] +=
            self.torque_constant * current - friction_torque(&self.friction, velocities[0]);
        for (node, acceleration) in accelerations.iter_mut().enumerate().take(nodes) {
            *acceleration += self.external_torque(node, time);
        }
        for (acceleration, inertia) in accelerations.iter_mut().zip(self.inertias.iter()) {
            *acceleration /= inertia;
        }
    }
}

/// Bounds on the motion of a chain started at rest, from its energy.
///
/// With `E = ½ θ̇ᵀ M θ̇ + ½ θᵀ K θ`, damping and the viscous and Coulomb friction only remove
/// energy, so `dE/dt ≤ Σ_j τ_j |θ̇_j| ≤ Σ_j τ_j √(2E / J_j)`, where `τ_j` bounds the torque fed
/// into node `j`: the motor's `k_t i_max` plus the largest friction-table torque on the
/// rotor, and the external torques. Hence `√E(t) ≤ c t` with `c = Σ_j τ_j / √(2 J_j)`, and
/// over a run of duration `T`: `|θ̇_j| ≤ √(2/J_j) c T`, `|θ_j| ≤ √(2/J_j) c T²/2`, and a
/// coupling of stiffness `k` and damping `B` between nodes `a`, `b` carries at most
/// `√(2k) c T + B (|θ̇_a|max + |θ̇_b|max)`. An infinite current limit gives infinite bounds
/// (then only finiteness is checked).
#[derive(Debug, Clone, PartialEq)]
pub struct MotionBounds {
    /// Per node (rotor first), rad.
    pub angle: Vec<f64>,
    /// Per node, rad/s.
    pub velocity: Vec<f64>,
    /// Per coupling (the first is the reaction torque), N·m.
    pub coupling_torque: Vec<f64>,
    /// The rotor's disturbance `τ_reac + f(ω_m) − τ_ext,0`, N·m.
    pub disturbance: f64,
    /// The motor's peak torque `k_t i_max`, N·m.
    pub motor_torque: f64,
}

/// [`ChainPlant`] with a held current: the ODE integrated over one control period.
#[derive(Debug)]
pub struct ChainDynamics<'a> {
    plant: &'a ChainPlant,
    current: f64,
}

impl OdeSystem for ChainDynamics<'_> {
    fn derivative(&self, time: f64, state: &DVector<f64>, derivative: &mut DVector<f64>) {
        let nodes = self.plant.node_count();
        for node in 0..nodes {
            derivative[node] = state[nodes + node];
        }
        let accelerations = &mut derivative.as_mut_slice()[nodes..];
        self.plant
            .accelerations(time, state, self.current, accelerations);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_mass_chain() -> ir::Chain {
        ir::Chain {
            actuator: ir::Actuator {
                name: "motor".into(),
                inertia: 2.0,
                torque_constant: 0.5,
                back_emf_constant: None,
                friction: ir::Friction::NONE,
                current_limit: 4.0,
                encoder_counts: plantc_dsl::ir::DEFAULT_CHAIN_ENCODER_COUNTS,
                current_noise_rms: plantc_dsl::ir::DEFAULT_CURRENT_NOISE_RMS,
            },
            masses: vec![
                ir::Mass {
                    name: "a".into(),
                    inertia: 1.0,
                },
                ir::Mass {
                    name: "b".into(),
                    inertia: 3.0,
                },
            ],
            couplings: vec![
                ir::Coupling {
                    stiffness: 10.0,
                    damping: 0.1,
                },
                ir::Coupling {
                    stiffness: 20.0,
                    damping: 0.2,
                },
            ],
            output: ir::MassId(1),
            observers: ir::ChainObservers {
                disturbance: None,
                reaction_torque: None,
                position: None,
                model: None,
            },
            pid: None,
        }
    }

    #[test]
    fn derivative_matches_the_node_equations() {
        let plant = ChainPlant::new(&two_mass_chain());
        let state = DVector::from_vec(vec![0.3, 0.1, -0.2, 1.0, -0.5, 0.25]);
        let mut derivative = DVector::zeros(6);
        plant
            .dynamics(plant.saturate(10.0))
            .derivative(0.0, &state, &mut derivative);
        let tau_1 = 10.0 * (0.3 - 0.1) + 0.1 * (1.0 + 0.5);
        let tau_2 = 20.0 * (0.1 + 0.2) + 0.2 * (-0.5 - 0.25);
        assert_eq!(plant.coupling_torque(&state, 0), tau_1);
        assert!((plant.coupling_torque(&state, 1) - tau_2).abs() < 1e-15);
        // The command of 10 A saturates at 4 A.
        assert!((derivative[3] - (0.5 * 4.0 - tau_1) / 2.0).abs() < 1e-14);
        assert!((derivative[4] - (tau_1 - tau_2) / 1.0).abs() < 1e-14);
        assert!((derivative[5] - tau_2 / 3.0).abs() < 1e-14);
        assert_eq!(&derivative.as_slice()[..3], &[1.0, -0.5, 0.25]);
    }

    #[test]
    fn the_disturbance_is_the_nominal_current_torque_minus_the_nominal_inertia_torque() {
        let plant = ChainPlant::new(&two_mass_chain());
        let state = DVector::from_vec(vec![0.3, 0.1, -0.2, 1.0, -0.5, 0.25]);
        let current = 1.5;
        let mut derivative = DVector::zeros(6);
        plant
            .dynamics(current)
            .derivative(0.0, &state, &mut derivative);
        let tau_1 = plant.coupling_torque(&state, 0);
        // The plant's own values (J_m = 2, k_t = 0.5): d is the rotor's load alone.
        assert!((plant.disturbance(&state, 0.0, current, (2.0, 0.5)) - tau_1).abs() < 1e-14);
        // Other nominal values: d = k_to i − J_mo θ̈_m, with the acceleration the ODE integrates.
        let (inertia, torque_constant) = (6.0, 0.45);
        let expected = torque_constant * current - inertia * derivative[3];
        let actual = plant.disturbance(&state, 0.0, current, (inertia, torque_constant));
        assert!((actual - expected).abs() < 1e-14, "{actual} vs {expected}");
    }

    #[test]
    fn rigid_position_is_inertia_weighted() {
        let plant = ChainPlant::new(&two_mass_chain());
        let state = DVector::from_vec(vec![9.0, 1.0, 2.0, 0.0, 0.0, 0.0]);
        assert!((plant.rigid_position(&state) - (1.0 + 6.0) / 4.0).abs() < 1e-15);
    }
}
