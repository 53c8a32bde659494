//! Numerical integration of ordinary differential equations `ẋ = f(t, x)`.
//!
//! In: anything implementing [`OdeSystem`] (a state vector of fixed length and its time
//! derivative). Out: the state advanced in time, in place.
//!
//! Two integrators, both generic over the system:
//!
//! * [`Rk4`]: the classical fixed-step fourth-order Runge–Kutta method,
//!   `x⁺ = x + h/6 (k₁ + 2k₂ + 2k₃ + k₄)` with `k₁ = f(t, x)`, `k₂ = f(t + h/2, x + h/2 k₁)`,
//!   `k₃ = f(t + h/2, x + h/2 k₂)`, `k₄ = f(t + h, x + h k₃)`. [`Rk4::advance`] splits one
//!   control period into `N` equal sub-steps; the simulator uses it with the controller's
//!   command held constant over the period (zero-order hold). Local error `O(h⁵)`, global
//!   `O(h⁴)`.
//! * [`DormandPrince`]: the adaptive embedded 5(4) pair of Dormand and Prince (the tableau of
//!   Hairer, Nørsett & Wanner, *Solving ODEs I*, table II.5.2), used as the reference. The
//!   step advances with the fifth-order solution (local extrapolation); the difference to the
//!   embedded fourth-order solution estimates the local error. The error norm is the RMS over
//!   components of `e_i / (atol + rtol · max(|x_i|, |x⁺_i|))`; a step is accepted when the
//!   norm is ≤ 1, and the next step is `h · clamp(0.9 · norm^(−1/5), 0.2, 5)` (never grown
//!   right after a rejection). The last stage of an accepted step is the first stage of the
//!   next (FSAL), so an accepted step costs six evaluations of `f`.
//!
//! Invariants: neither integrator allocates after construction (work vectors are kept in
//! the struct); both stop exactly at the requested end time; a non-finite derivative or a
//! step size collapse is reported as an [`IntegrationError`], never a panic.

use nalgebra::DVector;

/// A system of first-order ODEs `ẋ = f(t, x)` with a state of fixed dimension.
pub trait OdeSystem {
    /// Writes `f(time, state)` into `derivative` (same length as `state`).
    fn derivative(&self, time: f64, state: &DVector<f64>, derivative: &mut DVector<f64>);
}

/// Why an integration stopped early.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IntegrationError {
    /// The step size fell below the minimum before the error target was met, at this time.
    StepSizeTooSmall {
        /// Simulated time at which the integrator gave up, s.
        time: f64,
    },
    /// More steps than [`AdaptiveOptions::max_steps`] were needed.
    TooManySteps {
        /// Simulated time reached, s.
        time: f64,
    },
    /// The state or its derivative became NaN or infinite.
    NonFinite {
        /// Simulated time at which it happened, s.
        time: f64,
    },
}

impl std::fmt::Display for IntegrationError {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            IntegrationError::StepSizeTooSmall { time } => {
                write!(formatter, "integration step size collapsed at t = {time} s")
            }
            IntegrationError::TooManySteps { time } => {
                write!(
                    formatter,
                    "integration needed too many steps (stopped at t = {time} s)"
                )
            }
            IntegrationError::NonFinite { time } => {
                write!(formatter, "the state became non-finite at t = {time} s")
            }
        }
    }
}

impl std::error::Error for IntegrationError {}

/// Classical fixed-step fourth-order Runge–Kutta with preallocated work vectors.
#[derive(Debug, Clone)]
pub struct Rk4 {
    stage_1: DVector<f64>,
    stage_2: DVector<f64>,
    stage_3: DVector<f64>,
    stage_4: DVector<f64>,
    probe: DVector<f64>,
}

impl Rk4 {
    /// An integrator for states of length `dimension`.
    pub fn new(dimension: usize) -> Self {
        Rk4 {
            stage_1: DVector::zeros(dimension),
            stage_2: DVector::zeros(dimension),
            stage_3: DVector::zeros(dimension),
            stage_4: DVector::zeros(dimension),
            probe: DVector::zeros(dimension),
        }
    }

    /// One RK4 step of length `step` from `time`, updating `state` in place.
    pub fn step(
        &mut self,
        system: &impl OdeSystem,
        time: f64,
        state: &mut DVector<f64>,
        step: f64,
    ) {
        let half = 0.5 * step;
        system.derivative(time, state, &mut self.stage_1);
        self.probe.copy_from(state);
        self.probe.axpy(half, &self.stage_1, 1.0);
        system.derivative(time + half, &self.probe, &mut self.stage_2);
        self.probe.copy_from(state);
        self.probe.axpy(half, &self.stage_2, 1.0);
        system.derivative(time + half, &self.probe, &mut self.stage_3);
        self.probe.copy_from(state);
        self.probe.axpy(step, &self.stage_3, 1.0);
        system.derivative(time + step, &self.probe, &mut self.stage_4);
        let sixth = step / 6.0;
        state.axpy(sixth, &self.stage_1, 1.0);
        state.axpy(2.0 * sixth, &self.stage_2, 1.0);
        state.axpy(2.0 * sixth, &self.stage_3, 1.0);
        state.axpy(sixth, &self.stage_4, 1.0);
    }

    /// Advances `state` from `time` by `duration` in `substeps` equal RK4 steps
    /// (`substeps` = 0 is treated as 1). Returns an error if the state became non-finite.
    pub fn advance(
        &mut self,
        system: &impl OdeSystem,
        time: f64,
        state: &mut DVector<f64>,
        duration: f64,
        substeps: usize,
    ) -> Result<(), IntegrationError> {
        let substeps = substeps.max(1);
        let step = duration / substeps as f64;
        for index in 0..substeps {
            self.step(system, time + index as f64 * step, state, step);
        }
        if state.iter().all(|value| value.is_finite()) {
            Ok(())
        } else {
            Err(IntegrationError::NonFinite {
                time: time + duration,
            })
        }
    }
}

/// Tolerances and limits of the adaptive integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveOptions {
    /// Relative tolerance per component.
    pub relative_tolerance: f64,
    /// Absolute tolerance per component.
    pub absolute_tolerance: f64,
    /// Largest step allowed, s (`f64::INFINITY` for no limit).
    pub max_step: f64,
    /// Smallest step allowed before giving up, s.
    pub min_step: f64,
    /// Most steps (accepted + rejected) in one call of [`DormandPrince::integrate`].
    pub max_steps: usize,
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        AdaptiveOptions {
            relative_tolerance: 1e-10,
            absolute_tolerance: 1e-12,
            max_step: f64::INFINITY,
            min_step: 1e-14,
            max_steps: 10_000_000,
        }
    }
}

/// Counters of one adaptive integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AdaptiveStatistics {
    /// Accepted steps.
    pub accepted_steps: usize,
    /// Rejected steps.
    pub rejected_steps: usize,
    /// Evaluations of the derivative.
    pub evaluations: usize,
}

// Dormand–Prince 5(4) tableau (Hairer, Nørsett & Wanner, table II.5.2).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// Fifth-order weights; they are also the last row of A (FSAL).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Fifth-order minus fourth-order weights (the error estimate).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// Adaptive Dormand–Prince 5(4) integrator with preallocated work vectors.
#[derive(Debug, Clone)]
pub struct DormandPrince {
    options: AdaptiveOptions,
    stages: [DVector<f64>; 7],
    probe: DVector<f64>,
    candidate: DVector<f64>,
    /// Step size proposed for the next call, carried over so that consecutive calls (one per
    /// control period) do not restart from a guess.
    next_step: Option<f64>,
}

impl DormandPrince {
    /// An integrator for states of length `dimension` with the given tolerances.
    pub fn new(dimension: usize, options: AdaptiveOptions) -> Self {
        DormandPrince {
            options,
            stages: std::array::from_fn(|_| DVector::zeros(dimension)),
            probe: DVector::zeros(dimension),
            candidate: DVector::zeros(dimension),
            next_step: None,
        }
    }

    /// Integrates `state` from `start` to `end` (`end ≥ start`), stopping exactly at `end`.
    pub fn integrate(
        &mut self,
        system: &impl OdeSystem,
        start: f64,
        end: f64,
        state: &mut DVector<f64>,
    ) -> Result<AdaptiveStatistics, IntegrationError> {
        let mut statistics = AdaptiveStatistics::default();
        let span = end - start;
        if span <= 0.0 {
            return Ok(statistics);
        }
        let mut time = start;
        system.derivative(time, state, &mut self.stages[0]);
        statistics.evaluations += 1;
        let mut step = match self.next_step {
            Some(step) => step,
            None => self.initial_step(system, time, state, &mut statistics),
        }
        .min(self.options.max_step)
        .min(span);
        let mut just_rejected = false;
        loop {
            if statistics.accepted_steps + statistics.rejected_steps >= self.options.max_steps {
                return Err(IntegrationError::TooManySteps { time });
            }
            let remaining = end - time;
            // Land exactly on `end`; avoid a sliver step by stretching the last one a little.
            let last = step >= remaining * (1.0 - 1e-12) || remaining - step < 1e-3 * step;
            let this_step = if last { remaining } else { step };
            let error = self.try_step(system, time, state, this_step);
            statistics.evaluations += 6;
            if !error.is_finite() {
                if this_step <= self.options.min_step {
                    return Err(IntegrationError::NonFinite { time });
                }
                step = 0.2 * this_step;
                statistics.rejected_steps += 1;
                just_rejected = true;
                continue;
            }
            let factor = if error == 0.0 {
                5.0
            } else {
                (0.9 * error.powf(-0.2)).clamp(0.2, 5.0)
            };
            if error <= 1.0 {
                statistics.accepted_steps += 1;
                state.copy_from(&self.candidate);
                // FSAL: the seventh stage was evaluated at the new point.
                let (first, rest) = self.stages.split_at_mut(1);
                first[0].copy_from(&rest[5]);
                time = if last { end } else { time + this_step };
                let grown = if just_rejected {
                    this_step.min(this_step * factor)
                } else {
                    this_step * factor
                };
                just_rejected = false;
                if last {
                    // Remember the step the controller wanted, not the shortened last one.
                    self.next_step = Some(
                        if this_step < step { step } else { grown }.min(self.options.max_step),
                    );
                    return Ok(statistics);
                }
                step = grown.min(self.options.max_step);
            } else {
                statistics.rejected_steps += 1;
                just_rejected = true;
                step = this_step * factor;
                if step < self.options.min_step {
                    return Err(IntegrationError::StepSizeTooSmall { time });
                }
            }
        }
    }

    /// Computes the stages of one step of length `step` from `(time, state)` with
    /// `stages[0] = f(time, state)` already set; leaves the fifth-order solution in
    /// `candidate` and returns the scaled RMS error norm.
    fn try_step(
        &mut self,
        system: &impl OdeSystem,
        time: f64,
        state: &DVector<f64>,
        step: f64,
    ) -> f64 {
        let rows: [(f64, &[f64]); 6] = [
            (C2, &[A21]),
            (C3, &[A31, A32]),
            (C4, &[A41, A42, A43]),
            (C5, &[A51, A52, A53, A54]),
            (1.0, &[A61, A62, A63, A64, A65]),
            (1.0, &[B1, 0.0, B3, B4, B5, B6]),
        ];
        for (stage_index, (node, coefficients)) in rows.iter().enumerate() {
            self.probe.copy_from(state);
            for (index, coefficient) in coefficients.iter().enumerate() {
                if *coefficient != 0.0 {
                    self.probe
                        .axpy(step * coefficient, &self.stages[index], 1.0);
                }
            }
            let (_, todo) = self.stages.split_at_mut(stage_index + 1);
            system.derivative(time + node * step, &self.probe, &mut todo[0]);
            if stage_index == 5 {
                // The probe of the last stage is the fifth-order solution itself.
                self.candidate.copy_from(&self.probe);
            }
        }
        let errors = [E1, 0.0, E3, E4, E5, E6, E7];
        let mut sum_of_squares = 0.0;
        for component in 0..state.len() {
            let mut local_error = 0.0;
            for (stage, weight) in self.stages.iter().zip(errors) {
                local_error += weight * stage[component];
            }
            local_error *= step;
            let scale = self.options.absolute_tolerance
                + self.options.relative_tolerance
                    * state[component].abs().max(self.candidate[component].abs());
            let ratio = local_error / scale;
            sum_of_squares += ratio * ratio;
        }
        if state.is_empty() {
            return 0.0;
        }
        let norm = (sum_of_squares / state.len() as f64).sqrt();
        if self.candidate.iter().all(|value| value.is_finite()) {
            norm
        } else {
            f64::NAN
        }
    }

    /// Hairer's starting-step heuristic (*Solving ODEs I*, §II.4): a step for which an
    /// explicit Euler step changes the state by about 1 % of its scale, refined by one more
    /// derivative evaluation.
    fn initial_step(
        &mut self,
        system: &impl OdeSystem,
        time: f64,
        state: &DVector<f64>,
        statistics: &mut AdaptiveStatistics,
    ) -> f64 {
        let options = self.options;
        let scale =
            |value: f64| options.absolute_tolerance + options.relative_tolerance * value.abs();
        let rms = |vector: &DVector<f64>, reference: &DVector<f64>| {
            let sum: f64 = vector
                .iter()
                .zip(reference.iter())
                .map(|(value, reference)| (value / scale(*reference)).powi(2))
                .sum();
            (sum / vector.len().max(1) as f64).sqrt()
        };
        let state_norm = rms(state, state);
        let derivative_norm = rms(&self.stages[0], state);
        let first_guess = if state_norm < 1e-5 || derivative_norm < 1e-5 {
            1e-6
        } else {
            0.01 * state_norm / derivative_norm
        };
        self.probe.copy_from(state);
        self.probe.axpy(first_guess, &self.stages[0], 1.0);
        system.derivative(time + first_guess, &self.probe, &mut self.stages[1]);
        statistics.evaluations += 1;
        self.candidate.copy_from(&self.stages[1]);
        self.candidate.axpy(-1.0, &self.stages[0], 1.0);
        let second_derivative_norm = rms(&self.candidate, state) / first_guess;
        let largest = derivative_norm.max(second_derivative_norm);
        let second_guess = if largest <= 1e-15 {
            (first_guess * 1e-3).max(1e-6)
        } else {
            (0.01 / largest).powf(0.2)
        };
        (100.0 * first_guess)
            .min(second_guess)
            .max(options.min_step)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `ẋ = λ x`.
    struct Exponential(f64);

    impl OdeSystem for Exponential {
        fn derivative(&self, _time: f64, state: &DVector<f64>, derivative: &mut DVector<f64>) {
            derivative.copy_from(&(state * self.0));
        }
    }

    /// Harmonic oscillator `ẍ = −ω² x`.
    struct Oscillator(f64);

    impl OdeSystem for Oscillator {
        fn derivative(&self, _time: f64, state: &DVector<f64>, derivative: &mut DVector<f64>) {
            derivative[0] = state[1];
            derivative[1] = -self.0 * self.0 * state[0];
        }
    }

    #[test]
    fn rk4_is_fourth_order() {
        let system = Exponential(-1.0);
        let error_with = |substeps: usize| {
            let mut state = DVector::from_element(1, 1.0);
            let mut integrator = Rk4::new(1);
            integrator
                .advance(&system, 0.0, &mut state, 1.0, substeps)
                .expect("finite");
            (state[0] - (-1.0f64).exp()).abs()
        };
        // Halving h divides a fourth-order global error by about 2⁴ = 16 (exactly so only
        // as h → 0, hence the observed order is checked to ±0.1).
        let observed_order = (error_with(20) / error_with(40)).log2();
        assert!(
            (observed_order - 4.0).abs() < 0.1,
            "observed order {observed_order}"
        );
    }

    #[test]
    fn dormand_prince_meets_its_tolerance_and_lands_on_the_end() {
        let system = Oscillator(3.0);
        let options = AdaptiveOptions {
            relative_tolerance: 1e-9,
            absolute_tolerance: 1e-12,
            ..Default::default()
        };
        let mut integrator = DormandPrince::new(2, options);
        let mut state = DVector::from_vec(vec![1.0, 0.0]);
        let statistics = integrator
            .integrate(&system, 0.0, 2.5, &mut state)
            .expect("integrates");
        assert!((state[0] - (7.5f64).cos()).abs() < 1e-7, "{}", state[0]);
        assert!(
            (state[1] + 3.0 * (7.5f64).sin()).abs() < 3e-7,
            "{}",
            state[1]
        );
        assert!(statistics.accepted_steps > 10);
        // A second call continues from the remembered step size.
        let statistics = integrator
            .integrate(&system, 2.5, 2.5 + 1e-3, &mut state)
            .expect("integrates");
        assert_eq!(statistics.accepted_steps, 1);
    }

    #[test]
    fn tighter_tolerance_gives_smaller_error() {
        let system = Oscillator(1.0);
        let error_at = |tolerance: f64| {
            let options = AdaptiveOptions {
                relative_tolerance: tolerance,
                absolute_tolerance: tolerance * 1e-3,
                ..Default::default()
            };
            let mut integrator = DormandPrince::new(2, options);
            let mut state = DVector::from_vec(vec![1.0, 0.0]);
            integrator
                .integrate(&system, 0.0, 10.0, &mut state)
                .expect("integrates");
            (state[0] - 10.0f64.cos()).abs()
        };
        assert!(error_at(1e-10) < error_at(1e-6) / 100.0);
    }

    #[test]
    fn blow_up_is_reported_not_panicked() {
        struct Blowup;
        impl OdeSystem for Blowup {
            fn derivative(&self, _time: f64, state: &DVector<f64>, derivative: &mut DVector<f64>) {
                derivative[0] = state[0] * state[0];
            }
        }
        let mut state = DVector::from_element(1, 1.0);
        // x = 1/(1 − t) explodes at t = 1.
        let result = DormandPrince::new(1, AdaptiveOptions::default())
            .integrate(&Blowup, 0.0, 2.0, &mut state);
        assert!(result.is_err(), "{result:?}");
    }
}
