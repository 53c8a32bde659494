//! Summary figures computed from recorded signals, for every scenario of either plant kind.
//!
//! In: equally sampled signals (slices of the same length) and, for the windowed figures,
//! their sample times. Out: RMS, maximum and mean errors, Pearson correlation, settling time,
//! overshoot and steady-state error.
//!
//! Definitions (the windowed figures over samples with `time ≥ from`):
//! * RMS error `√(mean((ŷ − y)²))`, max error `max |ŷ − y|`, mean error `mean(ŷ − y)`.
//! * For a step of the reference from `r₀` to `r₁` at `t_step` with response `y` and a band
//!   `b` (0.02 for the usual 2 % settling time): settling time: the first time after
//!   `t_step` from which `|y − r₁| ≤ b |r₁ − r₀|` holds to the end of the record, minus
//!   `t_step`; overshoot: `max(0, max_t (y − r₁)·sign(r₁ − r₀)) / |r₁ − r₀|` in percent;
//!   steady-state error: mean of `r₁ − y` over the last 10 % of the record.
//!
//! The plain figures return `NaN` (RMS, correlation) or 0 (maximum) on empty input instead of
//! panicking; the windowed ones 0.

/// RMS and maximum of `estimate − truth` over samples whose time is at least `from`.
pub fn error_statistics(time: &[f64], estimate: &[f64], truth: &[f64], from: f64) -> (f64, f64) {
    let mut sum_of_squares = 0.0;
    let mut largest: f64 = 0.0;
    let mut count = 0usize;
    for ((t, e), y) in time.iter().zip(estimate).zip(truth) {
        if *t >= from {
            let error = e - y;
            sum_of_squares += error * error;
            largest = largest.max(error.abs());
            count += 1;
        }
    }
    if count == 0 {
        return (0.0, 0.0);
    }
    ((sum_of_squares / count as f64).sqrt(), largest)
}

/// Mean of `estimate − truth` over samples whose time is at least `from` (zero without any).
pub fn mean_error(time: &[f64], estimate: &[f64], truth: &[f64], from: f64) -> f64 {
    let (sum, count) = time
        .iter()
        .zip(estimate)
        .zip(truth)
        .filter(|((t, _), _)| **t >= from)
        .fold((0.0, 0usize), |(sum, count), ((_, e), y)| {
            (sum + e - y, count + 1)
        });
    if count == 0 { 0.0 } else { sum / count as f64 }
}

/// RMS of `signal` over samples whose time is at least `from`.
pub fn rms_since(time: &[f64], signal: &[f64], from: f64) -> f64 {
    let zeros = vec![0.0; signal.len()];
    error_statistics(time, signal, &zeros, from).0
}

/// Root mean square; `NaN` when empty.
pub fn rms(values: &[f64]) -> f64 {
    (values.iter().map(|value| value * value).sum::<f64>() / values.len() as f64).sqrt()
}

/// RMS of `estimate − truth`; `NaN` when empty.
pub fn rms_error(estimate: &[f64], truth: &[f64]) -> f64 {
    let differences: Vec<f64> = estimate.iter().zip(truth).map(|(e, t)| e - t).collect();
    rms(&differences)
}

/// Largest `|estimate − truth|`; 0 when empty.
pub fn max_abs_error(estimate: &[f64], truth: &[f64]) -> f64 {
    estimate
        .iter()
        .zip(truth)
        .map(|(e, t)| (e - t).abs())
        .fold(0.0, f64::max)
}

/// Pearson correlation; `NaN` when either series is empty or constant.
pub fn correlation(first: &[f64], second: &[f64]) -> f64 {
    let count = first.len().min(second.len());
    if count == 0 {
        return f64::NAN;
    }
    let mean = |values: &[f64]| values[..count].iter().sum::<f64>() / count as f64;
    let (mean_first, mean_second) = (mean(first), mean(second));
    let mut covariance = 0.0;
    let mut variance_first = 0.0;
    let mut variance_second = 0.0;
    for (a, b) in first[..count].iter().zip(&second[..count]) {
        covariance += (a - mean_first) * (b - mean_second);
        variance_first += (a - mean_first).powi(2);
        variance_second += (b - mean_second).powi(2);
    }
    covariance / (variance_first * variance_second).sqrt()
}

/// Step-response figures of `response` to a step from `initial` to `target` at `step_time`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepResponse {
    /// Settling time after the step into the band, s; `None` if the record ends unsettled.
    pub settling_time: Option<f64>,
    /// Overshoot, percent of the step size.
    pub overshoot_percent: f64,
    /// Mean `target − response` over the last 10 % of the record.
    pub steady_state_error: f64,
}

/// Analyses a step response with the settling band `band` (a fraction of the step; see the
/// module docs for the definitions).
pub fn step_response(
    time: &[f64],
    response: &[f64],
    (initial, target): (f64, f64),
    step_time: f64,
    band: f64,
) -> StepResponse {
    let size = target - initial;
    let band = band * size.abs();
    let direction = size.signum();
    let mut settled_since: Option<f64> = None;
    let mut peak_excess: f64 = 0.0;
    for (t, y) in time.iter().zip(response) {
        if *t < step_time {
            continue;
        }
        peak_excess = peak_excess.max((y - target) * direction);
        if (y - target).abs() <= band {
            settled_since.get_or_insert(*t);
        } else {
            settled_since = None;
        }
    }
    let tail_start = time.len() - time.len() / 10;
    let tail = &response[tail_start.min(response.len())..];
    let steady_state_error = if tail.is_empty() {
        0.0
    } else {
        tail.iter().map(|y| target - y).sum::<f64>() / tail.len() as f64
    };
    StepResponse {
        settling_time: settled_since.map(|since| since - step_time),
        overshoot_percent: if size == 0.0 {
            0.0
        } else {
            100.0 * peak_excess / size.abs()
        },
        steady_state_error,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_order_step_settles_at_four_time_constants() {
        let time: Vec<f64> = (0..10_000).map(|k| k as f64 * 1e-3).collect();
        let response: Vec<f64> = time
            .iter()
            .map(|t| {
                if *t < 1.0 {
                    0.0
                } else {
                    2.0 * (1.0 - (-(t - 1.0) / 0.5).exp())
                }
            })
            .collect();
        let figures = step_response(&time, &response, (0.0, 2.0), 1.0, 0.02);
        // e^{−t/τ} = 0.02 at t = τ ln 50 = 1.956 s.
        let settling = figures.settling_time.expect("settles");
        assert!((settling - 0.5 * 50f64.ln()).abs() < 2e-3, "{settling}");
        assert_eq!(figures.overshoot_percent, 0.0);
        assert!(figures.steady_state_error.abs() < 1e-4);
    }

    #[test]
    fn overshoot_and_unsettled_response() {
        let time = [0.0, 1.0, 2.0, 3.0];
        let figures = step_response(&time, &[0.0, 1.5, 0.9, 1.1], (0.0, 1.0), 0.0, 0.02);
        assert!((figures.overshoot_percent - 50.0).abs() < 1e-12);
        assert_eq!(figures.settling_time, None);
        let (rms_error, max_error) =
            error_statistics(&time, &[1.0, 1.0, 1.0, 1.0], &[0.0, 0.0, 3.0, 1.0], 1.0);
        assert!((rms_error - (5.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(max_error, 2.0);
        let mean = mean_error(&time, &[1.0, 1.0, 1.0, 1.0], &[0.0, 0.0, 3.0, 1.0], 1.0);
        assert!((mean - (-1.0 / 3.0)).abs() < 1e-15);
    }

    #[test]
    fn degenerate_inputs_give_nan_and_correlation_is_pearsons() {
        assert!(correlation(&[1.0, 1.0], &[2.0, 3.0]).is_nan());
        assert!(rms(&[]).is_nan());
        assert_eq!(max_abs_error(&[], &[]), 0.0);
        assert!((correlation(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.5]) - 0.9986).abs() < 1e-3);
    }

    #[test]
    fn a_wider_band_settles_earlier() {
        let time: Vec<f64> = (0..10).map(f64::from).collect();
        let values = [0.0, 0.5, 1.2, 1.05, 0.99, 1.0, 1.0, 1.0, 1.0, 1.0];
        let two_percent = step_response(&time, &values, (0.0, 1.0), 0.0, 0.02);
        assert_eq!(two_percent.settling_time, Some(4.0));
        assert!((two_percent.overshoot_percent - 20.0).abs() < 1e-12);
        let ten_percent = step_response(&time, &values, (0.0, 1.0), 0.0, 0.1);
        assert_eq!(ten_percent.settling_time, Some(3.0));
    }
}
