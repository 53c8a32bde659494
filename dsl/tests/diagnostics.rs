//! Semantic checks and warnings, through small `codes_of(source) -> codes` helpers.

mod common;

use common::{codes_of, model};
use plantc_dsl::{codes, compile, ir};

/// A minimal valid chain with `extra` inserted at the end of the top-level block.
fn chain_with(extra: &str) -> String {
    format!(
        "chain \"t\" {{
            sample_time = 1 ms;
            actuator motor {{ inertia = 2e-5 kg*m^2; torque_constant = 0.04 N*m/A; }}
            mass m1 {{ inertia = 5e-4 kg*m^2; }}
            mass m2 {{ inertia = 5e-4 kg*m^2; }}
            coupling uniform {{ stiffness = 1.5 N*m/rad; }}
            {extra}
        }}"
    )
}

/// A minimal valid one-joint manipulator with `joint_extra` inside the joint and `extra` at
/// the end of the top-level block.
fn arm_with(joint_extra: &str, extra: &str) -> String {
    format!(
        "manipulator \"t\" {{
            sample_time = 1 ms;
            gravity = [0, 0, -9.81] m/s^2;
            joint j1 revolute {{
                motor {{ rotor_inertia = 0.01 kg*m^2; torque_constant = 1 N*m/A; }}
                link l1 {{ mass = 1 kg; inertia {{ ixx = 0.01 kg*m^2; iyy = 0.01 kg*m^2; izz = 0.01 kg*m^2; }} }}
                {joint_extra}
            }}
            {extra}
        }}"
    )
}

#[test]
fn the_minimal_models_are_valid() {
    assert_eq!(codes_of(&chain_with("")), Vec::<&str>::new());
    assert_eq!(codes_of(&arm_with("", "")), Vec::<&str>::new());
}

#[test]
fn warnings_do_not_reject_the_model() {
    // g * Ts = 600 * 1e-3 = 0.6 > 0.5.
    let source = chain_with("observer disturbance { bandwidth = 600 rad/s; }");
    assert_eq!(codes_of(&source), [codes::BANDWIDTH_HIGH]);
    assert!(compile(&source).model.is_some());
    assert_eq!(
        codes_of(&chain_with(
            "observer disturbance { bandwidth = 500 rad/s; }"
        )),
        Vec::<&str>::new()
    );
    let ramp = chain_with("").replace(
        "torque_constant = 0.04 N*m/A;",
        "torque_constant = 0.04 N*m/A; coulomb = 1 mN*m; coulomb_smoothing = 2 rad/s;",
    );
    assert_eq!(codes_of(&ramp), [codes::COULOMB_RAMP_WIDE]);
    assert_eq!(
        codes_of(&chain_with("let unused = 3 mm;")),
        [codes::UNUSED_LET]
    );
    let force = |damping: &str| {
        arm_with(
            "",
            &format!(
                "observer disturbance {{ bandwidth = 200 rad/s; }}
                 observer reaction_torque {{ bandwidth = 200 rad/s; }}
                 controller force {{ force_axes = [y]; kp = 1 1/s^2; kv = 1 1/s; kf = 1 m/(s^2*N); {damping} }}"
            ),
        )
    };
    assert_eq!(codes_of(&force("")), [codes::UNDAMPED_FORCE_AXES]);
    // A number among the axes is a shape error that names what was found, not a dump.
    let numeric_axis = force("force_damping = 1 1/s;").replace("[y]", "[y, 3 m]");
    assert_eq!(codes_of(&numeric_axis), [codes::WRONG_SHAPE]);
    let message = &compile(&numeric_axis).diagnostics[0].message;
    assert_eq!(message, "`force_axes` lists axes, found a value in m");
    assert!(compile(&force("")).model.is_some());
    assert_eq!(
        codes_of(&force("force_damping = 40 1/s;")),
        Vec::<&str>::new()
    );
}

#[test]
fn every_error_is_reported_in_one_run() {
    let source = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/fail/several-errors.plant"
    ))
    .expect("file");
    let found = codes_of(&source);
    let expected = [
        codes::NOT_POSITIVE,
        codes::NOT_POSITIVE,
        codes::WRONG_UNIT,
        codes::UNKNOWN_PROPERTY,
        codes::DUPLICATE,
        codes::MISSING,
        codes::WRONG_UNIT,
        codes::WRONG_UNIT,
        codes::INCONSISTENT,
        codes::DANGLING_REFERENCE,
    ];
    assert_eq!(found, expected);
}

#[test]
fn unit_errors_carry_the_value_and_the_field() {
    let compiled = compile(&chain_with("observer disturbance { bandwidth = 100 Hz; }"));
    let diagnostic = &compiled.diagnostics[0];
    assert_eq!(diagnostic.code, codes::WRONG_UNIT);
    assert_eq!(
        diagnostic.secondary.len(),
        1,
        "the field that expects the unit is labelled"
    );
    assert_eq!(
        diagnostic.help.as_deref(),
        Some("100 Hz = 628.32 rad/s; write 628.32 rad/s or 2*pi*100 rad/s")
    );
}

#[test]
fn actuator_checks() {
    let both = chain_with("").replace(
        "torque_constant = 0.04 N*m/A;",
        "torque_constant = 0.04 N*m/A; back_emf = 0.04 V*s/rad; speed_constant = 235 rpm/V;",
    );
    assert_eq!(codes_of(&both), [codes::INCONSISTENT]);
    let second = chain_with("actuator other { inertia = 1 kg*m^2; torque_constant = 1 N*m/A; }");
    assert_eq!(codes_of(&second), [codes::DUPLICATE]);
    let speed = chain_with("").replace(
        "torque_constant = 0.04 N*m/A;",
        "torque_constant = 0.04 N*m/A; speed_constant = 235 rpm/V;",
    );
    let ir::Plant::Chain(chain) = model(&speed).plant else {
        panic!()
    };
    // 235 rpm/V = 235 * 2*pi/60 (rad/s)/V; back-EMF is its reciprocal.
    let expected = 60.0 / (235.0 * std::f64::consts::TAU);
    assert!((chain.actuator.back_emf_constant.expect("back emf") - expected).abs() < 1e-15);
}

#[test]
fn coupling_structure() {
    let per_pair = chain_with("").replace(
        "coupling uniform { stiffness = 1.5 N*m/rad; }",
        "coupling m1 motor { stiffness = 1 N*m/rad; } coupling m1 m2 { stiffness = 2 N*m/rad; damping = 0.1 N*m*s/rad; }",
    );
    let ir::Plant::Chain(chain) = model(&per_pair).plant else {
        panic!()
    };
    assert_eq!(
        chain.couplings[0],
        ir::Coupling {
            stiffness: 1.0,
            damping: 0.0
        }
    );
    assert_eq!(
        chain.couplings[1],
        ir::Coupling {
            stiffness: 2.0,
            damping: 0.1
        }
    );
    let missing = chain_with("").replace(
        "coupling uniform { stiffness = 1.5 N*m/rad; }",
        "coupling motor m1 { stiffness = 1 N*m/rad; }",
    );
    assert_eq!(codes_of(&missing), [codes::MISSING]);
    let not_adjacent = chain_with("").replace(
        "coupling uniform { stiffness = 1.5 N*m/rad; }",
        "coupling motor m2 { stiffness = 1 N*m/rad; }",
    );
    assert_eq!(
        codes_of(&not_adjacent),
        [codes::MISSING, codes::MISSING, codes::INCONSISTENT]
    );
    assert_eq!(
        codes_of(&chain_with("coupling motor m1 { stiffness = 1 N*m/rad; }")),
        [codes::INCONSISTENT]
    );
    assert_eq!(
        codes_of(&chain_with("coupling uniform { stiffness = -1 N*m/rad; }")),
        [codes::DUPLICATE]
    );
}

#[test]
fn observers_and_pid() {
    // Two masses: four states of the masses and the reaction-torque filter state.
    let luenberger = chain_with(
        "observer reaction_torque { bandwidth = 90 rad/s; } observer model { method = luenberger; poles = [100, 200, 300] rad/s; }",
    );
    assert_eq!(codes_of(&luenberger), [codes::WRONG_LENGTH]);
    let six = luenberger.replace("[100, 200, 300]", "[100, 200, 300, 400, 500, 600]");
    assert_eq!(codes_of(&six), [codes::WRONG_LENGTH]);
    let luenberger_poles = |source: &str| {
        let ir::Plant::Chain(chain) = model(source).plant else {
            panic!()
        };
        chain.observers.model.map(|observer| observer.method)
    };
    // Two poles per mass: the filter state keeps its open-loop pole, the observer's bandwidth.
    let four = luenberger.replace("[100, 200, 300]", "[100, 200, 300, 400]");
    assert_eq!(
        luenberger_poles(&four),
        Some(ir::ModelObserverMethod::Luenberger {
            poles: vec![100.0, 200.0, 300.0, 400.0, 90.0]
        })
    );
    let five = luenberger.replace("[100, 200, 300]", "[100, 200, 300, 400, 500]");
    assert_eq!(
        luenberger_poles(&five),
        Some(ir::ModelObserverMethod::Luenberger {
            poles: vec![100.0, 200.0, 300.0, 400.0, 500.0]
        })
    );
    assert_eq!(
        codes_of(&chain_with(
            "observer position { derivative_bandwidth = 1000 rad/s; }"
        )),
        [codes::INCONSISTENT]
    );
    let pid = "observer disturbance { bandwidth = 100 rad/s; } observer reaction_torque { bandwidth = 100 rad/s; }
               observer position { derivative_bandwidth = 1000 rad/s; }
               controller pid { target = m2; kp = 2 A/rad; derivative_bandwidth = 200 rad/s; }";
    let ir::Plant::Chain(chain) = model(&chain_with(pid)).plant else {
        panic!()
    };
    let pid = chain.pid.expect("pid");
    assert_eq!(
        (pid.target, pid.estimator, pid.ki),
        (ir::MassId(1), ir::PositionEstimator::Recursive, 0.0)
    );
    assert_eq!(
        chain.output,
        ir::MassId(1),
        "the output defaults to the last mass"
    );
    let model_estimator = "observer disturbance { bandwidth = 100 rad/s; }
               controller pid { target = m1; estimator = model; kp = 2 A/rad; derivative_bandwidth = 200 rad/s; }";
    assert_eq!(
        codes_of(&chain_with(model_estimator)),
        [codes::INCONSISTENT]
    );
}

#[test]
fn sample_rate_and_discretization() {
    let source = chain_with("discretization = tustin;")
        .replace("sample_time = 1 ms;", "sample_rate = 4 kHz;");
    let model = model(&source);
    assert_eq!(model.sample_time, 0.25e-3);
    assert_eq!(model.discretization, ir::Discretization::Tustin);
    assert_eq!(
        codes_of(&chain_with("discretization = euler;")),
        [codes::UNKNOWN_WORD]
    );
    assert_eq!(
        codes_of(&chain_with("").replace("sample_time = 1 ms;", "")),
        [codes::MISSING]
    );
}

#[test]
fn let_constants_are_scoped_to_their_block() {
    let inner = chain_with("").replace(
        "mass m1 { inertia = 5e-4 kg*m^2; }",
        "mass m1 { let j = 5e-4 kg*m^2; inertia = j; }",
    );
    assert_eq!(codes_of(&inner), Vec::<&str>::new());
    let outside = inner.replace(
        "mass m2 { inertia = 5e-4 kg*m^2; }",
        "mass m2 { inertia = j; }",
    );
    assert_eq!(codes_of(&outside), [codes::UNKNOWN_CONSTANT]);
    let shadowed = chain_with("")
        .replace(
            "sample_time = 1 ms;",
            "sample_time = 1 ms; let j = 1 kg*m^2;",
        )
        .replace(
            "mass m1 { inertia = 5e-4 kg*m^2; }",
            "mass m1 { let j = 5e-4 kg*m^2; inertia = j; } mass m3 { inertia = j; }",
        );
    let ir::Plant::Chain(chain) = model(&shadowed).plant else {
        panic!()
    };
    assert_eq!(chain.masses[0].inertia, 5e-4);
    assert_eq!(chain.masses[1].name, "m3");
    assert_eq!(chain.masses[1].inertia, 1.0);
    assert_eq!(
        codes_of(&chain_with("let a = 1; let a = 2; output = m1;")),
        [codes::UNUSED_LET, codes::DUPLICATE]
    );
}

#[test]
fn joint_checks() {
    let prismatic = arm_with("", "").replace("joint j1 revolute {", "joint j1 prismatic { limits { lower = -10 cm; upper = 0.2 m; velocity = 0.5 m/s; effort = 100 N; } friction { viscous = 3 N*s/m; coulomb = 2 N; } ")
        .replace("rotor_inertia = 0.01 kg*m^2; torque_constant = 1 N*m/A;", "rotor_inertia = 2 kg; torque_constant = 50 N/A;");
    let ir::Plant::Manipulator(arm) = model(&prismatic).plant else {
        panic!()
    };
    let joint = &arm.joints[0];
    assert_eq!(joint.kind, ir::JointKind::Prismatic);
    assert_eq!(
        joint.limits.map(|limits| (limits.lower, limits.upper)),
        Some((-0.1, 0.2))
    );
    assert_eq!((joint.friction.viscous, joint.friction.coulomb), (3.0, 2.0));
    assert_eq!(
        joint
            .motor
            .as_ref()
            .expect("the joint has a motor")
            .nominal_inertia,
        2.0,
        "defaults to N^2 J_r with N = 1"
    );
    // A revolute joint does not accept linear units.
    assert_eq!(
        codes_of(&arm_with("limits { lower = -1 m; upper = 1 m; }", "")),
        [codes::WRONG_UNIT, codes::WRONG_UNIT]
    );
    let axis = arm_with("axis = [0, 2, 0];", "");
    let ir::Plant::Manipulator(arm) = model(&axis).plant else {
        panic!()
    };
    assert_eq!(arm.joints[0].axis, [0.0, 1.0, 0.0], "axes are normalised");
    let no_rotor = arm_with("", "").replace("rotor_inertia = 0.01 kg*m^2; ", "");
    assert_eq!(codes_of(&no_rotor), [codes::MISSING]);
    assert_eq!(
        codes_of(&arm_with(
            "dh { a = 0 m; alpha = 0 deg; d = 0 m; } axis = [1, 0, 0];",
            ""
        )),
        [codes::INCONSISTENT]
    );
    let mixed = arm_with(
        "dh { convention = standard; a = 0.1 m; alpha = 0 deg; d = 0 m; }",
        "joint j2 revolute { motor { torque_constant = 1 N*m/A; nominal_inertia = 1 kg*m^2; } link l2 { mass = 0 kg; } }",
    );
    assert_eq!(codes_of(&mixed), [codes::INCONSISTENT]);
    let gear = arm_with("", "").replace(
        "torque_constant = 1 N*m/A;",
        "torque_constant = 1 N*m/A; gear_ratio = 10;",
    );
    let ir::Plant::Manipulator(arm) = model(&gear).plant else {
        panic!()
    };
    // J_n = N^2 J_r = 100 * 0.01; K_tn = N k_t = 10.
    assert!(
        (arm.joints[0]
            .motor
            .as_ref()
            .expect("the joint has a motor")
            .nominal_inertia
            - 1.0)
            .abs()
            < 1e-15
    );
    assert_eq!(
        arm.joints[0]
            .motor
            .as_ref()
            .expect("the joint has a motor")
            .nominal_torque_constant,
        10.0
    );
}

#[test]
fn manipulator_controllers() {
    assert_eq!(
        codes_of(&arm_with(
            "",
            "controller acceleration { kp = 100 1/s^2; kv = 20 1/s; }"
        )),
        [codes::INCONSISTENT]
    );
    let both = arm_with(
        "",
        "observer disturbance { bandwidth = [150] rad/s; } observer reaction_torque { bandwidth = 100 rad/s; }
         controller acceleration { kp = [100] 1/s^2; kv = 20 1/s; }
         controller force { force_axes = [z, rx]; kp = 100 1/s^2; kv = 20 1/s; kf = 1 m/(s^2*N); }",
    );
    let ir::Plant::Manipulator(arm) = model(&both).plant else {
        panic!()
    };
    assert_eq!(
        arm.observers.disturbance.map(|observer| observer.bandwidth),
        Some(vec![150.0])
    );
    let force = arm.force.expect("force controller");
    assert_eq!(force.force_axes, [ir::TaskAxis::Z, ir::TaskAxis::Rx]);
    assert!(force.position_axes.is_empty());
    assert_eq!(force.singularity_damping, 0.01);
    assert_eq!(
        codes_of(&both.replace("[z, rx]", "[z, q]")),
        [codes::UNKNOWN_WORD]
    );
    assert_eq!(
        codes_of(&both.replace("[z, rx]", "[z, z]")),
        [codes::DUPLICATE]
    );
}

#[test]
fn inertia_tensor_in_context() {
    let massless = arm_with("", "").replace("mass = 1 kg;", "mass = 0 kg;");
    assert_eq!(codes_of(&massless), [codes::INERTIA_NOT_POSITIVE_DEFINITE]);
    let point = arm_with("", "").replace(
        "inertia { ixx = 0.01 kg*m^2; iyy = 0.01 kg*m^2; izz = 0.01 kg*m^2; }",
        "",
    );
    assert_eq!(codes_of(&point), [codes::INERTIA_NOT_POSITIVE_DEFINITE]);
}

#[test]
fn lists_with_units() {
    let source = arm_with("", "").replace(
        "gravity = [0, 0, -9.81] m/s^2;",
        "gravity = [0, 0, -9.81 m] m/s^2;",
    );
    assert_eq!(codes_of(&source), [codes::WRONG_UNIT]);
    let short = arm_with("", "").replace(
        "gravity = [0, 0, -9.81] m/s^2;",
        "gravity = [0, -9.81] m/s^2;",
    );
    assert_eq!(codes_of(&short), [codes::WRONG_LENGTH]);
    let from_let = arm_with("", "").replace(
        "gravity = [0, 0, -9.81] m/s^2;",
        "let g = [0, -9.81, 0] m/s^2; gravity = g;",
    );
    let ir::Plant::Manipulator(arm) = model(&from_let).plant else {
        panic!()
    };
    assert_eq!(arm.gravity, [0.0, -9.81, 0.0]);
    // A literal in a list takes a prefixed unit exactly like a lone `40.6 mN*m/A` (one
    // rounding): 40.6 · 1e-3 multiplied in binary would be 0.040600000000000004.
    let prefixed = arm_with("", "").replace(
        "torque_constant = 1 N*m/A;",
        "torque_constant = 40.6 mN*m/A;",
    );
    let listed = prefixed.replace(
        "gravity = [0, 0, -9.81] m/s^2;",
        "gravity = [0, 40.6, -9.81] mm/s^2;",
    );
    let ir::Plant::Manipulator(arm) = model(&listed).plant else {
        panic!()
    };
    assert_eq!(arm.gravity[1], 0.0406);
    assert_eq!(
        arm.joints[0]
            .motor
            .as_ref()
            .expect("the joint has a motor")
            .torque_constant,
        0.0406
    );
}

#[test]
fn values_that_are_absurd_after_unit_conversion_are_located_errors() {
    // An infinite sample time from a subnormal rate.
    let source = chain_with("").replace("sample_time = 1 ms;", "sample_rate = 1e-320 Hz;");
    let compiled = compile(&source);
    assert!(compiled.model.is_none());
    let codes: Vec<&str> = compiled.diagnostics.iter().map(|d| d.code).collect();
    assert!(codes.contains(&codes::SUBNORMAL), "{codes:?}");
    let subnormal = compiled
        .diagnostics
        .iter()
        .find(|d| d.code == codes::SUBNORMAL)
        .expect("subnormal");
    assert_eq!(&source[subnormal.primary.span.range()], "1e-320 Hz");
    // 1e-306 mHz is subnormal only after the prefix is applied.
    let source = chain_with("").replace("sample_time = 1 ms;", "sample_rate = 1e-306 mHz;");
    assert!(codes_of(&source).contains(&codes::SUBNORMAL));
    // Normal values whose modes overflow: ω² = K/J = 1e600.
    let source = chain_with("")
        .replace("2e-5 kg*m^2", "1e-300 kg*m^2")
        .replace("1.5 N*m/rad", "1e300 N*m/rad");
    let compiled = compile(&source);
    assert!(compiled.model.is_none());
    let error = compiled
        .diagnostics
        .iter()
        .find(|d| d.code == codes::DERIVED_NOT_FINITE)
        .expect("modes not finite");
    assert_eq!(&source[error.primary.span.range()], "1e300 N*m/rad");
    // Exponents are bounded, not saturated.
    assert!(
        codes_of(&chain_with("let big = 1 m^100; output = big;"))
            .contains(&codes::EXPONENT_OUT_OF_RANGE)
    );
    assert!(
        codes_of(&chain_with("let big = (1 m^60) * (1 m^60);"))
            .contains(&codes::EXPONENT_OUT_OF_RANGE)
    );
    assert!(codes_of(&chain_with("let big = (2 m)^120;")).contains(&codes::EXPONENT_OUT_OF_RANGE));
}

#[test]
fn implausible_magnitudes_and_aliased_modes_warn() {
    // A stiffness typed in kN/m-like magnitudes far below any coupling: the model is accepted
    // with a warning at the value.
    let source = chain_with("").replace("1.5 N*m/rad", "1e-10 N*m/rad");
    let compiled = compile(&source);
    assert!(compiled.model.is_some());
    let warning = compiled
        .diagnostics
        .iter()
        .find(|d| d.code == codes::IMPLAUSIBLE_MAGNITUDE)
        .expect("implausible stiffness");
    assert_eq!(&source[warning.primary.span.range()], "1e-10 N*m/rad");
    // A one-prefix slip on the motor inertia (mg instead of g) moves the fastest mode above
    // Nyquist: sqrt(1.5 / 2e-8) ≈ 8.7e3 rad/s > π/1 ms.
    let source = chain_with("").replace("2e-5 kg*m^2", "2e-8 kg*m^2");
    let found = codes_of(&source);
    assert!(
        found.contains(&codes::MODE_ABOVE_NYQUIST)
            || found.contains(&codes::SAMPLE_TIME_ABOVE_MODE_PERIOD),
        "{found:?}"
    );
    // A slow sample: 100 ms against a 44 Hz mode (period 23 ms) is beyond the mode's period.
    let source = chain_with("").replace("1 ms;", "100 ms;");
    assert!(codes_of(&source).contains(&codes::SAMPLE_TIME_ABOVE_MODE_PERIOD));
    // Nothing for the ordinary model.
    assert!(codes_of(&chain_with("")).is_empty());
    // A product of inertia may be as small as it likes (a tensor turned by an angle close to
    // a quarter turn); a moment that small is a typo.
    let tiny_product = arm_with("", "").replace(
        "izz = 0.01 kg*m^2;",
        "izz = 0.01 kg*m^2; ixy = 7e-16 kg*m^2;",
    );
    assert!(tiny_product.contains("ixy = 7e-16"));
    assert!(
        codes_of(&tiny_product).is_empty(),
        "{:?}",
        codes_of(&tiny_product)
    );
    let tiny_moment = arm_with("", "").replace("izz = 0.01 kg*m^2;", "izz = 1e-16 kg*m^2;");
    assert!(codes_of(&tiny_moment).contains(&codes::IMPLAUSIBLE_MAGNITUDE));
}

#[test]
fn self_references_and_huge_axes_are_reported_for_what_they_are() {
    let source = chain_with("let lever = lever * 2;");
    let compiled = compile(&source);
    let error = compiled
        .diagnostics
        .iter()
        .find(|d| d.code == codes::SELF_REFERENCE)
        .expect("self reference");
    assert_eq!(&source[error.primary.span.range()], "lever * 2");
    // An outer constant of that name is a legal reference, not a self-reference.
    let source = chain_with("let k = 1.5 N*m/rad; mass m3 { let k = k * 2; inertia = 1 kg*m^2; }");
    assert!(!codes_of(&source).contains(&codes::SELF_REFERENCE));
    // A long axis is normalised, not reported as zero.
    let arm = model(&arm_with("axis = [0, 1e300, 1e300];", ""));
    let ir::Plant::Manipulator(manipulator) = arm.plant else {
        panic!("not a manipulator")
    };
    let axis = manipulator.joints[0].axis;
    assert!(
        (axis[1] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15,
        "{axis:?}"
    );
    assert!(codes_of(&arm_with("axis = [0, 0, 0];", "")).contains(&codes::ZERO_AXIS));
    assert!(
        codes_of(&chain_with("let r = 3 mΩ;"))
            .iter()
            .all(|code| *code == codes::UNUSED_LET)
    );
}

#[test]
fn errors_beyond_the_limit_are_counted_not_kept() {
    let limit = plantc_dsl::diag::MAX_ERRORS;
    let extra: String = (0..limit * 3)
        .map(|index| format!("unknown_{index} = 1;\n"))
        .collect();
    let compiled = compile(&chain_with(&extra));
    let errors = compiled.diagnostics.iter().filter(|d| d.is_error()).count();
    assert_eq!(errors, limit + 1);
    let summary = compiled
        .diagnostics
        .iter()
        .find(|d| d.code == codes::TOO_MANY_ERRORS)
        .expect("summary");
    assert!(
        summary
            .message
            .contains(&format!("{} more error", 2 * limit)),
        "{}",
        summary.message
    );
}

/// Which of the two aliasing warnings a chain gets, the period its message names and the count
/// of modes above Nyquist in its note, against the modes the model's facts give: 15 ms puts the
/// fastest mode between the Nyquist frequency and the sampling frequency, 60 ms puts the sample
/// time beyond its period and a second mode above Nyquist.
#[test]
fn aliased_mode_warnings_name_the_period_and_count_the_modes_above_nyquist() {
    for (sample_ms, code, modes_above) in [
        (15.0, codes::MODE_ABOVE_NYQUIST, 1),
        (60.0, codes::SAMPLE_TIME_ABOVE_MODE_PERIOD, 2),
    ] {
        let source = chain_with("").replace("1 ms;", &format!("{sample_ms} ms;"));
        let ir::Plant::Chain(chain) = model(&source).plant else {
            panic!("a chain")
        };
        let frequencies = plantc_dsl::facts::chain_modes(&chain)
            .expect("the modes")
            .frequencies_rad_s;
        let sample_time = sample_ms * 1e-3;
        let nyquist = std::f64::consts::PI / sample_time;
        let fastest = frequencies.iter().copied().fold(0.0, f64::max);
        let above = frequencies.iter().filter(|omega| **omega > nyquist).count();
        assert_eq!(
            above, modes_above,
            "{frequencies:?} against {nyquist} rad/s"
        );
        let compiled = compile(&source);
        let warnings: Vec<_> = compiled
            .diagnostics
            .iter()
            .filter(|d| {
                d.code == codes::MODE_ABOVE_NYQUIST
                    || d.code == codes::SAMPLE_TIME_ABOVE_MODE_PERIOD
            })
            .collect();
        assert_eq!(warnings.len(), 1, "{:?}", compiled.diagnostics);
        let warning = warnings[0];
        assert_eq!(warning.code, code, "{}", warning.message);
        let period = std::f64::consts::TAU / fastest;
        assert_eq!(
            code == codes::SAMPLE_TIME_ABOVE_MODE_PERIOD,
            sample_time > period
        );
        if code == codes::SAMPLE_TIME_ABOVE_MODE_PERIOD {
            let stated = warning
                .message
                .split("the period ")
                .nth(1)
                .and_then(|rest| rest.split(' ').next())
                .and_then(|seconds| seconds.parse::<f64>().ok())
                .expect("the message states the period in seconds");
            // The message rounds to five significant digits.
            assert!(
                (stated - period).abs() <= 1e-4 * period,
                "{} against {period} s",
                warning.message
            );
        }
        // Both messages name the fastest mode in hertz, "(… Hz)".
        let hertz = warning
            .message
            .split('(')
            .nth(1)
            .and_then(|rest| rest.split(" Hz)").next())
            .and_then(|value| value.parse::<f64>().ok())
            .expect("the message states the fastest mode in Hz");
        let expected_hertz = fastest / std::f64::consts::TAU;
        assert!(
            (hertz - expected_hertz).abs() <= 1e-4 * expected_hertz,
            "{} against {expected_hertz} Hz",
            warning.message
        );
        let verb = if modes_above == 1 { "is" } else { "are" };
        let expected = format!("{modes_above} of the chain's modes {verb} above");
        assert!(
            warning.notes.iter().any(|note| note.starts_with(&expected)),
            "{:?}",
            warning.notes
        );
    }
}

/// W0650 fires exactly when the Coulomb ramp is narrower than one encoder count of the
/// reaction-torque observer's friction velocity, `g · 2π / counts`, and needs all three of a
/// reaction-torque observer, Coulomb friction and a ramp below that quantum.
#[test]
fn coulomb_ramp_narrower_than_one_count_of_the_friction_velocity() {
    let chain = |ramp: &str, counts: &str, observer: &str| {
        chain_with(observer).replace(
            "torque_constant = 0.04 N*m/A;",
            &format!("torque_constant = 0.04 N*m/A; coulomb = 1 mN*m; {ramp} {counts}"),
        )
    };
    let rtob =
        |bandwidth: f64| format!("observer reaction_torque {{ bandwidth = {bandwidth} rad/s; }}");
    // 16 384 counts (the default) at 100 rad/s: one count is 0.038 350 rad/s.
    let quantum = 100.0 * std::f64::consts::TAU / 16384.0;
    let narrow = format!("coulomb_smoothing = {} rad/s;", quantum * (1.0 - 1e-9));
    let wide = format!("coulomb_smoothing = {} rad/s;", quantum * (1.0 + 1e-9));
    assert_eq!(
        codes_of(&chain(&narrow, "", &rtob(100.0))),
        [codes::COULOMB_RAMP_BELOW_COUNT]
    );
    assert!(compile(&chain(&narrow, "", &rtob(100.0))).model.is_some());
    assert!(codes_of(&chain(&wide, "", &rtob(100.0))).is_empty());
    // The count scales with the bandwidth and inversely with the encoder's counts.
    assert!(codes_of(&chain(&narrow, "", &rtob(99.9))).is_empty());
    assert!(codes_of(&chain(&narrow, "encoder_counts = 16400;", &rtob(100.0))).is_empty());
    // The default ramp (1 mrad/s) is below it too, and the warning then points at the actuator.
    let defaulted = chain("", "", &rtob(100.0));
    let compiled = compile(&defaulted);
    let [warning] = compiled.diagnostics.as_slice() else {
        panic!("{:?}", compiled.diagnostics);
    };
    assert_eq!(warning.code, codes::COULOMB_RAMP_BELOW_COUNT);
    assert!(defaulted[warning.primary.span.start..].starts_with("actuator motor"));
    // No reaction-torque observer, or no Coulomb friction: nothing evaluates the ramp.
    assert!(codes_of(&chain(&narrow, "", "")).is_empty());
    let frictionless = chain_with(&rtob(100.0));
    assert!(codes_of(&frictionless).is_empty());
}
