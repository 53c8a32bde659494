//! Model variants of every chain model in `models/`, derived by codegen and checked against
//! the runtime: the Tustin discretisation, undamped couplings (the recursive observer's static
//! `1/k` deflections), and Luenberger pole placement of the model observer.
//!
//! Here each chain model of `models/` is varied and codegen's derived blocks (the exact
//! matrices and gain it would emit) are run by a plain interpreter against the runtime's
//! blocks on the same seeded inputs, to [`RELATIVE_TOLERANCE`] of each output's peak: the
//! derivations on every corpus model, without generating and compiling each variation. That
//! the *emitted code* of these paths is faithful is checked by `chain_lockstep.rs`, which runs
//! the generated code of the chain variants in `tests/variants/` sample by sample against the
//! runtime.

use nalgebra::{DMatrix, DVector};
use plantc_codegen::chain::design::{ChainDesign, design};
use plantc_codegen::discretize::DiscreteSystem;
use plantc_dsl::ir::{Chain, Discretization, Model, Plant};
use plantc_runtime::chain::model_observer::ModelObserver;
use plantc_runtime::chain::observers::{DisturbanceObserver, ReactionTorqueObserver};
use plantc_runtime::chain::position_observer::RecursivePositionObserver;
use plantc_runtime::friction::friction_torque;
use plantc_tests::compare;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const RELATIVE_TOLERANCE: f64 = 1e-9;
const STEPS: usize = 3000;

/// Runs a discrete block with the step order of ARCHITECTURE.md.
struct Interpreter<'a> {
    system: &'a DiscreteSystem,
    state: DVector<f64>,
}

impl<'a> Interpreter<'a> {
    fn new(system: &'a DiscreteSystem) -> Self {
        Interpreter {
            system,
            state: DVector::zeros(system.phi.nrows()),
        }
    }

    fn step(&mut self, input: &[f64]) -> DVector<f64> {
        let input = DVector::from_row_slice(input);
        let output = &self.system.c * &self.state + &self.system.d * &input;
        self.state = &self.system.phi * &self.state + &self.system.gamma * &input;
        output
    }
}

fn tustin_models() -> Vec<(Model, Chain, ChainDesign)> {
    variant_models(|model| model.discretization = Discretization::Tustin)
}

/// Every chain model of `models/`, changed by `vary`, with codegen's design.
fn variant_models(vary: impl Fn(&mut Model)) -> Vec<(Model, Chain, ChainDesign)> {
    let directory = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut paths: Vec<_> = std::fs::read_dir(directory)
        .expect("models")
        .filter_map(Result::ok)
        .map(|entry| entry.path())
        .filter(|path| {
            path.extension()
                .is_some_and(|extension| extension == "plant")
        })
        .collect();
    paths.sort();
    let mut found = Vec::new();
    for path in paths {
        let compiled = plantc_dsl::compile(&std::fs::read_to_string(&path).expect("readable"));
        let Some(mut model) = compiled.model else {
            panic!("{} does not compile", path.display())
        };
        if !matches!(model.plant, Plant::Chain(_)) {
            continue;
        }
        vary(&mut model);
        let Plant::Chain(chain) = &model.plant else {
            continue;
        };
        let chain = chain.clone();
        let derived = design(&model, &chain, &compiled.source_map)
            .unwrap_or_else(|errors| panic!("{}: {errors:?}", path.display()));
        found.push((model, chain, derived));
    }
    assert!(!found.is_empty(), "no chain model in models/");
    found
}

fn assert_agree(name: &str, ours: &[f64], theirs: &[f64]) {
    compare::assert_agrees_to_peak_fraction(name, ours, theirs, RELATIVE_TOLERANCE);
}

/// `(current, motor_position, motor_velocity, reaction_torque)` samples.
fn inputs(chain: &Chain, sample_time: f64, seed: u64) -> Vec<[f64; 4]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let limit = if chain.actuator.current_limit.is_finite() {
        chain.actuator.current_limit
    } else {
        2.0
    };
    let (mut velocity, mut position) = (0.0_f64, 0.3_f64);
    (0..STEPS)
        .map(|_| {
            velocity = (velocity + rng.random_range(-2.0..2.0)).clamp(-40.0, 40.0);
            position += velocity * sample_time;
            [
                rng.random_range(-limit..limit),
                position,
                velocity,
                rng.random_range(-0.1..0.1),
            ]
        })
        .collect()
}

#[test]
fn filters_match_the_runtime_under_tustin() {
    for (model, chain, derived) in tustin_models() {
        let (ts, method) = (model.sample_time, model.discretization);
        let samples = inputs(&chain, ts, 1);
        if let (Some(block), Some(parameters)) =
            (&derived.disturbance, &chain.observers.disturbance)
        {
            let mut ours = Interpreter::new(&block.system);
            let mut theirs = DisturbanceObserver::new(parameters, ts, method).expect("runtime");
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for [current, _, velocity, _] in &samples {
                a.push(ours.step(&[*current, *velocity])[0]);
                b.push(theirs.step(*current, *velocity));
            }
            assert_agree(&format!("{} DOB", model.name), &a, &b);
        }
        if let (Some(block), Some(parameters)) =
            (&derived.reaction_torque, &chain.observers.reaction_torque)
        {
            let mut ours = Interpreter::new(&block.system);
            let mut friction_velocity = Interpreter::new(&block.friction_velocity);
            let mut theirs = ReactionTorqueObserver::new(parameters, ts, method).expect("runtime");
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for [current, _, velocity, _] in &samples {
                let at = friction_velocity.step(&[*velocity])[0];
                let friction = friction_torque(&block.friction, at);
                a.push(ours.step(&[*current, *velocity, friction])[0]);
                b.push(theirs.step(*current, *velocity));
            }
            assert_agree(&format!("{} RTOB", model.name), &a, &b);
        }
    }
}

#[test]
fn position_observers_match_the_runtime_under_tustin() {
    compare_position_observers(tustin_models());
}

#[test]
fn undamped_couplings_match_the_runtime() {
    let variants = variant_models(|model| {
        if let Plant::Chain(chain) = &mut model.plant {
            for coupling in &mut chain.couplings {
                coupling.damping = 0.0;
            }
        }
    });
    for (_, chain, derived) in &variants {
        // Without damping the deflections are static: only the derivative filters have states.
        let states = derived
            .position
            .as_ref()
            .map_or(0, |block| block.system.phi.nrows());
        assert_eq!(states, 2 * (chain.masses.len() - 1));
    }
    compare_position_observers(variants);
}

#[test]
fn luenberger_gains_match_the_runtime() {
    let variants = variant_models(|model| {
        if let Plant::Chain(chain) = &mut model.plant {
            // This compares the observers alone: the models' PID closed on an estimate with
            // these poles is unstable, which the closed-loop analysis rejects (E0600).
            chain.pid = None;
            let states = 2 * chain.masses.len() + 1;
            if let Some(observer) = &mut chain.observers.model {
                observer.method = plantc_dsl::ir::ModelObserverMethod::Luenberger {
                    poles: (0..states)
                        .map(|index| 150.0 + 40.0 * index as f64)
                        .collect(),
                };
            }
        }
    });
    compare_position_observers(variants);
}

fn compare_position_observers(variants: Vec<(Model, Chain, ChainDesign)>) {
    for (model, chain, derived) in variants {
        let (ts, method) = (model.sample_time, model.discretization);
        let samples = inputs(&chain, ts, 2);
        let n = chain.masses.len();
        if let (Some(block), Some(parameters)) = (&derived.position, &chain.observers.position) {
            let mut ours = Interpreter::new(&block.system);
            let mut theirs =
                RecursivePositionObserver::new(&chain, parameters, ts, method).expect("runtime");
            let (mut a, mut b) = (vec![Vec::new(); n], vec![Vec::new(); n]);
            for [_, position, _, torque] in &samples {
                let (x, y) = (
                    ours.step(&[*position, *torque]),
                    theirs.step(*position, *torque),
                );
                for mass in 0..n {
                    a[mass].push(x[mass]);
                    b[mass].push(y[mass]);
                }
            }
            for mass in 0..n {
                assert_agree(
                    &format!("{} recursive {}", model.name, chain.masses[mass].name),
                    &a[mass],
                    &b[mass],
                );
            }
        }
        if let (Some(block), Some(parameters)) = (&derived.model, &chain.observers.model) {
            let mut theirs =
                ModelObserver::new(&chain, &parameters.method, ts, method).expect("runtime");
            let plant = &block.plant;
            let mut prior = DVector::<f64>::zeros(plant.phi.nrows());
            let (mut a, mut b) = (vec![Vec::new(); n], vec![Vec::new(); n]);
            for [_, position, velocity, torque] in &samples {
                let input = DVector::from_row_slice(&[*position, *velocity]);
                let predicted = (&plant.c * &prior + &plant.d * &input)[0];
                let posterior: DVector<f64> = &prior + &block.gain * (torque - predicted);
                prior = &plant.phi * &posterior + &plant.gamma * &input;
                let y = theirs.step(*position, *velocity, *torque);
                for mass in 0..n {
                    a[mass].push(posterior[mass]);
                    b[mass].push(y[mass]);
                }
            }
            for mass in 0..n {
                assert_agree(
                    &format!("{} model {}", model.name, chain.masses[mass].name),
                    &a[mass],
                    &b[mass],
                );
            }
        }
    }
}

#[test]
fn tustin_keeps_the_dc_gain_of_every_filter() {
    // At DC a Tustin block equals its continuous filter: the DOB passes k_to i, the RTOB
    // k̂_t i − f̂ (its third input is the friction torque), and a motor at rest contributes no
    // velocity term to either.
    let dc_gains = |system: &plantc_codegen::discretize::DiscreteSystem| {
        let identity = DMatrix::<f64>::identity(system.phi.nrows(), system.phi.nrows());
        let inverse = (identity - &system.phi)
            .try_inverse()
            .expect("no pole at 1");
        &system.c * inverse * &system.gamma + &system.d
    };
    let mut checked = 0;
    for (_, _, derived) in tustin_models() {
        let mut blocks = Vec::new();
        if let Some(block) = &derived.disturbance {
            let scale = block.bandwidth * block.nominal_inertia;
            blocks.push((
                dc_gains(&block.system),
                vec![block.nominal_torque_constant, 0.0],
                scale,
            ));
        }
        if let Some(block) = &derived.reaction_torque {
            let scale = block.bandwidth * block.inertia;
            blocks.push((
                dc_gains(&block.system),
                vec![block.torque_constant, 0.0, -1.0],
                scale,
            ));
        }
        for (dc, expected, velocity_scale) in blocks {
            for (input, want) in expected.iter().enumerate() {
                let tolerance = 1e-12 * want.abs().max(velocity_scale);
                assert!(
                    (dc[(0, input)] - want).abs() <= tolerance,
                    "DC gain from input {input}: {} vs {want}",
                    dc[(0, input)]
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 2, "both filters of at least one model checked");
}

#[test]
fn modal_model_observer_matches_the_runtime() {
    // The closed-loop form of the current estimator and its modal realisation (which codegen
    // emits when it saves enough operations) against the runtime's model observer.
    let mut modal_forms = 0;
    for (model, chain, derived) in variant_models(|_| {}) {
        let (Some(block), Some(parameters)) = (&derived.model, &chain.observers.model) else {
            continue;
        };
        let n = chain.masses.len();
        let closed =
            plantc_codegen::chain::design::closed_loop_observer(&block.plant, &block.gain, n);
        // A modal form exists only where it is well conditioned and cheaper than the
        // closed-loop form (not for a single mass, whose two states are already minimal).
        let Some((modal, condition)) = plantc_codegen::realize::modal_realization(&closed) else {
            assert!(n < 2, "{}: no modal form for {n} masses", model.name);
            continue;
        };
        assert!(condition < plantc_codegen::realize::MAXIMUM_CONDITION);
        modal_forms += 1;
        let samples = inputs(&chain, model.sample_time, 9);
        for (label, system) in [("closed-loop", &closed), ("modal", &modal)] {
            let mut theirs = ModelObserver::new(
                &chain,
                &parameters.method,
                model.sample_time,
                model.discretization,
            )
            .expect("runtime");
            let mut ours = Interpreter::new(system);
            let (mut a, mut b) = (vec![Vec::new(); n], vec![Vec::new(); n]);
            for [_, position, velocity, torque] in &samples {
                let x = ours.step(&[*position, *velocity, *torque]);
                let y = theirs.step(*position, *velocity, *torque);
                for mass in 0..n {
                    a[mass].push(x[mass]);
                    b[mass].push(y[mass]);
                }
            }
            for mass in 0..n {
                assert_agree(
                    &format!("{} {label} {}", model.name, chain.masses[mass].name),
                    &a[mass],
                    &b[mass],
                );
            }
        }
    }
    assert!(
        modal_forms > 0,
        "no chain model of models/ has a modal model observer"
    );
}
