//! Reference per-joint observers: the disturbance observer (DOB) and the torque estimator
//! (reaction-torque observer with the interactive torque; Murakami, Yu & Ohnishi (1993), eq. 10; docs/THEORY.md §9).
//!
//! In: per sample `k`, the measured joint positions `q[k]`, velocities `q̇[k]` and motor
//! currents `I[k]`. Out: the disturbance estimate `τ̂_dis[k]` and the external-torque estimate
//! `τ̂_ext[k]`, one per joint. The DOB is a [`FirstOrderBlock`] discretised by the model's
//! method (ZOH or Tustin), the torque estimator a difference equation defined below; every
//! state is zero after `new`/`reset`, and the first `step` after either starts from its own
//! measurement (ARCHITECTURE.md "Discrete-time conventions", start from the first
//! measurement): the DOB's filter is set to its equilibrium for that sample's input, so
//! `τ̂_dis[0] = K_tn I[0]`; the estimator takes `q̇[−1] = q̇[0]` and `I[−1] = I[0]`, and its
//! low-pass the equilibrium for `v[0]`, so `τ̂_ext[0] = v[0]`.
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
//! 1. Acceleration over the last periods, `q̈̃[k] = (q̇[k] − q̇[k−1])/Ts` (`q̇[−1] = q̇[0]`).
//! 2. Mean current of the same periods, `Ī[k] = (I[k] + I[k−1])/2` (`I[−1] = I[0]`).
//! 3. Model input `v_i = K_tn Ī_i − τ̂_int,i − M_ii(q[k]) q̈̃_i − f_i(q̇_i[k])` with the interactive
//!    torque `τ̂_int = interactive_torque(q[k], q̇[k], q̈̃[k])`; since `τ̂_int,i + M_ii q̈̃_i` is the
//!    inverse dynamics `(M q̈̃ + C q̇ + g)_i`, one Newton–Euler pass computes it.
//! 4. Low-pass `Q` with unit DC gain and no delay, `τ̂_ext[k] = Φ τ̂_ext[k−1] + b₀ v[k] + b₁ v[k−1]`:
//!    ZOH `Φ = e^{−gTs}`, `b₀ = 1 − Φ`, `b₁ = 0` (the step-invariant `g/(s + g)` applied to
//!    `v[k]` as the value over the period that ends at `k`); Tustin
//!    `Φ = (2 − gTs)/(2 + gTs)`, `b₀ = b₁ = gTs/(2 + gTs)`.
//!
//! So `τ̂_ext = Q(K_tn I − M q̈ − C q̇ − g − f)` with every term through the same filter: the
//! paper's form (docs/THEORY.md §9.1) with the pseudo-derivative `s g/(s + g)` as the acceleration puts
//! `J_n q̈` through one lag and `(M − J_n) q̈` through two, and filters the measured current
//! (which flowed over the previous period) as if it were held over the next one; each of these
//! shows up as a spurious estimate whenever the commanded acceleration jumps (with the 200 rad/s
//! estimator of `two-link-arm`, about +8 N on the tool at the start of a 10 N force step, the
//! wrong sign). Alignment: with velocities from backward-differenced encoder positions (what
//! the realistic sensors and most drives deliver), `q̈̃[k]` is the second difference of the
//! position, the mean acceleration over the periods `[k−2, k−1]` and `[k−1, k]`, and `Ī[k]` is
//! the mean of the currents that drove them. With exact instantaneous velocities (the
//! simulator's ideal sensors) the pairing is off by half a period, which shows only while the
//! current steps: in free space under ±20 rad/s² steps the two-link arm's estimate stays within
//! 0.06 N·m with differenced velocities and peaks at 1.1 N·m with exact ones (3.4–3.6 N·m
//! in the paper's form). The acceleration is not taken as the second difference of the
//! positions, which would pair exactly with either sensor, because in single precision that
//! divides the rounding of an absolute angle by `Ts²`.
//!
//! With `τ_ext` the load the environment puts on the joint (`M q̈ + C q̇ + g + τ_f + τ_ext =
//! K_t I`), `τ̂_ext → τ_ext` when the model is exact: for a wrench `F_env` that the environment
//! exerts on the tool, `τ_ext = −Jᵀ F_env = Jᵀ F_robot` where `F_robot` is the force the robot
//! exerts on the environment.

use nalgebra::DVector;
use plantc_dsl::ir::{Discretization, JointObserver};

use super::Arm;
use super::discrete::FirstOrderBlock;

/// The per-joint disturbance observers.
#[derive(Debug, Clone, PartialEq)]
pub struct DisturbanceObserver {
    filters: Vec<FirstOrderBlock>,
    started: bool,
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
        DisturbanceObserver {
            filters,
            started: false,
        }
    }

    /// `τ̂_dis[k]` from the measured currents and velocities of sample `k`; the first sample
    /// after `new`/`reset` starts every filter at its equilibrium for that sample (module docs).
    pub fn step(&mut self, arm: &Arm, currents: &[f64], velocities: &[f64]) -> DVector<f64> {
        let started = std::mem::replace(&mut self.started, true);
        DVector::from_fn(self.filters.len(), |joint_idx, _| {
            let (_, nominal_torque_constant) = nominal(arm, joint_idx);
            let inputs = [
                nominal_torque_constant * currents[joint_idx],
                velocities[joint_idx],
            ];
            let filter = &mut self.filters[joint_idx];
            if !started {
                filter.start(&inputs);
            }
            filter.step(&inputs)
        })
    }

    /// Zero every state; the next `step` starts from its measurement again.
    pub fn reset(&mut self) {
        self.filters.iter_mut().for_each(FirstOrderBlock::reset);
        self.started = false;
    }
}

/// What the torque estimator reports at one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueEstimate {
    /// External (reaction) torque estimate `τ̂_ext`, N·m (N).
    pub external_torque: DVector<f64>,
    /// Acceleration over the last periods `q̈̃ = (q̇[k] − q̇[k−1])/Ts`, rad/s² (m/s²).
    pub acceleration: DVector<f64>,
}

/// The estimator's low-pass `Q` (module docs, step 4).
#[derive(Debug, Clone, PartialEq)]
struct LowPass {
    pole: f64,
    gain_now: f64,
    gain_previous: f64,
    previous_output: f64,
    previous_input: f64,
}

impl LowPass {
    fn new(bandwidth: f64, sample_time: f64, discretization: Discretization) -> Self {
        let (pole, gain_now, gain_previous) = match discretization {
            Discretization::Zoh => {
                let pole = (-bandwidth * sample_time).exp();
                (pole, 1.0 - pole, 0.0)
            }
            Discretization::Tustin => {
                let denominator = 2.0 + bandwidth * sample_time;
                let gain = bandwidth * sample_time / denominator;
                ((2.0 - bandwidth * sample_time) / denominator, gain, gain)
            }
        };
        LowPass {
            pole,
            gain_now,
            gain_previous,
            previous_output: 0.0,
            previous_input: 0.0,
        }
    }

    fn reset(&mut self) {
        self.previous_output = 0.0;
        self.previous_input = 0.0;
    }

    /// The equilibrium for `input` held constant: with unit DC gain, the next output is `input`.
    fn start(&mut self, input: f64) {
        self.previous_output = input;
        self.previous_input = input;
    }

    fn step(&mut self, input: f64) -> f64 {
        let output = self.pole * self.previous_output
            + self.gain_now * input
            + self.gain_previous * self.previous_input;
        self.previous_output = output;
        self.previous_input = input;
        output
    }
}

/// The per-joint torque estimators (reaction-torque observers with the interactive torque).
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueEstimator {
    filters: Vec<LowPass>,
    sample_time: f64,
    previous_velocities: Vec<f64>,
    previous_currents: Vec<f64>,
    started: bool,
}

impl TorqueEstimator {
    /// One estimator per joint with the bandwidths of `observer`.
    pub fn new(
        arm: &Arm,
        observer: &JointObserver,
        sample_time: f64,
        discretization: Discretization,
    ) -> Self {
        TorqueEstimator {
            filters: (0..arm.dof())
                .map(|joint_idx| {
                    LowPass::new(observer.bandwidth[joint_idx], sample_time, discretization)
                })
                .collect(),
            sample_time,
            previous_velocities: vec![0.0; arm.dof()],
            previous_currents: vec![0.0; arm.dof()],
            started: false,
        }
    }

    /// The estimate at sample `k` (definition in the module docs); the first sample after
    /// `new`/`reset` starts the estimator from that sample (module docs).
    pub fn step(
        &mut self,
        arm: &Arm,
        positions: &[f64],
        velocities: &[f64],
        currents: &[f64],
    ) -> TorqueEstimate {
        let n_joints = arm.dof();
        let started = std::mem::replace(&mut self.started, true);
        if !started {
            self.previous_velocities.copy_from_slice(velocities);
            self.previous_currents.copy_from_slice(currents);
        }
        let acceleration = DVector::from_fn(n_joints, |joint_idx, _| {
            (velocities[joint_idx] - self.previous_velocities[joint_idx]) / self.sample_time
        });
        let model = arm.inverse_dynamics(positions, velocities, acceleration.as_slice());
        let friction = arm.friction_torque(velocities);
        let external_torque = DVector::from_fn(n_joints, |joint_idx, _| {
            let (_, nominal_torque_constant) = nominal(arm, joint_idx);
            let mean_current = 0.5 * (currents[joint_idx] + self.previous_currents[joint_idx]);
            let model_input =
                nominal_torque_constant * mean_current - model[joint_idx] - friction[joint_idx];
            let filter = &mut self.filters[joint_idx];
            if !started {
                filter.start(model_input);
            }
            filter.step(model_input)
        });
        self.previous_velocities.copy_from_slice(velocities);
        self.previous_currents.copy_from_slice(currents);
        TorqueEstimate {
            external_torque,
            acceleration,
        }
    }

    /// Zero every state; the next `step` starts from its measurement again.
    pub fn reset(&mut self) {
        self.filters.iter_mut().for_each(LowPass::reset);
        self.previous_velocities.fill(0.0);
        self.previous_currents.fill(0.0);
        self.started = false;
    }
}
