//! Serial-manipulator half of the reference simulator (docs/THEORY.md §7–§11).
//!
//! In: a [`plantc_dsl::ir::Manipulator`] (SI units, checked by the front end).
//! Out: a numeric [`Arm`] that evaluates the rigid-body terms — forward kinematics, the tool
//! Jacobian, `M(q)`, `C(q, q̇)`, `g(q)`, friction, the interactive torque, inverse and forward
//! dynamics — plus the reference observers and controllers, a plant simulation and the named
//! scenarios that `plantc simulate` runs.
//!
//! This is the oracle that generated code is compared against, so every algorithm is the
//! plain textbook one with dynamic nalgebra types; speed is not a goal.
//!
//! # Symbols (used throughout the submodules)
//!
//! * `n` joints, `q` joint positions (rad or m), `qd = q̇`, `qdd = q̈`.
//! * `tau` joint efforts (N·m or N), positive in the direction of positive `q`.
//! * Link `i` is moved by joint `i`; its frame is the joint frame (see the IR docs). All
//!   vectors computed here are expressed in the base frame unless a name says otherwise.
//! * `a_i` the base-frame unit axis of joint `i`, `p_i` the base-frame origin of link frame `i`,
//!   `c_i` the base-frame centre of mass of link `i`.
//!
//! # Equation of motion
//!
//! ```text
//! M(q) q̈ + C(q, q̇) q̇ + g(q) + τ_f(q̇) = τ_motor + Jᵀ(q) F_ext
//! τ_motor,i = N_i k_t,i I_i
//! ```
//!
//! `M` includes the reflected rotor inertia `N_i² J_r,i` on its diagonal. The rotor is treated
//! as spinning about the joint axis only (its gyroscopic coupling with the link motion is
//! neglected, as in the papers), so it adds `½ N² J_r q̇_i²` to the kinetic energy and nothing
//! to the Coriolis or gravity terms. `F_ext = [force; moment]` acts at the tool frame origin.
//!
//! # Submodules
//!
//! * [`spatial`]: 3-vector and 6-vector (Plücker) helpers.
//! * [`kinematics`]: link frames, tool pose, tool Jacobian and `J̇ q̇`.
//! * [`dynamics`]: recursive Newton–Euler, composite rigid body, forward dynamics.
//! * [`coriolis`]: exact `∂M/∂q_k`, `Ṁ` and the Christoffel Coriolis matrix.
//! * [`environment`]: a task-space wall.
//! * [`discrete`], [`observers`], [`control`]: the reference observers and controllers.
//! * [`simulation`]: the plant ODE, sensors and the closed-loop stepper.
//! * [`analysis`]: least squares, correlation, RMS and settling time for scenario summaries.
//! * [`scenarios`]: the named scenarios.
//! * [`fixtures`]: example arms built in Rust (for tests and benchmarks).

pub mod analysis;
pub mod control;
pub mod coriolis;
pub mod discrete;
pub mod dynamics;
pub mod environment;
pub mod fixtures;
pub mod kinematics;
pub mod observers;
pub mod scenarios;
pub mod simulation;
pub mod spatial;

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use plantc_dsl::ir::{self, JointKind};

/// One joint of an [`Arm`], converted to nalgebra types.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmJoint {
    /// The joint's name in the model.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Rotation of the joint frame at `q = 0` relative to the parent link frame.
    pub origin_rotation: Matrix3<f64>,
    /// Position of the joint frame origin in the parent link frame, m.
    pub origin_translation: Vector3<f64>,
    /// Unit joint axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Reflected rotor inertia `N² J_r`, kg·m² (kg for a prismatic joint).
    pub reflected_rotor_inertia: f64,
    /// The joint's motor, as in the IR ([`ir::Motor::PLACEHOLDER`] for a joint without one,
    /// which only a model without observers or controllers has, and which no scenario runs).
    pub motor: ir::Motor,
    /// Joint-side friction, as in the IR.
    pub friction: ir::Friction,
}

/// One link of an [`Arm`]: inertial parameters in the link frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmLink {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub center_of_mass: Vector3<f64>,
    /// Inertia tensor about the centre of mass, link-frame axes, kg·m².
    pub inertia: Matrix3<f64>,
}

/// A serial manipulator ready for numeric evaluation.
///
/// Invariant: `joints.len() == links.len() ≥ 1` and `tool_link < links.len()` (both
/// guaranteed by the front end for any checked IR).
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    joints: Vec<ArmJoint>,
    links: Vec<ArmLink>,
    gravity: Vector3<f64>,
    tool_link: usize,
    tool_rotation: Matrix3<f64>,
    tool_translation: Vector3<f64>,
}

/// Row-major IR matrix to nalgebra.
fn matrix_from_rows(rows: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|row, column| rows[row][column])
}

impl Arm {
    /// Converts a checked IR manipulator.
    pub fn new(manipulator: &ir::Manipulator) -> Self {
        let joints = manipulator
            .joints
            .iter()
            .map(|joint| ArmJoint {
                name: joint.name.clone(),
                kind: joint.kind,
                origin_rotation: matrix_from_rows(&joint.origin.rotation),
                origin_translation: Vector3::from(joint.origin.translation),
                axis: Unit::new_normalize(Vector3::from(joint.axis)),
                reflected_rotor_inertia: joint.reflected_rotor_inertia(),
                motor: joint.motor_or_placeholder().clone(),
                friction: joint.friction.clone(),
            })
            .collect();
        let links = manipulator
            .links
            .iter()
            .map(|link| ArmLink {
                mass: link.mass,
                center_of_mass: Vector3::from(link.center_of_mass),
                inertia: matrix_from_rows(&link.inertia),
            })
            .collect();
        Arm {
            joints,
            links,
            gravity: Vector3::from(manipulator.gravity),
            tool_link: manipulator.tool.link.0,
            tool_rotation: matrix_from_rows(&manipulator.tool.origin.rotation),
            tool_translation: Vector3::from(manipulator.tool.origin.translation),
        }
    }

    /// Number of joints `n`.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joints, base to tip.
    pub fn joints(&self) -> &[ArmJoint] {
        &self.joints
    }

    /// The links, base to tip.
    pub fn links(&self) -> &[ArmLink] {
        &self.links
    }

    /// Gravitational acceleration in the base frame, m/s².
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The joint's motion relative to its frame at `q = 0`: a rotation for a revolute
    /// joint, the identity for a prismatic one.
    fn joint_motion_rotation(&self, joint_idx: usize, position: f64) -> Matrix3<f64> {
        let joint = &self.joints[joint_idx];
        match joint.kind {
            JointKind::Revolute => *Rotation3::from_axis_angle(&joint.axis, position).matrix(),
            JointKind::Prismatic => Matrix3::identity(),
        }
    }
}
