//! The single-precision build of every chain model against the double-precision build of the
//! same generated code, on the same seeded inputs.
//!
//! This is not a lockstep test: `f32` carries about 7 significant digits, and a filter whose
//! poles sit near 1 accumulates rounding, so each block gets a tolerance, relative to the
//! output's peak over the run, that is stated with its reason below. What the test proves is
//! that the `f32` code is the same algorithm (not, say, a transposed matrix) and that its
//! accuracy is what single precision allows.

use plantc_tests::compare;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const STEPS: usize = 4000;

/// Asserts that the single-precision outputs `single` agree with the double-precision ones to
/// `tolerance` of the peak `|double|` (failing on a non-finite value).
fn assert_tracks(what: &str, single: &[f32], double: &[f64], tolerance: f64) {
    let single: Vec<f64> = single.iter().map(|value| f64::from(*value)).collect();
    compare::assert_agrees_to_peak_fraction(what, &single, double, tolerance);
}

/// Smooth seeded inputs: `(current, motor_position, motor_velocity, reaction_torque)`.
fn inputs(seed: u64) -> Vec<(f64, f64, f64, f64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut velocity, mut position, mut torque) = (0.0_f64, 0.0_f64, 0.0_f64);
    (0..STEPS)
        .map(|_| {
            velocity = (velocity + rng.random_range(-0.5..0.5)).clamp(-20.0, 20.0);
            position += velocity * 1e-3;
            torque = (torque + rng.random_range(-0.002..0.002)).clamp(-0.1, 0.1);
            (rng.random_range(-1.0..1.0), position, velocity, torque)
        })
        .collect()
}

macro_rules! single_precision_test {
    (disturbance) => {
        #[test]
        fn disturbance_observer_in_single_precision() {
            // One state with pole a < 1: rounding accumulates over about 1/(1 − a) steps, and
            // the output is the state minus g·J_mo·ω, a difference of terms that can exceed
            // it. Measured for three-inertia (3 rad/s, a = 0.997: about 334 steps) 1.16e-5 of
            // the peak, for two-inertia (1000 rad/s) 1.2e-6; the bound keeps a factor of 2.6
            // over the larger.
            let (mut single, mut double) = (
                single::DisturbanceObserver::new(),
                double::DisturbanceObserver::new(),
            );
            let (mut ours, mut reference) = (Vec::new(), Vec::new());
            for (current, _, velocity, _) in inputs(1) {
                ours.push(single.step(current as f32, velocity as f32));
                reference.push(double.step(current, velocity));
            }
            assert_tracks("DisturbanceObserver f32", &ours, &reference, 3e-5);
        }
    };
    (reaction_torque) => {
        #[test]
        fn reaction_torque_observer_in_single_precision() {
            let (mut single, mut double) = (
                single::ReactionTorqueObserver::new(),
                double::ReactionTorqueObserver::new(),
            );
            let (mut ours, mut reference) = (Vec::new(), Vec::new());
            for (current, _, velocity, _) in inputs(2) {
                ours.push(single.step(current as f32, velocity as f32));
                reference.push(double.step(current, velocity));
            }
            assert_tracks("ReactionTorqueObserver f32", &ours, &reference, 1e-5);
        }
    };
    (position) => {
        #[test]
        fn position_observer_in_single_precision() {
            // The derivative filters hold absolute angles and differentiate them twice, so the
            // rounding of θ (≈ 1e-7 θ) is amplified by g_d²·J: measured 1.3e-5 of the peak for
            // the three-inertia chain (g_d = 150 rad/s) and 7.0e-8 for the two-inertia chain,
            // the least accurate block in f32. The bound keeps a factor of 7 over the larger.
            let (mut single, mut double) = (
                single::PositionObserver::new(),
                double::PositionObserver::new(),
            );
            let (mut ours, mut reference) = (Vec::new(), Vec::new());
            for (_, position, velocity, torque) in inputs(3) {
                ours.extend(single.step(position as f32, velocity as f32, torque as f32));
                reference.extend(double.step(position, velocity, torque));
            }
            assert_tracks("PositionObserver f32", &ours, &reference, 1e-4);
        }
    };
    (model) => {
        #[test]
        fn model_observer_in_single_precision() {
            // Six states with poles within 1.5 % of the unit circle: rounding accumulates over
            // about 1/(1 − 0.985) ≈ 70 steps, so up to about 100 ulps (1e-5) of the state;
            // measured 9e-7.
            let (mut single, mut double) =
                (single::ModelObserver::new(), double::ModelObserver::new());
            let (mut ours, mut reference) = (Vec::new(), Vec::new());
            for (_, position, velocity, torque) in inputs(4) {
                ours.extend(single.step(position as f32, velocity as f32, torque as f32));
                reference.extend(double.step(position, velocity, torque));
            }
            assert_tracks("ModelObserver f32", &ours, &reference, 1e-5);
        }
    };
    (controller) => {
        #[test]
        fn controller_in_single_precision() {
            let (mut single, mut double) = (single::Controller::new(), double::Controller::new());
            let (mut ours, mut reference) = (Vec::new(), Vec::new());
            for (current, position, velocity, _) in inputs(5) {
                let output = single.step(
                    &single::Measurement {
                        current: current as f32,
                        motor_position: position as f32,
                        motor_velocity: velocity as f32,
                    },
                    0.5,
                );
                ours.push(output.current_ref);
                let output = double.step(
                    &double::Measurement {
                        current,
                        motor_position: position,
                        motor_velocity: velocity,
                    },
                    0.5,
                );
                reference.push(output.current_ref);
            }
            // The command is a PID on the chosen position estimate, with the derivative of that
            // estimate and the disturbance compensation amplifying its rounding: measured
            // 1.1e-4 of the peak for three-inertia and 4.5e-6 for two-inertia (both use the
            // model observer); the bound keeps a factor of 9 over the larger.
            assert_tracks("Controller f32 current_ref", &ours, &reference, 1e-3);
        }
    };
}

macro_rules! single_precision_tests {
    ($module:ident, $file:literal, [$($block:ident),*]) => {
        mod $module {
            #[allow(unused_imports)]
            use super::*;
            #[allow(unused_imports)]
            use plantc_tests::generated::$module as double;
            #[allow(unused_imports)]
            use plantc_tests::generated_f32::$module as single;

            $(single_precision_test!($block);)*
        }
    };
}

plantc_tests::for_each_chain_model!(single_precision_tests);
