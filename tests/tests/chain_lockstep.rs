//! Lockstep tests: the generated chain observers and controller against the runtime's
//! reference implementations, for every chain model in `models/` and every chain variant in
//! `tests/variants/` (which take the emission paths the corpus does not: Tustin, undamped
//! couplings, Luenberger gains, the recursive estimator as the PID's input, no current limit).
//!
//! Both routes implement the definitions of ARCHITECTURE.md "Discrete-time conventions"
//! independently (codegen: compile-time coefficients, structural zeros, Kalman gain by
//! doubling; runtime: nalgebra matrices built at run time, its own Riccati solver). Every block
//! gets the same seeded random input sequence and every output must agree to
//! [`BLOCK_TOLERANCE`] (a closed-loop trace to [`CLOSED_LOOP_TOLERANCE`]), measured relative to
//! the peak magnitude of that output over the run
//! (the outputs cross zero, so a pointwise relative error would be meaningless at the
//! crossings).
//!
//! Closed loop: the generated `Controller` drives the runtime plant through the model's
//! sensorless PID step scenario (the scenario of the model's own target mass, with the
//! runtime's `PID_STEP` and `PID_STEP_TIME`), with ideal and with realistic sensors, and the
//! trace — true states and measurements — and every estimate the generated `Controller` outputs
//! must reproduce the run in which the runtime's reference controller drives the plant.

use std::collections::BTreeMap;

use plantc_dsl::ir::{self, Chain, Model, Plant};
use plantc_runtime::chain::controller::{ChainController, ChainMeasurement};
use plantc_runtime::chain::model_observer::ModelObserver;
use plantc_runtime::chain::observers::{
    DisturbanceObserver, ReactionTorqueObserver, RigidMotionEstimator,
};
use plantc_runtime::chain::plant::ChainPlant;
use plantc_runtime::chain::position_observer::RecursivePositionObserver;
use plantc_runtime::chain::run::{ChainRunOptions, CommandLaw, PeriodView, run_chain};
use plantc_runtime::chain::simulation::DEFAULT_INTEGRATOR;
use plantc_runtime::scenario::chain::{PID_STEP, PID_STEP_TIME};
use plantc_runtime::sensors::SensorModel;
use plantc_runtime::trace::Trace;
use plantc_tests::compare;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Agreement required of a block (and of the controller) on random inputs, relative to an
/// output's peak. Measured worst: 9.9e-13, the model observer of both two-inertia models
/// (`tests/variants/tustin-two-inertia.plant` and `models/two-inertia.plant`), whose gains the
/// two routes compute with different Riccati solvers; every other block stays below 3e-13.
/// A tenfold margin over that figure; a wrong coefficient scaled by 1 + 1e-6 shows as 1e-9 or
/// more (the tested mutations are listed in ARCHITECTURE.md "Testing").
const BLOCK_TOLERANCE: f64 = 1e-11;
/// Agreement required of a closed-loop trace, relative to a column's peak. Measured worst:
/// 2.4e-11, the disturbance of `tustin-two-inertia` with realistic sensors: 1.5 s of plant
/// integration fed back through the controller amplifies the blocks' rounding differences.
/// A fortyfold margin, so a change in the integration order does not fail the lockstep; a
/// coefficient scaled by 1 + 1e-6 still shows as 1.7e-8 or more.
const CLOSED_LOOP_TOLERANCE: f64 = 1e-9;
/// Length of every random input sequence, samples.
const STEPS: usize = 4000;

/// Compiles a model text that must be valid.
fn load(source: &str) -> (Model, Chain) {
    let compiled = plantc_dsl::compile(source);
    let model = compiled
        .model
        .unwrap_or_else(|| panic!("model does not compile: {:?}", compiled.diagnostics));
    let Plant::Chain(chain) = &model.plant else {
        panic!("not a chain model")
    };
    let chain = chain.clone();
    (model, chain)
}

/// Accumulates one named output of both routes and checks their agreement.
struct Agreement {
    name: String,
    generated: Vec<f64>,
    reference: Vec<f64>,
}

impl Agreement {
    fn new(name: impl Into<String>) -> Self {
        Agreement {
            name: name.into(),
            generated: Vec::new(),
            reference: Vec::new(),
        }
    }

    fn push(&mut self, generated: f64, reference: f64) {
        self.generated.push(generated);
        self.reference.push(reference);
    }

    /// Checks the agreement of a block to [`BLOCK_TOLERANCE`].
    fn check(&self) {
        self.check_within(BLOCK_TOLERANCE);
    }

    fn check_within(&self, tolerance: f64) {
        compare::assert_agrees_to_peak_fraction(
            &self.name,
            &self.generated,
            &self.reference,
            tolerance,
        );
    }
}

/// Seeded random measurements: current uniform in ±80 % of the limit (±2 A without one),
/// rotor velocity a bounded random walk, rotor position its integral plus a random offset, and
/// a reaction torque uniform in ±`torque_scale`.
struct RandomInputs {
    rng: ChaCha8Rng,
    current_range: f64,
    torque_scale: f64,
    velocity: f64,
    position: f64,
    sample_time: f64,
}

impl RandomInputs {
    fn new(chain: &Chain, sample_time: f64, seed: u64) -> Self {
        let limit = chain.actuator.current_limit;
        let current_range = if limit.is_finite() { 0.8 * limit } else { 2.0 };
        let torque_scale = chain.actuator.torque_constant * current_range;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let position = rng.random_range(-3.0..3.0);
        RandomInputs {
            rng,
            current_range,
            torque_scale,
            velocity: 0.0,
            position,
            sample_time,
        }
    }

    /// `(current, motor_position, motor_velocity, reaction_torque)` of the next sample.
    fn next(&mut self) -> (f64, f64, f64, f64) {
        let current = self
            .rng
            .random_range(-self.current_range..self.current_range);
        self.velocity = (self.velocity + self.rng.random_range(-2.0..2.0)).clamp(-40.0, 40.0);
        self.position += self.velocity * self.sample_time;
        let torque = self.rng.random_range(-self.torque_scale..self.torque_scale);
        (current, self.position, self.velocity, torque)
    }
}

/// The generated controller's estimates of one closed-loop run, by the name of the trace column
/// that holds the runtime's estimate of the same quantity.
type Estimates = BTreeMap<String, Vec<f64>>;

fn record(estimates: &mut Estimates, column: &str, value: f64) {
    match estimates.get_mut(column) {
        Some(series) => series.push(value),
        None => {
            estimates.insert(column.to_owned(), vec![value]);
        }
    }
}

/// True for the trace columns the run loop fills from the runtime's controller and estimators.
fn is_runtime_estimate(column: &str) -> bool {
    ["_estimate", "_recursive", "_model"]
        .iter()
        .any(|suffix| column.ends_with(suffix))
}

/// Runs both closed loops of the model's own PID scenario and compares every trace column: the
/// plant's states and the measurements of both runs, and the estimates the generated
/// controller recorded (`generated_command` fills [`Estimates`]) against the reference run's.
/// The generated run's own estimate columns are the runtime's observers fed with that run's
/// measurements, not the generated code's, so they are not compared; the generated
/// estimators the controller does not output are compared on their own in this file.
fn closed_loop_agreement<G: FnMut(&PeriodView<'_>, f64, &mut Estimates) -> f64>(
    model: &Model,
    chain: &Chain,
    realistic: bool,
    periods: usize,
    mut generated_command: G,
) -> Vec<Agreement> {
    struct Law<'a> {
        command: &'a mut dyn FnMut(&PeriodView<'_>, f64) -> f64,
    }
    impl CommandLaw for Law<'_> {
        fn reference(&mut self, time: f64) -> f64 {
            if time >= PID_STEP_TIME { PID_STEP } else { 0.0 }
        }
        fn command(&mut self, view: &PeriodView<'_>, reference: f64) -> f64 {
            (self.command)(view, reference)
        }
    }
    let options = ChainRunOptions {
        sensors: SensorModel::of_actuator(&chain.actuator, realistic),
        seed: 7,
        integrator: DEFAULT_INTEGRATOR,
        progress: None,
    };
    let run = |command: &mut dyn FnMut(&PeriodView<'_>, f64) -> f64| -> Trace {
        let controller =
            ChainController::new(model, chain, chain.pid.clone()).expect("runtime controller");
        let mut law = Law { command };
        run_chain(
            model,
            chain,
            ChainPlant::new(chain),
            controller,
            &mut law,
            periods,
            &options,
        )
        .expect("simulation runs")
    };
    let mut runtime_command =
        |view: &PeriodView<'_>, _reference: f64| view.controller.pid.map_or(0.0, |pid| pid.command);
    let reference_trace = run(&mut runtime_command);
    let mut estimates = Estimates::new();
    let generated_trace =
        run(&mut |view, reference| generated_command(view, reference, &mut estimates));
    let label = if realistic { "realistic" } else { "ideal" };
    for column in estimates.keys() {
        assert!(
            reference_trace.column(column).is_some(),
            "the generated controller's {column} has no reference column"
        );
    }
    reference_trace
        .columns()
        .iter()
        .filter_map(|column| {
            let name = &column.name;
            let generated = match estimates.get(name) {
                Some(series) => series.clone(),
                None if is_runtime_estimate(name) => return None,
                None => generated_trace.column(name).unwrap_or_default(),
            };
            let mut agreement = Agreement::new(format!("closed loop ({label}) {name}"));
            for (generated, reference) in generated
                .into_iter()
                .zip(reference_trace.column(name).unwrap_or_default())
            {
                agreement.push(generated, reference);
            }
            Some(agreement)
        })
        .collect()
}

macro_rules! block_lockstep_test {
    (disturbance) => {
        #[test]
        fn disturbance_observer_matches_runtime() {
            let (model, chain) = load(SOURCE);
            let parameters = chain.observers.disturbance.as_ref().expect("declared");
            let mut reference =
                DisturbanceObserver::new(parameters, model.sample_time, model.discretization)
                    .expect("runtime");
            let mut generated = generated::DisturbanceObserver::new();
            let mut inputs = RandomInputs::new(&chain, model.sample_time, 1);
            let mut agreement = Agreement::new("DisturbanceObserver");
            for _ in 0..STEPS {
                let (current, _, velocity, _) = inputs.next();
                agreement.push(
                    generated.step(current, velocity),
                    reference.step(current, velocity),
                );
            }
            agreement.check();
            // reset returns to the initial state: the first output is again the response to zero state.
            generated.reset();
            let mut fresh = generated::DisturbanceObserver::new();
            assert_eq!(generated.step(1.0, 2.0), fresh.step(1.0, 2.0));
        }
    };
    (reaction_torque) => {
        #[test]
        fn reaction_torque_observer_matches_runtime() {
            let (model, chain) = load(SOURCE);
            let parameters = chain.observers.reaction_torque.as_ref().expect("declared");
            let mut reference =
                ReactionTorqueObserver::new(parameters, model.sample_time, model.discretization)
                    .expect("runtime");
            let mut generated = generated::ReactionTorqueObserver::new();
            let mut inputs = RandomInputs::new(&chain, model.sample_time, 2);
            let mut agreement = Agreement::new("ReactionTorqueObserver");
            for _ in 0..STEPS {
                let (current, _, velocity, _) = inputs.next();
                agreement.push(
                    generated.step(current, velocity),
                    reference.step(current, velocity),
                );
            }
            agreement.check();
        }

        #[test]
        fn identified_friction_matches_runtime_friction() {
            let (_, chain) = load(SOURCE);
            let friction = &chain
                .observers
                .reaction_torque
                .as_ref()
                .expect("declared")
                .friction;
            let mut agreement = Agreement::new("identified_friction_torque");
            for index in 0..=4000 {
                let velocity = -20.0 + 0.01 * index as f64;
                agreement.push(
                    generated::identified_friction_torque(velocity),
                    plantc_runtime::friction::friction_torque(friction, velocity),
                );
            }
            // The ramp and table slopes are folded into one multiplication each, so the two
            // evaluations differ by rounding only.
            agreement.check();
        }

        #[test]
        fn rigid_motion_estimator_matches_runtime() {
            let (model, chain) = load(SOURCE);
            let total: f64 = chain.masses.iter().map(|mass| mass.inertia).sum();
            let mut reference =
                RigidMotionEstimator::new(total, model.sample_time).expect("estimator");
            let mut generated = generated::RigidMotionEstimator::new();
            let mut inputs = RandomInputs::new(&chain, model.sample_time, 3);
            let mut agreement = Agreement::new("RigidMotionEstimator");
            for _ in 0..STEPS {
                let (_, _, _, torque) = inputs.next();
                agreement.push(generated.step(torque).position, reference.step(torque));
            }
            agreement.check();
        }
        #[test]
        fn rigid_motion_estimator_integrates_exactly() {
            // A torque held constant is integrated exactly: Θ(k Ts) = (τ/ΣJ)(k Ts)²/2; with
            // no torque, the integration constants give Θ = c_3 + c_2 t.
            let (_, chain) = load(SOURCE);
            let total: f64 = chain.masses.iter().map(|mass| mass.inertia).sum();
            let torque = 0.01;
            let mut estimator = generated::RigidMotionEstimator::new();
            for k in 0..=1000 {
                let time = k as f64 * generated::SAMPLE_TIME;
                let motion = estimator.step(torque);
                let expected = torque / total * time * time / 2.0;
                assert!(
                    (motion.position - expected).abs() <= 1e-12 * expected.abs().max(1e-9),
                    "k = {k}"
                );
                assert!(
                    (motion.velocity - torque / total * time).abs()
                        <= 1e-12 * (torque / total * time).max(1e-9)
                );
            }
            estimator.set(1.0, 2.0);
            for k in 0..100 {
                let time = k as f64 * generated::SAMPLE_TIME;
                let motion = estimator.step(0.0);
                assert!((motion.position - (1.0 + 2.0 * time)).abs() < 1e-12);
            }
        }
    };
    (position) => {
        #[test]
        fn recursive_position_observer_matches_runtime() {
            let (model, chain) = load(SOURCE);
            let parameters = chain.observers.position.as_ref().expect("declared");
            let mut reference = RecursivePositionObserver::new(
                &chain,
                parameters,
                model.sample_time,
                model.discretization,
            )
            .expect("runtime");
            let mut generated = generated::PositionObserver::new();
            let mut inputs = RandomInputs::new(&chain, model.sample_time, 4);
            let mut agreements: Vec<Agreement> = chain
                .masses
                .iter()
                .map(|mass| Agreement::new(format!("PositionObserver {}", mass.name)))
                .collect();
            for _ in 0..STEPS {
                let (_, position, velocity, torque) = inputs.next();
                let ours = generated.step(position, velocity, torque);
                let theirs = reference.step(position, torque);
                for (index, agreement) in agreements.iter_mut().enumerate() {
                    agreement.push(ours[index], theirs[index]);
                }
            }
            agreements.iter().for_each(Agreement::check);
        }
    };
    (model) => {
        #[test]
        fn model_observer_matches_runtime() {
            let (model, chain) = load(SOURCE);
            let parameters = chain.observers.model.as_ref().expect("declared");
            let mut reference = ModelObserver::new(
                &chain,
                &parameters.method,
                model.sample_time,
                model.discretization,
            )
            .expect("runtime");
            let mut generated = generated::ModelObserver::new();
            let mut inputs = RandomInputs::new(&chain, model.sample_time, 5);
            let mut agreements: Vec<Agreement> = chain
                .masses
                .iter()
                .map(|mass| Agreement::new(format!("ModelObserver {}", mass.name)))
                .collect();
            for _ in 0..STEPS {
                let (_, position, velocity, torque) = inputs.next();
                let ours = generated.step(position, velocity, torque);
                let theirs = reference.step(position, velocity, torque);
                for (index, agreement) in agreements.iter_mut().enumerate() {
                    agreement.push(ours[index], theirs[index]);
                }
            }
            agreements.iter().for_each(Agreement::check);
        }
    };
    (controller) => {
        #[test]
        fn controller_matches_runtime_on_random_measurements() {
            let (model, chain) = load(SOURCE);
            let mut reference =
                ChainController::new(&model, &chain, chain.pid.clone()).expect("runtime");
            let mut generated = generated::Controller::new();
            let mut inputs = RandomInputs::new(&chain, model.sample_time, 6);
            let mut rng = ChaCha8Rng::seed_from_u64(60);
            // References large enough that the proportional term alone exceeds the current
            // limit, so saturation and the anti-windup branch are exercised.
            let pid_parameters = chain.pid.as_ref().expect("PID");
            let limit = chain.actuator.current_limit;
            let exercise_saturation = limit.is_finite() && pid_parameters.kp > 0.0;
            let reference_range = if exercise_saturation {
                (2.0 * limit / pid_parameters.kp).max(1.0)
            } else {
                1.0
            };
            let mut command = Agreement::new("Controller current_ref");
            let mut torque = Agreement::new("Controller reaction_torque");
            let mut disturbance = Agreement::new("Controller disturbance");
            let mut position = Agreement::new("Controller positions[target]");
            let mut saturated_steps = 0;
            for _ in 0..STEPS {
                let (current, motor_position, motor_velocity, _) = inputs.next();
                let target_reference = rng.random_range(-reference_range..reference_range);
                let ours = generated.step(
                    &generated::Measurement {
                        current,
                        motor_position,
                        motor_velocity,
                    },
                    target_reference,
                );
                let theirs = reference.step(
                    ChainMeasurement {
                        current,
                        rotor_position: motor_position,
                        rotor_velocity: motor_velocity,
                    },
                    target_reference,
                );
                let pid = theirs.pid.expect("runtime PID");
                // The runtime's reference controller takes every sample; so must the generated
                // one on these valid inputs (its fault handling is tests/controller_faults.rs).
                assert!(!ours.fault, "a valid sample was rejected as a fault");
                saturated_steps += usize::from(ours.saturated);
                command.push(ours.current_ref, pid.command);
                torque.push(ours.reaction_torque, theirs.reaction_torque.unwrap_or(0.0));
                disturbance.push(ours.disturbance, theirs.disturbance.unwrap_or(0.0));
                let estimates = match chain.pid.as_ref().map(|pid| pid.estimator) {
                    Some(ir::PositionEstimator::Recursive) => theirs.recursive_positions,
                    _ => theirs.model_positions,
                };
                let estimates = estimates.expect("runtime estimates");
                position.push(
                    ours.positions[generated::TARGET_MASS],
                    estimates[generated::TARGET_MASS],
                );
            }
            for agreement in [&command, &torque, &position] {
                agreement.check();
            }
            if chain.observers.disturbance.is_some() {
                disturbance.check();
            }
            if exercise_saturation {
                assert!(saturated_steps > 0, "the saturation branch was never taken");
                assert!(saturated_steps < STEPS, "the command was always saturated");
            }
        }

        #[test]
        fn controller_reproduces_runtime_closed_loop() {
            let (model, chain) = load(SOURCE);
            let periods = (1.5 / model.sample_time).round() as usize;
            let pid = chain.pid.as_ref().expect("PID");
            let estimator = match pid.estimator {
                ir::PositionEstimator::Recursive => "recursive",
                ir::PositionEstimator::Model => "model",
            };
            let position_columns: Vec<String> = chain
                .masses
                .iter()
                .map(|mass| format!("theta_{}_{estimator}", mass.name))
                .collect();
            for realistic in [false, true] {
                let mut generated = generated::Controller::new();
                let mut command_agreement = Agreement::new("closed loop command");
                let agreements = closed_loop_agreement(
                    &model,
                    &chain,
                    realistic,
                    periods,
                    |view, reference, estimates| {
                        let measurement = generated::Measurement {
                            current: view.measurement.current,
                            motor_position: view.measurement.rotor_position,
                            motor_velocity: view.measurement.rotor_velocity,
                        };
                        let output = generated.step(&measurement, reference);
                        assert!(
                            !output.fault,
                            "a closed-loop sample was rejected as a fault"
                        );
                        command_agreement.push(
                            output.current_ref,
                            view.controller.pid.map_or(0.0, |pid| pid.command),
                        );
                        if chain.observers.disturbance.is_some() {
                            record(estimates, "disturbance_estimate", output.disturbance);
                        }
                        record(estimates, "tau_reac_estimate", output.reaction_torque);
                        for (column, position) in position_columns.iter().zip(output.positions) {
                            record(estimates, column, position);
                        }
                        output.current_ref
                    },
                );
                command_agreement.check_within(CLOSED_LOOP_TOLERANCE);
                let compared = |column: &str| {
                    agreements
                        .iter()
                        .any(|agreement| agreement.name.ends_with(&format!(") {column}")))
                };
                assert!(
                    compared("tau_reac_estimate") && position_columns.iter().all(|c| compared(c)),
                    "the generated controller's estimates were not compared"
                );
                for agreement in agreements
                    .iter()
                    .filter(|agreement| agreement.reference.iter().any(|value| *value != 0.0))
                {
                    agreement.check_within(CLOSED_LOOP_TOLERANCE);
                }
                let target = pid.target.0;
                let response = agreements
                    .iter()
                    .find(|agreement| {
                        agreement
                            .name
                            .ends_with(&format!("theta_{}_true", chain.masses[target].name))
                    })
                    .expect("target column");
                // The loop really moved the target, so the comparison is not between two
                // resting plants. (How well it tracks the step is the scenario tests' business.)
                let travel = response
                    .reference
                    .iter()
                    .fold(0.0_f64, |peak, value| peak.max(value.abs()));
                assert!(
                    travel > 0.3 * PID_STEP,
                    "the target moved only {travel} rad"
                );
            }
        }
    };
}

/// The lockstep tests of one model: `$parent` is the `plantc_tests` module that holds its
/// generated code, `$directory` the folder of its source relative to the tests crate.
macro_rules! chain_lockstep_module {
    ($module:ident, $parent:ident, $directory:literal, $file:literal, [$($block:ident),*]) => {
        mod $module {
            #[allow(unused_imports)]
            use super::*;
            #[allow(unused_imports)]
            use plantc_tests::$parent::$module as generated;

            const SOURCE: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), $directory, $file));

            $(block_lockstep_test!($block);)*
        }
    };
}

macro_rules! chain_lockstep_tests {
    ($module:ident, $file:literal, [$($block:ident),*]) => {
        chain_lockstep_module!($module, generated, "/../models/", $file, [$($block),*]);
    };
}

macro_rules! variant_lockstep_tests {
    ($module:ident, $file:literal, [$($block:ident),*]) => {
        chain_lockstep_module!($module, variants, "/variants/", $file, [$($block),*]);
    };
}

plantc_tests::for_each_chain_model!(chain_lockstep_tests);
plantc_tests::for_each_chain_variant!(variant_lockstep_tests);
