//! Observer gains of the model observer, and the observability test they need.
//!
//! In: the discretised plant `(Φ, Γ, C, D)` of [`super::systems::model_observer_plant`] with a
//! single measurement row `C`. Out: the current-estimator gain `L` of ARCHITECTURE.md
//! ("Model observer"), whose error dynamics `e⁻[k+1] = Φ (I − L C) e⁻[k]` are checked stable
//! by the caller.
//!
//! * **Kalman.** `P` is the stabilising solution of the a-priori filter DARE
//!   `P = Φ P Φᵀ − Φ P Cᵀ (C P Cᵀ + R)⁻¹ C P Φᵀ + Q`, solved by the structure-preserving
//!   doubling algorithm (Chu, Fan & Lin 2005) applied to the dual control DARE
//!   (`A₀ = Φᵀ`, `G₀ = Cᵀ R⁻¹ C`, `H₀ = Q`):
//!
//!   ```text
//!   W_k = I + G_k H_k
//!   A_{k+1} = A_k W_k⁻¹ A_k
//!   G_{k+1} = G_k + A_k W_k⁻¹ G_k A_kᵀ
//!   H_{k+1} = H_k + A_kᵀ H_k W_k⁻¹ A_k   → P
//!   ```
//!
//!   It converges quadratically where plain Riccati iteration converges linearly with the
//!   closed-loop spectral radius, and it is a different algorithm from the runtime's, so the
//!   two agreeing is evidence for both. The result is accepted only if the DARE residual is
//!   small relative to `‖P‖`. Then `L = P Cᵀ (C P Cᵀ + R)⁻¹`.
//! * **Luenberger.** Single-output pole placement is unique: `K = Φ L` must give
//!   `eig(Φ − K C) = μ_j = e^{−p_j Ts}`. Ackermann's formula is applied to the shifted and
//!   scaled matrix `F = (Φ − I)/(Ts ω₀)` (with `ω₀` the geometric mean of the `p_j`), whose
//!   eigenvalues are of order one, instead of to `Φ`, whose eigenvalues all crowd near 1 and
//!   make the observability matrix of `Φ` numerically singular: with
//!   `O = [C; C F; …; C F^{n−1}]` and `r_j = (μ_j − 1)/(Ts ω₀)`,
//!   `K_F = Π_j (F − r_j I) O⁻¹ e_n` places `eig(F − K_F C) = r_j`, so `K = Ts ω₀ K_F` and
//!   `L = Φ⁻¹ K`. The placed poles are verified by an eigenvalue computation.
//! * **Observability.** The rank of the observability matrix of `F` (the same Krylov space as
//!   that of `Φ`, but well scaled) with each block row normalised, by singular values.

use nalgebra::{DMatrix, DVector};

/// Relative singular-value threshold below which a direction counts as unobservable.
pub const OBSERVABILITY_TOLERANCE: f64 = 1e-10;

/// The observability matrix of `F = (Φ − I)/Ts` with unit-norm rows.
fn scaled_observability_matrix(phi: &DMatrix<f64>, c: &DMatrix<f64>, scale: f64) -> DMatrix<f64> {
    let n = phi.nrows();
    let shifted = (phi - DMatrix::<f64>::identity(n, n)) / scale;
    let mut rows = DMatrix::<f64>::zeros(n * c.nrows(), n);
    let mut block = c.clone();
    for power in 0..n {
        for output in 0..c.nrows() {
            let norm = block.row(output).norm();
            let row = if norm > 0.0 {
                block.row(output) / norm
            } else {
                block.row(output).into_owned()
            };
            rows.row_mut(power * c.nrows() + output).copy_from(&row);
        }
        block = &block * &shifted;
    }
    rows
}

/// Numerical rank of the observability matrix and its smallest relative singular value.
pub fn observability(phi: &DMatrix<f64>, c: &DMatrix<f64>, sample_time: f64) -> (usize, f64) {
    let matrix = scaled_observability_matrix(phi, c, sample_time);
    // Singular values that cannot be computed (non-finite or not converging) see nothing.
    let Ok(singular_values) = plantc_dsl::numeric::singular_values(matrix) else {
        return (0, 0.0);
    };
    let largest = singular_values.max();
    if largest <= 0.0 {
        return (0, 0.0);
    }
    let rank = singular_values
        .iter()
        .filter(|&&value| value > OBSERVABILITY_TOLERANCE * largest)
        .count();
    (rank, singular_values.min() / largest)
}

/// Solves the a-priori filter DARE by structure-preserving doubling; `None` if it does not
/// converge to a symmetric solution with a small residual within 100 doublings.
pub fn solve_filter_dare(
    phi: &DMatrix<f64>,
    c: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: f64,
) -> Option<DMatrix<f64>> {
    let n = phi.nrows();
    let identity = DMatrix::<f64>::identity(n, n);
    let mut a = phi.transpose();
    let mut g = c.transpose() * c / r;
    let mut h = q.clone();
    for _ in 0..100 {
        let w = (&identity + &g * &h).lu();
        let w_inverse_a = w.solve(&a)?;
        let w_inverse_g = w.solve(&g)?;
        let a_next = &a * &w_inverse_a;
        let g_next = &g + &a * &w_inverse_g * a.transpose();
        let h_next = &h + a.transpose() * &h * &w_inverse_a;
        let change = (&h_next - &h).norm();
        let size = h_next.norm();
        a = a_next;
        g = (&g_next + g_next.transpose()) * 0.5;
        h = (&h_next + h_next.transpose()) * 0.5;
        if !size.is_finite() {
            return None;
        }
        if change <= 1e-15 * size {
            let residual = dare_residual(phi, c, q, r, &h);
            return (residual <= 1e-9 * h.norm().max(q.norm())).then_some(h);
        }
    }
    None
}

/// Frobenius norm of `Φ P Φᵀ − Φ P Cᵀ (C P Cᵀ + R)⁻¹ C P Φᵀ + Q − P`.
pub fn dare_residual(
    phi: &DMatrix<f64>,
    c: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: f64,
    p: &DMatrix<f64>,
) -> f64 {
    let innovation_variance = (c * p * c.transpose())[(0, 0)] + r;
    let cross = phi * p * c.transpose();
    let right_side =
        phi * p * phi.transpose() - &cross * cross.transpose() / innovation_variance + q;
    (right_side - p).norm()
}

/// The Kalman current-estimator gain `L = P Cᵀ (C P Cᵀ + R)⁻¹` for a single measurement.
pub fn kalman_gain(p: &DMatrix<f64>, c: &DMatrix<f64>, r: f64) -> DVector<f64> {
    let innovation_variance = (c * p * c.transpose())[(0, 0)] + r;
    (p * c.transpose()).column(0) / innovation_variance
}

/// Pole placement of the current estimator; `None` if the placement is singular or the
/// desired characteristic polynomial does not annihilate the closed-loop matrix (relative
/// residual above `1e-9`).
pub fn luenberger_gain(
    phi: &DMatrix<f64>,
    c: &DMatrix<f64>,
    discrete_poles: &[f64],
    sample_time: f64,
) -> Option<DVector<f64>> {
    let n = phi.nrows();
    if discrete_poles.len() != n || c.nrows() != 1 || n == 0 {
        return None;
    }
    let identity = DMatrix::<f64>::identity(n, n);
    let continuous_magnitudes: Vec<f64> = discrete_poles
        .iter()
        .map(|mu| -(mu.ln()) / sample_time)
        .collect();
    let log_mean = continuous_magnitudes.iter().map(|p| p.ln()).sum::<f64>() / n as f64;
    let reference_rate = log_mean.exp();
    let scale = sample_time * reference_rate;
    let shifted = (phi - &identity) / scale;
    let mut observability = DMatrix::<f64>::zeros(n, n);
    let mut row = c.clone();
    for power in 0..n {
        observability.row_mut(power).copy_from(&row);
        row = &row * &shifted;
    }
    let mut unit = DVector::<f64>::zeros(n);
    unit[n - 1] = 1.0;
    let solution = observability.lu().solve(&unit)?;
    let mut polynomial = identity.clone();
    for mu in discrete_poles {
        polynomial *= &shifted - &identity * ((mu - 1.0) / scale);
    }
    let gain_shifted = polynomial * solution;
    let gain_phi = &gain_shifted * scale;
    let gain = phi.clone().lu().solve(&gain_phi)?;
    // Verify by Cayley–Hamilton rather than by computed eigenvalues, which are inaccurate for
    // repeated poles: the desired polynomial must annihilate the closed-loop matrix.
    let closed_loop = &shifted - &gain_shifted * c;
    let mut annihilated = identity.clone();
    let mut bound = 1.0;
    let closed_loop_norm = closed_loop.norm();
    for mu in discrete_poles {
        let root = (mu - 1.0) / scale;
        annihilated *= &closed_loop - &identity * root;
        bound *= closed_loop_norm + root.abs();
    }
    let accurate = annihilated.norm() <= 1e-9 * bound;
    (accurate && gain.iter().all(|value| value.is_finite())).then_some(gain)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn oscillator(omega: f64, zeta: f64, ts: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -omega * omega, -2.0 * zeta * omega]);
        ((a * ts).exp(), DMatrix::from_row_slice(1, 2, &[1.0, 0.0]))
    }

    #[test]
    fn doubling_solves_the_scalar_dare_in_closed_form() {
        // Scalar: p = a² p − a² p² /(p + r) + q  ⇔  p² + (r − a² r − q) p − q r = 0.
        let (a, q, r) = (0.9_f64, 0.3_f64, 0.5_f64);
        let phi = DMatrix::from_element(1, 1, a);
        let c = DMatrix::from_element(1, 1, 1.0);
        let p = solve_filter_dare(&phi, &c, &DMatrix::from_element(1, 1, q), r).expect("converges");
        assert_relative_eq!(
            kalman_gain(&p, &c, r)[0],
            p[(0, 0)] / (p[(0, 0)] + r),
            max_relative = 1e-15
        );
        let b = r - a * a * r - q;
        let expected = (-b + (b * b + 4.0 * q * r).sqrt()) / 2.0;
        assert_relative_eq!(p[(0, 0)], expected, max_relative = 1e-13);
    }

    #[test]
    fn doubling_solution_stabilises_an_undamped_oscillator() {
        let (phi, c) = oscillator(300.0, 0.0, 1e-3);
        let q = DMatrix::from_row_slice(2, 2, &[1e-6, 0.0, 0.0, 1e-2]);
        let p = solve_filter_dare(&phi, &c, &q, 1e-4).expect("converges");
        assert!(dare_residual(&phi, &c, &q, 1e-4, &p) < 1e-12 * p.norm());
        let gain = kalman_gain(&p, &c, 1e-4);
        let error_dynamics = &phi * (DMatrix::identity(2, 2) - &gain * &c);
        for eigenvalue in error_dynamics.complex_eigenvalues().iter() {
            assert!(eigenvalue.norm() < 1.0);
        }
    }

    #[test]
    fn pole_placement_puts_the_error_poles_where_asked() {
        let ts = 1e-3;
        let (phi, c) = oscillator(200.0, 0.01, ts);
        let poles = [(-400.0_f64 * ts).exp(), (-500.0_f64 * ts).exp()];
        let gain = luenberger_gain(&phi, &c, &poles, ts).expect("placeable");
        let error_dynamics = &phi * (DMatrix::identity(2, 2) - &gain * &c);
        let mut achieved: Vec<f64> = error_dynamics
            .complex_eigenvalues()
            .iter()
            .map(|z| z.re)
            .collect();
        achieved.sort_by(f64::total_cmp);
        assert_relative_eq!(achieved[0], poles[1], max_relative = 1e-9);
        assert_relative_eq!(achieved[1], poles[0], max_relative = 1e-9);
    }

    #[test]
    fn an_unmeasured_decoupled_state_is_unobservable() {
        let phi = DMatrix::from_row_slice(2, 2, &[0.9, 0.0, 0.0, 0.8]);
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        assert_eq!(observability(&phi, &c, 1e-3).0, 1);
        let (phi, c) = oscillator(300.0, 0.1, 1e-3);
        assert_eq!(observability(&phi, &c, 1e-3).0, 2);
    }
    #[test]
    fn the_dare_residual_is_the_distance_from_a_solution() {
        // Scalar: residual = |a² p − a² p² c²/(c² p + r) + q − p| for any p.
        let (a, c, q, r, p) = (0.9_f64, 2.0_f64, 0.3_f64, 0.5_f64, 1.5_f64);
        let expected = (a * a * p - a * a * p * p * c * c / (c * c * p + r) + q - p).abs();
        let residual = dare_residual(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, c),
            &DMatrix::from_element(1, 1, q),
            r,
            &DMatrix::from_element(1, 1, p),
        );
        assert!(expected > 0.1, "a point far from the solution");
        assert_relative_eq!(residual, expected, max_relative = 1e-14);
    }

    #[test]
    fn without_process_noise_the_dare_solution_is_zero() {
        // Q = 0: P = 0 solves the DARE exactly (residual 0, accepted at equality).
        let (phi, c) = oscillator(300.0, 0.1, 1e-3);
        let p = solve_filter_dare(&phi, &c, &DMatrix::zeros(2, 2), 1e-4).expect("P = 0");
        assert_eq!(p, DMatrix::zeros(2, 2));
    }

    #[test]
    fn an_unseen_random_walk_has_no_steady_state_covariance() {
        // Φ = 1, C = 0, Q = 1: P doubles with every doubling step and never converges; after
        // 100 steps `P + Q − P` rounds to 0, so only the convergence test can refuse it.
        let one = DMatrix::from_element(1, 1, 1.0);
        let unseen = DMatrix::zeros(1, 1);
        assert_eq!(solve_filter_dare(&one, &unseen, &one, 1.0), None);
    }

    #[test]
    fn a_dare_without_a_symmetric_solution_is_rejected() {
        // An asymmetric Q: P is symmetric by construction, so the residual keeps Q's
        // antisymmetric part, ‖(Q − Qᵀ)/2‖ = 0.5·√2, far above 1e-9 ‖P‖.
        let (phi, c) = oscillator(300.0, 0.1, 1e-3);
        let q = DMatrix::from_row_slice(2, 2, &[1e-3, 1.0, 0.0, 1e-3]);
        assert_eq!(solve_filter_dare(&phi, &c, &q, 1e-2), None);
    }

    #[test]
    fn pole_placement_refuses_malformed_input() {
        let ts = 1e-3;
        let (phi, c) = oscillator(200.0, 0.01, ts);
        let poles = [(-400.0_f64 * ts).exp(), (-500.0_f64 * ts).exp()];
        assert_eq!(
            luenberger_gain(&phi, &c, &poles[..1], ts),
            None,
            "too few poles"
        );
        let two_rows = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.0]);
        assert_eq!(
            luenberger_gain(&phi, &two_rows, &poles, ts),
            None,
            "two outputs"
        );
        let empty = DMatrix::<f64>::zeros(0, 0);
        assert_eq!(
            luenberger_gain(&empty, &DMatrix::zeros(1, 0), &[], ts),
            None,
            "no state"
        );
        // An unobservable plant has no placement.
        let decoupled = DMatrix::from_row_slice(2, 2, &[0.9, 0.0, 0.0, 0.8]);
        let first = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        assert_eq!(luenberger_gain(&decoupled, &first, &poles, ts), None);
    }

    /// Three oscillators at 50, 150 and 270 rad/s, all measured through one sum.
    fn three_oscillators(ts: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let mut a = DMatrix::<f64>::zeros(6, 6);
        for (block, omega) in [50.0_f64, 150.0, 270.0].iter().enumerate() {
            a[(2 * block, 2 * block + 1)] = 1.0;
            a[(2 * block + 1, 2 * block)] = -omega * omega;
            a[(2 * block + 1, 2 * block + 1)] = -0.02 * omega;
        }
        let c = DMatrix::from_row_slice(1, 6, &[1.0, 0.0, 1.0, 0.0, 1.0, 0.0]);
        ((a * ts).exp(), c)
    }

    #[test]
    fn pole_placement_on_six_states_with_spread_poles() {
        // Poles from 100 to 2000 rad/s: the scaling by their geometric mean keeps Ackermann's
        // formula accurate where the raw observability matrix of Φ is nearly singular.
        let ts = 1e-3;
        let (phi, c) = three_oscillators(ts);
        let rates = [100.0_f64, 180.0, 320.0, 560.0, 1000.0, 2000.0];
        let poles: Vec<f64> = rates.iter().map(|rate| (-rate * ts).exp()).collect();
        let gain = luenberger_gain(&phi, &c, &poles, ts).expect("placeable");
        let error_dynamics = &phi * (DMatrix::identity(6, 6) - &gain * &c);
        let mut achieved: Vec<f64> = error_dynamics
            .complex_eigenvalues()
            .iter()
            .map(|z| {
                assert!(z.im.abs() < 1e-6, "a real pole: {z}");
                z.re
            })
            .collect();
        achieved.sort_by(f64::total_cmp);
        let mut wanted = poles.clone();
        wanted.sort_by(f64::total_cmp);
        for (got, want) in achieved.iter().zip(&wanted) {
            assert_relative_eq!(*got, *want, max_relative = 1e-6);
        }
    }

    #[test]
    fn the_dare_solution_scales_with_the_noise_levels() {
        // P(αQ, αR) = α P(Q, R): the stopping rule and the acceptance test are relative, so
        // very small and very large noise levels are solved as accurately as moderate ones.
        let (phi, c) = oscillator(300.0, 0.1, 1e-3);
        let q = DMatrix::from_row_slice(2, 2, &[1e-6, 0.0, 0.0, 1e-2]);
        let reference = solve_filter_dare(&phi, &c, &q, 1e-4).expect("converges");
        for alpha in [1e-8, 1e8] {
            let scaled =
                solve_filter_dare(&phi, &c, &(&q * alpha), 1e-4 * alpha).expect("converges");
            let error = (scaled / alpha - &reference).norm() / reference.norm();
            assert!(error < 1e-9, "α = {alpha:e}: relative error {error:e}");
        }
    }

    #[test]
    fn a_stationary_state_keeps_its_zero_row_in_the_observability_matrix() {
        // Φ = I: C F = 0, so the second row is zero and must stay zero (not 0/0).
        let phi = DMatrix::<f64>::identity(2, 2);
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        assert_eq!(observability(&phi, &c, 1e-3), (1, 0.0));
    }

    #[test]
    fn the_observability_threshold_is_relative_to_the_largest_singular_value() {
        // Φ = diag(1/2, 1/2 − δ/2), C = [1, 1]: the two unit rows of the observability matrix
        // meet at an angle δ/2, so σ_min/σ_max = δ/4 (σ_max = √2). δ = 3e-10 is below the
        // threshold of 1e-10 relative, δ = 6e-10 above it.
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
        for (delta, rank) in [(3e-10, 1), (6e-10, 2)] {
            let phi = DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 0.0, 0.5 - 0.5 * delta]);
            let (found, smallest) = observability(&phi, &c, 1e-3);
            assert_eq!(found, rank, "δ = {delta:e}");
            assert_relative_eq!(smallest, delta / 4.0, max_relative = 1e-4);
        }
    }

    #[test]
    fn every_output_row_enters_the_observability_matrix() {
        // Two outputs see the first two of three decoupled states: rank 2, and the third
        // state is not seen at all.
        let phi = DMatrix::from_row_slice(3, 3, &[0.9, 0.0, 0.0, 0.0, 0.8, 0.0, 0.0, 0.0, 0.7]);
        let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
        assert_eq!(observability(&phi, &c, 1e-3), (2, 0.0));
        let all = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 1.0, 0.0, 1.0, 0.0]);
        assert_eq!(observability(&phi, &all, 1e-3).0, 3);
        // An integrator (Φ = 1) measured directly by the second output: C F does not see it,
        // only the rows of power 0 do.
        let integrator = DMatrix::from_row_slice(2, 2, &[0.9, 0.0, 0.0, 1.0]);
        assert_eq!(
            observability(&integrator, &DMatrix::identity(2, 2), 1e-3).0,
            2
        );
    }

    #[test]
    fn six_crowded_modes_are_observable_through_one_sum() {
        // The eigenvalues of Φ all lie within 0.3 of 1 and the rows C Fᵏ grow by about
        // 270² per power: only the shift by I and the row normalisation keep rank 6.
        let (phi, c) = three_oscillators(1e-3);
        let (rank, smallest) = observability(&phi, &c, 1e-3);
        assert_eq!(rank, 6, "smallest relative singular value {smallest:e}");
    }
}
