//! Lowering a `chain` model: actuator, masses, couplings, output, observers and the PID.
//!
//! In: the evaluated top-level block of a `chain "name" { ... }` file. Out: an [`ir::Chain`]
//! (with placeholders where an error was reported) and the parameter spans.
//!
//! Node order is the order of writing: node 0 is the actuator, node `i + 1` is the `i`-th
//! `mass` block. Coupling `c` joins node `c` and `c + 1`; it is given once for all
//! (`coupling uniform { ... }`) or per adjacent pair (`coupling motor m1 { ... }`, in either
//! order), never both. Parameter paths: `<actuator>.inertia`, `<mass>.inertia`,
//! `coupling.<a>-<b>.stiffness`, `observer.<kind>.<property>`, `controller.pid.<property>`.

use super::common::{Context, Range, Reader, unknown_word};
use crate::check;
use crate::codes;
use crate::diag::{Diagnostic, Span};
use crate::eval::Node;
use crate::ir;
use crate::suggest::did_you_mean;
use crate::units::expect;

/// Lowers the chain-specific parts of the top-level block.
pub fn lower(top: &mut Reader<'_>, context: &mut Context) -> ir::Chain {
    let actuator = lower_actuator(top, context);
    let masses = lower_masses(top, &actuator.name, context);
    let mut node_names = vec![actuator.name.clone()];
    node_names.extend(masses.iter().map(|mass| mass.name.clone()));
    let couplings = lower_couplings(top, &node_names, context);
    let output = lower_output(top, &masses, context);
    let observers = lower_observers(top, &actuator, masses.len(), context);
    let pid = lower_pid(top, &actuator, &masses, &observers, context);
    ir::Chain {
        actuator,
        masses,
        couplings,
        output,
        observers,
        pid,
    }
}

/// The single name word of a `kind NAME { }` block, or an error.
fn block_name(node: &Node, kind: &str, context: &mut Context) -> Option<(String, Span)> {
    match node.words.as_slice() {
        [name] => Some((name.text.clone(), name.span)),
        _ => {
            context.report(
                Diagnostic::error(
                    codes::BAD_HEADER,
                    format!("a `{kind}` block needs exactly one name"),
                    node.header_span,
                )
                .with_label(format!("{} words after `{kind}`", node.words.len()))
                .with_help(format!(
                    "write `{kind} NAME {{ ... }}`, e.g. `{kind} m1 {{ ... }}`"
                )),
            );
            None
        }
    }
}

fn lower_actuator(top: &mut Reader<'_>, context: &mut Context) -> ir::Actuator {
    let blocks = top.blocks("actuator");
    let Some(node) = blocks.first() else {
        top.missing_block(
            "actuator",
            "actuator motor { inertia = ... kg*m^2; torque_constant = ... N*m/A; }",
            context,
        );
        return ir::Actuator {
            name: "motor".to_owned(),
            inertia: 1.0,
            torque_constant: 1.0,
            back_emf_constant: None,
            friction: ir::Friction::NONE,
            current_limit: f64::INFINITY,
            encoder_counts: ir::DEFAULT_CHAIN_ENCODER_COUNTS,
            current_noise_rms: ir::DEFAULT_CURRENT_NOISE_RMS,
        };
    };
    for extra in blocks.iter().skip(1) {
        context.report(
            Diagnostic::error(
                codes::DUPLICATE,
                "a chain has exactly one actuator",
                extra.header_span,
            )
            .with_label("second actuator")
            .with_secondary(node.header_span, "first actuator")
            .with_help("model further drives as masses, or use one model per drive"),
        );
    }
    let name =
        block_name(node, "actuator", context).map_or_else(|| "motor".to_owned(), |(name, _)| name);
    let mut reader = Reader::new(node, name.clone(), context);
    context.record(&name, node.header_span);
    let inertia =
        reader.required_scalar("inertia", expect::ROTARY_INERTIA, Range::Positive, context);
    let torque_constant = reader.required(
        "torque_constant",
        expect::TORQUE_CONSTANT,
        Range::Positive,
        context,
    );
    // For the PID's gains, which are current gains: a torque gain is converted with it.
    context.torque_constant = torque_constant;
    let torque_constant = torque_constant.unwrap_or(1.0);
    let back_emf = reader.optional_scalar("back_emf", expect::BACK_EMF, Range::Positive, context);
    let speed_constant = reader.optional_scalar(
        "speed_constant",
        expect::SPEED_CONSTANT,
        Range::Positive,
        context,
    );
    let back_emf_constant = match (back_emf, speed_constant) {
        (Some(_), Some(_)) => {
            let back_emf_span = context.source_map.locate(&format!("{name}.back_emf"));
            let speed_span = context.source_map.locate(&format!("{name}.speed_constant"));
            context.report(
                Diagnostic::error(
                    codes::INCONSISTENT,
                    "give either `back_emf` or `speed_constant`, not both",
                    speed_span,
                )
                .with_label("speed constant")
                .with_secondary(back_emf_span, "back-EMF constant")
                .with_help(
                    "the back-EMF constant is the reciprocal of the speed constant; keep one",
                ),
            );
            back_emf
        }
        (Some(back_emf), None) => Some(back_emf),
        (None, Some(speed_constant)) => {
            if let Some(span) = context.source_map.get(&format!("{name}.speed_constant")) {
                context.record(&format!("{name}.back_emf"), span);
            }
            Some(1.0 / speed_constant)
        }
        (None, None) => None,
    };
    let friction = super::read_friction(
        &mut reader,
        "friction_table",
        expect::ROTARY_DAMPING,
        expect::TORQUE,
        expect::ANGULAR_RATE,
        &ir::Friction::NONE,
        context,
    );
    let current_limit = reader.scalar_or(
        "current_limit",
        expect::CURRENT,
        Range::Positive,
        f64::INFINITY,
        context,
    );
    let encoder_counts = reader.scalar_or(
        "encoder_counts",
        expect::NUMBER,
        Range::Positive,
        ir::DEFAULT_CHAIN_ENCODER_COUNTS,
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
    ir::Actuator {
        name,
        inertia,
        torque_constant,
        back_emf_constant,
        friction,
        current_limit,
        encoder_counts,
        current_noise_rms,
    }
}

fn lower_masses(top: &mut Reader<'_>, actuator_name: &str, context: &mut Context) -> Vec<ir::Mass> {
    let mut masses: Vec<ir::Mass> = Vec::new();
    let mut name_spans: Vec<Span> = Vec::new();
    for node in top.blocks("mass") {
        if masses.len() == super::MAX_CHAIN_MASSES {
            context.report(super::too_many_bodies(
                "masses",
                super::MAX_CHAIN_MASSES,
                node.header_span,
            ));
            break;
        }
        let Some((name, name_span)) = block_name(node, "mass", context) else {
            continue;
        };
        if name == actuator_name || masses.iter().any(|mass| mass.name == name) {
            let first = masses
                .iter()
                .position(|mass| mass.name == name)
                .map_or_else(
                    || context.source_map.locate(actuator_name),
                    |index| name_spans[index],
                );
            context.report(
                Diagnostic::duplicate(
                    format!("the name `{name}` is used twice in this chain"),
                    name_span,
                    first,
                    "used",
                )
                .with_help("every actuator and mass needs its own name"),
            );
            continue;
        }
        context.record(&name, name_span);
        let mut reader = Reader::new(node, name.clone(), context);
        let inertia =
            reader.required_scalar("inertia", expect::ROTARY_INERTIA, Range::Positive, context);
        reader.finish(context);
        masses.push(ir::Mass { name, inertia });
        name_spans.push(name_span);
    }
    if masses.is_empty() {
        context.report(
            Diagnostic::error(codes::EMPTY_PLANT, "a chain needs at least one mass", top.node().header_span)
                .with_label("no `mass` block in this chain")
                .with_help("add the driven inertias in order from the motor outwards, e.g. `mass load { inertia = 0.01 kg*m^2; }`"),
        );
    }
    masses
}

fn lower_couplings(
    top: &mut Reader<'_>,
    node_names: &[String],
    context: &mut Context,
) -> Vec<ir::Coupling> {
    let count = node_names.len().saturating_sub(1);
    let pair_path =
        |index: usize| format!("coupling.{}-{}", node_names[index], node_names[index + 1]);
    let mut uniform: Option<(ir::Coupling, Span)> = None;
    let mut per_pair: Vec<Option<(ir::Coupling, Span)>> = vec![None; count];
    let mut first_pair_span: Option<Span> = None;
    for node in top.blocks("coupling") {
        match node.words.as_slice() {
            [word] if word.text == "uniform" => {
                if let Some((_, first)) = uniform {
                    context.report(
                        Diagnostic::duplicate(
                            "`coupling uniform` is given twice",
                            node.header_span,
                            first,
                            "given",
                        )
                        .with_help("keep one uniform coupling block"),
                    );
                    continue;
                }
                let coupling = read_coupling(node, "coupling.uniform", context);
                for index in 0..count {
                    context.record(&pair_path(index), node.header_span);
                }
                for index in 0..count {
                    for field in ["stiffness", "damping"] {
                        if let Some(span) =
                            context.source_map.get(&format!("coupling.uniform.{field}"))
                        {
                            context.record(&format!("{}.{field}", pair_path(index)), span);
                        }
                    }
                }
                uniform = Some((coupling, node.header_span));
            }
            [a, b] => {
                let position = |word: &crate::syntax::Ident| {
                    node_names.iter().position(|name| *name == word.text)
                };
                let (Some(index_a), Some(index_b)) = (position(a), position(b)) else {
                    for word in [a, b] {
                        if position(word).is_none() {
                            context.report(dangling(
                                &word.text,
                                word.span,
                                node_names,
                                "chain node",
                            ));
                        }
                    }
                    continue;
                };
                if index_a.abs_diff(index_b) != 1 {
                    context.report(
                        Diagnostic::error(
                            codes::INCONSISTENT,
                            format!(
                                "`{}` and `{}` are not neighbours in the chain",
                                a.text, b.text
                            ),
                            node.header_span,
                        )
                        .with_label("not adjacent nodes")
                        .with_help(format!(
                            "couplings join neighbouring nodes; the chain order is {}",
                            node_names.join(" - ")
                        )),
                    );
                    continue;
                }
                let index = index_a.min(index_b);
                if let Some((_, first)) = per_pair[index] {
                    context.report(
                        Diagnostic::duplicate(
                            format!(
                                "the coupling between `{}` and `{}` is given twice",
                                a.text, b.text
                            ),
                            node.header_span,
                            first,
                            "given",
                        )
                        .with_help("keep one block per pair"),
                    );
                    continue;
                }
                first_pair_span.get_or_insert(node.header_span);
                let path = pair_path(index);
                context.record(&path, node.header_span);
                per_pair[index] = Some((read_coupling(node, &path, context), node.header_span));
            }
            _ => context.report(
                Diagnostic::error(
                    codes::BAD_HEADER,
                    "a coupling block names `uniform` or two adjacent nodes",
                    node.header_span,
                )
                .with_label("unexpected header")
                .with_help("write `coupling uniform { ... }` or `coupling motor m1 { ... }`"),
            ),
        }
    }
    if let (Some((_, uniform_span)), Some(pair_span)) = (&uniform, first_pair_span) {
        context.report(
            Diagnostic::error(
                codes::INCONSISTENT,
                "couplings are given both uniformly and per pair",
                pair_span,
            )
            .with_label("per-pair coupling")
            .with_secondary(*uniform_span, "uniform coupling")
            .with_help("use `coupling uniform` alone, or one `coupling A B` block for every pair"),
        );
    }
    let placeholder = ir::Coupling {
        stiffness: 1.0,
        damping: 0.0,
    };
    if let Some((coupling, _)) = uniform {
        return vec![coupling; count];
    }
    let mut couplings = Vec::with_capacity(count);
    for (index, coupling) in per_pair.into_iter().enumerate() {
        match coupling {
            Some((coupling, _)) => couplings.push(coupling),
            None => {
                context.report(
                    Diagnostic::error(
                        codes::MISSING,
                        format!("no coupling joins `{}` and `{}`", node_names[index], node_names[index + 1]),
                        top.node().header_span,
                    )
                    .with_label("in this chain")
                    .with_help(format!(
                        "add `coupling {} {} {{ stiffness = ... N*m/rad; }}` or one `coupling uniform {{ ... }}`",
                        node_names[index],
                        node_names[index + 1]
                    )),
                );
                couplings.push(placeholder.clone());
            }
        }
    }
    couplings
}

fn read_coupling(node: &Node, path: &str, context: &mut Context) -> ir::Coupling {
    let mut reader = Reader::new(node, path, context);
    let stiffness = reader.required_scalar(
        "stiffness",
        expect::ROTARY_STIFFNESS,
        Range::Positive,
        context,
    );
    let damping = reader.scalar_or(
        "damping",
        expect::ROTARY_DAMPING,
        Range::NonNegative,
        0.0,
        context,
    );
    reader.finish(context);
    ir::Coupling { stiffness, damping }
}

/// A dangling-reference error with a suggestion among `names`.
pub fn dangling(word: &str, span: Span, names: &[String], what: &str) -> Diagnostic {
    let diagnostic = Diagnostic::error(
        codes::DANGLING_REFERENCE,
        format!("there is no {what} named `{word}`"),
        span,
    )
    .with_label(format!("unknown {what}"));
    match did_you_mean(word, names) {
        Some(suggestion) => diagnostic.with_help(format!("did you mean `{suggestion}`?")),
        None if names.is_empty() => diagnostic.with_help(format!("no {what} is defined")),
        None => diagnostic.with_help(format!("defined: {}", names.join(", "))),
    }
}

fn mass_reference(
    reader: &mut Reader<'_>,
    name: &'static str,
    masses: &[ir::Mass],
    context: &mut Context,
) -> Option<ir::MassId> {
    let (word, span) = reader.word(name, context)?;
    match masses.iter().position(|mass| mass.name == word) {
        Some(index) => Some(ir::MassId(index)),
        None => {
            let names: Vec<String> = masses.iter().map(|mass| mass.name.clone()).collect();
            context.report(dangling(&word, span, &names, "mass"));
            None
        }
    }
}

fn lower_output(top: &mut Reader<'_>, masses: &[ir::Mass], context: &mut Context) -> ir::MassId {
    mass_reference(top, "output", masses, context)
        .unwrap_or(ir::MassId(masses.len().saturating_sub(1)))
}

const CHAIN_OBSERVERS: &[&str] = &["disturbance", "reaction_torque", "position", "model"];

/// Splits `observer KIND { }` blocks by kind, reporting unknown and repeated kinds.
pub fn observer_blocks<'n>(
    top: &mut Reader<'n>,
    kinds: &[&'static str],
    context: &mut Context,
) -> Vec<Option<&'n Node>> {
    let mut found: Vec<Option<&'n Node>> = vec![None; kinds.len()];
    for node in top.blocks("observer") {
        let [kind] = node.words.as_slice() else {
            context.report(
                Diagnostic::error(
                    codes::BAD_HEADER,
                    "an observer block names one observer kind",
                    node.header_span,
                )
                .with_label("expected one word after `observer`")
                .with_help(format!("kinds: {}", kinds.join(", "))),
            );
            continue;
        };
        let Some(index) = kinds.iter().position(|known| *known == kind.text) else {
            if let Some(suggestion) = did_you_mean(&kind.text, kinds) {
                context.suggested(format!("observer {suggestion}"));
            }
            context.report(unknown_word(&kind.text, kind.span, kinds, "observer kind"));
            continue;
        };
        if let Some(first) = found[index] {
            context.report(
                Diagnostic::duplicate(
                    format!("`observer {}` is given twice", kind.text),
                    node.header_span,
                    first.header_span,
                    "given",
                )
                .with_help("merge the two blocks"),
            );
            continue;
        }
        context.record(&format!("observer.{}", kind.text), node.header_span);
        found[index] = Some(node);
    }
    found
}

fn lower_observers(
    top: &mut Reader<'_>,
    actuator: &ir::Actuator,
    mass_count: usize,
    context: &mut Context,
) -> ir::ChainObservers {
    let blocks = observer_blocks(top, CHAIN_OBSERVERS, context);
    let disturbance = blocks[0].map(|node| {
        let mut reader = Reader::new(node, "observer.disturbance", context);
        let bandwidth =
            reader.required_scalar("bandwidth", expect::ANGULAR_RATE, Range::Positive, context);
        let nominal_inertia = reader.scalar_or(
            "nominal_inertia",
            expect::ROTARY_INERTIA,
            Range::Positive,
            actuator.inertia,
            context,
        );
        let nominal_torque_constant = reader.scalar_or(
            "nominal_torque_constant",
            expect::TORQUE_CONSTANT,
            Range::Positive,
            actuator.torque_constant,
            context,
        );
        reader.finish(context);
        ir::DisturbanceObserver {
            bandwidth,
            nominal_inertia,
            nominal_torque_constant,
        }
    });
    let reaction_torque = blocks[1].map(|node| {
        let mut reader = Reader::new(node, "observer.reaction_torque", context);
        let bandwidth =
            reader.required_scalar("bandwidth", expect::ANGULAR_RATE, Range::Positive, context);
        let inertia = reader.scalar_or(
            "inertia",
            expect::ROTARY_INERTIA,
            Range::Positive,
            actuator.inertia,
            context,
        );
        let torque_constant = reader.scalar_or(
            "torque_constant",
            expect::TORQUE_CONSTANT,
            Range::Positive,
            actuator.torque_constant,
            context,
        );
        let friction = super::read_friction(
            &mut reader,
            "friction_table",
            expect::ROTARY_DAMPING,
            expect::TORQUE,
            expect::ANGULAR_RATE,
            &actuator.friction,
            context,
        );
        reader.finish(context);
        ir::ReactionTorqueObserver {
            bandwidth,
            inertia,
            torque_constant,
            friction,
        }
    });
    let position = blocks[2].map(|node| {
        let mut reader = Reader::new(node, "observer.position", context);
        let derivative_bandwidth = reader.required_scalar(
            "derivative_bandwidth",
            expect::ANGULAR_RATE,
            Range::Positive,
            context,
        );
        reader.finish(context);
        ir::RecursivePositionObserver {
            derivative_bandwidth,
        }
    });
    let filter_bandwidth = reaction_torque.as_ref().map(|observer| observer.bandwidth);
    let model =
        blocks[3].map(|node| lower_model_observer(node, mass_count, filter_bandwidth, context));
    for (index, kind) in [(2, "position"), (3, "model")] {
        if let (Some(node), None) = (blocks[index], &reaction_torque) {
            context.report_unless_misspelt(
                "observer reaction_torque",
                Diagnostic::error(
                    codes::INCONSISTENT,
                    format!("the {kind} observer needs the reaction-torque observer"),
                    node.header_span,
                )
                .with_label("its measurement is the estimated reaction torque")
                .with_help("add `observer reaction_torque { bandwidth = ... rad/s; }`"),
            );
        }
    }
    ir::ChainObservers {
        disturbance,
        reaction_torque,
        position,
        model,
    }
}

/// Lowers `observer model { … }`. `filter_bandwidth` is the reaction-torque observer's `g`,
/// whose low-pass is the observer's last state; a Luenberger design given two poles per mass
/// leaves that state's pole at `−g`, its open-loop value.
fn lower_model_observer(
    node: &Node,
    mass_count: usize,
    filter_bandwidth: Option<f64>,
    context: &mut Context,
) -> ir::ModelObserver {
    let mut reader = Reader::new(node, "observer.model", context);
    let states = 2 * mass_count + 1;
    let method = match reader.choice("method", &["kalman", "luenberger"], context) {
        Some(("luenberger", _)) => {
            let poles = reader.scalar_list("poles", expect::ANGULAR_RATE, Range::Positive, context);
            let poles: Vec<f64> = match poles {
                None if !reader.has("poles") => {
                    reader.missing("poles", "[...] rad/s", context);
                    vec![1.0; states]
                }
                None => vec![1.0; states],
                Some(poles) => {
                    if poles.len() != states && poles.len() != states - 1 {
                        let span = context.source_map.locate("observer.model.poles");
                        context.report(
                            Diagnostic::error(
                                codes::WRONG_LENGTH,
                                format!(
                                    "the model observer needs {} poles (two per mass) or {states} (and one for the reaction-torque filter), found {}",
                                    states - 1,
                                    poles.len()
                                ),
                                span,
                            )
                            .with_label(format!("{} poles", poles.len()))
                            .with_help("give a position and a velocity pole for each mass, and optionally one for the reaction-torque observer's low-pass (by default its bandwidth)"),
                        );
                    }
                    for (index, (_, span)) in poles.iter().enumerate() {
                        context.record(&format!("observer.model.poles.{index}"), *span);
                    }
                    let mut poles: Vec<f64> = poles.into_iter().map(|(pole, _)| pole).collect();
                    if poles.len() == states - 1 {
                        // Without a reaction-torque observer an error is already reported.
                        poles.push(filter_bandwidth.unwrap_or(1.0));
                    }
                    poles
                }
            };
            ir::ModelObserverMethod::Luenberger { poles }
        }
        Some(_) => {
            let process_noise =
                reader.required_scalar("process_noise", expect::TORQUE, Range::Positive, context);
            let measurement_noise = reader.required_scalar(
                "measurement_noise",
                expect::TORQUE,
                Range::Positive,
                context,
            );
            ir::ModelObserverMethod::Kalman {
                process_noise,
                measurement_noise,
            }
        }
        None => {
            if !reader.has("method") {
                reader.missing("method", "kalman", context);
            }
            // Mark the method-specific properties as read so they are not also reported.
            for name in ["process_noise", "measurement_noise", "poles"] {
                reader.has(name);
            }
            ir::ModelObserverMethod::Kalman {
                process_noise: 1.0,
                measurement_noise: 1.0,
            }
        }
    };
    reader.finish(context);
    ir::ModelObserver { method }
}

fn lower_pid(
    top: &mut Reader<'_>,
    actuator: &ir::Actuator,
    masses: &[ir::Mass],
    observers: &ir::ChainObservers,
    context: &mut Context,
) -> Option<ir::Pid> {
    let mut pid_node = None;
    for node in top.blocks("controller") {
        match node.words.as_slice() {
            [kind] if kind.text == "pid" => {
                if let Some(first) = pid_node {
                    let first: &Node = first;
                    context.report(
                        Diagnostic::duplicate(
                            "`controller pid` is given twice",
                            node.header_span,
                            first.header_span,
                            "given",
                        )
                        .with_help("a chain has one PID controller"),
                    );
                } else {
                    pid_node = Some(node);
                }
            }
            [kind] => context.report(unknown_word(
                &kind.text,
                kind.span,
                &["pid"],
                "chain controller",
            )),
            _ => context.report(
                Diagnostic::error(
                    codes::BAD_HEADER,
                    "a controller block names one controller kind",
                    node.header_span,
                )
                .with_label("expected `controller pid`")
                .with_help("write `controller pid { ... }`"),
            ),
        }
    }
    let node = pid_node?;
    context.record("controller.pid", node.header_span);
    let mut reader = Reader::new(node, "controller.pid", context);
    let target = if reader.has("target") {
        mass_reference(&mut reader, "target", masses, context).unwrap_or(ir::MassId(0))
    } else {
        reader.missing("target", "m3", context);
        ir::MassId(0)
    };
    let default_estimator = if observers.model.is_some() {
        ir::PositionEstimator::Model
    } else {
        ir::PositionEstimator::Recursive
    };
    let estimator = match reader.choice("estimator", &["model", "recursive"], context) {
        Some(("model", _)) => ir::PositionEstimator::Model,
        Some(_) => ir::PositionEstimator::Recursive,
        None => default_estimator,
    };
    let gains = super::pid_gains::lower_gains(
        &mut reader,
        observers.disturbance.as_ref(),
        actuator,
        context,
    );
    reader.finish(context);
    check::pid_requirements(estimator, observers, node.header_span, context);
    Some(ir::Pid {
        target,
        estimator,
        kp: gains.kp,
        ki: gains.ki,
        kd: gains.kd,
        derivative_bandwidth: gains.derivative_bandwidth,
        specification: gains.specification,
    })
}
