//! The measurement range every generated controller accepts, defined once for chains and
//! manipulators (their code and their READMEs quote these values).
//!
//! A sample outside this range, or one from which the step computes a non-finite value, is a
//! fault: the controller keeps its state, returns its last valid output with `fault` set, and
//! takes the next valid sample as if the faulty one had never come (ARCHITECTURE.md
//! "Controllers under faults"). The bounds are deliberately loose: they reject only what no
//! sensor of a working drive reports, never a legitimate extreme.
//!
//! | slot | accepted when | why |
//! | --- | --- | --- |
//! | position | finite, `|θ| ≤ 10⁶` rad (m) | 159 155 turns, beyond the range of multi-turn encoders (2¹⁶ turns ≈ 4.1·10⁵ rad); past it the `f32` resolution of an angle is coarser than 0.06 rad |
//! | velocity | finite, `|ω| ≤ π/Ts` rad/s (m/s) | half a turn per sample: faster motion aliases in the sampled position, so no plant this controller runs can be moving that fast (30 000 rpm at 1 kHz) |
//! | current | finite, `|I| ≤ 2 I_max` A | the drive's current loop follows a command inside `±I_max`; twice that is a sensor or drive fault. Without a current limit, only finiteness |

use proc_macro2::TokenStream;
use quote::quote;

use crate::Float;
use crate::emit::{float_literal, float_type};

/// Largest accepted `|position|`, rad (m).
pub const POSITION_BOUND: f64 = 1e6;

/// Largest accepted `|velocity|` for the control period `sample_time`, rad/s (m/s).
pub fn velocity_bound(sample_time: f64) -> f64 {
    core::f64::consts::PI / sample_time
}

/// Largest accepted `|measured current|` for a motor whose current limit is `current_limit`
/// (`f64::INFINITY` without one), A; infinite without a limit.
pub fn measured_current_bound(current_limit: f64) -> f64 {
    2.0 * current_limit
}

/// The literal of a bound in the target precision: the value, or the type's `MAX` where the
/// value is not finite there (so the range test still rejects infinities and NaN).
pub fn bound_literal(bound: f64, float: Float) -> TokenStream {
    let representable = match float {
        Float::F64 => bound.is_finite(),
        // The f32 build rounds every constant to single precision.
        Float::F32 => (bound as f32).is_finite(),
    };
    if representable {
        float_literal(bound, float)
    } else {
        let scalar = float_type(float);
        quote!(#scalar::MAX)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_follow_their_definitions() {
        assert!((velocity_bound(1e-3) - 3141.592_653_589_793).abs() < 1e-9);
        assert_eq!(measured_current_bound(3.0), 6.0);
        assert_eq!(measured_current_bound(f64::INFINITY), f64::INFINITY);
    }

    #[test]
    fn an_unrepresentable_bound_becomes_the_types_maximum() {
        assert_eq!(bound_literal(6.0, Float::F64).to_string(), "6.0f64");
        assert_eq!(
            bound_literal(f64::INFINITY, Float::F64).to_string(),
            "f64 :: MAX"
        );
        assert_eq!(bound_literal(1e300, Float::F32).to_string(), "f32 :: MAX");
        assert_eq!(bound_literal(1e300, Float::F64).to_string(), "1e300f64");
    }
}
