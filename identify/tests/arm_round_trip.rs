//! Round trip on the arm: the velocity sweeps of every joint simulated against
//! `models/truth/three-dof-direct-drive.plant` (the forearm's mass ×1.1, every friction table
//! ×1.3) with realistic sensors, identified with the nominal model.

use std::path::Path;

use plantc_dsl::ir::{Model, Plant};
use plantc_identify::{Experiment, LogInput, Options, Request};
use plantc_runtime::scenario::{self, RunOptions};

fn load(relative: &str) -> (String, plantc_dsl::Compiled) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative);
    let source = std::fs::read_to_string(&path).expect("model file");
    let compiled = plantc_dsl::compile(&source);
    (source, compiled)
}

fn model(compiled: &plantc_dsl::Compiled) -> &Model {
    compiled.model.as_ref().expect("the model compiles")
}

#[test]
fn sweeps_recover_gravity_within_1_percent_and_friction_within_3_percent() {
    // Measured (default sweeps, seed 0): gravity amplitude shoulder +0.009 %, elbow +0.014 %;
    // friction at every tabulated velocity ≥ 0.05 rad/s between −0.44 % and +0.22 % of the
    // truth's (−1.1 % at 0.01 rad/s).
    let (source, nominal) = load("models/three-dof-direct-drive.plant");
    let (_, truth) = load("models/truth/three-dof-direct-drive.plant");
    let options = RunOptions {
        duration: None,
        realistic_sensors: true,
        seed: 0,
        progress: None,
    };
    let mut logs = Vec::new();
    let mut true_gravity = Vec::new();
    for joint in 1..=3 {
        let name = format!("constant-velocity-sweep-j{joint}");
        let outcome = scenario::run_against(model(&nominal), model(&truth), &name, &options)
            .expect("the sweep runs");
        true_gravity.push(outcome.summary["gravity_amplitude_true_nm"]);
        logs.push(LogInput {
            name: format!("{name}.csv"),
            bytes: outcome.trace.to_csv().into_bytes(),
        });
    }
    let request = Request {
        model: model(&nominal),
        source_map: &nominal.source_map,
        source: &source,
        experiment: Experiment::ConstantVelocity,
        logs: &logs,
        options: &Options::default(),
        progress: None,
    };
    let identification = plantc_identify::identify(&request).expect("identifies");
    let Plant::Manipulator(true_arm) = &model(&truth).plant else {
        panic!("an arm");
    };
    for (joint, &gravity) in true_arm.joints.iter().zip(&true_gravity) {
        let found =
            identification.findings.details["joints"][joint.name.as_str()]["gravity_amplitude_nm"]
                .as_f64()
                .expect("a gravity amplitude per joint");
        if gravity > 1.0 {
            let error = found / gravity - 1.0;
            assert!(
                error.abs() < 0.01,
                "{}: gravity {:+.3} %",
                joint.name,
                100.0 * error
            );
        } else {
            // The base turns about the vertical: no gravity to find.
            assert!(found < 0.01, "{}: gravity {found} N*m", joint.name);
        }
        let table = joint.friction.table.as_ref().expect("a friction table");
        for (row, (&velocity, &torque)) in table.velocity.iter().zip(&table.torque).enumerate() {
            if velocity.abs() < 0.05 {
                continue;
            }
            let path = format!("joint.{}.friction.table.{row}.torque", joint.name);
            let estimate = identification
                .findings
                .estimates
                .iter()
                .find(|estimate| estimate.paths[0] == path)
                .unwrap_or_else(|| panic!("no estimate of {path}"));
            let error = estimate.value / torque - 1.0;
            assert!(error.abs() < 0.03, "{path}: {:+.2} %", 100.0 * error);
            assert!(estimate.applied, "{path}");
        }
    }
    let compiled = plantc_dsl::compile(&identification.identified_plant);
    assert!(compiled.model.is_some(), "identified.plant compiles");
}
