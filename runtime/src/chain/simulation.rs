//! Stepping the chain plant one control period at a time.
//!
//! In: a [`ChainPlant`], the control period `Ts`, an [`IntegratorChoice`], and per period the
//! current command chosen at the start of the period. Out: the plant state at the end of the
//! period.
//!
//! The command is saturated at the current limit and held constant over the period
//! (zero-order hold, as a digital current reference is). Within the period the plant is
//! integrated either by RK4 with `N` equal sub-steps (at least [`substeps_needed`]) or by
//! adaptive Dormand–Prince; either way
//! the integration stops exactly at the period boundary, where the next sample is taken, so the
//! discontinuity of the held current never falls inside a step.

use nalgebra::DVector;

use super::plant::ChainPlant;
use crate::integrate::{AdaptiveOptions, DormandPrince, IntegrationError, Rk4};

/// Which integrator advances the plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IntegratorChoice {
    /// Fixed-step RK4 with this many sub-steps per control period.
    Rk4 {
        /// Sub-steps per period (≥ 1).
        substeps: usize,
    },
    /// Adaptive Dormand–Prince 5(4) with these tolerances.
    Adaptive(AdaptiveOptions),
}

/// The default used by the scenarios: RK4 with at least 20 sub-steps per period. For the
/// models in `models/` this keeps `ω_max h` well under 0.1 for the fastest mode
/// (three-inertia: 387 rad/s · 50 µs = 0.02; two-inertia: 1581 rad/s · 12.5 µs = 0.02), where
/// RK4's relative error per step is of order `(ω h)⁵/120` ≈ 3e-11.
pub const DEFAULT_INTEGRATOR: IntegratorChoice = IntegratorChoice::Rk4 { substeps: 20 };

/// Largest `λ h` a fixed RK4 step may take, with `λ` the plant's fastest rate
/// ([`ChainPlant::fastest_rate`]): RK4 is stable up to `λ h ≈ 2.8` and accurate to about
/// `(λ h)⁵/120 ≈ 1e-7` per step at this value.
pub const MAX_RATE_TIMES_STEP: f64 = 0.1;

/// RK4 sub-steps per period of `sample_time` that `plant` needs: enough that its fastest rate
/// times the step stays below [`MAX_RATE_TIMES_STEP`] (at least 1). A fixed-step
/// [`IntegratorChoice::Rk4`] takes at least this many whatever it asks for, so a sample time
/// far longer than the plant's modes (`sample_time = 100 s` on a chain whose modes are at
/// 300 rad/s) is integrated accurately instead of diverging.
pub fn substeps_needed(plant: &ChainPlant, sample_time: f64) -> usize {
    let steps = (plant.fastest_rate() * sample_time / MAX_RATE_TIMES_STEP).ceil();
    if steps.is_finite() && steps >= 1.0 {
        // Saturating: a count beyond usize is refused by the caller's work limit anyway.
        steps.min(usize::MAX as f64) as usize
    } else {
        1
    }
}

enum Engine {
    Fixed(Rk4, usize),
    Adaptive(DormandPrince),
}

/// A chain plant with its state and clock.
pub struct ChainSimulation {
    /// The plant (its external torques may be changed between periods).
    pub plant: ChainPlant,
    state: DVector<f64>,
    time: f64,
    sample_time: f64,
    engine: Engine,
}

impl ChainSimulation {
    /// A plant at rest at the origin, at time zero.
    pub fn new(plant: ChainPlant, sample_time: f64, integrator: IntegratorChoice) -> Self {
        let dimension = plant.state_dimension();
        let engine = match integrator {
            IntegratorChoice::Rk4 { substeps } => Engine::Fixed(
                Rk4::new(dimension),
                substeps.max(substeps_needed(&plant, sample_time)),
            ),
            IntegratorChoice::Adaptive(options) => {
                Engine::Adaptive(DormandPrince::new(dimension, options))
            }
        };
        ChainSimulation {
            plant,
            state: DVector::zeros(dimension),
            time: 0.0,
            sample_time,
            engine,
        }
    }

    /// Current state `(θ₀ … θ_n, θ̇₀ … θ̇_n)`.
    pub fn state(&self) -> &DVector<f64> {
        &self.state
    }

    /// Overwrites the state (for initial conditions).
    pub fn set_state(&mut self, state: &DVector<f64>) {
        self.state.copy_from(state);
    }

    /// Holds `current_command` (saturated) for one period; returns the current that flowed.
    pub fn advance(&mut self, current_command: f64) -> Result<f64, IntegrationError> {
        let current = self.plant.saturate(current_command);
        let dynamics = self.plant.dynamics(current);
        match &mut self.engine {
            Engine::Fixed(integrator, substeps) => {
                integrator.advance(
                    &dynamics,
                    self.time,
                    &mut self.state,
                    self.sample_time,
                    *substeps,
                )?;
            }
            Engine::Adaptive(integrator) => {
                integrator.integrate(
                    &dynamics,
                    self.time,
                    self.time + self.sample_time,
                    &mut self.state,
                )?;
            }
        }
        self.time += self.sample_time;
        Ok(current)
    }
}
