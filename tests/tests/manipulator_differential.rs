//! Differential tests: the generated dynamics functions of every manipulator model in
//! `models/`, compiled in by the build script, against the runtime's numeric Newton–Euler,
//! composite-rigid-body, Christoffel and Jacobian code on random `q, q̇, q̈` (proptest).
//!
//! The two routes share only the IR: codegen derives straight-line expressions over a
//! simplifying DAG in link frames; the runtime evaluates textbook algorithms with nalgebra in
//! the base frame. Agreement is required to [`RELATIVE_TOLERANCE`] of the output's largest
//! entry (entries pass through zero, so a per-entry relative error is meaningless there).
//!
//! Properties checked on the generated code alone: `M` symmetric positive definite,
//! `Ṁ − 2C` skew-symmetric and the Euler–Lagrange residual
//! `d/dt(M q̇) − ½ q̇ᵀ(∂M/∂q)q̇ + g − τ(q, q̇, q̈)` zero, with `Ṁ` and `∂M/∂q` by central
//! differences of the generated `mass_matrix`; and the fused `tool_kinematics` is
//! `tool_pose`, `tool_jacobian` and `tool_jacobian_dot_qd` bit for bit.

use nalgebra::{DMatrix, DVector};
use plantc_dsl::ir::{Manipulator, Plant};
use plantc_runtime::manipulator::Arm;
use proptest::prelude::*;

/// Required agreement of generated code and runtime in double precision.
const RELATIVE_TOLERANCE: f64 = 1e-10;
/// Required agreement in single precision: a few hundred operations each rounding to 2⁻²⁴
/// (6e-8) relative, with cancellation between terms of the largest entry's size.
const SINGLE_PRECISION_TOLERANCE: f64 = 2e-4;
/// Central-difference step for `Ṁ` and `∂M/∂q`, rad; the truncation error (`h²`, ~1e-10
/// relative) and rounding error (`ε/h`, ~1e-10) are both far below the tolerance used.
const DIFFERENCE_STEP: f64 = 1e-5;
/// Tolerance of properties that involve central differences.
const DIFFERENCE_TOLERANCE: f64 = 1e-7;

fn manipulator(file: &str) -> Manipulator {
    let path = format!("{}/../models/{file}", env!("CARGO_MANIFEST_DIR"));
    let source = std::fs::read_to_string(&path).unwrap_or_else(|error| panic!("{path}: {error}"));
    let compiled = plantc_dsl::compile(&source);
    match compiled.model.map(|model| model.plant) {
        Some(Plant::Manipulator(arm)) => arm,
        _ => panic!("{file} is not a valid manipulator model"),
    }
}

/// Fails unless `generated` and `reference` agree to `tolerance` of the reference's peak.
fn check_close(
    generated: &[f64],
    reference: &[f64],
    tolerance: f64,
    what: &str,
) -> Result<(), TestCaseError> {
    prop_assert_eq!(generated.len(), reference.len(), "{}: lengths differ", what);
    let scale = reference
        .iter()
        .fold(1e-300f64, |peak, value| peak.max(value.abs()));
    for (index, (g, r)) in generated.iter().zip(reference).enumerate() {
        prop_assert!(
            (g - r).abs() <= tolerance * scale,
            "{}[{}]: generated {} vs runtime {} (relative to peak {:.3e})",
            what,
            index,
            g,
            r,
            (g - r).abs() / scale
        );
    }
    Ok(())
}

fn rows<const N: usize>(matrix: &[[f64; N]]) -> Vec<f64> {
    matrix.iter().flatten().copied().collect()
}

fn row_major(matrix: &DMatrix<f64>) -> Vec<f64> {
    (0..matrix.nrows())
        .flat_map(|row| (0..matrix.ncols()).map(move |column| matrix[(row, column)]))
        .collect()
}

fn vector(values: &DVector<f64>) -> Vec<f64> {
    values.iter().copied().collect()
}

fn is_positive_definite(matrix: &[f64], n: usize) -> bool {
    DMatrix::from_row_slice(n, n, matrix).cholesky().is_some()
}

macro_rules! manipulator_differential_tests {
    ($module:ident, $file:literal) => {
        mod $module {
            use super::*;
            use plantc_tests::generated::$module as generated;
            use plantc_tests::generated_f32::$module as generated_f32;

            const DOF: usize = generated::DOF;

            fn joint_vector(magnitude: f64) -> impl Strategy<Value = [f64; DOF]> {
                proptest::collection::vec(-magnitude..magnitude, DOF)
                    .prop_map(|values| <[f64; DOF]>::try_from(values).unwrap_or([0.0; DOF]))
            }

            fn to_f32(values: &[f64; DOF]) -> [f32; DOF] {
                values.map(|value| value as f32)
            }

            fn widen(values: &[f32]) -> Vec<f64> {
                values.iter().map(|&value| f64::from(value)).collect()
            }

            /// Every table point, every segment's midpoint and beyond both ends: the generated
            /// bisection must land in the segment the runtime's search finds.
            #[test]
            fn friction_tables_agree_at_every_point_midpoint_and_beyond_the_ends() {
                let model = manipulator($file);
                let arm = Arm::new(&model);
                let tables: Vec<Option<&Vec<f64>>> = model
                    .joints
                    .iter()
                    .map(|joint| joint.friction.table.as_ref().map(|table| &table.velocity))
                    .collect();
                let longest = tables.iter().flatten().map(|v| v.len()).max().unwrap_or(0);
                for sample in 0..2 * longest + 2 {
                    let qd: [f64; DOF] = std::array::from_fn(|joint| {
                        let Some(velocities) = tables[joint] else {
                            return 0.0;
                        };
                        let (first, last) = (velocities[0], velocities[velocities.len() - 1]);
                        let point = (sample / 2).min(velocities.len() - 1);
                        if sample == 0 {
                            first - 1.0
                        } else if sample == 2 * longest + 1 {
                            last + 1.0
                        } else if sample % 2 == 0 {
                            velocities[point]
                        } else {
                            velocities
                                .get(point + 1)
                                .map_or(last, |next| 0.5 * (velocities[point] + next))
                        }
                    });
                    let generated = generated::friction_torque(&qd);
                    let reference = arm.friction_torque(&qd);
                    for joint in 0..DOF {
                        assert!(
                            (generated[joint] - reference[joint]).abs()
                                <= 1e-12 * reference[joint].abs().max(1.0),
                            "joint {joint} at {} : generated {} vs runtime {}",
                            qd[joint],
                            generated[joint],
                            reference[joint]
                        );
                    }
                }
            }

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(64))]

                #[test]
                fn every_function_agrees_with_the_runtime(
                    q in joint_vector(3.2), qd in joint_vector(3.0), qdd in joint_vector(8.0)
                ) {
                    let arm = Arm::new(&manipulator($file));
                    prop_assert_eq!(arm.dof(), DOF);
                    let tolerance = RELATIVE_TOLERANCE;
                    check_close(&rows(&generated::mass_matrix(&q)), &row_major(&arm.mass_matrix(&q)), tolerance, "mass_matrix")?;
                    check_close(&rows(&generated::coriolis_matrix(&q, &qd)), &row_major(&arm.coriolis_matrix(&q, &qd)), tolerance, "coriolis_matrix")?;
                    check_close(&generated::coriolis_torque(&q, &qd), &vector(&arm.coriolis_torque(&q, &qd)), tolerance, "coriolis_torque")?;
                    check_close(&generated::gravity_torque(&q), &vector(&arm.gravity_torque(&q)), tolerance, "gravity_torque")?;
                    check_close(&generated::friction_torque(&qd), &vector(&arm.friction_torque(&qd)), tolerance, "friction_torque")?;
                    check_close(&generated::inverse_dynamics(&q, &qd, &qdd), &vector(&arm.inverse_dynamics(&q, &qd, &qdd)), tolerance, "inverse_dynamics")?;
                    check_close(&generated::interactive_torque(&q, &qd, &qdd), &vector(&arm.interactive_torque(&q, &qd, &qdd)), tolerance, "interactive_torque")?;
                    let (position, rotation) = generated::tool_pose(&q);
                    let (reference_position, reference_rotation) = arm.tool_pose(&q);
                    check_close(&position, reference_position.as_slice(), tolerance, "tool_pose position")?;
                    let reference_rotation: Vec<f64> = (0..3).flat_map(|r| (0..3).map(move |c| reference_rotation[(r, c)])).collect();
                    check_close(&rows(&rotation), &reference_rotation, tolerance, "tool_pose rotation")?;
                    check_close(&rows(&generated::tool_jacobian(&q)), &row_major(&arm.tool_jacobian(&q)), tolerance, "tool_jacobian")?;
                    check_close(&generated::tool_jacobian_dot_qd(&q, &qd), arm.tool_jacobian_dot_qd(&q, &qd).as_slice(), tolerance, "tool_jacobian_dot_qd")?;
                    let fused = generated::tool_kinematics(&q, &qd);
                    check_close(&fused.position, reference_position.as_slice(), tolerance, "tool_kinematics position")?;
                    check_close(&rows(&fused.rotation), &reference_rotation, tolerance, "tool_kinematics rotation")?;
                    check_close(&rows(&fused.jacobian), &row_major(&arm.tool_jacobian(&q)), tolerance, "tool_kinematics jacobian")?;
                    check_close(&fused.jacobian_dot_qd, arm.tool_jacobian_dot_qd(&q, &qd).as_slice(), tolerance, "tool_kinematics jacobian_dot_qd")?;
                }

                /// The fused pass returns what the three separate functions return, bit for
                /// bit, in both precisions (the same expressions, evaluated once).
                #[test]
                fn tool_kinematics_is_the_separate_functions_bit_for_bit(
                    q in joint_vector(40.0), qd in joint_vector(3.0)
                ) {
                    let fused = generated::tool_kinematics(&q, &qd);
                    let (position, rotation) = generated::tool_pose(&q);
                    let separate = generated::ToolKinematics {
                        position,
                        rotation,
                        jacobian: generated::tool_jacobian(&q),
                        jacobian_dot_qd: generated::tool_jacobian_dot_qd(&q, &qd),
                    };
                    let bits = |k: &generated::ToolKinematics| -> Vec<u64> {
                        k.position.iter().chain(k.rotation.iter().flatten()).chain(k.jacobian.iter().flatten())
                            .chain(&k.jacobian_dot_qd).map(|v| v.to_bits()).collect()
                    };
                    prop_assert_eq!(bits(&fused), bits(&separate));
                    let (q32, qd32) = (to_f32(&q), to_f32(&qd));
                    let fused32 = generated_f32::tool_kinematics(&q32, &qd32);
                    let (position32, rotation32) = generated_f32::tool_pose(&q32);
                    let separate32 = generated_f32::ToolKinematics {
                        position: position32,
                        rotation: rotation32,
                        jacobian: generated_f32::tool_jacobian(&q32),
                        jacobian_dot_qd: generated_f32::tool_jacobian_dot_qd(&q32, &qd32),
                    };
                    let bits32 = |k: &generated_f32::ToolKinematics| -> Vec<u32> {
                        k.position.iter().chain(k.rotation.iter().flatten()).chain(k.jacobian.iter().flatten())
                            .chain(&k.jacobian_dot_qd).map(|v| v.to_bits()).collect()
                    };
                    prop_assert_eq!(bits32(&fused32), bits32(&separate32));
                }

                #[test]
                fn single_precision_agrees_with_the_runtime(
                    q in joint_vector(3.2), qd in joint_vector(3.0), qdd in joint_vector(8.0)
                ) {
                    let arm = Arm::new(&manipulator($file));
                    // The runtime is evaluated at the f32-rounded inputs, so only the generated
                    // code's arithmetic differs.
                    let (q32, qd32, qdd32) = (to_f32(&q), to_f32(&qd), to_f32(&qdd));
                    let (q, qd, qdd) = (q32.map(f64::from), qd32.map(f64::from), qdd32.map(f64::from));
                    let tolerance = SINGLE_PRECISION_TOLERANCE;
                    let mass: Vec<f32> = generated_f32::mass_matrix(&q32).iter().flatten().copied().collect();
                    check_close(&widen(&mass), &row_major(&arm.mass_matrix(&q)), tolerance, "f32 mass_matrix")?;
                    check_close(&widen(&generated_f32::inverse_dynamics(&q32, &qd32, &qdd32)), &vector(&arm.inverse_dynamics(&q, &qd, &qdd)), tolerance, "f32 inverse_dynamics")?;
                    check_close(&widen(&generated_f32::friction_torque(&qd32)), &vector(&arm.friction_torque(&qd)), tolerance, "f32 friction_torque")?;
                    let jacobian: Vec<f32> = generated_f32::tool_jacobian(&q32).iter().flatten().copied().collect();
                    check_close(&widen(&jacobian), &row_major(&arm.tool_jacobian(&q)), tolerance, "f32 tool_jacobian")?;
                }

                /// Lane `k` of every `*_batch` result is the scalar function of state `k`,
                /// bit for bit (the same operations in the same order), in both precisions.
                #[test]
                fn batch_functions_are_the_scalar_functions_lane_by_lane(
                    states in proptest::collection::vec((joint_vector(40.0), joint_vector(3.0), joint_vector(8.0)), generated::LANES)
                ) {
                    const LANES: usize = generated::LANES;
                    let lanes = |pick: &dyn Fn(usize) -> [f64; DOF]| -> [[f64; LANES]; DOF] {
                        std::array::from_fn(|joint| std::array::from_fn(|lane| pick(lane)[joint]))
                    };
                    let q = lanes(&|lane| states[lane].0);
                    let qd = lanes(&|lane| states[lane].1);
                    let qdd = lanes(&|lane| states[lane].2);
                    let (q32, qd32, qdd32) = (q.map(|j| j.map(|v| v as f32)), qd.map(|j| j.map(|v| v as f32)), qdd.map(|j| j.map(|v| v as f32)));
                    let torque = generated::inverse_dynamics_batch(&q, &qd, &qdd);
                    let mass = generated::mass_matrix_batch(&q);
                    let gravity = generated::gravity_torque_batch(&q);
                    let jacobian = generated::tool_jacobian_batch(&q);
                    let torque32 = generated_f32::inverse_dynamics_batch(&q32, &qd32, &qdd32);
                    let mass32 = generated_f32::mass_matrix_batch(&q32);
                    let gravity32 = generated_f32::gravity_torque_batch(&q32);
                    let jacobian32 = generated_f32::tool_jacobian_batch(&q32);
                    for lane in 0..LANES {
                        let state = |lanes: &[[f64; LANES]; DOF]| lanes.map(|joint| joint[lane]);
                        let state32 = |lanes: &[[f32; LANES]; DOF]| lanes.map(|joint| joint[lane]);
                        let bits = |values: Vec<f64>| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                        let bits32 = |values: Vec<f32>| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                        let (q, qd, qdd) = (state(&q), state(&qd), state(&qdd));
                        let (q32, qd32, qdd32) = (state32(&q32), state32(&qd32), state32(&qdd32));
                        prop_assert_eq!(bits(torque.iter().map(|t| t[lane]).collect()), bits(generated::inverse_dynamics(&q, &qd, &qdd).to_vec()), "inverse_dynamics lane {}", lane);
                        prop_assert_eq!(bits(mass.iter().flatten().map(|m| m[lane]).collect()), bits(rows(&generated::mass_matrix(&q))), "mass_matrix lane {}", lane);
                        prop_assert_eq!(bits(gravity.iter().map(|g| g[lane]).collect()), bits(generated::gravity_torque(&q).to_vec()), "gravity_torque lane {}", lane);
                        prop_assert_eq!(bits(jacobian.iter().flatten().map(|j| j[lane]).collect()), bits(rows(&generated::tool_jacobian(&q))), "tool_jacobian lane {}", lane);
                        prop_assert_eq!(bits32(torque32.iter().map(|t| t[lane]).collect()), bits32(generated_f32::inverse_dynamics(&q32, &qd32, &qdd32).to_vec()), "f32 inverse_dynamics lane {}", lane);
                        prop_assert_eq!(bits32(mass32.iter().flatten().map(|m| m[lane]).collect()), bits32(generated_f32::mass_matrix(&q32).iter().flatten().copied().collect()), "f32 mass_matrix lane {}", lane);
                        prop_assert_eq!(bits32(gravity32.iter().map(|g| g[lane]).collect()), bits32(generated_f32::gravity_torque(&q32).to_vec()), "f32 gravity_torque lane {}", lane);
                        prop_assert_eq!(bits32(jacobian32.iter().flatten().map(|j| j[lane]).collect()), bits32(generated_f32::tool_jacobian(&q32).iter().flatten().copied().collect()), "f32 tool_jacobian lane {}", lane);
                    }
                }

                #[test]
                fn mass_matrix_is_symmetric_positive_definite_and_m_dot_minus_2c_is_skew(
                    q in joint_vector(3.2), qd in joint_vector(3.0)
                ) {
                    let mass = rows(&generated::mass_matrix(&q));
                    for i in 0..DOF {
                        for j in 0..DOF {
                            prop_assert_eq!(mass[i * DOF + j], mass[j * DOF + i]);
                        }
                    }
                    prop_assert!(is_positive_definite(&mass, DOF));
                    let along = |sign: f64| -> [f64; DOF] {
                        std::array::from_fn(|i| q[i] + sign * DIFFERENCE_STEP * qd[i])
                    };
                    let (forward, backward) = (rows(&generated::mass_matrix(&along(1.0))), rows(&generated::mass_matrix(&along(-1.0))));
                    let coriolis = rows(&generated::coriolis_matrix(&q, &qd));
                    let scale = coriolis.iter().chain(&mass).fold(1.0f64, |peak, value| peak.max(value.abs()));
                    for i in 0..DOF {
                        for j in 0..DOF {
                            let rate = |i: usize, j: usize| (forward[i * DOF + j] - backward[i * DOF + j]) / (2.0 * DIFFERENCE_STEP);
                            let skew = (rate(i, j) - 2.0 * coriolis[i * DOF + j]) + (rate(j, i) - 2.0 * coriolis[j * DOF + i]);
                            prop_assert!(skew.abs() <= DIFFERENCE_TOLERANCE * scale, "N + Nᵀ at ({}, {}) = {}", i, j, skew);
                        }
                    }
                }

                #[test]
                fn euler_lagrange_residual_vanishes(
                    q in joint_vector(3.2), qd in joint_vector(3.0), qdd in joint_vector(8.0)
                ) {
                    // L = ½ q̇ᵀ M(q) q̇ − V(q), ∂V/∂q = g(q):
                    // d/dt ∂L/∂q̇ − ∂L/∂q = Ṁ q̇ + M q̈ − ½ q̇ᵀ (∂M/∂q_i) q̇ + g_i.
                    let mass = rows(&generated::mass_matrix(&q));
                    let shifted = |direction: &[f64; DOF], sign: f64| -> Vec<f64> {
                        let point: [f64; DOF] = std::array::from_fn(|i| q[i] + sign * DIFFERENCE_STEP * direction[i]);
                        rows(&generated::mass_matrix(&point))
                    };
                    let derivative = |direction: &[f64; DOF]| -> Vec<f64> {
                        let (forward, backward) = (shifted(direction, 1.0), shifted(direction, -1.0));
                        forward.iter().zip(&backward).map(|(f, b)| (f - b) / (2.0 * DIFFERENCE_STEP)).collect()
                    };
                    let mass_rate = derivative(&qd);
                    let gravity = generated::gravity_torque(&q);
                    let torque = generated::inverse_dynamics(&q, &qd, &qdd);
                    let mut residual = Vec::with_capacity(DOF);
                    for i in 0..DOF {
                        let unit: [f64; DOF] = std::array::from_fn(|k| if k == i { 1.0 } else { 0.0 });
                        let partial = derivative(&unit);
                        let quadratic: f64 = (0..DOF).map(|j| (0..DOF).map(|k| qd[j] * partial[j * DOF + k] * qd[k]).sum::<f64>()).sum();
                        let momentum_rate: f64 = (0..DOF).map(|j| mass_rate[i * DOF + j] * qd[j] + mass[i * DOF + j] * qdd[j]).sum();
                        residual.push(momentum_rate - 0.5 * quadratic + gravity[i]);
                    }
                    check_close(&residual, &torque, DIFFERENCE_TOLERANCE, "Euler–Lagrange")?;
                }
            }
        }
    };
}

plantc_tests::for_each_manipulator_model!(manipulator_differential_tests);

/// The generated two-link arm against its textbook closed form (Spong et al. §7.4).
#[test]
fn generated_two_link_arm_matches_its_closed_form() {
    use plantc_tests::generated::two_link_arm as generated;
    let (m1, m2, l1, lc1, lc2, gravity) = (2.0, 1.0, 0.5, 0.25, 0.25, 9.81);
    let (i1, i2) = (m1 * 0.25 / 12.0, m2 * 0.25 / 12.0);
    let (rotor1, rotor2) = (0.01, 0.005);
    for (q, qd) in [
        ([0.3, -1.1], [0.7, 2.0]),
        ([-2.0, 2.5], [-1.5, 0.2]),
        ([1.0, 0.0], [0.0, 3.0]),
    ] {
        let (c2, s2) = (f64::cos(q[1]), f64::sin(q[1]));
        let m11 =
            m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2 + rotor1;
        let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let m22 = m2 * lc2 * lc2 + i2 + rotor2;
        let h = -m2 * l1 * lc2 * s2;
        let g2 = m2 * lc2 * gravity * f64::cos(q[0] + q[1]);
        let g1 = (m1 * lc1 + m2 * l1) * gravity * f64::cos(q[0]) + g2;
        let expect = |generated: &[f64], expected: &[f64], what: &str| {
            for (g, e) in generated.iter().zip(expected) {
                assert!(
                    (g - e).abs() <= 1e-13 * (1.0 + e.abs()),
                    "{what}: {g} vs {e}"
                );
            }
        };
        expect(
            &rows(&generated::mass_matrix(&q)),
            &[m11, m12, m12, m22],
            "M",
        );
        expect(
            &rows(&generated::coriolis_matrix(&q, &qd)),
            &[h * qd[1], h * (qd[0] + qd[1]), -h * qd[0], 0.0],
            "C",
        );
        expect(&generated::gravity_torque(&q), &[g1, g2], "g");
    }
}
