//! Round trip on the arm: the velocity sweeps of every joint simulated against
//! `models/truth/three-dof-direct-drive.plant` (the forearm's mass ×1.1, every friction table
//! ×1.3) with realistic sensors, identified with the nominal model.

use crate::common::{identify, load, log_of, simulate};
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
        let written = match path.as_slice() {
            ["joint", name, "friction", "table", row, "torque"] => {
                let joint = identified.joints.iter().find(|joint| joint.name == *name);
                let table = joint.and_then(|joint| joint.friction.table.as_ref());
                table.expect("a friction table").torque[row.parse::<usize>().unwrap()]
            }
            ["link", name, "mass"] => {
                let link = identified.links.iter().find(|link| link.name == *name);
                link.expect("the link").mass
            }
            _ => panic!(
                "a friction table row or a link mass, not {}",
                estimate.paths[0]
            ),
        };
        assert!(
            (written / estimate.value - 1.0).abs() < 1e-3,
            "{}: written {written} N*m, identified {} N*m",
            estimate.paths[0],
            estimate.value
        );
    }
}

#[test]
fn sweeps_write_the_masses_they_see_and_keep_the_others() {
    // Measured (default sweeps of every joint, seed 0): forearm 2.75027 ± 0.00012 kg
    // (+0.010 % of the truth's 2.75 kg), upper arm 6.00037 ± 0.0011 kg (+0.006 %); condition
    // number 1.26, χ²/dof 2.95 over 6 equations (the base's two are zero on both sides).
    let nominal = load("models/three-dof-direct-drive.plant");
    let truth = load("models/truth/three-dof-direct-drive.plant");
    let logs: Vec<_> = (1..=3)
        .map(|joint| format!("constant-velocity-sweep-j{joint}"))
        .map(|name| log_of(&name, &simulate(&nominal.model, &truth.model, &name)))
        .collect();
    let identification = identify(&nominal, Experiment::ConstantVelocity, &logs);
    let (Plant::Manipulator(true_arm), Plant::Manipulator(nominal_arm)) =
        (&truth.model.plant, &nominal.model.plant)
    else {
        panic!("arms");
    };
    let compiled = plantc_dsl::compile(&identification.identified_plant);
    let Some(Plant::Manipulator(identified)) = compiled.model.map(|model| model.plant) else {
        panic!("identified.plant compiles to an arm");
    };
    let mass_of = |link: &str| {
        identification
            .findings
            .estimates
            .iter()
            .find(|estimate| estimate.paths[0] == format!("link.{link}.mass"))
    };
    for (index, link) in true_arm.links.iter().enumerate() {
        let written = &identified.links[index];
        // Rotational inertia and centre of mass are held (docs/IDENTIFICATION.md).
        assert_eq!(
            written.inertia, nominal_arm.links[index].inertia,
            "{}",
            link.name
        );
        assert_eq!(
            written.center_of_mass, nominal_arm.links[index].center_of_mass,
            "{}",
            link.name
        );
        let Some(estimate) = mass_of(&link.name) else {
            // The turret turns about the vertical and lies below the shoulder: no sweep's
            // gravity weighs it, so its mass is the model's, and the report says why.
            assert_eq!(link.name, "turret");
            assert_eq!(written.mass, nominal_arm.links[index].mass);
            let held = &identification.findings.details["masses"]["held"];
            assert_eq!(held[0]["path"], "link.turret.mass", "{held}");
            assert!(
                held[0]["reason"].as_str().unwrap().starts_with("invisible"),
                "{held}"
            );
            continue;
        };
        let error = estimate.value / link.mass - 1.0;
        assert!(
            error.abs() < 0.01,
            "{}: mass {:+.3} % (± {:.3} %)",
            link.name,
            100.0 * error,
            100.0 * estimate.relative_error()
        );
        // The standard error covers the actual error.
        assert!(
            (estimate.value - link.mass).abs() < 4.0 * estimate.standard_error,
            "{}: {} ± {} kg, truth {} kg",
            link.name,
            estimate.value,
            estimate.standard_error,
            link.mass
        );
        assert!(estimate.applied, "{}", link.name);
        assert!(
            (written.mass / estimate.value - 1.0).abs() < 1e-4,
            "{}: written {} kg",
            link.name,
            written.mass
        );
    }
}

#[test]
fn a_shoulder_sweep_alone_holds_the_masses_it_cannot_separate() {
    // With the elbow held at 0 the shoulder feels the upper arm and the forearm as one lever
    // (m_2 l_c2 + m_3 (l_2 + l_c3)) g: their columns are collinear. The identification still
    // succeeds, writes the friction, keeps both masses and says why (W0804).
    let nominal = load("models/three-dof-direct-drive.plant");
    let truth = load("models/truth/three-dof-direct-drive.plant");
    let name = "constant-velocity-sweep-j2";
    let log = log_of(name, &simulate(&nominal.model, &truth.model, name));
    let identification = identify(&nominal, Experiment::ConstantVelocity, &[log]);
    assert!(
        identification
            .findings
            .estimates
            .iter()
            .all(|estimate| estimate.unit != "kg"),
        "no mass estimated"
    );
    assert!(
        identification
            .findings
            .estimates
            .iter()
            .any(|estimate| estimate.applied),
        "the friction is still written"
    );
    let separated: Vec<&str> = identification
        .findings
        .warnings
        .iter()
        .filter(|located| located.diagnostic.code == "W0804")
        .map(|located| located.diagnostic.message.as_str())
        .collect();
    assert_eq!(separated.len(), 2, "{separated:?}");
    assert!(
        separated[0].contains("link.upper_arm.mass"),
        "{separated:?}"
    );
    assert!(separated[1].contains("link.forearm.mass"), "{separated:?}");
    assert_eq!(
        identification.identified_plant.matches("2.5 kg").count(),
        nominal.source.matches("2.5 kg").count()
    );
}
