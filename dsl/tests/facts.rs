//! Derived facts: parameters by path, chain modes against closed forms, DH conversion
//! against forward kinematics computed directly from the DH rows.

use approx::assert_relative_eq;
use plantc_dsl::{compile, facts, ir};

fn model(source: &str) -> ir::Model {
    let compiled = compile(source);
    let rendered = plantc_dsl::diag::render(&compiled.diagnostics, "test.plant", source, false);
    compiled.model.unwrap_or_else(|| panic!("{rendered}"))
}

fn chain(source: &str) -> ir::Chain {
    match model(source).plant {
        ir::Plant::Chain(chain) => chain,
        ir::Plant::Manipulator(_) => panic!("not a chain"),
    }
}

#[test]
fn three_equal_free_masses_have_the_closed_form_modes() {
    // J = 0.01 kg*m^2 each, k = 4 N*m/rad: omega = 0, sqrt(k/J) = 20, sqrt(3k/J) = 34.641.
    let chain = chain(
        "chain \"free\" { sample_time = 1 ms;
           actuator a { inertia = 0.01 kg*m^2; torque_constant = 1 N*m/A; }
           mass b { inertia = 0.01 kg*m^2; } mass c { inertia = 0.01 kg*m^2; }
           coupling uniform { stiffness = 4 N*m/rad; } }",
    );
    let modes = facts::chain_modes(&chain).expect("modes");
    let expected = [0.0, 20.0, (3.0f64 * 4.0 / 0.01).sqrt()];
    assert_eq!(modes.frequencies_rad_s.len(), 3);
    assert_eq!(modes.frequencies_rad_s[0], 0.0);
    for (frequency, expected) in modes.frequencies_rad_s.iter().zip(expected).skip(1) {
        assert_relative_eq!(*frequency, expected, max_relative = 1e-12);
    }
    let shapes = [[1.0, 1.0, 1.0], [1.0, 0.0, -1.0], [0.5, -1.0, 0.5]];
    for (shape, expected) in modes.shapes.iter().zip(shapes) {
        for (value, expected) in shape.iter().zip(expected) {
            assert!((value - expected).abs() < 1e-9, "{shape:?} vs {expected:?}");
        }
    }
}

#[test]
fn two_inertia_mode_matches_the_closed_form() {
    // omega^2 = k (1/J1 + 1/J2) = 10 * (1/0.1 + 1/0.4) = 125.
    let chain = chain(
        "chain \"two\" { sample_time = 1 ms;
           actuator m { inertia = 0.1 kg*m^2; torque_constant = 1 N*m/A; }
           mass l { inertia = 0.4 kg*m^2; } coupling m l { stiffness = 10 N*m/rad; } }",
    );
    let modes = facts::chain_modes(&chain).expect("modes");
    assert_relative_eq!(
        modes.frequencies_rad_s[1],
        125.0f64.sqrt(),
        max_relative = 1e-12
    );
    // The motor swings against the load with amplitude ratio -J2/J1 = -4: shape (1, -0.25).
    assert_relative_eq!(modes.shapes[1][1], -0.25, max_relative = 1e-9);
    assert_relative_eq!(facts::total_inertia(&chain), 0.5, max_relative = 1e-15);
}

#[test]
fn three_inertia_parameters_are_in_si_under_their_paths() {
    let source = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/three-inertia.plant"
    ))
    .expect("model");
    let model = model(&source);
    let parameters = facts::parameters(&model);
    let check = |path: &str, expected: f64| {
        let value = parameters
            .get(path)
            .unwrap_or_else(|| panic!("no {path} in {:?}", parameters.keys()));
        assert_relative_eq!(*value, expected, max_relative = 1e-12);
    };
    check("sample_time", 1e-3);
    check("motor.inertia", 209e-7); // 209 g*cm^2
    check("motor.torque_constant", 40.6e-3);
    check("motor.back_emf", 60.0 / (235.0 * std::f64::consts::TAU)); // 1 / (235 rpm/V)
    check("motor.coulomb", 0.5e-3);
    check("m1.inertia", 5152.99e-7);
    check("m3.inertia", 6192.707e-7);
    check("coupling.motor-m1.stiffness", 1620.0 * 0.03 * 0.03);
    check("coupling.m2-m3.damping", 0.084 * 0.03 * 0.03);
    check("observer.disturbance.bandwidth", 3.0);
    // J_m + J_1 + J_2 + J_3, the whole chain.
    check(
        "observer.disturbance.nominal_inertia",
        (209.0 + 5152.99 + 5152.99 + 6192.707) * 1e-7,
    );
    check("observer.position.derivative_bandwidth", 150.0);
    check("controller.pid.kp", 0.15);
    check("controller.pid.kd", 0.12);
    check("controller.pid.derivative_bandwidth", 20.0);
    // Every parameter path that came from the source is located in the source map.
    let compiled = compile(&source);
    for path in [
        "motor.inertia",
        "coupling.m1-m2.stiffness",
        "controller.pid.kd",
        "sample_time",
    ] {
        assert!(
            compiled.source_map.get(path).is_some(),
            "{path} not in the source map"
        );
    }
    let span = compiled.source_map.get("motor.inertia").expect("span");
    assert_eq!(&source[span.range()], "209 g*cm^2");
}

#[test]
fn two_link_arm_parameters() {
    let source = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/two-link-arm.plant"
    ))
    .expect("model");
    let parameters = facts::parameters(&model(&source));
    assert_relative_eq!(parameters["link.forearm.mass"], 1.0);
    assert_relative_eq!(parameters["link.upper_arm.com.x"], 0.25);
    assert_relative_eq!(
        parameters["link.upper_arm.inertia.izz"],
        2.0 * 0.25 / 12.0,
        max_relative = 1e-12
    );
    assert_relative_eq!(parameters["joint.elbow.origin.x"], 0.5);
    assert_relative_eq!(
        parameters["joint.elbow.limits.lower"],
        -170f64.to_radians(),
        max_relative = 1e-12
    );
    assert_relative_eq!(parameters["joint.shoulder.motor.gear_ratio"], 1.0);
    assert_relative_eq!(parameters["joint.elbow.friction.viscous"], 0.03);
    assert_relative_eq!(parameters["observer.disturbance.bandwidth.elbow"], 200.0);
    assert_relative_eq!(parameters["controller.acceleration.kp.shoulder"], 400.0);
    assert_relative_eq!(parameters["controller.force.kf"], 2.0);
    assert_relative_eq!(parameters["gravity.y"], -9.81);
}

/// The standard-DH transform of one row: `Rz(theta + q) Tz(d) Tx(a) Rx(alpha)` as 4x4.
fn standard_row(a: f64, alpha: f64, d: f64, theta: f64) -> nalgebra::Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    nalgebra::Matrix4::new(
        ct,
        -st * ca,
        st * sa,
        a * ct, //
        st,
        ct * ca,
        -ct * sa,
        a * st, //
        0.0,
        sa,
        ca,
        d, //
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

fn modified_row(a: f64, alpha: f64, d: f64, theta: f64) -> nalgebra::Matrix4<f64> {
    let (st, ct) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    nalgebra::Matrix4::new(
        ct,
        -st,
        0.0,
        a, //
        st * ca,
        ct * ca,
        -sa,
        -sa * d, //
        st * sa,
        ct * sa,
        ca,
        ca * d, //
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

fn to_matrix(transform: &ir::Transform) -> nalgebra::Matrix4<f64> {
    let r = transform.rotation;
    let t = transform.translation;
    nalgebra::Matrix4::new(
        r[0][0], r[0][1], r[0][2], t[0], //
        r[1][0], r[1][1], r[1][2], t[1], //
        r[2][0], r[2][1], r[2][2], t[2], //
        0.0, 0.0, 0.0, 1.0,
    )
}

const ROWS: [(f64, f64, f64, f64); 3] = [
    (0.1, std::f64::consts::FRAC_PI_2, 0.3, 0.2),
    (0.4, 0.0, 0.05, -0.3),
    (0.05, -0.7, 0.0, 0.1),
];

fn dh_arm(convention: &str) -> ir::Manipulator {
    let mut source =
        String::from("manipulator \"dh\" { sample_time = 1 ms; gravity = [0, 0, -9.81] m/s^2;\n");
    for (index, (a, alpha, d, theta)) in ROWS.iter().enumerate() {
        source.push_str(&format!(
            "joint j{index} revolute {{ dh {{ convention = {convention}; a = {a} m; alpha = {alpha} rad; d = {d} m; theta = {theta} rad; }}
               motor {{ torque_constant = 1 N*m/A; rotor_inertia = 0.01 kg*m^2; }}
               link l{index} {{ mass = 1 kg; com = [0.1, 0.02, -0.03] m; inertia {{ ixx = 0.02 kg*m^2; iyy = 0.03 kg*m^2; izz = 0.04 kg*m^2; ixy = 0.001 kg*m^2; }} }} }}\n"
        ));
    }
    source.push_str("tool { xyz = [0, 0, 0.1] m; rpy = [0.1, 0.2, 0.3] rad; } }");
    match model(&source).plant {
        ir::Plant::Manipulator(manipulator) => manipulator,
        ir::Plant::Chain(_) => panic!(),
    }
}

#[test]
fn standard_dh_converts_to_the_same_forward_kinematics() {
    let manipulator = dh_arm("standard");
    let tool = ir::Transform {
        translation: [0.0, 0.0, 0.1],
        rotation: rpy(0.1, 0.2, 0.3),
    };
    for q in [[0.0, 0.0, 0.0], [0.3, -1.1, 2.0], [-2.5, 0.7, -0.4]] {
        let mut direct = nalgebra::Matrix4::identity();
        for ((a, alpha, d, theta), position) in ROWS.iter().zip(q) {
            direct *= standard_row(*a, *alpha, *d, theta + position);
        }
        direct *= to_matrix(&tool);
        let from_ir = to_matrix(&facts::tool_pose(&manipulator, &q));
        assert!(
            (direct - from_ir).abs().max() < 1e-12,
            "q = {q:?}\n{direct}\n{from_ir}"
        );
    }
    // The centre of mass of link 0, given in DH frame 1, lands in the IR link frame moved by
    // that row's fixed part: com' = R com + t.
    let fixed = standard_row(ROWS[0].0, ROWS[0].1, ROWS[0].2, ROWS[0].3);
    let com = fixed * nalgebra::Vector4::new(0.1, 0.02, -0.03, 1.0);
    for axis in 0..3 {
        assert!((manipulator.links[0].center_of_mass[axis] - com[axis]).abs() < 1e-12);
    }
    // The inertia tensor keeps its principal moments under the rotation.
    let moments =
        plantc_dsl::check::principal_moments(&manipulator.links[0].inertia).expect("moments");
    let original = plantc_dsl::check::principal_moments(&[
        [0.02, 0.001, 0.0],
        [0.001, 0.03, 0.0],
        [0.0, 0.0, 0.04],
    ])
    .expect("moments");
    for (a, b) in moments.iter().zip(original) {
        assert!((a - b).abs() < 1e-12);
    }
}

#[test]
fn modified_dh_matches_craig() {
    let manipulator = dh_arm("modified");
    let tool = ir::Transform {
        translation: [0.0, 0.0, 0.1],
        rotation: rpy(0.1, 0.2, 0.3),
    };
    let q = [0.4, -0.9, 1.3];
    let mut direct = nalgebra::Matrix4::identity();
    for ((a, alpha, d, theta), position) in ROWS.iter().zip(q) {
        direct *= modified_row(*a, *alpha, *d, theta + position);
    }
    direct *= to_matrix(&tool);
    let from_ir = to_matrix(&facts::tool_pose(&manipulator, &q));
    assert!(
        (direct - from_ir).abs().max() < 1e-12,
        "{direct}\n{from_ir}"
    );
}

fn rpy(roll: f64, pitch: f64, yaw: f64) -> [[f64; 3]; 3] {
    let rotation = nalgebra::Rotation3::from_euler_angles(roll, pitch, yaw);
    let m = rotation.matrix();
    [
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
    ]
}

/// Parameters the models of `models/` leave to the language's defaults (docs/LANGUAGE.md):
/// products of inertia, a joint's origin, the observers' nominal motor figures, the encoder
/// resolution and current noise, and the reaction-torque observer's friction compensation.
fn is_defaulted(parameter: &str) -> bool {
    const DEFAULTED_LEAVES: &[&str] = &[
        ".inertia.ixy",
        ".inertia.ixz",
        ".inertia.iyz",
        ".motor.nominal_torque_constant",
        ".motor.encoder_counts",
        ".motor.current_noise",
        // A chain's actuator (named `motor` in every chain model).
        "motor.encoder_counts",
        "motor.current_noise",
        ".origin.x",
        ".origin.y",
        ".origin.z",
        ".origin.roll",
        ".origin.pitch",
        ".origin.yaw",
    ];
    const DEFAULTED: &[&str] = &[
        "observer.disturbance.nominal_inertia",
        "observer.disturbance.nominal_torque_constant",
        "observer.reaction_torque.coulomb",
        "observer.reaction_torque.coulomb_smoothing",
        "observer.reaction_torque.inertia",
        "observer.reaction_torque.torque_constant",
        "observer.reaction_torque.viscous",
    ];
    DEFAULTED.contains(&parameter)
        || DEFAULTED_LEAVES
            .iter()
            .any(|leaf| parameter.ends_with(leaf))
}

#[test]
fn every_parameter_path_is_located_in_the_source() {
    for name in [
        "three-inertia",
        "two-link-arm",
        "panda",
        "ur5",
        "two-inertia",
        "three-dof-direct-drive",
        "scaling/twelve-dof-synthetic",
    ] {
        let path = format!("{}/../models/{name}.plant", env!("CARGO_MANIFEST_DIR"));
        let source =
            std::fs::read_to_string(&path).unwrap_or_else(|error| panic!("{path}: {error}"));
        let compiled = compile(&source);
        let Some(model) = compiled.model else {
            panic!("{name} does not compile")
        };
        let has_tool_block = source.contains("tool {");
        for parameter in facts::parameters(&model).keys() {
            if parameter.starts_with("tool.") && !has_tool_block {
                continue;
            }
            // A written parameter has its own span; only a defaulted one may fall back to its
            // enclosing block's (which `locate` does).
            if compiled.source_map.get(parameter).is_none() {
                assert!(
                    is_defaulted(parameter),
                    "{name}: `{parameter}` is not recorded and is not a default"
                );
                let span = compiled.source_map.locate(parameter);
                assert!(span.start > 0, "{name}: `{parameter}` is not located");
            }
        }
        // Written values are located at the value itself, not only at their block.
        if name == "two-link-arm" {
            let span = compiled
                .source_map
                .get("joint.elbow.origin.x")
                .expect("recorded");
            assert_eq!(&source[span.range()], "[0.5, 0, 0] m");
            let span = compiled
                .source_map
                .get("link.forearm.inertia.izz")
                .expect("recorded");
            assert_eq!(&source[span.range()], "m2 * l2^2 / 12");
        }
    }
}
