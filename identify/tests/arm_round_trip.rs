//! Round trip on the arm: the velocity sweeps of every joint simulated against
//! `models/truth/three-dof-direct-drive.plant` (the forearm's mass ×1.1, every friction table
//! ×1.3) with realistic sensors, identified with the nominal model.

mod common;

use common::{identify, load, log_of, simulate};
use plantc_dsl::ir::Plant;
use plantc_identify::Experiment;

#[test]
fn sweeps_recover_gravity_within_1_percent_and_friction_within_3_percent() {
    // Measured (default sweeps, seed 0): gravity amplitude shoulder +0.009 %, elbow +0.014 %;
    // friction at every tabulated velocity ≥ 0.05 rad/s between −0.44 % and +0.22 % of the
    // truth's (−1.1 % at 0.01 rad/s).
    let nominal = load("models/three-dof-direct-drive.plant");
    let truth = load("models/truth/three-dof-direct-drive.plant");
    let mut logs = Vec::new();
    let mut true_gravity = Vec::new();
    for joint in 1..=3 {
        let name = format!("constant-velocity-sweep-j{joint}");
        let outcome = simulate(&nominal.model, &truth.model, &name);
        true_gravity.push(outcome.summary["gravity_amplitude_true_nm"]);
        logs.push(log_of(&name, &outcome));
    }
    let identification = identify(&nominal, Experiment::ConstantVelocity, &logs);
    let Plant::Manipulator(true_arm) = &truth.model.plant else {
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
    // identified.plant compiles and its tables carry every applied estimate, signs included
    // (negative velocities have negative friction).
    let compiled = plantc_dsl::compile(&identification.identified_plant);
    let Some(Plant::Manipulator(identified)) = compiled.model.map(|model| model.plant) else {
        panic!("identified.plant compiles to an arm");
    };
    for estimate in identification
        .findings
        .estimates
        .iter()
        .filter(|e| e.applied)
    {
        let path: Vec<&str> = estimate.paths[0].split('.').collect();
        let ["joint", name, "friction", "table", row, "torque"] = path.as_slice() else {
            panic!("a friction table row, not {}", estimate.paths[0]);
        };
        let joint = identified.joints.iter().find(|joint| joint.name == *name);
        let table = joint.and_then(|joint| joint.friction.table.as_ref());
        let written = table.expect("a friction table").torque[row.parse::<usize>().unwrap()];
        assert!(
            (written / estimate.value - 1.0).abs() < 1e-3,
            "{}: written {written} N*m, identified {} N*m",
            estimate.paths[0],
            estimate.value
        );
    }
}
