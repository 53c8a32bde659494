//! The closed-loop run of a chain: plant, sensors, observers, a scenario's command law, and
//! the trace they produce.
//!
//! In: a chain [`Model`], the controller to run (observers plus an optional PID), sensor
//! options, and a [`CommandLaw`] that chooses the reference and the current command each
//! period. Out: a [`Trace`] with one row per control period.
//!
//! Timing of period `k` (`t_k = k Ts`):
//! 1. the sensors sample the plant state at `t_k`; the measured current is the current that
//!    flowed during the previous period (what a current sensor read at the sample instant
//!    sees), zero at `k = 0`;
//! 2. the reference `r_k` is evaluated and the controller steps on the measurement;
//! 3. the command law returns the current command, which is saturated and held over
//!    `[t_k, t_{k+1})` while the plant is integrated.
//!
//! Trace columns (all in SI units; `<mass>` is each mass's name): `time`, `reference`,
//! `current_command`, `current_true` (flowing), `current` (measured), `theta_motor_true`,
//! `omega_motor_true`, `motor_position` and `motor_velocity` (measured), `theta_<mass>_true`,
//! `tau_reac_true` (coupling 1), `disturbance_true` (`τ_reac + f(ω_m) − τ_ext,rotor`, the `d`
//! of docs/THEORY.md §3.1 when the nominal values are exact), `theta_rigid_true` (inertia-weighted
//! centre of the masses), then the estimates that the model's observers provide:
//! `disturbance_estimate`, `tau_reac_estimate`, `theta_rigid_estimate`,
//! `theta_<mass>_recursive`, `theta_<mass>_model`.
//!
//! The measured columns carry the names of the identification log format (`time`, `current`,
//! `motor_position`, `motor_velocity`), so a trace is a log `plantc identify` reads as it is.
//!
//! Runaway guard: every value of every row, and the plant state after the last period, must
//! be finite and within its limit, else the run stops with a [`Divergence`] naming the block
//! (mass, coupling, observer, controller), the time and a likely cause. The plant's limits are
//! [`PLANT_MARGIN`] × its [`MotionBounds`] over the run's duration (rigorous for the exact
//! motion, so only a diverging integration or an overflow trips them); an estimate's limit is
//! [`ESTIMATE_MARGIN`] × (the bound of what it estimates + a scale: the motor's peak torque
//! for a torque, the chain's static deflection under it for an angle); commands, references
//! and measurements must be finite.

use plantc_dsl::ir::{self, Model};

use super::controller::{ChainController, ChainMeasurement, ControllerStep};
use super::observers::RigidMotionEstimator;
use super::plant::{ChainPlant, MotionBounds};
use super::simulation::{ChainSimulation, IntegratorChoice, substeps_needed};
use crate::divergence::{CEILING, Divergence, short};
use crate::friction::friction_torque;
use crate::integrate::IntegrationError;
use crate::sensors::{AxisSensors, SensorModel};
use crate::trace::Trace;

/// Factor on the plant's [`MotionBounds`] before a simulated value counts as a runaway: the
/// bounds hold for the exact motion, the factor covers the integration error of a motion that
/// would come near them (in practice it stays orders of magnitude below).
pub const PLANT_MARGIN: f64 = 2.0;

/// Factor on (bound + scale) before an estimate counts as a runaway: observers legitimately
/// overshoot and amplify sensor noise, but not by this much. Measured on the models of
/// `models/` over every chain scenario: the largest estimate stays below 1 % of its limit.
pub const ESTIMATE_MARGIN: f64 = 100.0;

/// Why a chain run stopped early.
#[derive(Debug, Clone, PartialEq)]
pub enum RunError {
    /// A value became non-finite or left its limit.
    Diverged(Divergence),
    /// The adaptive integrator gave up (step size or step count).
    Integrator(IntegrationError),
    /// The rigid-motion estimator could not be built.
    Estimator(String),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Diverged(divergence) => divergence.fmt(formatter),
            RunError::Integrator(error) => {
                write!(formatter, "the chain plant's integrator: {error}")
            }
            RunError::Estimator(error) => write!(formatter, "the rigid-motion estimator: {error}"),
        }
    }
}

impl std::error::Error for RunError {}

/// What a command law sees each period.
pub struct PeriodView<'a> {
    /// `t_k`, s.
    pub time: f64,
    /// The sampled measurement.
    pub measurement: ChainMeasurement,
    /// The controller's outputs of this period.
    pub controller: &'a ControllerStep,
}

/// A scenario's choice of reference and current each period.
pub trait CommandLaw {
    /// Reference of the controlled quantity at `time` (rad; 0 when nothing is controlled).
    fn reference(&mut self, time: f64) -> f64;
    /// Current command for the period starting at `view.time`, A (saturated afterwards).
    fn command(&mut self, view: &PeriodView<'_>, reference: f64) -> f64;
}

/// Options of a chain run.
pub struct ChainRunOptions<'a> {
    /// Sensor model of the actuator axis.
    pub sensors: SensorModel,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Plant integrator.
    pub integrator: IntegratorChoice,
    /// Progress callback (fraction done), called about a hundred times per run.
    pub progress: Option<&'a dyn Fn(f64)>,
}

/// Runs `periods` control periods of `plant` under `controller` and `law`.
pub fn run_chain(
    model: &Model,
    chain: &ir::Chain,
    plant: ChainPlant,
    mut controller: ChainController,
    law: &mut dyn CommandLaw,
    periods: usize,
    options: &ChainRunOptions<'_>,
) -> Result<Trace, RunError> {
    let sample_time = model.sample_time;
    let observers = &chain.observers;
    let mut rigid = match observers.reaction_torque {
        Some(_) => {
            let total: f64 = chain.masses.iter().map(|mass| mass.inertia).sum();
            Some(
                RigidMotionEstimator::new(total, sample_time)
                    .map_err(|error| RunError::Estimator(error.to_string()))?,
            )
        }
        None => None,
    };
    let specs = column_specs(chain);
    let watch = Watch::new(model, chain, &plant, &specs, periods);
    let mut trace = Trace::new(specs.iter().map(|spec| (spec.name.as_str(), spec.unit)));
    let mut simulation = ChainSimulation::new(plant, sample_time, options.integrator);
    let mut sensors = AxisSensors::new(options.sensors, sample_time, options.seed, 0);
    let nodes = chain.masses.len() + 1;
    let mut previous_current = 0.0;
    let progress_every = (periods / 100).max(1);
    for period in 0..periods {
        let time = period as f64 * sample_time;
        let state = simulation.state();
        let sampled = sensors.measure(state[0], state[nodes], previous_current);
        let measurement = ChainMeasurement {
            current: sampled.current,
            rotor_position: sampled.position,
            rotor_velocity: sampled.velocity,
        };
        let reference = law.reference(time);
        let step = controller.step(measurement, reference);
        let rigid_estimate = match (&mut rigid, step.reaction_torque) {
            (Some(estimator), Some(torque)) => Some(estimator.step(torque)),
            _ => None,
        };
        let command = law.command(
            &PeriodView {
                time,
                measurement,
                controller: &step,
            },
            reference,
        );
        if !command.is_finite() {
            return Err(RunError::Diverged(watch.divergence(
                &specs,
                COMMAND_COLUMN,
                command,
                time,
            )));
        }
        let plant = &simulation.plant;
        let flowing = plant.saturate(command);
        let reaction_torque = plant.coupling_torque(state, 0);
        let disturbance = reaction_torque + friction_torque(&plant.friction, state[nodes])
            - plant.external_torque(0, time);
        let mut row = vec![
            time,
            reference,
            command,
            flowing,
            measurement.current,
            state[0],
            state[nodes],
            measurement.rotor_position,
            measurement.rotor_velocity,
        ];
        row.extend((1..nodes).map(|node| state[node]));
        row.extend([reaction_torque, disturbance, plant.rigid_position(state)]);
        row.extend(step.disturbance);
        row.extend(step.reaction_torque);
        row.extend(rigid_estimate);
        if let Some(positions) = &step.recursive_positions {
            row.extend(positions.iter().copied());
        }
        if let Some(positions) = &step.model_positions {
            row.extend(positions.iter().copied());
        }
        watch.row(&specs, &row, time)?;
        trace.push(row);
        previous_current = simulation.advance(command).map_err(|error| match error {
            IntegrationError::NonFinite { .. } => {
                RunError::Diverged(watch.state(simulation.state(), time + sample_time))
            }
            other => RunError::Integrator(other),
        })?;
        if period + 1 == periods {
            watch
                .state_within_bounds(simulation.state(), time + sample_time)
                .map_err(RunError::Diverged)?;
        }
        if let Some(progress) = options.progress
            && period % progress_every == 0
        {
            progress(period as f64 / periods as f64);
        }
    }
    if let Some(progress) = options.progress {
        progress(1.0);
    }
    Ok(trace)
}

/// The trace columns of a run of `chain`, in row order.
pub fn columns(chain: &ir::Chain) -> Vec<(String, &'static str)> {
    column_specs(chain)
        .into_iter()
        .map(|spec| (spec.name, spec.unit))
        .collect()
}

/// Index of `current_command` in the row.
const COMMAND_COLUMN: usize = 2;

/// A trace column: its name, unit and what it holds.
struct ColumnSpec {
    name: String,
    unit: &'static str,
    what: What,
}

/// What a trace column holds, for its limit and for naming it in an error.
#[derive(Debug, Clone, Copy, PartialEq)]
enum What {
    Time,
    Reference,
    Command,
    Flowing,
    Measured,
    NodeAngle(usize),
    NodeVelocity(usize),
    ReactionTorque,
    Disturbance,
    RigidAngle,
    DisturbanceEstimate,
    ReactionTorqueEstimate,
    RigidEstimate,
    RecursiveEstimate(usize),
    ModelEstimate(usize),
}

fn column_specs(chain: &ir::Chain) -> Vec<ColumnSpec> {
    let spec = |name: &str, unit, what| ColumnSpec {
        name: name.to_owned(),
        unit,
        what,
    };
    let mut columns = vec![
        spec("time", "s", What::Time),
        spec("reference", "rad", What::Reference),
        spec("current_command", "A", What::Command),
        spec("current_true", "A", What::Flowing),
        spec("current", "A", What::Measured),
        spec("theta_motor_true", "rad", What::NodeAngle(0)),
        spec("omega_motor_true", "rad/s", What::NodeVelocity(0)),
        spec("motor_position", "rad", What::Measured),
        spec("motor_velocity", "rad/s", What::Measured),
    ];
    for (index, mass) in chain.masses.iter().enumerate() {
        columns.push(spec(
            &format!("theta_{}_true", mass.name),
            "rad",
            What::NodeAngle(index + 1),
        ));
    }
    columns.push(spec("tau_reac_true", "N*m", What::ReactionTorque));
    columns.push(spec("disturbance_true", "N*m", What::Disturbance));
    columns.push(spec("theta_rigid_true", "rad", What::RigidAngle));
    let observers = &chain.observers;
    if observers.disturbance.is_some() {
        columns.push(spec(
            "disturbance_estimate",
            "N*m",
            What::DisturbanceEstimate,
        ));
    }
    if observers.reaction_torque.is_some() {
        columns.push(spec(
            "tau_reac_estimate",
            "N*m",
            What::ReactionTorqueEstimate,
        ));
        columns.push(spec("theta_rigid_estimate", "rad", What::RigidEstimate));
    }
    if observers.position.is_some() {
        for (index, mass) in chain.masses.iter().enumerate() {
            columns.push(spec(
                &format!("theta_{}_recursive", mass.name),
                "rad",
                What::RecursiveEstimate(index),
            ));
        }
    }
    if observers.model.is_some() {
        for (index, mass) in chain.masses.iter().enumerate() {
            columns.push(spec(
                &format!("theta_{}_model", mass.name),
                "rad",
                What::ModelEstimate(index),
            ));
        }
    }
    columns
}

/// The runaway guard of one run (module docs): a limit per column, and the words that name
/// each column's block and the likely cause.
struct Watch {
    limits: Vec<f64>,
    bounds: MotionBounds,
    node_names: Vec<String>,
    has_pid: bool,
    plant_cause: String,
    observer_cause: String,
}

impl Watch {
    fn new(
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
                What::Disturbance => PLANT_MARGIN * bounds.disturbance,
                What::RigidAngle => PLANT_MARGIN * mass_angle,
                What::DisturbanceEstimate => ESTIMATE_MARGIN * (bounds.disturbance + torque_scale),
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
    fn row(&self, specs: &[ColumnSpec], row: &[f64], time: f64) -> Result<(), RunError> {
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
    fn state(&self, state: &nalgebra::DVector<f64>, time: f64) -> Divergence {
        self.state_within_bounds(state, time)
            .err()
            .unwrap_or_else(|| self.node_divergence(0, false, f64::NAN, time))
    }

    /// Checks the plant state at `time` against the bounds.
    fn state_within_bounds(
        &self,
        state: &nalgebra::DVector<f64>,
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
