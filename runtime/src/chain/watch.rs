//! The runaway guard of a chain run: a limit per trace column, derived from the simulated
//! plant's [`MotionBounds`] over the run's duration, and the words that name each column's
//! block (mass, coupling, observer, controller) and the likely cause when a value leaves it
//! (see [`super::run`] and docs/SIMULATION.md).

use nalgebra::DVector;
use plantc_dsl::ir::{self, Model};

use super::plant::{ChainPlant, MotionBounds};
use super::run::{ColumnSpec, RunError, What, nominal_actuator};
use super::simulation::substeps_needed;
use crate::divergence::{CEILING, Divergence, short};

/// Factor on the plant's [`MotionBounds`] before a simulated value counts as a runaway: the
/// bounds hold for the exact motion, the factor covers the integration error of a motion that
/// would come near them (in practice it stays orders of magnitude below).
pub const PLANT_MARGIN: f64 = 2.0;

/// Factor on (bound + scale) before an estimate counts as a runaway: observers legitimately
/// overshoot and amplify sensor noise, but not by this much. Measured on the models of
/// `models/` over every chain scenario: the largest estimate stays below 1 % of its limit.
pub const ESTIMATE_MARGIN: f64 = 100.0;

/// The runaway guard of one run (module docs): a limit per column, and the words that name
/// each column's block and the likely cause.
pub(super) struct Watch {
    limits: Vec<f64>,
    bounds: MotionBounds,
    node_names: Vec<String>,
    has_pid: bool,
    plant_cause: String,
    observer_cause: String,
}

impl Watch {
    pub(super) fn new(
        model: &Model,
        chain: &ir::Chain,
        plant: &ChainPlant,
        specs: &[ColumnSpec],
        periods: usize,
    ) -> Self {
        let sample_time = model.sample_time;
        let duration = periods as f64 * sample_time;
        let nodes = plant.node_count();
        let mut external_peaks = vec![0.0f64; nodes];
        if !plant.external_torques.is_empty() {
            // The external torques are functions of time: their peaks at the sample instants
            // and half-way between stand for their peaks.
            for half_period in 0..=2 * periods {
                let time = 0.5 * half_period as f64 * sample_time;
                for (node, peak) in external_peaks.iter_mut().enumerate() {
                    *peak = peak.max(plant.external_torque(node, time).abs());
                }
            }
        }
        let bounds = plant.motion_bounds(duration, &external_peaks);
        let mass_angle = bounds.angle.iter().skip(1).fold(0.0, |m: f64, a| m.max(*a));
        let compliance: f64 = chain.couplings.iter().map(|c| 1.0 / c.stiffness).sum();
        let angle_scale = bounds.motor_torque * compliance;
        let torque_scale = bounds.motor_torque;
        // d = (k_to − J_mo k_t/J_m) i + (J_mo/J_m)(τ_reac + f − τ_ext) (`ChainPlant::disturbance`).
        let (nominal_inertia, nominal_torque_constant) = nominal_actuator(chain);
        let inertia_ratio = (nominal_inertia / plant.inertias[0]).abs();
        let current_gain = (nominal_torque_constant - inertia_ratio * plant.torque_constant).abs();
        // Exact nominal values cancel the current (and an unlimited current with it).
        let current_part = if current_gain > 0.0 {
            current_gain * plant.current_limit
        } else {
            0.0
        };
        let disturbance = current_part + inertia_ratio * bounds.disturbance;
        let limits = specs
            .iter()
            .map(|spec| match spec.what {
                What::Time | What::Reference | What::Command | What::Measured => f64::INFINITY,
                What::Flowing => plant.current_limit,
                What::NodeAngle(node) => PLANT_MARGIN * bounds.angle[node],
                What::NodeVelocity(node) => PLANT_MARGIN * bounds.velocity[node],
                What::ReactionTorque => {
                    PLANT_MARGIN * bounds.coupling_torque.first().copied().unwrap_or(0.0)
                }
                What::Disturbance => PLANT_MARGIN * disturbance,
                What::RigidAngle => PLANT_MARGIN * mass_angle,
                What::DisturbanceEstimate => ESTIMATE_MARGIN * (disturbance + torque_scale),
                What::ReactionTorqueEstimate => {
                    ESTIMATE_MARGIN
                        * (bounds.coupling_torque.first().copied().unwrap_or(0.0) + torque_scale)
                }
                What::RigidEstimate => ESTIMATE_MARGIN * (mass_angle + angle_scale),
                What::RecursiveEstimate(mass) | What::ModelEstimate(mass) => {
                    ESTIMATE_MARGIN * (bounds.angle[mass + 1] + angle_scale)
                }
            })
            // A zero limit (a run of no motion) would flag rounding noise.
            .map(|limit: f64| if limit > 0.0 { limit } else { f64::INFINITY })
            .collect();
        let actuator = &chain.actuator;
        let mut node_names = vec![actuator.name.clone()];
        node_names.extend(chain.masses.iter().map(|mass| mass.name.clone()));
        let numbers = format!(
            "torque_constant ({} N*m/A), current_limit ({} A), the inertias and the stiffnesses",
            short(plant.torque_constant),
            short(plant.current_limit),
        );
        let plant_cause = format!(
            "the simulated plant ran away or overflowed: check {numbers} for a unit slip (the \
             plant's fastest rate is {} rad/s, integrated in {} steps per {} s period)",
            short(plant.fastest_rate()),
            substeps_needed(plant, sample_time).max(1),
            short(sample_time),
        );
        let runaway_model = bounds.velocity.iter().any(|bound| *bound > CEILING);
        let observer_cause = if runaway_model {
            // The model's own motion leaves double range: the observers only show it first.
            format!(
                "the model's numbers let the motion itself exceed {CEILING:e} within this run; \
                 check {numbers} for a unit slip"
            )
        } else {
            format!(
                "the observer diverged: it is unstable at sample_time = {} s for this model, \
                 or the simulated plant is far from the model it is designed from; check its \
                 bandwidth (or noise settings) against 1/sample_time, and the torque_constant \
                 and inertias it uses",
                short(sample_time)
            )
        };
        Watch {
            limits,
            bounds,
            node_names,
            has_pid: chain.pid.is_some(),
            plant_cause,
            observer_cause,
        }
    }

    /// Checks one row against the limits.
    pub(super) fn row(&self, specs: &[ColumnSpec], row: &[f64], time: f64) -> Result<(), RunError> {
        match row
            .iter()
            .zip(&self.limits)
            .position(|(value, limit)| Divergence::out_of_range(*value, *limit))
        {
            Some(column) => Err(RunError::Diverged(self.divergence(
                specs,
                column,
                row[column],
                time,
            ))),
            None => Ok(()),
        }
    }

    /// The divergence of the plant state at `time`, which is known not to be finite.
    pub(super) fn state(&self, state: &DVector<f64>, time: f64) -> Divergence {
        self.state_within_bounds(state, time)
            .err()
            .unwrap_or_else(|| self.node_divergence(0, false, f64::NAN, time))
    }

    /// Checks the plant state at `time` against the bounds.
    pub(super) fn state_within_bounds(
        &self,
        state: &DVector<f64>,
        time: f64,
    ) -> Result<(), Divergence> {
        let nodes = self.node_names.len();
        for node in 0..nodes {
            for (velocity, value, bound) in [
                (false, state[node], self.bounds.angle[node]),
                (true, state[nodes + node], self.bounds.velocity[node]),
            ] {
                let limit = PLANT_MARGIN * bound;
                let limit = if limit > 0.0 { limit } else { f64::INFINITY };
                if Divergence::out_of_range(value, limit) {
                    let mut divergence = self.node_divergence(node, velocity, value, time);
                    divergence.limit = limit;
                    return Err(divergence);
                }
            }
        }
        Ok(())
    }

    fn node_divergence(&self, node: usize, velocity: bool, value: f64, time: f64) -> Divergence {
        let kind = if node == 0 { "actuator" } else { "mass" };
        Divergence {
            block: format!("{kind} `{}`", self.node_names[node]),
            quantity: if velocity { "velocity" } else { "angle" }.into(),
            value,
            unit: if velocity { "rad/s" } else { "rad" },
            limit: f64::INFINITY,
            time,
            cause: self.plant_cause.clone(),
        }
    }

    /// The divergence of column `column`, whose value `value` is out of range at `time`.
    fn divergence(&self, specs: &[ColumnSpec], column: usize, value: f64, time: f64) -> Divergence {
        let spec = &specs[column];
        let name = |index: usize| format!("`{}`", self.node_names[index]);
        let observer = |words: &str| (words.to_owned(), self.observer_cause.clone());
        let (block, quantity, cause) = match spec.what {
            What::NodeAngle(node) => {
                return Divergence {
                    limit: self.limits[column],
                    ..self.node_divergence(node, false, value, time)
                };
            }
            What::NodeVelocity(node) => {
                return Divergence {
                    limit: self.limits[column],
                    ..self.node_divergence(node, true, value, time)
                };
            }
            What::Time | What::Reference => (
                "the scenario".to_owned(),
                spec.name.clone(),
                "the scenario's design does not suit the model's numbers".to_owned(),
            ),
            What::Command if self.has_pid => (
                "the PID controller".to_owned(),
                "current command".to_owned(),
                "its output is not finite: its gains, or the estimate it feeds back, overflowed; \
                 check kp, ki, kd and the torque_constant"
                    .to_owned(),
            ),
            What::Command => (
                "the scenario's command law".to_owned(),
                "current command".to_owned(),
                "the model's numbers are outside the range the scenario is designed for".to_owned(),
            ),
            What::Flowing | What::Measured => (
                "the sensors".to_owned(),
                spec.name.clone(),
                self.plant_cause.clone(),
            ),
            What::ReactionTorque | What::Disturbance | What::RigidAngle => (
                format!("the coupling between {} and {}", name(0), name(1)),
                spec.name.clone(),
                self.plant_cause.clone(),
            ),
            What::DisturbanceEstimate => {
                let (block, cause) = observer("the disturbance observer");
                (
                    block,
                    "estimate of the disturbance torque".to_owned(),
                    cause,
                )
            }
            What::ReactionTorqueEstimate => {
                let (block, cause) = observer("the reaction-torque observer");
                (block, "estimate of the reaction torque".to_owned(), cause)
            }
            What::RigidEstimate => {
                let (block, cause) = observer("the rigid-motion estimator");
                (
                    block,
                    "estimate of the rigid-motion angle".to_owned(),
                    cause,
                )
            }
            What::RecursiveEstimate(mass) => {
                let (block, cause) = observer("the position observer");
                (
                    block,
                    format!("estimate of {}'s angle", name(mass + 1)),
                    cause,
                )
            }
            What::ModelEstimate(mass) => {
                let (block, cause) = observer("the model observer");
                (
                    block,
                    format!("estimate of {}'s angle", name(mass + 1)),
                    cause,
                )
            }
        };
        Divergence {
            block,
            quantity,
            value,
            unit: spec.unit,
            limit: self.limits[column],
            time,
            cause,
        }
    }
}
