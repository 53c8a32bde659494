//! Closing the loop: the controllers built from `identified.plant` run against the truth plant
//! and their tracking is compared with the same controllers built from the truth's own numbers
//! and from the nominal model (docs/IDENTIFICATION.md, "Closing the loop"). Every run: the
//! scenario's default duration, seed 0, realistic sensors. The controllers are the runtime's,
//! built from each model as `plantc simulate MODEL --truth TRUE.plant` builds them;
//! `identified.plant` also regenerates the embedded code (`plantc generate`), whose closed
//! loop reproduces the runtime's (`tests/tests/chain_lockstep.rs`,
//! `tests/tests/manipulator_control_force.rs`).

use crate::common::{Loaded, identify, load, log_of, simulate};
use plantc_codegen::{EmitOptions, Float};
use plantc_dsl::ir::Plant;
use plantc_identify::{Experiment, Identification};

/// What `plantc generate` makes of a model: the crate's `lib.rs` and the codes of its
/// warnings (the loop analysis' margins).
struct Regenerated {
    lib_rs: String,
    warnings: Vec<&'static str>,
}

/// Generates the crate for `model`, which must generate.
fn regenerate(model: &Loaded) -> Regenerated {
    let options = EmitOptions {
        float: Float::F64,
        module: false,
        model_path: "identified.plant".into(),
        batch: false,
    };
    let generated = plantc_codegen::generate(&model.model, &model.source_map, &options)
        .unwrap_or_else(|errors| panic!("the model generates: {errors:?}"));
    Regenerated {
        lib_rs: generated.lib_rs,
        warnings: generated
            .warnings
            .iter()
            .map(|warning| warning.code)
            .collect(),
    }
}

/// `identified` regenerates, with other numbers than `nominal` and no warning the nominal
/// model does not have.
fn check_regenerates(identified: &Loaded, nominal: &Loaded) {
    let (identified, nominal) = (regenerate(identified), regenerate(nominal));
    assert_ne!(
        identified.lib_rs, nominal.lib_rs,
        "the identified numbers reach the code"
    );
    for code in &identified.warnings {
        assert!(
            nominal.warnings.contains(code),
            "identified.plant adds {code}"
        );
    }
}

/// The chain identified as docs/IDENTIFICATION.md describes: the actuator from a free run,
/// then the couplings from an excitation designed with the updated model.
fn identified_chain(nominal: &Loaded, truth: &Loaded) -> Loaded {
    let free_run = simulate(&nominal.model, &truth.model, "free-run");
    let actuator = identify(
        nominal,
        Experiment::FreeRun,
        &[log_of("free-run", &free_run)],
    );
    let actuator = Loaded::from_source(actuator.identified_plant);
    let excitation = simulate(&actuator.model, &truth.model, "excitation");
    let couplings = identify(
        &actuator,
        Experiment::Excitation,
        &[log_of("excitation", &excitation)],
    );
    Loaded::from_source(couplings.identified_plant)
}

/// What a `pid-*` run of the model's PID target shows, rad.
struct PidRun {
    /// RMS of the target's true position minus the reference over the whole run.
    tracking_rms: f64,
    /// RMS error of the estimate of the target's position the PID acts on (the model
    /// observer's), after the observers' start-up.
    estimate_rms: f64,
}

/// The `pid-*` scenario of the model's PID target, with the controller and observers of
/// `model` on the truth's plant.
fn pid_run(model: &Loaded, truth: &Loaded) -> PidRun {
    let Plant::Chain(chain) = &model.model.plant else {
        panic!("a chain");
    };
    let target = chain.pid.as_ref().expect("a PID").target.0;
    let mass = &chain.masses[target].name;
    let outcome = simulate(&model.model, &truth.model, &format!("pid-m{}", target + 1));
    PidRun {
        tracking_rms: outcome.summary["tracking_error_rms_rad"],
        estimate_rms: outcome.summary[&format!("theta_{mass}_model_error_rms_rad")],
    }
}

#[test]
fn chain_pid_built_from_the_identified_model_tracks_and_estimates_like_the_truth() {
    // Measured (truth models/truth/three-inertia.plant, pid-m3, 5 s, seed 0):
    //   tracking RMS  truth 0.335575 rad, identified 0.335576 (+0.0004 %), nominal 0.335310
    //                 (−0.08 %);
    //   m3 estimate RMS error  truth 0.459 mrad, identified 0.459 (−0.03 %), nominal 1.947
    //                 (4.24 × the truth's).
    // The tracking is not worse with the nominal model: this PID closes its loop near
    // 10 rad/s, far below the chain's modes (≥ 24 rad/s anchored), and its disturbance
    // observer turns the rotor into its nominal inertia whatever the true one, so the
    // stiffness, damping and inertia errors of the nominal model reach the loop only through
    // the m3 estimate, whose error (≈ 2 mrad) is small beside the step response's own
    // tracking error. The model's effect is on the estimate, which is where it is checked.
    let nominal = load("models/three-inertia.plant");
    let truth = load("models/truth/three-inertia.plant");
    let identified = identified_chain(&nominal, &truth);
    check_regenerates(&identified, &nominal);
    let with_truth = pid_run(&truth, &truth);
    let with_identified = pid_run(&identified, &truth);
    let with_nominal = pid_run(&nominal, &truth);
    let tracking = with_identified.tracking_rms / with_truth.tracking_rms - 1.0;
    assert!(
        tracking.abs() < 0.10,
        "identified tracking {:+.3} % of the truth's",
        100.0 * tracking
    );
    let estimate = with_identified.estimate_rms / with_truth.estimate_rms - 1.0;
    assert!(
        estimate.abs() < 0.10,
        "identified estimate error {:+.3} % of the truth's",
        100.0 * estimate
    );
    // Measurably worse: 4.24 × measured; 2 × leaves room for another seed or integrator and
    // still separates the nominal from the identified model's ±10 %.
    let nominal_ratio = with_nominal.estimate_rms / with_truth.estimate_rms;
    assert!(
        nominal_ratio > 2.0,
        "nominal estimate error only {nominal_ratio:.2} × the truth's"
    );
    // The tracking's insensitivity is a measured property of this PID (−0.08 %): if it stops
    // holding, the loop has become model-sensitive and the tracking itself should be compared.
    let nominal_tracking = with_nominal.tracking_rms / with_truth.tracking_rms - 1.0;
    assert!(
        nominal_tracking.abs() < 0.01,
        "nominal tracking {:+.3} % of the truth's",
        100.0 * nominal_tracking
    );
}

/// Identifies `constant-velocity` from the sweeps of every joint simulated against `truth`.
fn identified_arm(nominal: &Loaded, truth: &Loaded) -> Identification {
    let Plant::Manipulator(arm) = &nominal.model.plant else {
        panic!("an arm");
    };
    let logs: Vec<_> = (1..=arm.joints.len())
        .map(|joint| format!("constant-velocity-sweep-j{joint}"))
        .map(|name| log_of(&name, &simulate(&nominal.model, &truth.model, &name)))
        .collect();
    identify(nominal, Experiment::ConstantVelocity, &logs)
}

/// RMS of the true contact force minus its command after the transient, N.
fn force_tracking_rms(model: &Loaded, truth: &Loaded, scenario: &str) -> f64 {
    simulate(&model.model, &truth.model, scenario).summary["force_tracking_rms_error_n"]
}

/// The force `force-step` commands, N.
const FORCE_STEP_COMMAND: f64 = 10.0;

/// Asserts that a force-control run of `scenario` tracks like the truth's: within 10 % of its
/// RMS error; for `force-step`, within 0.1 % of the commanded force of it instead. With the
/// true numbers the step's error is the sensors' noise floor alone (3.8 mN on 10 N), where a
/// fraction of a gram of the identified masses' error (under 1 mN*m at the elbow) is a
/// large relative change; 0.1 % of the command is still far below the nominal's 35 mN to
/// 1.9 N.
fn assert_like_truth(scenario: &str, with_identified: f64, with_truth: f64) {
    if scenario == "force-step" {
        assert!(
            (with_identified - with_truth).abs() < 1e-3 * FORCE_STEP_COMMAND,
            "force-step identified {with_identified:.4e} N, truth {with_truth:.4e} N"
        );
    } else {
        let change = with_identified / with_truth - 1.0;
        assert!(
            change.abs() < 0.10,
            "{scenario}: identified {:+.2} % of the truth's {with_truth:.4e} N",
            100.0 * change
        );
    }
}

/// The nominal arm with the truth's friction tables and the nominal forearm: a truth that
/// only the friction tables of `identified.plant` correct.
fn friction_only_truth(nominal: &Loaded, truth: &Loaded) -> Loaded {
    let mass_path = "link.forearm.mass";
    let span = |loaded: &Loaded| loaded.source_map.get(mass_path).expect(mass_path).range();
    let mut source = truth.source.clone();
    source.replace_range(span(truth), &nominal.source[span(nominal)]);
    let friction_only = Loaded::from_source(source);
    let (Plant::Manipulator(made), Plant::Manipulator(wanted)) =
        (&friction_only.model.plant, &nominal.model.plant)
    else {
        panic!("arms");
    };
    assert_eq!(made.links, wanted.links, "the nominal links");
    friction_only
}

#[test]
fn arm_force_control_built_from_the_identified_friction_tracks_like_the_truth() {
    // Measured (truth: the nominal arm with the tables of
    // models/truth/three-dof-direct-drive.plant, friction ×1.3; seed 0), force tracking RMS:
    //   force-step  truth 3.787 mN, identified 4.285 mN (+0.50 mN), nominal 35.39 mN (9.3 ×);
    //   force-sine  truth 0.8520 N, identified 0.8590 N (+0.8 %), nominal 1.1608 N (1.36 ×).
    // identified.plant also carries the masses the sweeps determine (here the nominal ones to
    // within 0.4 g); the step's +0.50 mN is their residual error at its noise floor.
    // The step holds the force while the tool slides 20 mm along x in 0.6 s: slow joint
    // motion, where the tables' Stribeck hump is largest. The sine's error is mostly the
    // loop's own lag at 1 Hz, which no model changes, so the nominal's excess is smaller.
    let nominal = load("models/three-dof-direct-drive.plant");
    let truth = friction_only_truth(&nominal, &load("models/truth/three-dof-direct-drive.plant"));
    let identified = Loaded::from_source(identified_arm(&nominal, &truth).identified_plant);
    check_regenerates(&identified, &nominal);
    // Since the force scenarios start with the arm held at rest and the observers started
    // from the first measurement (no push into the wall before the command), the sine
    // measured truth 0.9455 N and nominal 1.10 × that (the figures above are from the
    // earlier start, which pushed 6 N into the wall).
    // Measurably worse: 4 × and 1.05 ×, inside the measured 9.3 × and 1.10 ×. The step's bound
    // lies far outside the identified model's tolerance (±10 mN, [`assert_like_truth`]); the
    // sine's 1.10 × now lies inside its ±10 %, so for the sine this only shows the nominal
    // worse, not worse than the identified model.
    for (scenario, worse) in [("force-step", 4.0), ("force-sine", 1.05)] {
        let with_truth = force_tracking_rms(&truth, &truth, scenario);
        let with_identified = force_tracking_rms(&identified, &truth, scenario);
        let with_nominal = force_tracking_rms(&nominal, &truth, scenario);
        assert_like_truth(scenario, with_identified, with_truth);
        let nominal_ratio = with_nominal / with_truth;
        assert!(
            nominal_ratio > worse,
            "{scenario}: nominal only {nominal_ratio:.2} × the truth's {with_truth:.4e} N"
        );
    }
}

#[test]
fn arm_force_control_built_from_the_identified_model_tracks_like_the_truth() {
    // Measured (truth models/truth/three-dof-direct-drive.plant: forearm mass ×1.1 and friction
    // ×1.3; seed 0), force tracking RMS:
    //                         force-sine         force-step
    //   truth                 0.8743 N           3.817 mN
    //   identified.plant      0.8795 N (+0.6 %)  4.598 mN (+0.78 mN)
    //   nominal               2.3023 N (2.63 ×)  1.9151 N
    // constant-velocity writes the friction tables and the masses the sweeps' gravity
    // determines (the forearm 2.75027 kg, +0.010 %; the upper arm 6.00037 kg, +0.006 %). Without
    // the forearm's mass the 0.25 kg it gained is 0.52 N*m of gravity at the elbow and up to
    // 1.5 N*m at the shoulder, which the torque estimator reads as contact force: that is the
    // nominal model's error here. The step holds a constant force, so with the true numbers
    // its error is the sensors' noise floor alone (3.8 mN on 10 N); there the 0.3 g left of the
    // masses' error shows as +20 %, and the step is judged against the commanded force
    // instead ([`assert_like_truth`]).
    let nominal = load("models/three-dof-direct-drive.plant");
    let truth = load("models/truth/three-dof-direct-drive.plant");
    let identified = Loaded::from_source(identified_arm(&nominal, &truth).identified_plant);
    check_regenerates(&identified, &nominal);
    let runs = |scenario: &str| {
        [&truth, &identified, &nominal].map(|model| force_tracking_rms(model, &truth, scenario))
    };
    let [with_truth, with_identified, with_nominal] = runs("force-sine");
    assert_like_truth("force-sine", with_identified, with_truth);
    // Measurably worse: 2.63 × measured; 1.5 × keeps a wide margin and is far outside ±10 %.
    let ratio = with_nominal / with_truth;
    assert!(
        ratio > 1.5,
        "force-sine nominal: only {ratio:.2} × the truth's"
    );
    let [step_truth, step_identified, step_nominal] = runs("force-step");
    assert_like_truth("force-step", step_identified, step_truth);
    assert!(
        step_nominal > 0.05 * FORCE_STEP_COMMAND,
        "force-step nominal: {step_nominal:.4e} N, truth {step_truth:.4e} N"
    );
}
