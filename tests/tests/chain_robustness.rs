//! The loop over an uncertainty box against the runtime: the nominal controller simulated
//! against the plant of a vertex of the box grows or decays as the analysis over the box says.
//!
//! The analysis (`plantc_codegen::chain::analysis::over_box`) recomposes the nominal design's
//! discrete blocks around each plant of the box. The runtime knows nothing of it: it integrates
//! the vertex's chain ODE (RK4), samples it with its sensors and steps its own reference
//! controller, built from the nominal model, exactly as `plantc simulate MODEL --truth
//! VERTEX.plant` would. Both are made linear as the analysis assumes (`linear_loop`).

use plantc_codegen::chain::design::design;
use plantc_codegen::loops::robust::{PointKind, RobustReport, WorstCase};
use plantc_dsl::ir::{Chain, Model};

use crate::linear_loop::{analysis, chain_of, linearised, pulse_response_growth};

/// The three-inertia chain and its sensorless PID (written out, so that the test does not move
/// with the shipped model's tuning), its coupling stiffness known to ± 20 %.
const MODEL: &str = r#"chain "three-inertia" {
    sample_time = 1 ms;
    actuator motor {
        inertia = 209 g*cm^2;
        torque_constant = 40.6 mN*m/A;
        viscous = 2e-6 N*m*s/rad;
        current_limit = 3 A;
    }
    mass m1 { inertia = 5152.99 g*cm^2; }
    mass m2 { inertia = 5152.99 g*cm^2; }
    mass m3 { inertia = 6192.707 g*cm^2; }
    coupling uniform { stiffness = 1.458 N*m/rad ± 20 %; damping = 75.6 uN*m*s/rad; }
    observer disturbance { bandwidth = 100 rad/s; }
    observer reaction_torque { bandwidth = 100 rad/s; }
    observer position { derivative_bandwidth = 150 rad/s; }
    observer model { method = kalman; process_noise = 1 mN*m; measurement_noise = 0.2 mN*m; }
    controller pid {
        target = m3;
        estimator = model;
        kp = 0.05 A/rad;
        kd = 0.05 A*s/rad;
        derivative_bandwidth = 200 rad/s;
    }
}"#;

/// The model's analysis over its box.
fn robustness(model: &Model) -> RobustReport {
    let chain = chain_of(model);
    design(model, chain, &plantc_dsl::SourceMap::default())
        .expect("designs")
        .robustness
        .expect("a box")
}

/// The chain with the parameter values of `point`: the true plant at that point of the box.
fn plant_at(model: &Model, worst: &WorstCase) -> Chain {
    let mut truth = chain_of(model).clone();
    for (range, value) in model.uncertainties.iter().zip(&worst.point.values) {
        range.parameter.set(&mut truth, *value);
    }
    truth
}

/// Agreement required between the runtime's growth rate and the analysed one, relative: the
/// RMS over a 2 s window also carries the slower-decaying modes beside the growing one.
/// Measured: the runtime's response grows at 0.9091 1/s oscillating at 43.256 rad/s against
/// the analysed 0.9116 1/s at 43.257 rad/s (2.7e-3 and 2e-5 apart); the stiffer vertex decays
/// at 0.289 1/s.
const GROWTH_TOLERANCE: f64 = 1e-2;

#[test]
fn the_runtime_grows_at_the_worst_vertex_as_the_analysis_over_the_box_predicts() {
    let model = linearised(MODEL);
    // The controller is right for the nominal plant, wrong for part of the box.
    assert!(analysis(&model).report(false).expect("analyses").stable);
    let robust = robustness(&model);
    assert!(!robust.stable_everywhere);
    let worst = robust
        .largest_spectral_radius
        .as_ref()
        .expect("a worst case");
    assert_eq!(
        (worst.point.kind, worst.point.index),
        (PointKind::Vertex, 0)
    );
    let pole = robust.unstable_pole.expect("an unstable pole");
    let truth = plant_at(&model, worst);
    assert!((truth.couplings[2].stiffness - 0.8 * 1.458).abs() < 1e-12);

    let (growth, frequency) = pulse_response_growth(&model, &truth, 1.0, 10.0, 2.0);
    eprintln!(
        "vertex 0: the runtime's response grows at {growth:.4} 1/s oscillating at {frequency:.3} rad/s; \
         analysed {:.4} 1/s at {:.3} rad/s",
        -pole.decay_rate, pole.damped_frequency_rad_s
    );
    assert!(
        (growth / -pole.decay_rate - 1.0).abs() < GROWTH_TOLERANCE,
        "grows at {growth} 1/s, analysed {} 1/s",
        -pole.decay_rate
    );
    assert!(
        (frequency / pole.damped_frequency_rad_s - 1.0).abs() < 1e-3,
        "oscillates at {frequency} rad/s, analysed {} rad/s",
        pole.damped_frequency_rad_s
    );

    // The other vertex, the stiffer chain, is stable: the same controller's response decays.
    let mut stiffer = chain_of(&model).clone();
    for range in &model.uncertainties {
        range.parameter.set(&mut stiffer, range.upper);
    }
    let (decay, _) = pulse_response_growth(&model, &stiffer, 1.0, 10.0, 2.0);
    eprintln!("vertex 1: the runtime's response changes at {decay:.4} 1/s");
    assert!(
        decay < 0.0,
        "the stiffer plant's response grows at {decay} 1/s"
    );
}
