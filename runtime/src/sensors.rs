//! Sensors as on real hardware, for either plant kind: one [`AxisSensors`] per actuated axis.
//!
//! In: the true position (rad or m), velocity and motor current of an axis at a sample.
//! Out: an [`AxisMeasurement`] as the controller would read it.
//!
//! * Encoder: the position is quantised to whole counts, `θ_meas = ⌊θ / q⌋ q`, with
//!   `q = 2π / counts_per_revolution` (an incremental encoder reports the last edge passed,
//!   hence the floor, not rounding: the error lies in `[0, q)`, mean `q/2`).
//!   The counts are the model's (`encoder_counts` of a chain's actuator or a joint's motor);
//!   a chain's default is a 4096-line encoder read in ×4 quadrature, 16 384 counts/rev,
//!   `q = 3.835e-4 rad`.
//! * Velocity: either the true velocity, or the backward difference of the measured positions
//!   `(θ_meas[k] − θ_meas[k−1]) / Ts` (zero at the first sample), which is what a drive without
//!   a tachometer computes; with quantisation this has steps of `q/Ts`.
//! * Current: the true current plus white Gaussian noise of the given RMS (the model's
//!   `current_noise`; 5 mA by default, the order of a 12-bit ADC on a shunt amplifier).
//!
//! Invariant: reproducible. Every axis has its own ChaCha8 stream selected by `(seed, axis)`,
//! so adding an axis does not change another axis's noise, and a run with the same seed
//! gives bit-identical measurements. [`SensorModel::ideal`] draws no random numbers at all.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// How velocity is obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VelocityMeasurement {
    /// The true velocity (an ideal tachometer).
    Ideal,
    /// Backward difference of the measured positions.
    BackwardDifference,
}

/// What the sensors of one axis do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorModel {
    /// Position quantum `q` (rad or m per count); `None` for an exact position.
    pub encoder_resolution: Option<f64>,
    /// Velocity source.
    pub velocity: VelocityMeasurement,
    /// RMS of the additive current noise, A (0 for none).
    pub current_noise_rms: f64,
}

impl SensorModel {
    /// Noise-free, exact measurements.
    pub const fn ideal() -> Self {
        SensorModel {
            encoder_resolution: None,
            velocity: VelocityMeasurement::Ideal,
            current_noise_rms: 0.0,
        }
    }

    /// An encoder of `counts_per_unit` counts per revolution (per metre when `linear`),
    /// velocity differenced from it, and `current_noise_rms` A of current noise.
    pub fn realistic(counts_per_unit: f64, linear: bool, current_noise_rms: f64) -> Self {
        let unit = if linear { 1.0 } else { std::f64::consts::TAU };
        SensorModel {
            encoder_resolution: Some(unit / counts_per_unit),
            velocity: VelocityMeasurement::BackwardDifference,
            current_noise_rms,
        }
    }

    /// The sensors of a chain's actuator as the model declares them (`realistic`), or
    /// [`SensorModel::ideal`].
    pub fn of_actuator(actuator: &plantc_dsl::ir::Actuator, realistic: bool) -> Self {
        if realistic {
            SensorModel::realistic(actuator.encoder_counts, false, actuator.current_noise_rms)
        } else {
            SensorModel::ideal()
        }
    }
}

/// One sampled measurement of an axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisMeasurement {
    /// Measured position, rad (m).
    pub position: f64,
    /// Measured velocity, rad/s (m/s).
    pub velocity: f64,
    /// Measured current, A.
    pub current: f64,
}

/// The sensors of one axis, with their random stream and differencing memory.
#[derive(Debug, Clone)]
pub struct AxisSensors {
    model: SensorModel,
    sample_time: f64,
    random: ChaCha8Rng,
    current_noise: Option<Normal<f64>>,
    previous_position: Option<f64>,
}

impl AxisSensors {
    /// Sensors of axis number `axis` sampled every `sample_time` seconds, noise from `seed`.
    pub fn new(model: SensorModel, sample_time: f64, seed: u64, axis: u64) -> Self {
        let mut random = ChaCha8Rng::seed_from_u64(seed);
        random.set_stream(axis);
        // A non-finite or negative RMS is treated as no noise rather than a panic.
        let current_noise = (model.current_noise_rms > 0.0 && model.current_noise_rms.is_finite())
            .then(|| Normal::new(0.0, model.current_noise_rms).ok())
            .flatten();
        AxisSensors {
            model,
            sample_time,
            random,
            current_noise,
            previous_position: None,
        }
    }

    /// Samples the axis.
    pub fn measure(&mut self, position: f64, velocity: f64, current: f64) -> AxisMeasurement {
        let measured_position = match self.model.encoder_resolution {
            Some(quantum) if quantum > 0.0 => (position / quantum).floor() * quantum,
            _ => position,
        };
        let measured_velocity = match self.model.velocity {
            VelocityMeasurement::Ideal => velocity,
            VelocityMeasurement::BackwardDifference => {
                let previous = self.previous_position.unwrap_or(measured_position);
                (measured_position - previous) / self.sample_time
            }
        };
        self.previous_position = Some(measured_position);
        let noise = self
            .current_noise
            .map_or(0.0, |normal| normal.sample(&mut self.random));
        AxisMeasurement {
            position: measured_position,
            velocity: measured_velocity,
            current: current + noise,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ideal_sensors_are_exact() {
        let mut sensors = AxisSensors::new(SensorModel::ideal(), 1e-3, 7, 0);
        let measurement = sensors.measure(0.123456789, -2.5, 1.25);
        assert_eq!(
            measurement,
            AxisMeasurement {
                position: 0.123456789,
                velocity: -2.5,
                current: 1.25
            }
        );
    }

    #[test]
    fn encoder_quantises_down_to_whole_counts() {
        let mut sensors =
            AxisSensors::new(SensorModel::realistic(16_384.0, false, 5e-3), 1e-3, 7, 0);
        let quantum = 2.0 * std::f64::consts::PI / 16384.0;
        let position = 1000.6 * quantum;
        let measurement = sensors.measure(position, 0.0, 0.0);
        assert!((measurement.position - 1000.0 * quantum).abs() < 1e-15);
        let next = sensors.measure(position + 2.0 * quantum, 0.0, 0.0);
        assert!((next.velocity - 2.0 * quantum / 1e-3).abs() < 1e-9);
        let negative = sensors.measure(-0.4 * quantum, 0.0, 0.0);
        assert!((negative.position + quantum).abs() < 1e-18);
    }

    #[test]
    fn current_noise_has_the_stated_rms_and_is_reproducible() {
        let sample = |seed: u64, axis: u64| {
            let mut sensors = AxisSensors::new(
                SensorModel::realistic(16_384.0, false, 5e-3),
                1e-3,
                seed,
                axis,
            );
            (0..20_000)
                .map(|_| sensors.measure(0.0, 0.0, 1.0).current - 1.0)
                .collect::<Vec<_>>()
        };
        let noise = sample(42, 0);
        let rms = (noise.iter().map(|n| n * n).sum::<f64>() / noise.len() as f64).sqrt();
        // 20 000 samples: the RMS estimate's relative standard deviation is 1/√(2·20 000) = 0.5 %.
        assert!((rms - 5e-3).abs() < 5e-3 * 0.025, "rms {rms}");
        assert_eq!(noise, sample(42, 0));
        assert_ne!(noise, sample(42, 1));
        assert_ne!(noise, sample(43, 0));
    }
}
