//! Every chain scenario of every chain model runs at a reduced duration, and its summary
//! figures stay within regression bounds.
//!
//! The bounds are the measured values (noise-free sensors, the durations below) within
//! [`TOLERANCE`]: the runs are deterministic, so the band only has to admit the table's
//! four-digit rounding and floating-point reassociation, while a regression of any observer,
//! of the plant, or of the scenario's excitation moves at least one figure out of it. A figure
//! that suddenly becomes better is as suspicious (a column compared with itself, a scenario
//! that stopped exciting the plant) as one that becomes worse.

use plantc_dsl::ir;
use plantc_runtime::chain::fixtures::{chain_of, three_inertia, two_inertia};
use plantc_runtime::scenario::{self, Outcome, Role, RunOptions};

/// Reduced duration of each scenario in these tests, s.
fn reduced_duration(name: &str) -> f64 {
    match name {
        "rigid-motion" => 2.0,
        "ring-modes" => 1.2,
        // Long enough for the free run's and the excitation's identification records, and for
        // the PID steps (settling in about 2 s) to come to rest.
        _ => 6.0,
    }
}

fn run(model: &ir::Model, name: &str, realistic: bool, seed: u64) -> Outcome {
    let options = RunOptions {
        duration: Some(reduced_duration(name)),
        realistic_sensors: realistic,
        seed,
        progress: None,
    };
    scenario::run(model, name, &options).unwrap_or_else(|error| panic!("{name}: {error}"))
}

/// Relative band around each measured figure. The table rounds to 4 digits (5e-4); 1 % also
/// admits a one-sample (1 ms) change of a 2 s settling time, and keeps the three-inertia
/// ring-modes RTOB error (93.8 % of the true torque's RMS) below outputting zero. Changes of the
/// observer designs since the table was first written moved figures by 1.4–48 %.
const TOLERANCE: f64 = 0.01;

/// Measured figures `(model, scenario, figure, value)`, noise-free sensors.
#[rustfmt::skip]
const MEASURED: &[(&str, &str, &str, f64)] = &[
    ("three-inertia", "rigid-motion", "tau_reac_error_rms_nm", 3.661e-4),
    ("three-inertia", "rigid-motion", "tau_reac_true_rms_nm", 3.219e-3),
    // The disturbance observer, at 3 rad/s with the whole chain as nominal inertia, sees the
    // flexible part of `d = k_to i − J_mo θ̈_m` (the light rotor's acceleration at the modes,
    // times 80 rotor inertias) only through its low-pass: 6.13e-3 N·m (3.66e-4 N·m at
    // 100 rad/s with the rotor as nominal inertia, which left the PID no margin).
    ("three-inertia", "rigid-motion", "disturbance_error_rms_nm", 6.131e-3),
    ("three-inertia", "rigid-motion", "theta_m1_recursive_error_rms_rad", 2.511e-4),
    ("three-inertia", "rigid-motion", "theta_m3_model_error_rms_rad", 9.053e-4),
    ("three-inertia", "rigid-motion", "theta_rigid_error_rms_rad", 2.127e-2),
    ("three-inertia", "ring-modes", "tau_reac_error_rms_nm", 1.173e-1),
    ("three-inertia", "ring-modes", "tau_reac_true_rms_nm", 1.251e-1),
    ("three-inertia", "ring-modes", "theta_m1_recursive_error_rms_rad", 8.047e-2),
    ("three-inertia", "ring-modes", "theta_m1_model_error_rms_rad", 5.818e-3),
    ("three-inertia", "ring-modes", "theta_m3_model_error_rms_rad", 4.881e-3),
    // Sensorless PID of each mass settles in about 2.02 s with 1.9 % overshoot (bounds asserted
    // separately below): the loop stays well below the almost undamped anchored modes. The
    // Coulomb friction leaves the mass 2.5 mrad past the target at the end of the run (6.0 mrad
    // short of it before the retune).
    ("three-inertia", "pid-m1", "settling_time_2pct_s", 2.017e0),
    ("three-inertia", "pid-m1", "overshoot_percent", 1.899e0),
    ("three-inertia", "pid-m1", "current_peak_a", 1.5288e-1),
    ("three-inertia", "pid-m1", "steady_state_error_rad", -2.5168e-3),
    ("three-inertia", "pid-m1", "theta_m1_model_error_rms_rad", 1.6428e-4),
    ("three-inertia", "pid-m2", "settling_time_2pct_s", 2.019e0),
    ("three-inertia", "pid-m2", "current_peak_a", 1.5398e-1),
    ("three-inertia", "pid-m2", "theta_m2_model_error_rms_rad", 1.6487e-4),
    ("three-inertia", "pid-m3", "settling_time_2pct_s", 2.021e0),
    ("three-inertia", "pid-m3", "current_peak_a", 1.5399e-1),
    ("three-inertia", "pid-m3", "theta_m3_model_error_rms_rad", 1.6559e-4),
    ("two-inertia", "rigid-motion", "tau_reac_error_rms_nm", 5.286e-5),
    ("two-inertia", "rigid-motion", "tau_reac_true_rms_nm", 1.782e-3),
    ("two-inertia", "rigid-motion", "theta_load_model_error_rms_rad", 3.349e-4),
    ("two-inertia", "rigid-motion", "theta_load_recursive_error_rms_rad", 1.762e-7),
    ("two-inertia", "rigid-motion", "theta_rigid_error_rms_rad", 1.024e-1),
    ("two-inertia", "ring-modes", "tau_reac_error_rms_nm", 1.091e0),
    ("two-inertia", "ring-modes", "theta_load_model_error_rms_rad", 2.337e-4),
    ("two-inertia", "ring-modes", "theta_load_recursive_error_rms_rad", 3.615e-3),
    ("two-inertia", "pid-load", "overshoot_percent", 1.3465e1),
    ("two-inertia", "pid-load", "settling_time_2pct_s", 1.203e0),
    ("two-inertia", "pid-load", "current_peak_a", 3.899e-1),
    ("two-inertia", "pid-load", "theta_load_model_error_rms_rad", 5.966e-5),
];

#[test]
fn every_chain_scenario_stays_within_its_regression_bounds() {
    let mut failures = Vec::new();
    for model in [three_inertia(), two_inertia()] {
        let chain = chain_of(&model).expect("chain");
        let names: Vec<&str> = scenario::list(&model)
            .iter()
            .map(|info| info.name)
            .collect();
        // rigid-motion, ring-modes, the free-run and excitation experiments, a PID step per mass.
        assert_eq!(names.len(), 4 + chain.masses.len(), "{names:?}");
        for name in names {
            let outcome = run(&model, name, false, 7);
            let rows = outcome.trace.rows().len();
            let expected_rows = (reduced_duration(name) / model.sample_time).round() as usize;
            assert_eq!(rows, expected_rows, "{} {name}", model.name);
            assert!(
                outcome
                    .trace
                    .rows()
                    .iter()
                    .all(|row| row.iter().all(|value| value.is_finite())),
                "{} {name}: non-finite trace value",
                model.name
            );
            // `rigid-motion` sizes its reference so that the command stays below about 30 %
            // of the current limit (the flowing current is clamped by construction, so only
            // the command can tell).
            if name == "rigid-motion" {
                let peak = outcome
                    .trace
                    .column("current_command")
                    .expect("current_command")
                    .iter()
                    .fold(0.0f64, |m, i| m.max(i.abs()));
                assert!(
                    peak <= 0.35 * chain.actuator.current_limit,
                    "{} {name}: commanded {peak} A",
                    model.name
                );
            }
            let plotted = outcome.plots.iter().flat_map(|plot| plot.series.iter());
            for series in plotted {
                let truth = match &series.role {
                    Role::Estimate { truth } => Some(truth),
                    _ => None,
                };
                for column in std::iter::once(&series.column).chain(truth) {
                    assert!(
                        outcome.trace.column(column).is_some(),
                        "{name}: plot of missing column {column}"
                    );
                }
            }
            // The closed-loop analysis predicts 1.959 s and 0.8 % for the linear loop; without
            // the Coulomb friction these runs give 1.958 s and 0.77 %. The friction, which the
            // 3 rad/s disturbance observer compensates slowly, adds the rest; these bounds hold
            // the step near the prediction whatever the regression table says.
            if model.name == "three-inertia" && name.starts_with("pid-") {
                let figure = |key: &str| outcome.summary.get(key).copied();
                let (settling, overshoot) =
                    (figure("settling_time_2pct_s"), figure("overshoot_percent"));
                if !settling.is_some_and(|seconds| seconds < 2.1)
                    || !overshoot.is_some_and(|percent| percent < 2.5)
                {
                    failures.push(format!(
                        "three-inertia {name}: settling {settling:?} s, overshoot {overshoot:?} %"
                    ));
                }
            }
            for (model_name, scenario_name, figure, measured) in MEASURED {
                if *model_name != model.name || *scenario_name != name {
                    continue;
                }
                match outcome.summary.get(*figure) {
                    Some(value) if (value / measured - 1.0).abs() <= TOLERANCE => {}
                    Some(value) => failures.push(format!(
                        "{model_name} {scenario_name} {figure} = {value:.4e}, expected {measured:.4e} ± {} %",
                        100.0 * TOLERANCE
                    )),
                    None => failures.push(format!("{model_name} {scenario_name}: no figure {figure}")),
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn realistic_sensors_are_seeded_and_cost_accuracy() {
    let model = three_inertia();
    let ideal = run(&model, "rigid-motion", false, 7);
    let noisy = run(&model, "rigid-motion", true, 7);
    let again = run(&model, "rigid-motion", true, 7);
    let other_seed = run(&model, "rigid-motion", true, 8);
    assert_eq!(noisy.summary, again.summary, "same seed, same run");
    assert_ne!(
        noisy.summary, other_seed.summary,
        "another seed, other noise"
    );
    let figure = |outcome: &Outcome| outcome.summary["tau_reac_error_rms_nm"];
    // Measured: 3.66e-4 N·m noise-free, 5.60e-4 N·m with the 16 384-count encoder, differenced
    // velocity and 5 mA current noise.
    assert!(
        figure(&noisy) > 1.2 * figure(&ideal),
        "{} vs {}",
        figure(&noisy),
        figure(&ideal)
    );
    let measured = noisy.trace.column("motor_position").expect("column");
    let quantum = std::f64::consts::TAU / 16384.0;
    assert!(
        measured
            .iter()
            .all(|theta| ((theta / quantum) - (theta / quantum).round()).abs() < 1e-6)
    );
}

#[test]
fn unknown_and_unusable_requests_are_errors() {
    let model = three_inertia();
    let options = RunOptions {
        duration: Some(0.1),
        realistic_sensors: false,
        seed: 0,
        progress: None,
    };
    match scenario::run(&model, "pid-m4", &options) {
        Err(scenario::ScenarioError::Unknown { known, .. }) => {
            assert_eq!(
                known,
                [
                    "rigid-motion",
                    "ring-modes",
                    "free-run",
                    "excitation",
                    "pid-m1",
                    "pid-m2",
                    "pid-m3"
                ]
            );
        }
        other => panic!("{other:?}"),
    }
    for duration in [-1.0, 0.0, f64::NAN, f64::INFINITY, 1e9] {
        let options = RunOptions {
            duration: Some(duration),
            ..options
        };
        assert!(matches!(
            scenario::run(&model, "ring-modes", &options),
            Err(scenario::ScenarioError::BadOption(_))
        ));
    }
    let mut without_pid = three_inertia();
    if let ir::Plant::Chain(chain) = &mut without_pid.plant {
        chain.pid = None;
    }
    let names: Vec<&str> = scenario::list(&without_pid)
        .iter()
        .map(|info| info.name)
        .collect();
    assert_eq!(
        names,
        ["rigid-motion", "ring-modes", "free-run", "excitation"]
    );
}

#[test]
fn a_tustin_model_runs_and_its_observers_agree_with_zoh_on_slow_motion() {
    let zoh = three_inertia();
    let mut tustin = three_inertia();
    tustin.discretization = ir::Discretization::Tustin;
    let zoh_outcome = run(&zoh, "rigid-motion", false, 7);
    let tustin_outcome = run(&tustin, "rigid-motion", false, 7);
    let figure = |outcome: &Outcome, name: &str| outcome.summary[name];
    let (zoh_torque, tustin_torque) = (
        figure(&zoh_outcome, "tau_reac_error_rms_nm"),
        figure(&tustin_outcome, "tau_reac_error_rms_nm"),
    );
    println!("tau_reac error rms: ZOH {zoh_torque:.4e}, Tustin {tustin_torque:.4e} N*m");
    // The reaction-torque filters differ by O((g Ts)²/12) ≈ 1e-3 relative at g Ts = 0.1; the
    // error is dominated by their common lag, so the figures agree closely: Tustin's is
    // measured 3.9 % lower (ratio 0.9613). The run is deterministic; the band of ±0.005 admits
    // rounding and floating-point reassociation, not a change of either discretisation.
    assert!(
        (tustin_torque / zoh_torque - 0.9613).abs() < 0.005,
        "{zoh_torque} vs {tustin_torque}"
    );
    // The model observer's Tustin input map differs from the held-input plant; measured
    // 8.90e-4 rad (9.05e-4 rad for ZOH) of a 3.077 rad move, i.e. 2.89e-4 of the travel.
    // Bound: 10 % above the measured figure.
    let travel = tustin_outcome
        .trace
        .column("theta_m3_true")
        .expect("column")
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let model_error = figure(&tustin_outcome, "theta_m3_model_error_rms_rad");
    println!(
        "model observer error rms with Tustin: {model_error:.4e} rad of a {travel:.3} rad move"
    );
    assert!(model_error < 3.2e-4 * travel, "{model_error} of {travel}");
}

fn chain_mut(model: &mut ir::Model) -> &mut ir::Chain {
    match &mut model.plant {
        ir::Plant::Chain(chain) => chain,
        ir::Plant::Manipulator(_) => panic!("a chain model"),
    }
}

fn short_run() -> RunOptions<'static> {
    RunOptions {
        duration: Some(0.05),
        realistic_sensors: false,
        seed: 0,
        progress: None,
    }
}

#[test]
fn a_scenario_the_model_lacks_a_block_for_is_refused_before_it_runs_and_not_listed() {
    // Observers: rigid-motion needs the reaction-torque observer (and the position observers
    // need it too, so they go with it).
    let mut no_observers = two_inertia();
    let chain = chain_mut(&mut no_observers);
    chain.observers.reaction_torque = None;
    chain.observers.position = None;
    chain.observers.model = None;
    chain.pid = None;
    let names: Vec<&str> = scenario::list(&no_observers)
        .iter()
        .map(|info| info.name)
        .collect();
    assert_eq!(names, ["ring-modes", "free-run", "excitation"]);
    for name in &names {
        scenario::validate(&no_observers, name).expect("listed scenarios run");
        let outcome = scenario::run(&no_observers, name, &short_run()).expect("runs");
        assert!(
            outcome
                .plots
                .iter()
                .all(|plot| plot.file_name != "reaction_torque.png"),
            "{name}"
        );
    }
    match scenario::validate(&no_observers, "rigid-motion") {
        Err(scenario::ScenarioError::Unsupported(message)) => {
            assert!(message.contains("reaction-torque observer"), "{message}");
            assert!(
                message.contains("ring-modes, free-run, excitation"),
                "{message}"
            );
        }
        other => panic!("{other:?}"),
    }
    // Controllers: pid-<mass> needs the PID.
    match scenario::run(&no_observers, "pid-load", &short_run()) {
        Err(scenario::ScenarioError::Unsupported(message)) => {
            assert!(message.contains("a PID controller"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    // The PID's estimator: a PID reading an observer the model lacks.
    let mut no_estimator = two_inertia();
    let chain = chain_mut(&mut no_estimator);
    let estimator = chain.pid.as_ref().expect("pid").estimator;
    match estimator {
        ir::PositionEstimator::Model => chain.observers.model = None,
        ir::PositionEstimator::Recursive => chain.observers.position = None,
    }
    assert!(
        !scenario::list(&no_estimator)
            .iter()
            .any(|info| info.name == "pid-load")
    );
    match scenario::validate(&no_estimator, "pid-load") {
        Err(scenario::ScenarioError::Unsupported(message)) => {
            assert!(message.contains("the observer the PID reads"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    // Masses: a PID scenario is named by the mass, not by its index.
    assert!(matches!(
        scenario::validate(&two_inertia(), "pid-m1"),
        Err(scenario::ScenarioError::Unknown { .. })
    ));
    scenario::validate(&two_inertia(), "pid-load").expect("pid-load");
}

#[test]
fn a_runaway_stops_the_run_naming_the_block_and_the_time() {
    // A torque constant 1e200 times too large: the motion overflows within a few periods.
    let mut runaway = three_inertia();
    chain_mut(&mut runaway).actuator.torque_constant *= 1e200;
    let message = match scenario::run(&runaway, "ring-modes", &short_run()) {
        Err(scenario::ScenarioError::Unsupported(message)) => message,
        other => panic!("{other:?}"),
    };
    assert!(message.contains("at t = "), "{message}");
    assert!(message.contains("torque_constant"), "{message}");
    assert!(
        ["observer", "actuator `motor`", "mass `m"]
            .iter()
            .any(|block| message.contains(block)),
        "{message}"
    );
    // A sample time of 100 s on modes of about 300 rad/s: the plant is integrated in enough
    // sub-steps to stay accurate, so the plant itself never runs away; the observers, designed
    // for 1 ms, are what breaks, and the error names the one that does.
    let mut slow = three_inertia();
    slow.sample_time = 100.0;
    let options = RunOptions {
        duration: Some(1000.0),
        ..short_run()
    };
    for name in ["ring-modes", "rigid-motion", "free-run", "pid-m3"] {
        match scenario::run(&slow, name, &options) {
            Ok(outcome) => assert!(
                outcome.trace.rows().iter().all(|row| row
                    .iter()
                    .all(|value| value.is_finite() && value.abs() < 1e100)),
                "{name}"
            ),
            Err(scenario::ScenarioError::Unsupported(message)) => {
                assert!(message.contains("observer"), "{name}: {message}");
                assert!(message.contains("at t = "), "{name}: {message}");
            }
            Err(other) => panic!("{name}: {other:?}"),
        }
    }
}
