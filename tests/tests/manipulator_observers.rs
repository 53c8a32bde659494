//! Lockstep tests: the generated per-joint disturbance observer, torque estimator and
//! acceleration controller of every manipulator model in `models/` against the runtime's
//! reference observers and controller, on the same seeded random measurement sequence.
//!
//! Both implement the discrete definitions of `plantc_runtime::manipulator::observers`
//! independently (codegen: coefficients folded at compile time, inverse dynamics as straight
//! line code; runtime: blocks built at run time, nalgebra Newton–Euler and CRBA). Every output
//! must agree to [`RELATIVE_TOLERANCE`] of that output's peak over the run.

use plantc_dsl::ir::{Model, Plant};
use plantc_runtime::manipulator::Arm;
use plantc_runtime::manipulator::control::{
    JointAccelerationController, JointMeasurement, JointReference,
};
use plantc_runtime::manipulator::observers::{DisturbanceObserver, TorqueEstimator};
use plantc_tests::compare;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Agreement required between generated observers and the runtime, relative to the peak.
const RELATIVE_TOLERANCE: f64 = 1e-9;
/// Samples per run.
const STEPS: usize = 3000;

fn load(file: &str) -> Model {
    let path = format!("{}/../models/{file}", env!("CARGO_MANIFEST_DIR"));
    let source = std::fs::read_to_string(&path).unwrap_or_else(|error| panic!("{path}: {error}"));
    let compiled = plantc_dsl::compile(&source);
    compiled
        .model
        .unwrap_or_else(|| panic!("{file}: {:?}", compiled.diagnostics))
}

/// Generated and reference samples of one output channel.
#[derive(Default)]
struct Channel {
    generated: Vec<f64>,
    reference: Vec<f64>,
}

impl Channel {
    fn check(&self, what: &str) {
        let agreement = compare::assert_agrees_to_peak_fraction(
            what,
            &self.generated,
            &self.reference,
            RELATIVE_TOLERANCE,
        );
        assert!(
            agreement.peak > 1e-9,
            "{what}: the run never excited this output"
        );
    }
}

macro_rules! manipulator_observer_tests {
    ($module:ident, $file:literal) => {
        mod $module {
            use super::*;
            use plantc_tests::generated::$module as generated;

            const DOF: usize = generated::DOF;

            #[test]
            fn observers_run_in_lockstep_with_the_runtime() {
                let model = load($file);
                let Plant::Manipulator(manipulator) = &model.plant else {
                    panic!("not a manipulator")
                };
                let arm = Arm::new(manipulator);
                let disturbance = manipulator
                    .observers
                    .disturbance
                    .as_ref()
                    .expect("disturbance observer");
                let reaction = manipulator
                    .observers
                    .reaction_torque
                    .as_ref()
                    .expect("torque estimator");
                let mut reference_disturbance = DisturbanceObserver::new(
                    &arm,
                    disturbance,
                    model.sample_time,
                    model.discretization,
                );
                let mut reference_estimator =
                    TorqueEstimator::new(&arm, reaction, model.sample_time, model.discretization);
                let mut generated_disturbance = generated::DisturbanceObserver::new();
                let mut generated_estimator = generated::TorqueEstimator::new();
                let mut random = ChaCha8Rng::seed_from_u64(0x5EED_0B5E);
                let mut q = [0.0f64; DOF];
                let mut qd = [0.0f64; DOF];
                let mut channels: Vec<[Channel; 3]> =
                    (0..DOF).map(|_| Default::default()).collect();
                for _ in 0..STEPS {
                    // A smooth-ish random motion with random currents, the same for both routes.
                    for joint in 0..DOF {
                        qd[joint] =
                            (qd[joint] + random.random_range(-0.2f64..0.2)).clamp(-2.0, 2.0);
                        q[joint] += qd[joint] * model.sample_time;
                    }
                    let currents: [f64; DOF] =
                        std::array::from_fn(|_| random.random_range(-3.0f64..3.0));
                    let generated_dob = generated_disturbance.step(&currents, &qd);
                    let reference_dob = reference_disturbance.step(&arm, &currents, &qd);
                    let generated_estimate = generated_estimator.step(&q, &qd, &currents);
                    let reference_estimate = reference_estimator.step(&arm, &q, &qd, &currents);
                    for joint in 0..DOF {
                        let [dob, external, acceleration] = &mut channels[joint];
                        dob.generated.push(generated_dob[joint]);
                        dob.reference.push(reference_dob[joint]);
                        external
                            .generated
                            .push(generated_estimate.external_torque[joint]);
                        external
                            .reference
                            .push(reference_estimate.external_torque[joint]);
                        acceleration
                            .generated
                            .push(generated_estimate.acceleration[joint]);
                        acceleration
                            .reference
                            .push(reference_estimate.acceleration[joint]);
                    }
                }
                for (joint, [dob, external, acceleration]) in channels.iter().enumerate() {
                    dob.check(&format!("{} disturbance estimate, joint {joint}", $file));
                    external.check(&format!(
                        "{} external torque estimate, joint {joint}",
                        $file
                    ));
                    acceleration.check(&format!("{} acceleration estimate, joint {joint}", $file));
                }
                // After reset the generated observers repeat the first sample exactly.
                generated_disturbance.reset();
                generated_estimator.reset();
                let mut fresh_disturbance = generated::DisturbanceObserver::new();
                let mut fresh_estimator = generated::TorqueEstimator::new();
                let currents = [1.0; DOF];
                assert_eq!(
                    generated_disturbance.step(&currents, &qd),
                    fresh_disturbance.step(&currents, &qd)
                );
                assert_eq!(
                    generated_estimator.step(&q, &qd, &currents),
                    fresh_estimator.step(&q, &qd, &currents)
                );
            }

            /// The single-precision observers track the double-precision ones: same
            /// definitions, rounding at 2⁻²⁴ (6e-8) relative. Observed deviations stay below
            /// 1e-6 of the peak; the tolerance leaves a factor of ten for the inverse dynamics'
            /// few hundred operations and the filters' accumulation on other models.
            #[test]
            fn single_precision_observers_track_double_precision() {
                use plantc_tests::generated_f32::$module as generated_f32;
                const SINGLE_PRECISION_TOLERANCE: f64 = 1e-5;
                let mut double_disturbance = generated::DisturbanceObserver::new();
                let mut double_estimator = generated::TorqueEstimator::new();
                let mut single_disturbance = generated_f32::DisturbanceObserver::new();
                let mut single_estimator = generated_f32::TorqueEstimator::new();
                let mut random = ChaCha8Rng::seed_from_u64(0xF32);
                let (mut q, mut qd) = ([0.0f32; DOF], [0.0f32; DOF]);
                let mut double_outputs: Vec<f64> = Vec::new();
                let mut single_outputs: Vec<f64> = Vec::new();
                for _ in 0..STEPS {
                    for joint in 0..DOF {
                        qd[joint] =
                            (qd[joint] + random.random_range(-0.2f32..0.2)).clamp(-2.0, 2.0);
                        q[joint] += qd[joint] * 1e-3;
                    }
                    let currents: [f32; DOF] =
                        std::array::from_fn(|_| random.random_range(-3.0f32..3.0));
                    let widen = |values: &[f32; DOF]| values.map(f64::from);
                    let (q64, qd64, currents64) = (widen(&q), widen(&qd), widen(&currents));
                    double_outputs.extend(double_disturbance.step(&currents64, &qd64));
                    double_outputs.extend(
                        double_estimator
                            .step(&q64, &qd64, &currents64)
                            .external_torque,
                    );
                    single_outputs.extend(single_disturbance.step(&currents, &qd).map(f64::from));
                    single_outputs.extend(
                        single_estimator
                            .step(&q, &qd, &currents)
                            .external_torque
                            .map(f64::from),
                    );
                }
                compare::assert_agrees_to_peak_fraction(
                    concat!($file, " single-precision observers"),
                    &single_outputs,
                    &double_outputs,
                    SINGLE_PRECISION_TOLERANCE,
                );
            }

            #[test]
            fn acceleration_controller_runs_in_lockstep_with_the_runtime() {
                let model = load($file);
                let Plant::Manipulator(manipulator) = &model.plant else {
                    panic!("not a manipulator")
                };
                let arm = Arm::new(manipulator);
                let mut reference_controller =
                    JointAccelerationController::new(&model, &arm, manipulator)
                        .expect("controller parts");
                let mut generated_controller = generated::AccelerationController::new();
                let mut random = ChaCha8Rng::seed_from_u64(0x00C0_4701);
                let mut channels: Vec<[Channel; 3]> =
                    (0..DOF).map(|_| Default::default()).collect();
                let mut saturated = 0usize;
                for _ in 0..STEPS {
                    let sample = |random: &mut ChaCha8Rng, magnitude: f64| -> [f64; DOF] {
                        std::array::from_fn(|_| random.random_range(-magnitude..magnitude))
                    };
                    let measurement = generated::JointMeasurement {
                        positions: sample(&mut random, 2.0),
                        velocities: sample(&mut random, 2.0),
                        currents: sample(&mut random, 3.0),
                    };
                    // Position errors up to 0.5 rad drive some joints into their current limit.
                    let reference = generated::JointReference {
                        position: std::array::from_fn(|i| {
                            measurement.positions[i] + random.random_range(-0.5f64..0.5)
                        }),
                        velocity: sample(&mut random, 1.0),
                        acceleration: sample(&mut random, 5.0),
                    };
                    let generated_output = generated_controller.step(&measurement, &reference);
                    let reference_output = reference_controller.step(
                        &arm,
                        &JointMeasurement {
                            positions: measurement.positions.to_vec(),
                            velocities: measurement.velocities.to_vec(),
                            currents: measurement.currents.to_vec(),
                        },
                        &JointReference {
                            position: reference.position.to_vec(),
                            velocity: reference.velocity.to_vec(),
                            acceleration: reference.acceleration.to_vec(),
                        },
                    );
                    let reference_estimate =
                        reference_output.torque_estimate.expect("torque estimator");
                    for joint in 0..DOF {
                        let limit = manipulator.joints[joint]
                            .motor
                            .as_ref()
                            .expect("the joint has a motor")
                            .current_limit;
                        if reference_output.current_reference[joint].abs() == limit {
                            saturated += 1;
                        }
                        let [current, disturbance, external] = &mut channels[joint];
                        current
                            .generated
                            .push(generated_output.current_reference[joint]);
                        current
                            .reference
                            .push(reference_output.current_reference[joint]);
                        disturbance
                            .generated
                            .push(generated_output.disturbance[joint]);
                        disturbance
                            .reference
                            .push(reference_output.disturbance[joint]);
                        external
                            .generated
                            .push(generated_output.torque_estimate.external_torque[joint]);
                        external
                            .reference
                            .push(reference_estimate.external_torque[joint]);
                    }
                }
                for (joint, [current, disturbance, external]) in channels.iter().enumerate() {
                    current.check(&format!("{} current reference, joint {joint}", $file));
                    disturbance.check(&format!(
                        "{} controller disturbance estimate, joint {joint}",
                        $file
                    ));
                    external.check(&format!(
                        "{} controller torque estimate, joint {joint}",
                        $file
                    ));
                }
                assert!(
                    saturated > 0,
                    "the run never reached a current limit, so saturation went untested"
                );
            }
        }
    };
}

plantc_tests::for_each_manipulator_model!(manipulator_observer_tests);
