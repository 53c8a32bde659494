//! Least squares with honest standard errors.
//!
//! # Linear fit
//! `y = X β + e` over `N` samples and `p` regressors. The columns of `X` are scaled to unit
//! norm and `X_s = U Σ Vᵀ` is decomposed by SVD; `β` comes from the pseudo-inverse. The
//! *condition number* `σ_max/σ_min` of the scaled regressor is reported: it does not depend on
//! the regressors' units. Above [`RANK_CONDITION`] the data do not separate the parameters
//! (the identification experiments give between 2 and 50; a free run at a single velocity
//! about 1e6), and the right singular vector of `σ_min` (unscaled) is the direction in
//! parameter space the data cannot see; the parameters with a large component in it are the
//! ones affected ([`FitError::RankDeficient`]).
//!
//! # Standard errors
//! Residuals of logged signals are neither white nor of constant variance: they are filtered
//! noise plus whatever the model misses, correlated over many samples. `σ²(XᵀX)⁻¹` would
//! then be far too optimistic. The covariance is the sandwich
//! `(XᵀX)⁻¹ S (XᵀX)⁻¹` with `S = Σ_b G_b G_bᵀ`, `G_b = Σ_{t ∈ b} x_t e_t` summed over
//! non-overlapping blocks `b` of `L` samples (batch means; `L = 1` is White's
//! heteroscedasticity-consistent estimator). `L` is four times the longest lag at which a
//! score `x_{t,i} e_t` is still correlated (autocorrelation above [`CORRELATION_FLOOR`],
//! probed at lags 1, 2, 4, …), at most `N/10`. The same estimator serves the output-error fit,
//! with the Jacobian of the residuals in place of `X` ([`sandwich`]).
//!
//! # Bounded decompositions
//! Every SVD here is [`plantc_dsl::numeric::svd`], with an iteration cap: a regressor with a
//! non-finite entry (a derived signal that overflowed) or one that does not converge is a
//! [`NumericalError`] ([`FitError::Numerical`]), reported as [`numerical_failure`], never a
//! hang.

use nalgebra::{DMatrix, DVector};
use plantc_dsl::numeric::{self, NumericalError};
use plantc_dsl::{Diagnostic, Span, codes};

use crate::Located;

/// Condition number of the scaled regressor beyond which a fit is rank deficient: a direction
/// in parameter space determined 10⁴ times worse than the best is not determined.
pub const RANK_CONDITION: f64 = 1e4;
/// Autocorrelation below which a score counts as uncorrelated at a lag.
pub const CORRELATION_FLOOR: f64 = 0.05;
/// Fewest blocks for which [`sandwich`] calls its standard errors reliable.
pub const MIN_BLOCKS: usize = 10;

/// A linear least-squares fit.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearFit {
    /// `β`.
    pub coefficients: Vec<f64>,
    /// Covariance of `β` (module docs).
    pub covariance: DMatrix<f64>,
    /// Square roots of the covariance's diagonal.
    pub standard_errors: Vec<f64>,
    /// RMS of `y − X β`.
    pub residual_rms: f64,
    /// RMS of `y`.
    pub target_rms: f64,
    /// Condition number of the column-scaled regressor.
    pub condition_number: f64,
    /// `y − X β`.
    pub residuals: Vec<f64>,
    /// Block length of the covariance estimate, samples.
    pub block_length: usize,
    /// Whether there were at least [`MIN_BLOCKS`] blocks.
    pub reliable: bool,
}

/// Why a linear fit failed.
#[derive(Debug, Clone, PartialEq)]
pub enum FitError {
    /// Fewer samples than parameters.
    TooFewSamples {
        /// Samples given.
        samples: usize,
        /// Parameters.
        parameters: usize,
    },
    /// The regressors are dependent; carries the unresolved direction and the indices of the
    /// parameters with a component above 0.1 in it.
    RankDeficient {
        /// Condition number found.
        condition_number: f64,
        /// Unit direction in parameter space the data do not determine.
        direction: Vec<f64>,
        /// Parameters affected.
        affected: Vec<usize>,
    },
    /// A decomposition of the regressors failed (a non-finite entry, or no convergence
    /// within [`numeric::iteration_limit`]).
    Numerical(NumericalError),
}

impl From<NumericalError> for FitError {
    fn from(error: NumericalError) -> Self {
        FitError::Numerical(error)
    }
}

/// The diagnostic (`E0814`) for a fit whose decomposition failed, located at `span` in log
/// `log`.
pub fn numerical_failure(log: usize, span: Span, error: &NumericalError) -> Located {
    Located::log(
        log,
        Diagnostic::error(
            codes::FIT_FAILED,
            format!("the fit cannot be computed: {error}"),
            span,
        )
        .with_label("in this log")
        .with_help("check the log's values: a signal derived from them (a velocity, a filtered current) is out of floating-point range"),
    )
}

/// How well a set of regressors determines its coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct Conditioning {
    /// Condition number of the column-scaled regressor.
    pub condition_number: f64,
    /// Unit direction along which the data say least, in the coefficients of the regressors
    /// scaled to unit norm (so it does not depend on their units).
    pub weakest_direction: Vec<f64>,
}

impl Conditioning {
    /// The parameters with a component above 0.1 in the weakest direction.
    pub fn affected(&self) -> Vec<usize> {
        (0..self.weakest_direction.len())
            .filter(|&i| self.weakest_direction[i].abs() > 0.1)
            .collect()
    }
}

fn conditioning_of(
    svd: &nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>,
    parameters: usize,
) -> Conditioning {
    let singular = &svd.singular_values;
    let largest = singular.max();
    let smallest = singular.min();
    let condition_number = if smallest > 0.0 {
        largest / smallest
    } else {
        f64::INFINITY
    };
    let index = singular
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(index, _)| index);
    let weakest_direction: Vec<f64> = svd
        .v_t
        .as_ref()
        .map(|v_t| (0..parameters).map(|i| v_t[(index, i)]).collect())
        .unwrap_or_else(|| vec![0.0; parameters]);
    Conditioning {
        condition_number,
        weakest_direction,
    }
}

/// The conditioning of `columns` (module docs), without fitting anything.
pub fn conditioning(columns: &[Vec<f64>]) -> Result<Conditioning, NumericalError> {
    let samples = columns.iter().map(Vec::len).min().unwrap_or(0);
    let norms = column_norms(columns);
    let scaled = DMatrix::from_fn(samples, columns.len(), |row, column| {
        columns[column][row] / norms[column]
    });
    Ok(conditioning_of(
        &numeric::svd(scaled, false, true)?,
        columns.len(),
    ))
}

fn column_norms(columns: &[Vec<f64>]) -> Vec<f64> {
    columns
        .iter()
        .map(|column| {
            let norm = column.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm > 0.0 && norm.is_finite() {
                norm
            } else {
                1.0
            }
        })
        .collect()
}

/// Fits `target ≈ Σ_i columns[i] β_i`. All slices must have the target's length.
pub fn least_squares(columns: &[Vec<f64>], target: &[f64]) -> Result<LinearFit, FitError> {
    let samples = target.len();
    let parameters = columns.len();
    if samples <= parameters || parameters == 0 {
        return Err(FitError::TooFewSamples {
            samples,
            parameters,
        });
    }
    let norms = column_norms(columns);
    let scaled = DMatrix::from_fn(samples, parameters, |row, column| {
        columns[column].get(row).copied().unwrap_or(0.0) / norms[column]
    });
    let svd = numeric::svd(scaled.clone(), true, true)?;
    let conditioning = conditioning_of(&svd, parameters);
    if conditioning.condition_number.is_nan() || conditioning.condition_number >= RANK_CONDITION {
        return Err(FitError::RankDeficient {
            condition_number: conditioning.condition_number,
            affected: conditioning.affected(),
            direction: conditioning.weakest_direction,
        });
    }
    let condition_number = conditioning.condition_number;
    let target_vector = DVector::from_column_slice(target);
    let solution = svd
        .solve(&target_vector, 0.0)
        .unwrap_or_else(|_| DVector::zeros(parameters));
    let coefficients: Vec<f64> = (0..parameters).map(|i| solution[i] / norms[i]).collect();
    let fitted = &scaled * &solution;
    let residuals: Vec<f64> = (0..samples).map(|t| target[t] - fitted[t]).collect();
    let (scaled_covariance, block_length, reliable) = sandwich(&scaled, &residuals)?;
    let covariance = DMatrix::from_fn(parameters, parameters, |i, j| {
        scaled_covariance[(i, j)] / (norms[i] * norms[j])
    });
    let standard_errors = (0..parameters)
        .map(|i| covariance[(i, i)].max(0.0).sqrt())
        .collect();
    Ok(LinearFit {
        coefficients,
        covariance,
        standard_errors,
        residual_rms: crate::signal::rms(&residuals),
        target_rms: crate::signal::rms(target),
        condition_number,
        residuals,
        block_length,
        reliable,
    })
}

/// The sandwich covariance `(DᵀD)⁻¹ S (DᵀD)⁻¹` of parameters whose residuals `residuals`
/// have the design (or Jacobian) `design` (module docs); also the block length and whether
/// there were enough blocks. A singular information matrix is inverted by its (bounded)
/// SVD's pseudo-inverse.
pub fn sandwich(
    design: &DMatrix<f64>,
    residuals: &[f64],
) -> Result<(DMatrix<f64>, usize, bool), NumericalError> {
    let (samples, parameters) = design.shape();
    let scores = |t: usize, i: usize| design[(t, i)] * residuals[t];
    let mut lag_limit = 0usize;
    for i in 0..parameters {
        let series: Vec<f64> = (0..samples).map(|t| scores(t, i)).collect();
        lag_limit = lag_limit.max(correlation_length(&series));
    }
    let block_length = (4 * lag_limit).clamp(1, (samples / 10).max(1));
    let mut middle = DMatrix::<f64>::zeros(parameters, parameters);
    let mut block = DVector::<f64>::zeros(parameters);
    let mut blocks = 0usize;
    for start in (0..samples).step_by(block_length) {
        block.fill(0.0);
        for t in start..(start + block_length).min(samples) {
            for i in 0..parameters {
                block[i] += scores(t, i);
            }
        }
        middle += &block * block.transpose();
        blocks += 1;
    }
    let correction = samples as f64 / (samples.saturating_sub(parameters)).max(1) as f64;
    let information = design.transpose() * design;
    let inverse = match information.clone().try_inverse() {
        Some(inverse) => inverse,
        None => numeric::svd(information, true, true)?
            .pseudo_inverse(1e-300)
            .unwrap_or_else(|_| DMatrix::zeros(parameters, parameters)),
    };
    let covariance = &inverse * middle * &inverse * correction;
    Ok((covariance, block_length, blocks >= MIN_BLOCKS))
}

/// The longest lag, probed at 1, 2, 4, …, at which `series` is still correlated above
/// [`CORRELATION_FLOOR`] (0 when it is white at lag 1).
fn correlation_length(series: &[f64]) -> usize {
    let length = series.len();
    let mean = crate::signal::mean(series);
    let variance: f64 = series.iter().map(|v| (v - mean).powi(2)).sum();
    if variance.is_nan() || variance <= 0.0 {
        return 0;
    }
    let mut longest = 0usize;
    let mut lag = 1usize;
    while lag < length / 4 {
        let covariance: f64 = (lag..length)
            .map(|t| (series[t] - mean) * (series[t - lag] - mean))
            .sum();
        if covariance / variance > CORRELATION_FLOOR {
            longest = lag;
        } else if lag > 2 * longest.max(1) {
            break;
        }
        lag *= 2;
    }
    longest
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(length: usize, seed: u64) -> Vec<f64> {
        // A deterministic, roughly Gaussian sequence (sum of uniforms from an LCG).
        let mut state = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (0..length)
            .map(|_| {
                let mut sum = 0.0;
                for _ in 0..12 {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    sum += (state >> 11) as f64 / (1u64 << 53) as f64;
                }
                sum - 6.0
            })
            .collect()
    }

    #[test]
    fn recovers_coefficients_and_white_noise_standard_errors() {
        let length = 20_000;
        let x: Vec<f64> = (0..length).map(|k| (k as f64 * 0.01).sin()).collect();
        let ones = vec![1.0; length];
        let e = noise(length, 3);
        let y: Vec<f64> = (0..length).map(|k| 2.0 * x[k] - 0.5 + 0.1 * e[k]).collect();
        let fit = least_squares(&[x.clone(), ones], &y).expect("fit");
        assert!((fit.coefficients[0] - 2.0).abs() < 5.0 * fit.standard_errors[0]);
        assert!((fit.coefficients[1] + 0.5).abs() < 5.0 * fit.standard_errors[1]);
        // White noise: σ/√(Σx²) = 0.1/√(N/2).
        let expected = 0.1 / (length as f64 / 2.0).sqrt();
        assert!(
            (fit.standard_errors[0] / expected - 1.0).abs() < 0.25,
            "{fit:?}"
        );
    }

    #[test]
    fn correlated_noise_widens_the_standard_error() {
        let length = 40_000;
        let x: Vec<f64> = (0..length).map(|k| (k as f64 * 0.003).sin()).collect();
        // Noise smoothed over about 200 samples.
        let white = noise(length, 5);
        let smooth =
            crate::signal::ZeroPhase::new(2.0 * std::f64::consts::PI / 0.2, 1e-3).apply(&white);
        let y: Vec<f64> = (0..length).map(|k| x[k] + smooth[k]).collect();
        let fit = least_squares(std::slice::from_ref(&x), &y).expect("fit");
        let naive = fit.residual_rms / x.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!(fit.block_length > 50, "{}", fit.block_length);
        assert!(
            fit.standard_errors[0] > 3.0 * naive,
            "{} vs {naive}",
            fit.standard_errors[0]
        );
    }

    #[test]
    fn dependent_regressors_name_the_affected_parameters() {
        let length = 1000;
        let a: Vec<f64> = (0..length).map(|k| (k as f64).sin()).collect();
        let b: Vec<f64> = (0..length).map(|k| (k as f64).cos()).collect();
        let c: Vec<f64> = (0..length).map(|k| 2.0 * a[k] - b[k]).collect();
        let y = a.clone();
        match least_squares(&[a, b, c], &y) {
            Err(FitError::RankDeficient { affected, .. }) => assert_eq!(affected, [0, 1, 2]),
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            least_squares(&[vec![1.0]], &[1.0]),
            Err(FitError::TooFewSamples { .. })
        ));
    }

    #[test]
    fn a_regressor_that_overflowed_is_an_error_not_a_hang() {
        // nalgebra's own SVD iterates forever on a NaN entry; the bounded one refuses it.
        let length = 100;
        let mut a: Vec<f64> = (0..length).map(|k| (k as f64).sin()).collect();
        a[37] = f64::NAN;
        let b: Vec<f64> = (0..length).map(|k| (k as f64).cos()).collect();
        let y = b.clone();
        let failure = |result: Result<(), FitError>| match result {
            Err(FitError::Numerical(error)) => error.failure,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            failure(least_squares(&[a.clone(), b.clone()], &y).map(drop)),
            numeric::Failure::NotFinite
        );
        assert_eq!(
            conditioning(&[a, b])
                .map(drop)
                .expect_err("not finite")
                .failure,
            numeric::Failure::NotFinite
        );
        // A singular information matrix goes through the bounded SVD's pseudo-inverse.
        let design = DMatrix::from_row_slice(4, 2, &[1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0]);
        let (covariance, ..) = sandwich(&design, &[0.1, -0.1, 0.2, -0.2]).expect("pseudo-inverse");
        assert!(covariance.iter().all(|value| value.is_finite()));
        let located = numerical_failure(
            0,
            Span::new(0, 4),
            &NumericalError {
                what: "singular values",
                size: (100, 2),
                failure: numeric::Failure::NotFinite,
            },
        );
        assert_eq!(located.diagnostic.code, codes::FIT_FAILED);
    }
}
