//! Disturbance observer, reaction-torque observer and rigid-motion estimator (docs/THEORY.md
//! §3.2, §3.3 and §4.4).
//!
//! In: the IR's observer parameters, the sample time and the discretisation method; per
//! step the measured current `i` (A) and rotor velocity `ω` (rad/s).
//! Out: `d̂` (N·m), `τ̂_reac` (N·m), and the rigid-motion estimate `Θ̂` (rad).
//!
//! * DOB: `d̂ = LPF_g(k_to i + g J_mo ω) − g J_mo ω`. One state: `ẋ = −g x + g u` with
//!   `u = k_to i + g J_mo ω`, `d̂ = x − g J_mo ω`. In continuous time this equals
//!   `LPF_g(k_to i − J_mo ω̇) = LPF_g(d)`: the disturbance seen through a first-order lag, with
//!   no differentiation of the velocity.
//! * RTOB: the same filter with `u = k̂_t i + g Ĵ ω − f̂(ω_f)` and `τ̂ = x − g Ĵ ω`. The
//!   friction is evaluated at `ω_f = LPF_g(ω)`, the measured velocity through a second
//!   first-order filter of the same bandwidth (one state, `ẋ_f = −g x_f + g ω`, `ω_f = x_f`),
//!   not at the sample's differenced velocity: one encoder count moves that velocity by
//!   `2π/(counts·Ts)`, which can be far wider than the Coulomb ramp, and the ramp's clamp
//!   then turns the quantisation into a friction bias (docs/THEORY.md §3.3).
//! * Rigid motion (Khalil, Kunt & Šabanović (2010), eq. 18): `Θ̂ = ∬ τ̂_reac / ΣJ dt²` with `ΣJ` the inertia of the masses
//!   (rotor excluded), zero initial conditions; a double integrator `ẍ = u/ΣJ` discretised by
//!   ZOH (the input `τ̂_reac[k]` is held over the sample, so this is exact for the staircase
//!   input), output the position before the update. It estimates the inertia-weighted centre
//!   `Θ = Σ J_j θ_j / ΣJ`, because `τ_reac = Σ_j J_j θ̈_j`.
//!
//! The filters are built as [`ContinuousSystem`]s and discretised by [`super::lti`], so the ZOH
//! pole is exactly `e^{−g Ts}` and the Tustin one `(1 − g Ts/2)/(1 + g Ts/2)`.

use nalgebra::{DMatrix, DVector};
use plantc_dsl::ir::{self, Discretization};

use super::lti::{ContinuousSystem, DiscreteSystem, LtiError, zoh};
use crate::friction::friction_torque;

/// The one-state filter `ẋ = −g x + g u` discretised.
fn first_order_filter(
    bandwidth: f64,
    sample_time: f64,
    method: Discretization,
) -> Result<DiscreteSystem, LtiError> {
    ContinuousSystem::new(
        DMatrix::from_element(1, 1, -bandwidth),
        DMatrix::from_element(1, 1, bandwidth),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::zeros(1, 1),
    )?
    .discretize(sample_time, method)
}

/// The filter both observers are: `LPF_g(k i + g J ω − f) − g J ω`, with the friction
/// torque `f` zero in the disturbance observer.
#[derive(Debug, Clone)]
struct MomentumFilter {
    filter: DiscreteSystem,
    momentum_gain: f64,
    torque_constant: f64,
}

impl MomentumFilter {
    fn new(
        bandwidth: f64,
        inertia: f64,
        torque_constant: f64,
        sample_time: f64,
        method: Discretization,
    ) -> Result<Self, LtiError> {
        Ok(MomentumFilter {
            filter: first_order_filter(bandwidth, sample_time, method)?,
            momentum_gain: bandwidth * inertia,
            torque_constant,
        })
    }

    fn step(&mut self, current: f64, velocity: f64, friction: f64) -> f64 {
        let momentum_term = self.momentum_gain * velocity;
        let input = self.torque_constant * current + momentum_term - friction;
        self.filter.step(&DVector::from_element(1, input))[0] - momentum_term
    }
}

/// Disturbance observer.
#[derive(Debug, Clone)]
pub struct DisturbanceObserver {
    filter: MomentumFilter,
}

impl DisturbanceObserver {
    /// Builds the observer of `parameters`.
    pub fn new(
        parameters: &ir::DisturbanceObserver,
        sample_time: f64,
        method: Discretization,
    ) -> Result<Self, LtiError> {
        Ok(DisturbanceObserver {
            filter: MomentumFilter::new(
                parameters.bandwidth,
                parameters.nominal_inertia,
                parameters.nominal_torque_constant,
                sample_time,
                method,
            )?,
        })
    }

    /// `d̂[k]` from `(i[k], ω[k])`, then advances.
    pub fn step(&mut self, current: f64, velocity: f64) -> f64 {
        self.filter.step(current, velocity, 0.0)
    }

    /// Zero state.
    pub fn reset(&mut self) {
        self.filter.filter.reset();
    }
}

/// Reaction-torque observer.
#[derive(Debug, Clone)]
pub struct ReactionTorqueObserver {
    filter: MomentumFilter,
    /// `ω_f = LPF_g(ω)`, the velocity the friction is evaluated at.
    friction_velocity: DiscreteSystem,
    friction: ir::Friction,
}

impl ReactionTorqueObserver {
    /// Builds the observer of `parameters`.
    pub fn new(
        parameters: &ir::ReactionTorqueObserver,
        sample_time: f64,
        method: Discretization,
    ) -> Result<Self, LtiError> {
        Ok(ReactionTorqueObserver {
            filter: MomentumFilter::new(
                parameters.bandwidth,
                parameters.inertia,
                parameters.torque_constant,
                sample_time,
                method,
            )?,
            friction_velocity: first_order_filter(parameters.bandwidth, sample_time, method)?,
            friction: parameters.friction.clone(),
        })
    }

    /// `τ̂_reac[k]` from `(i[k], ω[k])`, then advances.
    pub fn step(&mut self, current: f64, velocity: f64) -> f64 {
        let friction_velocity = self
            .friction_velocity
            .step(&DVector::from_element(1, velocity))[0];
        let friction = friction_torque(&self.friction, friction_velocity);
        self.filter.step(current, velocity, friction)
    }

    /// Zero state.
    pub fn reset(&mut self) {
        self.filter.filter.reset();
        self.friction_velocity.reset();
    }
}

/// Rigid-motion estimate `Θ̂ = ∬ τ̂_reac/ΣJ` (docs/THEORY.md §4.4).
#[derive(Debug, Clone)]
pub struct RigidMotionEstimator {
    integrator: DiscreteSystem,
}

impl RigidMotionEstimator {
    /// For a chain whose masses (rotor excluded) weigh `total_inertia` kg·m² in all; an error
    /// when the hold is not finite (an inertia or sample time far outside any device).
    pub fn new(total_inertia: f64, sample_time: f64) -> Result<Self, LtiError> {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / total_inertia]);
        let (phi, gamma) = zoh(&a, &b, sample_time)?;
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        Ok(RigidMotionEstimator {
            integrator: DiscreteSystem::new(phi, gamma, c, DMatrix::zeros(1, 1)),
        })
    }

    /// `Θ̂[k]`, then integrates `τ̂_reac[k]` over the sample.
    pub fn step(&mut self, reaction_torque: f64) -> f64 {
        self.integrator
            .step(&DVector::from_element(1, reaction_torque))[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dob_of_a_constant_disturbance_at_rest_is_a_first_order_step() {
        // At rest (ω = 0) with k_to i = 1 N·m the observer sees d = k_to i − J ω̇ = 1.
        let parameters = ir::DisturbanceObserver {
            bandwidth: 50.0,
            nominal_inertia: 0.01,
            nominal_torque_constant: 0.5,
        };
        let mut observer =
            DisturbanceObserver::new(&parameters, 1e-3, Discretization::Zoh).expect("dob");
        for k in 0..200 {
            let estimate = observer.step(2.0, 0.0);
            let expected = 1.0 - (-50.0 * 1e-3 * k as f64).exp();
            assert!(
                (estimate - expected).abs() < 1e-12,
                "k = {k}: {estimate} vs {expected}"
            );
        }
    }

    #[test]
    fn rtob_subtracts_friction_and_momentum_at_steady_state() {
        let friction = ir::Friction {
            viscous: 0.01,
            coulomb: 0.02,
            coulomb_smoothing_velocity: 0.1,
            table: None,
        };
        let parameters = ir::ReactionTorqueObserver {
            bandwidth: 100.0,
            inertia: 0.002,
            torque_constant: 0.1,
            friction,
        };
        let mut observer =
            ReactionTorqueObserver::new(&parameters, 1e-3, Discretization::Zoh).expect("rtob");
        let mut estimate = 0.0;
        for _ in 0..2000 {
            estimate = observer.step(1.5, 3.0);
        }
        // Constant ω: τ̂ → k̂_t i − f̂(ω) = 0.15 − (0.03 + 0.02).
        assert!((estimate - 0.1).abs() < 1e-12, "{estimate}");
    }

    /// A rotor creeping at 0.02 rad/s, inside a 0.05 rad/s Coulomb ramp, seen through a
    /// 16 384-count encoder differenced at 1 kHz (one count, 0.38 rad/s, every 19 samples),
    /// with the current that balances the true friction: the true reaction torque is zero.
    /// At the differenced velocity the ramp would be evaluated at 0 or 0.38 rad/s only, and
    /// the friction subtracted would average `coulomb × 0.02/0.38` instead of
    /// `coulomb × 0.02/0.05`; at the filtered velocity the average is right.
    #[test]
    fn rtob_friction_is_unbiased_under_encoder_quantisation() {
        let friction = ir::Friction {
            viscous: 0.0,
            coulomb: 0.5e-3,
            coulomb_smoothing_velocity: 0.05,
            table: None,
        };
        let parameters = ir::ReactionTorqueObserver {
            bandwidth: 100.0,
            inertia: 2.09e-5,
            torque_constant: 40.6e-3,
            friction: friction.clone(),
        };
        let (ts, speed) = (1e-3, 0.02);
        let count = 2.0 * std::f64::consts::PI / 16384.0;
        let current = friction_torque(&friction, speed) / parameters.torque_constant;
        let mut observer =
            ReactionTorqueObserver::new(&parameters, ts, Discretization::Zoh).expect("rtob");
        let counts_at = |k: usize| (speed * ts * k as f64 / count).floor();
        let (mut sum, mut samples) = (0.0, 0);
        for k in 1..=20_000 {
            let velocity = (counts_at(k) - counts_at(k - 1)) * count / ts;
            let estimate = observer.step(current, velocity);
            if k > 1000 {
                sum += estimate;
                samples += 1;
            }
        }
        let bias = sum / f64::from(samples);
        // The quantisation bias at the differenced velocity is 1.7e-4 N·m (computed above);
        // what is left is the filtered ripple's overshoot of the ramp and the run's end.
        assert!(bias.abs() < 5e-6, "bias {bias} N·m");
    }

    #[test]
    fn rigid_motion_integrates_twice() {
        let mut estimator = RigidMotionEstimator::new(2.0, 0.01).expect("estimator");
        let mut position = 0.0;
        for _ in 0..=100 {
            position = estimator.step(4.0);
        }
        // Constant acceleration 2 rad/s² for 1 s: Θ = ½ a t² = 1 (exact for a held input).
        assert!((position - 1.0).abs() < 1e-12, "{position}");
    }
}
