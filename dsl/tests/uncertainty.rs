//! Uncertainty boxes in the front end: the syntax, the boxes in the IR, and every mistake.

use plantc_dsl::ir::{MassId, UncertainParameter};
mod common;

use common::{codes_of, model};
use plantc_dsl::{codes, compile, ir};

/// A chain with a PID; `stiffness`, `inertia` and `kp` are the values written for the uniform
/// coupling, the mass `m2` and the PID (each may carry a `± …`), `extra` goes into the actuator.
fn chain(stiffness: &str, inertia: &str, kp: &str, extra: &str) -> String {
    format!(
        "chain \"t\" {{
            sample_time = 1 ms;
            actuator motor {{ inertia = 2e-5 kg*m^2; torque_constant = 0.04 N*m/A; {extra} }}
            mass m1 {{ inertia = 5e-4 kg*m^2; }}
            mass m2 {{ inertia = {inertia}; }}
            coupling uniform {{ stiffness = {stiffness}; }}
            observer disturbance {{ bandwidth = 100 rad/s; }}
            observer reaction_torque {{ bandwidth = 100 rad/s; }}
            observer position {{ derivative_bandwidth = 150 rad/s; }}
            controller pid {{ target = m2; kp = {kp}; derivative_bandwidth = 200 rad/s; }}
        }}"
    )
}

#[test]
fn relative_and_absolute_boxes_in_either_spelling_reach_the_ir_in_si() {
    let source = chain(
        "1.5 N*m/rad ± 20 %",
        "5 kg*cm^2 +- 0.5 kg*cm^2",
        "0.05 A/rad",
        "",
    );
    let model = model(&source);
    assert_eq!(model.uncertainties.len(), 2);
    // Source order: the mass comes before the coupling.
    let [inertia, stiffness] = &model.uncertainties[..] else {
        unreachable!()
    };
    assert_eq!(stiffness.path, "coupling.uniform.stiffness");
    assert_eq!(
        stiffness.parameter,
        UncertainParameter::CouplingStiffness(None)
    );
    assert!((stiffness.lower - 1.2).abs() < 1e-12 && (stiffness.upper - 1.8).abs() < 1e-12);
    assert_eq!(inertia.path, "m2.inertia");
    assert_eq!(
        inertia.parameter,
        UncertainParameter::MassInertia(MassId(1))
    );
    assert!((inertia.nominal - 5e-4).abs() < 1e-18);
    assert!((inertia.lower - 4.5e-4).abs() < 1e-15 && (inertia.upper - 5.5e-4).abs() < 1e-15);
    // The plant keeps the nominal values.
    let ir::Plant::Chain(chain) = &model.plant else {
        unreachable!()
    };
    assert_eq!(chain.couplings[0].stiffness, 1.5);
    assert_eq!(chain.masses[1].inertia, 5e-4);
    // The `± …` is located.
    let compiled = compile(&source);
    let span = compiled
        .source_map
        .get("coupling.uniform.stiffness.uncertainty")
        .expect("recorded");
    assert_eq!(&source[span.start..span.end], "± 20 %");
}

#[test]
fn setting_a_box_parameter_changes_exactly_that_value_of_the_chain() {
    let model = model(&chain(
        "1.5 N*m/rad ± 20 %",
        "5e-4 kg*m^2",
        "0.05 A/rad",
        "",
    ));
    let ir::Plant::Chain(nominal) = &model.plant else {
        unreachable!()
    };
    let mut chain = nominal.clone();
    model.uncertainties[0].parameter.set(&mut chain, 1.2);
    assert!(
        chain
            .couplings
            .iter()
            .all(|coupling| coupling.stiffness == 1.2)
    );
    let mut one = nominal.clone();
    UncertainParameter::CouplingDamping(Some(1)).set(&mut one, 0.5);
    assert_eq!(
        one.couplings.iter().map(|c| c.damping).collect::<Vec<_>>(),
        [0.0, 0.5]
    );
    let mut rotor = nominal.clone();
    UncertainParameter::TorqueConstant.set(&mut rotor, 0.05);
    UncertainParameter::ActuatorInertia.set(&mut rotor, 3e-5);
    UncertainParameter::RotorViscous.set(&mut rotor, 1e-6);
    assert_eq!(
        (
            rotor.actuator.torque_constant,
            rotor.actuator.inertia,
            rotor.actuator.friction.viscous
        ),
        (0.05, 3e-5, 1e-6)
    );
    assert_eq!(rotor.masses, nominal.masses);
}

#[test]
fn a_model_without_uncertainties_has_none_and_a_sum_with_a_negated_term_is_a_sum() {
    let model = model(&chain(
        "2 N*m/rad + -0.5 N*m/rad",
        "5e-4 kg*m^2",
        "0.05 A/rad",
        "",
    ));
    assert!(model.uncertainties.is_empty());
    let ir::Plant::Chain(chain) = &model.plant else {
        unreachable!()
    };
    assert_eq!(chain.couplings[0].stiffness, 1.5);
}

#[test]
fn every_mistake_in_a_width_has_its_code() {
    let with_stiffness =
        |stiffness: &str| codes_of(&chain(stiffness, "5e-4 kg*m^2", "0.05 A/rad", ""));
    assert_eq!(
        with_stiffness("1.5 N*m/rad ± -1 %"),
        [codes::UNCERTAINTY_WIDTH]
    );
    assert_eq!(
        with_stiffness("1.5 N*m/rad ± 1e300 * 1e300 %"),
        [codes::UNCERTAINTY_WIDTH]
    );
    assert_eq!(
        with_stiffness("1.5 N*m/rad ± 100 %"),
        [codes::UNCERTAINTY_TOO_WIDE]
    );
    assert_eq!(
        with_stiffness("1.5 N*m/rad ± 1.5 N*m/rad"),
        [codes::UNCERTAINTY_TOO_WIDE]
    );
    assert_eq!(
        with_stiffness("1.5 N*m/rad ± 2 kg*m^2"),
        [codes::UNCERTAINTY_UNIT]
    );
    assert_eq!(
        with_stiffness("1.5 N*m/rad ± 20"),
        [codes::UNCERTAINTY_UNIT]
    );
    assert_eq!(
        with_stiffness("1.5 N*m/rad ± 2 N*m/rad %"),
        [codes::UNCERTAINTY_UNIT]
    );
    assert_eq!(
        with_stiffness("1.5 N*m/rad ± 0 %"),
        [codes::UNCERTAINTY_ZERO]
    );
    // A width below 100 % is fine; a viscous friction may reach zero but not below.
    assert!(with_stiffness("1.5 N*m/rad ± 99 %").is_empty());
    let viscous = |width: &str| {
        codes_of(&chain(
            "1.5 N*m/rad",
            "5e-4 kg*m^2",
            "0.05 A/rad",
            &format!("viscous = 1e-5 N*m*s/rad ± {width};"),
        ))
    };
    assert!(viscous("100 %").is_empty());
    assert_eq!(viscous("101 %"), [codes::UNCERTAINTY_TOO_WIDE]);
}

#[test]
fn only_the_plant_parameters_of_the_linear_loop_may_be_uncertain() {
    let not_physical = [codes::UNCERTAINTY_NOT_PHYSICAL];
    assert_eq!(
        codes_of(&chain(
            "1.5 N*m/rad",
            "5e-4 kg*m^2",
            "0.05 A/rad ± 10 %",
            ""
        )),
        not_physical
    );
    for actuator in [
        "coulomb = 1 mN*m ± 10 %;",
        "current_limit = 3 A ± 10 %;",
        "encoder_counts = 4096 ± 10 %;",
    ] {
        assert_eq!(
            codes_of(&chain("1.5 N*m/rad", "5e-4 kg*m^2", "0.05 A/rad", actuator)),
            not_physical,
            "{actuator}"
        );
    }
    let sample_time = chain("1.5 N*m/rad", "5e-4 kg*m^2", "0.05 A/rad", "")
        .replace("sample_time = 1 ms;", "sample_time = 1 ms ± 1 %;");
    assert_eq!(codes_of(&sample_time), not_physical);
    let bandwidth = chain("1.5 N*m/rad", "5e-4 kg*m^2", "0.05 A/rad", "").replace(
        "observer disturbance { bandwidth = 100 rad/s; }",
        "observer disturbance { bandwidth = 100 rad/s ± 5 %; }",
    );
    assert_eq!(codes_of(&bandwidth), not_physical);
    let word = chain("1.5 N*m/rad", "5e-4 kg*m^2", "0.05 A/rad", "")
        .replace("target = m2;", "target = m2 ± 1;");
    assert_eq!(codes_of(&word), not_physical);
    let arm = "manipulator \"t\" {
        sample_time = 1 ms;
        gravity = [0, 0, -9.81] m/s^2;
        joint j1 revolute {
            motor { rotor_inertia = 0.01 kg*m^2; torque_constant = 1 N*m/A; }
            link l1 { mass = 1 kg ± 10 %; inertia { ixx = 0.01 kg*m^2; iyy = 0.01 kg*m^2; izz = 0.01 kg*m^2; } }
        }
    }";
    assert_eq!(codes_of(arm), not_physical);
}

#[test]
fn a_box_without_a_controller_is_a_warning_and_a_box_on_a_let_an_error() {
    let source = chain("1.5 N*m/rad ± 10 %", "5e-4 kg*m^2", "0.05 A/rad", "");
    let without_pid = source.replace(
        "controller pid { target = m2; kp = 0.05 A/rad; derivative_bandwidth = 200 rad/s; }",
        "",
    );
    assert_ne!(without_pid, source);
    assert_eq!(codes_of(&without_pid), [codes::UNCERTAINTY_UNUSED]);
    let on_let = chain("spring", "5e-4 kg*m^2", "0.05 A/rad", "").replace(
        "sample_time = 1 ms;",
        "sample_time = 1 ms; let spring = 1.5 N*m/rad ± 10 %;",
    );
    assert_eq!(codes_of(&on_let), [codes::UNCERTAINTY_ON_LET]);
}

#[test]
fn the_limit_on_uncertain_parameters_is_enforced_at_the_first_one_beyond_it() {
    let limit = plantc_dsl::lower::uncertainty::MAX_UNCERTAIN_PARAMETERS;
    let masses: String = (0..=limit)
        .map(|index| format!("mass x{index} {{ inertia = 1e-4 kg*m^2 ± 10 %; }}\n"))
        .collect();
    let source = format!(
        "chain \"t\" {{
            sample_time = 1 ms;
            actuator motor {{ inertia = 2e-5 kg*m^2; torque_constant = 0.04 N*m/A; }}
            {masses}
            coupling uniform {{ stiffness = 1.5 N*m/rad; }}
        }}"
    );
    let compiled = compile(&source);
    let errors: Vec<_> = compiled
        .diagnostics
        .iter()
        .filter(|diagnostic| diagnostic.is_error())
        .collect();
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert_eq!(errors[0].code, codes::TOO_MANY_UNCERTAINTIES);
    let last = source.rfind("± 10 %").expect("the last box");
    assert_eq!(errors[0].primary.span.start, last);
    // One fewer is accepted (a warning: no controller).
    let fewer = source.replacen("± 10 %", "", 1);
    let model = model(&fewer);
    assert_eq!(model.uncertainties.len(), limit);
}
