//! Sensorless PID with disturbance compensation (docs/THEORY.md §6), ARCHITECTURE.md form.
//!
//! In: gains `k_p, k_i, k_d` (A/rad, A/(rad·s), A·s/rad), derivative bandwidth `g_d`, the
//! nominal torque constant `k_to`, the current limit; per step the reference `r`, the
//! estimate `θ̂` of the target mass and the disturbance estimate `d̂`.
//! Out: the saturated current command `i_ref` (A).
//!
//! Per step `k`:
//!
//! ```text
//! e = r − θ̂
//! ė = −g_d (θ̂ − z)                      z: state of ż = g_d (θ̂ − z), i.e. z = LPF(θ̂)
//! u = k_p e + k_i I + k_d ė + d̂ / k_to
//! i_ref = clamp(u, −i_max, i_max)
//! I ← I + Ts e   unless i_ref ≠ u and e has the sign of u      (conditional integration)
//! ```
//!
//! The derivative acts on the estimate, not on the error, so a reference step gives no kick;
//! `−g_d(θ̂ − z) = −(s g_d/(s + g_d)) θ̂` is the filtered derivative of `−θ̂`. The filter is the
//! block `ż = g_d(θ̂ − z)`, `ė = g_d z − g_d θ̂`, discretised like every other block
//! ([`super::lti`]): under ZOH `z[k+1] = a z[k] + (1 − a) θ̂[k]`, `a = e^{−g_d Ts}`, and the
//! output is exactly `−g_d(θ̂ − z)`.
//!
//! Bumpless start: on the first step after `new`/`reset` the filter state is set so that the
//! derivative output is zero for the current `θ̂` (under ZOH: `z = θ̂`), so a controller
//! switched on with a non-zero estimate does not see a derivative spike.

use nalgebra::{DMatrix, DVector};
use plantc_dsl::ir::{self, Discretization};

use super::lti::{ContinuousSystem, DiscreteSystem, LtiError};

/// The PID's internal signals of the last step, for traces.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PidSignals {
    /// Error `e`, rad.
    pub error: f64,
    /// Filtered error derivative `ė`, rad/s.
    pub error_rate: f64,
    /// Integral `I` used in this step, rad·s.
    pub integral: f64,
    /// Unsaturated command `u`, A.
    pub unsaturated: f64,
    /// Saturated command `i_ref`, A.
    pub command: f64,
}

/// The sensorless PID.
#[derive(Debug, Clone)]
pub struct SensorlessPid {
    parameters: ir::Pid,
    derivative_filter: DiscreteSystem,
    nominal_torque_constant: f64,
    current_limit: f64,
    sample_time: f64,
    integral: f64,
    started: bool,
}

impl SensorlessPid {
    /// Builds the controller.
    pub fn new(
        parameters: &ir::Pid,
        nominal_torque_constant: f64,
        current_limit: f64,
        sample_time: f64,
        method: Discretization,
    ) -> Result<Self, LtiError> {
        let g = parameters.derivative_bandwidth;
        let derivative_filter = ContinuousSystem::new(
            DMatrix::from_element(1, 1, -g),
            DMatrix::from_element(1, 1, g),
            DMatrix::from_element(1, 1, g),
            DMatrix::from_element(1, 1, -g),
        )?
        .discretize(sample_time, method)?;
        Ok(SensorlessPid {
            parameters: parameters.clone(),
            derivative_filter,
            nominal_torque_constant,
            current_limit,
            sample_time,
            integral: 0.0,
            started: false,
        })
    }

    /// Back to the state after `new`.
    pub fn reset(&mut self) {
        self.derivative_filter.reset();
        self.integral = 0.0;
        self.started = false;
    }

    /// One step; returns `i_ref` and the internal signals.
    pub fn step(&mut self, reference: f64, estimate: f64, disturbance: f64) -> PidSignals {
        let input = DVector::from_element(1, estimate);
        if !self.started {
            // Output C'z + D'θ̂ = 0  ⇔  z = −D'θ̂ / C'.
            let c = self.derivative_filter.c[(0, 0)];
            let d = self.derivative_filter.d[(0, 0)];
            self.derivative_filter
                .set_state(&DVector::from_element(1, -d * estimate / c));
            self.started = true;
        }
        let error_rate = self.derivative_filter.step(&input)[0];
        let error = reference - estimate;
        let parameters = &self.parameters;
        let integral = self.integral;
        let unsaturated = parameters.kp * error
            + parameters.ki * integral
            + parameters.kd * error_rate
            + disturbance / self.nominal_torque_constant;
        let command = unsaturated.clamp(-self.current_limit, self.current_limit);
        let saturated = command != unsaturated;
        let winding_up = saturated && error * unsaturated > 0.0;
        if !winding_up {
            self.integral += self.sample_time * error;
        }
        PidSignals {
            error,
            error_rate,
            integral,
            unsaturated,
            command,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pid(kp: f64, ki: f64, kd: f64) -> ir::Pid {
        ir::Pid {
            target: ir::MassId(0),
            estimator: ir::PositionEstimator::Model,
            kp,
            ki,
            kd,
            derivative_bandwidth: 100.0,
            specification: None,
        }
    }

    #[test]
    fn bumpless_start_and_filtered_derivative() {
        let mut controller =
            SensorlessPid::new(&pid(0.0, 0.0, 1.0), 1.0, 10.0, 1e-3, Discretization::Zoh)
                .expect("pid");
        // Start at a non-zero estimate: no derivative kick.
        assert_eq!(controller.step(0.0, 0.5, 0.0).error_rate, 0.0);
        // A ramp θ̂ = 0.5 + t: ė → −1 with the filter's lag.
        let mut rate = 0.0;
        for k in 1..2000 {
            rate = controller.step(0.0, 0.5 + k as f64 * 1e-3, 0.0).error_rate;
        }
        // Discrete steady state of the ZOH filter on a ramp: −g Ts/(1 − e^{−g Ts}) · slope.
        let expected = -0.1 / (1.0 - (-0.1f64).exp());
        assert!((rate - expected).abs() < 1e-9, "{rate} vs {expected}");
    }

    #[test]
    fn bumpless_start_and_filtered_derivative_under_tustin() {
        let mut controller =
            SensorlessPid::new(&pid(0.0, 0.0, 1.0), 1.0, 10.0, 1e-3, Discretization::Tustin)
                .expect("pid");
        // The bilinear filter has a feedthrough D' = −g/(1 + g Ts/2), so the start must set
        // the state to make C' z + D' θ̂ vanish, not merely z = 0: no derivative kick.
        let start = controller.step(0.0, 0.5, 0.0).error_rate;
        assert!(start.abs() < 1e-12, "derivative kick {start}");
        // On a ramp the bilinear filtered derivative settles on exactly −slope: with
        // s = (2/Ts)(z − 1)/(z + 1), H(z)/(z − 1) → −1/Ts at z = 1, times the ramp's Ts·slope.
        let mut rate = 0.0;
        for k in 1..2000 {
            rate = controller.step(0.0, 0.5 + k as f64 * 1e-3, 0.0).error_rate;
        }
        assert!((rate + 1.0).abs() < 1e-9, "{rate}");
        // `reset` starts bumplessly again, at a different estimate.
        controller.reset();
        assert!(controller.step(0.0, -3.0, 0.0).error_rate.abs() < 1e-12);
    }

    #[test]
    fn saturation_stops_integration_in_the_winding_direction() {
        let mut controller =
            SensorlessPid::new(&pid(10.0, 1.0, 0.0), 1.0, 2.0, 1e-3, Discretization::Zoh)
                .expect("pid");
        let first = controller.step(1.0, 0.0, 0.0);
        assert_eq!(first.command, 2.0);
        assert_eq!(first.unsaturated, 10.0);
        let second = controller.step(1.0, 0.0, 0.0);
        assert_eq!(second.integral, 0.0, "integral must not wind up");
        // An error against the saturated command integrates again.
        controller.step(-0.1, 0.0, 5.0);
        assert!((controller.step(0.0, 0.0, 0.0).integral + 1e-4).abs() < 1e-15);
    }

    #[test]
    fn disturbance_is_compensated_through_the_nominal_torque_constant() {
        let mut controller =
            SensorlessPid::new(&pid(0.0, 0.0, 0.0), 0.04, 100.0, 1e-3, Discretization::Zoh)
                .expect("pid");
        assert!((controller.step(0.0, 0.0, 0.02).command - 0.5).abs() < 1e-15);
    }
}
