//! The run loop every joint-space scenario shares: the model's DOB-based acceleration
//! controller tracks a joint reference on the simulated arm, one trace row per period.
//!
//! A scenario supplies the reference of each period and the values of its own columns (which
//! it may also collect for its summary); the loop owns the controller, the simulation, the
//! per-joint columns of every arm trace (see the parent module) and the progress reports.

use plantc_dsl::ir::{Manipulator, Model};

use super::{
    Arms, joint_columns, joint_row, numerical_failure, report_progress, trace_with_columns,
};
use crate::manipulator::control::{
    JointAccelerationController, JointControlOutput, JointMeasurement, JointReference,
};
use crate::manipulator::simulation::ArmSimulation;
use crate::scenario::{RunOptions, ScenarioError};
use crate::trace::Trace;

/// What a scenario sees of one period, after the controller ran and before the plant advances.
pub(crate) struct Period<'p, 'arm> {
    /// Time of the sample, s.
    pub time: f64,
    /// What the sensors measured.
    pub measurement: &'p JointMeasurement,
    /// The reference of this period.
    pub reference: &'p JointReference,
    /// What the controller computed.
    pub output: &'p JointControlOutput,
    /// The simulated plant (true positions, velocities, accelerations, currents).
    pub simulation: &'p ArmSimulation<'arm>,
}

/// A joint-space run: where the arm starts and for how long.
pub(crate) struct JointMotion<'a> {
    /// The model (sample time, discretisation).
    pub model: &'a Model,
    /// The arm the controller is built from and the simulated one.
    pub arms: Arms<'a>,
    /// The model's manipulator (names, gains).
    pub manipulator: &'a Manipulator,
    /// Positions at rest at `t = 0`, rad (m).
    pub initial_positions: &'a [f64],
    /// Simulated time, s.
    pub duration: f64,
    /// Sensors, seed and progress.
    pub options: &'a RunOptions<'a>,
}

impl JointMotion<'_> {
    /// Runs the loop: `reference(time)` gives each period's reference, `record(period)` the
    /// values of `extra_columns` (`(name, unit)`, after the per-joint columns).
    pub(crate) fn run(
        &self,
        extra_columns: &[(String, String)],
        mut reference: impl FnMut(f64) -> JointReference,
        mut record: impl FnMut(&Period<'_, '_>) -> Vec<f64>,
    ) -> Result<Trace, ScenarioError> {
        let (model, arm) = (self.model, self.arms.model);
        let mut controller = JointAccelerationController::new(model, arm, self.manipulator)
            .map_err(|missing| {
                ScenarioError::Unsupported(format!("the model has no {}", missing.0))
            })?;
        let mut simulation = ArmSimulation::new(
            self.arms.truth,
            self.initial_positions,
            model.sample_time,
            self.options.realistic_sensors,
            self.options.seed,
        );
        let mut columns: Vec<(String, String)> = vec![("time".into(), "s".into())];
        columns.extend(joint_columns(self.manipulator));
        columns.extend_from_slice(extra_columns);
        let mut trace = trace_with_columns(&columns);
        let total_steps = (self.duration / model.sample_time).round() as usize;
        for step in 0..total_steps {
            let time = step as f64 * model.sample_time;
            let measurement = simulation.measure();
            let reference = reference(time);
            let output = controller.step(arm, &measurement, &reference);
            let mut row = vec![time];
            row.extend(joint_row(
                &measurement,
                &simulation.positions(),
                &simulation.velocities(),
                output.current_reference.as_slice(),
            ));
            row.extend(record(&Period {
                time,
                measurement: &measurement,
                reference: &reference,
                output: &output,
                simulation: &simulation,
            }));
            trace.push(row);
            simulation
                .advance(&output.current_reference)
                .map_err(numerical_failure)?;
            report_progress(self.options, step, total_steps);
        }
        Ok(trace)
    }
}

/// The reference that holds every joint at `held` except `joint_idx`, which follows
/// `(q, q̇, q̈)`.
pub(crate) fn one_joint_moving(
    held: &[f64],
    joint_idx: usize,
    (position, velocity, acceleration): (f64, f64, f64),
) -> JointReference {
    let mut reference = JointReference {
        position: held.to_vec(),
        velocity: vec![0.0; held.len()],
        acceleration: vec![0.0; held.len()],
    };
    reference.position[joint_idx] = position;
    reference.velocity[joint_idx] = velocity;
    reference.acceleration[joint_idx] = acceleration;
    reference
}
