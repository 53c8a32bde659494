//! The small fixed-size linear algebra the generated hybrid controller needs, emitted as
//! private associated functions of `Controller`.
//!
//! In: the float type. Out: an `impl Controller { … }` block with
//!
//! * `task_rows_times(J_t, v) = J_t v` (`TASK_ROWS × DOF` times `DOF`),
//! * `task_rows_transpose_times(J_t, w) = J_tᵀ w`,
//! * `gram(J_t) = J_t J_tᵀ` (`TASK_ROWS × TASK_ROWS`) and `shifted(A, s) = A + s 1`,
//! * `ldl_factor(A)`: `A = L D Lᵀ` with unit lower-triangular `L` and diagonal `D`, or `None`
//!   when a pivot `d_j` is not strictly positive (or NaN),
//! * `ldl_solve(L, D, b) = A⁻¹ b` by forward substitution, division by `D` and back
//!   substitution,
//! * `orientation_error(R, R_cmd) = ½ Σ_c r_c × r_cmd,c` (`r_c` the columns; row-major input),
//!   only when a rotational axis is position-controlled.
//!
//! The factorisation is the square-root-free form of Cholesky's: `d_j = a_jj − Σ_{k<j} L_jk² d_k`,
//! `L_ij = (a_ij − Σ_{k<j} L_ik L_jk d_k)/d_j`. A symmetric matrix is positive definite exactly
//! when every `d_j > 0` (the `d_j` are the squared Cholesky pivots), so the same routine both
//! solves the damped system `(J_t J_tᵀ + λ² 1) x = b` and decides the singularity flag
//! (`J_t J_tᵀ − λ² 1` not positive definite ⇔ `σ_min(J_t) ≤ λ`). It needs no square root, which
//! `core` lacks. The guard `d_j > 0` is the only place a division could fail: a failed guard
//! returns `None` (the caller raises its flag and uses zeros) instead of dividing by zero.
//!
//! Every loop runs over the compile-time lengths `DOF` and `TASK_ROWS` and indexes arrays of
//! exactly those lengths, so no index can be out of bounds and nothing can panic.

use proc_macro2::TokenStream;
use quote::quote;

use crate::Float;
use crate::emit::{float_literal, float_type};

/// The helper `impl` block (module docs).
///
/// `orientation_error` is emitted only when `with_orientation_error` (a rotational position
/// axis), so the generated code has no dead function.
pub fn emit_linear_algebra(float: Float, with_orientation_error: bool) -> TokenStream {
    let f = float_type(float);
    let zero = float_literal(0.0, float);
    let one = float_literal(1.0, float);
    let half = float_literal(0.5, float);
    let orientation_error = if with_orientation_error {
        quote! {
            /// `½ Σ_c r_c × r_cmd,c` for row-major rotations (zero when they are equal; for a
            /// small rotation `δθ` from the tool frame to the command, about `δθ`).
            fn orientation_error(rotation: &[[#f; 3]; 3], command: &[[#f; 3]; 3]) -> [#f; 3] {
                let mut error = [#zero; 3];
                for column in 0..3 {
                    let (a0, a1, a2) = (rotation[0][column], rotation[1][column], rotation[2][column]);
                    let (b0, b1, b2) = (command[0][column], command[1][column], command[2][column]);
                    error[0] += #half * (a1 * b2 - a2 * b1);
                    error[1] += #half * (a2 * b0 - a0 * b2);
                    error[2] += #half * (a0 * b1 - a1 * b0);
                }
                error
            }
        }
    } else {
        TokenStream::new()
    };
    quote! {
        impl Controller {
            /// `J_t v`.
            fn task_rows_times(
                task_jacobian: &[[#f; DOF]; TASK_ROWS],
                vector: &[#f; DOF],
            ) -> [#f; TASK_ROWS] {
                let mut product = [#zero; TASK_ROWS];
                for (entry, row) in product.iter_mut().zip(task_jacobian) {
                    let mut sum = #zero;
                    for (element, value) in row.iter().zip(vector) {
                        sum += element * value;
                    }
                    *entry = sum;
                }
                product
            }

            /// `J_tᵀ w`.
            fn task_rows_transpose_times(
                task_jacobian: &[[#f; DOF]; TASK_ROWS],
                vector: &[#f; TASK_ROWS],
            ) -> [#f; DOF] {
                let mut product = [#zero; DOF];
                for (row, weight) in task_jacobian.iter().zip(vector) {
                    for (entry, element) in product.iter_mut().zip(row) {
                        *entry += element * weight;
                    }
                }
                product
            }

            /// `J_t J_tᵀ`.
            #[allow(clippy::needless_range_loop)]
            fn gram(task_jacobian: &[[#f; DOF]; TASK_ROWS]) -> [[#f; TASK_ROWS]; TASK_ROWS] {
                let mut gram = [[#zero; TASK_ROWS]; TASK_ROWS];
                for row in 0..TASK_ROWS {
                    for column in 0..TASK_ROWS {
                        let mut sum = #zero;
                        for joint in 0..DOF {
                            sum += task_jacobian[row][joint] * task_jacobian[column][joint];
                        }
                        gram[row][column] = sum;
                    }
                }
                gram
            }

            /// `matrix + shift · 1`.
            fn shifted(
                mut matrix: [[#f; TASK_ROWS]; TASK_ROWS],
                shift: #f,
            ) -> [[#f; TASK_ROWS]; TASK_ROWS] {
                for (index, row) in matrix.iter_mut().enumerate() {
                    if let Some(diagonal) = row.get_mut(index) {
                        *diagonal += shift;
                    }
                }
                matrix
            }

            /// `A = L D Lᵀ` (unit lower-triangular `L`, diagonal `D`), or `None` when a pivot
            /// is not strictly positive: `A` is then not positive definite.
            #[allow(clippy::needless_range_loop)]
            fn ldl_factor(
                matrix: &[[#f; TASK_ROWS]; TASK_ROWS],
            ) -> Option<([[#f; TASK_ROWS]; TASK_ROWS], [#f; TASK_ROWS])> {
                let mut lower = [[#zero; TASK_ROWS]; TASK_ROWS];
                let mut diagonal = [#zero; TASK_ROWS];
                for column in 0..TASK_ROWS {
                    let mut pivot = matrix[column][column];
                    for k in 0..column {
                        pivot -= lower[column][k] * lower[column][k] * diagonal[k];
                    }
                    // Also false for NaN: the guard before the only division.
                    let positive = pivot > #zero;
                    if !positive {
                        return None;
                    }
                    diagonal[column] = pivot;
                    lower[column][column] = #one;
                    for row in (column + 1)..TASK_ROWS {
                        let mut sum = matrix[row][column];
                        for k in 0..column {
                            sum -= lower[row][k] * lower[column][k] * diagonal[k];
                        }
                        lower[row][column] = sum / pivot;
                    }
                }
                Some((lower, diagonal))
            }

            /// `A⁻¹ b` from the factors of `A = L D Lᵀ` (every `D` entry is positive).
            #[allow(clippy::needless_range_loop)]
            fn ldl_solve(
                lower: &[[#f; TASK_ROWS]; TASK_ROWS],
                diagonal: &[#f; TASK_ROWS],
                right_hand_side: &[#f; TASK_ROWS],
            ) -> [#f; TASK_ROWS] {
                let mut solution = *right_hand_side;
                for row in 0..TASK_ROWS {
                    for k in 0..row {
                        solution[row] -= lower[row][k] * solution[k];
                    }
                }
                for row in 0..TASK_ROWS {
                    solution[row] /= diagonal[row];
                }
                for row in (0..TASK_ROWS).rev() {
                    for k in (row + 1)..TASK_ROWS {
                        solution[row] -= lower[k][row] * solution[k];
                    }
                }
                solution
            }

            #orientation_error
        }
    }
}
