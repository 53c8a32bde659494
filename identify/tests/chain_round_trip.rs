//! Round trip on the chain: simulate the identification experiments against a truth model
//! (`models/truth/three-inertia.plant`: `models/three-inertia.plant` with the stiffness ×1.25,
//! the damping ×1.6 and the rotor inertia ×1.1) with realistic sensors, identify with the
//! nominal model, and compare with the truth's numbers.

use crate::common::{identify, load, log_of, simulate};
use plantc_dsl::ir::Plant;
use plantc_identify::{Estimate, Experiment, Identification};

/// Simulates `scenario_name` (default duration, seed 0, realistic sensors) on the truth's
/// plant and identifies `experiment` from its trace with the nominal model.
fn round_trip(scenario_name: &str, experiment: Experiment) -> Identification {
    let nominal = load("models/three-inertia.plant");
    let truth = load("models/truth/three-inertia.plant");
    let outcome = simulate(&nominal.model, &truth.model, scenario_name);
    identify(&nominal, experiment, &[log_of(scenario_name, &outcome)])
}

fn estimate<'a>(identification: &'a Identification, path: &str) -> &'a Estimate {
    identification
        .findings
        .estimates
        .iter()
        .find(|estimate| estimate.paths[0] == path)
        .unwrap_or_else(|| panic!("no estimate of {path}"))
}

fn truth_chain() -> plantc_dsl::ir::Chain {
    match load("models/truth/three-inertia.plant").model.plant {
        Plant::Chain(chain) => chain,
        Plant::Manipulator(_) => panic!("a chain"),
    }
}

/// Relative error of `estimate` against `truth`, and the error in standard errors.
fn errors(estimate: &Estimate, truth: f64) -> (f64, f64) {
    let error = estimate.value - truth;
    (error / truth, error.abs() / estimate.standard_error)
}

#[test]
fn excitation_recovers_stiffness_and_damping_within_their_standard_errors() {
    // Measured (120 s default experiment, seed 0): stiffness +0.0035 % (1.1 standard errors),
    // damping +0.37 % (1.0 standard error).
    let identification = round_trip("excitation", Experiment::Excitation);
    let truth = truth_chain();
    let stiffness = estimate(&identification, "coupling.motor-m1.stiffness");
    let damping = estimate(&identification, "coupling.motor-m1.damping");
    let (k_error, k_sigmas) = errors(stiffness, truth.couplings[0].stiffness);
    let (b_error, b_sigmas) = errors(damping, truth.couplings[0].damping);
    assert!(k_error.abs() < 0.01, "stiffness {:+.3} %", 100.0 * k_error);
    assert!(b_error.abs() < 0.10, "damping {:+.3} %", 100.0 * b_error);
    // The standard errors cover the actual errors (3 sigma).
    assert!(
        k_sigmas < 3.0,
        "stiffness off by {k_sigmas:.1} standard errors"
    );
    assert!(
        b_sigmas < 3.0,
        "damping off by {b_sigmas:.1} standard errors"
    );
    assert!(stiffness.applied && damping.applied);
    // identified.plant is the model with the values replaced: it compiles and carries them.
    let compiled = plantc_dsl::compile(&identification.identified_plant);
    let Some(Plant::Chain(identified)) = compiled.model.map(|model| model.plant) else {
        panic!("identified.plant compiles to a chain");
    };
    for coupling in &identified.couplings {
        assert!((coupling.stiffness / stiffness.value - 1.0).abs() < 1e-4);
        assert!((coupling.damping / damping.value - 1.0).abs() < 1e-3);
    }
}

#[test]
fn corrected_rigid_motion_finds_the_stiffness_and_the_papers_method_is_biased_by_gamma() {
    // Measured (10 s default manoeuvre, seed 0): corrected −2.45 %; the paper's least squares
    // on the offline estimates −39.6 % (k/γ predicts −38.0 %); on its own online estimates
    // −100 % (the rigid motion it estimates drifts).
    let identification = round_trip("rigid-motion", Experiment::RigidMotion);
    let truth = truth_chain().couplings[0].stiffness;
    let stiffness = estimate(&identification, "coupling.motor-m1.stiffness");
    let (error, _) = errors(stiffness, truth);
    assert!(
        error.abs() < 0.05,
        "corrected stiffness {:+.2} %",
        100.0 * error
    );
    let details = &identification.findings.details;
    let figure = |path: &[&str]| {
        path.iter()
            .fold(details, |value, key| &value[key])
            .as_f64()
            .expect("a number in the details")
    };
    let gamma = figure(&["inertia_ratio_gamma"]);
    let paper = figure(&["offline", "stiffness_paper_n_m_per_rad"]) / truth - 1.0;
    assert!(
        (paper - (1.0 / gamma - 1.0)).abs() < 0.05,
        "paper's method {:+.1} %, k/γ predicts {:+.1} %",
        100.0 * paper,
        100.0 * (1.0 / gamma - 1.0)
    );
    let online = figure(&["online", "stiffness_paper_n_m_per_rad"]) / truth - 1.0;
    assert!(
        online < -0.5,
        "the online estimate is far off: {:+.1} %",
        100.0 * online
    );
}

#[test]
fn free_run_recovers_the_rotor_inertia_and_friction() {
    // Measured (20 s default run, seed 0): inertia +0.02 %, Coulomb +0.05 %, viscous −1.5 %.
    let identification = round_trip("free-run", Experiment::FreeRun);
    let truth = truth_chain().actuator;
    let (inertia, _) = errors(estimate(&identification, "motor.inertia"), truth.inertia);
    let (coulomb, _) = errors(
        estimate(&identification, "motor.coulomb"),
        truth.friction.coulomb,
    );
    assert!(inertia.abs() < 0.02, "inertia {:+.2} %", 100.0 * inertia);
    assert!(coulomb.abs() < 0.10, "Coulomb {:+.2} %", 100.0 * coulomb);
    // The torque constant is held and the report says why.
    assert!(
        identification
            .findings
            .estimates
            .iter()
            .all(|estimate| estimate.paths[0] != "motor.torque_constant")
    );
    assert!(identification.table.contains("torque_constant held"));
}
