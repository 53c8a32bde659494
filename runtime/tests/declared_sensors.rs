//! The simulator's realistic sensors are the ones the model declares: a chain actuator's
//! `encoder_counts` and `current_noise`, a joint motor's `current_noise`.

use plantc_dsl::ir::{Model, Plant};
use plantc_runtime::scenario::{self, Outcome, RunOptions};

const TWO_INERTIA: &str = include_str!("../../models/two-inertia.plant");
const TWO_LINK: &str = include_str!("../../models/two-link-arm.plant");

fn compile(text: &str) -> Model {
    let compiled = plantc_dsl::compile(text);
    compiled
        .model
        .unwrap_or_else(|| panic!("does not compile: {:?}", compiled.diagnostics))
}

fn run(model: &Model, name: &str, duration: f64) -> Outcome {
    let options = RunOptions {
        duration: Some(duration),
        realistic_sensors: true,
        seed: 3,
        progress: None,
    };
    scenario::run(model, name, &options).expect("runs")
}

fn column(outcome: &Outcome, name: &str) -> Vec<f64> {
    outcome
        .trace
        .column(name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

/// RMS of the measured current at sample `k + 1` minus the current that flowed over period
/// `k` (what the sensor measures, noise aside).
fn current_noise(measured: &[f64], flowing: &[f64]) -> f64 {
    let pairs = measured[1..].iter().zip(&flowing[..flowing.len() - 1]);
    let sum: f64 = pairs.map(|(a, b)| (a - b).powi(2)).sum();
    (sum / (measured.len() - 1) as f64).sqrt()
}

/// Every measured position is a whole number of counts of `quantum`, and the measurement
/// is the floor of the truth.
fn assert_quantised(measured: &[f64], truth: &[f64], quantum: f64) {
    for (&measured, &truth) in measured.iter().zip(truth) {
        let counts = measured / quantum;
        assert!(
            (counts - counts.round()).abs() < 1e-6,
            "{measured} is not on the grid"
        );
        assert!(
            truth - measured >= -1e-12 && truth - measured < quantum + 1e-12,
            "{measured} is not the floor of {truth}"
        );
    }
}

#[test]
fn a_chain_actuator_declares_its_encoder_and_current_noise() {
    let declared = TWO_INERTIA.replace(
        "current_limit = 15 A;",
        "current_limit = 15 A; encoder_counts = 1024; current_noise = 20 mA;",
    );
    assert_ne!(
        declared, TWO_INERTIA,
        "the model file changed: update the edit"
    );
    let model = compile(&declared);
    let Plant::Chain(chain) = &model.plant else {
        panic!("a chain")
    };
    assert_eq!(chain.actuator.encoder_counts, 1024.0);
    assert_eq!(chain.actuator.current_noise_rms, 0.02);
    let scenario = scenario::list(&model)[0].name;
    let outcome = run(&model, scenario, 1.0);
    assert_quantised(
        &column(&outcome, "motor_position"),
        &column(&outcome, "theta_motor_true"),
        std::f64::consts::TAU / 1024.0,
    );
    let noise = current_noise(
        &column(&outcome, "current"),
        &column(&outcome, "current_true"),
    );
    // 4000 samples of N(0, 20 mA): the sample RMS is within 5 % with overwhelming probability.
    assert!((noise / 0.02 - 1.0).abs() < 0.05, "current noise {noise} A");

    // The defaults: 16 384 counts and 5 mA.
    let default = compile(TWO_INERTIA);
    let outcome = run(&default, scenario, 1.0);
    assert_quantised(
        &column(&outcome, "motor_position"),
        &column(&outcome, "theta_motor_true"),
        std::f64::consts::TAU / 16_384.0,
    );
    let noise = current_noise(
        &column(&outcome, "current"),
        &column(&outcome, "current_true"),
    );
    assert!((noise / 5e-3 - 1.0).abs() < 0.05, "current noise {noise} A");
}

#[test]
fn a_joint_motor_declares_its_current_noise() {
    let noisy = TWO_LINK.replacen("current_limit", "current_noise = 50 mA; current_limit", 1);
    assert_ne!(noisy, TWO_LINK, "the model file changed: update the edit");
    let model = compile(&noisy);
    let Plant::Manipulator(arm) = &model.plant else {
        panic!("an arm")
    };
    let first = &arm.joints[0].name;
    let second = &arm.joints[1].name;
    assert_eq!(arm.joints[0].motor_or_placeholder().current_noise_rms, 0.05);
    assert_eq!(arm.joints[1].motor_or_placeholder().current_noise_rms, 5e-3);
    let outcome = run(&model, "joint-step-j1", 1.0);
    let noise = |joint: &str| {
        current_noise(
            &column(&outcome, &format!("{joint}.current")),
            &column(&outcome, &format!("{joint}.current_reference")),
        )
    };
    assert!(
        (noise(first) / 0.05 - 1.0).abs() < 0.05,
        "{first}: {}",
        noise(first)
    );
    assert!(
        (noise(second) / 5e-3 - 1.0).abs() < 0.05,
        "{second}: {}",
        noise(second)
    );
}
