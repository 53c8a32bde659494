//! `controller pid { bandwidth = …; damping = …; }`: gains derived from a closed-loop
//! specification (docs/THEORY.md §6.5), and the errors of mixing it with written gains.

use approx::assert_relative_eq;
use plantc_dsl::{codes, compile, ir};

/// A chain with a disturbance observer of nominal inertia 2e-3 kg·m² and torque constant
/// 0.05 N·m/A, a model observer and the PID block `pid`.
fn chain_with_pid(pid: &str) -> String {
    format!(
        "chain \"t\" {{
            sample_time = 1 ms;
            actuator motor {{ inertia = 2e-5 kg*m^2; torque_constant = 0.04 N*m/A; }}
            mass m1 {{ inertia = 1e-3 kg*m^2; }}
            mass m2 {{ inertia = 1e-3 kg*m^2; }}
            coupling uniform {{ stiffness = 1.5 N*m/rad; }}
            observer disturbance {{
                nominal_inertia = 2e-3 kg*m^2;
                nominal_torque_constant = 0.05 N*m/A;
                bandwidth = 3 rad/s;
            }}
            observer reaction_torque {{ bandwidth = 100 rad/s; }}
            observer model {{ method = kalman; process_noise = 1 mN*m; measurement_noise = 0.2 mN*m; }}
            controller pid {{ target = m2; {pid} }}
        }}"
    )
}

fn pid_of(source: &str) -> ir::Pid {
    let compiled = compile(source);
    let rendered = plantc_dsl::diag::render(&compiled.diagnostics, "t.plant", source, false);
    let model = compiled.model.unwrap_or_else(|| panic!("{rendered}"));
    match model.plant {
        ir::Plant::Chain(chain) => chain.pid.expect("a PID"),
        ir::Plant::Manipulator(_) => panic!("a chain"),
    }
}

#[test]
fn a_specification_places_the_poles_of_the_compensated_rigid_drive() {
    let pid = pid_of(&chain_with_pid("bandwidth = 5 rad/s; damping = 0.7;"));
    // k_p = J_mo ω²/k_to = 2e-3 · 25 / 0.05 = 1 A/rad; k_d = 2 ζ ω J_mo/k_to = 0.28 A·s/rad.
    assert_relative_eq!(pid.kp, 1.0, max_relative = 1e-14);
    assert_relative_eq!(pid.kd, 0.28, max_relative = 1e-14);
    assert_eq!(pid.ki, 0.0);
    // The derivative filter defaults to 4 ω.
    assert_relative_eq!(pid.derivative_bandwidth, 20.0, max_relative = 1e-14);
    assert_eq!(
        pid.specification,
        Some(ir::PidSpecification {
            bandwidth: 5.0,
            damping: 0.7,
            nominal_inertia: 2e-3,
            nominal_torque_constant: 0.05,
        })
    );
    // The closed loop J_mo s² + k_to (k_d s + k_p) = 0 has ω² = k_to k_p/J_mo and
    // 2ζω = k_to k_d/J_mo, whatever the numbers.
    let pid = pid_of(&chain_with_pid(
        "bandwidth = 12 rad/s; damping = 1.1; derivative_bandwidth = 30 rad/s;",
    ));
    let (inertia, torque_constant) = (2e-3, 0.05);
    assert_relative_eq!(
        (torque_constant * pid.kp / inertia).sqrt(),
        12.0,
        max_relative = 1e-14
    );
    assert_relative_eq!(
        torque_constant * pid.kd / inertia / (2.0 * 12.0),
        1.1,
        max_relative = 1e-14
    );
    assert_eq!(pid.derivative_bandwidth, 30.0);
}

#[test]
fn written_gains_carry_no_specification() {
    let pid = pid_of(&chain_with_pid(
        "kp = 0.2 A/rad; kd = 0.1 A*s/rad; derivative_bandwidth = 20 rad/s;",
    ));
    assert_eq!((pid.kp, pid.ki, pid.kd), (0.2, 0.0, 0.1));
    assert_eq!(pid.specification, None);
}

#[test]
fn gains_and_a_specification_together_are_a_located_error() {
    let source = chain_with_pid("kp = 0.2 A/rad; bandwidth = 5 rad/s; damping = 0.7;");
    let compiled = compile(&source);
    assert!(compiled.model.is_none());
    let codes: Vec<&str> = compiled.diagnostics.iter().map(|d| d.code).collect();
    assert_eq!(codes, [codes::PID_GAINS_AND_SPECIFICATION]);
    let diagnostic = &compiled.diagnostics[0];
    let spec_at = source.find("bandwidth = 5").expect("written");
    assert_eq!(diagnostic.primary.span.start, spec_at);
    assert_eq!(
        &source[diagnostic.primary.span.start..diagnostic.primary.span.end],
        "bandwidth"
    );
    let rendered = plantc_dsl::diag::render(&compiled.diagnostics, "t.plant", &source, false);
    assert!(rendered.contains("a gain written directly"), "{rendered}");
    assert!(rendered.contains("pick one"), "{rendered}");
}

#[test]
fn half_a_specification_is_a_located_error() {
    for (written, missing) in [
        ("bandwidth = 5 rad/s;", "damping"),
        ("damping = 0.7;", "bandwidth"),
    ] {
        let source = chain_with_pid(written);
        let compiled = compile(&source);
        assert!(compiled.model.is_none(), "{written}");
        let codes: Vec<&str> = compiled.diagnostics.iter().map(|d| d.code).collect();
        assert_eq!(codes, [codes::PID_GAINS_AND_SPECIFICATION], "{written}");
        let diagnostic = &compiled.diagnostics[0];
        assert_eq!(
            diagnostic.primary.span.start,
            source.find(written).expect("written")
        );
        let rendered = plantc_dsl::diag::render(&compiled.diagnostics, "t.plant", &source, false);
        assert!(rendered.contains(&format!("add `{missing}")), "{rendered}");
    }
}

#[test]
fn a_specification_with_units_is_checked_like_any_value() {
    for bad in [
        "bandwidth = 5 Hz; damping = 0.7;",
        "bandwidth = 5 rad/s; damping = 0.7 rad/s;",
        "bandwidth = -5 rad/s; damping = 0.7;",
        "bandwidth = 5 rad/s; damping = 0;",
    ] {
        let compiled = compile(&chain_with_pid(bad));
        assert!(compiled.model.is_none(), "{bad}");
        assert!(
            compiled
                .diagnostics
                .iter()
                .all(|d| d.code != codes::PID_GAINS_AND_SPECIFICATION),
            "{bad}: {:?}",
            compiled.diagnostics
        );
    }
}
