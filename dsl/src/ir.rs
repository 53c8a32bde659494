//! The checked, span-free intermediate representation of a plant model.
//!
//! Everything downstream of the front end — the runtime simulator and the code generator —
//! reads this and only this. Every number is in SI units (kg, m, s, rad, A, N, V); every
//! reference is resolved to a newtype index; every invariant listed on a type has been checked
//! by [`crate::check`] before a `Model` is handed out.
//!
//! Source locations are not stored here. They live in a [`crate::SourceMap`] keyed by the same
//! parameter paths that [`Model::parameters`] reports, so a late phase (discretisation, the
//! Jacobian rank check) can still point at the text that caused a problem, while IR snapshots
//! stay stable when a comment moves a line.

use serde::Serialize;

/// A whole model: one plant with its observers and controllers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Model {
    /// The model's name as written after the plant keyword.
    pub name: String,
    /// Control period in seconds. Invariant: finite and > 0.
    pub sample_time: f64,
    /// How continuous-time filters are turned into discrete ones.
    pub discretization: Discretization,
    /// The plant, its observers and controllers.
    pub plant: Plant,
}

/// Continuous-to-discrete conversion requested by the model (`discretization = zoh;`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Discretization {
    /// Exact zero-order-hold discretisation via the matrix exponential (the default).
    Zoh,
    /// Bilinear (Tustin) transform.
    Tustin,
}

impl Discretization {
    /// The name for prose: `"zero-order hold"` or `"Tustin"`.
    pub fn name(self) -> &'static str {
        match self {
            Discretization::Zoh => "zero-order hold",
            Discretization::Tustin => "Tustin",
        }
    }
}

/// The two plant kinds the language describes.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Plant {
    /// A lumped flexible drive chain.
    Chain(Chain),
    /// A serial manipulator.
    Manipulator(Manipulator),
}

/// Index of a lumped mass in [`Chain::masses`] (node `id + 1` of docs/THEORY.md §1.1; node 0 is the rotor).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub struct MassId(pub usize);

/// Index of a joint in [`Manipulator::joints`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub struct JointId(pub usize);

/// Index of a link in [`Manipulator::links`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub struct LinkId(pub usize);

// ---------------------------------------------------------------------------------------------
// Friction, shared by chain actuators and manipulator joints.
// ---------------------------------------------------------------------------------------------

/// Friction torque (or force, for a prismatic joint) as a function of velocity `v`:
///
/// ```text
/// f(v) = viscous * v + coulomb * clamp(v / coulomb_smoothing_velocity, -1, 1) + table(v)
/// ```
///
/// The Coulomb term is a linear ramp through zero rather than `sign(v)` so that integration
/// stays well-posed and no transcendental function is needed; the ramp width is part of the
/// model, so the runtime and generated code evaluate the same function.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Friction {
    /// Viscous coefficient, N·m·s/rad (N·s/m for prismatic joints). Invariant: ≥ 0.
    pub viscous: f64,
    /// Coulomb level, N·m (N for prismatic joints). Invariant: ≥ 0.
    pub coulomb: f64,
    /// Velocity at which the Coulomb ramp reaches full level, rad/s (m/s). Invariant: > 0.
    pub coulomb_smoothing_velocity: f64,
    /// Optional measured friction table added to the terms above.
    pub table: Option<FrictionTable>,
}

impl Friction {
    /// No friction at all (a ramp width of 1 mrad/s is kept so the struct stays valid).
    pub const NONE: Friction = Friction {
        viscous: 0.0,
        coulomb: 0.0,
        coulomb_smoothing_velocity: 1e-3,
        table: None,
    };
}

/// Velocity → torque points, linearly interpolated between points and held constant beyond
/// the first and last point.
///
/// Invariants: at least two points, `velocity` strictly increasing, all values finite,
/// `velocity.len() == torque.len()`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrictionTable {
    /// Breakpoints, rad/s (m/s for prismatic joints).
    pub velocity: Vec<f64>,
    /// Friction at each breakpoint, N·m (N).
    pub torque: Vec<f64>,
}

// ---------------------------------------------------------------------------------------------
// Chain.
// ---------------------------------------------------------------------------------------------

/// A motor rotor driving lumped inertias through springs and dampers (docs/THEORY.md §4.1).
///
/// Node 0 is the rotor, node `i + 1` is `masses[i]`; `couplings[c]` joins node `c` to node
/// `c + 1`. Invariants: `masses` is non-empty, `couplings.len() == masses.len()`, mass names
/// are unique, `output` indexes `masses`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Chain {
    /// The actuator (node 0).
    pub actuator: Actuator,
    /// Lumped inertias from the rotor outwards.
    pub masses: Vec<Mass>,
    /// Couplings from the rotor outwards.
    pub couplings: Vec<Coupling>,
    /// The mass whose motion is the plant's output.
    pub output: MassId,
    /// Requested observers.
    pub observers: ChainObservers,
    /// Requested sensorless PID controller, if any.
    pub pid: Option<Pid>,
}

/// The chain's motor: `J_m θ̈_m = k_t i − τ_reac − f(θ̇_m)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Actuator {
    /// Name of the actuator node as written in the model (used in parameter paths).
    pub name: String,
    /// Rotor inertia, kg·m². Invariant: > 0.
    pub inertia: f64,
    /// Torque constant, N·m/A. Invariant: > 0.
    pub torque_constant: f64,
    /// Back-EMF constant, V·s/rad, if given (from `back_emf` or the reciprocal of a speed
    /// constant). Invariant: > 0 when present.
    pub back_emf_constant: Option<f64>,
    /// Rotor friction.
    pub friction: Friction,
    /// Current limit, A. `f64::INFINITY` when the model gives none. Invariant: > 0.
    pub current_limit: f64,
    /// Motor encoder counts per revolution, used by the simulator's realistic sensors;
    /// [`DEFAULT_CHAIN_ENCODER_COUNTS`] when the model gives none. Invariant: > 0.
    pub encoder_counts: f64,
    /// RMS noise of the current measurement, A, used by the simulator's realistic sensors;
    /// [`DEFAULT_CURRENT_NOISE_RMS`] when the model gives none. Invariant: ≥ 0.
    pub current_noise_rms: f64,
}

/// Motor encoder counts per revolution when a chain's actuator gives none: a 4096-line
/// incremental encoder read in ×4 quadrature.
pub const DEFAULT_CHAIN_ENCODER_COUNTS: f64 = 16_384.0;
/// RMS current-measurement noise when a motor gives none, A: the order of a 12-bit ADC on a
/// shunt amplifier.
pub const DEFAULT_CURRENT_NOISE_RMS: f64 = 5e-3;

/// One lumped inertia.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mass {
    /// Name, unique within the chain.
    pub name: String,
    /// Inertia, kg·m². Invariant: > 0.
    pub inertia: f64,
}

/// A rotary spring-damper between two adjacent nodes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Coupling {
    /// Stiffness, N·m/rad. Invariant: > 0.
    pub stiffness: f64,
    /// Damping, N·m·s/rad. Invariant: ≥ 0.
    pub damping: f64,
}

/// Observers requested for a chain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChainObservers {
    /// Disturbance observer (docs/THEORY.md §3.2).
    pub disturbance: Option<DisturbanceObserver>,
    /// Reaction-torque observer (docs/THEORY.md §3.3).
    pub reaction_torque: Option<ReactionTorqueObserver>,
    /// The recursive position observer (docs/THEORY.md §5.1).
    pub position: Option<RecursivePositionObserver>,
    /// Model-based chain observer.
    pub model: Option<ModelObserver>,
}

/// `d̂ = LPF_g(k_to i + g J_mo θ̇) − g J_mo θ̇`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DisturbanceObserver {
    /// Filter bandwidth `g`, rad/s. Invariant: > 0.
    pub bandwidth: f64,
    /// Nominal inertia `J_mo`, kg·m² (defaults to the actuator's). Invariant: > 0.
    pub nominal_inertia: f64,
    /// Nominal torque constant `k_to`, N·m/A (defaults to the actuator's). Invariant: > 0.
    pub nominal_torque_constant: f64,
}

/// `τ̂_reac = LPF_g(k̂_t i + g Ĵ θ̇ − f̂(θ̇)) − g Ĵ θ̇`, with identified parameters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReactionTorqueObserver {
    /// Filter bandwidth `g`, rad/s. Invariant: > 0.
    pub bandwidth: f64,
    /// Identified rotor inertia `Ĵ`, kg·m² (defaults to the actuator's). Invariant: > 0.
    pub inertia: f64,
    /// Identified torque constant `k̂_t`, N·m/A (defaults to the actuator's). Invariant: > 0.
    pub torque_constant: f64,
    /// Identified friction `f̂` subtracted inside the filter (defaults to the actuator's).
    pub friction: Friction,
}

/// Recursive position observer: `θ_1 = θ_m − τ_1/(B s + k)`, `τ_{i+1} = τ_i − J_i s² θ_i`, …
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecursivePositionObserver {
    /// Bandwidth `g_d` of the filtered derivative `s g_d/(s + g_d)`, rad/s. Invariant: > 0.
    pub derivative_bandwidth: f64,
}

/// Model-based observer on the chain states and the reaction-torque observer's low-pass, with
/// input `(θ_m, θ̇_m)` and measurement `τ̂_reac`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelObserver {
    /// How the gain is chosen.
    pub method: ModelObserverMethod,
}

/// Gain design of the model-based chain observer.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelObserverMethod {
    /// Steady-state Kalman filter.
    Kalman {
        /// Standard deviation of an unknown torque acting on each mass, N·m. Invariant: > 0.
        process_noise: f64,
        /// Standard deviation of the reaction-torque measurement, N·m. Invariant: > 0.
        measurement_noise: f64,
    },
    /// Pole placement: one continuous pole at `-p` rad/s per state, `2 * masses.len() + 1` of
    /// them (a position and a velocity per mass, then the reaction-torque filter state; when
    /// the model gives only the first `2 n`, the last is the reaction-torque observer's
    /// bandwidth). Invariant: every `p > 0`, the count matches.
    Luenberger {
        /// Pole magnitudes, rad/s.
        poles: Vec<f64>,
    },
}

/// Which position estimate the sensorless PID controls.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PositionEstimator {
    /// The recursive position observer.
    Recursive,
    /// The model-based observer.
    Model,
}

/// Sensorless PID on one mass with disturbance compensation (docs/THEORY.md §6):
/// `i_ref = k_p e + k_d ė + k_i ∫e + d̂/k_to`, `e = θ_ref − θ̂_target`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Pid {
    /// The controlled mass.
    pub target: MassId,
    /// Which observer supplies `θ̂_target`. Invariant: that observer is present.
    pub estimator: PositionEstimator,
    /// Proportional gain, A/rad. Invariant: ≥ 0.
    pub kp: f64,
    /// Integral gain, A/(rad·s). Invariant: ≥ 0.
    pub ki: f64,
    /// Derivative gain, A·s/rad. Invariant: ≥ 0.
    pub kd: f64,
    /// Bandwidth of the filtered derivative of the estimate, rad/s. Invariant: > 0.
    pub derivative_bandwidth: f64,
    /// The specification the gains were derived from, when the model gives one instead of
    /// `kp`, `ki`, `kd` (docs/THEORY.md §6.5); `None` when the gains are written.
    pub specification: Option<PidSpecification>,
}

/// A closed-loop specification of the sensorless PID: the gains place the poles of the
/// disturbance-compensated rigid drive, `J_mo θ̈ = k_to i`, at natural frequency `ω` and damping
/// `ζ` (docs/THEORY.md §6.5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PidSpecification {
    /// `ω`, rad/s. Invariant: > 0.
    pub bandwidth: f64,
    /// `ζ`, no unit. Invariant: > 0.
    pub damping: f64,
    /// The disturbance observer's nominal inertia `J_mo` the gains were derived for, kg·m².
    pub nominal_inertia: f64,
    /// The disturbance observer's nominal torque constant `k_to`, N·m/A.
    pub nominal_torque_constant: f64,
}

// ---------------------------------------------------------------------------------------------
// Manipulator.
// ---------------------------------------------------------------------------------------------

/// A rigid transform from a parent frame to a child frame: `p_parent = R p_child + t`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Transform {
    /// Translation `t`, m.
    pub translation: [f64; 3],
    /// Rotation `R`, row-major, orthonormal with determinant +1.
    pub rotation: [[f64; 3]; 3],
}

impl Transform {
    /// The identity transform.
    pub const IDENTITY: Transform = Transform {
        translation: [0.0; 3],
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };
}

/// A serial manipulator, URDF-like.
///
/// `joints[i]` moves `links[i]` relative to the previous link (`links[i - 1]`, or the fixed
/// base for `i == 0`). The frame of `links[i]` is the joint frame: the parent link frame
/// moved by `joints[i].origin` and then by the joint motion (a rotation by `q_i` about `axis`
/// or a translation by `q_i` along it). Denavit–Hartenberg input is converted to this form by
/// the front end. Invariants: at least one joint, `joints.len() == links.len()`, names unique.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Manipulator {
    /// Gravitational acceleration in the base frame, m/s².
    pub gravity: [f64; 3],
    /// Joints from base to tip.
    pub joints: Vec<Joint>,
    /// Links from base to tip; `links[i]` is the child of `joints[i]`.
    pub links: Vec<Link>,
    /// The tool frame.
    pub tool: Tool,
    /// Requested per-joint observers.
    pub observers: ManipulatorObservers,
    /// Requested joint-space acceleration controller.
    pub acceleration: Option<AccelerationController>,
    /// Requested workspace hybrid force/position controller.
    pub force: Option<ForceController>,
}

/// Revolute or prismatic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    /// Rotation about the axis; `q` in rad.
    Revolute,
    /// Translation along the axis; `q` in m.
    Prismatic,
}

/// One joint with its motor and friction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Joint {
    /// Name, unique among joints.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Parent link frame → joint frame at `q = 0`.
    pub origin: Transform,
    /// Unit axis in the joint frame.
    pub axis: [f64; 3],
    /// Position / velocity / effort limits, if the model gives them.
    pub limits: Option<JointLimits>,
    /// The joint's motor, if the model gives one. A joint without a motor is unactuated: it
    /// adds no rotor inertia and takes no current (a model imported from a URDF has none until
    /// the user adds them). Invariant: `Some` on every joint whenever the manipulator requests
    /// an observer or a controller (they work through each joint's motor).
    pub motor: Option<Motor>,
    /// Joint-side friction.
    pub friction: Friction,
}

impl Joint {
    /// Reflected rotor inertia `N² J_r` of the joint's motor, kg·m² (kg); 0 without a motor.
    pub fn reflected_rotor_inertia(&self) -> f64 {
        self.motor.as_ref().map_or(0.0, |motor| {
            motor.gear_ratio * motor.gear_ratio * motor.rotor_inertia
        })
    }

    /// The motor, for code that runs only when every joint has one (observers, controllers
    /// and the simulator's scenarios, which the front end allows only then). A joint without
    /// a motor, which never reaches such code from a checked model, gives
    /// [`Motor::PLACEHOLDER`].
    pub fn motor_or_placeholder(&self) -> &Motor {
        self.motor.as_ref().unwrap_or(&Motor::PLACEHOLDER)
    }
}

/// Joint limits in joint units (rad or m, rad/s or m/s, N·m or N).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointLimits {
    /// Lower position limit. Invariant: `lower < upper`.
    pub lower: f64,
    /// Upper position limit.
    pub upper: f64,
    /// Velocity limit, if given. Invariant: > 0.
    pub velocity: Option<f64>,
    /// Effort limit, if given. Invariant: > 0.
    pub effort: Option<f64>,
}

/// A motor driving a joint through a gear: joint effort `= gear_ratio · torque_constant · I`,
/// reflected rotor inertia `= gear_ratio² · rotor_inertia`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Motor {
    /// Rotor inertia on the motor side, kg·m² (kg for a linear motor). Invariant: ≥ 0.
    pub rotor_inertia: f64,
    /// Motor torque constant, N·m/A (N/A for a linear motor). Invariant: > 0.
    pub torque_constant: f64,
    /// Gear ratio `N` (motor turns per joint turn). Invariant: > 0.
    pub gear_ratio: f64,
    /// Current limit, A; `f64::INFINITY` if not given. Invariant: > 0.
    pub current_limit: f64,
    /// Nominal joint-side inertia `J_n` used by the joint's observers and acceleration
    /// controller, kg·m² (kg). Defaults to the reflected rotor inertia `N² J_r` when the model
    /// gives none. Invariant: > 0.
    pub nominal_inertia: f64,
    /// Nominal joint-side torque constant `K_tn = N k_t`, N·m/A (defaults to the true one).
    /// Invariant: > 0.
    pub nominal_torque_constant: f64,
    /// Position encoder counts per joint revolution (per metre of travel for a prismatic
    /// joint), used by the simulator's realistic sensors; defaults to
    /// [`DEFAULT_REVOLUTE_ENCODER_COUNTS`] or [`DEFAULT_PRISMATIC_ENCODER_COUNTS`].
    /// Invariant: > 0.
    pub encoder_counts: f64,
    /// RMS noise of the current measurement, A, used by the simulator's realistic sensors;
    /// [`DEFAULT_CURRENT_NOISE_RMS`] when the model gives none. Invariant: ≥ 0.
    pub current_noise_rms: f64,
}

impl Motor {
    /// What [`Joint::motor_or_placeholder`] returns for a joint without a motor: unit
    /// constants, no rotor, and a zero current limit, so a controller that reached it would
    /// command no current.
    pub const PLACEHOLDER: Motor = Motor {
        rotor_inertia: 0.0,
        torque_constant: 1.0,
        gear_ratio: 1.0,
        current_limit: 0.0,
        nominal_inertia: 1.0,
        nominal_torque_constant: 1.0,
        encoder_counts: DEFAULT_REVOLUTE_ENCODER_COUNTS,
        current_noise_rms: 0.0,
    };
}

/// Encoder counts per joint revolution when a revolute joint's motor gives none: 2²⁰, the
/// class of absolute encoder a direct-drive motor carries.
pub const DEFAULT_REVOLUTE_ENCODER_COUNTS: f64 = 1_048_576.0;
/// Encoder counts per metre when a prismatic joint's motor gives none (1 µm per count).
pub const DEFAULT_PRISMATIC_ENCODER_COUNTS: f64 = 1e6;

/// A rigid link's inertial parameters, expressed in the link frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Link {
    /// Name, unique among links.
    pub name: String,
    /// Mass, kg. Invariant: ≥ 0 (a massless link must then have a zero inertia tensor).
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub center_of_mass: [f64; 3],
    /// Inertia tensor about the centre of mass in link-frame axes, kg·m², symmetric.
    /// Invariant: positive semi-definite and the principal moments satisfy the triangle
    /// inequality (positive definite whenever `mass > 0`).
    pub inertia: [[f64; 3]; 3],
}

/// The tool frame: fixed to one link.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tool {
    /// The link it is fixed to.
    pub link: LinkId,
    /// Link frame → tool frame.
    pub origin: Transform,
}

/// Per-joint observers for a manipulator (each joint uses its motor's nominal values).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ManipulatorObservers {
    /// Disturbance observer bandwidth per the model, rad/s, if requested.
    pub disturbance: Option<JointObserver>,
    /// Torque estimator (reaction-torque observer with the interactive torque), if requested.
    pub reaction_torque: Option<JointObserver>,
}

/// Bandwidth of a per-joint observer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointObserver {
    /// Filter bandwidth `g`, rad/s, one per joint. Invariant: each > 0.
    pub bandwidth: Vec<f64>,
}

/// Joint-space acceleration controller with disturbance compensation:
/// `q̈_ref = q̈_cmd + K_v (q̇_cmd − q̇) + K_p (q_cmd − q)`,
/// `I_ref = (J_n q̈_ref + τ̂_dis)/K_tn`, saturated at the current limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AccelerationController {
    /// Position gain per joint, 1/s². Invariant: ≥ 0.
    pub kp: Vec<f64>,
    /// Velocity gain per joint, 1/s. Invariant: ≥ 0.
    pub kv: Vec<f64>,
}

/// A task-space axis of the tool frame origin, in base-frame coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TaskAxis {
    /// Translation along base x.
    X,
    /// Translation along base y.
    Y,
    /// Translation along base z.
    Z,
    /// Rotation about base x.
    Rx,
    /// Rotation about base y.
    Ry,
    /// Rotation about base z.
    Rz,
}

impl TaskAxis {
    /// Every axis, in the order of the tool Jacobian's rows.
    pub const ALL: [TaskAxis; 6] = [
        TaskAxis::X,
        TaskAxis::Y,
        TaskAxis::Z,
        TaskAxis::Rx,
        TaskAxis::Ry,
        TaskAxis::Rz,
    ];

    /// Row of this axis in the 6-row tool Jacobian (`vx vy vz wx wy wz`).
    pub const fn jacobian_row(self) -> usize {
        match self {
            TaskAxis::X => 0,
            TaskAxis::Y => 1,
            TaskAxis::Z => 2,
            TaskAxis::Rx => 3,
            TaskAxis::Ry => 4,
            TaskAxis::Rz => 5,
        }
    }

    /// The axis as a model writes it (`x`, `ry`, …).
    pub const fn name(self) -> &'static str {
        match self {
            TaskAxis::X => "x",
            TaskAxis::Y => "y",
            TaskAxis::Z => "z",
            TaskAxis::Rx => "rx",
            TaskAxis::Ry => "ry",
            TaskAxis::Rz => "rz",
        }
    }
}

/// Workspace hybrid force/position control (docs/THEORY.md §10):
/// `ẍ_ref = S_p(K_p(x_cmd − x) − K_v ẋ) + S_f K_f (F_cmd − F̂)`,
/// `q̈_ref = J⁻¹(ẍ_ref − J̇ q̇)`, then the per-joint acceleration controller.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForceController {
    /// Axes under force control. Invariant: disjoint from `position_axes`.
    pub force_axes: Vec<TaskAxis>,
    /// Axes under position control.
    pub position_axes: Vec<TaskAxis>,
    /// Position gain, 1/s². Invariant: ≥ 0.
    pub kp: f64,
    /// Velocity gain, 1/s. Invariant: ≥ 0.
    pub kv: f64,
    /// Force gain, (m/s²)/N. Invariant: ≥ 0.
    pub kf: f64,
    /// Velocity gain on the force axes, 1/s (`0` when the model gives none: the law of
    /// Murakami, Yu & Ohnishi (1993), which leaves a force axis undamped in free space,
    /// docs/THEORY.md §10.3). Invariant: ≥ 0.
    pub force_damping: f64,
    /// Damping `λ` of the damped least-squares inverse `Jᵀ(J Jᵀ + λ² I)⁻¹` used near
    /// singularities (in the units of the Jacobian's rows). Invariant: > 0.
    pub singularity_damping: f64,
}
