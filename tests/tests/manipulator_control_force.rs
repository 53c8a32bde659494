//! Closed-loop sensorless force control with the generated `Controller` closing the loop of
//! the runtime's `force-step` and `force-sine` scenarios
//! (`plantc_runtime::manipulator::scenarios::force`) through their force-law hook
//! (`scenarios::run_with_force_law`): the very set-up `plantc simulate` runs with the
//! runtime's own controller — working configuration, wall ([`force::wall_for`]: normal along
//! the force axis through the initial tool position, stiffness `ω_f²/K_f`, damping ratio 0.3,
//! `ω_f` a quarter of the estimator bandwidth), force command (−y), +x position move,
//! realistic sensors (the models' 2²⁴-count encoders, backward-difference velocity, 5 mA
//! current noise), analysis windows and summary figures.
//!
//! Figures (targets: correlation ≥ 0.99, estimation RMS error ≤ 3 % of the commanded
//! amplitude, tracking bounds in [`tracking_rms_bound`]): correlation of the estimated and the
//! true contact force (from the step, or after the sine's transient), the RMS estimation error
//! after the transient relative to the commanded amplitude (step height 10 N, sine amplitude
//! 5 N), and the RMS tracking error of the true force against the command after the transient,
//! relative to the same amplitude. The runtime's own reference controller runs the same
//! scenario (same seed, same sensors): the generated controller is the same law, so the two
//! traces coincide up to rounding, sample by sample in every column, and so do the figures.

#[macro_use]
mod manipulator_control_driver;

use manipulator_control_driver::{ControllerUnderTest, compile_model, manipulator, model_text};
use nalgebra::DVector;
use plantc_runtime::manipulator::control::{ForceControlOutput, JointMeasurement, TaskReference};
use plantc_runtime::manipulator::observers::TorqueEstimate;
use plantc_runtime::manipulator::scenarios::{self, force};
use plantc_runtime::scenario::{Outcome, RunOptions};
use plantc_runtime::trace::Trace;
use plantc_tests::compare::assert_agrees_to_peak_fraction;

/// Seed of the sensor noise.
const SEED: u64 = 7;

/// The generated controller (the code the build script compiled into the test crate) as the
/// force law of the runtime's scenarios.
struct GeneratedLaw<C>(C);

impl<C: ControllerUnderTest> force::ForceLaw for GeneratedLaw<C> {
    fn step(
        &mut self,
        measurement: &JointMeasurement,
        reference: &TaskReference,
    ) -> ForceControlOutput {
        let rotation_rows: [[f64; 3]; 3] = std::array::from_fn(|row| {
            std::array::from_fn(|column| reference.rotation[(row, column)])
        });
        let position = reference.position;
        let output = self.0.step(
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
/// commanded amplitude. Measured (seed 7): steps 0.035 % (three joints) and 0.088 % (two links);
/// sines 12.7 % (two links, ideal or realistic sensors alike) and 17.2 % (three joints): at the
/// sine's 1 Hz the force loop (natural frequency a quarter of the estimator's bandwidth) lags
/// the command by a deterministic phase, which sensor noise changes by 0.02 points. The bounds
/// are 5× the steps' worst and 1.2× the sines' worst.
fn tracking_rms_bound(profile: force::Profile) -> f64 {
    match profile {
        force::Profile::Step => 0.005,
        force::Profile::Sine => 0.2,
    }
}
/// Largest difference of a sample of the generated and the reference closed loop, ÷ the peak
/// of that trace column over the run. Both run the same law in f64 in a different order of
/// operations; measured at most 3.5e-11 (the true force of the three-joint sine; the estimates,
/// commands and measurements within 8e-13), so the bound leaves a factor of about 30.
const LOCKSTEP_TOLERANCE: f64 = 1e-9;
/// The same for the simulated plant's true joint positions and velocities
/// (`<joint>.position_true`, `<joint>.velocity_true`): pressed against the wall the joints
/// barely move (peaks down to 0.014 rad and 0.0011 rad/s), so the integrated rounding
/// differences are large against the peak: measured at most 5.9e-10 (the elbow velocity of the
/// three-joint sine); the bound leaves a factor of 17.
const TRUE_JOINT_STATE_TOLERANCE: f64 = 1e-8;

/// Compares every column of the generated run's trace with the reference run's, sample by
/// sample: to [`LOCKSTEP_TOLERANCE`] (or [`TRUE_JOINT_STATE_TOLERANCE`]) of its peak, or
/// exactly for a column that is zero throughout (the singularity flag, the out-of-plane
/// coordinate of a planar arm).
fn assert_same_trace(label: &str, generated: &Trace, reference: &Trace) {
    let names = |trace: &Trace| -> Vec<String> {
        trace
            .columns()
            .iter()
            .map(|column| column.name.clone())
            .collect()
    };
    assert_eq!(names(generated), names(reference), "{label}: trace columns");
    for name in names(reference) {
        let (ours, theirs) = (
            generated.column(&name).unwrap_or_default(),
            reference.column(&name).unwrap_or_default(),
        );
        if theirs.iter().all(|value| *value == 0.0) {
            assert_eq!(
                ours, theirs,
                "{label}: {name} is zero throughout in the reference"
            );
        } else {
            let tolerance = if name.ends_with(".position_true") || name.ends_with(".velocity_true")
            {
                TRUE_JOINT_STATE_TOLERANCE
            } else {
                LOCKSTEP_TOLERANCE
            };
            assert_agrees_to_peak_fraction(&format!("{label}: {name}"), &ours, &theirs, tolerance);
        }
    }
}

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
    let mut law = GeneratedLaw(generated);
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
    // Same law, same sensors and seed: the closed loops coincide up to rounding, sample by
    // sample, and so do their figures.
    assert_same_trace(&label, &generated.trace, &reference.trace);
    for (what, (ours, theirs)) in [
        ("correlation", correlation),
        ("estimate RMS error", estimate_rms),
        ("tracking RMS error", tracking_rms),
    ] {
        assert!(
            (ours - theirs).abs() < 1e-6,
            "{label}: {what} {ours} (generated) against {theirs} (reference)"
        );
    }
}

/// Step, realistic sensors. Measured (seed 7): correlation 0.9976, RMS error 0.25 %,
/// tracking RMS error 0.088 %.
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

/// Step on the three-joint direct-drive arm, realistic sensors. Measured: correlation 0.9977,
/// RMS error 0.60 %, tracking RMS error 0.035 %.
#[test]
fn three_dof_direct_drive_force_step_with_the_generated_controller() {
    check(
        "three-dof-direct-drive.plant",
        force::Profile::Step,
        true,
        compiled_controller!(generated::three_dof_direct_drive, f64),
    );
}

/// Sine on the three-joint direct-drive arm, realistic sensors. Measured: correlation 0.9992,
/// RMS error 2.76 %, tracking RMS error 17.2 %.
#[test]
fn three_dof_direct_drive_force_sine_with_the_generated_controller() {
    check(
        "three-dof-direct-drive.plant",
        force::Profile::Sine,
        true,
        compiled_controller!(generated::three_dof_direct_drive, f64),
    );
}
