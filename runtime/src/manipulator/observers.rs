//! Reference per-joint observers: the disturbance observer (DOB) and the torque estimator
//! (reaction-torque observer with the interactive torque, MATH.md §3, paper 2 eq 10).
//!
//! In: per sample `k`, the measured joint positions `q[k]`, velocities `q̇[k]` and motor
//! currents `I[k]`. Out: the disturbance estimate `τ̂_dis[k]` and the external-torque estimate
//! `τ̂_ext[k]`, one per joint. Each block is a [`FirstOrderBlock`] discretised by the model's
//! method (ZOH or Tustin), state zero after `new`/`reset`.
//!
//! Per joint `i`, with the nominal values `J_n = motor.nominal_inertia`,
//! `K_tn = motor.nominal_torque_constant` and the bandwidth `g` of that observer:
//!
//! # Disturbance observer (ARCHITECTURE.md "Discrete-time conventions")
//!
//! ```text
//! u = K_tn I + g J_n q̇,   ẋ = −g x + g u,   τ̂_dis = x − g J_n q̇
//! ```
//!
//! so `τ̂_dis = LPF_g(K_tn I − J_n q̈)` in continuous time: it estimates
//! `τ_dis = K_tn I − J_n q̈` (everything that is not the nominal joint inertia).
//!
//! # Torque estimator, exact discrete definition
//!
//! Bandwidth `g = observers.reaction_torque.bandwidth[i]`. At sample `k`:
//!
//! 1. Acceleration estimate, the pseudo-derivative `s g/(s + g)` of the measured velocity,
//!    one block per joint: `ẋ_a = −g x_a + g q̇`, `q̈̂ = −g x_a + g q̇`
//!    (ZOH: `q̈̂[k] = g (q̇[k] − x_a[k])`, `x_a[k+1] = e^{−gTs} x_a[k] + (1 − e^{−gTs}) q̇[k]`).
//! 2. Interactive torque with the model: `τ̂_int = interactive_torque(q[k], q̇[k], q̈̂[k])`
//!    (all joints' `q̈̂`).
//! 3. Model input `v_i = K_tn I_i − τ̂_int,i − (M_ii(q[k]) − J_n) q̈̂_i − f_i(q̇_i[k])`.
//! 4. Filter: `u = v + g J_n q̇`, `ẋ = −g x + g u`, `τ̂_ext = x − g J_n q̇`.
//!
//! In continuous time
//! `τ̂_ext = LPF_g(K_tn I + g J_n q̇ − τ̂_int − (M_ii − J_n) q̈̂ − f(q̇)) − g J_n q̇`, MATH.md §3.
//! With `τ_ext` the load the environment puts on the joint (`M q̈ + C q̇ + g + τ_f + τ_ext =
//! K_t I`), `τ̂_ext → τ_ext` when the model is exact: for a wrench `F_env` that the
//! environment exerts on the tool, `τ_ext = −Jᵀ F_env = Jᵀ F_robot` where `F_robot` is the
//! force the robot exerts on the environment.

use nalgebra::DVector;
use plantc_dsl::ir::{Discretization, JointObserver};

use super::Arm;
use super::discrete::FirstOrderBlock;

/// The per-joint disturbance observers.
#[derive(Debug, Clone, PartialEq)]
pub struct DisturbanceObserver {
    filters: Vec<FirstOrderBlock>,
}

fn nominal(arm: &Arm, joint_idx: usize) -> (f64, f64) {
    let motor = &arm.joints()[joint_idx].motor;
    (motor.nominal_inertia, motor.nominal_torque_constant)
}

/// The filter `u = v + g J_n q̇`, `ẋ = −g x + g u`, `y = x − g J_n q̇` with inputs `[v, q̇]`.
fn observer_filter(
    bandwidth: f64,
    nominal_inertia: f64,
    sample_time: f64,
    discretization: Discretization,
) -> FirstOrderBlock {
    let velocity_gain = bandwidth * nominal_inertia;
    FirstOrderBlock::new(
        bandwidth,
        &[bandwidth, bandwidth * velocity_gain],
        1.0,
        &[0.0, -velocity_gain],
        sample_time,
        discretization,
    )
}

impl DisturbanceObserver {
    /// One observer per joint with the bandwidths of `observer`.
    pub fn new(
        arm: &Arm,
        observer: &JointObserver,
        sample_time: f64,
        discretization: Discretization,
    ) -> Self {
        let filters = (0..arm.dof())
            .map(|joint_idx| {
                let (nominal_inertia, _) = nominal(arm, joint_idx);
                observer_filter(
                    observer.bandwidth[joint_idx],
                    nominal_inertia,
                    sample_time,
                    discretization,
                )
            })
            .collect();
        DisturbanceObserver { filters }
    }

    /// `τ̂_dis[k]` from the measured currents and velocities of sample `k`.
    pub fn step(&mut self, arm: &Arm, currents: &[f64], velocities: &[f64]) -> DVector<f64> {
        DVector::from_fn(self.filters.len(), |joint_idx, _| {
            let (_, nominal_torque_constant) = nominal(arm, joint_idx);
            self.filters[joint_idx].step(&[
                nominal_torque_constant * currents[joint_idx],
                velocities[joint_idx],
            ])
        })
    }

    /// Zero every state.
    pub fn reset(&mut self) {
        self.filters.iter_mut().for_each(FirstOrderBlock::reset);
    }
}

/// What the torque estimator reports at one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueEstimate {
    /// External (reaction) torque estimate `τ̂_ext`, N·m (N).
    pub external_torque: DVector<f64>,
    /// Acceleration estimate `q̈̂`, rad/s² (m/s²).
    pub acceleration: DVector<f64>,
    /// Interactive torque `τ̂_int` evaluated with `q̈̂`, N·m (N).
    pub interactive_torque: DVector<f64>,
}

/// The per-joint torque estimators (reaction-torque observers with the interactive torque).
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueEstimator {
    filters: Vec<FirstOrderBlock>,
    differentiators: Vec<FirstOrderBlock>,
}

impl TorqueEstimator {
    /// One estimator per joint with the bandwidths of `observer`.
    pub fn new(
        arm: &Arm,
        observer: &JointObserver,
        sample_time: f64,
        discretization: Discretization,
    ) -> Self {
        let mut filters = Vec::with_capacity(arm.dof());
        let mut differentiators = Vec::with_capacity(arm.dof());
        for joint_idx in 0..arm.dof() {
            let bandwidth = observer.bandwidth[joint_idx];
            let (nominal_inertia, _) = nominal(arm, joint_idx);
            filters.push(observer_filter(
                bandwidth,
                nominal_inertia,
                sample_time,
                discretization,
            ));
            differentiators.push(FirstOrderBlock::new(
                bandwidth,
                &[bandwidth],
                -bandwidth,
                &[bandwidth],
                sample_time,
                discretization,
            ));
        }
        TorqueEstimator {
            filters,
            differentiators,
        }
    }

    /// The estimate at sample `k` (definition in the module docs).
    pub fn step(
        &mut self,
        arm: &Arm,
        positions: &[f64],
        velocities: &[f64],
        currents: &[f64],
    ) -> TorqueEstimate {
        let n_joints = arm.dof();
        let acceleration = DVector::from_fn(n_joints, |joint_idx, _| {
            self.differentiators[joint_idx].step(&[velocities[joint_idx]])
        });
        let interactive_torque =
            arm.interactive_torque(positions, velocities, acceleration.as_slice());
        let mass_matrix = arm.mass_matrix(positions);
        let friction = arm.friction_torque(velocities);
        let external_torque = DVector::from_fn(n_joints, |joint_idx, _| {
            let (nominal_inertia, nominal_torque_constant) = nominal(arm, joint_idx);
            let model_input = nominal_torque_constant * currents[joint_idx]
                - interactive_torque[joint_idx]
                - (mass_matrix[(joint_idx, joint_idx)] - nominal_inertia) * acceleration[joint_idx]
                - friction[joint_idx];
            self.filters[joint_idx].step(&[model_input, velocities[joint_idx]])
        });
        TorqueEstimate {
            external_torque,
            acceleration,
            interactive_torque,
        }
    }

    /// Zero every state.
    pub fn reset(&mut self) {
        self.filters.iter_mut().for_each(FirstOrderBlock::reset);
        self.differentiators
            .iter_mut()
            .for_each(FirstOrderBlock::reset);
    }
}
