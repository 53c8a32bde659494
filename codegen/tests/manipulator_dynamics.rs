//! The symbolic dynamics, interpreted numerically, against independent derivations:
//! the two-link arm's textbook closed form, an explicit Lagrangian `d/dt ∂L/∂q̇ − ∂L/∂q` built
//! and differentiated on the DAG, and exact symbolic derivatives of the forward kinematics.

mod manipulator_fixtures;

use plantc_codegen::manipulator::kinematics::{joint_transforms, link_poses};
use plantc_codegen::manipulator::{
    CoriolisMethod, DynamicsFunction, PreparedArm, derive, derive_coriolis,
};
use plantc_codegen::symbolic::vector::{self, Vec3};
use plantc_codegen::symbolic::{Arena, Differentiator, ExprId, Inputs, Symbol, evaluate};
use plantc_dsl::ir::Manipulator;

/// A small deterministic generator (xorshift64*), so the tests need no extra dependency.
struct Random(u64);

impl Random {
    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        low + (high - low) * (bits as f64 / (1u64 << 53) as f64)
    }

    fn vector(&mut self, length: usize, magnitude: f64) -> Vec<f64> {
        (0..length)
            .map(|_| self.uniform(-magnitude, magnitude))
            .collect()
    }
}

fn run(
    arm: &PreparedArm,
    function: DynamicsFunction,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Vec<f64> {
    let derived = derive(arm, function);
    evaluate(
        &derived.arena,
        &derived.outputs,
        Inputs {
            position: q,
            velocity: qd,
            acceleration: qdd,
        },
    )
}

fn assert_close(actual: &[f64], expected: &[f64], relative: f64, what: &str) {
    assert_eq!(actual.len(), expected.len(), "{what}: lengths differ");
    let scale = expected
        .iter()
        .fold(1.0f64, |largest, value| largest.max(value.abs()));
    for (index, (a, e)) in actual.iter().zip(expected).enumerate() {
        assert!(
            (a - e).abs() <= relative * scale,
            "{what}[{index}]: {a} vs {e} (difference {}, allowed {})",
            (a - e).abs(),
            relative * scale
        );
    }
}

fn all_arms() -> Vec<(&'static str, Manipulator)> {
    vec![
        ("two_link", manipulator_fixtures::two_link_arm()),
        (
            "skewed_three_joint",
            manipulator_fixtures::skewed_three_joint_arm(),
        ),
        (
            "panda_kinematics",
            manipulator_fixtures::panda_kinematics_arm(),
        ),
        ("ur5_kinematics", manipulator_fixtures::ur5_kinematics_arm()),
    ]
}

/// Spong, Hutchinson & Vidyasagar §7.4 for the planar arm: `lc = l/2`, `I = m l²/12` about z,
/// plus the rotor inertias on the diagonal of `M`; gravity `9.81` along −y.
#[test]
fn two_link_arm_matches_its_closed_form() {
    let arm = PreparedArm::new(&manipulator_fixtures::two_link_arm());
    let (m1, m2, l1, lc1, lc2, gravity) = (2.0, 1.0, 0.5, 0.25, 0.25, 9.81);
    let (i1, i2) = (m1 * 0.25 / 12.0, m2 * 0.25 / 12.0);
    let (rotor1, rotor2) = (0.01, 0.005);
    let mut random = Random(0x1234_5678);
    for _ in 0..20 {
        let q = random.vector(2, 3.0);
        let qd = random.vector(2, 4.0);
        let qdd = random.vector(2, 10.0);
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let m11 =
            m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2 + rotor1;
        let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let m22 = m2 * lc2 * lc2 + i2 + rotor2;
        let h = -m2 * l1 * lc2 * s2;
        let coriolis = [h * qd[1], h * (qd[0] + qd[1]), -h * qd[0], 0.0];
        let g1 =
            (m1 * lc1 + m2 * l1) * gravity * q[0].cos() + m2 * lc2 * gravity * (q[0] + q[1]).cos();
        let g2 = m2 * lc2 * gravity * (q[0] + q[1]).cos();
        let mass = [m11, m12, m12, m22];
        let coriolis_torque = [
            coriolis[0] * qd[0] + coriolis[1] * qd[1],
            coriolis[2] * qd[0],
        ];
        let torque = [
            m11 * qdd[0] + m12 * qdd[1] + coriolis_torque[0] + g1,
            m12 * qdd[0] + m22 * qdd[1] + coriolis_torque[1] + g2,
        ];
        let interactive = [torque[0] - m11 * qdd[0], torque[1] - m22 * qdd[1]];
        let check = |function, expected: &[f64]| {
            assert_close(
                &run(&arm, function, &q, &qd, &qdd),
                expected,
                1e-13,
                &format!("{function:?}"),
            );
        };
        check(DynamicsFunction::MassMatrix, &mass);
        check(DynamicsFunction::CoriolisMatrix, &coriolis);
        check(DynamicsFunction::CoriolisTorque, &coriolis_torque);
        check(DynamicsFunction::GravityTorque, &[g1, g2]);
        check(DynamicsFunction::InverseDynamics, &torque);
        check(DynamicsFunction::InteractiveTorque, &interactive);
        let (x, y) = (
            l1 * q[0].cos() + 0.5 * (q[0] + q[1]).cos(),
            l1 * q[0].sin() + 0.5 * (q[0] + q[1]).sin(),
        );
        let (c12, s12) = ((q[0] + q[1]).cos(), (q[0] + q[1]).sin());
        check(
            DynamicsFunction::ToolPose,
            &[x, y, 0.0, c12, -s12, 0.0, s12, c12, 0.0, 0.0, 0.0, 1.0],
        );
        #[rustfmt::skip]
        let jacobian = [
            -y, -0.5 * s12,
            x, 0.5 * c12,
            0.0, 0.0,
            0.0, 0.0,
            0.0, 0.0,
            1.0, 1.0,
        ];
        check(DynamicsFunction::ToolJacobian, &jacobian);
    }
}

/// The Lagrangian of an arm over the DAG, from base-frame forward kinematics only:
/// `T = Σ ½ m |ṗ_c|² + ½ ωᵀ R I_c Rᵀ ω + Σ ½ N² J_r q̇²`, `V = −Σ m g·p_c`, with `ṗ_c` and
/// `Ṙ` by symbolic differentiation along `q̇` and `[ω]× = Ṙ Rᵀ`.
struct Lagrangian {
    arena: Arena,
    kinetic: ExprId,
    potential: ExprId,
}

fn time_derivative(
    arena: &mut Arena,
    expr: ExprId,
    dof: usize,
    with_accelerations: bool,
) -> ExprId {
    let mut terms = Vec::new();
    for j in 0..dof {
        let partial = Differentiator::new(Symbol::position(j)).derivative(arena, expr);
        let qd = arena.symbol(Symbol::velocity(j));
        terms.push(arena.mul(partial, qd));
        if with_accelerations {
            let partial = Differentiator::new(Symbol::velocity(j)).derivative(arena, expr);
            let qdd = arena.symbol(Symbol::acceleration(j));
            terms.push(arena.mul(partial, qdd));
        }
    }
    arena.sum(terms)
}

fn lagrangian(manipulator: &Manipulator) -> Lagrangian {
    let arm = PreparedArm::new(manipulator);
    let dof = arm.dof();
    let mut arena = Arena::new();
    let transforms = joint_transforms(&mut arena, &arm);
    let poses = link_poses(&mut arena, &transforms);
    let mut kinetic_terms = Vec::new();
    let mut potential_terms = Vec::new();
    for (index, (link, (origin, rotation))) in manipulator.links.iter().zip(poses).enumerate() {
        let center_local = vector::constant_vector(&mut arena, link.center_of_mass);
        let offset = vector::mat_vec(&mut arena, &rotation, center_local);
        let center: Vec3 = vector::add(&mut arena, origin, offset);
        let velocity = center.map(|component| time_derivative(&mut arena, component, dof, false));
        let rotation_rate =
            rotation.map(|row| row.map(|entry| time_derivative(&mut arena, entry, dof, false)));
        let transposed = vector::transpose(&rotation);
        let spin = vector::mat_mul(&mut arena, &rotation_rate, &transposed);
        let omega = [spin[2][1], spin[0][2], spin[1][0]];
        let omega_link = vector::mat_t_vec(&mut arena, &rotation, omega);
        let inertia = vector::constant_matrix(&mut arena, link.inertia);
        let momentum = vector::mat_vec(&mut arena, &inertia, omega_link);
        let rotational = vector::dot(&mut arena, omega_link, momentum);
        let speed_squared = vector::dot(&mut arena, velocity, velocity);
        let mass = arena.constant(link.mass);
        let translational = arena.mul(mass, speed_squared);
        let rotor = arena.constant(arm.joints[index].reflected_rotor_inertia);
        let qd = arena.symbol(Symbol::velocity(index));
        let qd_squared = arena.mul(qd, qd);
        let rotor_energy = arena.mul(rotor, qd_squared);
        let twice = arena.sum([translational, rotational, rotor_energy]);
        let half = arena.constant(0.5);
        kinetic_terms.push(arena.mul(half, twice));
        let gravity = vector::constant_vector(&mut arena, manipulator.gravity);
        let height = vector::dot(&mut arena, gravity, center);
        let weight = arena.mul(mass, height);
        potential_terms.push(arena.neg(weight));
    }
    let kinetic = arena.sum(kinetic_terms);
    let potential = arena.sum(potential_terms);
    Lagrangian {
        arena,
        kinetic,
        potential,
    }
}

#[test]
fn newton_euler_and_composite_rigid_body_match_the_euler_lagrange_equations() {
    for (name, manipulator) in all_arms().into_iter().take(2) {
        let arm = PreparedArm::new(&manipulator);
        let dof = arm.dof();
        let Lagrangian {
            mut arena,
            kinetic,
            potential,
        } = lagrangian(&manipulator);
        let lagrangian = arena.sub(kinetic, potential);
        let mut torques = Vec::new();
        let mut mass_matrix = Vec::new();
        for i in 0..dof {
            let momentum =
                Differentiator::new(Symbol::velocity(i)).derivative(&mut arena, lagrangian);
            let momentum_rate = time_derivative(&mut arena, momentum, dof, true);
            let generalized_force =
                Differentiator::new(Symbol::position(i)).derivative(&mut arena, lagrangian);
            torques.push(arena.sub(momentum_rate, generalized_force));
            let kinetic_momentum =
                Differentiator::new(Symbol::velocity(i)).derivative(&mut arena, kinetic);
            for j in 0..dof {
                mass_matrix.push(
                    Differentiator::new(Symbol::velocity(j))
                        .derivative(&mut arena, kinetic_momentum),
                );
            }
        }
        let mut random = Random(0xDEAD_BEEF);
        for _ in 0..10 {
            let q = random.vector(dof, 2.0);
            let qd = random.vector(dof, 3.0);
            let qdd = random.vector(dof, 5.0);
            let inputs = Inputs {
                position: &q,
                velocity: &qd,
                acceleration: &qdd,
            };
            let expected_torque = evaluate(&arena, &torques, inputs);
            let expected_mass = evaluate(&arena, &mass_matrix, inputs);
            let torque = run(&arm, DynamicsFunction::InverseDynamics, &q, &qd, &qdd);
            let mass = run(&arm, DynamicsFunction::MassMatrix, &q, &qd, &qdd);
            assert_close(
                &torque,
                &expected_torque,
                1e-11,
                &format!("{name} inverse dynamics"),
            );
            assert_close(&mass, &expected_mass, 1e-11, &format!("{name} mass matrix"));
        }
    }
}

/// `M q̈ + C q̇ + g = inverse_dynamics`, `C q̇ = coriolis_torque` (an independent Newton–Euler
/// evaluation), the interactive torque drops exactly the self-inertia term, and `M` is
/// symmetric positive definite.
#[test]
fn dynamics_functions_are_consistent_with_one_another() {
    for (name, manipulator) in all_arms() {
        let arm = PreparedArm::new(&manipulator);
        let dof = arm.dof();
        let mut random = Random(0xC0FFEE);
        for _ in 0..10 {
            let q = random.vector(dof, 3.0);
            let qd = random.vector(dof, 2.0);
            let qdd = random.vector(dof, 4.0);
            let mass = run(&arm, DynamicsFunction::MassMatrix, &q, &qd, &qdd);
            let coriolis = run(&arm, DynamicsFunction::CoriolisMatrix, &q, &qd, &qdd);
            let coriolis_torque = run(&arm, DynamicsFunction::CoriolisTorque, &q, &qd, &qdd);
            let gravity = run(&arm, DynamicsFunction::GravityTorque, &q, &qd, &qdd);
            let torque = run(&arm, DynamicsFunction::InverseDynamics, &q, &qd, &qdd);
            let interactive = run(&arm, DynamicsFunction::InteractiveTorque, &q, &qd, &qdd);
            let product = |matrix: &[f64], v: &[f64]| -> Vec<f64> {
                (0..dof)
                    .map(|i| (0..dof).map(|j| matrix[i * dof + j] * v[j]).sum())
                    .collect()
            };
            let c_qd = product(&coriolis, &qd);
            assert_close(&c_qd, &coriolis_torque, 1e-12, &format!("{name} C q̇"));
            let m_qdd = product(&mass, &qdd);
            let sum: Vec<f64> = (0..dof).map(|i| m_qdd[i] + c_qd[i] + gravity[i]).collect();
            assert_close(&sum, &torque, 1e-12, &format!("{name} M q̈ + C q̇ + g"));
            let rotor: Vec<f64> = arm
                .joints
                .iter()
                .map(|joint| joint.reflected_rotor_inertia)
                .collect();
            let expected_interactive: Vec<f64> = (0..dof)
                .map(|i| torque[i] - mass[i * dof + i] * qdd[i])
                .collect();
            assert_close(
                &interactive,
                &expected_interactive,
                1e-12,
                &format!("{name} interactive"),
            );
            for i in 0..dof {
                assert!(
                    mass[i * dof + i] > rotor[i],
                    "{name}: M_{i}{i} must exceed the rotor term"
                );
            }
            assert!(
                is_positive_definite(&mass, dof),
                "{name}: M positive definite"
            );
        }
    }
}

fn is_positive_definite(matrix: &[f64], n: usize) -> bool {
    // Cholesky: succeeds with positive pivots exactly for symmetric positive definite input.
    let mut lower = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let sum: f64 = (0..j).map(|k| lower[i * n + k] * lower[j * n + k]).sum();
            if i == j {
                let pivot = matrix[i * n + i] - sum;
                if pivot <= 0.0 {
                    return false;
                }
                lower[i * n + i] = pivot.sqrt();
            } else {
                lower[i * n + j] = (matrix[i * n + j] - sum) / lower[j * n + j];
            }
        }
    }
    true
}

/// `Ṁ − 2C` is skew-symmetric, with `Ṁ` by central finite differences along `q̇`.
#[test]
fn mass_matrix_rate_minus_twice_coriolis_is_skew_symmetric() {
    for (name, manipulator) in all_arms() {
        let arm = PreparedArm::new(&manipulator);
        let dof = arm.dof();
        let mut random = Random(0xBADC0DE);
        for _ in 0..5 {
            let q = random.vector(dof, 3.0);
            let qd = random.vector(dof, 2.0);
            let zeros = vec![0.0; dof];
            let step = 1e-6;
            let shifted = |sign: f64| -> Vec<f64> {
                let q_shifted: Vec<f64> = q
                    .iter()
                    .zip(&qd)
                    .map(|(q, qd)| q + sign * step * qd)
                    .collect();
                run(
                    &arm,
                    DynamicsFunction::MassMatrix,
                    &q_shifted,
                    &zeros,
                    &zeros,
                )
            };
            let (forward, backward) = (shifted(1.0), shifted(-1.0));
            let coriolis = run(&arm, DynamicsFunction::CoriolisMatrix, &q, &qd, &zeros);
            let scale = coriolis
                .iter()
                .fold(1.0f64, |largest, value| largest.max(value.abs()));
            for i in 0..dof {
                for j in 0..dof {
                    let rate = |i: usize, j: usize| {
                        (forward[i * dof + j] - backward[i * dof + j]) / (2.0 * step)
                    };
                    let n_ij = rate(i, j) - 2.0 * coriolis[i * dof + j];
                    let n_ji = rate(j, i) - 2.0 * coriolis[j * dof + i];
                    // Central differences with step 1e-6 are accurate to ~1e-9 relative here.
                    assert!(
                        (n_ij + n_ji).abs() < 1e-7 * scale,
                        "{name}: N[{i}][{j}] + N[{j}][{i}] = {}",
                        n_ij + n_ji
                    );
                }
            }
        }
    }
}

/// The Jacobian columns are the exact symbolic derivatives of the tool pose:
/// `J_v[:, j] = ∂p/∂q_j`, `[J_ω[:, j]]× = (∂R/∂q_j) Rᵀ`; and `J̇ q̇ = Σ_k ∂(J q̇)/∂q_k q̇_k`.
#[test]
fn tool_jacobian_and_its_rate_are_derivatives_of_the_tool_pose() {
    for (name, manipulator) in all_arms() {
        let arm = PreparedArm::new(&manipulator);
        let dof = arm.dof();
        let pose = derive(&arm, DynamicsFunction::ToolPose);
        let mut arena = pose.arena.clone();
        let mut derivative_outputs = Vec::new();
        for j in 0..dof {
            let mut differentiator = Differentiator::new(Symbol::position(j));
            let partials: Vec<ExprId> = pose
                .outputs
                .iter()
                .map(|&output| differentiator.derivative(&mut arena, output))
                .collect();
            let rotation: [[ExprId; 3]; 3] =
                std::array::from_fn(|r| std::array::from_fn(|c| pose.outputs[3 + 3 * r + c]));
            let rotation_partial: [[ExprId; 3]; 3] =
                std::array::from_fn(|r| std::array::from_fn(|c| partials[3 + 3 * r + c]));
            let transposed = vector::transpose(&rotation);
            let spin = vector::mat_mul(&mut arena, &rotation_partial, &transposed);
            derivative_outputs.push([
                partials[0],
                partials[1],
                partials[2],
                spin[2][1],
                spin[0][2],
                spin[1][0],
            ]);
        }
        let jacobian_function = derive(&arm, DynamicsFunction::ToolJacobian);
        let mut jacobian_arena = jacobian_function.arena.clone();
        let velocity_terms: Vec<ExprId> = (0..6)
            .map(|row| {
                let terms: Vec<ExprId> = (0..dof)
                    .map(|j| {
                        let qd = jacobian_arena.symbol(Symbol::velocity(j));
                        jacobian_arena.mul(jacobian_function.outputs[row * dof + j], qd)
                    })
                    .collect();
                jacobian_arena.sum(terms)
            })
            .collect();
        let rate: Vec<ExprId> = velocity_terms
            .iter()
            .map(|&term| time_derivative(&mut jacobian_arena, term, dof, false))
            .collect();
        let mut random = Random(0xFACE);
        for _ in 0..10 {
            let q = random.vector(dof, 3.0);
            let qd = random.vector(dof, 2.0);
            let inputs = Inputs {
                position: &q,
                velocity: &qd,
                acceleration: &[],
            };
            let jacobian = run(&arm, DynamicsFunction::ToolJacobian, &q, &qd, &[]);
            for j in 0..dof {
                let expected = evaluate(&arena, &derivative_outputs[j], inputs);
                let column: Vec<f64> = (0..6).map(|row| jacobian[row * dof + j]).collect();
                assert_close(
                    &column,
                    &expected,
                    1e-12,
                    &format!("{name} Jacobian column {j}"),
                );
            }
            let expected_rate = evaluate(&jacobian_arena, &rate, inputs);
            let jacobian_rate = run(&arm, DynamicsFunction::ToolJacobianDotQd, &q, &qd, &[]);
            assert_close(
                &jacobian_rate,
                &expected_rate,
                1e-12,
                &format!("{name} J̇ q̇"),
            );
        }
    }
}

/// The `O(n²)` spatial recursion and the differentiation of `M` give the same Christoffel
/// matrix (the differentiation is the definition itself).
#[test]
fn recursive_coriolis_matrix_equals_the_differentiated_definition() {
    for (name, manipulator) in all_arms() {
        let arm = PreparedArm::new(&manipulator);
        let dof = arm.dof();
        let definition = derive_coriolis(&arm, CoriolisMethod::Differentiation);
        let recursion = derive_coriolis(&arm, CoriolisMethod::Recursion);
        let mut random = Random(0x0C02_1011);
        for _ in 0..10 {
            let q = random.vector(dof, 3.0);
            let qd = random.vector(dof, 2.0);
            let inputs = Inputs {
                position: &q,
                velocity: &qd,
                acceleration: &[],
            };
            let expected = evaluate(&definition.arena, &definition.outputs, inputs);
            let actual = evaluate(&recursion.arena, &recursion.outputs, inputs);
            assert_close(&actual, &expected, 1e-12, &format!("{name} recursive C"));
        }
    }
}

/// `tool_kinematics` is `tool_pose`, `tool_jacobian` and `tool_jacobian_dot_qd` in one DAG:
/// the same numbers bit for bit (the same expressions), in that order.
#[test]
fn tool_kinematics_is_the_pose_jacobian_and_rate_in_one_dag() {
    for (name, manipulator) in all_arms() {
        let arm = PreparedArm::new(&manipulator);
        let dof = arm.dof();
        let mut random = Random(0x0F05_ED00);
        for _ in 0..10 {
            let q = random.vector(dof, 3.0);
            let qd = random.vector(dof, 2.0);
            let fused = run(&arm, DynamicsFunction::ToolKinematics, &q, &qd, &[]);
            let separate: Vec<f64> = [
                DynamicsFunction::ToolPose,
                DynamicsFunction::ToolJacobian,
                DynamicsFunction::ToolJacobianDotQd,
            ]
            .into_iter()
            .flat_map(|function| run(&arm, function, &q, &qd, &[]))
            .collect();
            let bits = |values: &[f64]| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&fused), bits(&separate), "{name} at q = {q:?}");
        }
    }
}
