//! Benchmarks of the generated chain code beside the runtime's reference implementation of the
//! same step, for every chain model in `models/`.
//!
//! Run with `cargo bench -p plantc-benches --bench controller`. First a plain timing loop prints,
//! per model and block, the generated and the runtime nanoseconds per step and their ratio
//! (median of several rounds over a fixed, seeded measurement sequence); then divan runs the
//! same steps with its own statistics.

use std::hint::black_box;
use std::time::Instant;

use plantc_dsl::ir::{Chain, Model, Plant};
use plantc_runtime::chain::controller::{ChainController, ChainMeasurement};
use plantc_runtime::chain::model_observer::ModelObserver;
use plantc_runtime::chain::observers::{DisturbanceObserver, ReactionTorqueObserver};
use plantc_runtime::chain::position_observer::RecursivePositionObserver;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Samples in the measurement sequence that every step walks through cyclically.
const SEQUENCE: usize = 1024;

fn load(source: &str) -> (Model, Chain) {
    let compiled = plantc_dsl::compile(source);
    let Some(model) = compiled.model else {
        panic!("model does not compile")
    };
    let Plant::Chain(chain) = &model.plant else {
        panic!("not a chain")
    };
    let chain = chain.clone();
    (model, chain)
}

/// `(current, motor_position, motor_velocity, reaction_torque, reference)` samples.
fn measurements(chain: &Chain) -> Vec<[f64; 5]> {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let limit = if chain.actuator.current_limit.is_finite() {
        chain.actuator.current_limit
    } else {
        2.0
    };
    let mut velocity: f64 = 0.0;
    let mut position = 0.0;
    (0..SEQUENCE)
        .map(|_| {
            velocity = (velocity + rng.random_range(-1.0..1.0)).clamp(-20.0, 20.0);
            position += velocity * 1e-3;
            [
                rng.random_range(-limit..limit),
                position,
                velocity,
                rng.random_range(-0.05..0.05),
                rng.random_range(-1.0..1.0),
            ]
        })
        .collect()
}

/// Median nanoseconds per call of `step` over the sequence.
fn time_per_step(samples: &[[f64; 5]], mut step: impl FnMut(&[f64; 5])) -> f64 {
    let rounds = 15;
    let repetitions = 20;
    let mut per_step: Vec<f64> = (0..rounds)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..repetitions {
                for sample in samples {
                    step(black_box(sample));
                }
            }
            start.elapsed().as_nanos() as f64 / (repetitions * samples.len()) as f64
        })
        .collect();
    per_step.sort_by(f64::total_cmp);
    per_step[rounds / 2]
}

fn report(model: &str, block: &str, generated: f64, runtime: f64) {
    println!(
        "{model:>16} {block:<26} generated {generated:8.1} ns/step   runtime {runtime:9.1} ns/step   ratio {:7.1}x",
        runtime / generated
    );
}

macro_rules! block_benchmarks {
    (disturbance) => {
        pub fn compare() {
            let (model, chain) = load(SOURCE);
            let samples = measurements(&chain);
            let mut generated = generated::DisturbanceObserver::new();
            let ours = time_per_step(&samples, |s| {
                black_box(generated.step(s[0], s[2]));
            });
            let parameters = chain.observers.disturbance.as_ref().expect("declared");
            let mut reference =
                DisturbanceObserver::new(parameters, model.sample_time, model.discretization)
                    .expect("runtime");
            let theirs = time_per_step(&samples, |s| {
                black_box(reference.step(s[0], s[2]));
            });
            report(NAME, "DisturbanceObserver::step", ours, theirs);
        }

        #[divan::bench]
        fn generated_step(bencher: divan::Bencher) {
            let (_, chain) = load(SOURCE);
            let samples = measurements(&chain);
            let mut observer = generated::DisturbanceObserver::new();
            let mut index = 0;
            bencher.bench_local(|| {
                index = (index + 1) % SEQUENCE;
                let sample = black_box(&samples[index]);
                observer.step(sample[0], sample[2])
            });
        }
    };
    (reaction_torque) => {
        pub fn compare() {
            let (model, chain) = load(SOURCE);
            let samples = measurements(&chain);
            let mut generated = generated::ReactionTorqueObserver::new();
            let ours = time_per_step(&samples, |s| {
                black_box(generated.step(s[0], s[2]));
            });
            let parameters = chain.observers.reaction_torque.as_ref().expect("declared");
            let mut reference =
                ReactionTorqueObserver::new(parameters, model.sample_time, model.discretization)
                    .expect("runtime");
            let theirs = time_per_step(&samples, |s| {
                black_box(reference.step(s[0], s[2]));
            });
            report(NAME, "ReactionTorqueObserver::step", ours, theirs);
        }

        #[divan::bench]
        fn generated_step(bencher: divan::Bencher) {
            let (_, chain) = load(SOURCE);
            let samples = measurements(&chain);
            let mut observer = generated::ReactionTorqueObserver::new();
            let mut index = 0;
            bencher.bench_local(|| {
                index = (index + 1) % SEQUENCE;
                let sample = black_box(&samples[index]);
                observer.step(sample[0], sample[2])
            });
        }
    };
    (position) => {
        pub fn compare() {
            let (model, chain) = load(SOURCE);
            let samples = measurements(&chain);
            let mut generated = generated::PositionObserver::new();
            let ours = time_per_step(&samples, |s| {
                black_box(generated.step(s[1], s[2], s[3]));
            });
            let parameters = chain.observers.position.as_ref().expect("declared");
            let mut reference = RecursivePositionObserver::new(
                &chain,
                parameters,
                model.sample_time,
                model.discretization,
            )
            .expect("runtime");
            let theirs = time_per_step(&samples, |s| {
                black_box(reference.step(s[1], s[3]));
            });
            report(NAME, "PositionObserver::step", ours, theirs);
        }

        #[divan::bench]
        fn generated_step(bencher: divan::Bencher) {
            let (_, chain) = load(SOURCE);
            let samples = measurements(&chain);
            let mut observer = generated::PositionObserver::new();
            let mut index = 0;
            bencher.bench_local(|| {
                index = (index + 1) % SEQUENCE;
                let sample = black_box(&samples[index]);
                observer.step(sample[1], sample[2], sample[3])
            });
        }
    };
    (model) => {
        pub fn compare() {
            let (model, chain) = load(SOURCE);
            let samples = measurements(&chain);
            let mut generated = generated::ModelObserver::new();
            let ours = time_per_step(&samples, |s| {
                black_box(generated.step(s[1], s[2], s[3]));
            });
            let parameters = chain.observers.model.as_ref().expect("declared");
            let mut reference = ModelObserver::new(
                &chain,
                &parameters.method,
                model.sample_time,
                model.discretization,
            )
            .expect("runtime");
            let theirs = time_per_step(&samples, |s| {
                black_box(reference.step(s[1], s[2], s[3]));
            });
            report(NAME, "ModelObserver::step", ours, theirs);
        }

        #[divan::bench]
        fn generated_step(bencher: divan::Bencher) {
            let (_, chain) = load(SOURCE);
            let samples = measurements(&chain);
            let mut observer = generated::ModelObserver::new();
            let mut index = 0;
            bencher.bench_local(|| {
                index = (index + 1) % SEQUENCE;
                let sample = black_box(&samples[index]);
                observer.step(sample[1], sample[2], sample[3])
            });
        }
    };
    (controller) => {
        pub fn compare() {
            let (model, chain) = load(SOURCE);
            let samples = measurements(&chain);
            let mut generated = generated::Controller::new();
            let ours = time_per_step(&samples, |s| {
                let measurement = generated::Measurement {
                    current: s[0],
                    motor_position: s[1],
                    motor_velocity: s[2],
                };
                black_box(generated.step(&measurement, s[4]));
            });
            let mut reference =
                ChainController::new(&model, &chain, chain.pid.clone()).expect("runtime");
            let theirs = time_per_step(&samples, |s| {
                let measurement = ChainMeasurement {
                    current: s[0],
                    rotor_position: s[1],
                    rotor_velocity: s[2],
                };
                black_box(reference.step(measurement, s[4]));
            });
            report(NAME, "Controller::step", ours, theirs);
        }

        #[divan::bench]
        fn generated_step(bencher: divan::Bencher) {
            let (_, chain) = load(SOURCE);
            let samples = measurements(&chain);
            let mut controller = generated::Controller::new();
            let mut index = 0;
            bencher.bench_local(|| {
                index = (index + 1) % SEQUENCE;
                let sample = black_box(&samples[index]);
                let measurement = generated::Measurement {
                    current: sample[0],
                    motor_position: sample[1],
                    motor_velocity: sample[2],
                };
                controller.step(&measurement, sample[4])
            });
        }

        #[divan::bench]
        fn runtime_step(bencher: divan::Bencher) {
            let (model, chain) = load(SOURCE);
            let samples = measurements(&chain);
            let mut controller =
                ChainController::new(&model, &chain, chain.pid.clone()).expect("runtime");
            let mut index = 0;
            bencher.bench_local(|| {
                index = (index + 1) % SEQUENCE;
                let sample = black_box(&samples[index]);
                let measurement = ChainMeasurement {
                    current: sample[0],
                    rotor_position: sample[1],
                    rotor_velocity: sample[2],
                };
                controller.step(measurement, sample[4])
            });
        }
    };
}

macro_rules! chain_benchmarks {
    ($module:ident, $file:literal, [$($block:ident),*]) => {
        mod $module {
            #[allow(unused_imports)]
            use super::*;
            use plantc_tests::generated::$module as generated;

            const SOURCE: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../models/", $file));
            const NAME: &str = stringify!($module);

            $(
                pub mod $block {
                    #[allow(unused_imports)]
                    use super::*;
                    block_benchmarks!($block);
                }
            )*

            pub fn compare_all() {
                $($block::compare();)*
            }
        }
    };
}

plantc_tests::for_each_chain_model!(chain_benchmarks);

macro_rules! compare_model {
    ($module:ident, $file:literal, [$($block:ident),*]) => {
        $module::compare_all();
    };
}

fn main() {
    println!("Generated code vs the runtime reference (median ns per step):");
    plantc_tests::for_each_chain_model!(compare_model);
    divan::main();
}
