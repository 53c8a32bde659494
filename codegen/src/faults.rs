//! The measurement range every generated controller accepts, defined once for chains and
//! manipulators (their code and their READMEs quote these values).
//!
//! A sample outside this range, or one from which the step computes a non-finite value, is a
//! fault: the controller keeps its state, returns its last valid output with `fault` set, and
//! takes the next valid sample as if the faulty one had never come (ARCHITECTURE.md
//! "Controllers under faults"); a standalone observer's `step` does the same with its last
//! valid estimate. The bounds are deliberately loose: they reject only what no
//! sensor of a working drive reports, never a legitimate extreme.
//!
//! - position: finite and at most 10⁶ rad (m) in magnitude. That is 159 155 turns, beyond the
//!   range of multi-turn encoders (2¹⁶ turns ≈ 4.1·10⁵ rad); past it the `f32` resolution of
//!   an angle is coarser than 0.06 rad.
//! - velocity: finite and at most `π/Ts` rad/s (m/s) in magnitude, half a turn per sample:
//!   faster motion aliases in the sampled position, so no plant this controller runs can be
//!   moving that fast (30 000 rpm at 1 kHz).
//! - current: finite and at most `2 I_max` A in magnitude: the drive's current loop follows a
//!   command inside `±I_max`, and twice that is a sensor or drive fault. Without a current
//!   limit, only finiteness.

use proc_macro2::TokenStream;
use quote::quote;

use crate::Float;
use std::fmt::Write as _;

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

/// One row of the README's bound table: the measurement slot, the constant that holds its
/// bound, and the bound's value in the model, with its unit.
pub struct BoundRow {
    /// The slot as the caller writes it, e.g. `` `motor_velocity` ``.
    pub slot: String,
    /// The generated constant and how it is derived.
    pub constant: &'static str,
    /// The value(s) in this model, e.g. `3141.59 rad/s`.
    pub value: String,
}

/// The bound of `bound` in a README: the value with its unit, or "finite" where no bound
/// applies beyond finiteness.
pub fn readme_value(bound: f64, unit: &str) -> String {
    if bound.is_finite() {
        format!("{bound:?} {unit}")
    } else {
        "finite (no current limit)".to_owned()
    }
}

/// The generated README's "Faults" section for `controllers` (their `step` functions, e.g.
/// `` `Controller::step` ``) with the bound table `rows`.
pub fn readme_section(controllers: &str, rows: &[BoundRow]) -> String {
    let mut out = format!(
        "## Faults\n\n\
         Each controller `step` ({controllers}) checks its measurement before it touches the \
         controller's state. A sample is a fault when any value is NaN or infinite, or beyond \
         its bound:\n\n\
         | measurement | bound | in this model |\n| --- | --- | --- |\n"
    );
    for row in rows {
        let _ = writeln!(out, "| {} | {} | {} |", row.slot, row.constant, row.value);
    }
    out.push_str(
        "\nThe bounds reject only what no working sensor reports: half a turn per sample is \
         the fastest motion the sampled position can represent without aliasing, 10⁶ rad \
         (159 155 turns) is beyond the range of multi-turn encoders, and the current loop of a \
         working drive stays near its command, inside the current limit. A step that computes \
         a non-finite value from a valid measurement (a NaN or infinite reference, an \
         overflow) is a fault too.\n\n\
         On a fault the controller keeps every observer, filter and integrator state exactly \
         as it was and returns its last valid output with `fault: true`: the current command \
         is the last valid one, already inside the current limit (zero before the first valid \
         sample). The next valid sample is processed as if the faulty one had never come; no \
         `reset` is needed.\n\n\
         Why the last command and not zero: the common fault is one lost or garbled sensor \
         frame, which the plant then does not notice (the drive holds its command for one more \
         period, as a zero-order hold does anyway), whereas a zero command would drop the \
         disturbance compensation (on an arm, the gravity compensation) for a period and kick \
         the load. A fault that persists is for the supervisor: `fault` is raised on every \
         faulty sample, and the application should disable the drive after as many \
         consecutive faults as it tolerates.\n\n\
         Each observer's own `step`, used without a controller, checks the inputs it takes \
         against the same bounds (an estimated reaction torque for finiteness only) and on a \
         fault likewise keeps its state and returns its last valid estimate (zero before the \
         first). It raises no flag: an application that counts faults tests its samples \
         against these constants itself.\n\n",
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_follow_their_definitions() {
        assert!((velocity_bound(1e-3) - 3_141.592_653_589_793).abs() < 1e-9);
        assert_eq!(measured_current_bound(3.0), 6.0);
        assert_eq!(measured_current_bound(f64::INFINITY), f64::INFINITY);
    }

    #[test]
    fn an_unrepresentable_bound_becomes_the_types_maximum() {
        assert_eq!(bound_literal(6.0, Float::F64).to_string(), "6.0_f64");
        assert_eq!(
            bound_literal(f64::INFINITY, Float::F64).to_string(),
            "f64 :: MAX"
        );
        assert_eq!(bound_literal(1e300, Float::F32).to_string(), "f32 :: MAX");
        assert_eq!(bound_literal(1e300, Float::F64).to_string(), "1e300_f64");
    }
}
