//! Closed-loop sensorless force control with the generated `Controller` driving the runtime's
//! simulated arm against the runtime's wall, under the conditions of the `force-step` and
//! `force-sine` scenarios (`plantc_runtime::manipulator::scenarios::force`): the same working
//! configuration, wall ([`force::wall_for`]: normal along the force axis through the initial
//! tool position, stiffness `ω_f²/K_f`, damping ratio 0.3, `ω_f` a quarter of the estimator
//! bandwidth), force command (−y), +x position move, start (the arm held at rest against
//! gravity, the observers started from the first measurement), realistic sensors (the models'
//! 2²⁴-count encoders, backward-difference velocity, 5 mA current noise) and analysis windows.
//!
//! Figures (targets: correlation ≥ 0.99, estimation RMS error ≤ 3 % of the commanded
//! amplitude, tracking bounds in [`tracking_rms_bound`]): correlation of the estimated and the
//! true contact force (from the step, or after the sine's transient), the RMS estimation error
//! after the transient relative to the commanded amplitude (step height 10 N, sine amplitude
//! 5 N), and the RMS tracking error of the true force against the command after the transient,
//! relative to the same amplitude. The runtime's reference controller runs beside the
//! generated one on the same measurements and references: the generated controller is the
//! same law, so their force estimates and current references coincide up to rounding, sample
//! by sample. The runtime's own scenario (same seed, same sensors) closes its loop through the
//! reference controller alone and must reach the same figures: the two closed loops coincide
//! up to rounding until a rounding difference moves one true position across an encoder count
//! (with 2²⁴ counts that happens on the three-joint arm during the position move), after
//! which they follow by a one-count different path.

mod manipulator_control_driver;

use manipulator_control_driver::{GeneratedController, compile_model, manipulator, model_text};
use nalgebra::{DVector, Vector6};
use plantc_codegen::Float;
use plantc_dsl::ir::TaskAxis;
use plantc_runtime::manipulator::Arm;
use plantc_runtime::manipulator::control::{HybridForceController, TaskReference, task_axes};
use plantc_runtime::manipulator::scenarios::{self, force};
use plantc_runtime::manipulator::simulation::ArmSimulation;
use plantc_runtime::metrics::{correlation, rms_error};
use plantc_runtime::scenario::RunOptions;
use plantc_tests::compare::normalised_error;

/// Seed of the sensor noise.
const SEED: u64 = 7;

/// What one closed-loop run measured.
struct ForceFigures {
    correlation: f64,
    estimate_rms_relative: f64,
    tracking_rms_relative: f64,
    final_true_force: f64,
    /// Largest true contact force before the force command starts, N.
    start_force_peak: f64,
    near_singular_samples: usize,
    /// Every sample of the run, for the comparison with the reference controller's trace.
    series: ForceSeries,
}

/// Per-sample outputs of one closed-loop run.
#[derive(Default)]
struct ForceSeries {
    /// Estimated contact force along the force axis, N.
    estimate: Vec<f64>,
    /// True contact force along the force axis, N.
    truth: Vec<f64>,
    /// Current reference of each joint (outer index), A.
    currents: Vec<Vec<f64>>,
    /// The runtime's reference controller on the same measurements: its force estimate, N.
    reference_estimate: Vec<f64>,
    /// And its current references, per joint, A.
    reference_currents: Vec<Vec<f64>>,
}

fn run_generated(
    file: &str,
    profile: force::Profile,
    duration: f64,
    realistic_sensors: bool,
) -> ForceFigures {
    let (model, source_map) = compile_model(&model_text(file));
    let arm_ir = manipulator(&model);
    let arm = Arm::new(arm_ir);
    let gains = arm_ir.force.as_ref().expect("force controller");
    let estimator = arm_ir
        .observers
        .reaction_torque
        .as_ref()
        .expect("estimator");
    let force_axis = *gains
        .force_axes
        .iter()
        .find(|axis| matches!(axis, TaskAxis::X | TaskAxis::Y | TaskAxis::Z))
        .expect("a translational force axis");
    let axes = task_axes(gains);
    let force_row = force_axis.jacobian_row();
    let force_index = axes
        .iter()
        .position(|&axis| axis == force_axis)
        .expect("force axis is a task row");
    let initial_positions = force::working_configuration(&arm, arm_ir, &axes);
    let (initial_tool_position, initial_rotation) = arm.tool_pose(&initial_positions);
    let lowest_bandwidth = estimator
        .bandwidth
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let wall = force::wall_for(
        force_row,
        &initial_tool_position,
        lowest_bandwidth,
        gains.kf,
    );
    let moving_row = gains
        .position_axes
        .iter()
        .copied()
        .filter(|axis| matches!(axis, TaskAxis::X | TaskAxis::Y | TaskAxis::Z))
        .min()
        .map(|axis| axis.jacobian_row());
    let mut simulation = ArmSimulation::new(
        &arm,
        &initial_positions,
        model.sample_time,
        realistic_sensors,
        SEED,
    );
    simulation.set_wall(Some(wall));
    simulation.hold_at_rest();
    let mut controller = GeneratedController::start(&model, &source_map, Float::F64);
    let mut reference_controller =
        HybridForceController::new(&model, &arm, arm_ir).expect("the model has a force controller");
    let rotation_rows: [[f64; 3]; 3] =
        std::array::from_fn(|row| std::array::from_fn(|column| initial_rotation[(row, column)]));
    let window_start = force::error_window_start(profile);
    let correlation_start = force::correlation_window_start(profile);
    let (mut estimates, mut truths) = (Vec::new(), Vec::new());
    let (mut steady_estimates, mut steady_truths, mut steady_commands) =
        (Vec::new(), Vec::new(), Vec::new());
    let mut near_singular_samples = 0;
    let mut final_true_force = 0.0;
    let mut start_force_peak = 0.0_f64;
    let mut series = ForceSeries {
        currents: vec![Vec::new(); arm_ir.joints.len()],
        reference_currents: vec![Vec::new(); arm_ir.joints.len()],
        ..ForceSeries::default()
    };
    let total_steps = (duration / model.sample_time).round() as usize;
    for step in 0..total_steps {
        let time = step as f64 * model.sample_time;
        let measurement = simulation.measure();
        let mut position_command = initial_tool_position;
        if let (force::Profile::Step, Some(row)) = (profile, moving_row) {
            position_command[row] += force::POSITION_MOVE
                * force::smooth_unit_step((time - force::MOVE_START) / force::MOVE_DURATION);
        }
        let force_command = -force::force_magnitude(profile, time);
        let mut force_vector = [0.0; 6];
        force_vector[force_row] = force_command;
        let output = controller.step(
            &measurement.positions,
            &measurement.velocities,
            &measurement.currents,
            &[position_command.x, position_command.y, position_command.z],
            &rotation_rows,
            &force_vector,
        );
        let reference_output = reference_controller.step(
            &arm,
            &measurement,
            &TaskReference {
                position: position_command,
                rotation: initial_rotation,
                force: Vector6::from_column_slice(&force_vector),
            },
        );
        let contact = simulation.tool_contact_force()[force_row];
        near_singular_samples += usize::from(output.near_singular);
        if time < force::START_TIME {
            start_force_peak = start_force_peak.max(contact.abs());
        }
        if time >= correlation_start {
            estimates.push(output.force_estimate[force_index]);
            truths.push(contact);
        }
        if time >= window_start {
            steady_estimates.push(output.force_estimate[force_index]);
            steady_truths.push(contact);
            steady_commands.push(force_command);
        }
        final_true_force = contact;
        series.estimate.push(output.force_estimate[force_index]);
        series.truth.push(contact);
        for (joint, current) in series.currents.iter_mut().zip(&output.current_reference) {
            joint.push(*current);
        }
        series
            .reference_estimate
            .push(reference_output.force_estimate[force_index]);
        for (joint, current) in series
            .reference_currents
            .iter_mut()
            .zip(reference_output.current_reference.iter())
        {
            joint.push(*current);
        }
        simulation
            .advance(&DVector::from_vec(output.current_reference))
            .expect("the closed loop stays finite");
    }
    let amplitude = profile.amplitude();
    ForceFigures {
        correlation: correlation(&estimates, &truths),
        estimate_rms_relative: rms_error(&steady_estimates, &steady_truths) / amplitude,
        tracking_rms_relative: rms_error(&steady_truths, &steady_commands) / amplitude,
        final_true_force,
        start_force_peak,
        near_singular_samples,
        series,
    }
}

/// What the runtime's own scenario measured with its reference controller.
struct ReferenceRun {
    correlation: f64,
    estimate_rms_relative: f64,
    tracking_rms_relative: f64,
    /// Largest true contact force before the force command starts, N.
    start_force_peak: f64,
}

/// The runtime's own scenario with its reference controller, same seed and sensors.
fn run_reference(file: &str, scenario: &str, realistic_sensors: bool) -> ReferenceRun {
    let (model, _) = compile_model(&model_text(file));
    let outcome = scenarios::run(
        &model,
        manipulator(&model),
        scenario,
        &RunOptions {
            duration: None,
            realistic_sensors,
            seed: SEED,
            progress: None,
        },
    )
    .expect("the scenario runs");
    let figure = |name: &str| {
        *outcome
            .summary
            .get(name)
            .unwrap_or_else(|| panic!("summary has {name}"))
    };
    ReferenceRun {
        correlation: figure("force_correlation"),
        estimate_rms_relative: figure("force_estimate_rms_error_relative"),
        tracking_rms_relative: figure("force_tracking_rms_error_relative"),
        start_force_peak: figure("start_force_peak_n"),
    }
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
/// different order of operations; measured within 4e-13 before the two ran on shared samples
/// (when each closed its own loop), so the bound leaves a wide factor.
const LOCKSTEP_TOLERANCE: f64 = 1e-9;
/// Largest difference of a figure of this run and of the runtime's scenario (figures relative
/// to the amplitude, or the correlation). The two closed loops differ by one encoder count
/// from the first rounding-induced count flip on (module docs); measured at most 7e-5 (the
/// three-joint sine's estimate RMS error, 2.636 % against 2.643 %), so the bound is 7 times
/// that, and still 40 times finer than the targets' margins.
const FIGURE_TOLERANCE: f64 = 5e-4;

/// Compares the generated controller's force estimate and current references with the
/// reference controller's on the same samples.
fn assert_lockstep(label: &str, series: &ForceSeries) {
    let mut pairs = vec![(
        "force estimate".to_owned(),
        &series.estimate,
        &series.reference_estimate,
    )];
    for (joint, (ours, theirs)) in series
        .currents
        .iter()
        .zip(&series.reference_currents)
        .enumerate()
    {
        pairs.push((format!("joint {joint} current reference"), ours, theirs));
    }
    for (name, ours, theirs) in pairs {
        let error = normalised_error(ours, theirs);
        println!("{label}: {name} differs by {error:.2e} of its peak");
        assert!(
            error <= LOCKSTEP_TOLERANCE,
            "{label}: the generated and the reference controller differ in {name} by {error:e} \
             of its peak"
        );
    }
}

/// Runs the generated controller and the runtime's reference in the scenario of `profile` and
/// asserts the targets.
fn check(file: &str, profile: force::Profile, realistic_sensors: bool) {
    let (scenario, duration) = match profile {
        force::Profile::Step => ("force-step", force::STEP_DEFAULT_DURATION),
        force::Profile::Sine => ("force-sine", force::SINE_DEFAULT_DURATION),
    };
    let generated = run_generated(file, profile, duration, realistic_sensors);
    let reference = run_reference(file, scenario, realistic_sensors);
    let label = format!("{file} {scenario} (realistic sensors: {realistic_sensors})");
    let figures = format!(
        "{label}: generated controller: correlation {:.5}, estimate RMS error {:.3} % of the \
         amplitude, tracking RMS error {:.3} %, final true force {:.3} N, start force peak \
         {:.3e} N, {} near-singular samples; runtime reference controller: correlation {:.5}, \
         estimate RMS error {:.3} %, tracking RMS error {:.3} %, start force peak {:.3e} N",
        generated.correlation,
        100.0 * generated.estimate_rms_relative,
        100.0 * generated.tracking_rms_relative,
        generated.final_true_force,
        generated.start_force_peak,
        generated.near_singular_samples,
        reference.correlation,
        100.0 * reference.estimate_rms_relative,
        100.0 * reference.tracking_rms_relative,
        reference.start_force_peak,
    );
    println!("{figures}");
    assert!(generated.correlation >= CORRELATION_TARGET, "{figures}");
    assert!(
        generated.estimate_rms_relative <= ESTIMATE_RMS_TARGET,
        "{figures}"
    );
    assert!(
        generated.tracking_rms_relative <= tracking_rms_bound(profile),
        "{figures}"
    );
    if profile == force::Profile::Step {
        // The force loop holds the commanded 10 N at the end of the step.
        assert!(
            (generated.final_true_force + force::FORCE_LEVEL).abs() < 0.05 * force::FORCE_LEVEL,
            "{label}: final force {}",
            generated.final_true_force
        );
    }
    assert_eq!(
        generated.near_singular_samples, 0,
        "the working pose is regular"
    );
    // Bumpless start: no contact force before the force command starts.
    for (who, peak) in [
        ("generated", generated.start_force_peak),
        ("reference", reference.start_force_peak),
    ] {
        assert!(
            peak <= START_FORCE_BOUND,
            "{label}: the {who} controller pushed {peak} N into the wall before the force \
             command"
        );
    }
    // Same law on the same samples: the two controllers coincide up to rounding, sample by
    // sample; the scenario's own loop reaches the same figures.
    assert_lockstep(&label, &generated.series);
    for (what, ours, theirs) in [
        ("correlation", generated.correlation, reference.correlation),
        (
            "estimate RMS error",
            generated.estimate_rms_relative,
            reference.estimate_rms_relative,
        ),
        (
            "tracking RMS error",
            generated.tracking_rms_relative,
            reference.tracking_rms_relative,
        ),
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
    check("two-link-arm.plant", force::Profile::Step, true);
}

/// Sine, realistic sensors. Measured: correlation 0.9994, RMS error 2.47 % of the 5 N
/// amplitude, of which about 2.2 % is the estimator's lag (`ω/(g√2)` at 1 Hz and 200 rad/s);
/// tracking RMS error 12.7 %.
#[test]
fn two_link_arm_force_sine_with_the_generated_controller() {
    check("two-link-arm.plant", force::Profile::Sine, true);
}

/// Sine, ideal sensors. Measured: correlation 0.9994, RMS error 2.40 %, tracking
/// RMS error 12.7 %.
#[test]
fn two_link_arm_force_sine_with_ideal_sensors_meets_the_targets() {
    check("two-link-arm.plant", force::Profile::Sine, false);
}

/// Step on the three-joint direct-drive arm, realistic sensors. Measured: correlation 0.9975,
/// RMS error 0.62 %, tracking RMS error 0.105 %, at most 6.5 mN of contact force before the
/// step (6.0 N when the observers started from zero state with the arm unpowered).
#[test]
fn three_dof_direct_drive_force_step_with_the_generated_controller() {
    check("three-dof-direct-drive.plant", force::Profile::Step, true);
}

/// Sine on the three-joint direct-drive arm, realistic sensors. Measured: correlation 0.9993,
/// RMS error 2.64 %, tracking RMS error 18.6 %.
#[test]
fn three_dof_direct_drive_force_sine_with_the_generated_controller() {
    check("three-dof-direct-drive.plant", force::Profile::Sine, true);
}
