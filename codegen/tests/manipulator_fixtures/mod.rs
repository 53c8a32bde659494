//! Manipulator IR built by hand, for the code generator's tests that must not depend on the
//! parser.
//!
//! * [`two_link_arm`]: `models/two-link-arm.plant` in SI units (closed-form `M`, `C`, `g`).
//! * [`skewed_three_joint_arm`]: revolute–prismatic–revolute with skewed axes, origins with
//!   non-trivial roll–pitch–yaw, full inertia tensors, off-axis centres of mass, an offset and
//!   rotated tool, rotor inertias and a friction table: no term of the algorithms is trivially
//!   zero.
//! * [`panda_kinematics_arm`]: 7 DOF with the Franka Emika Panda's published modified-DH
//!   kinematics and generic full inertias (the operation-count comparison).
//! * [`ur5_kinematics_arm`]: 6 DOF with the UR5's published standard-DH kinematics and generic
//!   full inertias.

#![allow(dead_code)]

use plantc_dsl::ir::{
    Friction, FrictionTable, Joint, JointKind, Link, LinkId, Manipulator, ManipulatorObservers,
    Motor, Tool, Transform,
};

const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn multiply(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut product = [[0.0; 3]; 3];
    for row in 0..3 {
        for column in 0..3 {
            product[row][column] = (0..3).map(|k| a[row][k] * b[k][column]).sum();
        }
    }
    product
}

/// URDF roll–pitch–yaw: `Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rotation_from_rpy(roll: f64, pitch: f64, yaw: f64) -> [[f64; 3]; 3] {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    let rx = [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]];
    let ry = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]];
    let rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]];
    multiply(rz, multiply(ry, rx))
}

fn motor(rotor_inertia: f64, gear_ratio: f64) -> Motor {
    Motor {
        rotor_inertia,
        torque_constant: 0.5,
        gear_ratio,
        current_limit: 10.0,
        nominal_inertia: 0.2,
        nominal_torque_constant: 0.5 * gear_ratio,
        encoder_counts: plantc_dsl::ir::DEFAULT_REVOLUTE_ENCODER_COUNTS,
        current_noise_rms: plantc_dsl::ir::DEFAULT_CURRENT_NOISE_RMS,
    }
}

fn joint(
    name: &str,
    kind: JointKind,
    origin: Transform,
    axis: [f64; 3],
    motor: Motor,
    friction: Friction,
) -> Joint {
    Joint {
        name: name.to_owned(),
        kind,
        origin,
        axis,
        limits: None,
        motor: Some(motor),
        friction,
    }
}

fn arm(joints: Vec<Joint>, links: Vec<Link>, gravity: [f64; 3], tool: Transform) -> Manipulator {
    let tool_link = LinkId(links.len() - 1);
    Manipulator {
        gravity,
        joints,
        links,
        tool: Tool {
            link: tool_link,
            origin: tool,
        },
        observers: ManipulatorObservers {
            disturbance: None,
            reaction_torque: None,
        },
        acceleration: None,
        force: None,
    }
}

/// The planar vertical two-link arm of `models/two-link-arm.plant`.
pub fn two_link_arm() -> Manipulator {
    let rod = |name: &str, mass: f64| Link {
        name: name.to_owned(),
        mass,
        center_of_mass: [0.25, 0.0, 0.0],
        inertia: [
            [1e-4, 0.0, 0.0],
            [0.0, mass * 0.25 / 12.0, 0.0],
            [0.0, 0.0, mass * 0.25 / 12.0],
        ],
    };
    let friction = |viscous, coulomb| Friction {
        viscous,
        coulomb,
        coulomb_smoothing_velocity: 0.02,
        table: None,
    };
    let joints = vec![
        joint(
            "shoulder",
            JointKind::Revolute,
            Transform::IDENTITY,
            [0.0, 0.0, 1.0],
            Motor {
                torque_constant: 2.0,
                nominal_torque_constant: 2.0,
                nominal_inertia: 0.3,
                ..motor(0.01, 1.0)
            },
            friction(0.05, 0.2),
        ),
        joint(
            "elbow",
            JointKind::Revolute,
            Transform {
                translation: [0.5, 0.0, 0.0],
                rotation: IDENTITY,
            },
            [0.0, 0.0, 1.0],
            Motor {
                torque_constant: 1.0,
                nominal_torque_constant: 1.0,
                nominal_inertia: 0.1,
                ..motor(0.005, 1.0)
            },
            friction(0.03, 0.1),
        ),
    ];
    let links = vec![rod("upper_arm", 2.0), rod("forearm", 1.0)];
    arm(
        joints,
        links,
        [0.0, -9.81, 0.0],
        Transform {
            translation: [0.5, 0.0, 0.0],
            rotation: IDENTITY,
        },
    )
}

/// A symmetric positive definite tensor with off-diagonal terms, varied by `seed`.
fn generic_inertia(seed: usize) -> [[f64; 3]; 3] {
    let s = seed as f64;
    let (ixx, iyy, izz) = (0.020 + 0.003 * s, 0.025 + 0.002 * s, 0.015 + 0.004 * s);
    let (ixy, ixz, iyz) = (
        0.0010 - 0.0002 * s,
        -0.0005 + 0.0001 * s,
        0.0008 - 0.00005 * s,
    );
    [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
}

fn generic_link(index: usize) -> Link {
    let s = index as f64;
    Link {
        name: format!("link{index}"),
        mass: 1.0 + 0.5 * s,
        center_of_mass: [0.01 * (s + 1.0), -0.02 + 0.005 * s, 0.03 - 0.004 * s],
        inertia: generic_inertia(index),
    }
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|component| component / norm)
}

/// Revolute–prismatic–revolute arm where nothing is axis-aligned.
pub fn skewed_three_joint_arm() -> Manipulator {
    let table = FrictionTable {
        velocity: vec![-1.0, -0.1, 0.0, 0.1, 1.0],
        torque: vec![-0.4, -0.3, 0.0, 0.3, 0.45],
    };
    let joints = vec![
        joint(
            "base",
            JointKind::Revolute,
            Transform {
                translation: [0.05, -0.02, 0.3],
                rotation: rotation_from_rpy(0.1, -0.2, 0.3),
            },
            unit([0.1, 0.2, 1.0]),
            motor(2e-4, 50.0),
            Friction {
                viscous: 0.1,
                coulomb: 0.3,
                coulomb_smoothing_velocity: 0.05,
                table: Some(table),
            },
        ),
        joint(
            "slide",
            JointKind::Prismatic,
            Transform {
                translation: [0.2, 0.1, -0.05],
                rotation: rotation_from_rpy(-0.4, 0.25, 0.7),
            },
            unit([1.0, -0.3, 0.2]),
            motor(1e-5, 20.0),
            Friction {
                viscous: 2.0,
                coulomb: 5.0,
                coulomb_smoothing_velocity: 0.01,
                table: None,
            },
        ),
        joint(
            "wrist",
            JointKind::Revolute,
            Transform {
                translation: [-0.1, 0.15, 0.25],
                rotation: rotation_from_rpy(0.6, 0.3, -0.5),
            },
            unit([-0.2, 1.0, 0.4]),
            motor(3e-5, 30.0),
            Friction::NONE,
        ),
    ];
    let links = (0..3).map(generic_link).collect();
    arm(
        joints,
        links,
        [0.3, -0.5, -9.7],
        Transform {
            translation: [0.04, -0.03, 0.12],
            rotation: rotation_from_rpy(0.2, -0.1, 0.4),
        },
    )
}

/// Craig's modified DH `(a_{i−1}, α_{i−1}, d_i)` as an IR joint origin:
/// `Rx(α) Tx(a) Tz(d)`, i.e. rotation `Rx(α)`, translation `(a, −d sin α, d cos α)`.
fn modified_dh_origin(a: f64, alpha: f64, d: f64) -> Transform {
    Transform {
        translation: [a, -d * alpha.sin(), d * alpha.cos()],
        rotation: rotation_from_rpy(alpha, 0.0, 0.0),
    }
}

fn revolute_z_joints(origins: Vec<Transform>) -> Vec<Joint> {
    origins
        .into_iter()
        .enumerate()
        .map(|(index, origin)| {
            joint(
                &format!("joint{index}"),
                JointKind::Revolute,
                origin,
                [0.0, 0.0, 1.0],
                motor(3e-5, 100.0),
                Friction::NONE,
            )
        })
        .collect()
}

/// 7 DOF, the Panda's published kinematics, generic full inertias, flange as tool.
pub fn panda_kinematics_arm() -> Manipulator {
    use std::f64::consts::FRAC_PI_2;
    let a = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088];
    let d = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0];
    let alpha = [
        0.0, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2,
    ];
    let origins = (0..7)
        .map(|i| modified_dh_origin(a[i], alpha[i], d[i]))
        .collect();
    let links = (0..7).map(generic_link).collect();
    arm(
        revolute_z_joints(origins),
        links,
        [0.0, 0.0, -9.81],
        modified_dh_origin(0.0, 0.0, 0.107),
    )
}

/// 6 DOF, the UR5's published standard DH kinematics, generic full inertias. Standard DH
/// `Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)` becomes: link frame `i` = after `Rz(θ_i)`, and the next
/// joint's constant origin `Tz(d_i) Tx(a_i) Rx(α_i)`; the last one is the tool.
pub fn ur5_kinematics_arm() -> Manipulator {
    use std::f64::consts::FRAC_PI_2;
    let d = [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823];
    let a = [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0];
    let alpha = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
    let standard = |i: usize| Transform {
        translation: [a[i], 0.0, d[i]],
        rotation: rotation_from_rpy(alpha[i], 0.0, 0.0),
    };
    let origins = std::iter::once(Transform::IDENTITY)
        .chain((0..5).map(standard))
        .collect();
    let links = (0..6).map(generic_link).collect();
    arm(
        revolute_z_joints(origins),
        links,
        [0.0, 0.0, -9.81],
        standard(5),
    )
}
