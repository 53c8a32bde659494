//! Physics tests of the numeric manipulator: mass matrix, Coriolis matrix, gravity,
//! inverse/forward dynamics round trip and the two-link closed form.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};
use plantc_dsl::ir::Plant;
use plantc_runtime::manipulator::Arm;
use plantc_runtime::manipulator::dynamics::DynamicsError;
use plantc_runtime::manipulator::fixtures::{
    manipulator_of, spatial_three_joint_arm, two_link_arm,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn arms() -> Vec<(&'static str, Arm)> {
    [
        ("two-link", two_link_arm()),
        ("spatial", spatial_three_joint_arm()),
    ]
    .into_iter()
    .map(|(name, model)| (name, Arm::new(manipulator_of(&model).expect("manipulator"))))
    .collect()
}

fn random_vector(rng: &mut ChaCha8Rng, length: usize, scale: f64) -> Vec<f64> {
    (0..length)
        .map(|_| rng.random_range(-scale..scale))
        .collect()
}

/// Angular velocity from a rotation and its time derivative: `[ω] = Ṙ Rᵀ`.
fn angular_velocity(rotation: &Matrix3<f64>, rotation_rate: &Matrix3<f64>) -> Vector3<f64> {
    let omega_skew = rotation_rate * rotation.transpose();
    Vector3::new(omega_skew[(2, 1)], omega_skew[(0, 2)], omega_skew[(1, 0)])
}

fn shifted(q: &[f64], direction: &[f64], step: f64) -> Vec<f64> {
    q.iter()
        .zip(direction)
        .map(|(position, delta)| position + step * delta)
        .collect()
}

/// Kinetic energy from link velocities obtained by central differences of the forward
/// kinematics along `q + t q̇` (an independent route: no Jacobian, no recursion).
fn kinetic_energy_by_differences(arm: &Arm, q: &[f64], qd: &[f64]) -> f64 {
    let step = 1e-6;
    let ahead = arm.link_frames(&shifted(q, qd, step));
    let behind = arm.link_frames(&shifted(q, qd, -step));
    let here = arm.link_frames(q);
    let mut energy = 0.0;
    for (link_idx, link) in arm.links().iter().enumerate() {
        let center = |frame: &plantc_runtime::manipulator::kinematics::LinkFrame| {
            frame.position + frame.rotation * link.center_of_mass
        };
        let center_velocity = (center(&ahead[link_idx]) - center(&behind[link_idx])) / (2.0 * step);
        let rotation_rate = (ahead[link_idx].rotation - behind[link_idx].rotation) / (2.0 * step);
        let omega = angular_velocity(&here[link_idx].rotation, &rotation_rate);
        let inertia = here[link_idx].rotation * link.inertia * here[link_idx].rotation.transpose();
        energy +=
            0.5 * link.mass * center_velocity.norm_squared() + 0.5 * omega.dot(&(inertia * omega));
    }
    for (joint, velocity) in arm.joints().iter().zip(qd) {
        energy += 0.5 * joint.reflected_rotor_inertia * velocity * velocity;
    }
    energy
}

fn unit(length: usize, index: usize) -> Vec<f64> {
    (0..length)
        .map(|i| if i == index { 1.0 } else { 0.0 })
        .collect()
}

#[test]
fn mass_matrix_is_the_hessian_of_kinetic_energy_and_positive_definite() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for (name, arm) in arms() {
        let n = arm.dof();
        for _ in 0..10 {
            let q = random_vector(&mut rng, n, 1.5);
            let mass_matrix = arm.mass_matrix(&q);
            for row in 0..n {
                for column in 0..n {
                    // T is quadratic in q̇, so the polarisation identity gives the Hessian exactly:
                    // M_ij = T(e_i + e_j) − T(e_i) − T(e_j).
                    let both: Vec<f64> = unit(n, row)
                        .iter()
                        .zip(unit(n, column))
                        .map(|(a, b)| a + b)
                        .collect();
                    let hessian = if row == column {
                        2.0 * kinetic_energy_by_differences(&arm, &q, &unit(n, row))
                    } else {
                        kinetic_energy_by_differences(&arm, &q, &both)
                            - kinetic_energy_by_differences(&arm, &q, &unit(n, row))
                            - kinetic_energy_by_differences(&arm, &q, &unit(n, column))
                    };
                    let error = (mass_matrix[(row, column)] - hessian).abs();
                    assert!(
                        error < 1e-7,
                        "{name}: M[{row},{column}] = {} vs {hessian}",
                        mass_matrix[(row, column)]
                    );
                    assert!(
                        (mass_matrix[(row, column)] - mass_matrix[(column, row)]).abs() < 1e-14
                    );
                }
            }
            let eigenvalues = mass_matrix.clone().symmetric_eigen().eigenvalues;
            assert!(eigenvalues.min() > 0.0, "{name}: eigenvalues {eigenvalues}");
        }
    }
}

#[test]
fn gravity_torque_is_the_gradient_of_potential_energy() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for (name, arm) in arms() {
        let potential = |q: &[f64]| -> f64 {
            arm.link_frames(q)
                .iter()
                .zip(arm.links())
                .map(|(frame, link)| {
                    -link.mass
                        * arm
                            .gravity()
                            .dot(&(frame.position + frame.rotation * link.center_of_mass))
                })
                .sum()
        };
        for _ in 0..10 {
            let q = random_vector(&mut rng, arm.dof(), 1.5);
            let gravity = arm.gravity_torque(&q);
            for joint_idx in 0..arm.dof() {
                let step = 1e-6;
                let direction = unit(arm.dof(), joint_idx);
                let gradient = (potential(&shifted(&q, &direction, step))
                    - potential(&shifted(&q, &direction, -step)))
                    / (2.0 * step);
                assert!(
                    (gravity[joint_idx] - gradient).abs() < 1e-7,
                    "{name}: g[{joint_idx}] {} vs {gradient}",
                    gravity[joint_idx]
                );
            }
        }
    }
}

#[test]
fn mass_matrix_partial_derivatives_match_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for (name, arm) in arms() {
        for _ in 0..10 {
            let q = random_vector(&mut rng, arm.dof(), 1.5);
            let partials = arm.mass_matrix_partial_derivatives(&q);
            for (joint_idx, partial) in partials.iter().enumerate() {
                let step = 1e-6;
                let direction = unit(arm.dof(), joint_idx);
                let numeric = (arm.mass_matrix(&shifted(&q, &direction, step))
                    - arm.mass_matrix(&shifted(&q, &direction, -step)))
                    / (2.0 * step);
                let error = (partial - &numeric).abs().max();
                assert!(error < 1e-8, "{name}: dM/dq{joint_idx} error {error}");
            }
        }
    }
}

#[test]
fn coriolis_matrix_is_christoffel_consistent() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for (name, arm) in arms() {
        for _ in 0..10 {
            let q = random_vector(&mut rng, arm.dof(), 1.5);
            let qd = random_vector(&mut rng, arm.dof(), 2.0);
            let coriolis = arm.coriolis_matrix(&q, &qd);
            let coriolis_torque = arm.coriolis_torque(&q, &qd);
            let product = &coriolis * DVector::from_column_slice(&qd);
            assert!(
                (&product - &coriolis_torque).abs().max() < 1e-10,
                "{name}: C q̇ {product} vs RNEA {coriolis_torque}"
            );
            // Ṁ by central differences along the motion, independent of the exact partials.
            let step = 1e-6;
            let mass_matrix_rate = (arm.mass_matrix(&shifted(&q, &qd, step))
                - arm.mass_matrix(&shifted(&q, &qd, -step)))
                / (2.0 * step);
            let exact_rate = arm.mass_matrix_time_derivative(&q, &qd);
            assert!(
                (&mass_matrix_rate - &exact_rate).abs().max() < 1e-8,
                "{name}: Ṁ mismatch"
            );
            let skew = &mass_matrix_rate - 2.0 * &coriolis;
            let asymmetry = (&skew + skew.transpose()).abs().max();
            assert!(
                asymmetry < 1e-8,
                "{name}: Ṁ − 2C not skew-symmetric, |S + Sᵀ| = {asymmetry}"
            );
        }
    }
}

#[test]
fn inverse_dynamics_round_trips_forward_dynamics() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for (name, arm) in arms() {
        for _ in 0..20 {
            let n = arm.dof();
            let q = random_vector(&mut rng, n, 2.0);
            let qd = random_vector(&mut rng, n, 3.0);
            let tau = random_vector(&mut rng, n, 20.0);
            let wrench = Vector6::from_iterator(random_vector(&mut rng, 6, 10.0));
            let qdd = arm
                .forward_dynamics(&q, &qd, &tau, &wrench)
                .expect("positive definite");
            let recovered = arm.inverse_dynamics(&q, &qd, qdd.as_slice())
                + arm.friction_torque(&qd)
                - arm.tool_jacobian(&q).transpose() * wrench;
            let error = (recovered - DVector::from_column_slice(&tau)).abs().max();
            assert!(error < 1e-10, "{name}: round-trip error {error}");
        }
    }
}

#[test]
fn interactive_torque_excludes_only_the_self_inertia_term() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    for (_, arm) in arms() {
        let n = arm.dof();
        let q = random_vector(&mut rng, n, 2.0);
        let qd = random_vector(&mut rng, n, 3.0);
        let qdd = random_vector(&mut rng, n, 5.0);
        let mass_matrix = arm.mass_matrix(&q);
        let expected: DVector<f64> = DVector::from_fn(n, |i, _| {
            (0..n)
                .filter(|&j| j != i)
                .map(|j| mass_matrix[(i, j)] * qdd[j])
                .sum::<f64>()
        }) + arm.coriolis_torque(&q, &qd)
            + arm.gravity_torque(&q);
        let interactive = arm.interactive_torque(&q, &qd, &qdd);
        assert!((interactive - expected).abs().max() < 1e-10);
    }
}

/// Closed form of the planar two-link arm with uniform rods (Spong et al. §7.4), rotor
/// inertias `N² J_r` on the diagonal, gravity `g0` along −y.
#[test]
fn two_link_arm_matches_its_closed_form() {
    let arm = Arm::new(manipulator_of(&two_link_arm()).expect("manipulator"));
    let (m1, m2, l1, l2) = (2.0, 1.0, 0.5, 0.5);
    let (lc1, lc2) = (l1 / 2.0, l2 / 2.0);
    let (i1, i2) = (m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0);
    let (rotor1, rotor2) = (0.01, 0.005);
    let g0 = 9.81;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..20 {
        let q = random_vector(&mut rng, 2, 3.0);
        let qd = random_vector(&mut rng, 2, 4.0);
        let (c1, s1, c2, s2) = (q[0].cos(), q[0].sin(), q[1].cos(), q[1].sin());
        let (c12, s12) = ((q[0] + q[1]).cos(), (q[0] + q[1]).sin());
        let m11 =
            m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2 + rotor1;
        let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let m22 = m2 * lc2 * lc2 + i2 + rotor2;
        let expected_mass = DMatrix::from_row_slice(2, 2, &[m11, m12, m12, m22]);
        let h = -m2 * l1 * lc2 * s2;
        let expected_coriolis =
            DMatrix::from_row_slice(2, 2, &[h * qd[1], h * (qd[0] + qd[1]), -h * qd[0], 0.0]);
        let expected_gravity = DVector::from_column_slice(&[
            (m1 * lc1 + m2 * l1) * g0 * c1 + m2 * lc2 * g0 * c12,
            m2 * lc2 * g0 * c12,
        ]);
        assert!((arm.mass_matrix(&q) - expected_mass).abs().max() < 1e-12);
        assert!(
            (arm.coriolis_matrix(&q, &qd) - expected_coriolis)
                .abs()
                .max()
                < 1e-12
        );
        assert!((arm.gravity_torque(&q) - expected_gravity).abs().max() < 1e-12);
        let (position, rotation) = arm.tool_pose(&q);
        assert!(
            (position - Vector3::new(l1 * c1 + l2 * c12, l1 * s1 + l2 * s12, 0.0)).norm() < 1e-14
        );
        assert!((rotation[(0, 0)] - c12).abs() < 1e-14 && (rotation[(1, 0)] - s12).abs() < 1e-14);
        let jacobian = arm.tool_jacobian(&q);
        let expected_jacobian = DMatrix::from_row_slice(
            6,
            2,
            &[
                -l1 * s1 - l2 * s12,
                -l2 * s12,
                l1 * c1 + l2 * c12,
                l2 * c12,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                0.0,
                1.0,
                1.0,
            ],
        );
        assert!((jacobian - expected_jacobian).abs().max() < 1e-14);
        let friction = arm.friction_torque(&qd);
        let ramp = |v: f64| (v / 0.02).clamp(-1.0, 1.0);
        assert!((friction[0] - (0.05 * qd[0] + 0.2 * ramp(qd[0]))).abs() < 1e-14);
        assert!((friction[1] - (0.03 * qd[1] + 0.1 * ramp(qd[1]))).abs() < 1e-14);
    }
}

#[test]
fn a_massless_distal_link_without_rotor_inertia_has_no_forward_dynamics() {
    let mut model = two_link_arm();
    let Plant::Manipulator(manipulator) = &mut model.plant else {
        panic!("the two-link arm is a manipulator");
    };
    manipulator.links[1].mass = 0.0;
    manipulator.links[1].inertia = [[0.0; 3]; 3];
    manipulator.joints[1].motor = None;
    let arm = Arm::new(manipulator);
    assert_eq!(arm.mass_matrix(&[0.3, 0.2])[(1, 1)], 0.0);
    let error = arm
        .forward_dynamics(&[0.3, 0.2], &[0.0, 0.0], &[1.0, 0.0], &Vector6::zeros())
        .expect_err("M(q) is singular");
    assert_eq!(error, DynamicsError::SingularMassMatrix);
    assert_eq!(
        error.to_string(),
        "the joint-space mass matrix is not positive definite"
    );
}
