//! Example manipulator models built directly in Rust, for tests and benchmarks that must not
//! depend on the parser.
//!
//! * [`two_link_arm`]: `models/two-link-arm.plant` converted to SI by hand (the planar
//!   vertical arm with a closed-form `M`, `C`, `g`).
//! * [`spatial_three_joint_arm`]: a revolute–prismatic–revolute arm with skewed axes, joint
//!   origins with non-trivial roll–pitch–yaw, full (non-diagonal) inertia tensors and an offset
//!   tool frame, so that no term of the general algorithms is trivially zero.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Rotation3, Vector3};
use plantc_dsl::ir::{
    AccelerationController, Discretization, ForceController, Friction, Joint, JointKind,
    JointLimits, JointObserver, Link, LinkId, Manipulator, ManipulatorObservers, Model, Motor,
    Plant, TaskAxis, Tool, Transform,
};

/// URDF roll–pitch–yaw rotation `Rz(yaw) Ry(pitch) Rx(roll)`, row-major.
pub fn rotation_from_rpy(roll: f64, pitch: f64, yaw: f64) -> [[f64; 3]; 3] {
    let rotation = Rotation3::from_euler_angles(roll, pitch, yaw);
    let matrix = rotation.matrix();
    [
        [matrix[(0, 0)], matrix[(0, 1)], matrix[(0, 2)]],
        [matrix[(1, 0)], matrix[(1, 1)], matrix[(1, 2)]],
        [matrix[(2, 0)], matrix[(2, 1)], matrix[(2, 2)]],
    ]
}

fn transform(translation: [f64; 3], rpy: [f64; 3]) -> Transform {
    Transform {
        translation,
        rotation: rotation_from_rpy(rpy[0], rpy[1], rpy[2]),
    }
}

/// Encoder counts per revolution of the direct-drive motors of both fixtures (2²⁴, as in
/// `models/two-link-arm.plant`).
const DIRECT_DRIVE_ENCODER_COUNTS: f64 = 16_777_216.0;

fn motor(rotor_inertia: f64, torque_constant: f64, gear_ratio: f64, nominal_inertia: f64) -> Motor {
    Motor {
        rotor_inertia,
        torque_constant,
        gear_ratio,
        current_limit: 15.0,
        nominal_inertia,
        nominal_torque_constant: gear_ratio * torque_constant,
        encoder_counts: DIRECT_DRIVE_ENCODER_COUNTS,
        current_noise_rms: plantc_dsl::ir::DEFAULT_CURRENT_NOISE_RMS,
    }
}

fn friction(viscous: f64, coulomb: f64) -> Friction {
    Friction {
        viscous,
        coulomb,
        coulomb_smoothing_velocity: 0.02,
        table: None,
    }
}

/// A rod-like inertia tensor `R diag(moments) Rᵀ`, row-major.
fn rotated_inertia(moments: [f64; 3], rpy: [f64; 3]) -> [[f64; 3]; 3] {
    let rotation =
        Matrix3::from_fn(|row, column| rotation_from_rpy(rpy[0], rpy[1], rpy[2])[row][column]);
    let tensor = rotation * Matrix3::from_diagonal(&Vector3::from(moments)) * rotation.transpose();
    [
        [tensor[(0, 0)], tensor[(0, 1)], tensor[(0, 2)]],
        [tensor[(1, 0)], tensor[(1, 1)], tensor[(1, 2)]],
        [tensor[(2, 0)], tensor[(2, 1)], tensor[(2, 2)]],
    ]
}

fn model(name: &str, manipulator: Manipulator) -> Model {
    Model {
        name: name.to_owned(),
        sample_time: 1e-3,
        discretization: Discretization::Zoh,
        uncertainties: Vec::new(),
        plant: Plant::Manipulator(manipulator),
    }
}

/// `models/two-link-arm.plant` in SI: uniform rods `l = 0.5 m`, `m1 = 2 kg`, `m2 = 1 kg`,
/// centres of mass at mid-length, `I = m l²/12` about z, gravity `−9.81 m/s²` along y.
pub fn two_link_arm() -> Model {
    let (l1, l2, m1, m2) = (0.5, 0.5, 2.0, 1.0);
    let rod = |mass: f64, length: f64| {
        let transverse = mass * length * length / 12.0;
        [
            [1e-4, 0.0, 0.0],
            [0.0, transverse, 0.0],
            [0.0, 0.0, transverse],
        ]
    };
    let joints = vec![
        Joint {
            name: "shoulder".into(),
            kind: JointKind::Revolute,
            origin: Transform::IDENTITY,
            axis: [0.0, 0.0, 1.0],
            limits: Some(JointLimits {
                lower: -PI,
                upper: PI,
                velocity: Some(6.0),
                effort: None,
            }),
            motor: Some(motor(0.01, 2.0, 1.0, 0.3)),
            friction: friction(0.05, 0.2),
        },
        Joint {
            name: "elbow".into(),
            kind: JointKind::Revolute,
            origin: transform([l1, 0.0, 0.0], [0.0; 3]),
            axis: [0.0, 0.0, 1.0],
            limits: Some(JointLimits {
                lower: -170f64.to_radians(),
                upper: 170f64.to_radians(),
                velocity: Some(6.0),
                effort: None,
            }),
            motor: Some(motor(0.005, 1.0, 1.0, 0.1)),
            friction: friction(0.03, 0.1),
        },
    ];
    let links = vec![
        Link {
            name: "upper_arm".into(),
            mass: m1,
            center_of_mass: [l1 / 2.0, 0.0, 0.0],
            inertia: rod(m1, l1),
        },
        Link {
            name: "forearm".into(),
            mass: m2,
            center_of_mass: [l2 / 2.0, 0.0, 0.0],
            inertia: rod(m2, l2),
        },
    ];
    model(
        "two-link-arm",
        Manipulator {
            gravity: [0.0, -9.81, 0.0],
            joints,
            links,
            tool: Tool {
                link: LinkId(1),
                origin: transform([l2, 0.0, 0.0], [0.0; 3]),
            },
            observers: ManipulatorObservers {
                disturbance: Some(JointObserver {
                    bandwidth: vec![200.0, 200.0],
                }),
                reaction_torque: Some(JointObserver {
                    bandwidth: vec![200.0, 200.0],
                }),
            },
            acceleration: Some(AccelerationController {
                kp: vec![400.0, 400.0],
                kv: vec![40.0, 40.0],
            }),
            force: Some(ForceController {
                force_axes: vec![TaskAxis::Y],
                position_axes: vec![TaskAxis::X],
                kp: 400.0,
                kv: 40.0,
                kf: 2.0,
                force_damping: 80.0,
                singularity_damping: 0.01,
            }),
        },
    )
}

/// A revolute–prismatic–revolute arm with skewed axes, non-trivial joint origins, full
/// inertia tensors and an offset, rotated tool frame. Gravity along −z; force control along
/// z with position control in x and y.
pub fn spatial_three_joint_arm() -> Model {
    let joints = vec![
        Joint {
            name: "base_yaw".into(),
            kind: JointKind::Revolute,
            origin: transform([0.0, 0.0, 0.1], [0.0; 3]),
            axis: [0.0, 0.0, 1.0],
            limits: None,
            motor: Some(motor(2e-4, 0.1, 50.0, 0.8)),
            friction: friction(0.4, 0.5),
        },
        Joint {
            name: "slide".into(),
            kind: JointKind::Prismatic,
            origin: transform([0.05, 0.02, 0.3], [PI / 2.0, 0.1, 0.2]),
            axis: [0.2, 0.1, 0.97],
            limits: Some(JointLimits {
                lower: -0.3,
                upper: 0.3,
                velocity: Some(0.5),
                effort: None,
            }),
            motor: Some(motor(1e-4, 0.2, 200.0, 5.0)),
            friction: friction(2.0, 1.0),
        },
        Joint {
            name: "wrist".into(),
            kind: JointKind::Revolute,
            origin: transform([0.4, -0.05, 0.03], [-0.3, 0.5, 0.7]),
            axis: [0.1, -0.3, 0.95],
            limits: Some(JointLimits {
                lower: -2.5,
                upper: 2.5,
                velocity: Some(3.0),
                effort: None,
            }),
            motor: Some(motor(5e-5, 0.05, 80.0, 0.4)),
            friction: friction(0.1, 0.2),
        },
    ];
    let links = vec![
        Link {
            name: "turret".into(),
            mass: 4.0,
            center_of_mass: [0.02, -0.01, 0.15],
            inertia: rotated_inertia([0.05, 0.06, 0.03], [0.2, -0.1, 0.4]),
        },
        Link {
            name: "carriage".into(),
            mass: 2.5,
            center_of_mass: [0.2, 0.03, -0.02],
            inertia: rotated_inertia([0.01, 0.04, 0.035], [0.5, 0.3, -0.2]),
        },
        Link {
            name: "hand".into(),
            mass: 1.2,
            center_of_mass: [0.05, 0.04, 0.1],
            inertia: rotated_inertia([0.004, 0.005, 0.003], [-0.4, 0.2, 0.9]),
        },
    ];
    model(
        "spatial-three-joint-arm",
        Manipulator {
            gravity: [0.0, 0.0, -9.81],
            joints,
            links,
            tool: Tool {
                link: LinkId(2),
                origin: transform([0.1, 0.05, 0.15], [0.3, -0.2, 0.1]),
            },
            observers: ManipulatorObservers {
                disturbance: Some(JointObserver {
                    bandwidth: vec![150.0, 150.0, 150.0],
                }),
                reaction_torque: Some(JointObserver {
                    bandwidth: vec![150.0, 150.0, 150.0],
                }),
            },
            acceleration: Some(AccelerationController {
                kp: vec![400.0, 400.0, 400.0],
                kv: vec![40.0, 40.0, 40.0],
            }),
            force: Some(ForceController {
                force_axes: vec![TaskAxis::Z],
                position_axes: vec![TaskAxis::X, TaskAxis::Y],
                kp: 400.0,
                kv: 40.0,
                kf: 0.1,
                force_damping: 80.0,
                singularity_damping: 0.01,
            }),
        },
    )
}

/// The manipulator inside a model built by this module.
///
/// Invariant: every model built here is a manipulator, so this never fails for them; for
/// any other model it returns `None`.
pub fn manipulator_of(model: &Model) -> Option<&Manipulator> {
    match &model.plant {
        Plant::Manipulator(manipulator) => Some(manipulator),
        Plant::Chain(_) => None,
    }
}
