//! Derived facts about a checked model: every parameter by path, chain modes, tool pose.
//!
//! In: an [`ir::Model`] (its invariants hold). Out: plain numbers for `plantc inspect` and
//! for tools that check plantc's figures independently.
//!
//! # Parameter paths
//! The keys are the [`crate::SourceMap`] paths: `sample_time`, `<actuator>.inertia`,
//! `<mass>.inertia`, `coupling.<a>-<b>.stiffness`, `observer.<kind>.<property>`,
//! `controller.<kind>.<property>`, `joint.<j>.motor.gear_ratio`, `link.<l>.com.x`,
//! `link.<l>.inertia.ixx`, … Per-joint observer and controller values get the joint name as
//! a last component (`observer.disturbance.bandwidth.shoulder`). Joint origins and the tool
//! are reported as translation `x, y, z` and URDF `roll, pitch, yaw` of the IR transform
//! (so a DH row appears converted). Infinite values (no current limit) are left out.
//!
//! # Chain modes
//! The undamped chain `M θ̈ + K θ = 0` (docs/THEORY.md §4.2) with `M = diag(J_m, J_1, …, J_n)` and the
//! tridiagonal `K` (`K[c][c] += k`, `K[c+1][c+1] += k`, `K[c][c+1] = K[c+1][c] = −k` for
//! coupling `c`) has modes `K v = ω² M v`. With the Cholesky factor `M = L Lᵀ` this is the
//! symmetric problem `(L⁻¹ K L⁻ᵀ) y = ω² y`, `v = L⁻ᵀ y`. A free chain has exactly one rigid
//! mode `ω = 0`; eigenvalues below `1e-12 · λ_max` (rounding) are reported as exactly 0.
//! Shapes are scaled to `max |v_i| = 1` with the first component of magnitude above 1e-9
//! positive.

use std::collections::BTreeMap;

use nalgebra::DMatrix;

use crate::ir;
use crate::lower::kinematics;
use crate::numeric::{self, NumericalError};

/// Natural frequencies and mode shapes of a chain (motor included).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Modes {
    /// Angular natural frequencies, rad/s, ascending; the first is the rigid mode, 0.
    pub frequencies_rad_s: Vec<f64>,
    /// `shapes[mode][node]`, node 0 the motor; normalised as in the module docs.
    pub shapes: Vec<Vec<f64>>,
}

/// Total inertia of a chain, motor included, kg·m².
pub fn total_inertia(chain: &ir::Chain) -> f64 {
    chain.actuator.inertia + chain.masses.iter().map(|mass| mass.inertia).sum::<f64>()
}

/// Mass and stiffness matrices of a chain (node 0 the motor).
pub fn chain_matrices(chain: &ir::Chain) -> (DMatrix<f64>, DMatrix<f64>) {
    let nodes = chain.masses.len() + 1;
    let mut mass = DMatrix::zeros(nodes, nodes);
    mass[(0, 0)] = chain.actuator.inertia;
    for (index, lumped) in chain.masses.iter().enumerate() {
        mass[(index + 1, index + 1)] = lumped.inertia;
    }
    let mut stiffness = DMatrix::zeros(nodes, nodes);
    for (index, coupling) in chain.couplings.iter().enumerate() {
        let k = coupling.stiffness;
        stiffness[(index, index)] += k;
        stiffness[(index + 1, index + 1)] += k;
        stiffness[(index, index + 1)] -= k;
        stiffness[(index + 1, index)] -= k;
    }
    (mass, stiffness)
}

/// The modes of a chain (see the module docs). An error when the eigenproblem cannot be
/// solved in floating point (inertias and stiffnesses hundreds of orders of magnitude apart);
/// the front end reports it for a model that compiles, so a checked model's modes exist.
pub fn chain_modes(chain: &ir::Chain) -> Result<Modes, NumericalError> {
    let (mass, stiffness) = chain_matrices(chain);
    modes_of(&mass, &stiffness)
}

/// Solves `K v = ω² M v` for a symmetric positive definite `M` and symmetric `K`.
pub fn modes_of(mass: &DMatrix<f64>, stiffness: &DMatrix<f64>) -> Result<Modes, NumericalError> {
    let nodes = mass.nrows();
    let not_finite = NumericalError {
        what: "natural frequencies",
        size: (nodes, nodes),
        failure: numeric::Failure::NotFinite,
    };
    let Some(cholesky) = mass.clone().cholesky() else {
        // Positive finite inertias always have a Cholesky factor; non-finite ones do not.
        return Err(not_finite);
    };
    let lower = cholesky.l();
    let identity = DMatrix::<f64>::identity(nodes, nodes);
    let lower_inverse = lower
        .clone()
        .solve_lower_triangular(&identity)
        .unwrap_or_else(|| identity.clone());
    let symmetric = &lower_inverse * stiffness * lower_inverse.transpose();
    // Symmetrise against rounding before the symmetric solver.
    let symmetric = (&symmetric + symmetric.transpose()) * 0.5;
    let eigen = numeric::symmetric_eigen(symmetric)?;
    let largest = eigen
        .eigenvalues
        .iter()
        .fold(0.0_f64, |acc, value| acc.max(value.abs()));
    let mut modes: Vec<(f64, Vec<f64>)> = (0..nodes)
        .map(|index| {
            let eigenvalue = eigen.eigenvalues[index];
            let frequency = if eigenvalue <= 1e-12 * largest {
                0.0
            } else {
                eigenvalue.sqrt()
            };
            let shape = lower_inverse.transpose() * eigen.eigenvectors.column(index);
            (frequency, normalise_shape(shape.iter().copied().collect()))
        })
        .collect();
    if modes
        .iter()
        .any(|(frequency, shape)| !frequency.is_finite() || shape.iter().any(|v| !v.is_finite()))
    {
        return Err(not_finite);
    }
    modes.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(Modes {
        frequencies_rad_s: modes.iter().map(|(frequency, _)| *frequency).collect(),
        shapes: modes.into_iter().map(|(_, shape)| shape).collect(),
    })
}

fn normalise_shape(shape: Vec<f64>) -> Vec<f64> {
    let largest = shape
        .iter()
        .fold(0.0_f64, |acc, value| acc.max(value.abs()));
    if largest == 0.0 {
        return shape;
    }
    let sign = shape
        .iter()
        .find(|value| value.abs() / largest > 1e-9)
        .map_or(1.0, |value| value.signum());
    shape
        .into_iter()
        .map(|value| value * sign / largest)
        .collect()
}

/// Every physical parameter in SI, keyed by path (see the module docs).
pub fn parameters(model: &ir::Model) -> BTreeMap<String, f64> {
    let mut out = BTreeMap::new();
    out.insert("sample_time".to_owned(), model.sample_time);
    match &model.plant {
        ir::Plant::Chain(chain) => chain_parameters(chain, &mut out),
        ir::Plant::Manipulator(manipulator) => manipulator_parameters(manipulator, &mut out),
    }
    out.retain(|_, value| value.is_finite());
    out
}

fn friction_parameters(
    prefix: &str,
    table_name: &str,
    friction: &ir::Friction,
    out: &mut BTreeMap<String, f64>,
) {
    out.insert(format!("{prefix}viscous"), friction.viscous);
    out.insert(format!("{prefix}coulomb"), friction.coulomb);
    out.insert(
        format!("{prefix}coulomb_smoothing"),
        friction.coulomb_smoothing_velocity,
    );
    if let Some(table) = &friction.table {
        for (index, (velocity, torque)) in table.velocity.iter().zip(&table.torque).enumerate() {
            out.insert(format!("{prefix}{table_name}.{index}.velocity"), *velocity);
            out.insert(format!("{prefix}{table_name}.{index}.torque"), *torque);
        }
    }
}

fn chain_parameters(chain: &ir::Chain, out: &mut BTreeMap<String, f64>) {
    let actuator = &chain.actuator;
    let name = &actuator.name;
    out.insert(format!("{name}.inertia"), actuator.inertia);
    out.insert(format!("{name}.torque_constant"), actuator.torque_constant);
    if let Some(back_emf) = actuator.back_emf_constant {
        out.insert(format!("{name}.back_emf"), back_emf);
    }
    out.insert(format!("{name}.current_limit"), actuator.current_limit);
    out.insert(format!("{name}.encoder_counts"), actuator.encoder_counts);
    out.insert(format!("{name}.current_noise"), actuator.current_noise_rms);
    friction_parameters(
        &format!("{name}."),
        "friction_table",
        &actuator.friction,
        out,
    );
    for mass in &chain.masses {
        out.insert(format!("{}.inertia", mass.name), mass.inertia);
    }
    let mut node_names = vec![name.clone()];
    node_names.extend(chain.masses.iter().map(|mass| mass.name.clone()));
    for (index, coupling) in chain.couplings.iter().enumerate() {
        let path = format!("coupling.{}-{}", node_names[index], node_names[index + 1]);
        out.insert(format!("{path}.stiffness"), coupling.stiffness);
        out.insert(format!("{path}.damping"), coupling.damping);
    }
    let observers = &chain.observers;
    if let Some(observer) = &observers.disturbance {
        out.insert(
            "observer.disturbance.bandwidth".to_owned(),
            observer.bandwidth,
        );
        out.insert(
            "observer.disturbance.nominal_inertia".to_owned(),
            observer.nominal_inertia,
        );
        out.insert(
            "observer.disturbance.nominal_torque_constant".to_owned(),
            observer.nominal_torque_constant,
        );
    }
    if let Some(observer) = &observers.reaction_torque {
        out.insert(
            "observer.reaction_torque.bandwidth".to_owned(),
            observer.bandwidth,
        );
        out.insert(
            "observer.reaction_torque.inertia".to_owned(),
            observer.inertia,
        );
        out.insert(
            "observer.reaction_torque.torque_constant".to_owned(),
            observer.torque_constant,
        );
        friction_parameters(
            "observer.reaction_torque.",
            "friction_table",
            &observer.friction,
            out,
        );
    }
    if let Some(observer) = &observers.position {
        out.insert(
            "observer.position.derivative_bandwidth".to_owned(),
            observer.derivative_bandwidth,
        );
    }
    match observers.model.as_ref().map(|observer| &observer.method) {
        Some(ir::ModelObserverMethod::Kalman {
            process_noise,
            measurement_noise,
        }) => {
            out.insert("observer.model.process_noise".to_owned(), *process_noise);
            out.insert(
                "observer.model.measurement_noise".to_owned(),
                *measurement_noise,
            );
        }
        Some(ir::ModelObserverMethod::Luenberger { poles }) => {
            for (index, pole) in poles.iter().enumerate() {
                out.insert(format!("observer.model.poles.{index}"), *pole);
            }
        }
        None => {}
    }
    if let Some(pid) = &chain.pid {
        out.insert("controller.pid.kp".to_owned(), pid.kp);
        out.insert("controller.pid.ki".to_owned(), pid.ki);
        out.insert("controller.pid.kd".to_owned(), pid.kd);
        out.insert(
            "controller.pid.derivative_bandwidth".to_owned(),
            pid.derivative_bandwidth,
        );
    }
}

fn transform_parameters(prefix: &str, transform: &ir::Transform, out: &mut BTreeMap<String, f64>) {
    for (axis, value) in ["x", "y", "z"].iter().zip(transform.translation) {
        out.insert(format!("{prefix}{axis}"), value);
    }
    let rpy = kinematics::rpy_of(&transform.rotation);
    for (angle, value) in ["roll", "pitch", "yaw"].iter().zip(rpy) {
        out.insert(format!("{prefix}{angle}"), value);
    }
}

fn manipulator_parameters(manipulator: &ir::Manipulator, out: &mut BTreeMap<String, f64>) {
    for (axis, value) in ["x", "y", "z"].iter().zip(manipulator.gravity) {
        out.insert(format!("gravity.{axis}"), value);
    }
    for joint in &manipulator.joints {
        let path = format!("joint.{}", joint.name);
        transform_parameters(&format!("{path}.origin."), &joint.origin, out);
        for (axis, value) in ["x", "y", "z"].iter().zip(joint.axis) {
            out.insert(format!("{path}.axis.{axis}"), value);
        }
        if let Some(limits) = &joint.limits {
            out.insert(format!("{path}.limits.lower"), limits.lower);
            out.insert(format!("{path}.limits.upper"), limits.upper);
            if let Some(velocity) = limits.velocity {
                out.insert(format!("{path}.limits.velocity"), velocity);
            }
            if let Some(effort) = limits.effort {
                out.insert(format!("{path}.limits.effort"), effort);
            }
        }
        if let Some(motor) = &joint.motor {
            out.insert(format!("{path}.motor.rotor_inertia"), motor.rotor_inertia);
            out.insert(
                format!("{path}.motor.torque_constant"),
                motor.torque_constant,
            );
            out.insert(format!("{path}.motor.gear_ratio"), motor.gear_ratio);
            out.insert(format!("{path}.motor.current_limit"), motor.current_limit);
            out.insert(
                format!("{path}.motor.nominal_inertia"),
                motor.nominal_inertia,
            );
            out.insert(
                format!("{path}.motor.nominal_torque_constant"),
                motor.nominal_torque_constant,
            );
            out.insert(format!("{path}.motor.encoder_counts"), motor.encoder_counts);
            out.insert(
                format!("{path}.motor.current_noise"),
                motor.current_noise_rms,
            );
        }
        friction_parameters(&format!("{path}.friction."), "table", &joint.friction, out);
    }
    for link in &manipulator.links {
        let path = format!("link.{}", link.name);
        out.insert(format!("{path}.mass"), link.mass);
        for (axis, value) in ["x", "y", "z"].iter().zip(link.center_of_mass) {
            out.insert(format!("{path}.com.{axis}"), value);
        }
        let inertia = &link.inertia;
        let entries = [
            ("ixx", inertia[0][0]),
            ("iyy", inertia[1][1]),
            ("izz", inertia[2][2]),
            ("ixy", inertia[0][1]),
            ("ixz", inertia[0][2]),
            ("iyz", inertia[1][2]),
        ];
        for (name, value) in entries {
            out.insert(format!("{path}.inertia.{name}"), value);
        }
    }
    transform_parameters("tool.", &manipulator.tool.origin, out);
    let observers = [
        (
            "observer.disturbance.bandwidth",
            &manipulator.observers.disturbance,
        ),
        (
            "observer.reaction_torque.bandwidth",
            &manipulator.observers.reaction_torque,
        ),
    ];
    for (path, observer) in observers {
        if let Some(observer) = observer {
            for (joint, bandwidth) in manipulator.joints.iter().zip(&observer.bandwidth) {
                out.insert(format!("{path}.{}", joint.name), *bandwidth);
            }
        }
    }
    if let Some(controller) = &manipulator.acceleration {
        for (joint, (kp, kv)) in manipulator
            .joints
            .iter()
            .zip(controller.kp.iter().zip(&controller.kv))
        {
            out.insert(format!("controller.acceleration.kp.{}", joint.name), *kp);
            out.insert(format!("controller.acceleration.kv.{}", joint.name), *kv);
        }
    }
    if let Some(controller) = &manipulator.force {
        out.insert("controller.force.kp".to_owned(), controller.kp);
        out.insert("controller.force.kv".to_owned(), controller.kv);
        out.insert("controller.force.kf".to_owned(), controller.kf);
        out.insert(
            "controller.force.force_damping".to_owned(),
            controller.force_damping,
        );
        out.insert(
            "controller.force.singularity_damping".to_owned(),
            controller.singularity_damping,
        );
    }
}

/// The tool frame in the base frame at joint positions `q` (rad or m per joint), composed
/// exactly as the IR defines it: per joint, origin then motion about/along the axis.
pub fn tool_pose(manipulator: &ir::Manipulator, q: &[f64]) -> ir::Transform {
    let mut pose = ir::Transform::IDENTITY;
    let mut link_poses = Vec::with_capacity(manipulator.joints.len());
    for (joint, position) in manipulator.joints.iter().zip(q) {
        pose = kinematics::compose(&pose, &joint.origin);
        let motion = match joint.kind {
            ir::JointKind::Revolute => kinematics::rotation(axis_angle(joint.axis, *position)),
            ir::JointKind::Prismatic => {
                kinematics::translation(joint.axis.map(|component| component * position))
            }
        };
        pose = kinematics::compose(&pose, &motion);
        link_poses.push(pose);
    }
    let link_pose = link_poses
        .get(manipulator.tool.link.0)
        .copied()
        .unwrap_or(ir::Transform::IDENTITY);
    kinematics::compose(&link_pose, &manipulator.tool.origin)
}

/// Rodrigues' rotation about a unit `axis` by `angle`.
pub fn axis_angle(axis: [f64; 3], angle: f64) -> [[f64; 3]; 3] {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let [x, y, z] = axis;
    [
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
    ]
}
