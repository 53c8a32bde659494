//! Every generated controller of every model in `models/`, in double and in single precision,
//! under faulty samples (ARCHITECTURE.md "Controllers under faults").
//!
//! For each measurement slot (and each joint of an arm) and each faulty value — NaN, ±∞, ± the
//! largest finite value of the precision, and ± one and a half times the slot's documented
//! bound — a faulty sample replaces a valid one of a seeded sequence at the first sample, in the
//! middle, and as a burst of several samples. Two controllers run side by side: one sees the
//! faulty samples, the other never does (it skips them). The test asserts
//!
//! - at a faulty sample: `fault` set, the output equal to the last valid one (all zero before
//!   the first valid sample), so the command is finite and inside the current limit;
//! - at every valid sample: `fault` clear and the output bit-for-bit equal to the one of the
//!   controller that never saw the fault (state held, recovery without a reset);
//! - the bounds the code uses are the documented ones (twice the current limit, `π/Ts`, 10⁶),
//!   and a value just inside a bound is accepted;
//! - a non-finite or overflowing reference, which makes the step compute a non-finite value
//!   from valid measurements, is handled the same way.
//!
//! Every standalone generated observer (chain `DisturbanceObserver`, `ReactionTorqueObserver`,
//! `RigidMotionEstimator`, `PositionObserver`, `ModelObserver`; manipulator
//! `DisturbanceObserver`, `TorqueEstimator`) is driven the same way through each input it
//! takes, and must keep its state exactly on a faulty sample and return its last valid
//! estimate (zero before the first), then agree bit for bit with the observer that never saw
//! the fault.
//!
//! The generated code is the one the build script compiled into `plantc_tests`, so the test
//! adds no crate build.

use std::f64::consts::PI;
use std::path::Path;

use plantc_dsl::ir::{Chain, Manipulator, Model, Plant};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Length of each run, samples.
const STEPS: usize = 120;
/// Where faulty samples replace valid ones: alone at the first sample, alone in the middle,
/// and a burst of five.
const FAULT_PATTERNS: [&[usize]; 3] = [&[0], &[60], &[70, 71, 72, 73, 74]];

/// The model `models/<file>`, which must compile.
fn model(file: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../models")
        .join(file);
    let source = std::fs::read_to_string(&path).unwrap_or_else(|error| panic!("{file}: {error}"));
    plantc_dsl::compile(&source)
        .model
        .unwrap_or_else(|| panic!("{file} does not compile"))
}

fn chain(model: &Model) -> &Chain {
    match &model.plant {
        Plant::Chain(chain) => chain,
        Plant::Manipulator(_) => panic!("expected a chain"),
    }
}

fn arm(model: &Model) -> &Manipulator {
    match &model.plant {
        Plant::Manipulator(arm) => arm,
        Plant::Chain(_) => panic!("expected a manipulator"),
    }
}

/// The arm of `file`: each motor's current limit as the generated code of a precision holds
/// it (`round`), the control period and 21 valid samples.
fn arm_setup(file: &str, round: fn(f64) -> f64) -> (Vec<f64>, f64, Vec<Sample>) {
    let model = model(file);
    let limits: Vec<f64> = arm(&model)
        .joints
        .iter()
        .map(|joint| round(joint.motor_or_placeholder().current_limit))
        .collect();
    let samples = valid_samples(limits.len(), &limits, model.sample_time, 21);
    (limits, model.sample_time, samples)
}

/// The documented bounds of one sample: position, velocity, and the measured current of a
/// motor with current limit `limit` (infinite without one).
fn bounds(sample_time: f64, limit: f64) -> [f64; 3] {
    [1e6, PI / sample_time, 2.0 * limit]
}

/// The faulty values for a slot whose bound is `bound`, in a precision whose largest finite
/// value is `largest`.
fn faulty_values(bound: f64, largest: f64) -> Vec<f64> {
    let mut values = vec![
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        largest,
        -largest,
    ];
    if bound.is_finite() {
        values.extend([1.5 * bound, -1.5 * bound]);
    }
    values
}

/// A seeded, physically plausible sequence of `(position, velocity, current)` per joint and
/// a position reference offset, well inside every bound.
fn valid_samples(joints: usize, limits: &[f64], sample_time: f64, seed: u64) -> Vec<Sample> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut positions: Vec<f64> = (0..joints).map(|_| rng.random_range(-0.5..0.5)).collect();
    let mut velocities = vec![0.0_f64; joints];
    (0..STEPS)
        .map(|_| {
            for (position, velocity) in positions.iter_mut().zip(&mut velocities) {
                *velocity = (*velocity + rng.random_range(-0.2..0.2)).clamp(-2.0, 2.0);
                *position += *velocity * sample_time;
            }
            let currents = limits
                .iter()
                .map(|limit| {
                    let range = if limit.is_finite() { 0.5 * limit } else { 1.0 };
                    rng.random_range(-range..range)
                })
                .collect();
            Sample {
                positions: positions.clone(),
                velocities: velocities.clone(),
                currents,
                offset: rng.random_range(-0.05..0.05),
            }
        })
        .collect()
}

/// One valid sample of [`valid_samples`].
#[derive(Debug, Clone)]
struct Sample {
    positions: Vec<f64>,
    velocities: Vec<f64>,
    currents: Vec<f64>,
    offset: f64,
}

impl Sample {
    /// The sample with slot `slot` (0 position, 1 velocity, 2 current) of joint `joint` set to
    /// `value`.
    fn with(&self, slot: usize, joint: usize, value: f64) -> Sample {
        let mut faulty = self.clone();
        let field = match slot {
            0 => &mut faulty.positions,
            1 => &mut faulty.velocities,
            _ => &mut faulty.currents,
        };
        field[joint] = value;
        faulty
    }
}

/// How to drive one generated controller type `C` with output `O` through [`check`].
struct Harness<'a, C, O> {
    /// A controller at rest.
    new: &'a dyn Fn() -> C,
    /// One step on a sample.
    step: &'a dyn Fn(&mut C, &Sample) -> O,
    /// The output with `fault` set to the given value.
    with_fault: &'a dyn Fn(O, bool) -> O,
    /// The `fault` flag.
    fault: &'a dyn Fn(&O) -> bool,
    /// The current commands, A.
    currents: &'a dyn Fn(&O) -> Vec<f64>,
    /// Each motor's current limit in the generated code's precision, A.
    limits: &'a [f64],
}

impl<C: PartialEq + std::fmt::Debug, O: PartialEq + Copy + std::fmt::Debug> Harness<'_, C, O> {
    /// The output held before any valid sample, from a first sample that is a fault (which
    /// must leave the controller at rest and command zero).
    fn rest(&self, faulty_first: &Sample) -> O {
        let mut controller = (self.new)();
        let output = (self.step)(&mut controller, faulty_first);
        assert!(
            (self.fault)(&output),
            "a faulty first sample is not flagged"
        );
        assert_eq!(controller, (self.new)(), "the state moved on a fault");
        assert!(
            (self.currents)(&output)
                .iter()
                .all(|&current| current == 0.0)
        );
        (self.with_fault)(output, false)
    }

    /// Runs two fresh controllers over `samples`, feeding one the result of `corrupt` at the
    /// samples of `pattern` and the other only the valid samples, and checks the contract of
    /// the module documentation; `rest` is the output held before any valid sample.
    fn check(
        &self,
        samples: &[Sample],
        pattern: &[usize],
        corrupt: &dyn Fn(&Sample) -> Sample,
        rest: O,
        context: &str,
    ) {
        let (mut faulty, mut clean) = ((self.new)(), (self.new)());
        let mut last_valid = rest;
        for (index, sample) in samples.iter().enumerate() {
            let context = format!("{context}, sample {index}");
            let output = if pattern.contains(&index) {
                let output = (self.step)(&mut faulty, &corrupt(sample));
                assert!(
                    (self.fault)(&output),
                    "{context}: the fault flag is not set"
                );
                assert_eq!(
                    output,
                    (self.with_fault)(last_valid, true),
                    "{context}: not the last valid output"
                );
                output
            } else {
                let output = (self.step)(&mut faulty, sample);
                let expected = (self.step)(&mut clean, sample);
                assert!(!(self.fault)(&output), "{context}: fault on a valid sample");
                assert_eq!(
                    output, expected,
                    "{context}: differs from the controller that never saw the fault"
                );
                last_valid = output;
                output
            };
            self.assert_safe(&output, &context);
        }
    }

    /// Asserts that every command of `output` is one a drive may receive: finite and inside
    /// the motor's limit.
    fn assert_safe(&self, output: &O, context: &str) {
        for (current, limit) in (self.currents)(output).into_iter().zip(self.limits) {
            assert!(
                current.is_finite(),
                "{context}: non-finite command {current}"
            );
            assert!(
                current.abs() <= *limit,
                "{context}: command {current} A beyond the limit {limit} A"
            );
        }
    }
}

macro_rules! chain_controller_faults {
    ($generated:ident, $float:ty, $file:literal, $module:ident) => {
        mod $generated {
            use super::super::*;
            use plantc_tests::$generated::$module as g;

            type F = $float;

            fn step(controller: &mut g::Controller, sample: &Sample) -> g::ControlOutput {
                let measurement = g::Measurement {
                    motor_position: sample.positions[0] as F,
                    motor_velocity: sample.velocities[0] as F,
                    current: sample.currents[0] as F,
                };
                let reference = sample.positions[0] + sample.offset;
                controller.step(&measurement, reference as F)
            }

            /// The current limit, the documented bounds and the valid samples.
            fn setup() -> (Vec<f64>, [f64; 3], Vec<Sample>) {
                let model = model($file);
                // The limit as the generated code of this precision holds it.
                let limit = f64::from(chain(&model).actuator.current_limit as F);
                let samples = valid_samples(1, &[limit], model.sample_time, 12);
                (vec![limit], bounds(model.sample_time, limit), samples)
            }

            fn with_harness(test: impl FnOnce(&Harness<g::Controller, g::ControlOutput>, O, [f64; 3], &[Sample])) {
                let (limits, bounds, samples) = setup();
                let harness = Harness {
                    new: &g::Controller::new,
                    step: &step,
                    with_fault: &|output, fault| g::ControlOutput { fault, ..output },
                    fault: &|output| output.fault,
                    currents: &|output| vec![f64::from(output.current_ref)],
                    limits: &limits,
                };
                let rest = harness.rest(&samples[0].with(0, 0, f64::NAN));
                assert!(rest.positions.iter().all(|&position| position == 0.0));
                test(&harness, rest, bounds, &samples);
            }

            type O = g::ControlOutput;

            #[test]
            fn bounds_are_the_documented_ones_and_inclusive() {
                with_harness(|harness, _, bounds, samples| {
                    let as_bound = |value: f64| if (value as F).is_finite() { value as F } else { F::MAX };
                    let [position, velocity, current] = bounds;
                    assert_eq!(g::MOTOR_POSITION_BOUND, as_bound(position));
                    assert_eq!(g::MOTOR_VELOCITY_BOUND, as_bound(velocity));
                    assert_eq!(g::MEASURED_CURRENT_BOUND, as_bound(current));
                    for (slot, bound) in bounds.into_iter().enumerate().filter(|(_, bound)| bound.is_finite()) {
                        let output = step(&mut g::Controller::new(), &samples[0].with(slot, 0, 0.999 * bound));
                        assert!(!output.fault, "slot {slot} at 0.999 of its bound {bound}");
                        harness.assert_safe(&output, "just inside a bound");
                    }
                });
            }

            #[test]
            fn a_faulty_measurement_holds_the_state_and_the_last_command() {
                with_harness(|harness, rest, bounds, samples| {
                    for (slot, bound) in bounds.into_iter().enumerate() {
                        for value in faulty_values(bound, f64::from(F::MAX)) {
                            for pattern in FAULT_PATTERNS {
                                harness.check(samples, pattern, &|sample| sample.with(slot, 0, value), rest,
                                    &format!("{} slot {slot} = {value:e}, faults at {pattern:?}", $file));
                            }
                        }
                    }
                });
            }

            #[test]
            fn a_reference_that_breaks_the_arithmetic_is_a_fault() {
                with_harness(|harness, rest, _, samples| {
                    check_references(harness, rest, samples, f64::from(F::MAX), $file);
                });
            }
        }
    };
}

/// Valid measurements with a reference from which the command is NaN or infinite: the step
/// computes a non-finite value and must not keep it. The largest finite reference (the
/// offset `largest`) either saturates or is a fault, never an unsafe command.
fn check_references<C, O>(
    harness: &Harness<C, O>,
    rest: O,
    samples: &[Sample],
    largest: f64,
    file: &str,
) where
    C: PartialEq + std::fmt::Debug,
    O: PartialEq + Copy + std::fmt::Debug,
{
    for reference in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for pattern in FAULT_PATTERNS {
            let corrupt = |sample: &Sample| Sample {
                offset: reference,
                ..sample.clone()
            };
            let context = format!("{file} reference offset {reference:e}, faults at {pattern:?}");
            harness.check(samples, pattern, &corrupt, rest, &context);
        }
    }
    let mut controller = (harness.new)();
    for sample in samples {
        let sample = Sample {
            offset: largest,
            ..sample.clone()
        };
        let output = (harness.step)(&mut controller, &sample);
        harness.assert_safe(&output, &format!("{file} largest reference"));
    }
}

macro_rules! chain_faults {
    ($module:ident, $file:literal, [$($block:ident),*]) => {
        chain_faults!(@scan $module, $file, $($block)*);
    };
    (@scan $module:ident, $file:literal, controller $($rest:ident)*) => {
        mod $module {
            chain_controller_faults!(generated, f64, $file, $module);
            chain_controller_faults!(generated_f32, f32, $file, $module);
        }
    };
    (@scan $module:ident, $file:literal, $other:ident $($rest:ident)*) => {
        chain_faults!(@scan $module, $file, $($rest)*);
    };
    (@scan $module:ident, $file:literal,) => {};
}

mod chain_models {
    use super::*;
    plantc_tests::for_each_chain_model!(chain_faults);
}

macro_rules! arm_controller_faults {
    ($generated:ident, $float:ty, $file:literal, $module:ident, [$($controller:ident),*]) => {
        mod $generated {
            use super::super::*;
            use plantc_tests::$generated::$module as g;

            type F = $float;

            fn joints(sample: &Sample) -> ([F; g::DOF], [F; g::DOF], [F; g::DOF]) {
                let take = |values: &[f64]| -> [F; g::DOF] {
                    ::core::array::from_fn(|joint| values[joint] as F)
                };
                (take(&sample.positions), take(&sample.velocities), take(&sample.currents))
            }

            /// Each motor's current limit, the control period and the valid samples.
            fn setup() -> (Vec<f64>, f64, Vec<Sample>) {
                arm_setup($file, |limit| f64::from(limit as F))
            }

            /// Every (slot, joint, faulty value) of the arm.
            fn faulty_slots(limits: &[f64], sample_time: f64) -> Vec<(usize, usize, f64)> {
                let mut slots = Vec::new();
                for (joint, &limit) in limits.iter().enumerate() {
                    for (slot, bound) in bounds(sample_time, limit).into_iter().enumerate() {
                        for value in faulty_values(bound, f64::from(F::MAX)) {
                            slots.push((slot, joint, value));
                        }
                    }
                }
                slots
            }

            #[test]
            fn bounds_are_the_documented_ones_and_inclusive() {
                let (limits, sample_time, samples) = setup();
                let as_bound = |value: f64| if (value as F).is_finite() { value as F } else { F::MAX };
                let [position, velocity, _] = bounds(sample_time, 1.0);
                assert_eq!(g::POSITION_BOUND, as_bound(position));
                assert_eq!(g::VELOCITY_BOUND, as_bound(velocity));
                for (joint, &limit) in limits.iter().enumerate() {
                    assert_eq!(g::MEASURED_CURRENT_BOUNDS[joint], as_bound(2.0 * limit));
                    for (slot, bound) in bounds(sample_time, limit).into_iter().enumerate() {
                        if bound.is_finite() {
                            let inside = samples[0].with(slot, joint, 0.999 * bound);
                            $(
                                let output = $controller::step(&mut $controller::Controller::new(), &inside);
                                assert!(!output.fault, "{} joint {joint} slot {slot} at 0.999 of {bound}", stringify!($controller));
                                for (current, limit) in output.current_reference.iter().zip(&limits) {
                                    assert!(current.is_finite() && f64::from(current.abs()) <= *limit);
                                }
                            )*
                        }
                    }
                }
            }

            $(arm_controller_faults!(@$controller, $file);)*
        }
    };
    (@$controller:ident, $file:literal) => {
        mod $controller {
            use super::*;

            arm_controller_faults!(@types $controller);

            fn with_harness(test: impl FnOnce(&Harness<Controller, Output>, Output, &[f64], f64, &[Sample])) {
                let (limits, sample_time, samples) = setup();
                let harness = Harness {
                    new: &Controller::new,
                    step: &step,
                    with_fault: &|output, fault| Output { fault, ..output },
                    fault: &|output| output.fault,
                    currents: &|output| output.current_reference.iter().map(|&current| f64::from(current)).collect(),
                    limits: &limits,
                };
                let first = Sample { positions: vec![f64::NAN; g::DOF], ..samples[0].clone() };
                let rest = harness.rest(&first);
                test(&harness, rest, &limits, sample_time, &samples);
            }

            #[test]
            fn a_faulty_measurement_holds_the_state_and_the_last_command() {
                with_harness(|harness, rest, limits, sample_time, samples| {
                    for (slot, joint, value) in faulty_slots(limits, sample_time) {
                        for pattern in FAULT_PATTERNS {
                            harness.check(samples, pattern, &|sample| sample.with(slot, joint, value), rest,
                                &format!("{} {} joint {joint} slot {slot} = {value:e}, faults at {pattern:?}",
                                    $file, stringify!($controller)));
                        }
                    }
                });
            }

            #[test]
            fn a_reference_that_breaks_the_arithmetic_is_a_fault() {
                with_harness(|harness, rest, _, _, samples| {
                    check_references(harness, rest, samples, f64::from(F::MAX), $file);
                });
            }
        }
    };
    (@types acceleration) => {
        pub type Controller = g::AccelerationController;
        pub type Output = g::JointControlOutput;

        /// Holds the measured position plus the sample's offset.
        pub fn step(controller: &mut Controller, sample: &Sample) -> Output {
            let (positions, velocities, currents) = joints(sample);
            let offset = sample.offset as F;
            let reference = g::JointReference {
                position: positions.map(|position| position + offset),
                velocity: [0.0; g::DOF],
                acceleration: [0.0; g::DOF],
            };
            controller.step(&g::JointMeasurement { positions, velocities, currents }, &reference)
        }
    };
    (@types force) => {
        pub type Controller = g::Controller;
        pub type Output = g::ControlOutput;

        /// Holds the tool where it is plus the sample's offset along every axis, with a force
        /// command of the offset times 100 N.
        pub fn step(controller: &mut Controller, sample: &Sample) -> Output {
            let (positions, velocities, currents) = joints(sample);
            let (tool_position, rotation) = g::tool_pose(&positions);
            let offset = sample.offset as F;
            let reference = g::Reference {
                position: tool_position.map(|coordinate| coordinate + offset),
                rotation,
                force: [100.0 * offset; 6],
            };
            controller.step(&g::Measurement { positions, velocities, currents }, &reference)
        }
    };
}

macro_rules! arm_faults {
    ($module:ident, $file:literal, [$($controller:ident),*]) => {
        mod $module {
            arm_controller_faults!(generated, f64, $file, $module, [$($controller),*]);
            arm_controller_faults!(generated_f32, f32, $file, $module, [$($controller),*]);
        }
    };
}

mod manipulator_models {
    use super::*;
    plantc_tests::for_each_manipulator_controller_model!(arm_faults);
}

/// The example of the report that led to the fault handling: a finite velocity of 1e300 on the
/// three-DOF arm used to give NaN currents.
#[test]
fn a_velocity_of_1e300_on_the_three_dof_arm_is_a_fault_not_a_nan() {
    use plantc_tests::generated::three_dof_direct_drive as g;
    let mut controller = g::Controller::new();
    let measurement = g::Measurement {
        positions: [0.1, 0.4, -0.3],
        velocities: [0.0, 1e300, 0.0],
        currents: [0.0; 3],
    };
    let (position, rotation) = g::tool_pose(&measurement.positions);
    let reference = g::Reference {
        position,
        rotation,
        force: [0.0; 6],
    };
    let output = controller.step(&measurement, &reference);
    assert!(output.fault);
    assert!(
        output
            .current_reference
            .iter()
            .all(|&current| current == 0.0)
    );
    assert_eq!(controller, g::Controller::new());
}

/// The faulty values of an observer input whose bound is `bound`: those of [`faulty_values`],
/// except that an unbounded input (a current without a limit, an estimated reaction torque)
/// is tested with non-finite values only, since any finite value of it is valid.
fn observer_faulty_values(bound: f64, largest: f64) -> Vec<f64> {
    faulty_values(bound, largest)
        .into_iter()
        .filter(|value| bound.is_finite() || !value.is_finite())
        .collect()
}

/// Runs two fresh observers over `samples`, feeding one the result of `corrupt` at the
/// samples of `pattern` and the other only the valid samples: at a faulty sample the state
/// must not move and the estimate must be the last valid one (`rest` before the first); at a
/// valid sample the two must agree bit for bit.
fn check_observer<B, E>(
    new: &dyn Fn() -> B,
    step: &dyn Fn(&mut B, &Sample) -> E,
    rest: E,
    samples: &[Sample],
    pattern: &[usize],
    corrupt: &dyn Fn(&Sample) -> Sample,
    context: &str,
) where
    B: PartialEq + Copy + std::fmt::Debug,
    E: PartialEq + Copy + std::fmt::Debug,
{
    let (mut faulty, mut clean) = (new(), new());
    let mut last_valid = rest;
    for (index, sample) in samples.iter().enumerate() {
        let context = format!("{context}, sample {index}");
        if pattern.contains(&index) {
            let before = faulty;
            let estimate = step(&mut faulty, &corrupt(sample));
            assert_eq!(faulty, before, "{context}: the state moved on a fault");
            assert_eq!(
                estimate, last_valid,
                "{context}: not the last valid estimate"
            );
        } else {
            let estimate = step(&mut faulty, sample);
            assert_eq!(
                estimate,
                step(&mut clean, sample),
                "{context}: differs from the observer that never saw the fault"
            );
            last_valid = estimate;
        }
    }
}

/// Every (slot, faulty value) of one input slot list: `slots` pairs a sample slot (0 position,
/// 1 velocity, 2 current) with the bound of the input fed from it.
fn observer_faults(slots: &[(usize, f64)], largest: f64) -> Vec<(usize, f64)> {
    slots
        .iter()
        .flat_map(|&(slot, bound)| {
            observer_faulty_values(bound, largest)
                .into_iter()
                .map(move |value| (slot, value))
        })
        .collect()
}

macro_rules! chain_observer_faults {
    ($module:ident, $file:literal, [$($block:ident),*]) => {
        mod $module {
            mod generated {
                chain_observer_faults!(@precision generated, f64, $file, $module, [$($block),*]);
            }
            mod generated_f32 {
                chain_observer_faults!(@precision generated_f32, f32, $file, $module, [$($block),*]);
            }
        }
    };
    (@precision $generated:ident, $float:ty, $file:literal, $module:ident, [$($block:ident),*]) => {
        use super::super::super::*;
        use plantc_tests::$generated::$module as g;

        type F = $float;

        /// The documented bounds (the current limit as this precision holds it) and the valid
        /// samples.
        fn setup() -> ([f64; 3], Vec<Sample>) {
            let model = model($file);
            let limit = f64::from(chain(&model).actuator.current_limit as F);
            let samples = valid_samples(1, &[limit], model.sample_time, 12);
            (bounds(model.sample_time, limit), samples)
        }

        /// The estimated reaction torque fed to the position observers: a tenth of the
        /// sample's current, in N·m (non-finite when the current is).
        fn reaction_torque(sample: &Sample) -> F {
            (0.1 * sample.currents[0]) as F
        }

        /// Runs `step` through every fault of `slots` (slot 2 feeding an unbounded reaction
        /// torque where `bounded_current` is false) at every pattern.
        fn run<B, E>(new: &dyn Fn() -> B, step: &dyn Fn(&mut B, &Sample) -> E, rest: E, slots: &[usize], bounded_current: bool, what: &str)
        where
            B: PartialEq + Copy + std::fmt::Debug,
            E: PartialEq + Copy + std::fmt::Debug,
        {
            let (bounds, samples) = setup();
            let slot_bounds: Vec<(usize, f64)> = slots
                .iter()
                .map(|&slot| (slot, if slot == 2 && !bounded_current { f64::INFINITY } else { bounds[slot] }))
                .collect();
            for (slot, value) in observer_faults(&slot_bounds, f64::from(F::MAX)) {
                for pattern in FAULT_PATTERNS {
                    check_observer(new, step, rest, &samples, pattern, &|sample| sample.with(slot, 0, value),
                        &format!("{} {what} slot {slot} = {value:e}, faults at {pattern:?}", $file));
                }
            }
        }

        $(chain_observer_faults!(@block $block);)*
    };
    (@block controller) => {};
    (@block disturbance) => {
        #[test]
        fn disturbance_observer_holds_on_a_faulty_sample() {
            run(&g::DisturbanceObserver::new,
                &|observer: &mut g::DisturbanceObserver, sample: &Sample| observer.step(sample.currents[0] as F, sample.velocities[0] as F),
                0.0, &[1, 2], true, "DisturbanceObserver");
        }
    };
    (@block reaction_torque) => {
        #[test]
        fn reaction_torque_observer_holds_on_a_faulty_sample() {
            run(&g::ReactionTorqueObserver::new,
                &|observer: &mut g::ReactionTorqueObserver, sample: &Sample| observer.step(sample.currents[0] as F, sample.velocities[0] as F),
                0.0, &[1, 2], true, "ReactionTorqueObserver");
        }

        #[test]
        fn rigid_motion_estimator_holds_on_a_faulty_sample() {
            run(&g::RigidMotionEstimator::new,
                &|estimator: &mut g::RigidMotionEstimator, sample: &Sample| estimator.step(reaction_torque(sample)),
                g::RigidMotion { position: 0.0, velocity: 0.0 }, &[2], false, "RigidMotionEstimator");
        }
    };
    (@block position) => {
        #[test]
        fn position_observer_holds_on_a_faulty_sample() {
            run(&g::PositionObserver::new,
                &|observer: &mut g::PositionObserver, sample: &Sample| observer.step(sample.positions[0] as F, sample.velocities[0] as F, reaction_torque(sample)),
                [0.0; g::N_MASSES], &[0, 1, 2], false, "PositionObserver");
        }
    };
    (@block model) => {
        #[test]
        fn model_observer_holds_on_a_faulty_sample() {
            run(&g::ModelObserver::new,
                &|observer: &mut g::ModelObserver, sample: &Sample| observer.step(sample.positions[0] as F, sample.velocities[0] as F, reaction_torque(sample)),
                [0.0; g::N_MASSES], &[0, 1, 2], false, "ModelObserver");
        }
    };
}

mod chain_observer_models {
    plantc_tests::for_each_chain_model!(chain_observer_faults);
}

macro_rules! arm_observer_faults {
    ($module:ident, $file:literal) => {
        mod $module {
            mod generated {
                arm_observer_faults!(@precision generated, f64, $file, $module);
            }
            mod generated_f32 {
                arm_observer_faults!(@precision generated_f32, f32, $file, $module);
            }
        }
    };
    (@precision $generated:ident, $float:ty, $file:literal, $module:ident) => {
        use super::super::super::*;
        use plantc_tests::$generated::$module as g;

        type F = $float;

        fn joints(values: &[f64]) -> [F; g::DOF] {
            ::core::array::from_fn(|joint| values[joint] as F)
        }

        /// Runs `step` through every fault of the slots `slots` of every joint at every
        /// pattern.
        fn run<B, E>(new: &dyn Fn() -> B, step: &dyn Fn(&mut B, &Sample) -> E, rest: E, slots: &[usize], what: &str)
        where
            B: PartialEq + Copy + std::fmt::Debug,
            E: PartialEq + Copy + std::fmt::Debug,
        {
            let (limits, sample_time, samples) = arm_setup($file, |limit| f64::from(limit as F));
            for (joint, &limit) in limits.iter().enumerate() {
                let bounds = bounds(sample_time, limit);
                let slot_bounds: Vec<(usize, f64)> = slots.iter().map(|&slot| (slot, bounds[slot])).collect();
                for (slot, value) in observer_faults(&slot_bounds, f64::from(F::MAX)) {
                    for pattern in FAULT_PATTERNS {
                        check_observer(new, step, rest, &samples, pattern, &|sample| sample.with(slot, joint, value),
                            &format!("{} {what} joint {joint} slot {slot} = {value:e}, faults at {pattern:?}", $file));
                    }
                }
            }
        }

        #[test]
        fn disturbance_observer_holds_on_a_faulty_sample() {
            run(&g::DisturbanceObserver::new,
                &|observer: &mut g::DisturbanceObserver, sample: &Sample| observer.step(&joints(&sample.currents), &joints(&sample.velocities)),
                [0.0; g::DOF], &[1, 2], "DisturbanceObserver");
        }

        #[test]
        fn torque_estimator_holds_on_a_faulty_sample() {
            run(&g::TorqueEstimator::new,
                &|estimator: &mut g::TorqueEstimator, sample: &Sample| {
                    estimator.step(&joints(&sample.positions), &joints(&sample.velocities), &joints(&sample.currents))
                },
                g::TorqueEstimate { external_torque: [0.0; g::DOF], acceleration: [0.0; g::DOF] },
                &[0, 1, 2], "TorqueEstimator");
        }
    };
}

mod arm_observer_models {
    plantc_tests::for_each_manipulator_model!(arm_observer_faults);
}
