//! The chain controller: every observer the model requests, and the PID, composed.
//!
//! In: a [`Model`] whose plant is a chain; per step the measurement `(i, θ_m, ω)` and the
//! reference `r` of the target mass.
//! Out: [`ControllerStep`]: `d̂`, `τ̂_reac`, both position estimates, and the current command.
//!
//! Order within a step (ARCHITECTURE.md, "Chain controller step"):
//! `d̂ = DOB(i, ω)`, `τ̂ = RTOB(i, ω)`, `θ̂_rec = POS(θ_m, τ̂)`, `θ̂_mod = MODEL(θ_m, ω, τ̂)`, then
//! the PID on the chosen observer's estimate of the target mass. A missing DOB means no
//! disturbance compensation (`d̂ = 0`, the PID then uses the actuator's `k_t` as `k_to`); the
//! position observers need the RTOB, and building them without one is an error.

use nalgebra::DVector;
use plantc_dsl::ir::{self, Model};

use super::lti::LtiError;
use super::model_observer::ModelObserver;
use super::observers::{DisturbanceObserver, ReactionTorqueObserver};
use super::pid::{PidSignals, SensorlessPid};
use super::position_observer::RecursivePositionObserver;

/// `error` of building `block`, with the block named.
fn named(block: &str, error: LtiError) -> LtiError {
    LtiError(format!("{block}: {}", error.0))
}

/// A sampled measurement of the actuator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainMeasurement {
    /// Motor current, A.
    pub current: f64,
    /// Rotor position, rad.
    pub rotor_position: f64,
    /// Rotor velocity, rad/s.
    pub rotor_velocity: f64,
}

/// Everything one controller step computes.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerStep {
    /// `d̂`, N·m, if a DOB is present.
    pub disturbance: Option<f64>,
    /// `τ̂_reac`, N·m, if an RTOB is present.
    pub reaction_torque: Option<f64>,
    /// Recursive observer's `θ̂_1 … θ̂_n`, rad.
    pub recursive_positions: Option<DVector<f64>>,
    /// Model observer's `θ̂_1 … θ̂_n`, rad.
    pub model_positions: Option<DVector<f64>>,
    /// PID signals, if a PID is present.
    pub pid: Option<PidSignals>,
}

/// All chain observers and the PID of one model.
#[derive(Debug, Clone)]
pub struct ChainController {
    disturbance: Option<DisturbanceObserver>,
    reaction_torque: Option<ReactionTorqueObserver>,
    recursive: Option<RecursivePositionObserver>,
    model: Option<ModelObserver>,
    pid: Option<(SensorlessPid, ir::Pid)>,
}

impl ChainController {
    /// Builds every block `chain` requests, with `pid` replacing the model's PID (pass
    /// `chain.pid.clone()` to keep it).
    pub fn new(model: &Model, chain: &ir::Chain, pid: Option<ir::Pid>) -> Result<Self, LtiError> {
        let (ts, method) = (model.sample_time, model.discretization);
        let observers = &chain.observers;
        let disturbance = observers
            .disturbance
            .as_ref()
            .map(|parameters| DisturbanceObserver::new(parameters, ts, method))
            .transpose()
            .map_err(|error| named("the disturbance observer", error))?;
        let reaction_torque = observers
            .reaction_torque
            .as_ref()
            .map(|parameters| ReactionTorqueObserver::new(parameters, ts, method))
            .transpose()
            .map_err(|error| named("the reaction-torque observer", error))?;
        if reaction_torque.is_none() && (observers.position.is_some() || observers.model.is_some())
        {
            return Err(LtiError(
                "the position observers need a reaction-torque observer".into(),
            ));
        }
        let recursive = observers
            .position
            .as_ref()
            .map(|parameters| RecursivePositionObserver::new(chain, parameters, ts, method))
            .transpose()
            .map_err(|error| named("the position observer", error))?;
        let model_observer = observers
            .model
            .as_ref()
            .map(|parameters| ModelObserver::new(chain, &parameters.method, ts, method))
            .transpose()
            .map_err(|error| named("the model observer", error))?;
        let nominal_torque_constant = observers
            .disturbance
            .as_ref()
            .map_or(chain.actuator.torque_constant, |dob| {
                dob.nominal_torque_constant
            });
        let pid = pid
            .map(|parameters| {
                let estimator_present = match parameters.estimator {
                    ir::PositionEstimator::Recursive => recursive.is_some(),
                    ir::PositionEstimator::Model => model_observer.is_some(),
                };
                if !estimator_present || parameters.target.0 >= chain.masses.len() {
                    return Err(LtiError(
                        "the PID's estimator or target does not exist".into(),
                    ));
                }
                let controller = SensorlessPid::new(
                    &parameters,
                    nominal_torque_constant,
                    chain.actuator.current_limit,
                    ts,
                    method,
                )
                .map_err(|error| named("the PID controller", error))?;
                Ok((controller, parameters))
            })
            .transpose()?;
        Ok(ChainController {
            disturbance,
            reaction_torque,
            recursive,
            model: model_observer,
            pid,
        })
    }

    /// One control step.
    pub fn step(&mut self, measurement: ChainMeasurement, reference: f64) -> ControllerStep {
        let ChainMeasurement {
            current,
            rotor_position,
            rotor_velocity,
        } = measurement;
        let disturbance = self
            .disturbance
            .as_mut()
            .map(|dob| dob.step(current, rotor_velocity));
        let reaction_torque = self
            .reaction_torque
            .as_mut()
            .map(|rtob| rtob.step(current, rotor_velocity));
        let torque = reaction_torque.unwrap_or(0.0);
        let recursive_positions = self
            .recursive
            .as_mut()
            .map(|observer| observer.step(rotor_position, torque));
        let model_positions = self
            .model
            .as_mut()
            .map(|observer| observer.step(rotor_position, rotor_velocity, torque));
        let pid = self.pid.as_mut().map(|(controller, parameters)| {
            let estimates = match parameters.estimator {
                ir::PositionEstimator::Recursive => recursive_positions.as_ref(),
                ir::PositionEstimator::Model => model_positions.as_ref(),
            };
            // Presence of the chosen estimator was checked in `new`.
            let estimate = estimates.map_or(0.0, |positions| positions[parameters.target.0]);
            controller.step(reference, estimate, disturbance.unwrap_or(0.0))
        });
        ControllerStep {
            disturbance,
            reaction_torque,
            recursive_positions,
            model_positions,
            pid,
        }
    }
}
