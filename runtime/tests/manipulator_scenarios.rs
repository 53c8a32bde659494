//! Every manipulator scenario of every manipulator model (the Rust fixtures and every
//! manipulator in `models/*.plant`) runs at a reduced duration, and its summary stays within
//! bounds that would catch a regression. The bounds and the figures measured when they were
//! set are written next to each assertion.

use std::path::Path;

use plantc_dsl::ir::{Model, Plant};
use plantc_runtime::manipulator::Arm;
use plantc_runtime::manipulator::fixtures::{
    manipulator_of, spatial_three_joint_arm, two_link_arm,
};
use plantc_runtime::manipulator::scenarios;
use plantc_runtime::scenario::{Outcome, Role, RunOptions, ScenarioError, Series};
use plantc_runtime::trace::Summary;

/// Reduced durations, s: constant velocity (the fit window starts at 0.6 s, so the moving
/// joint travels 0.9 rad inside it), force step, force sine.
const CONSTANT_VELOCITY_DURATION: f64 = 1.5;
const FORCE_STEP_DURATION: f64 = 1.0;
const FORCE_SINE_DURATION: f64 = 2.0;
/// Shortest travel of a revolute joint inside the fit window for which the fitted friction is
/// asserted, rad. Over less than about half a turn `cos q` and the constant are nearly
/// collinear, and the fit trades friction against gravity (measured at 0.9 rad: 60 % friction
/// error on the two-link shoulder, noise-free); the full sweeps are checked separately.
const MIN_CHECKED_FIT_SPAN: f64 = 3.0;
/// Shortest travel for which the fitted gravity amplitude is asserted, rad: the reduced runs
/// travel 0.9 rad, over which the amplitude (unlike the friction) is already well determined.
const MIN_CHECKED_GRAVITY_SPAN: f64 = 0.8;
/// Bound on the fitted gravity amplitude's relative error over the reduced runs' 0.9 rad.
/// Measured ≤ 0.77 % (three-dof-direct-drive shoulder, realistic sensors) and ≤ 0.52 %
/// noise-free, on every joint whose amplitude exceeds 1 N·m; the bound is 2.6 times the
/// worst, so that a gravity model off by a few per cent between the simulated arm and the
/// model's truth fails.
const REDUCED_GRAVITY_BOUND: f64 = 0.02;

fn run(model: &Model, name: &str, duration: Option<f64>, realistic: bool) -> Outcome {
    let manipulator = manipulator_of(model).expect("manipulator");
    let options = RunOptions {
        duration,
        realistic_sensors: realistic,
        seed: 7,
        progress: None,
    };
    scenarios::run(model, manipulator, name, &options)
        .unwrap_or_else(|error| panic!("{}: {name}: {error}", model.name))
}

fn figure(summary: &Summary, key: &str) -> f64 {
    *summary
        .get(key)
        .unwrap_or_else(|| panic!("summary lacks {key}: {summary:?}"))
}

/// The figure `stem_<unit>` of a summary whose names end in their unit (`rad`, `m`,
/// `rad_per_s`, `m_per_s`, `nm`, `n`): exactly one must be there.
fn with_unit(summary: &Summary, stem: &str) -> f64 {
    let found: Vec<f64> = ["rad", "m", "rad_per_s", "m_per_s", "nm", "n"]
        .iter()
        .filter_map(|unit| summary.get(&format!("{stem}_{unit}")).copied())
        .collect();
    assert_eq!(found.len(), 1, "{stem}_<unit> in {summary:?}");
    found[0]
}

/// A manipulator model of `models/`, compiled by the front end.
fn model_file(file_name: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../models")
        .join(file_name);
    let text = std::fs::read_to_string(&path).expect("model text");
    plantc_dsl::compile(&text)
        .model
        .unwrap_or_else(|| panic!("{} does not compile", path.display()))
}

/// Every manipulator model file in `models/`, so that adding one adds it to the tests below.
fn manipulator_model_files() -> Vec<String> {
    let directory = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut names: Vec<String> = std::fs::read_dir(&directory)
        .expect("models directory")
        .filter_map(|entry| entry.ok().map(|entry| entry.path()))
        .filter(|path| {
            path.extension()
                .is_some_and(|extension| extension == "plant")
        })
        .filter_map(|path| {
            path.file_name()
                .map(|name| name.to_string_lossy().into_owned())
        })
        .filter(|name| matches!(model_file(name).plant, Plant::Manipulator(_)))
        .collect();
    names.sort();
    names
}

fn check_constant_velocity(model: &Model, name: &str, summary: &Summary, realistic: bool) {
    let label = format!("{} {name} (realistic: {realistic})", model.name);
    let velocity = with_unit(summary, "velocity_command");
    // Measured ≤ 2.6e-3·ω (UR5 joint 1 just after the ramp) and ≤ 1.4e-3·ω realistic.
    assert!(
        with_unit(summary, "velocity_error_rms") < 5e-3 * velocity,
        "{label}: {summary:?}"
    );
    let friction_true = with_unit(summary, "friction_true");
    if !realistic {
        // The estimate lags the truth by 1/g: the RMS error of a sinusoid A cos(ωt) through
        // LPF_g is about A ω/(g √2) ≈ 0.0035 A here. Measured ≤ 0.3 N·m (UR5 joint 2).
        let amplitude = summary
            .get("gravity_amplitude_true_nm")
            .copied()
            .unwrap_or(0.0);
        let scale = amplitude + friction_true.abs();
        assert!(
            with_unit(summary, "disturbance_error_rms") < 0.01 * scale + 0.01,
            "{label}: {summary:?}"
        );
    }
    let prismatic = summary.contains_key("gravity_constant_true_n");
    let span = with_unit(summary, "fit_span");
    if let Some(&amplitude) = summary.get("gravity_amplitude_true_nm") {
        if amplitude > 1.0 && span >= MIN_CHECKED_GRAVITY_SPAN {
            // Over a full sweep: paper-reproduction target of 2 %, measured ≤ 1.2e-4.
            let bound = if span >= MIN_CHECKED_FIT_SPAN {
                0.02
            } else {
                REDUCED_GRAVITY_BOUND
            };
            assert!(
                figure(summary, "gravity_amplitude_error_relative") < bound,
                "{label}: gravity {summary:?}"
            );
        }
    }
    if !prismatic && span < MIN_CHECKED_FIT_SPAN {
        return;
    }
    // Measured ≤ 0.2 % on full sweeps (two-link, realistic) and 0.03 % (prismatic, noise-free).
    assert!(
        with_unit(summary, "friction_error") <= 0.02 * friction_true.abs() + 0.005,
        "{label}: friction {summary:?}"
    );
}

fn check_force_step(model: &Model, summary: &Summary, realistic: bool) {
    let label = format!("{} force-step (realistic: {realistic})", model.name);
    assert_eq!(figure(summary, "near_singular_fraction"), 0.0, "{label}");
    // Measured noise-free 0.0001–0.0063, realistic 0.0024 (two-link) and 0.0062 (three-DOF).
    assert!(
        figure(summary, "force_estimate_rms_error_relative") < 0.012,
        "{label}: {summary:?}"
    );
    // Measured ≤ 0.0052 (tracking of the true force after the transient).
    assert!(
        figure(summary, "force_tracking_rms_error_relative") < 0.02,
        "{label}: {summary:?}"
    );
    assert!(
        (figure(summary, "final_force_true_n") + 10.0).abs() < 0.2,
        "{label}: {summary:?}"
    );
    // Measured 0.079–0.155 s.
    assert!(
        figure(summary, "settling_time_5pct_s") < 0.25,
        "{label}: {summary:?}"
    );
    // From the step on, measured 0.9972–0.9992 (the estimator's lag over the force's rise).
    assert!(
        figure(summary, "force_correlation") > 0.99,
        "{label}: {summary:?}"
    );
}

fn check_force_sine(model: &Model, summary: &Summary, realistic: bool) {
    let label = format!("{} force-sine (realistic: {realistic})", model.name);
    assert_eq!(figure(summary, "near_singular_fraction"), 0.0, "{label}");
    // Measured 0.9991–0.9994 with either sensors.
    let correlation_bound = 0.998;
    assert!(
        figure(summary, "force_correlation") > correlation_bound,
        "{label}: {summary:?}"
    );
    // Relative to the 5 N sine amplitude. The estimator's lag alone gives (ω/g)/√2 = 2.2 %;
    // measured noise-free 2.4–3.1 %, realistic 2.4 % (two-link) and 2.7 % (three-DOF).
    let estimate_bound = 0.035;
    assert!(
        figure(summary, "force_estimate_rms_error_relative") < estimate_bound,
        "{label}: {summary:?}"
    );
    // Measured 12.7 % (two-link), 17.1 % (three-DOF), 22.2 % (spatial fixture): the force
    // axis' velocity damping (force_damping, ζ ≈ 1.1–1.4 with the wall) makes the force loop
    // lag a 1 Hz sine; the estimate, not the tracking, is what these scenarios test.
    assert!(
        figure(summary, "force_tracking_rms_error_relative") < 0.3,
        "{label}: {summary:?}"
    );
}

fn check_joint_step(model: &Model, name: &str, summary: &Summary) {
    let label = format!("{} {name}: {summary:?}", model.name);
    assert_eq!(figure(summary, "settled"), 1.0, "{label}");
    let step = with_unit(summary, "step");
    // The loop with the model's observer against the ideal `ë + k_v ė + k_p e = 0`: measured
    // within 7.2 % (Panda joints 5 and 7: 0.270 s against 0.291 s) on every model; the bound
    // leaves room for the observer's lag and the sample delay, and fails a loop whose
    // bandwidth is 30 % off.
    let ratio =
        figure(summary, "settling_time_2pct_s") / figure(summary, "settling_time_predicted_2pct_s");
    assert!((ratio - 1.0).abs() < 0.15, "{label}");
    // Measured ≤ 0.69 % (UR5 wrist 3) over the ideal loop's 0 % (the shipped gains are
    // critically damped).
    assert!(
        figure(summary, "overshoot_percent") < figure(summary, "overshoot_predicted_percent") + 2.0,
        "{label}"
    );
    // Measured ≤ 0.07 % of the step.
    assert!(
        with_unit(summary, "steady_state_error") < 0.01 * step,
        "{label}"
    );
    // The held joints feel the stepped one through the mass matrix until the observers
    // reject it: measured ≤ 4.5 % of the step (three-DOF shoulder) after the step.
    assert!(
        with_unit(summary, "held_joints_deviation_max") < 0.1 * step,
        "{label}"
    );
}

fn check_trajectory(model: &Model, manipulator_joints: &[String], summary: &Summary) {
    let label = format!("{} trajectory: {summary:?}", model.name);
    assert!(figure(summary, "move_time_s") >= 1.0, "{label}");
    for joint in manipulator_joints {
        let displacement = with_unit(summary, &format!("{joint}.displacement")).abs();
        // Measured ≤ 0.7 % of the move (three-DOF elbow, noise-free).
        assert!(
            with_unit(summary, &format!("{joint}.tracking_error_max")) < 0.02 * displacement,
            "{label}"
        );
    }
}

fn run_every_scenario(model: &Model, realistic: bool) {
    let manipulator = manipulator_of(model).expect("manipulator");
    for info in scenarios::list_for(manipulator) {
        let duration = match info.name {
            "force-step" => FORCE_STEP_DURATION,
            "force-sine" => FORCE_SINE_DURATION,
            // The step and the trajectory run their whole default: their figures are about
            // the end of the run.
            name if name.starts_with("joint-step-") || name == "trajectory" => info.duration,
            _ => CONSTANT_VELOCITY_DURATION,
        };
        let outcome = run(model, info.name, Some(duration), realistic);
        let summary = &outcome.summary;
        println!(
            "{} {} realistic={realistic}: {}",
            model.name,
            info.name,
            serde_json::to_string(summary).expect("json")
        );
        let rows = outcome.trace.rows().len();
        assert_eq!(
            rows,
            (duration / model.sample_time).round() as usize,
            "{}: trace rows",
            info.name
        );
        assert!(
            outcome
                .trace
                .rows()
                .iter()
                .flatten()
                .all(|value| value.is_finite()),
            "{}: non-finite trace",
            info.name
        );
        for plot in &outcome.plots {
            for column in plot.series.iter().flat_map(columns_of) {
                assert!(
                    outcome.trace.column(column).is_some(),
                    "{}: plot series {column} missing",
                    info.name
                );
            }
        }
        match info.name {
            "force-step" => check_force_step(model, summary, realistic),
            "force-sine" => check_force_sine(model, summary, realistic),
            // The sweeps are logs for `plantc identify`; what they yield is checked by
            // identify/tests/arm_round_trip.rs.
            name if name.starts_with("constant-velocity-sweep-") => {}
            name if name.starts_with("joint-step-") => check_joint_step(model, name, summary),
            "trajectory" => {
                let joints: Vec<String> = manipulator
                    .joints
                    .iter()
                    .map(|joint| joint.name.clone())
                    .collect();
                check_trajectory(model, &joints, summary);
            }
            name => check_constant_velocity(model, name, summary, realistic),
        }
    }
}

#[test]
fn every_manipulator_model_file_is_covered_below() {
    // The per-model tests below run these files; a new manipulator model must be added there.
    let covered = [
        "panda.plant",
        "three-dof-direct-drive.plant",
        "two-link-arm.plant",
        "ur5.plant",
    ];
    assert_eq!(manipulator_model_files(), covered);
}

#[test]
fn every_scenario_of_the_spatial_fixture_noise_free() {
    run_every_scenario(&spatial_three_joint_arm(), false);
}

#[test]
fn every_scenario_of_two_link_arm_noise_free() {
    run_every_scenario(&model_file("two-link-arm.plant"), false);
}

#[test]
fn every_scenario_of_two_link_arm_with_realistic_sensors() {
    run_every_scenario(&model_file("two-link-arm.plant"), true);
}

#[test]
fn every_scenario_of_three_dof_direct_drive_noise_free() {
    run_every_scenario(&model_file("three-dof-direct-drive.plant"), false);
}

#[test]
fn every_scenario_of_three_dof_direct_drive_with_realistic_sensors() {
    run_every_scenario(&model_file("three-dof-direct-drive.plant"), true);
}

/// The gravity amplitudes derived by hand in `models/three-dof-direct-drive.plant`
/// (independently of the runtime's dynamics), N·m: sweeping the shoulder (joint 2, elbow at 0)
/// shows `A₂ + A₃ = (m₂ l_c2 + m₃ (l₂ + l_c3)) g`, sweeping the elbow (joint 3) `A₃ = m₃ g l_c3`.
#[test]
fn three_dof_direct_drive_gravity_matches_the_hand_derivation() {
    let model = model_file("three-dof-direct-drive.plant");
    let a3 = 2.5 * 9.81 * 0.21;
    let a2 = (6.0 * 0.3 + 2.5 * 0.4) * 9.81;
    for (name, expected) in [
        ("constant-velocity-j2", a2 + a3),
        ("constant-velocity-j3", a3),
    ] {
        let outcome = run(&model, name, Some(CONSTANT_VELOCITY_DURATION), false);
        let summary = &outcome.summary;
        // The model's truth (the runtime's gravity torque) agrees to rounding.
        let truth = figure(summary, "gravity_amplitude_true_nm");
        assert!(
            (truth - expected).abs() < 1e-9 * expected,
            "{name}: {summary:?}"
        );
        // The amplitude fitted to the simulated arm's observer estimate, over 0.9 rad.
        let fitted = figure(summary, "gravity_amplitude_fit_nm");
        assert!(
            (fitted - expected).abs() < REDUCED_GRAVITY_BOUND * expected,
            "{name}: {summary:?}"
        );
    }
}

#[test]
fn every_scenario_of_panda_noise_free() {
    run_every_scenario(&model_file("panda.plant"), false);
}

#[test]
fn every_scenario_of_ur5_noise_free() {
    run_every_scenario(&model_file("ur5.plant"), false);
}

/// Paper reproduction (issue 5 (a)): full sweeps of both joints of the two-link arm with
/// realistic sensors recover the gravity amplitude and the friction within 2 %.
#[test]
fn two_link_full_sweeps_with_realistic_sensors_recover_gravity_and_friction() {
    let model = model_file("two-link-arm.plant");
    for name in ["constant-velocity-j1", "constant-velocity-j2"] {
        let outcome = run(&model, name, None, true);
        let summary = &outcome.summary;
        println!(
            "{name} full sweep, realistic: {}",
            serde_json::to_string(summary).expect("json")
        );
        assert!(with_unit(summary, "fit_span") > MIN_CHECKED_FIT_SPAN);
        // The shared checks, friction included (the reduced runs of `run_every_scenario`
        // sweep too little of a revolute joint to reach it).
        check_constant_velocity(&model, name, summary, true);
        assert!(
            figure(summary, "friction_error_relative") < 0.02,
            "{name}: {summary:?}"
        );
        assert!(
            (figure(summary, "gravity_phase_fit_rad") - figure(summary, "gravity_phase_true_rad"))
                .abs()
                < 0.02
        );
    }
}

#[test]
fn parsed_two_link_arm_matches_the_hand_converted_fixture() {
    let text = include_str!("../../models/two-link-arm.plant");
    let parsed = plantc_dsl::compile(text)
        .model
        .expect("two-link-arm.plant compiles");
    let fixture = two_link_arm();
    let parsed_arm = Arm::new(manipulator_of(&parsed).expect("manipulator"));
    let fixture_arm = Arm::new(manipulator_of(&fixture).expect("manipulator"));
    for q in [[0.0, 0.0], [0.4, -1.1], [2.5, 0.7]] {
        let qd = [0.3, -0.8];
        assert!(
            (parsed_arm.mass_matrix(&q) - fixture_arm.mass_matrix(&q))
                .abs()
                .max()
                < 1e-12
        );
        assert!(
            (parsed_arm.gravity_torque(&q) - fixture_arm.gravity_torque(&q))
                .abs()
                .max()
                < 1e-12
        );
        assert!(
            (parsed_arm.friction_torque(&qd) - fixture_arm.friction_torque(&qd))
                .abs()
                .max()
                < 1e-12
        );
        assert!(
            (parsed_arm.tool_jacobian(&q) - fixture_arm.tool_jacobian(&q))
                .abs()
                .max()
                < 1e-12
        );
    }
    assert_eq!(
        manipulator_of(&parsed).map(|arm| &arm.force),
        manipulator_of(&fixture).map(|arm| &arm.force)
    );
    assert_eq!(
        manipulator_of(&parsed).map(|arm| &arm.observers),
        manipulator_of(&fixture).map(|arm| &arm.observers)
    );
}

#[test]
fn the_same_seed_reproduces_a_realistic_run_and_another_seed_does_not() {
    let model = two_link_arm();
    let manipulator = manipulator_of(&model).expect("manipulator");
    let run_with_seed = |seed| {
        let options = RunOptions {
            duration: Some(0.3),
            realistic_sensors: true,
            seed,
            progress: None,
        };
        scenarios::run(&model, manipulator, "force-step", &options)
            .expect("runs")
            .trace
    };
    assert_eq!(run_with_seed(3), run_with_seed(3));
    assert_ne!(run_with_seed(3), run_with_seed(4));
}

#[test]
fn progress_is_reported_up_to_completion() {
    let model = two_link_arm();
    let manipulator = manipulator_of(&model).expect("manipulator");
    let reports = std::cell::RefCell::new(Vec::new());
    let record = |fraction: f64| reports.borrow_mut().push(fraction);
    let options = RunOptions {
        duration: Some(0.2),
        realistic_sensors: false,
        seed: 1,
        progress: Some(&record),
    };
    scenarios::run(&model, manipulator, "constant-velocity-j2", &options).expect("runs");
    let reports = reports.into_inner();
    assert!(reports.len() >= 50 && reports.windows(2).all(|pair| pair[0] <= pair[1]));
    assert_eq!(reports.last().copied(), Some(1.0));
}

#[test]
fn list_for_two_link_arm_has_every_joint_scenario_and_both_force_scenarios() {
    let model = two_link_arm();
    let listed = scenarios::list_for(manipulator_of(&model).expect("manipulator"));
    let names: Vec<&str> = listed.iter().map(|info| info.name).collect();
    assert_eq!(
        names,
        [
            "constant-velocity-j1",
            "constant-velocity-j2",
            "constant-velocity-sweep-j1",
            "constant-velocity-sweep-j2",
            "joint-step-j1",
            "joint-step-j2",
            "trajectory",
            "force-step",
            "force-sine"
        ]
    );
    // Shoulder: 90 % of ±180° at 1 rad/s after a 0.2 s hold and a 0.3 s ramp.
    let shoulder_sweep = 0.9 * 2.0 * std::f64::consts::PI;
    assert!((listed[0].duration - (0.2 + 0.3 + shoulder_sweep - 0.15)).abs() < 1e-12);
    assert!(
        scenarios::list()
            .iter()
            .any(|info| info.name == "constant-velocity-j7")
    );
}

#[test]
fn models_without_a_force_controller_list_no_force_scenarios() {
    let mut model = two_link_arm();
    if let Plant::Manipulator(manipulator) = &mut model.plant {
        manipulator.force = None;
    }
    let manipulator = manipulator_of(&model).expect("manipulator");
    let names: Vec<&str> = scenarios::list_for(manipulator)
        .iter()
        .map(|info| info.name)
        .collect();
    assert_eq!(
        names,
        [
            "constant-velocity-j1",
            "constant-velocity-j2",
            "constant-velocity-sweep-j1",
            "constant-velocity-sweep-j2",
            "joint-step-j1",
            "joint-step-j2",
            "trajectory"
        ]
    );
    let options = RunOptions {
        duration: Some(0.1),
        realistic_sensors: false,
        seed: 1,
        progress: None,
    };
    assert!(matches!(
        scenarios::run(&model, manipulator, "force-step", &options),
        Err(ScenarioError::Unsupported(_))
    ));
}

#[test]
fn unknown_scenarios_and_bad_durations_are_rejected() {
    let model = two_link_arm();
    let manipulator = manipulator_of(&model).expect("manipulator");
    let options = |duration| RunOptions {
        duration,
        realistic_sensors: false,
        seed: 1,
        progress: None,
    };
    match scenarios::run(&model, manipulator, "wobble", &options(None)) {
        Err(ScenarioError::Unknown { name, known }) => {
            assert_eq!(name, "wobble");
            assert!(known.contains(&"force-sine"));
        }
        other => panic!("expected Unknown, got {other:?}"),
    }
    assert!(matches!(
        scenarios::run(&model, manipulator, "constant-velocity-j3", &options(None)),
        Err(ScenarioError::Unsupported(_))
    ));
    for bad in [-1.0, 0.0, f64::NAN, f64::INFINITY, 1e-4, 1e9] {
        assert!(matches!(
            scenarios::run(&model, manipulator, "force-step", &options(Some(bad))),
            Err(ScenarioError::BadOption(_))
        ));
    }
}

/// The trace columns a plotted series reads: its own, and the truth of an estimate.
fn columns_of(series: &Series) -> Vec<&str> {
    match &series.role {
        Role::Estimate { truth } => vec![series.column.as_str(), truth.as_str()],
        _ => vec![series.column.as_str()],
    }
}

/// The runtime's own controller handed to the force-law hook reproduces `scenarios::run` bit
/// for bit (the hook is the scenario's one loop, not a copy of it), and a scenario that is
/// not a force scenario is refused.
#[test]
fn the_force_law_hook_runs_the_scenario_itself() {
    use plantc_runtime::manipulator::control::{
        ForceControlOutput, HybridForceController, JointMeasurement, TaskReference,
    };
    use plantc_runtime::manipulator::scenarios::force::ForceLaw;

    struct Reference<'a>(&'a Arm, HybridForceController);
    impl ForceLaw for Reference<'_> {
        fn step(
            &mut self,
            measurement: &JointMeasurement,
            reference: &TaskReference,
        ) -> ForceControlOutput {
            self.1.step(self.0, measurement, reference)
        }
    }

    let model = model_file("two-link-arm.plant");
    let manipulator = manipulator_of(&model).expect("manipulator");
    let arm = Arm::new(manipulator);
    let options = RunOptions {
        duration: Some(FORCE_STEP_DURATION),
        realistic_sensors: true,
        seed: 7,
        progress: None,
    };
    let new_law = || {
        Reference(
            &arm,
            HybridForceController::new(&model, &arm, manipulator).expect("force controller"),
        )
    };
    let expected = run(&model, "force-step", Some(FORCE_STEP_DURATION), true);
    let through_hook =
        scenarios::run_with_force_law(&model, manipulator, "force-step", &options, &mut new_law())
            .expect("the hook runs force-step");
    assert_eq!(through_hook.trace.rows(), expected.trace.rows());
    assert_eq!(through_hook.summary, expected.summary);
    let refused = scenarios::run_with_force_law(
        &model,
        manipulator,
        "constant-velocity-j1",
        &options,
        &mut new_law(),
    );
    assert!(
        matches!(&refused, Err(ScenarioError::Unsupported(message)) if message.contains("not a force scenario")),
        "{:?}",
        refused.err()
    );
}
