//! Khalil, Kunt & Šabanović (2010), Figs 14–16: sensorless PID of each mass of the
//! three-inertia chain, here with the gains derived from a specification
//! (`bandwidth = 5 rad/s; damping = 0.7;`, docs/THEORY.md §6.5) instead of written ones.
//!
//! The model is `models/three-inertia.plant` with its PID's gains replaced by the
//! specification, compiled by the front end (which derives the gains); the runtime simulates
//! it with noise-free sensors, the Coulomb friction and the current limit included.

use plantc_dsl::ir;
use plantc_runtime::scenario::{self, Outcome, RunOptions};

const SHIPPED: &str = include_str!("../../models/three-inertia.plant");

/// The shipped model with `bandwidth = 5 rad/s; damping = 0.7;` in place of its gains.
fn specified_model() -> ir::Model {
    let start = SHIPPED.find("        kp = ").expect("written gains");
    let end = start
        + SHIPPED[start..]
            .find("derivative_bandwidth = 20 rad/s;")
            .expect("the derivative filter")
        + "derivative_bandwidth = 20 rad/s;".len();
    let source = format!(
        "{}        bandwidth = 5 rad/s;\n        damping = 0.7;{}",
        &SHIPPED[..start],
        &SHIPPED[end..]
    );
    let compiled = plantc_dsl::compile(&source);
    let rendered = plantc_dsl::diag::render(&compiled.diagnostics, "m.plant", &source, false);
    assert!(compiled.diagnostics.is_empty(), "{rendered}");
    compiled.model.expect("compiles")
}

fn run(model: &ir::Model, mass: &str) -> Outcome {
    let options = RunOptions {
        duration: Some(3.0),
        realistic_sensors: false,
        seed: 0,
        progress: None,
    };
    scenario::run(model, &format!("pid-{mass}"), &options).expect("runs")
}

#[test]
fn every_mass_settles_within_one_and_a_half_seconds_with_little_overshoot() {
    let model = specified_model();
    let ir::Plant::Chain(chain) = &model.plant else {
        panic!("a chain")
    };
    let pid = chain.pid.as_ref().expect("a PID");
    println!(
        "derived gains: kp = {:.6} A/rad, ki = {} A/(rad*s), kd = {:.6} A*s/rad, derivative filter {} rad/s",
        pid.kp, pid.ki, pid.kd, pid.derivative_bandwidth
    );
    let masses = ["m1", "m2", "m3"];
    let responses: Vec<Vec<f64>> = masses
        .iter()
        .map(|mass| {
            let outcome = run(&model, mass);
            let figure = |key: &str| outcome.summary.get(key).copied();
            let (settling, overshoot) =
                (figure("settling_time_2pct_s"), figure("overshoot_percent"));
            println!("pid-{mass}: settling {settling:?} s, overshoot {overshoot:?} %");
            // The specification's target, paper Figs 14–16: 2 % settling within 1.5 s (from
            // the reference step), overshoot at most 5 %.
            assert!(
                settling.is_some_and(|seconds| seconds <= 1.5),
                "pid-{mass}: settling {settling:?} s"
            );
            assert!(
                overshoot.is_some_and(|percent| percent <= 5.0),
                "pid-{mass}: overshoot {overshoot:?} %"
            );
            outcome
                .trace
                .column(&format!("theta_{mass}_true"))
                .expect("the target's column")
        })
        .collect();
    // Measured: settling 0.718, 0.751 and 0.758 s, overshoot 0.33, 0.36 and 0.33 %.
    // The responses differ per mass (each run controls its own target through the chain's
    // compliance). Largest difference between the targets' angles, measured 2.69e-2 (m1 vs
    // m2), 4.86e-2 (m1 vs m3) and 2.76e-2 rad (m2 vs m3) of the 1 rad step; the bounds are
    // half of those, far above a run's rounding.
    for (a, b, at_least) in [(0, 1, 1.3e-2), (0, 2, 2.4e-2), (1, 2, 1.4e-2)] {
        let difference = responses[a]
            .iter()
            .zip(&responses[b])
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        println!(
            "pid-{} vs pid-{}: largest difference {difference:.3e} rad",
            masses[a], masses[b]
        );
        assert!(
            difference > at_least,
            "pid-{} and pid-{} respond alike: {difference:e} rad",
            masses[a],
            masses[b]
        );
    }
}
