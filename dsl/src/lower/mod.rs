//! Lowering: the evaluated tree in, an [`ir::Model`] and its [`crate::SourceMap`] out.
//!
//! The top-level block decides the plant kind (`chain` or `manipulator`); the settings common
//! to both — `sample_time` or `sample_rate`, and `discretization` — are read here, the rest by
//! [`chain`] and [`manipulator`]. Lowering never stops at the first error: it substitutes a
//! valid placeholder and goes on, so that every mistake in a file is reported in one run.
//! The caller discards the model when any error was reported.

pub mod chain;
pub mod common;
pub mod joint;
pub mod kinematics;
pub mod manipulator;
pub mod manipulator_control;
pub mod pid_gains;

use common::{Context, Range, Reader, unknown_word};

use crate::check;
use crate::codes;
use crate::diag::Diagnostic;
use crate::eval::Node;
use crate::ir;
use crate::units::{Expected, expect};

/// Most masses of a chain. The chain's observers are dense in its `2n + 2` states, so their
/// size grows with `n²` and their design with `n³`; 64 masses is several times any lumped
/// drive model and keeps `generate` within seconds.
pub const MAX_CHAIN_MASSES: usize = 64;
/// Most joints of a manipulator. The symbolic dynamics grow with about `n³`: a 12-joint arm
/// generates 1.3 MB of Rust in about a second; 32 joints (a long snake robot) is the limit.
pub const MAX_JOINTS: usize = 32;

/// The error for the first mass or joint beyond the limit.
fn too_many_bodies(what: &str, limit: usize, span: crate::diag::Span) -> Diagnostic {
    Diagnostic::error(
        codes::TOO_MANY_BODIES,
        format!("more than {limit} {what}: plantc generates code for at most {limit}"),
        span,
    )
    .with_label(format!("{what} from here on are not read"))
    .with_help(format!(
        "lump neighbouring {what} together; the generated code grows with the cube of their number"
    ))
}

/// Lowers a whole evaluated file. `None` only when the plant kind itself is unknown.
pub fn lower(top: &Node, name: &str, context: &mut Context) -> Option<ir::Model> {
    let mut reader = Reader::new(top, "", context);
    let sample_time = lower_sample_time(&mut reader, context);
    let discretization = match reader.choice("discretization", &["zoh", "tustin"], context) {
        Some(("tustin", _)) => ir::Discretization::Tustin,
        _ => ir::Discretization::Zoh,
    };
    let plant = match top.kind.text.as_str() {
        "chain" => ir::Plant::Chain(chain::lower(&mut reader, context)),
        "manipulator" => ir::Plant::Manipulator(manipulator::lower(&mut reader, context)),
        other => {
            context.report(
                unknown_word(
                    other,
                    top.kind.span,
                    &["chain", "manipulator"],
                    "plant kind",
                )
                .with_label("a model is a `chain` or a `manipulator`"),
            );
            return None;
        }
    };
    reader.finish(context);
    context.settle();
    let model = ir::Model {
        name: name.to_owned(),
        sample_time,
        discretization,
        plant,
    };
    // Warnings compare values with the sample time; with errors present some values are
    // placeholders, and warnings about them would only mislead.
    if !context.has_errors() {
        check::warnings(&model, context);
    }
    Some(model)
}

fn lower_sample_time(reader: &mut Reader<'_>, context: &mut Context) -> f64 {
    let has_time = reader.has("sample_time");
    let has_rate = reader.has("sample_rate");
    match (has_time, has_rate) {
        (true, true) => {
            let time_span = reader
                .property("sample_time")
                .map_or(reader.node().header_span, |p| p.name.span);
            let rate_span = reader
                .property("sample_rate")
                .map_or(reader.node().header_span, |p| p.name.span);
            context.report(
                Diagnostic::error(
                    codes::INCONSISTENT,
                    "give either `sample_time` or `sample_rate`, not both",
                    rate_span,
                )
                .with_label("sample rate")
                .with_secondary(time_span, "sample time")
                .with_help("keep one; the sample time is the reciprocal of the sample rate"),
            );
            reader.scalar_or("sample_time", expect::TIME, Range::Positive, 1.0, context)
        }
        (true, false) => {
            reader.scalar_or("sample_time", expect::TIME, Range::Positive, 1.0, context)
        }
        (false, true) => {
            let rate = reader.scalar_or("sample_rate", expect::RATE, Range::Positive, 1.0, context);
            let span = context.source_map.get("sample_rate");
            if let Some(span) = span {
                context.record("sample_time", span);
            }
            let sample_time = 1.0 / rate;
            if !(sample_time.is_finite() && sample_time > 0.0) {
                context.report(
                    Diagnostic::error(
                        codes::DERIVED_NOT_FINITE,
                        format!(
                            "the sample rate {rate:e} Hz gives a sample time of {sample_time} s"
                        ),
                        span.unwrap_or(reader.node().header_span),
                    )
                    .with_label("its reciprocal is not a finite period")
                    .with_help("give the control rate, e.g. `sample_rate = 1 kHz;`"),
                );
                return 1.0;
            }
            sample_time
        }
        (false, false) => {
            reader.missing("sample_time", "1 ms", context);
            1.0
        }
    }
}

/// Reads the friction properties `viscous`, `coulomb`, `coulomb_smoothing` and the table
/// property `table_name` of the reader's block; absent ones take the values of `defaults`.
pub fn read_friction(
    reader: &mut Reader<'_>,
    table_name: &'static str,
    damping: Expected,
    level: Expected,
    velocity: Expected,
    defaults: &ir::Friction,
    context: &mut Context,
) -> ir::Friction {
    let viscous = reader.scalar_or(
        "viscous",
        damping,
        Range::NonNegative,
        defaults.viscous,
        context,
    );
    let coulomb = reader.scalar_or(
        "coulomb",
        level,
        Range::NonNegative,
        defaults.coulomb,
        context,
    );
    let coulomb_smoothing_velocity = reader.scalar_or(
        "coulomb_smoothing",
        velocity,
        Range::Positive,
        defaults.coulomb_smoothing_velocity,
        context,
    );
    let table = match reader.table(table_name, velocity, level, context) {
        Some(common::ReadTable { points, rows, span }) => {
            for (index, row) in rows.iter().enumerate() {
                context.record(
                    &reader.path_of(&format!("{table_name}.{index}.velocity")),
                    row.velocity_span,
                );
                context.record(
                    &reader.path_of(&format!("{table_name}.{index}.torque")),
                    row.torque_span,
                );
            }
            check::friction_table(&points, &rows, span, context)
        }
        None => defaults.table.clone(),
    };
    ir::Friction {
        viscous,
        coulomb,
        coulomb_smoothing_velocity,
        table,
    }
}
