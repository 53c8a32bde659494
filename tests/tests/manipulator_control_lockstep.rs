//! Lockstep of the generated hybrid force/position `Controller` against the runtime's reference
//! controller (`plantc_runtime::manipulator::control::HybridForceController`): both get the
//! same seeded random measurement and reference sequence and must agree, sample by sample, on
//! every output the two share (current references, disturbance and external-torque
//! estimates, the estimator's acceleration, force estimate) to 1e-9 relative, and exactly on
//! the singularity flag. The joint acceleration reference is checked only through the current
//! references it produces (the runtime does not expose it).
//!
//! "Relative" is taken per output component against `max(|reference value|, 1e-3 · the
//! largest |value| that component takes over the run)`, so that a component passing through
//! zero is not held to an absolute 1e-9·0.
//!
//! Models: the two models of `models/` with a force controller (their code as the build script
//! compiled it into the test crate), plus variants of the two-link arm with Tustin
//! discretisation and a rotational position axis (generated and compiled by the test's driver),
//! so that every emitted branch (ZOH/Tustin banks, force/translation/rotation rows) is covered.

use crate::manipulator_control_driver::{
    ControllerUnderTest, GeneratedController, GeneratedOutput, compile_as_no_std_library,
    compile_model, generated_items, manipulator, model_text,
};
use nalgebra::{Rotation3, Vector3, Vector6};
use plantc_codegen::Float;
use plantc_runtime::manipulator::Arm;
use plantc_runtime::manipulator::control::{
    ForceControlOutput, HybridForceController, JointMeasurement, TaskReference,
};
use plantc_tests::compare;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const RELATIVE_TOLERANCE: f64 = 1e-9;

/// Named output vectors of one sample.
type NamedValues = Vec<(&'static str, Vec<f64>)>;
const STEPS: usize = 400;

/// Every compared value of one output, named, in a fixed order.
fn reference_values(output: &ForceControlOutput) -> NamedValues {
    vec![
        (
            "current_reference",
            output.current_reference.iter().copied().collect(),
        ),
        ("disturbance", output.disturbance.iter().copied().collect()),
        (
            "external_torque",
            output
                .torque_estimate
                .external_torque
                .iter()
                .copied()
                .collect(),
        ),
        (
            "acceleration_estimate",
            output
                .torque_estimate
                .acceleration
                .iter()
                .copied()
                .collect(),
        ),
        (
            "force_estimate",
            output.force_estimate.iter().copied().collect(),
        ),
    ]
}

fn generated_values(output: &GeneratedOutput) -> NamedValues {
    vec![
        ("current_reference", output.current_reference.clone()),
        ("disturbance", output.disturbance.clone()),
        ("external_torque", output.external_torque.clone()),
        (
            "acceleration_estimate",
            output.acceleration_estimate.clone(),
        ),
        ("force_estimate", output.force_estimate.clone()),
    ]
}

/// What a lockstep run measured.
struct LockstepReport {
    worst_relative_error: f64,
    worst_field: String,
    saturated_samples: usize,
    unsaturated_samples: usize,
    near_singular_samples: usize,
}

/// Runs `STEPS` random samples through the reference controller of the model `model_source`
/// and its generated controller `generated`, twice (with a `reset` between) and returns the
/// worst relative disagreement.
fn lockstep(
    model_source: &str,
    seed: u64,
    generated: &mut dyn ControllerUnderTest,
) -> LockstepReport {
    let (model, _) = compile_model(model_source);
    let arm_ir = manipulator(&model);
    let arm = Arm::new(arm_ir);
    let mut reference_controller =
        HybridForceController::new(&model, &arm, arm_ir).expect("the model has a force controller");
    let n = arm.dof();
    let mut random = ChaCha8Rng::seed_from_u64(seed);
    let mut samples: Vec<(NamedValues, NamedValues)> = Vec::new();
    let (mut saturated, mut unsaturated, mut near_singular) = (0, 0, 0);
    for pass in 0..2 {
        if pass == 1 {
            generated.reset();
            reference_controller = HybridForceController::new(&model, &arm, arm_ir)
                .expect("the model has a force controller");
        }
        // First pass: a random configuration within the limits. Second pass: from `q = 0`,
        // which for the example arms is stretched out (a singular task Jacobian), so the
        // damped inverse and its flag are exercised. Velocities follow a random walk with
        // measurement-like noise on top; currents span half the saturation limits, so
        // the current references both saturate and stay inside.
        let mut positions: Vec<f64> = arm_ir
            .joints
            .iter()
            .map(|joint| {
                if pass == 1 {
                    return 0.0;
                }
                let (lower, upper) = joint.limits.map_or((-2.0, 2.0), |l| (l.lower, l.upper));
                random.random_range(lower.max(-2.0)..upper.min(2.0))
            })
            .collect();
        let mut smooth_velocities = vec![0.0_f64; n];
        for _ in 0..STEPS {
            for velocity in &mut smooth_velocities {
                *velocity = (*velocity + random.random_range(-0.05..0.05)).clamp(-1.5, 1.5);
            }
            let velocities: Vec<f64> = smooth_velocities
                .iter()
                .map(|velocity| velocity + random.random_range(-0.01..0.01))
                .collect();
            for (position, velocity) in positions.iter_mut().zip(&velocities) {
                *position += 1e-3 * velocity;
            }
            let currents: Vec<f64> = arm_ir
                .joints
                .iter()
                .map(|joint| {
                    let limit = joint
                        .motor
                        .as_ref()
                        .expect("the joint has a motor")
                        .current_limit
                        .min(20.0);
                    random.random_range(-0.5 * limit..0.5 * limit)
                })
                .collect();
            let (tool_position, tool_rotation) = arm.tool_pose(&positions);
            let position_command =
                tool_position + Vector3::from_fn(|_, _| random.random_range(-0.05..0.05));
            let rotation_command = tool_rotation
                * Rotation3::from_euler_angles(
                    random.random_range(-0.2..0.2),
                    random.random_range(-0.2..0.2),
                    random.random_range(-0.2..0.2),
                )
                .matrix();
            let force_command = Vector6::from_fn(|_, _| random.random_range(-20.0..20.0));
            let measurement = JointMeasurement {
                positions: positions.clone(),
                velocities: velocities.clone(),
                currents: currents.clone(),
            };
            let expected = reference_controller.step(
                &arm,
                &measurement,
                &TaskReference {
                    position: position_command,
                    rotation: rotation_command,
                    force: force_command,
                },
            );
            let rotation_rows: [[f64; 3]; 3] = std::array::from_fn(|row| {
                std::array::from_fn(|column| rotation_command[(row, column)])
            });
            let actual = generated.step(
                &positions,
                &velocities,
                &currents,
                &[position_command.x, position_command.y, position_command.z],
                &rotation_rows,
                &std::array::from_fn(|row| force_command[row]),
            );
            assert_eq!(
                actual.near_singular, expected.near_singular,
                "near_singular differs at q = {positions:?}"
            );
            near_singular += usize::from(expected.near_singular);
            for (joint_idx, joint) in arm_ir.joints.iter().enumerate() {
                if expected.current_reference[joint_idx].abs()
                    >= joint
                        .motor
                        .as_ref()
                        .expect("the joint has a motor")
                        .current_limit
                {
                    saturated += 1;
                } else {
                    unsaturated += 1;
                }
            }
            samples.push((reference_values(&expected), generated_values(&actual)));
        }
    }
    // Per-component scale over the run.
    let first = &samples[0].0;
    let scales: Vec<Vec<f64>> = first
        .iter()
        .enumerate()
        .map(|(field, (_, values))| {
            (0..values.len())
                .map(|component| {
                    compare::worst(
                        samples
                            .iter()
                            .map(|(expected, _)| expected[field].1[component].abs()),
                    )
                })
                .collect()
        })
        .collect();
    let mut worst = (0.0_f64, String::new());
    for (index, (expected, actual)) in samples.iter().enumerate() {
        for (field, ((name, expected_values), (_, actual_values))) in
            expected.iter().zip(actual).enumerate()
        {
            assert_eq!(expected_values.len(), actual_values.len(), "{name} length");
            for (component, (&e, &a)) in expected_values.iter().zip(actual_values).enumerate() {
                let denominator = e.abs().max(1e-3 * scales[field][component]).max(1e-300);
                let relative = compare::relative_difference(a, e, denominator);
                if relative > worst.0 {
                    worst = (
                        relative,
                        format!("{name}[{component}] at sample {index}: {a} vs {e}"),
                    );
                }
            }
        }
    }
    LockstepReport {
        worst_relative_error: worst.0,
        worst_field: worst.1,
        saturated_samples: saturated,
        unsaturated_samples: unsaturated,
        near_singular_samples: near_singular,
    }
}

fn check(
    name: &str,
    source: &str,
    seed: u64,
    generated: &mut dyn ControllerUnderTest,
) -> LockstepReport {
    let report = lockstep(source, seed, generated);
    println!(
        "{name}: worst relative error {:.3e} ({}); {} saturated and {} unsaturated joint samples, \
         {} near-singular samples",
        report.worst_relative_error,
        report.worst_field,
        report.saturated_samples,
        report.unsaturated_samples,
        report.near_singular_samples
    );
    assert!(
        report.worst_relative_error <= RELATIVE_TOLERANCE,
        "{name}: {:.3e} at {}",
        report.worst_relative_error,
        report.worst_field
    );
    assert!(
        report.unsaturated_samples > 0,
        "{name}: every current saturated"
    );
    assert!(report.saturated_samples > 0, "{name}: no current saturated");
    report
}

#[test]
fn two_link_arm_agrees_with_the_reference_controller() {
    let report = check(
        "two-link-arm",
        &model_text("two-link-arm.plant"),
        1,
        &mut compiled_controller!(generated::two_link_arm, f64),
    );
    // The pass from the stretched-out pose q = 0 raises the flag; the random pose does not.
    assert!(
        report.near_singular_samples > 0,
        "the singular pose was not flagged"
    );
    assert!(
        report.near_singular_samples < 2 * STEPS,
        "every sample flagged"
    );
}

#[test]
fn three_dof_direct_drive_agrees_with_the_reference_controller() {
    check(
        "three-dof-direct-drive",
        &model_text("three-dof-direct-drive.plant"),
        2,
        &mut compiled_controller!(generated::three_dof_direct_drive, f64),
    );
}

#[test]
fn tustin_two_link_arm_without_force_damping_with_a_rotational_position_axis_agrees() {
    let source = model_text("two-link-arm.plant")
        .replace(
            "sample_time = 1 ms;",
            "sample_time = 1 ms;\n    discretization = tustin;",
        )
        .replace("force_axes = [y];", "force_axes = [x];")
        .replace("position_axes = [x];", "position_axes = [rz];")
        .replace("force_damping = 80 1/s;", "");
    assert!(source.contains("tustin") && source.contains("[rz]"));
    assert!(
        !source.contains("force_damping ="),
        "the paper's law, K_vf = 0"
    );
    // Not in `models/`, so not compiled into the test crate: generated and built here.
    let (model, source_map) = compile_model(&source);
    let report = check(
        "two-link-arm (tustin, force x, position rz, no force damping)",
        &source,
        3,
        &mut GeneratedController::start(&model, &source_map, Float::F64),
    );
    assert!(
        report.near_singular_samples > 0,
        "the singular pose was not flagged"
    );
}

#[test]
fn generated_controller_is_a_warning_free_no_std_library_in_both_precisions() {
    for file in ["two-link-arm.plant", "three-dof-direct-drive.plant"] {
        let (model, source_map) = compile_model(&model_text(file));
        for float in [Float::F64, Float::F32] {
            let items = generated_items(&model, &source_map, float);
            compile_as_no_std_library(&items)
                .unwrap_or_else(|errors| panic!("{file} {float:?}:\n{errors}"));
        }
    }
}

#[test]
fn single_precision_controller_tracks_the_double_precision_one() {
    // Same inputs, f32 arithmetic: the outputs agree to single-precision accuracy (the
    // observers are stable filters, so rounding does not accumulate).
    let (model, _) = compile_model(&model_text("two-link-arm.plant"));
    let arm = Arm::new(manipulator(&model));
    let mut double = compiled_controller!(generated::two_link_arm, f64);
    let mut single = compiled_controller!(generated_f32::two_link_arm, f32);
    let mut random = ChaCha8Rng::seed_from_u64(4);
    let mut positions = vec![0.4, 1.1];
    let mut worst = 0.0_f64;
    for _ in 0..300 {
        let velocities: Vec<f64> = (0..2).map(|_| random.random_range(-1.0..1.0)).collect();
        for (position, velocity) in positions.iter_mut().zip(&velocities) {
            *position += 1e-3 * velocity;
        }
        let currents: Vec<f64> = (0..2).map(|_| random.random_range(-3.0..3.0)).collect();
        let (tool, rotation) = arm.tool_pose(&positions);
        let rows: [[f64; 3]; 3] =
            std::array::from_fn(|row| std::array::from_fn(|column| rotation[(row, column)]));
        let target = [tool.x + 0.01, tool.y, tool.z];
        let force = [0.0, -5.0, 0.0, 0.0, 0.0, 0.0];
        let a = double.step(&positions, &velocities, &currents, &target, &rows, &force);
        let b = single.step(&positions, &velocities, &currents, &target, &rows, &force);
        let pairs = a.current_reference.iter().zip(&b.current_reference);
        let pairs = pairs.chain(a.force_estimate.iter().zip(&b.force_estimate));
        let differences =
            pairs.map(|(x, y)| compare::relative_difference(*y, *x, x.abs().max(1.0)));
        worst = compare::worst(differences.chain([worst]));
    }
    // Measured 4.7e-5: far above f32's 6e-8 because the random velocities make the
    // estimator's velocity difference over 1 ms a q̈ of order 10³ rad/s², whose inverse
    // dynamics cancels against the motor torque; bound 10× the measurement.
    println!("f32 vs f64: worst relative difference {worst:.3e}");
    assert!(worst < 5e-4, "f32 departs from f64 by {worst:.3e}");
}

#[test]
fn non_finite_position_holds_the_last_output_and_the_next_sample_continues() {
    let mut generated = compiled_controller!(generated::two_link_arm, f64);
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let force = [0.0, -5.0, 0.0, 0.0, 0.0, 0.0];
    let regular_step = |controller: &mut dyn ControllerUnderTest, positions: &[f64]| {
        controller.step(
            positions,
            &[0.1, -0.2],
            &[1.0, 0.5],
            &[0.5, 0.5, 0.0],
            &identity,
            &force,
        )
    };
    let fresh = regular_step(&mut generated, &[0.4, 1.1]);
    assert!(!fresh.near_singular);
    // A NaN position is a fault (tests/controller_faults.rs checks the flag of every model):
    // the output is the last valid one, finite and inside the limits, and no observer moves,
    // so the next valid sample gives what a controller that never saw the NaN gives.
    let broken = regular_step(&mut generated, &[f64::NAN, 1.1]);
    assert_eq!(broken, fresh);
    let next = regular_step(&mut generated, &[0.401, 1.1]);
    generated.reset();
    assert_eq!(regular_step(&mut generated, &[0.4, 1.1]), fresh);
    assert_eq!(regular_step(&mut generated, &[0.401, 1.1]), next);
}
