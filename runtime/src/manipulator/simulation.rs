//! The simulated arm: plant ODE, sensors, and one control period at a time.
//!
//! In: an [`Arm`], the model's sample time, a sensor choice and a seed. Out: measurements
//! at every sample and the true state, advanced by [`ArmSimulation::advance`] with the
//! current references held over the period (zero-order hold, ideal current loop).
//!
//! # Plant
//!
//! State `x = [q; q̇]`, `ẋ = [q̇; q̈]` with
//!
//! ```text
//! q̈ = M⁻¹(N k_t I + τ_applied − C q̇ − g − τ_f(q̇) + Jᵀ F_env)
//! ```
//!
//! `N k_t` is the true joint-side torque constant (gear ratio × motor constant),
//! `τ_applied` an optional external joint torque (for observer tests) and `F_env` the wall
//! force on the tool origin ([`Wall`]). Integration: [`Rk4`] with `substeps` steps per
//! sample.
//!
//! # Sensors
//!
//! One [`AxisSensors`] per joint. Ideal: exact values. Realistic: an encoder with the motor's
//! `encoder_counts` per joint revolution on a revolute joint (per metre on a prismatic one;
//! by default 2²⁰ counts/rev, the class of absolute encoder a direct-drive motor carries, and
//! 1 µm per count), velocity by backward difference, and the motor's `current_noise` (5 mA
//! rms by default). The measured
//! current at sample `k` is the current held over the previous period plus noise: zero at the
//! first sample, or the holding current after [`ArmSimulation::hold_at_rest`].

use nalgebra::{DVector, Vector3, Vector6};
use plantc_dsl::ir::JointKind;

use super::control::JointMeasurement;
use super::environment::Wall;
use super::kinematics::LinkFrame;
use super::{Arm, ArmJoint};
use crate::divergence::Divergence;
use crate::integrate::{OdeSystem, Rk4};
use crate::sensors::{AxisSensors, SensorModel};

/// RK4 sub-steps per control period. With `Ts = 1 ms` the step is `h = 0.25 ms`: RK4 is stable
/// for plant rates `λ < 2.78/h ≈ 10⁴ rad/s` and accurate (local error of order `(h λ)⁵/120`)
/// for rates up to a few 10³ rad/s; the fastest plant rates are the Coulomb ramps,
/// `coulomb / (v_s M_ii)` (57 rad/s for the two-link elbow), and the contact damping over the
/// tool's effective mass, `b / m_tool`.
pub const DEFAULT_SUBSTEPS: usize = 4;

/// The realistic or ideal sensor model of one joint.
pub fn joint_sensor_model(joint: &ArmJoint, realistic: bool) -> SensorModel {
    if !realistic {
        return SensorModel::ideal();
    }
    SensorModel::realistic(
        joint.motor.encoder_counts,
        joint.kind == JointKind::Prismatic,
        joint.motor.current_noise_rms,
    )
}

/// The plant ODE with its held inputs.
#[derive(Debug, Clone)]
pub struct ArmPlant<'a> {
    /// The arm.
    pub arm: &'a Arm,
    /// Motor currents held over the period, A.
    pub currents: DVector<f64>,
    /// External joint torque added to the motor torque, N·m (N).
    pub applied_joint_torque: DVector<f64>,
    /// The wall, if any.
    pub wall: Option<Wall>,
}

impl ArmPlant<'_> {
    /// True joint-side motor efforts `N k_t I`.
    pub fn motor_torque(&self) -> DVector<f64> {
        DVector::from_fn(self.arm.dof(), |joint_idx, _| {
            let motor = &self.arm.joints()[joint_idx].motor;
            motor.gear_ratio * motor.torque_constant * self.currents[joint_idx]
        })
    }

    /// Wall force on the tool at `(q, q̇)`, N (zero without a wall).
    pub fn wall_force(&self, q: &[f64], qd: &[f64]) -> Vector3<f64> {
        self.wall_force_from_frames(&self.arm.link_frames(q), qd)
    }

    /// [`ArmPlant::wall_force`] from already computed link frames.
    fn wall_force_from_frames(&self, frames: &[LinkFrame], qd: &[f64]) -> Vector3<f64> {
        let Some(wall) = &self.wall else {
            return Vector3::zeros();
        };
        let (position, _) = self.arm.tool_pose_from_frames(frames);
        let velocity = (self.arm.tool_jacobian_from_frames(frames)
            * DVector::from_column_slice(qd))
        .fixed_rows::<3>(0)
        .into_owned();
        wall.contact_force(&position, &velocity)
    }
}

impl OdeSystem for ArmPlant<'_> {
    fn derivative(&self, _time: f64, state: &DVector<f64>, derivative: &mut DVector<f64>) {
        let n_joints = self.arm.dof();
        let q = state.rows(0, n_joints).into_owned();
        let qd = state.rows(n_joints, n_joints).into_owned();
        // One forward-kinematics pass serves the wall, the Jacobian and the dynamics.
        let frames = self.arm.link_frames(q.as_slice());
        let force = self.wall_force_from_frames(&frames, qd.as_slice());
        let wrench = Vector6::new(force.x, force.y, force.z, 0.0, 0.0, 0.0);
        let tau = self.motor_torque() + &self.applied_joint_torque;
        derivative.rows_mut(0, n_joints).copy_from(&qd);
        match self
            .arm
            .forward_dynamics_from_frames(&frames, qd.as_slice(), tau.as_slice(), &wrench)
        {
            Ok(qdd) => derivative.rows_mut(n_joints, n_joints).copy_from(&qdd),
            // A singular mass matrix makes the state non-finite, which `Rk4::advance` reports.
            Err(_) => derivative.rows_mut(n_joints, n_joints).fill(f64::NAN),
        }
    }
}

/// A simulated arm with its sensors.
#[derive(Debug, Clone)]
pub struct ArmSimulation<'a> {
    plant: ArmPlant<'a>,
    state: DVector<f64>,
    time: f64,
    sample_time: f64,
    substeps: usize,
    integrator: Rk4,
    sensors: Vec<AxisSensors>,
}

impl<'a> ArmSimulation<'a> {
    /// The arm at rest at `initial_positions`, zero current.
    pub fn new(
        arm: &'a Arm,
        initial_positions: &[f64],
        sample_time: f64,
        realistic_sensors: bool,
        seed: u64,
    ) -> Self {
        let n_joints = arm.dof();
        let mut state = DVector::zeros(2 * n_joints);
        state
            .rows_mut(0, n_joints)
            .copy_from_slice(initial_positions);
        let sensors = arm
            .joints()
            .iter()
            .enumerate()
            .map(|(joint_idx, joint)| {
                AxisSensors::new(
                    joint_sensor_model(joint, realistic_sensors),
                    sample_time,
                    seed,
                    joint_idx as u64,
                )
            })
            .collect();
        ArmSimulation {
            plant: ArmPlant {
                arm,
                currents: DVector::zeros(n_joints),
                applied_joint_torque: DVector::zeros(n_joints),
                wall: None,
            },
            state,
            time: 0.0,
            sample_time,
            substeps: DEFAULT_SUBSTEPS,
            integrator: Rk4::new(2 * n_joints),
            sensors,
        }
    }

    /// Hold the arm at rest from before the first sample: the currents held over the period
    /// before it are those whose motor torque `N k_t I` balances the true gravity torque `g(q)`
    /// (clamped at each motor's current limit), as when a controller takes over an arm that a
    /// drive held still. The first measured current is then that holding current, and an
    /// observer started from it (ARCHITECTURE.md "Discrete-time conventions") commands it on.
    pub fn hold_at_rest(&mut self) {
        let gravity = self.plant.arm.gravity_torque(&self.positions());
        for (joint_idx, joint) in self.plant.arm.joints().iter().enumerate() {
            let motor = &joint.motor;
            let current = gravity[joint_idx] / (motor.gear_ratio * motor.torque_constant);
            self.plant.currents[joint_idx] =
                current.clamp(-motor.current_limit, motor.current_limit);
        }
    }

    /// Put a wall in the workspace.
    pub fn set_wall(&mut self, wall: Option<Wall>) {
        self.plant.wall = wall;
    }

    /// Set the external joint torque applied from now on.
    pub fn set_applied_joint_torque(&mut self, torque: &[f64]) {
        self.plant.applied_joint_torque.copy_from_slice(torque);
    }

    /// True joint positions.
    pub fn positions(&self) -> Vec<f64> {
        self.state
            .rows(0, self.plant.arm.dof())
            .iter()
            .copied()
            .collect()
    }

    /// True joint velocities.
    pub fn velocities(&self) -> Vec<f64> {
        let n_joints = self.plant.arm.dof();
        self.state
            .rows(n_joints, n_joints)
            .iter()
            .copied()
            .collect()
    }

    /// True joint accelerations at the current state with the held inputs.
    pub fn accelerations(&self) -> Vec<f64> {
        let n_joints = self.plant.arm.dof();
        let mut derivative = DVector::zeros(2 * n_joints);
        self.plant
            .derivative(self.time, &self.state, &mut derivative);
        derivative
            .rows(n_joints, n_joints)
            .iter()
            .copied()
            .collect()
    }

    /// Currents held over the last period, A.
    pub fn currents(&self) -> &DVector<f64> {
        &self.plant.currents
    }

    /// The force the tool exerts on the environment now, `−F_env`, N.
    pub fn tool_contact_force(&self) -> Vector3<f64> {
        -self.plant.wall_force(&self.positions(), &self.velocities())
    }

    /// Sample every sensor at the current time.
    pub fn measure(&mut self) -> JointMeasurement {
        let positions = self.positions();
        let velocities = self.velocities();
        let mut measurement = JointMeasurement {
            positions: Vec::with_capacity(positions.len()),
            velocities: Vec::with_capacity(positions.len()),
            currents: Vec::with_capacity(positions.len()),
        };
        for (joint_idx, sensors) in self.sensors.iter_mut().enumerate() {
            let sample = sensors.measure(
                positions[joint_idx],
                velocities[joint_idx],
                self.plant.currents[joint_idx],
            );
            measurement.positions.push(sample.position);
            measurement.velocities.push(sample.velocity);
            measurement.currents.push(sample.current);
        }
        measurement
    }

    /// Hold `current_reference` for one sample period and integrate.
    ///
    /// Errors: a current reference, joint position or joint velocity that is not finite or
    /// beyond [`CEILING`](crate::divergence::CEILING), named by its joint, with the time and a likely cause.
    pub fn advance(&mut self, current_reference: &DVector<f64>) -> Result<(), Divergence> {
        if let Some(joint_idx) = current_reference
            .iter()
            .position(|current| Divergence::out_of_range(*current, f64::INFINITY))
        {
            return Err(self.divergence(
                joint_idx,
                "current reference",
                current_reference[joint_idx],
                "A",
                "the arm's controller produced it from an overflowed estimate or gain: check \
                 its gains and the motors' torque_constant and gear_ratio",
            ));
        }
        self.plant.currents.copy_from(current_reference);
        // A non-finite state is found below, joint by joint.
        let _ = self.integrator.advance(
            &self.plant,
            self.time,
            &mut self.state,
            self.sample_time,
            self.substeps,
        );
        self.time += self.sample_time;
        let n_joints = self.plant.arm.dof();
        for index in 0..2 * n_joints {
            let value = self.state[index];
            if Divergence::out_of_range(value, f64::INFINITY) {
                let joint_idx = index % n_joints;
                let (quantity, unit) =
                    match (index < n_joints, self.plant.arm.joints()[joint_idx].kind) {
                        (true, JointKind::Revolute) => ("angle", "rad"),
                        (true, JointKind::Prismatic) => ("position", "m"),
                        (false, JointKind::Revolute) => ("velocity", "rad/s"),
                        (false, JointKind::Prismatic) => ("velocity", "m/s"),
                    };
                return Err(self.divergence(
                    joint_idx,
                    quantity,
                    value,
                    unit,
                    &format!(
                        "the arm's dynamics ran away: its mass matrix became singular or the \
                         integration ({} RK4 steps per {} s period) diverged; check the links' \
                         masses and inertias, the motors' torque_constant, gear_ratio and \
                         current_limit for a unit slip, and sample_time",
                        self.substeps, self.sample_time
                    ),
                ));
            }
        }
        Ok(())
    }

    fn divergence(
        &self,
        joint_idx: usize,
        quantity: &str,
        value: f64,
        unit: &'static str,
        cause: &str,
    ) -> Divergence {
        Divergence {
            block: format!("joint `{}`", self.plant.arm.joints()[joint_idx].name),
            quantity: quantity.to_owned(),
            value,
            unit,
            limit: f64::INFINITY,
            time: self.time,
            cause: cause.to_owned(),
        }
    }
}
