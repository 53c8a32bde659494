//! The gains of `controller pid`: written (`kp`, `ki`, `kd`) or derived from a closed-loop
//! specification (`bandwidth`, `damping`), never both (docs/THEORY.md §6.5).
//!
//! In: the PID block's reader and the chain's disturbance observer. Out: the gains in SI, the
//! derivative filter's bandwidth and, for a specification, the [`ir::PidSpecification`] they
//! came from. With the disturbance observer compensating, the drive below its bandwidth is
//! the rigid `J_mo θ̈ = k_to i` (§3.4); a PD on it places the closed-loop poles at
//! `s² + 2ζω s + ω² = 0` with
//!
//! ```text
//! k_p = J_mo ω² / k_to,    k_d = 2 ζ ω J_mo / k_to,    k_i = 0,
//! ```
//!
//! `k_i = 0` because the disturbance observer already removes constant disturbances, and the
//! derivative filter defaults to `4 ω`: fast enough to leave the placed poles almost where
//! they are, slow enough to roll the derivative off before a flexible chain's modes. The
//! closed-loop analysis then checks the gains on the whole loop like written ones.

use super::common::{Context, Range, Reader};
use crate::codes;
use crate::diag::Diagnostic;
use crate::ir;
use crate::units::expect;

/// The default derivative filter of a specified PID, as a multiple of its bandwidth.
pub const DERIVATIVE_BANDWIDTH_FACTOR: f64 = 4.0;

/// The PID's gains as lowered.
pub struct PidGains {
    /// `k_p`, A/rad.
    pub kp: f64,
    /// `k_i`, A/(rad·s).
    pub ki: f64,
    /// `k_d`, A·s/rad.
    pub kd: f64,
    /// The derivative filter's bandwidth, rad/s.
    pub derivative_bandwidth: f64,
    /// The specification, when the gains are derived.
    pub specification: Option<ir::PidSpecification>,
}

const GAINS: [&str; 3] = ["kp", "ki", "kd"];
const SPECIFICATION: [&str; 2] = ["bandwidth", "damping"];

/// Reads the gains of the PID block of `reader`; `disturbance` supplies `J_mo` and `k_to`
/// (the actuator's values stand in when it is missing, which is reported elsewhere).
pub fn lower_gains(
    reader: &mut Reader<'_>,
    disturbance: Option<&ir::DisturbanceObserver>,
    actuator: &ir::Actuator,
    context: &mut Context,
) -> PidGains {
    let node = reader.node();
    let written = |names: &[&str]| -> Vec<&crate::eval::Property> {
        node.properties
            .iter()
            .filter(|property| names.contains(&property.name.text.as_str()))
            .collect()
    };
    let (gains, specification) = (written(&GAINS), written(&SPECIFICATION));
    if let (Some(gain), Some(spec)) = (gains.first(), specification.first()) {
        context.report(
            Diagnostic::error(
                codes::PID_GAINS_AND_SPECIFICATION,
                "`controller pid` gives both gains and a specification",
                spec.name.span,
            )
            .with_label("a specification the gains are derived from")
            .with_secondary(gain.name.span, "a gain written directly")
            .with_help(
                "pick one: either `kp`, `ki`, `kd` or `bandwidth = ... rad/s; damping = ...;`",
            ),
        );
    }
    if specification.is_empty() {
        return written_gains(reader, context);
    }
    for name in GAINS {
        reader.has(name);
    }
    let bandwidth =
        reader.optional_scalar("bandwidth", expect::ANGULAR_RATE, Range::Positive, context);
    let damping = reader.optional_scalar("damping", expect::NUMBER, Range::Positive, context);
    let (bandwidth, damping) = match (bandwidth, damping, specification.as_slice()) {
        (Some(bandwidth), Some(damping), _) => (bandwidth, damping),
        (_, _, [only]) => {
            let (given, other) = if only.name.text == "bandwidth" {
                ("bandwidth", "damping = 0.7;")
            } else {
                ("damping", "bandwidth = ... rad/s;")
            };
            context.report(
                Diagnostic::error(
                    codes::PID_GAINS_AND_SPECIFICATION,
                    format!(
                        "`controller pid` gives `{given}` but not the rest of its specification"
                    ),
                    only.name.span,
                )
                .with_label("half of a specification")
                .with_help(format!("add `{other}`, or write `kp`, `ki`, `kd` instead")),
            );
            (1.0, 1.0)
        }
        // A value was invalid (reported where it is written).
        _ => (1.0, 1.0),
    };
    let (nominal_inertia, nominal_torque_constant) = disturbance
        .map_or((actuator.inertia, actuator.torque_constant), |observer| {
            (observer.nominal_inertia, observer.nominal_torque_constant)
        });
    let derivative_bandwidth = reader.scalar_or(
        "derivative_bandwidth",
        expect::ANGULAR_RATE,
        Range::Positive,
        DERIVATIVE_BANDWIDTH_FACTOR * bandwidth,
        context,
    );
    PidGains {
        kp: nominal_inertia * bandwidth * bandwidth / nominal_torque_constant,
        ki: 0.0,
        kd: 2.0 * damping * bandwidth * nominal_inertia / nominal_torque_constant,
        derivative_bandwidth,
        specification: Some(ir::PidSpecification {
            bandwidth,
            damping,
            nominal_inertia,
            nominal_torque_constant,
        }),
    }
}

/// `kp` (required), `ki`, `kd` (default 0) and `derivative_bandwidth` (required) as written.
fn written_gains(reader: &mut Reader<'_>, context: &mut Context) -> PidGains {
    let kp = reader.required_scalar("kp", expect::PID_KP, Range::NonNegative, context);
    let ki = reader.scalar_or("ki", expect::PID_KI, Range::NonNegative, 0.0, context);
    let kd = reader.scalar_or("kd", expect::PID_KD, Range::NonNegative, 0.0, context);
    let derivative_bandwidth = reader.required_scalar(
        "derivative_bandwidth",
        expect::ANGULAR_RATE,
        Range::Positive,
        context,
    );
    PidGains {
        kp,
        ki,
        kd,
        derivative_bandwidth,
        specification: None,
    }
}
