//! Uncertainty boxes: `stiffness = 1.458 N*m/rad ± 20 %;` and `± 0.3 N*m/rad`.
//!
//! In: a property whose lowering allowed an uncertainty ([`super::common::Reader::uncertain`]),
//! its checked nominal value in SI and the `± width` the evaluation attached. Out: an
//! [`ir::Uncertainty`] (the box `[nominal − w, nominal + w]`, `w` the absolute width or the
//! percentage of the nominal value) collected in the [`Context`], with the span of the
//! `± width` recorded under `<path>.uncertainty`, or the located diagnostic saying why there
//! is none.
//!
//! Which parameters may be uncertain: those of a chain's plant that its linear closed loop
//! depends on — the rotor's inertia, torque constant and viscous friction, every mass's
//! inertia, every coupling's stiffness and damping. Everything else is refused with
//! [`codes::UNCERTAINTY_NOT_PHYSICAL`]: a design value (the sample time, gains, bandwidths, an
//! observer's nominal or identified values) is what the generated code uses exactly; Coulomb
//! friction, the current limit and the sensors lie outside the linear analysis, so a box on
//! them would change nothing it reports; a manipulator has no closed-loop analysis.

use super::common::{Context, Range, pretty};
use crate::codes;
use crate::diag::{Diagnostic, Span};
use crate::eval::{Property, PropertyUncertainty};
use crate::ir;
use crate::units::Expected;

/// Most uncertain parameters of one model. The analysis visits every vertex of the box, `2ⁿ`
/// of them, each a full closed-loop analysis, and `check`, `inspect` and `generate` all run
/// it: 8 parameters are 256 vertices and 64 interior points, 320 analyses, five times the 66
/// of a single uncertain parameter.
pub const MAX_UNCERTAIN_PARAMETERS: usize = 8;

/// The parameters [`Context::uncertainties`] may hold, in words, for the help lines.
const ALLOWED: &str = "a chain's rotor `inertia`, `torque_constant` and `viscous`, a mass's \
                       `inertia`, a coupling's `stiffness` and `damping`";

/// The box of `property` (nominal value `nominal` in SI, expected `expected`, in `range`) as
/// the parameter `parameter` at `path`, collected in `context`; or the diagnostic why not.
pub fn collect(
    property: &Property,
    uncertainty: &PropertyUncertainty,
    nominal: f64,
    expected: Expected,
    range: Range,
    (path, parameter): (String, ir::UncertainParameter),
    context: &mut Context,
) {
    let Some(width) = width(property, uncertainty, expected, context) else {
        return;
    };
    let name = &property.name.text;
    let spelling = expected.spelling;
    if width == 0.0 {
        context.report(
            Diagnostic::warning(
                codes::UNCERTAINTY_ZERO,
                format!("the uncertainty of `{name}` has zero width"),
                uncertainty.span,
            )
            .with_label("this changes nothing")
            .with_help("remove it, or give the width the parameter is known to"),
        );
        return;
    }
    // A relative box as factors of the value, so that `± 100 %` reaches exactly zero.
    let (lower, upper) = if uncertainty.percent {
        (
            nominal * (1.0 - width / 100.0),
            nominal * (1.0 + width / 100.0),
        )
    } else {
        (nominal - width, nominal + width)
    };
    if !upper.is_finite() {
        context.report(width_error(
            format!("the uncertainty of `{name}` reaches beyond the largest float"),
            uncertainty.span,
            "write a width the parameter is known to",
        ));
        return;
    }
    let below_range = match range {
        Range::Positive => (lower <= 0.0).then_some("stay positive"),
        Range::NonNegative => (lower < 0.0).then_some("not become negative"),
        Range::Any => None,
    };
    if let Some(requirement) = below_range {
        let limit = if uncertainty.percent {
            "100 %".to_owned()
        } else {
            format!("{} {spelling}", pretty(nominal))
        };
        context.report(
            Diagnostic::error(
                codes::UNCERTAINTY_TOO_WIDE,
                format!(
                    "`{name}` ± {}{} reaches {} {spelling}, but `{name}` must {requirement}",
                    uncertainty.written.text,
                    if uncertainty.percent { " %" } else { "" },
                    pretty(lower)
                ),
                uncertainty.span,
            )
            .with_label(format!(
                "the box is [{}, {}] {spelling} in SI",
                pretty(lower),
                pretty(upper)
            ))
            .with_secondary(property.value_span, "the nominal value")
            .with_help(format!(
                "give a width below {limit}; a box is symmetric about the nominal value, so a \
                 parameter known only to a factor needs a nominal value nearer the middle"
            )),
        );
        return;
    }
    context.record(&ir::uncertainty_source_path(&path), uncertainty.span);
    context.uncertainties.push(ir::Uncertainty {
        path,
        parameter,
        unit: spelling.to_owned(),
        nominal,
        lower,
        upper,
    });
}

/// The half-width of `uncertainty`: in SI, or in percent for `± w %`; `None` after reporting
/// why there is none.
fn width(
    property: &Property,
    uncertainty: &PropertyUncertainty,
    expected: Expected,
    context: &mut Context,
) -> Option<f64> {
    let width = uncertainty.width?;
    let name = &property.name.text;
    let spelling = expected.spelling;
    let written = &uncertainty.written.text;
    if uncertainty.percent && !width.dimension.is_dimensionless() {
        context.report(
            Diagnostic::error(
                codes::UNCERTAINTY_UNIT,
                format!("a percentage is a plain number, found `{written} %`"),
                uncertainty.span,
            )
            .with_label("a unit before `%`")
            .with_secondary(property.name.span, format!("`{name}` is in {spelling}"))
            .with_help(format!(
                "write a relative width as `± 20 %` or an absolute one in {spelling} without `%`"
            )),
        );
        return None;
    }
    if !uncertainty.percent && width.dimension != expected.dimension {
        let found = if width.dimension.is_dimensionless() {
            "a plain number".to_owned()
        } else {
            format!(
                "a width in {}",
                uncertainty
                    .written
                    .unit
                    .clone()
                    .unwrap_or_else(|| crate::units::readable(width.dimension))
            )
        };
        context.report(
            Diagnostic::error(
                codes::UNCERTAINTY_UNIT,
                format!("the uncertainty of `{name}` is {found}, but `{name}` is in {spelling}"),
                uncertainty.span,
            )
            .with_label("not in the value's unit")
            .with_secondary(property.value_span, format!("in {spelling}"))
            .with_help(format!(
                "write the width in the value's unit, `± {} {spelling}`, or relative to it, `± {} %`",
                pretty(width.value),
                pretty(width.value)
            )),
        );
        return None;
    }
    if !(width.value.is_finite() && width.value >= 0.0) {
        context.report(width_error(
            format!(
                "the uncertainty of `{name}` is {}: a width must be finite and not negative",
                pretty(width.value)
            ),
            uncertainty.span,
            "write the half-width of the box, e.g. `± 20 %`; the box is symmetric, so no sign is needed",
        ));
        return None;
    }
    Some(width.value)
}

fn width_error(message: String, span: Span, help: &str) -> Diagnostic {
    Diagnostic::error(codes::UNCERTAINTY_WIDTH, message, span)
        .with_label("not a usable width")
        .with_help(help.to_owned())
}

/// The error for an uncertainty on `property`, which may not be uncertain (see the module
/// docs).
pub fn not_physical(property: &Property, uncertainty: &PropertyUncertainty) -> Diagnostic {
    let name = &property.name.text;
    Diagnostic::error(
        codes::UNCERTAINTY_NOT_PHYSICAL,
        format!("`{name}` cannot be uncertain"),
        uncertainty.span,
    )
    .with_label("an uncertainty here")
    .with_secondary(
        property.name.span,
        "not a plant parameter of the linear loop",
    )
    .with_note(
        "a design value (sample time, gains, bandwidths, an observer's nominal values) is what \
         the generated code uses exactly; Coulomb friction, the current limit and the sensors \
         are outside the linear closed-loop analysis",
    )
    .with_help(format!(
        "remove the `± …`; uncertainties are allowed on {ALLOWED}"
    ))
}

/// The checks over all the boxes of a model, once lowering is done: their number, and whether
/// a controller uses them (`controller`: whether the model has a controller whose loop is
/// analysed).
pub fn finish(controller: bool, context: &mut Context) {
    let located = |context: &Context, index: usize| {
        context
            .uncertainties
            .get(index)
            .and_then(|range| context.source_map.get(&range.source_path()))
            .unwrap_or_default()
    };
    let count = context.uncertainties.len();
    if count > MAX_UNCERTAIN_PARAMETERS {
        let span = located(context, MAX_UNCERTAIN_PARAMETERS);
        context.report(
            Diagnostic::error(
                codes::TOO_MANY_UNCERTAINTIES,
                format!(
                    "{count} uncertain parameters; plantc analyses at most {MAX_UNCERTAIN_PARAMETERS}"
                ),
                span,
            )
            .with_label(format!(
                "uncertainty number {} of {count}",
                MAX_UNCERTAIN_PARAMETERS + 1
            ))
            .with_note(format!(
                "the closed loop is analysed at every vertex of the box, 2^{MAX_UNCERTAIN_PARAMETERS} = {} for {MAX_UNCERTAIN_PARAMETERS} parameters",
                1usize << MAX_UNCERTAIN_PARAMETERS
            ))
            .with_help("keep the uncertainties of the parameters known least well; a uniform coupling is one parameter for all of its springs"),
        );
    } else if count > 0 && !controller {
        let span = located(context, 0);
        context.report(
            Diagnostic::warning(
                codes::UNCERTAINTY_UNUSED,
                "uncertainties without a controller: there is no closed loop to analyse over them",
                span,
            )
            .with_label("has no effect")
            .with_help("add a `controller pid { ... }`, or remove the `± …`"),
        );
    }
}
