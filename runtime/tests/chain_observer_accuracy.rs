//! How well the chain's position observers track the masses in `ring-modes` (a current chirp
//! across every flexible mode, then free ringing) with realistic sensors: 16 384-count
//! encoder, differenced velocity, 5 mA current noise.
//!
//! The yardstick is the flexible motion of each mass, the RMS of `θ_i − θ_m`: the error of
//! the trivial estimate `θ̂_i = θ_m`. The model observer, whose measurement includes the
//! reaction-torque observer's low-pass, must stay below a tenth of it for every mass, with
//! the models' Kalman gains and with Luenberger gains. Measured (seed 0, full 3 s run):
//! three-inertia Kalman 0.026 / 0.020 / 0.018, Luenberger 0.036 / 0.025 / 0.011; two-inertia
//! Kalman 0.079, Luenberger 0.087. Comparing `τ̂_reac` with the unfiltered shaft torque, as the
//! observer did before, gave 0.73 / 1.25 / 0.86 and 0.13 in the same runs.

use plantc_dsl::ir;
use plantc_runtime::chain::fixtures::{chain_of, three_inertia, two_inertia};
use plantc_runtime::scenario::{self, RunOptions};

/// Required ratio of the model observer's RMS error to the flexible motion.
const MODEL_OBSERVER_BOUND: f64 = 0.1;

fn with_luenberger(mut model: ir::Model, poles: &[f64]) -> ir::Model {
    if let ir::Plant::Chain(chain) = &mut model.plant {
        let filter = chain
            .observers
            .reaction_torque
            .as_ref()
            .expect("reaction-torque observer")
            .bandwidth;
        let observer = chain.observers.model.as_mut().expect("model observer");
        let mut poles = poles.to_vec();
        poles.push(filter);
        observer.method = ir::ModelObserverMethod::Luenberger { poles };
    }
    model
}

/// `theta_<mass>_<observer>_error_relative` of every mass in `ring-modes`, realistic sensors.
fn relative_errors(model: &ir::Model, observer: &str, realistic: bool) -> Vec<(String, f64)> {
    let options = RunOptions {
        duration: None,
        realistic_sensors: realistic,
        seed: 0,
        progress: None,
    };
    let outcome = scenario::run(model, "ring-modes", &options).expect("ring-modes runs");
    let chain = chain_of(model).expect("chain");
    chain
        .masses
        .iter()
        .map(|mass| {
            let flexible = outcome.summary[&format!("theta_{}_flexible_rms_rad", mass.name)];
            let column = format!("theta_{}_{observer}", mass.name);
            let error = outcome.summary[&format!("{column}_error_rms_rad")];
            let relative = outcome.summary[&format!("{column}_error_relative")];
            assert!((relative - error / flexible).abs() <= 1e-12 * relative);
            // The chirp really moves the masses relative to the rotor.
            assert!(
                flexible > 1e-3,
                "{}: flexible motion {flexible} rad",
                mass.name
            );
            (mass.name.clone(), relative)
        })
        .collect()
}

#[test]
fn model_observer_tracks_every_mass_to_a_tenth_of_its_flexible_motion() {
    let cases = [
        ("three-inertia Kalman", three_inertia()),
        (
            "three-inertia Luenberger",
            with_luenberger(three_inertia(), &[30.0, 40.0, 50.0, 60.0, 70.0, 80.0]),
        ),
        ("two-inertia Kalman", two_inertia()),
        (
            "two-inertia Luenberger",
            with_luenberger(two_inertia(), &[200.0, 300.0]),
        ),
    ];
    let mut failures = Vec::new();
    for (name, model) in cases {
        for (mass, relative) in relative_errors(&model, "model", true) {
            eprintln!("{name} {mass}: model observer error {relative:.4} × the flexible motion");
            if relative > MODEL_OBSERVER_BOUND {
                failures.push(format!("{name} {mass}: {relative:.4}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The recursive observer's first-mass estimate, noise-free, must beat the trivial estimate
/// `θ̂_1 = θ_m`. Measured (seed 0, full run), first-order hold: three-inertia
/// 0.94 / 6.1 / 40 × the flexible motion of m1/m2/m3, two-inertia 0.86; with the spring lag
/// under ZOH (one sample of delay) 1.03 / 5.6 / 34 and 1.05. The masses beyond the first are a
/// limit of the method, not of its discretisation: its double derivative, filtered at 150 rad/s,
/// sits among the 50–270 rad/s modes (docs/THEORY.md §5.2); with realistic sensors the same runs
/// give 0.99 / 6.5 / 43 and 0.97.
#[test]
fn recursive_observer_first_mass_beats_the_rotor_position() {
    for (name, model) in [
        ("three-inertia", three_inertia()),
        ("two-inertia", two_inertia()),
    ] {
        let (mass, relative) = relative_errors(&model, "recursive", false)
            .into_iter()
            .next()
            .expect("a mass");
        eprintln!("{name} {mass}: recursive observer error {relative:.4} × the flexible motion");
        assert!(relative < 1.0, "{name} {mass}: {relative}");
    }
}
