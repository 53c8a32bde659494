//! Frequency responses of discrete systems.
//!
//! In: a [`DiscreteSystem`] `(Φ, Γ, C, D)` and the sample time `Ts`. Out: `G(e^{jωTs}) =
//! C (zI − Φ)⁻¹ Γ + D` at any `ω` in `[0, π/Ts]`, as a complex matrix (outputs × inputs).
//!
//! One evaluation would cost a dense complex solve, `O(n³)`. Instead `Φ` is reduced once to
//! upper Hessenberg form `H = Qᵀ Φ Q` (Householder, orthogonal `Q`, so backward stable relative
//! to `‖Φ‖`), so that `G(z) = C̃ (zI − H)⁻¹ Γ̃ + D` with `C̃ = C Q`, `Γ̃ = Qᵀ Γ`, and each
//! frequency needs only Gaussian elimination of a Hessenberg matrix: one subdiagonal entry per
//! column, `O(n²)` per input, with partial pivoting between the two rows involved (stable in
//! practice, Golub & Van Loan §4.3.4).
//!
//! `Φ` is deliberately not balanced here (unlike for its eigenvalues, [`super::poles`]): a
//! loop's `Φ` couples states of wildly different scales through tiny entries, balancing then
//! rescales states by factors up to `2¹⁰⁰`, and the transfer function, a product of the
//! rescaled `C̃` and `Γ̃`, loses every digit to the cancellation (measured: the three-inertia
//! reaction-torque estimate came out 2900 × too large at 1 rad/s).

use nalgebra::{Complex, DMatrix, Hessenberg};

use crate::discretize::DiscreteSystem;

/// A system prepared for evaluation at many frequencies.
#[derive(Debug, Clone)]
pub struct FrequencyResponse {
    hessenberg: DMatrix<f64>,
    input: DMatrix<f64>,
    output: DMatrix<f64>,
    feedthrough: DMatrix<f64>,
    sample_time: f64,
}

impl FrequencyResponse {
    /// Prepares `system` (sampled every `sample_time` seconds).
    pub fn new(system: &DiscreteSystem, sample_time: f64) -> Self {
        let n = system.phi.nrows();
        if n == 0 {
            return FrequencyResponse {
                hessenberg: DMatrix::zeros(0, 0),
                input: system.gamma.clone(),
                output: system.c.clone(),
                feedthrough: system.d.clone(),
                sample_time,
            };
        }
        let (q, hessenberg) = Hessenberg::new(system.phi.clone()).unpack();
        FrequencyResponse {
            hessenberg,
            input: q.transpose() * &system.gamma,
            output: &system.c * q,
            feedthrough: system.d.clone(),
            sample_time,
        }
    }

    /// `G(e^{jωTs})` at angular frequency `omega` (rad/s).
    pub fn at(&self, omega: f64) -> DMatrix<Complex<f64>> {
        let z = Complex::from_polar(1.0, omega * self.sample_time);
        self.at_z(z)
    }

    /// The single entry `G(e^{jωTs})[0, 0]` (for single-input, single-output systems).
    pub fn siso(&self, omega: f64) -> Complex<f64> {
        self.at(omega)
            .get((0, 0))
            .copied()
            .unwrap_or(Complex::new(f64::NAN, f64::NAN))
    }

    /// `G(z)` at any complex `z`.
    pub fn at_z(&self, z: Complex<f64>) -> DMatrix<Complex<f64>> {
        let n = self.hessenberg.nrows();
        let (outputs, inputs) = self.feedthrough.shape();
        let mut result = self.feedthrough.map(|value| Complex::new(value, 0.0));
        if n == 0 {
            return result;
        }
        // M = zI − H and the right-hand sides, row-major in plain vectors (this is the hot loop
        // of every margin computation, and plain indexing keeps unoptimised builds usable),
        // eliminated column by column with the right-hand sides alongside.
        let hessenberg = self.hessenberg.as_slice();
        let input = self.input.as_slice();
        let mut matrix: Vec<Complex<f64>> = (0..n * n)
            .map(|index| Complex::new(-hessenberg[index / n + (index % n) * n], 0.0))
            .collect();
        for index in 0..n {
            matrix[index * n + index] += z;
        }
        let mut rhs: Vec<Complex<f64>> = (0..n * inputs)
            .map(|index| Complex::new(input[index / inputs + (index % inputs) * n], 0.0))
            .collect();
        for column in 0..n.saturating_sub(1) {
            let below = column + 1;
            if matrix[below * n + column].norm() > matrix[column * n + column].norm() {
                // Entries left of `column` are never read again.
                for entry in column..n {
                    matrix.swap(column * n + entry, below * n + entry);
                }
                for entry in 0..inputs {
                    rhs.swap(column * inputs + entry, below * inputs + entry);
                }
            }
            let pivot = matrix[column * n + column];
            if pivot.norm() == 0.0 {
                continue;
            }
            let factor = matrix[below * n + column] / pivot;
            if factor.norm() == 0.0 {
                continue;
            }
            for entry in column..n {
                let value = matrix[column * n + entry];
                matrix[below * n + entry] -= factor * value;
            }
            for entry in 0..inputs {
                let value = rhs[column * inputs + entry];
                rhs[below * inputs + entry] -= factor * value;
            }
        }
        // Back substitution on the upper-triangular M.
        for row in (0..n).rev() {
            let pivot = matrix[row * n + row];
            for entry in 0..inputs {
                let mut value = rhs[row * inputs + entry];
                for column in row + 1..n {
                    value -= matrix[row * n + column] * rhs[column * inputs + entry];
                }
                rhs[row * inputs + entry] = value / pivot;
            }
        }
        let output = self.output.as_slice();
        for row in 0..outputs {
            for entry in 0..inputs {
                let mut value = result[(row, entry)];
                for state in 0..n {
                    value += rhs[state * inputs + entry] * output[row + state * outputs];
                }
                result[(row, entry)] = value;
            }
        }
        result
    }
}

/// `count` frequencies spaced logarithmically from `low` to `high` (both included).
pub fn logarithmic_grid(low: f64, high: f64, count: usize) -> Vec<f64> {
    let count = count.max(2);
    let (log_low, log_high) = (low.ln(), high.ln());
    (0..count)
        .map(|index| (log_low + (log_high - log_low) * index as f64 / (count - 1) as f64).exp())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn matches_a_dense_solve() {
        // A coupled 3-state system against C (zI − Φ)⁻¹ Γ + D computed directly.
        let phi = DMatrix::from_row_slice(3, 3, &[0.9, 0.1, 0.0, -0.2, 0.8, 0.05, 0.01, 0.3, 0.5]);
        let system = DiscreteSystem {
            phi: phi.clone(),
            gamma: DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.5, 2.0, 0.0, 1.0]),
            c: DMatrix::from_row_slice(1, 3, &[1.0, -1.0, 3.0]),
            d: DMatrix::from_row_slice(1, 2, &[0.1, 0.0]),
        };
        let ts = 1e-3;
        let response = FrequencyResponse::new(&system, ts);
        for omega in [0.0, 10.0, 700.0, 3000.0] {
            let z = Complex::from_polar(1.0, omega * ts);
            let resolvent = (DMatrix::<Complex<f64>>::identity(3, 3) * z
                - phi.map(|value| Complex::new(value, 0.0)))
            .try_inverse()
            .expect("regular");
            let expected = system.c.map(|v| Complex::new(v, 0.0))
                * resolvent
                * system.gamma.map(|v| Complex::new(v, 0.0))
                + system.d.map(|v| Complex::new(v, 0.0));
            let got = response.at(omega);
            for (a, b) in got.iter().zip(expected.iter()) {
                assert_relative_eq!(a.re, b.re, epsilon = 1e-12);
                assert_relative_eq!(a.im, b.im, epsilon = 1e-12);
            }
        }
    }

    #[test]
    fn a_static_gain_and_the_grid() {
        let gain = DiscreteSystem {
            phi: DMatrix::zeros(0, 0),
            gamma: DMatrix::zeros(0, 1),
            c: DMatrix::zeros(1, 0),
            d: DMatrix::from_element(1, 1, 2.5),
        };
        assert_eq!(
            FrequencyResponse::new(&gain, 1e-3).siso(5.0),
            Complex::new(2.5, 0.0)
        );
        let grid = logarithmic_grid(1.0, 100.0, 3);
        assert_relative_eq!(grid[1], 10.0, max_relative = 1e-12);
    }
}
