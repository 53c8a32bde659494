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
//! `tau_reac_true` (coupling 1), `disturbance_true` (the `d = k_to i − J_mo θ̈_m` of
//! docs/THEORY.md §3.1 for the disturbance observer's nominal values, or the actuator's without
//! one, with the current that flowed during the previous period and the rotor's acceleration
//! under it; `τ_reac + f(ω_m) − τ_ext,rotor` when the nominal values are exact), `theta_rigid_true` (inertia-weighted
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
//! [`PLANT_MARGIN`](super::watch::PLANT_MARGIN) × its [`MotionBounds`](super::plant::MotionBounds) over the run's duration (rigorous for the exact
//! motion, so only a diverging integration or an overflow trips them); an estimate's limit is
//! [`ESTIMATE_MARGIN`](super::watch::ESTIMATE_MARGIN) × (the bound of what it estimates + a scale: the motor's peak torque
//! for a torque, the chain's static deflection under it for an angle); commands, references
//! and measurements must be finite.

use plantc_dsl::ir::{self, Model};

use super::controller::{ChainController, ChainMeasurement, ControllerStep};
use super::observers::RigidMotionEstimator;
use super::plant::ChainPlant;
use super::simulation::{ChainSimulation, IntegratorChoice};
use super::watch::Watch;
use crate::divergence::Divergence;
use crate::integrate::IntegrationError;
use crate::sensors::{AxisSensors, SensorModel};
use crate::trace::Trace;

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
    let nominal = nominal_actuator(chain);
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
        let plant = &simulation.plant;
        let flowing = plant.saturate(command);
        let reaction_torque = plant.coupling_torque(state, 0);
        let disturbance = plant.disturbance(state, time, previous_current, nominal);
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

/// The nominal rotor inertia and torque constant `(J_mo, k_to)` that define the trace's
/// `disturbance_true`: the disturbance observer's, else the actuator's.
pub(super) fn nominal_actuator(chain: &ir::Chain) -> (f64, f64) {
    chain.observers.disturbance.as_ref().map_or(
        (chain.actuator.inertia, chain.actuator.torque_constant),
        |observer| (observer.nominal_inertia, observer.nominal_torque_constant),
    )
}

/// The trace columns of a run of `chain`, in row order.
pub fn columns(chain: &ir::Chain) -> Vec<(String, &'static str)> {
    column_specs(chain)
        .into_iter()
        .map(|spec| (spec.name, spec.unit))
        .collect()
}

/// A trace column: its name, unit and what it holds.
pub(super) struct ColumnSpec {
    pub(super) name: String,
    pub(super) unit: &'static str,
    pub(super) what: What,
}

/// What a trace column holds, for its limit and for naming it in an error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum What {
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
