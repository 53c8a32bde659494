//! The warning that a chain's Coulomb ramp is narrower than one encoder count of the velocity
//! the reaction-torque observer evaluates its friction at (docs/THEORY.md §3.3).
//!
//! The observer subtracts `f̂(ω_f)` with `ω_f = LPF_g(ω)`, the differenced encoder velocity
//! through a first-order filter at the observer's bandwidth `g`. One encoder count moves the
//! differenced velocity by `2π/(counts·Ts)` for one sample, and the filter turns that into a
//! step of at most `g·2π/counts` (`(1 − e^{−g Ts})·2π/(counts·Ts)` under ZOH, `4 g·2π/(counts
//! (2 + g Ts)²)` under Tustin, both below it): the *friction-velocity quantum* `q_f`. The
//! average of `ω_f` is the true velocity, and inside the ramp `f̂` is linear, so the average
//! of `f̂(ω_f)` is right as long as the ripple of `ω_f` stays inside the ramp; a ramp
//! narrower than `q_f` is crossed by a single count, its clamp cuts the ripple, and the
//! friction subtracted at low speed is biased. The condition ignores the sample time on
//! purpose: filtering at `g` cancels it.

use crate::codes;
use crate::diag::Diagnostic;
use crate::ir;
use crate::lower::common::{Context, pretty};

/// `value` rounded up (`up`) or down to three significant digits, so that a suggested bound
/// printed with them still satisfies the inequality it is the bound of.
fn three_digits(value: f64, up: bool) -> f64 {
    let scale = 10f64.powi(value.abs().log10().floor() as i32 - 2);
    let scaled = value / scale;
    (if up { scaled.ceil() } else { scaled.floor() }) * scale
}

/// `q_f = g·2π/counts` of the module docs, rad/s.
pub fn friction_velocity_quantum(bandwidth: f64, encoder_counts: f64) -> f64 {
    bandwidth * std::f64::consts::TAU / encoder_counts
}

/// Warns when `chain` has a reaction-torque observer, Coulomb friction, and a ramp narrower
/// than the friction-velocity quantum; located at the actuator's `coulomb_smoothing` (at the
/// actuator when the ramp is the default), with the observer's bandwidth as a second label.
pub fn check(chain: &ir::Chain, context: &mut Context) {
    let Some(observer) = &chain.observers.reaction_torque else {
        return;
    };
    let actuator = &chain.actuator;
    let friction = &actuator.friction;
    let quantum = friction_velocity_quantum(observer.bandwidth, actuator.encoder_counts);
    let ramp = friction.coulomb_smoothing_velocity;
    if friction.coulomb <= 0.0 || ramp >= quantum {
        return;
    }
    let span = context
        .source_map
        .locate(&format!("{}.coulomb_smoothing", actuator.name));
    let bandwidth_span = context
        .source_map
        .locate("observer.reaction_torque.bandwidth");
    let widest_bandwidth = three_digits(
        ramp * actuator.encoder_counts / std::f64::consts::TAU,
        false,
    );
    let finest_counts = (quantum / ramp * actuator.encoder_counts).ceil();
    context.report(
        Diagnostic::warning(
            codes::COULOMB_RAMP_BELOW_COUNT,
            format!(
                "the Coulomb ramp is {} rad/s wide, narrower than one encoder count of the velocity the reaction-torque observer evaluates friction at ({} rad/s)",
                pretty(ramp),
                pretty(quantum)
            ),
            span,
        )
        .with_label(format!(
            "one count (2π/{}) through the {} rad/s friction-velocity filter moves the velocity by {} rad/s",
            pretty(actuator.encoder_counts),
            pretty(observer.bandwidth),
            pretty(quantum)
        ))
        .with_secondary(bandwidth_span, "the friction-velocity filter's bandwidth")
        .with_note(
            "the ramp's clamp turns the velocity's quantisation into a bias of the friction the observer subtracts, which the rigid-motion estimate integrates twice (docs/THEORY.md §3.3)",
        )
        .with_help(format!(
            "widen the ramp to `coulomb_smoothing = {} rad/s;` or more, lower the reaction-torque observer's bandwidth to {} rad/s or less, or declare a finer encoder (`encoder_counts = {};` or more)",
            pretty(three_digits(quantum, true)),
            pretty(widest_bandwidth),
            pretty(finest_counts)
        )),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggested_bounds_round_the_safe_way() {
        assert_eq!(three_digits(0.383_495, true), 0.384);
        assert_eq!(three_digits(0.383_495, false), 0.383);
        assert_eq!(three_digits(130.38, false), 130.0);
        assert_eq!(three_digits(1534.0, true), 1540.0);
    }

    #[test]
    fn the_quantum_of_the_shipped_sensors() {
        // 16 384 counts: 100 rad/s gives 0.038 rad/s, 1000 rad/s 0.38 rad/s.
        let quantum = friction_velocity_quantum(100.0, 16384.0);
        assert!((quantum - 0.038_349_5).abs() < 1e-7, "{quantum}");
        assert!((friction_velocity_quantum(1000.0, 16384.0) - 10.0 * quantum).abs() < 1e-12);
    }
}
