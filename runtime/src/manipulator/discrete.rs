//! The one-state discrete block every per-joint observer is made of.
//!
//! In: a continuous first-order system with pole `−g` and `m` inputs,
//! `ẋ = −g x + bᵀ u`, `y = c x + dᵀ u`, a sample time `Ts` and the model's discretisation.
//! Out: a [`FirstOrderBlock`] stepped as ARCHITECTURE.md "Discrete-time conventions"
//! prescribes: `step(u[k])` returns `y[k] = c' x[k] + d'ᵀ u[k]`, then sets
//! `x[k+1] = Φ x[k] + Γᵀ u[k]`; the state is zero after [`FirstOrderBlock::new`] and
//! [`FirstOrderBlock::reset`], and [`FirstOrderBlock::start`] sets it to the equilibrium of an
//! input held constant, `x = Γᵀ u/(1 − Φ)` (ARCHITECTURE.md "Discrete-time conventions",
//! start from the first measurement).
//!
//! Discretisations (scalar cases of the general formulas):
//!
//! ```text
//! ZOH:    Φ = e^{−g Ts},  Γ = (1 − Φ)/g · b,  c' = c,  d' = d
//! Tustin: W = 1/(1 + g Ts/2),  Φ = W (1 − g Ts/2),  Γ = W Ts b,
//!         c' = c W,  d' = d + c W Ts/2 · b
//! ```
//!
//! Invariant: `g > 0` (the IR guarantees every bandwidth is positive), so both are stable.

use plantc_dsl::ir::Discretization;

/// A discretised one-state block with several inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct FirstOrderBlock {
    transition: f64,
    input_gains: Vec<f64>,
    output_gain: f64,
    feedthrough: Vec<f64>,
    state: f64,
}

impl FirstOrderBlock {
    /// Discretises `ẋ = −bandwidth·x + bᵀ u`, `y = c x + dᵀ u`.
    ///
    /// Invariant: `input_gains.len() == feedthrough.len()`.
    pub fn new(
        bandwidth: f64,
        input_gains: &[f64],
        output_gain: f64,
        feedthrough: &[f64],
        sample_time: f64,
        discretization: Discretization,
    ) -> Self {
        debug_assert_eq!(input_gains.len(), feedthrough.len(), "block input count");
        match discretization {
            Discretization::Zoh => {
                let transition = (-bandwidth * sample_time).exp();
                let scale = (1.0 - transition) / bandwidth;
                FirstOrderBlock {
                    transition,
                    input_gains: input_gains.iter().map(|gain| gain * scale).collect(),
                    output_gain,
                    feedthrough: feedthrough.to_vec(),
                    state: 0.0,
                }
            }
            Discretization::Tustin => {
                let w = 1.0 / (1.0 + 0.5 * bandwidth * sample_time);
                FirstOrderBlock {
                    transition: w * (1.0 - 0.5 * bandwidth * sample_time),
                    input_gains: input_gains
                        .iter()
                        .map(|gain| w * sample_time * gain)
                        .collect(),
                    output_gain: output_gain * w,
                    feedthrough: feedthrough
                        .iter()
                        .zip(input_gains)
                        .map(|(direct, gain)| direct + output_gain * w * 0.5 * sample_time * gain)
                        .collect(),
                    state: 0.0,
                }
            }
        }
    }

    /// Output for `inputs`, then advance the state (see the module docs).
    pub fn step(&mut self, inputs: &[f64]) -> f64 {
        debug_assert_eq!(inputs.len(), self.input_gains.len(), "block input count");
        let output = self.output_gain * self.state
            + self
                .feedthrough
                .iter()
                .zip(inputs)
                .map(|(d, u)| d * u)
                .sum::<f64>();
        self.state = self.transition * self.state
            + self
                .input_gains
                .iter()
                .zip(inputs)
                .map(|(gamma, u)| gamma * u)
                .sum::<f64>();
        output
    }

    /// Zero the state.
    pub fn reset(&mut self) {
        self.state = 0.0;
    }

    /// Set the state to the equilibrium for `inputs` held constant, `x = Γᵀ u/(1 − Φ)`: the
    /// state `step(inputs)` then leaves unchanged, so the block answers `inputs` with its DC
    /// response at once. `1 − Φ > 0` since `g > 0` (module invariant).
    pub fn start(&mut self, inputs: &[f64]) {
        debug_assert_eq!(inputs.len(), self.input_gains.len(), "block input count");
        let drive: f64 = self
            .input_gains
            .iter()
            .zip(inputs)
            .map(|(gamma, u)| gamma * u)
            .sum();
        self.state = drive / (1.0 - self.transition);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoh_low_pass_reaches_its_exact_step_response() {
        let (bandwidth, sample_time) = (50.0, 1e-3);
        let mut block = FirstOrderBlock::new(
            bandwidth,
            &[bandwidth],
            1.0,
            &[0.0],
            sample_time,
            Discretization::Zoh,
        );
        let mut output = 0.0;
        for _ in 0..=100 {
            output = block.step(&[1.0]);
        }
        // y[100] = x[100] = 1 − e^{−g·100·Ts}, exact for a held step.
        let expected = 1.0 - (-bandwidth * 100.0 * sample_time).exp();
        assert!((output - expected).abs() < 1e-14, "{output} vs {expected}");
    }

    #[test]
    fn a_started_block_holds_its_dc_response_for_a_constant_input() {
        // y = x − 2u with ẋ = −g x + g (3u): DC gain 3 − 2 = 1 under both methods.
        for method in [Discretization::Zoh, Discretization::Tustin] {
            let mut block = FirstOrderBlock::new(200.0, &[600.0], 1.0, &[-2.0], 1e-3, method);
            block.start(&[1.5]);
            for _ in 0..5 {
                let output = block.step(&[1.5]);
                assert!((output - 1.5).abs() < 1e-12, "{method:?}: {output}");
            }
        }
    }

    #[test]
    fn tustin_matches_the_bilinear_difference_equation() {
        let (bandwidth, sample_time) = (300.0, 1e-3);
        let mut block = FirstOrderBlock::new(
            bandwidth,
            &[bandwidth],
            1.0,
            &[0.0],
            sample_time,
            Discretization::Tustin,
        );
        // Bilinear LPF: y[k] = a y[k−1] + β (u[k] + u[k−1]), a = (2 − gT)/(2 + gT), β = gT/(2 + gT).
        let a = (2.0 - bandwidth * sample_time) / (2.0 + bandwidth * sample_time);
        let beta = bandwidth * sample_time / (2.0 + bandwidth * sample_time);
        let inputs = [0.0, 1.0, 0.5, -2.0, 3.0, 3.0, 0.0];
        let (mut previous_output, mut previous_input) = (0.0, 0.0);
        for &input in &inputs {
            let expected = a * previous_output + beta * (input + previous_input);
            let output = block.step(&[input]);
            assert!((output - expected).abs() < 1e-14);
            previous_output = expected;
            previous_input = input;
        }
    }
}
