//! The identification experiments of a chain: the command laws of `free-run` and
//! `excitation`, designed from the model (as on hardware, where the true numbers are unknown).
//!
//! # `free-run` (Khalil & Šabanović, eqs 10–12)
//! The chain is decoupled from the rotor (on hardware: the coupling to the first mass is
//! removed), so `k_t i = J_m θ̈ + f(θ̇)` with `f` the rotor's friction. The rotor follows a
//! velocity profile of plateaus at `±v` for every `v` of [`FreeRunLaw::plateau_velocities`]
//! (the model's friction-table velocities when it has a table, else `v_top / 2^k`,
//! `k = 0 … 5`, `v_top =` [`FREE_RUN_TOP_VELOCITY`]), each held for [`FREE_RUN_PLATEAU`] and
//! joined by cosine ramps whose peak acceleration is `a = 0.25 k_t i_max / J_m`: the plateaus
//! measure the friction at many velocities of both signs, the ramps the inertia. The rotor
//! tracks the integrated profile `θ_r = ∫ω_r` with a PD and the model's friction and inertia
//! as feedforward: `i = (J_m (ω̇_r + 2 ω_n (ω_r − ω) + ω_n² (θ_r − θ)) + f(ω_r)) / k_t`,
//! `ω_n =` [`FREE_RUN_SERVO_BANDWIDTH`].
//!
//! # `excitation` (output-error fit of the couplings)
//! A weak collocated PD on the rotor (`ω_s = min(`[`EXCITATION_SERVO_BANDWIDTH`]`, J_m /
//! (4 J_tot Ts))`, as in `rigid-motion`) keeps the rigid mode near zero; its rate term uses
//! the measured velocity through a first-order low-pass at [`EXCITATION_VELOCITY_FILTER`] ×
//! `ω_s`, so that the encoder's quantisation (one count per period is 0.38 rad/s at 16 384
//! counts and 1 kHz) is not fed back into the current at the chain's modes: noise fed back
//! correlates the logged current with the position's measurement error and biases the fit
//! (measured: +23 % on the damping without the filter). A periodic
//! multisine current excites the flexible dynamics: lines at multiples of `2π / T_p`
//! ([`EXCITATION_PERIOD`]) in the bands `[0.7 ω, 1.4 ω]` around every flexible mode `ω` of the
//! model, both the free chain's (the rotor swings with the masses) and the anchored chain's
//! (rotor held; these are the poles of the response to the rotor's motion the fit uses), with
//! equal amplitudes and fixed pseudo-random phases, scaled so that the multisine peaks at
//! [`EXCITATION_CURRENT_FRACTION`] of the current limit. The bands are wide enough for modes
//! 20 % away from the model's.

use std::f64::consts::{PI, TAU};

use nalgebra::DMatrix;
use plantc_dsl::facts;
use plantc_dsl::ir::{self, Model};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::chain::run::{CommandLaw, PeriodView};
use crate::friction::friction_torque;

/// Highest plateau velocity of `free-run` without a friction table, rad/s.
pub const FREE_RUN_TOP_VELOCITY: f64 = 100.0;
/// Number of plateau velocities of `free-run` without a friction table (halving each time).
pub const FREE_RUN_LEVELS: usize = 6;
/// Time at each plateau velocity, s.
pub const FREE_RUN_PLATEAU: f64 = 0.6;
/// Bandwidth of the free rotor's position servo, rad/s.
pub const FREE_RUN_SERVO_BANDWIDTH: f64 = 30.0;
/// Fraction of the torque `k_t i_max` the ramps of `free-run` spend on acceleration.
pub const FREE_RUN_ACCELERATION_FRACTION: f64 = 0.25;
/// Upper bound of the rotor servo bandwidth of `excitation`, rad/s.
pub const EXCITATION_SERVO_BANDWIDTH: f64 = 1.0;
/// Corner of the low-pass on the velocity of `excitation`'s servo, in units of its bandwidth.
pub const EXCITATION_VELOCITY_FILTER: f64 = 10.0;
/// Period of the multisine of `excitation`, s.
pub const EXCITATION_PERIOD: f64 = 10.24;
/// Peak of the multisine, as a fraction of the current limit.
pub const EXCITATION_CURRENT_FRACTION: f64 = 0.5;
/// Lower and upper edge of the band around each mode, relative to its frequency.
pub const EXCITATION_BAND: (f64, f64) = (0.7, 1.4);

/// One stretch of the free-run velocity profile: from `start` to `end` rad/s over `duration`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Stretch {
    start: f64,
    end: f64,
    duration: f64,
}

impl Stretch {
    /// Velocity and acceleration `time` into the stretch (cosine blend).
    fn at(self, time: f64) -> (f64, f64) {
        if self.start == self.end || self.duration <= 0.0 {
            return (self.end, 0.0);
        }
        let phase = PI * (time / self.duration).clamp(0.0, 1.0);
        let change = self.end - self.start;
        (
            self.start + 0.5 * change * (1.0 - phase.cos()),
            0.5 * change * PI / self.duration * phase.sin(),
        )
    }
}

/// `free-run`'s law (module docs).
pub struct FreeRunLaw {
    stretches: Vec<Stretch>,
    cycle: f64,
    inertia: f64,
    torque_constant: f64,
    friction: ir::Friction,
    position_reference: f64,
    velocity_reference: f64,
    acceleration_reference: f64,
    previous_time: Option<f64>,
}

impl FreeRunLaw {
    /// The law for `chain`'s actuator.
    pub fn new(chain: &ir::Chain) -> Self {
        let actuator = &chain.actuator;
        let acceleration = FREE_RUN_ACCELERATION_FRACTION
            * actuator.torque_constant
            * actuator.current_limit.min(1e6)
            / actuator.inertia;
        let mut stretches = Vec::new();
        let mut velocity = 0.0;
        let ramp = |from: f64, to: f64| Stretch {
            start: from,
            end: to,
            duration: PI * (to - from).abs() / (2.0 * acceleration),
        };
        for level in Self::plateau_velocities(chain) {
            for target in [level, -level] {
                stretches.push(ramp(velocity, target));
                stretches.push(Stretch {
                    start: target,
                    end: target,
                    duration: FREE_RUN_PLATEAU,
                });
                velocity = target;
            }
        }
        // Back to rest, so that the cycle repeats smoothly.
        stretches.push(ramp(velocity, 0.0));
        let cycle = stretches.iter().map(|stretch| stretch.duration).sum();
        FreeRunLaw {
            stretches,
            cycle,
            inertia: actuator.inertia,
            torque_constant: actuator.torque_constant,
            friction: actuator.friction.clone(),
            position_reference: 0.0,
            velocity_reference: 0.0,
            acceleration_reference: 0.0,
            previous_time: None,
        }
    }

    /// The plateau speeds, rad/s, descending: the non-zero speeds of the rotor's friction
    /// table, or `FREE_RUN_TOP_VELOCITY / 2^k` for `k < FREE_RUN_LEVELS`.
    pub fn plateau_velocities(chain: &ir::Chain) -> Vec<f64> {
        let mut speeds: Vec<f64> = match &chain.actuator.friction.table {
            Some(table) => table
                .velocity
                .iter()
                .map(|v| v.abs())
                .filter(|v| *v > 0.0)
                .collect(),
            None => (0..FREE_RUN_LEVELS)
                .map(|level| FREE_RUN_TOP_VELOCITY / f64::powi(2.0, level as i32))
                .collect(),
        };
        speeds.sort_by(|a, b| b.total_cmp(a));
        speeds.dedup();
        speeds
    }

    /// Velocity and acceleration of the profile at `time`.
    fn profile(&self, time: f64) -> (f64, f64) {
        if self.cycle <= 0.0 {
            return (0.0, 0.0);
        }
        let mut into_cycle = time.max(0.0) % self.cycle;
        for stretch in &self.stretches {
            if into_cycle < stretch.duration {
                return stretch.at(into_cycle);
            }
            into_cycle -= stretch.duration;
        }
        (0.0, 0.0)
    }
}

impl CommandLaw for FreeRunLaw {
    fn reference(&mut self, time: f64) -> f64 {
        let (velocity, acceleration) = self.profile(time);
        if let Some(previous) = self.previous_time {
            // Trapezoidal integration of the velocity profile.
            self.position_reference +=
                0.5 * (velocity + self.velocity_reference) * (time - previous);
        }
        self.previous_time = Some(time);
        self.velocity_reference = velocity;
        self.acceleration_reference = acceleration;
        self.position_reference
    }

    fn command(&mut self, view: &PeriodView<'_>, reference: f64) -> f64 {
        let bandwidth = FREE_RUN_SERVO_BANDWIDTH;
        let acceleration = self.acceleration_reference
            + 2.0 * bandwidth * (self.velocity_reference - view.measurement.rotor_velocity)
            + bandwidth * bandwidth * (reference - view.measurement.rotor_position);
        (self.inertia * acceleration + friction_torque(&self.friction, self.velocity_reference))
            / self.torque_constant
    }
}

/// The flexible modes of `chain`, rad/s: the free chain's (rigid mode excluded) and the
/// anchored chain's (rotor held). A chain whose modes cannot be computed (a numerical failure
/// the front end reports on its own) has none here.
pub fn flexible_modes(chain: &ir::Chain) -> Vec<f64> {
    let mut modes: Vec<f64> = facts::chain_modes(chain)
        .map(|modes| modes.frequencies_rad_s)
        .unwrap_or_default()
        .into_iter()
        .filter(|omega| *omega > 0.0)
        .collect();
    let masses = chain.masses.len();
    let mut mass = DMatrix::zeros(masses, masses);
    let mut stiffness = DMatrix::zeros(masses, masses);
    for (index, lumped) in chain.masses.iter().enumerate() {
        mass[(index, index)] = lumped.inertia;
    }
    // Coupling c joins node c (the rotor for c = 0) to node c + 1; with the rotor held only
    // its diagonal term on mass 0 remains.
    for (index, coupling) in chain.couplings.iter().enumerate() {
        let k = coupling.stiffness;
        stiffness[(index, index)] += k;
        if index > 0 {
            stiffness[(index - 1, index - 1)] += k;
            stiffness[(index - 1, index)] -= k;
            stiffness[(index, index - 1)] -= k;
        }
    }
    modes.extend(
        facts::modes_of(&mass, &stiffness)
            .map(|modes| modes.frequencies_rad_s)
            .unwrap_or_default()
            .into_iter()
            .filter(|omega| *omega > 0.0),
    );
    modes.sort_by(f64::total_cmp);
    modes
}

/// `excitation`'s law (module docs).
pub struct ExcitationLaw {
    multisine: Vec<f64>,
    sample_time: f64,
    bandwidth: f64,
    velocity_filter_gain: f64,
    filtered_velocity: f64,
    total_inertia: f64,
    torque_constant: f64,
}

impl ExcitationLaw {
    /// The law for `model`'s chain.
    pub fn new(model: &Model, chain: &ir::Chain) -> Self {
        let sample_time = model.sample_time;
        let total_inertia = facts::total_inertia(chain);
        let bandwidth = EXCITATION_SERVO_BANDWIDTH
            .min(chain.actuator.inertia / (4.0 * total_inertia * sample_time));
        let samples = (EXCITATION_PERIOD / sample_time).round().max(1.0) as usize;
        let fundamental = TAU / (samples as f64 * sample_time);
        let nyquist = PI / sample_time;
        let mut lines: Vec<usize> = Vec::new();
        for omega in flexible_modes(chain) {
            let low = (EXCITATION_BAND.0 * omega / fundamental).ceil() as usize;
            let high = ((EXCITATION_BAND.1 * omega).min(0.8 * nyquist) / fundamental).floor();
            lines.extend(low.max(1)..=(high as usize));
        }
        lines.sort_unstable();
        lines.dedup();
        let mut random = ChaCha8Rng::seed_from_u64(0x0e8c_17a7);
        let phases: Vec<f64> = lines
            .iter()
            .map(|_| random.random_range(0.0..TAU))
            .collect();
        let mut multisine: Vec<f64> = (0..samples)
            .map(|k| {
                let time = k as f64 * sample_time;
                lines
                    .iter()
                    .zip(&phases)
                    .map(|(&line, phase)| (line as f64 * fundamental * time + phase).sin())
                    .sum()
            })
            .collect();
        let peak = multisine.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let amplitude = EXCITATION_CURRENT_FRACTION * chain.actuator.current_limit.min(1e6);
        if peak > 0.0 {
            for value in &mut multisine {
                *value *= amplitude / peak;
            }
        }
        ExcitationLaw {
            multisine,
            sample_time,
            bandwidth,
            velocity_filter_gain: 1.0
                - (-EXCITATION_VELOCITY_FILTER * bandwidth * sample_time).exp(),
            filtered_velocity: 0.0,
            total_inertia,
            torque_constant: chain.actuator.torque_constant,
        }
    }
}

impl CommandLaw for ExcitationLaw {
    fn reference(&mut self, _time: f64) -> f64 {
        0.0
    }

    fn command(&mut self, view: &PeriodView<'_>, _reference: f64) -> f64 {
        let bandwidth = self.bandwidth;
        self.filtered_velocity +=
            self.velocity_filter_gain * (view.measurement.rotor_velocity - self.filtered_velocity);
        let servo = -self.total_inertia
            * (bandwidth * bandwidth * view.measurement.rotor_position
                + 2.0 * bandwidth * self.filtered_velocity)
            / self.torque_constant;
        let index = (view.time / self.sample_time).round() as usize % self.multisine.len().max(1);
        servo + self.multisine.get(index).copied().unwrap_or(0.0)
    }
}
