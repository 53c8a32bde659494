//! `identified.plant`: the model text with every applied estimate written in place.
//!
//! Only the identified values change; comments, layout and everything else stay as they
//! were. Each rewritten item gets one comment line above it, at its indentation, saying what
//! identified it, from which logs, the standard error and the model's value. How a value is
//! written depends on how the model wrote it:
//!
//! * a literal, `inertia = 209 g*cm^2;` or a table row's `-5.400 N*m`: the number is replaced
//!   and the unit kept, so the value stays in the unit the model used;
//! * a `let` constant used by this property only, `stiffness = k_spring;`: the `let`'s
//!   literal is rewritten (the same rule), so the name keeps its meaning;
//! * anything else — an expression (`stiffness = spring * lever^2;`) or a `let` other
//!   properties use too: the property gets a literal in the property's SI unit, and the
//!   comment keeps the old expression and its value (warning `W0802`). A `let` no longer
//!   used afterwards is commented out, so the file compiles without new warnings;
//! * a parameter the model does not write (a defaulted `viscous`): a property line is added
//!   at the end of its block, in SI.
//!
//! The result is compiled before it is returned; the identified values read back from it
//! (to the printed precision) are the estimates'.

use plantc_dsl::syntax::{self, Binding, Block, Expr, ExprKind, Item};
use plantc_dsl::units::evaluate_unit;
use plantc_dsl::{Diagnostic, Span, codes};

use crate::{Estimate, Located, Request};

/// The rewritten text and the warnings about how it was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Rewritten {
    /// The new model text.
    pub text: String,
    /// `W0802` for every expression or shared constant replaced.
    pub warnings: Vec<Located>,
}

/// One text replacement.
#[derive(Debug, Clone, PartialEq)]
struct Edit {
    range: Span,
    text: String,
}

/// A comment to insert above the item that starts at `anchor`.
#[derive(Debug, Clone, PartialEq)]
struct Note {
    anchor: usize,
    lines: Vec<String>,
}

/// Every binding of the file, with the blocks they are in.
struct Syntax<'t> {
    bindings: Vec<(&'t Binding, bool)>,
    blocks: Vec<&'t Block>,
}

fn collect<'t>(items: &'t [Item], syntax: &mut Syntax<'t>) {
    for item in items {
        match item {
            Item::Let(binding) => syntax.bindings.push((binding, true)),
            Item::Property(binding) => syntax.bindings.push((binding, false)),
            Item::Block(block) => {
                syntax.blocks.push(block);
                collect(&block.items, syntax);
            }
        }
    }
}

/// The expression with exactly `span` inside `expr`, with the innermost binding.
fn find_expr(expr: &Expr, span: Span) -> Option<&Expr> {
    if expr.span == span {
        return Some(expr);
    }
    match &expr.kind {
        ExprKind::Bracket { entries, .. } => entries.iter().find_map(|entry| {
            find_expr(&entry.value, span).or_else(|| {
                entry
                    .result
                    .as_ref()
                    .and_then(|result| find_expr(result, span))
            })
        }),
        ExprKind::Negate(inner) => find_expr(inner, span),
        ExprKind::Sum(first, rest) | ExprKind::Product(first, rest) => find_expr(first, span)
            .or_else(|| {
                rest.iter()
                    .find_map(|(_, operand)| find_expr(operand, span))
            }),
        ExprKind::Power(base, exponent) => {
            find_expr(base, span).or_else(|| find_expr(exponent, span))
        }
        ExprKind::Quantity { .. } | ExprKind::Name(_) => None,
    }
}

/// Every name used in `expr`.
fn names<'e>(expr: &'e Expr, out: &mut Vec<&'e str>) {
    match &expr.kind {
        ExprKind::Name(name) => out.push(name),
        ExprKind::Negate(inner) => names(inner, out),
        ExprKind::Sum(first, rest) | ExprKind::Product(first, rest) => {
            names(first, out);
            for (_, operand) in rest {
                names(operand, out);
            }
        }
        ExprKind::Power(base, exponent) => {
            names(base, out);
            names(exponent, out);
        }
        ExprKind::Bracket { entries, .. } => {
            for entry in entries {
                names(&entry.value, out);
                if let Some(result) = &entry.result {
                    names(result, out);
                }
            }
        }
        ExprKind::Quantity { .. } => {}
    }
}

/// A literal `number unit` or `-number unit`: the range holding the signed number (the minus
/// included), and the unit's SI scale. The text written over that range is the signed value
/// divided by the scale.
fn literal(expr: &Expr) -> Option<(Span, f64)> {
    let inner = match &expr.kind {
        ExprKind::Negate(inner) => inner.as_ref(),
        _ => expr,
    };
    match &inner.kind {
        ExprKind::Quantity {
            number_span, unit, ..
        } => {
            let scale = match unit {
                None => 1.0,
                Some(unit) => evaluate_unit(unit).ok()?.scale(),
            };
            (scale.is_finite() && scale != 0.0)
                .then_some((Span::new(expr.span.start, number_span.end), scale))
        }
        _ => None,
    }
}

/// Significant digits that resolve a tenth of the standard error (4 to 12).
fn digits(value: f64, standard_error: f64) -> usize {
    if standard_error.is_nan() || standard_error <= 0.0 || value == 0.0 {
        return 8;
    }
    ((value.abs() / standard_error).log10().ceil() as i64 + 2).clamp(4, 12) as usize
}

fn number_text(value: f64, digits: usize) -> String {
    plantc_dsl::number::format_significant(value, digits)
}

/// The SI spelling of a parameter's unit, from its path's last component.
fn si_spelling(estimate: &Estimate) -> &'static str {
    estimate.unit
}

/// The start of the line holding `offset`, and that line's indentation.
fn line_start(text: &str, offset: usize) -> (usize, String) {
    let start = text[..offset].rfind('\n').map_or(0, |at| at + 1);
    let indentation: String = text[start..]
        .chars()
        .take_while(|c| *c == ' ' || *c == '\t')
        .collect();
    (start, indentation)
}

/// Rewrites the model of `request` with the applied `estimates` (module docs).
pub fn rewrite(request: &Request<'_>, estimates: &[Estimate]) -> Result<Rewritten, Diagnostic> {
    let source = request.source;
    let internal = |message: String| {
        Diagnostic::error(codes::INTERNAL_ERROR, message, Span::new(0, 0))
            .with_help("this is a bug in plantc identify; please report it with the model")
    };
    let file = syntax::parse(source)
        .map_err(|_| internal("the model that compiled does not parse again".into()))?;
    let mut tree = Syntax {
        bindings: Vec::new(),
        blocks: Vec::new(),
    };
    collect(&file.items, &mut tree);
    let mut uses: Vec<&str> = Vec::new();
    for (binding, _) in &tree.bindings {
        names(&binding.value, &mut uses);
    }
    let logs = request
        .logs
        .iter()
        .map(|log| log.name.as_str())
        .collect::<Vec<_>>()
        .join(", ");
    let origin = format!("identified by {} from {logs}", request.experiment.name());
    let mut edits: Vec<Edit> = Vec::new();
    let mut notes: Vec<Note> = Vec::new();
    let mut warnings = Vec::new();
    let mut done_spans: Vec<Span> = Vec::new();
    let add_note = |notes: &mut Vec<Note>, anchor: usize, line: String| match notes
        .iter_mut()
        .find(|note| note.anchor == anchor)
    {
        Some(note) => note.lines.push(line),
        None => notes.push(Note {
            anchor,
            lines: vec![line],
        }),
    };
    for estimate in estimates.iter().filter(|estimate| estimate.applied) {
        let digits = digits(estimate.value, estimate.standard_error);
        let summary = |shown: &str| {
            format!(
                "{}: {shown} ± {} % (1σ)",
                estimate.path(),
                plantc_dsl::number::format_significant(100.0 * estimate.relative_error(), 2)
            )
        };
        for (path_index, path) in estimate.paths.iter().enumerate() {
            let Some(span) = request.source_map.get(path) else {
                if path_index == 0 {
                    insert_property(request, &tree, estimate, path, digits, &origin, &mut edits)?;
                }
                continue;
            };
            if done_spans.contains(&span) {
                continue;
            }
            done_spans.push(span);
            let Some((binding, expr)) = tree.bindings.iter().find_map(|(binding, _)| {
                find_expr(&binding.value, span).map(|expr| (*binding, expr))
            }) else {
                return Err(internal(format!("no expression at the span of `{path}`")));
            };
            let prior_text = &source[expr.span.range()];
            // A let used by this property only, holding a literal.
            let let_target = match &expr.kind {
                ExprKind::Name(name) => {
                    let definitions: Vec<&Binding> = tree
                        .bindings
                        .iter()
                        .filter(|(binding, is_let)| *is_let && binding.name.text == *name)
                        .map(|(binding, _)| *binding)
                        .collect();
                    let used = uses.iter().filter(|used| **used == name.as_str()).count();
                    match definitions.as_slice() {
                        [definition] if used == 1 => literal(&definition.value)
                            .map(|(range, scale)| (*definition, range, scale)),
                        _ => None,
                    }
                }
                _ => None,
            };
            if let Some((definition, range, scale)) = let_target {
                let text = number_text(estimate.value / scale, digits);
                let old = &source[range.range()];
                edits.push(Edit {
                    range,
                    text: text.clone(),
                });
                add_note(
                    &mut notes,
                    definition.span.start,
                    format!(
                        "{}; the model had {old}",
                        summary(&format!("`{}` = {text}", definition.name.text))
                    ),
                );
            } else if let Some((range, scale)) = literal(expr) {
                let text = number_text(estimate.value / scale, digits);
                edits.push(Edit {
                    range,
                    text: text.clone(),
                });
                let unit = &source[range.end..expr.span.end];
                add_note(
                    &mut notes,
                    binding.span.start,
                    format!(
                        "{}; the model had {prior_text}",
                        summary(&format!("{text}{unit}"))
                    ),
                );
            } else {
                let text = format!(
                    "{} {}",
                    number_text(estimate.value, digits),
                    si_spelling(estimate)
                );
                edits.push(Edit {
                    range: expr.span,
                    text: text.clone(),
                });
                add_note(
                    &mut notes,
                    binding.span.start,
                    format!(
                        "{}; replaces `{prior_text}` (= {} {})",
                        summary(&text),
                        plantc_dsl::number::format_significant(estimate.prior, 6),
                        si_spelling(estimate)
                    ),
                );
                warnings.push(Located::model(
                    Diagnostic::warning(
                        codes::EXPRESSION_REPLACED,
                        format!(
                            "the identified `{path}` replaces the expression `{prior_text}` in identified.plant"
                        ),
                        expr.span,
                    )
                    .with_label("written as a literal in identified.plant")
                    .with_help("the old expression is kept in a comment above it; constants it no longer uses are commented out"),
                ));
            }
        }
    }
    for note in &mut notes {
        note.lines.insert(0, origin.clone());
    }
    let text = apply(source, &edits, &notes);
    let text = comment_out_dead_lets(source, text);
    let compiled = plantc_dsl::compile(&text);
    if compiled.model.is_none() {
        let errors: Vec<String> = compiled
            .diagnostics
            .iter()
            .filter(|d| d.is_error())
            .map(|d| d.message.clone())
            .collect();
        return Err(internal(format!(
            "the rewritten model does not compile: {}",
            errors.join("; ")
        )));
    }
    Ok(Rewritten { text, warnings })
}

/// Adds `property = value unit;` for a parameter the model leaves at its default, at the end
/// of the block that owns it.
fn insert_property(
    request: &Request<'_>,
    tree: &Syntax<'_>,
    estimate: &Estimate,
    path: &str,
    digits: usize,
    origin: &str,
    edits: &mut Vec<Edit>,
) -> Result<(), Diagnostic> {
    let source = request.source;
    let (block_path, property) = path.rsplit_once('.').unwrap_or(("", path));
    let block = request
        .source_map
        .get(block_path)
        .and_then(|span| tree.blocks.iter().find(|block| block.header_span == span));
    let Some(block) = block else {
        return Err(Diagnostic::error(
            codes::INTERNAL_ERROR,
            format!("cannot find the block of `{path}` to add the identified value to"),
            request.source_map.locate(path),
        ));
    };
    let close = block.span.end.saturating_sub(1);
    let (close_line, close_indent) = line_start(source, close);
    let first_item = block.items.first().map(|item| match item {
        Item::Let(binding) | Item::Property(binding) => binding.span.start,
        Item::Block(inner) => inner.span.start,
    });
    let indentation = first_item.map_or_else(
        || format!("{close_indent}    "),
        |start| line_start(source, start).1,
    );
    let line = format!(
        "{indentation}{property} = {} {};  // {origin}: ± {} % (1σ); the model left it at {}\n",
        number_text(estimate.value, digits),
        estimate.unit,
        plantc_dsl::number::format_significant(100.0 * estimate.relative_error(), 2),
        plantc_dsl::number::format_significant(estimate.prior, 6),
    );
    // A block closed on the line of its last item (`mass m1 { inertia = …; }`) gets the line
    // before its closing brace on a line of its own.
    if source[close_line..close].trim().is_empty() {
        edits.push(Edit {
            range: Span::new(close_line, close_line),
            text: line,
        });
    } else {
        edits.push(Edit {
            range: Span::new(close, close),
            text: format!("\n{line}{close_indent}"),
        });
    }
    Ok(())
}

/// Applies the edits and inserts the notes, from the end of the text backwards.
fn apply(source: &str, edits: &[Edit], notes: &[Note]) -> String {
    enum Change<'a> {
        Replace(&'a Edit),
        Comment(&'a Note),
    }
    let mut changes: Vec<(usize, usize, Change<'_>)> = Vec::new();
    for edit in edits {
        changes.push((edit.range.start, 1, Change::Replace(edit)));
    }
    for note in notes {
        let (start, _) = line_start(source, note.anchor);
        changes.push((start, 0, Change::Comment(note)));
    }
    changes.sort_by(|a, b| b.0.cmp(&a.0).then(b.1.cmp(&a.1)));
    let mut text = source.to_owned();
    for (_, _, change) in changes {
        match change {
            Change::Replace(edit) => text.replace_range(edit.range.range(), &edit.text),
            Change::Comment(note) => {
                let (start, indentation) = line_start(source, note.anchor);
                let block: String = note
                    .lines
                    .iter()
                    .enumerate()
                    .map(|(index, line)| {
                        let lead = if index == 0 { "// " } else { "//   " };
                        format!("{indentation}{lead}{line}\n")
                    })
                    .collect();
                text.insert_str(start, &block);
            }
        }
    }
    text
}

/// Comments out every `let` that the rewrite left unused (and that the original used), as long
/// as the text still compiles (a `let` spread over several lines is left as it is).
fn comment_out_dead_lets(source: &str, mut text: String) -> String {
    let unused = |text: &str| -> Vec<Span> {
        plantc_dsl::compile(text)
            .diagnostics
            .into_iter()
            .filter(|d| d.code == codes::UNUSED_LET)
            .map(|d| d.primary.span)
            .collect()
    };
    let originally: Vec<String> = unused(source)
        .into_iter()
        .map(|span| source[span.range()].to_owned())
        .collect();
    for _ in 0..8 {
        let dead: Vec<Span> = unused(&text)
            .into_iter()
            .filter(|span| !originally.contains(&text[span.range()].to_owned()))
            .collect();
        if dead.is_empty() {
            break;
        }
        let mut starts: Vec<usize> = dead
            .iter()
            .map(|span| line_start(&text, span.start).0)
            .collect();
        starts.sort_unstable();
        starts.dedup();
        let mut commented = text.clone();
        for start in starts.into_iter().rev() {
            let indentation = line_start(&commented, start).1.len();
            commented.insert_str(start + indentation, "// unused after identification: ");
        }
        if plantc_dsl::compile(&commented).model.is_none() {
            break;
        }
        text = commented;
    }
    text
}
