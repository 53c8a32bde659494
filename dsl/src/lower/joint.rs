//! Lowering one `joint NAME revolute|prismatic { ... }` block of a manipulator: its origin
//! (`origin { xyz; rpy }` or a `dh` row), axis, limits, motor, friction and the link it moves.
//!
//! In: the evaluated joint block and the joints and links read so far (for duplicate names).
//! Out: a [`JointDraft`] (the IR joint plus how its origin was written, for the standard-DH
//! conversion in [`super::manipulator`]) and the IR link. A prismatic joint reads its values
//! in linear units (m, m/s, N, N*s/m, kg, N/A) — see [`joint_units`].

use super::common::{Context, Range, Reader, unknown_word};
use super::kinematics;
use crate::codes;
use crate::diag::{Diagnostic, Span};
use crate::eval::Node;
use crate::ir;
use crate::units::{Expected, expect};

/// How a joint's origin was given.
pub(super) enum OriginForm {
    /// `origin { xyz; rpy }`, or modified DH: already the IR origin.
    Direct,
    /// Standard DH: the fixed part that follows the motion.
    StandardDh(ir::Transform),
}

pub(super) struct JointDraft {
    pub(super) joint: ir::Joint,
    pub(super) form: OriginForm,
    pub(super) header_span: Span,
}

/// Units of a joint's values: rotary for revolute joints, linear for prismatic ones.
pub(super) struct JointUnits {
    pub(super) position: Expected,
    pub(super) velocity: Expected,
    pub(super) effort: Expected,
    pub(super) damping: Expected,
    pub(super) inertia: Expected,
    pub(super) motor_constant: Expected,
}

pub(super) fn joint_units(kind: ir::JointKind) -> JointUnits {
    match kind {
        ir::JointKind::Revolute => JointUnits {
            position: expect::ANGLE,
            velocity: expect::ANGULAR_RATE,
            effort: expect::TORQUE,
            damping: expect::ROTARY_DAMPING,
            inertia: expect::ROTARY_INERTIA,
            motor_constant: expect::TORQUE_CONSTANT,
        },
        ir::JointKind::Prismatic => JointUnits {
            position: expect::LENGTH,
            velocity: expect::VELOCITY,
            effort: expect::FORCE,
            damping: expect::LINEAR_DAMPING,
            inertia: expect::MASS,
            motor_constant: expect::FORCE_CONSTANT,
        },
    }
}

pub(super) fn lower_joint(
    node: &Node,
    previous: &[JointDraft],
    links: &[ir::Link],
    link_spans: &[Span],
    context: &mut Context,
) -> Option<(JointDraft, ir::Link, Span)> {
    let (name, kind) = match node.words.as_slice() {
        [name, kind] => {
            let kind = match kind.text.as_str() {
                "revolute" => ir::JointKind::Revolute,
                "prismatic" => ir::JointKind::Prismatic,
                _ => {
                    context.report(unknown_word(
                        &kind.text,
                        kind.span,
                        &["revolute", "prismatic"],
                        "joint type",
                    ));
                    return None;
                }
            };
            (name, kind)
        }
        _ => {
            context.report(
                Diagnostic::error(
                    codes::BAD_HEADER,
                    "a joint block needs a name and a type",
                    node.header_span,
                )
                .with_label("expected `joint NAME revolute` or `joint NAME prismatic`")
                .with_help("write e.g. `joint shoulder revolute { ... }`"),
            );
            return None;
        }
    };
    if let Some(first) = previous.iter().find(|draft| draft.joint.name == name.text) {
        context.report(
            Diagnostic::duplicate(
                format!("the joint name `{}` is used twice", name.text),
                name.span,
                first.header_span,
                "used",
            )
            .with_help("every joint needs its own name"),
        );
        return None;
    }
    let path = format!("joint.{}", name.text);
    context.record(&path, node.header_span);
    let units = joint_units(kind);
    let mut reader = Reader::new(node, path.clone(), context);
    let origin_block = reader.single_block("origin", context);
    let dh_block = reader.single_block("dh", context);
    let (origin, form) = match (origin_block, dh_block) {
        (Some(origin), Some(dh)) => {
            context.report(
                Diagnostic::error(
                    codes::INCONSISTENT,
                    "a joint has either an `origin` or a `dh` block, not both",
                    dh.header_span,
                )
                .with_label("DH row")
                .with_secondary(origin.header_span, "origin")
                .with_help("keep one way of placing the joint"),
            );
            (ir::Transform::IDENTITY, OriginForm::Direct)
        }
        (Some(origin), None) => (
            lower_origin(origin, &format!("{path}.origin"), context),
            OriginForm::Direct,
        ),
        (None, Some(dh)) => lower_dh(dh, &format!("{path}.dh"), context),
        (None, None) => (ir::Transform::IDENTITY, OriginForm::Direct),
    };
    let axis = lower_axis(&mut reader, &path, context);
    if let Some(dh) = dh_block {
        let is_z = axis[0].abs() < 1e-12 && axis[1].abs() < 1e-12 && axis[2] > 0.0;
        if !is_z {
            context.report(
                Diagnostic::error(
                    codes::INCONSISTENT,
                    "a DH joint moves about (or along) its z axis",
                    context.source_map.locate(&format!("{path}.axis")),
                )
                .with_label("not the z axis")
                .with_secondary(dh.header_span, "placed by a DH row")
                .with_help("remove `axis`, or write `axis = [0, 0, 1];`"),
            );
        }
    }
    let axis = if dh_block.is_some() {
        [0.0, 0.0, 1.0]
    } else {
        axis
    };
    let limits = reader
        .single_block("limits", context)
        .map(|limits| lower_limits(limits, &format!("{path}.limits"), &units, context));
    let motor = reader
        .single_block("motor", context)
        .map(|motor| lower_motor(motor, &format!("{path}.motor"), kind, context));
    let friction = match reader.single_block("friction", context) {
        Some(friction) => {
            let mut friction_reader = Reader::new(friction, format!("{path}.friction"), context);
            let friction = super::read_friction(
                &mut friction_reader,
                "table",
                units.damping,
                units.effort,
                units.velocity,
                &ir::Friction::NONE,
                context,
            );
            friction_reader.finish(context);
            friction
        }
        None => ir::Friction::NONE,
    };
    let link_nodes = reader.blocks("link");
    let link = match link_nodes.as_slice() {
        [link] => lower_link(link, links, link_spans, context),
        [] => {
            reader.missing_block(
                "link",
                "link NAME { mass = ... kg; inertia { ixx = ...; iyy = ...; izz = ...; } }",
                context,
            );
            None
        }
        [first, extra, ..] => {
            context.report(
                Diagnostic::error(
                    codes::DUPLICATE,
                    "a joint moves exactly one link",
                    extra.header_span,
                )
                .with_label("second link")
                .with_secondary(first.header_span, "first link")
                .with_help(
                    "give the next link its own joint (a fixed offset is a joint's `origin`)",
                ),
            );
            lower_link(first, links, link_spans, context)
        }
    };
    reader.finish(context);
    let (link, link_span) = link.unwrap_or_else(|| {
        (
            ir::Link {
                name: format!("{}_link", name.text),
                mass: 0.0,
                center_of_mass: [0.0; 3],
                inertia: [[0.0; 3]; 3],
            },
            node.header_span,
        )
    });
    let joint = ir::Joint {
        name: name.text.clone(),
        kind,
        origin,
        axis,
        limits,
        motor,
        friction,
    };
    Some((
        JointDraft {
            joint,
            form,
            header_span: node.header_span,
        },
        link,
        link_span,
    ))
}

fn lower_origin(node: &Node, path: &str, context: &mut Context) -> ir::Transform {
    let mut reader = Reader::new(node, path, context);
    let (xyz, rpy) = reader.pose(context);
    reader.finish(context);
    kinematics::from_xyz_rpy(xyz, rpy)
}

fn lower_dh(node: &Node, path: &str, context: &mut Context) -> (ir::Transform, OriginForm) {
    let mut reader = Reader::new(node, path, context);
    let standard = matches!(
        reader.choice("convention", &["modified", "standard"], context),
        Some(("standard", _))
    );
    let a = reader.required_scalar("a", expect::LENGTH, Range::Any, context);
    let alpha = reader.required_scalar("alpha", expect::ANGLE, Range::Any, context);
    let d = reader.required_scalar("d", expect::LENGTH, Range::Any, context);
    let theta = reader.scalar_or("theta", expect::ANGLE, Range::Any, 0.0, context);
    reader.finish(context);
    if standard {
        (
            ir::Transform::IDENTITY,
            OriginForm::StandardDh(kinematics::dh_standard(a, alpha, d, theta)),
        )
    } else {
        (
            kinematics::dh_modified(a, alpha, d, theta),
            OriginForm::Direct,
        )
    }
}

fn lower_axis(reader: &mut Reader<'_>, path: &str, context: &mut Context) -> [f64; 3] {
    let Some((axis, span)) = reader.vector3("axis", expect::NUMBER, context) else {
        return [0.0, 0.0, 1.0];
    };
    // Scale by the largest component before squaring, so `[0, 1e300, 1e300]` does not
    // overflow to an infinite length (nor `[1e-200, 0, 0]` underflow to zero).
    let largest = axis
        .iter()
        .fold(0.0_f64, |largest, component| largest.max(component.abs()));
    let scaled = axis.map(|component| component / largest);
    let length = largest
        * scaled
            .iter()
            .map(|component| component * component)
            .sum::<f64>()
            .sqrt();
    if largest == 0.0 || !length.is_finite() || length == 0.0 {
        context.report(
            Diagnostic::error(codes::ZERO_AXIS, "the joint axis has zero length", span)
                .with_label("no direction")
                .with_help("give the direction the joint turns about or slides along, e.g. `axis = [0, 0, 1];`"),
        );
        return [0.0, 0.0, 1.0];
    }
    context.record(&format!("{path}.axis"), span);
    let scaled_length = length / largest;
    scaled.map(|component| component / scaled_length)
}

fn lower_limits(
    node: &Node,
    path: &str,
    units: &JointUnits,
    context: &mut Context,
) -> ir::JointLimits {
    let mut reader = Reader::new(node, path, context);
    let lower = reader.required("lower", units.position, Range::Any, context);
    let upper = reader.required("upper", units.position, Range::Any, context);
    let velocity = reader.optional_scalar("velocity", units.velocity, Range::Positive, context);
    let effort = reader.optional_scalar("effort", units.effort, Range::Positive, context);
    reader.finish(context);
    let (Some(lower), Some(upper)) = (lower, upper) else {
        return ir::JointLimits {
            lower: -1.0,
            upper: 1.0,
            velocity,
            effort,
        };
    };
    if lower >= upper {
        let span = context.source_map.locate(&format!("{path}.upper"));
        context.report(
            Diagnostic::error(
                codes::BAD_LIMITS,
                "the lower joint limit is not below the upper limit",
                span,
            )
            .with_label("upper limit")
            .with_secondary(
                context.source_map.locate(&format!("{path}.lower")),
                "lower limit",
            )
            .with_help("swap the two limits, or check their signs"),
        );
    }
    ir::JointLimits {
        lower,
        upper,
        velocity,
        effort,
    }
}

/// Encoder counts per joint revolution (per metre) when the motor gives none.
fn default_encoder_counts(kind: ir::JointKind) -> f64 {
    match kind {
        ir::JointKind::Revolute => ir::DEFAULT_REVOLUTE_ENCODER_COUNTS,
        ir::JointKind::Prismatic => ir::DEFAULT_PRISMATIC_ENCODER_COUNTS,
    }
}

fn lower_motor(node: &Node, path: &str, kind: ir::JointKind, context: &mut Context) -> ir::Motor {
    let units = &joint_units(kind);
    let mut reader = Reader::new(node, path, context);
    let rotor_inertia = reader.scalar_or(
        "rotor_inertia",
        units.inertia,
        Range::NonNegative,
        0.0,
        context,
    );
    let torque_constant = reader.required_scalar(
        "torque_constant",
        units.motor_constant,
        Range::Positive,
        context,
    );
    let gear_ratio = reader.scalar_or("gear_ratio", expect::NUMBER, Range::Positive, 1.0, context);
    let current_limit = reader.scalar_or(
        "current_limit",
        expect::CURRENT,
        Range::Positive,
        f64::INFINITY,
        context,
    );
    let reflected = gear_ratio * gear_ratio * rotor_inertia;
    let nominal_inertia = match reader.optional_scalar(
        "nominal_inertia",
        units.inertia,
        Range::Positive,
        context,
    ) {
        Some(value) => value,
        None if reader.has("nominal_inertia") => 1.0,
        None if reflected > 0.0 => reflected,
        None => {
            context.report(
                Diagnostic::error(codes::MISSING, "the joint needs a nominal inertia: its rotor inertia is zero", node.header_span)
                    .with_label("no `nominal_inertia` and no `rotor_inertia`")
                    .with_help(format!(
                        "add `nominal_inertia = ... {};` (the joint-side inertia the observers assume), or a `rotor_inertia`",
                        units.inertia.spelling
                    )),
            );
            1.0
        }
    };
    let nominal_torque_constant = reader.scalar_or(
        "nominal_torque_constant",
        units.motor_constant,
        Range::Positive,
        gear_ratio * torque_constant,
        context,
    );
    let encoder_counts = reader.scalar_or(
        "encoder_counts",
        expect::NUMBER,
        Range::Positive,
        default_encoder_counts(kind),
        context,
    );
    let current_noise_rms = reader.scalar_or(
        "current_noise",
        expect::CURRENT,
        Range::NonNegative,
        ir::DEFAULT_CURRENT_NOISE_RMS,
        context,
    );
    reader.finish(context);
    ir::Motor {
        rotor_inertia,
        torque_constant,
        gear_ratio,
        current_limit,
        nominal_inertia,
        nominal_torque_constant,
        encoder_counts,
        current_noise_rms,
    }
}

fn lower_link(
    node: &Node,
    links: &[ir::Link],
    link_spans: &[Span],
    context: &mut Context,
) -> Option<(ir::Link, Span)> {
    let [name] = node.words.as_slice() else {
        context.report(
            Diagnostic::error(
                codes::BAD_HEADER,
                "a link block needs exactly one name",
                node.header_span,
            )
            .with_label("expected `link NAME`")
            .with_help("write e.g. `link upper_arm { ... }`"),
        );
        return None;
    };
    if let Some(index) = links.iter().position(|link| link.name == name.text) {
        context.report(
            Diagnostic::duplicate(
                format!("the link name `{}` is used twice", name.text),
                name.span,
                link_spans[index],
                "used",
            )
            .with_help("every link needs its own name"),
        );
        return None;
    }
    let path = format!("link.{}", name.text);
    context.record(&path, node.header_span);
    let mut reader = Reader::new(node, path.clone(), context);
    let mass = reader.required_scalar("mass", expect::MASS, Range::NonNegative, context);
    let center_of_mass = reader
        .vector3("com", expect::LENGTH, context)
        .map_or([0.0; 3], |(com, _)| com);
    let mut inertia = [[0.0; 3]; 3];
    let inertia_block = reader.single_block("inertia", context);
    if let Some(block) = inertia_block {
        let inertia_path = format!("{path}.inertia");
        context.record(&inertia_path, block.header_span);
        let mut inertia_reader = Reader::new(block, inertia_path, context);
        let diagonal = ["ixx", "iyy", "izz"].map(|name| {
            inertia_reader.required_scalar(name, expect::ROTARY_INERTIA, Range::Any, context)
        });
        let products = ["ixy", "ixz", "iyz"].map(|name| {
            inertia_reader.scalar_or(name, expect::ROTARY_INERTIA, Range::Any, 0.0, context)
        });
        inertia_reader.finish(context);
        inertia = [
            [diagonal[0], products[0], products[1]],
            [products[0], diagonal[1], products[2]],
            [products[1], products[2], diagonal[2]],
        ];
    }
    reader.finish(context);
    let tensor_span = inertia_block.map_or(node.header_span, |block| block.header_span);
    let mass_span = context.source_map.locate(&format!("{path}.mass"));
    crate::check::inertia_tensor(mass, &inertia, tensor_span, mass_span, context);
    Some((
        ir::Link {
            name: name.text.clone(),
            mass,
            center_of_mass,
            inertia,
        },
        name.span,
    ))
}
