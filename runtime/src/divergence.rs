//! Runaway simulations: a simulated or estimated quantity that became non-finite or left the
//! range the model's own physics allows, reported with the block it belongs to, the simulated
//! time and a likely cause.
//!
//! In: a value, the block and quantity it belongs to, its limit and the time. Out: a
//! [`Divergence`] (an error) when the value is NaN, infinite or beyond the limit.
//!
//! The limits are derived per run from the simulated plant and the scenario's duration; the
//! chain's are in [`crate::chain::plant::MotionBounds`], and docs/SIMULATION.md states them.
//! A run that trips one stops: its figures would be meaningless, so nothing is written.

use std::fmt;

/// Magnitude beyond which any simulated value is a runaway, whatever its unit (SI) and its
/// bound: no physical quantity of a drive comes near it, and beyond it the sums of squares of
/// the summary figures would overflow.
pub const CEILING: f64 = 1e100;

/// A quantity of a simulation that became non-finite or left its limit.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// The block the quantity belongs to, in words: "mass `m3`", "the model observer",
    /// "joint `elbow`".
    pub block: String,
    /// What the quantity is: "angle", "estimate of `m3`'s angle", "current command".
    pub quantity: String,
    /// The value reached, in `unit`.
    pub value: f64,
    /// Unit of `value` and `limit`.
    pub unit: &'static str,
    /// The largest magnitude allowed by the model's physics, or infinity when only finiteness
    /// is checked; [`CEILING`] applies in either case.
    pub limit: f64,
    /// Simulated time, s.
    pub time: f64,
    /// The likely cause and what to check.
    pub cause: String,
}

impl Divergence {
    /// True when `value` is NaN, infinite or beyond `limit` (or [`CEILING`]) in magnitude.
    pub fn out_of_range(value: f64, limit: f64) -> bool {
        !value.is_finite() || value.abs() > limit.min(CEILING)
    }
}

/// `value` in a short form for messages: six significant digits, no trailing zeros, no
/// negative zero (`0.412`, `3e12`, `-113.513`).
pub fn short(value: f64) -> String {
    if value.is_finite() {
        plantc_dsl::number::format_significant(value + 0.0, 6)
    } else {
        value.to_string()
    }
}

impl fmt::Display for Divergence {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Divergence {
            block,
            quantity,
            value,
            unit,
            limit,
            time,
            cause,
        } = self;
        let (value_text, time) = (short(*value), short(*time));
        if value.is_finite() && *limit > CEILING {
            write!(
                formatter,
                "{block}: {quantity} reached {value_text} {unit} at t = {time} s, beyond \
                 {CEILING:e}, past any physical quantity; {cause}"
            )
        } else if value.is_finite() {
            write!(
                formatter,
                "{block}: {quantity} reached {value_text} {unit} at t = {time} s, beyond {} \
                 {unit}, the most the model's physics allows in this run; {cause}",
                short(*limit)
            )
        } else {
            write!(
                formatter,
                "{block}: {quantity} became {value} at t = {time} s; {cause}"
            )
        }
    }
}

impl std::error::Error for Divergence {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_catches_non_finite_values_the_limit_and_the_ceiling() {
        assert!(Divergence::out_of_range(f64::NAN, f64::INFINITY));
        assert!(Divergence::out_of_range(f64::NEG_INFINITY, f64::INFINITY));
        assert!(Divergence::out_of_range(-3.0, 2.0));
        assert!(!Divergence::out_of_range(-2.0, 2.0));
        assert!(Divergence::out_of_range(2e100, f64::INFINITY));
        assert_eq!(short(0.412), "0.412");
        assert_eq!(short(3e12), "3e12");
        assert_eq!(short(-113.513191), "-113.513");
        assert_eq!(short(0.0), "0");
    }
}
