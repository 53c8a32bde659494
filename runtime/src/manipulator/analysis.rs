//! Least-squares fits for the manipulator scenarios' summaries (the plain figures — RMS,
//! correlation, step response — are in [`crate::metrics`]).
//!
//! In: equally long slices of samples. Out: a fit, or `None` instead of a panic on empty or
//! degenerate input.
//!
//! Sinusoid fit (docs/THEORY.md §11): at constant joint velocity the disturbance is
//! `τ(q) = A cos(q + φ) + f` `= a cos q + b sin q + f` with `a = A cos φ`, `b = −A sin φ`, so
//! a linear least-squares fit on the regressors `[cos q, sin q, 1]` gives
//! `A = √(a² + b²)`, `φ = atan2(−b, a)` and the friction `f`.

use nalgebra::{DMatrix, DVector};

/// Linear least squares `min ‖X β − y‖` via SVD; `None` if the data are empty or the
/// regressors are rank-deficient.
pub fn least_squares(regressors: &[Vec<f64>], targets: &[f64]) -> Option<Vec<f64>> {
    let n_columns = regressors.first()?.len();
    if regressors.len() < n_columns || regressors.len() != targets.len() {
        return None;
    }
    let design = DMatrix::from_fn(regressors.len(), n_columns, |row, column| {
        regressors[row][column]
    });
    let svd = design.svd(true, true);
    let largest = svd.singular_values.max();
    if svd.singular_values.min() <= largest * 1e-10 {
        return None;
    }
    svd.solve(&DVector::from_column_slice(targets), 0.0)
        .ok()
        .map(|solution| solution.iter().copied().collect())
}

/// `a cos q + b sin q + f` fitted to samples, with the amplitude/phase form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinusoidFit {
    /// Coefficient `a` of `cos q`.
    pub cosine: f64,
    /// Coefficient `b` of `sin q`.
    pub sine: f64,
    /// Constant `f`.
    pub offset: f64,
    /// `A = √(a² + b²)`.
    pub amplitude: f64,
    /// `φ = atan2(−b, a)`, rad.
    pub phase: f64,
}

/// Fits `[cos q, sin q, 1]`; `None` if the angles do not span enough of a turn to separate
/// the three regressors.
pub fn fit_sinusoid_with_offset(angles: &[f64], values: &[f64]) -> Option<SinusoidFit> {
    let regressors: Vec<Vec<f64>> = angles.iter().map(|q| vec![q.cos(), q.sin(), 1.0]).collect();
    let solution = least_squares(&regressors, values)?;
    let (cosine, sine, offset) = (solution[0], solution[1], solution[2]);
    Some(SinusoidFit {
        cosine,
        sine,
        offset,
        amplitude: cosine.hypot(sine),
        phase: (-sine).atan2(cosine),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sinusoid_fit_recovers_amplitude_phase_and_offset() {
        let angles: Vec<f64> = (0..200).map(|k| -2.5 + 0.025 * k as f64).collect();
        let values: Vec<f64> = angles.iter().map(|q| 3.0 * (q + 0.4).cos() + 0.7).collect();
        let fit = fit_sinusoid_with_offset(&angles, &values).expect("well posed");
        assert!((fit.amplitude - 3.0).abs() < 1e-10);
        assert!((fit.phase - 0.4).abs() < 1e-10);
        assert!((fit.offset - 0.7).abs() < 1e-10);
    }

    #[test]
    fn degenerate_inputs_give_none() {
        assert!(fit_sinusoid_with_offset(&[0.1; 10], &[1.0; 10]).is_none());
        assert!(fit_sinusoid_with_offset(&[], &[]).is_none());
    }
}
