//! Observer tests in noise-free simulation: the joint disturbance observer's first-order step
//! response, steady-state gravity estimation, and the torque estimator / task force estimate
//! recovering a known tool force.

use nalgebra::{DVector, Vector3, Vector6};
use plantc_dsl::ir::{
    AccelerationController, Discretization, Friction, Joint, JointKind, JointObserver, Link,
    LinkId, Manipulator, ManipulatorObservers, Model, Motor, Plant, TaskAxis, Tool, Transform,
};
use plantc_runtime::manipulator::Arm;
use plantc_runtime::manipulator::control::{
    JointAccelerationController, JointReference, is_near_singular, task_force_estimate,
    task_jacobian,
};
use plantc_runtime::manipulator::fixtures::{manipulator_of, two_link_arm};
use plantc_runtime::manipulator::simulation::ArmSimulation;

const BANDWIDTH: f64 = 100.0;
const SAMPLE_TIME: f64 = 1e-3;

/// One revolute joint about z with gravity along −z (no gravity torque), no friction and the
/// nominal inertia equal to the true, constant `M = I_zz + m r² + N² J_r = 0.06 kg·m²`, so
/// the total disturbance `K_tn I − J_n q̈` is exactly the applied load.
fn single_joint(discretization: Discretization) -> Model {
    let inertia = 0.01 + 1.0 * 0.2 * 0.2 + 0.01;
    Model {
        name: "single-joint".into(),
        sample_time: SAMPLE_TIME,
        discretization,
        uncertainties: Vec::new(),
        plant: Plant::Manipulator(Manipulator {
            gravity: [0.0, 0.0, -9.81],
            joints: vec![Joint {
                name: "only".into(),
                kind: JointKind::Revolute,
                origin: Transform::IDENTITY,
                axis: [0.0, 0.0, 1.0],
                limits: None,
                motor: Some(Motor {
                    rotor_inertia: 0.01,
                    torque_constant: 0.5,
                    gear_ratio: 1.0,
                    current_limit: f64::INFINITY,
                    nominal_inertia: inertia,
                    nominal_torque_constant: 0.5,
                    encoder_counts: plantc_dsl::ir::DEFAULT_REVOLUTE_ENCODER_COUNTS,
                    current_noise_rms: plantc_dsl::ir::DEFAULT_CURRENT_NOISE_RMS,
                }),
                friction: Friction::NONE,
            }],
            links: vec![Link {
                name: "rod".into(),
                mass: 1.0,
                center_of_mass: [0.2, 0.0, 0.0],
                inertia: [[0.001, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]],
            }],
            tool: Tool {
                link: LinkId(0),
                origin: Transform::IDENTITY,
            },
            observers: ManipulatorObservers {
                disturbance: Some(JointObserver {
                    bandwidth: vec![BANDWIDTH],
                }),
                reaction_torque: None,
            },
            acceleration: Some(AccelerationController {
                kp: vec![100.0],
                kv: vec![20.0],
            }),
            force: None,
        }),
    }
}

fn hold_reference(positions: &[f64]) -> JointReference {
    JointReference {
        position: positions.to_vec(),
        velocity: vec![0.0; positions.len()],
        acceleration: vec![0.0; positions.len()],
    }
}

#[test]
fn disturbance_observer_tracks_a_step_load_with_a_first_order_response() {
    for discretization in [Discretization::Zoh, Discretization::Tustin] {
        let model = single_joint(discretization);
        let manipulator = manipulator_of(&model).expect("manipulator");
        let arm = Arm::new(manipulator);
        let mut controller =
            JointAccelerationController::new(&model, &arm, manipulator).expect("controller");
        let mut simulation = ArmSimulation::new(&arm, &[0.0], SAMPLE_TIME, false, 1);
        let (load, step_sample) = (1.5, 100usize);
        let mut worst_deviation: f64 = 0.0;
        let mut last_estimate = 0.0;
        for sample in 0..2000 {
            if sample == step_sample {
                // A load torque opposes the motor: it enters the plant with a minus sign.
                simulation.set_applied_joint_torque(&[-load]);
            }
            let measurement = simulation.measure();
            let output = controller.step(&arm, &measurement, &hold_reference(&[0.0]));
            let estimate = output.disturbance[0];
            if sample <= step_sample {
                assert!(
                    estimate.abs() < 1e-12,
                    "{discretization:?}: estimate {estimate} before the step"
                );
            } else {
                let elapsed = (sample - step_sample) as f64 * SAMPLE_TIME;
                let first_order = load * (1.0 - (-BANDWIDTH * elapsed).exp());
                worst_deviation = worst_deviation.max((estimate - first_order).abs());
            }
            last_estimate = estimate;
            simulation
                .advance(&output.current_reference)
                .expect("finite");
        }
        // The sampled observer sees the velocity only at the samples, while the continuous
        // `LPF_g` acts on the whole waveform: the two differ by O(g Ts) of the step
        // (g Ts = 0.1 here); 5 % of the load bounds it with margin.
        assert!(
            worst_deviation < 0.05 * load,
            "{discretization:?}: deviation {worst_deviation}"
        );
        assert!(
            (last_estimate - load).abs() < 1e-9 * load,
            "{discretization:?}: final {last_estimate}"
        );
        println!(
            "{discretization:?}: worst deviation from 1 − e^(−g t): {:.4} of the load",
            worst_deviation / load
        );
    }
}

#[test]
fn disturbance_observer_settles_on_the_gravity_torque_while_holding() {
    let model = two_link_arm();
    let manipulator = manipulator_of(&model).expect("manipulator");
    let arm = Arm::new(manipulator);
    let mut controller =
        JointAccelerationController::new(&model, &arm, manipulator).expect("controller");
    let hold = [0.4, 0.9];
    let mut simulation = ArmSimulation::new(&arm, &hold, model.sample_time, false, 1);
    let mut estimate = DVector::zeros(2);
    for _ in 0..1000 {
        let measurement = simulation.measure();
        let output = controller.step(&arm, &measurement, &hold_reference(&hold));
        estimate = output.disturbance;
        simulation
            .advance(&output.current_reference)
            .expect("finite");
    }
    // At rest the disturbance is the gravity torque at the (slightly sagged) position.
    let gravity = arm.gravity_torque(&simulation.positions());
    assert!(
        (&estimate - &gravity).abs().max() < 1e-6,
        "estimate {estimate} vs gravity {gravity}"
    );
    let sag: f64 = simulation
        .positions()
        .iter()
        .zip(hold)
        .map(|(q, h)| (q - h).abs())
        .fold(0.0, f64::max);
    assert!(sag < 1e-6, "position error {sag} rad after 1 s of holding");
}

#[test]
fn torque_estimator_and_task_force_estimate_recover_a_static_tool_force() {
    let model = two_link_arm();
    let manipulator = manipulator_of(&model).expect("manipulator");
    let arm = Arm::new(manipulator);
    let mut controller =
        JointAccelerationController::new(&model, &arm, manipulator).expect("controller");
    let hold = [0.5, 1.2];
    let mut simulation = ArmSimulation::new(&arm, &hold, model.sample_time, false, 1);
    // The environment pushes the tool with `environment_force`; the robot pushes back with
    // the opposite force, which is what the estimate reports.
    let environment_force = Vector6::new(3.0, -7.0, 0.0, 0.0, 0.0, 0.0);
    let jacobian = arm.tool_jacobian(&hold);
    let applied = jacobian.transpose() * environment_force;
    simulation.set_applied_joint_torque(applied.as_slice());
    let mut external_torque = DVector::zeros(2);
    for _ in 0..1000 {
        let measurement = simulation.measure();
        let output = controller.step(&arm, &measurement, &hold_reference(&hold));
        external_torque = output
            .torque_estimate
            .expect("estimator requested")
            .external_torque;
        simulation
            .advance(&output.current_reference)
            .expect("finite");
    }
    assert!(
        (&external_torque + &applied).abs().max() < 1e-6,
        "τ̂_ext {external_torque} vs {}",
        -&applied
    );
    let positions = simulation.positions();
    let task_rows = task_jacobian(&arm.tool_jacobian(&positions), &[TaskAxis::X, TaskAxis::Y]);
    let (force, near_singular) = task_force_estimate(&task_rows, &external_torque, 0.01);
    assert!(!near_singular);
    // The damped inverse biases the estimate by about λ²/σ² (σ_min ≈ 0.27 here): 0.2 %.
    let expected = Vector3::new(-3.0, 7.0, 0.0);
    for axis in 0..2 {
        assert!(
            (force[axis] - expected[axis]).abs() < 3e-3 * 7.0,
            "F̂ {force} vs {expected}"
        );
    }
}

#[test]
fn straight_arm_is_flagged_near_singular() {
    let arm = Arm::new(manipulator_of(&two_link_arm()).expect("manipulator"));
    let rows = |q: &[f64]| task_jacobian(&arm.tool_jacobian(q), &[TaskAxis::X, TaskAxis::Y]);
    assert!(is_near_singular(&rows(&[0.3, 0.0]), 0.01));
    assert!(is_near_singular(&rows(&[0.3, 0.005]), 0.01));
    assert!(!is_near_singular(&rows(&[0.3, 0.5]), 0.01));
    let (force, flagged) = task_force_estimate(
        &rows(&[0.3, 0.0]),
        &DVector::from_column_slice(&[1.0, 0.5]),
        0.01,
    );
    assert!(flagged);
    assert!(force.iter().all(|value| value.is_finite()));
}

/// In free space the torque estimator must report no external torque while the arm follows
/// large acceleration steps: every acceleration-dependent term goes through the same filter
/// and the current is the one that drove the measured acceleration. Realistic sensors
/// (differenced encoder velocity, the alignment the estimator is built for; 2²⁴ counts, 5 mA
/// noise): measured 0.062 N·m. The paper's form (the pseudo-derivative `s g/(s + g)` as the
/// acceleration, `J_n q̈` filtered once and `(M − J_n) q̈` twice, the current a period late)
/// measured 3.6 N·m here.
#[test]
fn torque_estimator_reports_nothing_in_free_space_through_acceleration_steps() {
    let model = two_link_arm();
    let manipulator = manipulator_of(&model).expect("manipulator");
    let arm = Arm::new(manipulator);
    let mut controller =
        JointAccelerationController::new(&model, &arm, manipulator).expect("controller");
    let start = [0.5, 1.2];
    let mut simulation = ArmSimulation::new(&arm, &start, model.sample_time, true, 1);
    let mut worst: f64 = 0.0;
    for step in 0..600 {
        let time = step as f64 * model.sample_time;
        // ±20 rad/s² steps every 0.1 s on both joints, position and velocity left free.
        let sign = if (time / 0.1) as usize % 2 == 0 {
            1.0
        } else {
            -1.0
        };
        let measurement = simulation.measure();
        let reference = JointReference {
            position: measurement.positions.clone(),
            velocity: measurement.velocities.clone(),
            acceleration: vec![20.0 * sign, -20.0 * sign],
        };
        let output = controller.step(&arm, &measurement, &reference);
        let estimate = output.torque_estimate.expect("estimator requested");
        // After the estimator's start-up (20 time constants of the 200 rad/s filter).
        if time >= 0.1 {
            worst = worst.max(estimate.external_torque.abs().max());
        }
        simulation
            .advance(&output.current_reference)
            .expect("finite");
    }
    assert!(worst < 0.1, "largest |τ̂_ext| in free space: {worst} N·m");
}
