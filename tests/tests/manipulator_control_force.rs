//! Closed-loop sensorless force control with the generated `Controller` closing the loop of
//! the runtime's `force-step` and `force-sine` scenarios
//! (`plantc_runtime::manipulator::scenarios::force`) through their force-law hook
//! (`scenarios::run_with_force_law`): the very set-up `plantc simulate` runs with the
//! runtime's own controller — working configuration, wall ([`force::wall_for`]: normal along
//! the force axis through the initial tool position, stiffness `ω_f²/K_f`, damping ratio 0.3,
//! `ω_f` a quarter of the estimator bandwidth), force command (−y), +x position move,
//! realistic sensors (the models' 2²⁴-count encoders, backward-difference velocity, 5 mA
//! current noise), start (the arm held at rest against gravity, the observers started from the
//! first measurement), analysis windows and summary figures.
//!
//! Figures (targets: correlation ≥ 0.99, estimation RMS error ≤ 3 % of the commanded
//! amplitude, tracking bounds in [`tracking_rms_bound`]): correlation of the estimated and the
//! true contact force (from the step, or after the sine's transient), the RMS estimation error
//! after the transient relative to the commanded amplitude (step height 10 N, sine amplitude
//! 5 N), and the RMS tracking error of the true force against the command after the transient,
//! relative to the same amplitude. The runtime's reference controller runs beside the
//! generated one on the same measurements and references: the generated controller is the
//! same law, so their outputs coincide up to rounding, sample by sample. The runtime's own
//! scenario (same seed, same sensors) closes its loop through the reference controller alone
//! and must reach the same figures: the two closed loops coincide up to rounding until a
//! rounding difference moves one true position across an encoder count (with 2²⁴ counts that
//! happens on the three-joint arm during the position move), after which they follow a
//! one-count different path, so their traces are not compared sample by sample.

use crate::manipulator_control_driver::{
    ControllerUnderTest, compile_model, manipulator, model_text,
};
use nalgebra::DVector;
use plantc_runtime::manipulator::Arm;
use plantc_runtime::manipulator::control::{
    ForceControlOutput, HybridForceController, JointMeasurement, TaskReference,
};
use plantc_runtime::manipulator::observers::TorqueEstimate;
use plantc_runtime::manipulator::scenarios::{self, force};
use plantc_runtime::scenario::{Outcome, RunOptions};
use plantc_tests::compare::assert_agrees_to_peak_fraction;

/// Seed of the sensor noise.
const SEED: u64 = 7;

/// The generated controller (the code the build script compiled into the test crate) as the
/// force law of the runtime's scenarios, with the runtime's reference controller stepped on
/// the same samples beside it.
struct GeneratedLaw<'a, C> {
    generated: C,
    arm: &'a Arm,
    reference: HybridForceController,
    /// Every output component (force estimates, then current references): its name, the
    /// generated controller's series and the reference controller's.
    series: Vec<(String, Vec<f64>, Vec<f64>)>,
}

impl<C: ControllerUnderTest> force::ForceLaw for GeneratedLaw<'_, C> {
    fn step(
        &mut self,
        measurement: &JointMeasurement,
        reference: &TaskReference,
    ) -> ForceControlOutput {
        let output = self.generated_step(measurement, reference);
        let beside = self.reference.step(self.arm, measurement, reference);
        let components = output
            .force_estimate
            .iter()
            .zip(beside.force_estimate.iter())
            .enumerate()
            .map(|(row, pair)| (format!("force estimate {row}"), pair))
            .chain(
                output
                    .current_reference
                    .iter()
                    .zip(beside.current_reference.iter())
                    .enumerate()
                    .map(|(joint, pair)| (format!("joint {joint} current reference"), pair)),
            );
        for (index, (name, (ours, theirs))) in components.enumerate() {
            if index == self.series.len() {
                self.series.push((name, Vec::new(), Vec::new()));
            }
            self.series[index].1.push(*ours);
            self.series[index].2.push(*theirs);
        }
        output
    }
}

impl<C: ControllerUnderTest> GeneratedLaw<'_, C> {
    fn generated_step(
        &mut self,
        measurement: &JointMeasurement,
        reference: &TaskReference,
    ) -> ForceControlOutput {
        let rotation_rows: [[f64; 3]; 3] = std::array::from_fn(|row| {
            std::array::from_fn(|column| reference.rotation[(row, column)])
        });
        let position = reference.position;
        let output = self.generated.step(
            &measurement.positions,
            &measurement.velocities,
            &measurement.currents,
            &[position.x, position.y, position.z],
            &rotation_rows,
            &std::array::from_fn(|row| reference.force[row]),
        );
        ForceControlOutput {
            current_reference: DVector::from_vec(output.current_reference),
            disturbance: DVector::from_vec(output.disturbance),
            torque_estimate: TorqueEstimate {
                external_torque: DVector::from_vec(output.external_torque),
                acceleration: DVector::from_vec(output.acceleration_estimate),
            },
            force_estimate: DVector::from_vec(output.force_estimate),
            near_singular: output.near_singular,
        }
    }
}

/// A summary figure of a scenario run.
fn figure(outcome: &Outcome, name: &str) -> f64 {
    *outcome
        .summary
        .get(name)
        .unwrap_or_else(|| panic!("the summary has {name}"))
}

/// Lowest accepted correlation of estimated and true contact force.
const CORRELATION_TARGET: f64 = 0.99;
/// Highest accepted RMS estimation error after the transient, ÷ the commanded amplitude.
const ESTIMATE_RMS_TARGET: f64 = 0.03;
/// Highest accepted RMS error of the true force against the command after the transient, ÷ the
/// commanded amplitude. Measured (seed 7): steps 0.105 % (three joints) and 0.088 % (two links);
/// sines 12.7 % (two links, ideal or realistic sensors alike) and 18.6 % (three joints): at the
/// sine's 1 Hz the force loop (natural frequency a quarter of the estimator's bandwidth) lags
/// the command by a deterministic phase, which sensor noise changes by 0.02 points. The bounds
/// are 5× the steps' worst and 1.2× the sines' worst.
fn tracking_rms_bound(profile: force::Profile) -> f64 {
    match profile {
        force::Profile::Step => 0.005,
        force::Profile::Sine => 0.2,
    }
}
/// Largest true contact force accepted before the force command starts, N: the start must
/// command no force. Measured (seed 7) with the observers started from the first measurement
/// and the arm held at rest: 0 N (two links), 6.5 mN (three joints, realistic sensors); from a
/// zero observer state with the arm unpowered, 0.13 N and 6.0 N at 18 ms.
const START_FORCE_BOUND: f64 = 0.5;
/// Largest difference of a sample of the generated and the reference controller on the same
/// samples, ÷ the peak of that series over the run. Both run the same law in f64 in a
/// different order of operations; measured within 6e-14 on shared samples, so the bound
/// leaves a wide factor.
const LOCKSTEP_TOLERANCE: f64 = 1e-9;
/// Largest difference of a figure of the generated controller's run and of the runtime's
/// scenario (figures relative to the amplitude, or the correlation). The two closed loops
/// differ by one encoder count from the first rounding-induced count flip on (module docs);
/// measured at most 7e-5 (the three-joint sine's estimate RMS error, 2.636 % against
/// 2.643 %), so the bound is 7 times that, and still 40 times finer than the targets' margins.
const FIGURE_TOLERANCE: f64 = 5e-4;

/// Runs the scenario of `profile` with the runtime's reference controller and with `generated`,
/// the generated controller of the model in `file`, and asserts the targets and the agreement
/// of the two runs.
fn check(
    file: &str,
    profile: force::Profile,
    realistic_sensors: bool,
    generated: impl ControllerUnderTest,
) {
    let scenario = match profile {
        force::Profile::Step => scenarios::FORCE_STEP.name,
        force::Profile::Sine => scenarios::FORCE_SINE.name,
    };
    let (model, _) = compile_model(&model_text(file));
    let arm = manipulator(&model);
    let options = RunOptions {
        duration: None,
        realistic_sensors,
        seed: SEED,
        progress: None,
    };
    let reference = scenarios::run(&model, arm, scenario, &options).expect("the scenario runs");
    let runtime_arm = Arm::new(arm);
    let mut law = GeneratedLaw {
        generated,
        arm: &runtime_arm,
        reference: HybridForceController::new(&model, &runtime_arm, arm)
            .expect("the model has a force controller"),
        series: Vec::new(),
    };
    let generated = scenarios::run_with_force_law(&model, arm, scenario, &options, &mut law)
        .expect("the scenario runs with the generated controller");
    let label = format!("{file} {scenario} (realistic sensors: {realistic_sensors})");
    let [correlation, estimate_rms, tracking_rms] = [
        "force_correlation",
        "force_estimate_rms_error_relative",
        "force_tracking_rms_error_relative",
    ]
    .map(|name| (figure(&generated, name), figure(&reference, name)));
    let near_singular = figure(&generated, "near_singular_fraction");
    let figures = format!(
        "{label}: generated controller: correlation {:.5}, estimate RMS error {:.3} % of the \
         amplitude, tracking RMS error {:.3} %, near-singular fraction {near_singular}; runtime \
         reference controller: correlation {:.5}, estimate RMS error {:.3} %, tracking RMS \
         error {:.3} %",
        correlation.0,
        100.0 * estimate_rms.0,
        100.0 * tracking_rms.0,
        correlation.1,
        100.0 * estimate_rms.1,
        100.0 * tracking_rms.1,
    );
    println!("{figures}");
    assert!(correlation.0 >= CORRELATION_TARGET, "{figures}");
    assert!(estimate_rms.0 <= ESTIMATE_RMS_TARGET, "{figures}");
    assert!(tracking_rms.0 <= tracking_rms_bound(profile), "{figures}");
    if profile == force::Profile::Step {
        // The force loop holds the commanded 10 N at the end of the step.
        let final_force = figure(&generated, "final_force_true_n");
        assert!(
            (final_force + force::FORCE_LEVEL).abs() < 0.05 * force::FORCE_LEVEL,
            "{label}: final force {final_force}"
        );
    }
    assert_eq!(near_singular, 0.0, "the working pose is regular");
    // Bumpless start: no contact force before the force command starts.
    for (who, outcome) in [("generated", &generated), ("reference", &reference)] {
        let peak = figure(outcome, "start_force_peak_n");
        assert!(
            peak <= START_FORCE_BOUND,
            "{label}: the {who} controller pushed {peak} N into the wall before the force \
             command"
        );
    }
    // Same law on the same samples: the two controllers coincide up to rounding, sample by
    // sample; the scenario's own loop reaches the same figures.
    for (name, ours, theirs) in &law.series {
        assert_agrees_to_peak_fraction(
            &format!("{label}: {name}"),
            ours,
            theirs,
            LOCKSTEP_TOLERANCE,
        );
    }
    for (what, (ours, theirs)) in [
        ("correlation", correlation),
        ("estimate RMS error", estimate_rms),
        ("tracking RMS error", tracking_rms),
    ] {
        assert!(
            (ours - theirs).abs() < FIGURE_TOLERANCE,
            "{label}: {what} {ours} (generated) against {theirs} (reference)"
        );
    }
}

/// Step, realistic sensors. Measured (seed 7): correlation 0.9976, RMS error 0.25 %,
/// tracking RMS error 0.088 %, no contact force before the step.
#[test]
fn two_link_arm_force_step_with_the_generated_controller() {
    check(
        "two-link-arm.plant",
        force::Profile::Step,
        true,
        compiled_controller!(generated::two_link_arm, f64),
    );
}

/// Sine, realistic sensors. Measured: correlation 0.9994, RMS error 2.47 % of the 5 N
/// amplitude, of which about 2.2 % is the estimator's lag (`ω/(g√2)` at 1 Hz and 200 rad/s);
/// tracking RMS error 12.7 %.
#[test]
fn two_link_arm_force_sine_with_the_generated_controller() {
    check(
        "two-link-arm.plant",
        force::Profile::Sine,
        true,
        compiled_controller!(generated::two_link_arm, f64),
    );
}

/// Sine, ideal sensors. Measured: correlation 0.9994, RMS error 2.40 %, tracking
/// RMS error 12.7 %.
#[test]
fn two_link_arm_force_sine_with_ideal_sensors_meets_the_targets() {
    check(
        "two-link-arm.plant",
        force::Profile::Sine,
        false,
        compiled_controller!(generated::two_link_arm, f64),
    );
}

/// Step on the three-joint direct-drive arm, realistic sensors. Measured: correlation 0.9975,
/// RMS error 0.62 %, tracking RMS error 0.105 %, at most 6.5 mN of contact force before the
/// step (6.0 N when the observers started from zero state with the arm unpowered).
#[test]
fn three_dof_direct_drive_force_step_with_the_generated_controller() {
    check(
        "three-dof-direct-drive.plant",
        force::Profile::Step,
        true,
        compiled_controller!(generated::three_dof_direct_drive, f64),
    );
}

/// Sine on the three-joint direct-drive arm, realistic sensors. Measured: correlation 0.9993,
/// RMS error 2.64 %, tracking RMS error 18.6 %.
#[test]
fn three_dof_direct_drive_force_sine_with_the_generated_controller() {
    check(
        "three-dof-direct-drive.plant",
        force::Profile::Sine,
        true,
        compiled_controller!(generated::three_dof_direct_drive, f64),
    );
}
