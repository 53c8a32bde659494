//! Reading evaluated blocks: the helpers every plant kind's lowering uses.
//!
//! A [`Reader`] wraps one evaluated block. The lowering *asks* it for properties and nested
//! blocks by name, with the unit each property expects and the range it must lie in; the
//! reader converts, checks, records the value's span in the [`SourceMap`] under
//! `<path>.<property>`, and reports mistakes. When the lowering is done with a block,
//! [`Reader::finish`] reports every property and block nobody asked for as unknown, with a
//! "did you mean" drawn from the names that *were* asked for — so the list of valid names is
//! the lowering code itself and cannot drift from it.
//!
//! Invariant: a value that had an error is replaced by a valid placeholder (the default, or
//! `1.0` for a required value) so lowering can go on and report further errors; the
//! diagnostics then contain an error and no model is handed out.
//!
//! One mistake, one error: an error that only follows from a misspelling reported elsewhere
//! (`torque_constnat` makes `torque_constant` missing; `observer disturbnce` leaves a PID
//! without its disturbance observer) is reported with [`Context::report_unless_misspelt`]
//! under a key naming what is missing. The error that suggests that very name ("did you mean
//! `torque_constant`?") records the key with [`Context::suggested`], and [`Context::settle`]
//! drops the knock-on error at the end of lowering, so the user sees the did-you-mean alone.

use crate::SourceMap;
use crate::codes;
use crate::diag::{Diagnostic, MAX_ERRORS, Span};
use crate::eval::{Element, Node, Property, TableRow, Value, Written, describe};
use crate::suggest::did_you_mean;
use crate::units::{Dimension, Expected, expect, readable};

/// Everything the evaluation and the lowering accumulate.
///
/// At most [`MAX_ERRORS`] errors and as many warnings are kept; the rest are counted (and the
/// first dropped one's place remembered) so that a file of a million mistakes costs memory and
/// time for a hundred. [`Context::into_diagnostics`] adds the count as one more error.
#[derive(Debug, Default)]
pub struct Context {
    /// Errors and warnings.
    pub diagnostics: Vec<Diagnostic>,
    /// Spans of every parameter read.
    pub source_map: SourceMap,
    /// The chain actuator's torque constant (N·m/A), once read: a torque gain written where
    /// the PID expects a current gain is converted with it in the error's help.
    pub torque_constant: Option<f64>,
    /// The uncertainty boxes read so far, in source order (see [`super::uncertainty`]).
    pub uncertainties: Vec<crate::ir::Uncertainty>,
    /// Errors that may only follow from a misspelling, with the key of what they miss.
    knock_on: Vec<(String, Diagnostic)>,
    /// Keys of the names that some error suggested ("did you mean …?").
    suggested: std::collections::HashSet<String>,
    /// Errors kept so far.
    errors: usize,
    /// Warnings kept so far.
    warnings: usize,
    /// Errors and warnings dropped, and where the first dropped one of each was.
    dropped_errors: usize,
    dropped_warnings: usize,
    first_dropped_error: Option<Span>,
    first_dropped_warning: Option<Span>,
}

impl Context {
    /// Records an error or warning (or only counts it, past the limit).
    pub fn report(&mut self, diagnostic: Diagnostic) {
        if diagnostic.is_error() {
            if self.errors >= MAX_ERRORS {
                self.dropped_errors += 1;
                self.first_dropped_error
                    .get_or_insert(diagnostic.primary.span);
                return;
            }
            self.errors += 1;
        } else {
            if self.warnings >= MAX_ERRORS {
                self.dropped_warnings += 1;
                self.first_dropped_warning
                    .get_or_insert(diagnostic.primary.span);
                return;
            }
            self.warnings += 1;
        }
        self.diagnostics.push(diagnostic);
    }

    /// False once [`MAX_ERRORS`] errors are kept: a caller may then skip building an error's
    /// costly parts (a "did you mean" search), since it will only be counted.
    pub fn keeps_errors(&self) -> bool {
        self.errors < MAX_ERRORS
    }

    /// True when any error was reported (kept or dropped).
    pub fn has_errors(&self) -> bool {
        self.errors > 0
    }

    /// The diagnostics, with one more error saying how many were dropped.
    pub fn into_diagnostics(self) -> (Vec<Diagnostic>, SourceMap) {
        let mut diagnostics = self.diagnostics;
        let plural = |count: usize| if count == 1 { "" } else { "s" };
        let note = format!("plantc reports at most {MAX_ERRORS} errors and {MAX_ERRORS} warnings");
        if self.dropped_errors > 0 {
            let span = self.first_dropped_error.unwrap_or_default();
            diagnostics.push(
                Diagnostic::error(
                    codes::TOO_MANY_ERRORS,
                    format!(
                        "too many problems: {} more error{} and {} more warning{} are not shown",
                        self.dropped_errors,
                        plural(self.dropped_errors),
                        self.dropped_warnings,
                        plural(self.dropped_warnings),
                    ),
                    span,
                )
                .with_label("the first error not shown is here")
                .with_note(note)
                .with_help("fix the errors shown and check again"),
            );
        } else if self.dropped_warnings > 0 {
            diagnostics.push(
                Diagnostic::warning(
                    codes::TOO_MANY_WARNINGS,
                    format!(
                        "too many warnings: {} more are not shown",
                        self.dropped_warnings
                    ),
                    self.first_dropped_warning.unwrap_or_default(),
                )
                .with_label("the first warning not shown is here")
                .with_note(note),
            );
        }
        (diagnostics, self.source_map)
    }

    /// Records an error that names something missing under `key` (for example
    /// `observer disturbance`); it is dropped by [`Context::settle`] if another error
    /// suggested that name, because the missing thing was then written, misspelt.
    pub fn report_unless_misspelt(&mut self, key: impl Into<String>, diagnostic: Diagnostic) {
        self.knock_on.push((key.into(), diagnostic));
    }

    /// Records that an error suggested the name `key` for a misspelt one.
    pub fn suggested(&mut self, key: impl Into<String>) {
        self.suggested.insert(key.into());
    }

    /// Reports the errors of [`Context::report_unless_misspelt`] whose key no error suggested.
    pub fn settle(&mut self) {
        for (key, diagnostic) in std::mem::take(&mut self.knock_on) {
            if !self.suggested.contains(&key) {
                self.report(diagnostic);
            }
        }
    }

    /// Records the span of `path`.
    pub fn record(&mut self, path: &str, span: Span) {
        self.source_map.insert(path, span);
    }
}

/// The range a number must lie in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Range {
    /// Any finite value.
    Any,
    /// `>= 0`.
    NonNegative,
    /// `> 0`.
    Positive,
}

/// Formats a number with five significant digits, without trailing zeros.
pub fn pretty(value: f64) -> String {
    crate::number::format_significant(value, 5)
}

/// A friction table as read: SI points, the rows with their spans, the table's span.
#[derive(Debug, Clone)]
pub struct ReadTable {
    /// `(velocity, friction)` in SI.
    pub points: Vec<(f64, f64)>,
    /// The rows as written.
    pub rows: Vec<TableRow>,
    /// Span of the whole table.
    pub span: Span,
}

/// A view of one evaluated block that tracks which parts were read.
pub struct Reader<'n> {
    node: &'n Node,
    path: String,
    used_properties: Vec<bool>,
    used_blocks: Vec<bool>,
    asked_properties: Vec<&'static str>,
    asked_blocks: Vec<&'static str>,
    /// The properties that may carry an uncertainty, with the parameter each one is.
    uncertain: Vec<(&'static str, crate::ir::UncertainParameter)>,
    /// Per property: its uncertainty was turned into a box (or reported).
    uncertainty_read: Vec<bool>,
}

impl<'n> Reader<'n> {
    /// Starts reading `node`, whose parameters are recorded under `path` (may be empty).
    /// Reports properties written twice.
    pub fn new(node: &'n Node, path: impl Into<String>, context: &mut Context) -> Self {
        let mut first_of: std::collections::HashMap<&str, &Property> =
            std::collections::HashMap::with_capacity(node.properties.len());
        for property in &node.properties {
            if let Some(first) = first_of.get(property.name.text.as_str()) {
                context.report(
                    Diagnostic::duplicate(
                        format!("the property `{}` is given twice", property.name.text),
                        property.name.span,
                        first.name.span,
                        "given",
                    )
                    .with_help("remove one of them"),
                );
            } else {
                first_of.insert(&property.name.text, property);
            }
        }
        Reader {
            node,
            path: path.into(),
            used_properties: vec![false; node.properties.len()],
            used_blocks: vec![false; node.blocks.len()],
            asked_properties: Vec::new(),
            asked_blocks: Vec::new(),
            uncertain: Vec::new(),
            uncertainty_read: vec![false; node.properties.len()],
        }
    }

    /// Allows the scalar property `name` to carry an uncertainty (`± 20 %`), as the plant
    /// parameter `parameter` (see [`super::uncertainty`]); call before reading it. Every
    /// other uncertainty of the block is reported by [`Reader::finish`].
    pub fn uncertain(&mut self, name: &'static str, parameter: crate::ir::UncertainParameter) {
        self.uncertain.push((name, parameter));
    }

    /// The block being read.
    pub fn node(&self) -> &'n Node {
        self.node
    }

    /// The parameter path of `name` in this block.
    pub fn path_of(&self, name: &str) -> String {
        if self.path.is_empty() {
            name.to_owned()
        } else {
            format!("{}.{name}", self.path)
        }
    }

    /// The property `name`, if written (marks it as read).
    pub fn property(&mut self, name: &'static str) -> Option<&'n Property> {
        self.asked_properties.push(name);
        let mut found = None;
        for (index, property) in self.node.properties.iter().enumerate() {
            if property.name.text == name {
                self.used_properties[index] = true;
                found = found.or(Some(property));
            }
        }
        found
    }

    /// True when `name` is written.
    pub fn has(&mut self, name: &'static str) -> bool {
        self.property(name).is_some()
    }

    /// All nested blocks of kind `kind` (marks them as read).
    pub fn blocks(&mut self, kind: &'static str) -> Vec<&'n Node> {
        self.asked_blocks.push(kind);
        let mut found = Vec::new();
        for (index, block) in self.node.blocks.iter().enumerate() {
            if block.kind.text == kind {
                self.used_blocks[index] = true;
                found.push(block);
            }
        }
        found
    }

    /// At most one nested block of kind `kind`; reports any repeat.
    pub fn single_block(&mut self, kind: &'static str, context: &mut Context) -> Option<&'n Node> {
        let blocks = self.blocks(kind);
        for extra in blocks.iter().skip(1) {
            context.report(
                Diagnostic::duplicate(
                    format!("`{kind}` is given twice"),
                    extra.header_span,
                    blocks[0].header_span,
                    "given",
                )
                .with_help("merge the two blocks"),
            );
        }
        blocks.first().copied()
    }

    /// The key under which a missing `name` of this block is reported, and under which a
    /// suggestion of `name` for a misspelt property or block of this block is recorded.
    fn missing_key(&self, name: &str) -> String {
        format!("{}:{name}", self.node.header_span.start)
    }

    /// Reports a required property that is missing, at the block header (unless a misspelt
    /// property of this block is reported with the suggestion `name`).
    pub fn missing(&self, name: &str, example: &str, context: &mut Context) {
        context.report_unless_misspelt(
            self.missing_key(name),
            Diagnostic::error(
                codes::MISSING,
                format!(
                    "`{}` is missing the required property `{name}`",
                    self.header_text()
                ),
                self.node.header_span,
            )
            .with_label(format!("`{name}` is required here"))
            .with_help(format!("add `{name} = {example};` inside the braces")),
        );
    }

    /// Reports a required nested block that is missing, at the block header (unless a
    /// misspelt block of this block is reported with the suggestion `kind`).
    pub fn missing_block(&self, kind: &str, example: &str, context: &mut Context) {
        context.report_unless_misspelt(
            self.missing_key(kind),
            Diagnostic::error(
                codes::MISSING,
                format!("`{}` needs a `{kind}` block", self.header_text()),
                self.node.header_span,
            )
            .with_label(format!("no `{kind}` block in here"))
            .with_help(format!("add `{example}`")),
        );
    }

    /// The header as written, e.g. `joint shoulder revolute`.
    pub fn header_text(&self) -> String {
        let mut text = self.node.kind.text.clone();
        for word in &self.node.words {
            text.push(' ');
            text.push_str(&word.text);
        }
        text
    }

    /// A scalar property converted to SI, or `None` when absent or invalid (reported).
    pub fn optional_scalar(
        &mut self,
        name: &'static str,
        expected: Expected,
        range: Range,
        context: &mut Context,
    ) -> Option<f64> {
        let property = self.property(name)?;
        let path = self.path_of(name);
        let allowed = self
            .uncertain
            .iter()
            .find(|(allowed, _)| *allowed == name)
            .map(|(_, parameter)| parameter.clone());
        if allowed.is_some() {
            // Allowed here: reported below or not at all (after an error in the value), never
            // as not allowed by `finish`.
            for (index, candidate) in self.node.properties.iter().enumerate() {
                if candidate.name.text == name {
                    self.uncertainty_read[index] = true;
                }
            }
        }
        let value = scalar_value(
            property,
            &property.value,
            property.value_span,
            &property.written,
            expected,
            range,
            context,
        )?;
        context.record(&path, property.value_span);
        if let (Some(uncertainty), Some(parameter)) = (&property.uncertainty, allowed) {
            super::uncertainty::collect(
                property,
                uncertainty,
                value,
                expected,
                range,
                (path, parameter),
                context,
            );
        }
        Some(value)
    }

    /// A scalar with a default when absent (or when invalid, after reporting).
    pub fn scalar_or(
        &mut self,
        name: &'static str,
        expected: Expected,
        range: Range,
        default: f64,
        context: &mut Context,
    ) -> f64 {
        self.optional_scalar(name, expected, range, context)
            .unwrap_or(default)
    }

    /// A required scalar: reported at the header when absent; `None` when absent or invalid.
    pub fn required(
        &mut self,
        name: &'static str,
        expected: Expected,
        range: Range,
        context: &mut Context,
    ) -> Option<f64> {
        if !self
            .node
            .properties
            .iter()
            .any(|property| property.name.text == name)
        {
            self.asked_properties.push(name);
            self.missing(name, &format!("... {}", expected.spelling), context);
            return None;
        }
        self.optional_scalar(name, expected, range, context)
    }

    /// A required scalar with `1.0` as placeholder when absent or invalid (reported).
    pub fn required_scalar(
        &mut self,
        name: &'static str,
        expected: Expected,
        range: Range,
        context: &mut Context,
    ) -> f64 {
        self.required(name, expected, range, context).unwrap_or(1.0)
    }

    /// A word property: returns the word and its span; reports non-words.
    pub fn word(&mut self, name: &'static str, context: &mut Context) -> Option<(String, Span)> {
        let property = self.property(name)?;
        context.record(&self.path_of(name), property.value_span);
        match &property.value {
            Value::Word(word) => Some((word.clone(), property.value_span)),
            Value::Invalid => None,
            other => {
                context.report(
                    Diagnostic::error(
                        codes::WRONG_SHAPE,
                        format!("`{name}` expects a name, found {}", describe(other)),
                        property.value_span,
                    )
                    .with_label("not a name")
                    .with_secondary(property.name.span, format!("`{name}` names something")),
                );
                None
            }
        }
    }

    /// A word property restricted to `choices`; reports others with a suggestion.
    pub fn choice(
        &mut self,
        name: &'static str,
        choices: &[&'static str],
        context: &mut Context,
    ) -> Option<(&'static str, Span)> {
        let (word, span) = self.word(name, context)?;
        if let Some(choice) = choices.iter().find(|choice| **choice == word) {
            return Some((choice, span));
        }
        context.report(unknown_word(&word, span, choices, name));
        None
    }

    /// A list (or, when `allow_scalar`, a single value repeated) of scalars in SI with spans.
    pub fn scalar_list(
        &mut self,
        name: &'static str,
        expected: Expected,
        range: Range,
        context: &mut Context,
    ) -> Option<Vec<(f64, Span)>> {
        let property = self.property(name)?;
        context.record(&self.path_of(name), property.value_span);
        match &property.value {
            Value::List(elements) => {
                if let Some(diagnostic) = list_unit_problem(property, elements, expected) {
                    context.report(diagnostic);
                    return None;
                }
                let mut out = Vec::new();
                let mut valid = true;
                for Element {
                    value,
                    span,
                    written,
                } in elements
                {
                    match scalar_value(property, value, *span, written, expected, range, context) {
                        Some(number) => out.push((number, *span)),
                        None => valid = false,
                    }
                }
                valid.then_some(out)
            }
            Value::Scalar(_) => scalar_value(
                property,
                &property.value,
                property.value_span,
                &property.written,
                expected,
                range,
                context,
            )
            .map(|value| vec![(value, property.value_span)]),
            Value::Invalid => None,
            other => {
                context.report(shape_error(
                    property,
                    other,
                    &format!("a list in {}", expected.spelling),
                ));
                None
            }
        }
    }

    /// Exactly three scalars, e.g. `xyz = [0, 0, 0.1] m`.
    pub fn vector3(
        &mut self,
        name: &'static str,
        expected: Expected,
        context: &mut Context,
    ) -> Option<([f64; 3], Span)> {
        let property = self.property(name)?;
        let elements = match &property.value {
            Value::List(elements) if elements.len() == 3 => elements,
            Value::Invalid => return None,
            Value::List(elements) => {
                context.report(
                    Diagnostic::error(
                        codes::WRONG_LENGTH,
                        format!("`{name}` needs 3 elements, found {}", elements.len()),
                        property.value_span,
                    )
                    .with_label("not 3 elements")
                    .with_help(format!("write `{name} = [x, y, z] {}`", expected.spelling)),
                );
                return None;
            }
            other => {
                context.report(shape_error(
                    property,
                    other,
                    &format!("a list `[x, y, z] {}`", expected.spelling),
                ));
                return None;
            }
        };
        if let Some(diagnostic) = list_unit_problem(property, elements, expected) {
            context.report(diagnostic);
            return None;
        }
        let mut out = [0.0; 3];
        let mut valid = true;
        for (slot, element) in out.iter_mut().zip(elements) {
            match scalar_value(
                property,
                &element.value,
                element.span,
                &element.written,
                expected,
                Range::Any,
                context,
            ) {
                Some(value) => *slot = value,
                None => valid = false,
            }
        }
        let path = self.path_of(name);
        context.record(&path, property.value_span);
        for axis in ["x", "y", "z"] {
            context.record(&format!("{path}.{axis}"), property.value_span);
        }
        valid.then_some((out, property.value_span))
    }

    /// `xyz` (m) and URDF `rpy` (angles), both defaulting to zero. Records their spans also
    /// under the parameter paths of a transform (`<path>.x`, `<path>.roll`, …).
    pub fn pose(&mut self, context: &mut Context) -> ([f64; 3], [f64; 3]) {
        let xyz = self.vector3("xyz", expect::LENGTH, context);
        let rpy = self.vector3("rpy", expect::ANGLE, context);
        for (names, read) in [(["x", "y", "z"], &xyz), (["roll", "pitch", "yaw"], &rpy)] {
            if let Some((_, span)) = read {
                for name in names {
                    context.record(&self.path_of(name), *span);
                }
            }
        }
        (
            xyz.map_or([0.0; 3], |(xyz, _)| xyz),
            rpy.map_or([0.0; 3], |(rpy, _)| rpy),
        )
    }

    /// A friction table with velocities in `velocity` units and values in `torque` units.
    pub fn table(
        &mut self,
        name: &'static str,
        velocity: Expected,
        torque: Expected,
        context: &mut Context,
    ) -> Option<ReadTable> {
        let property = self.property(name)?;
        let rows = match &property.value {
            Value::Table(rows) => rows,
            Value::Invalid => return None,
            other => {
                context.report(shape_error(
                    property,
                    other,
                    &format!(
                        "a table `[v {} => f {}, ...]`",
                        velocity.spelling, torque.spelling
                    ),
                ));
                return None;
            }
        };
        let mut out = Vec::new();
        let mut valid = true;
        let unwritten = Written::default();
        for row in rows {
            let velocity_si = scalar_value(
                property,
                &Value::Scalar(row.velocity),
                row.velocity_span,
                &unwritten,
                velocity,
                Range::Any,
                context,
            );
            let friction_si = scalar_value(
                property,
                &Value::Scalar(row.torque),
                row.torque_span,
                &unwritten,
                torque,
                Range::Any,
                context,
            );
            match (velocity_si, friction_si) {
                (Some(velocity_si), Some(friction_si)) => out.push((velocity_si, friction_si)),
                _ => valid = false,
            }
        }
        context.record(&self.path_of(name), property.value_span);
        valid.then(|| ReadTable {
            points: out,
            rows: rows.clone(),
            span: property.value_span,
        })
    }

    /// Reports everything in the block nobody asked for, each with a "did you mean" or the
    /// list of what the block allows, and then the missing required parts that no misspelt
    /// name accounts for.
    pub fn finish(self, context: &mut Context) {
        for ((property, used), read) in self
            .node
            .properties
            .iter()
            .zip(&self.used_properties)
            .zip(&self.uncertainty_read)
        {
            // An unknown property is reported as such; an invalid value already was.
            if let (Some(uncertainty), true, false, false) = (
                &property.uncertainty,
                *used,
                *read,
                matches!(property.value, Value::Invalid),
            ) {
                context.report(super::uncertainty::not_physical(property, uncertainty));
            }
        }
        let header = self.header_text();
        let allowed = Allowed {
            properties: &self.asked_properties,
            blocks: &self.asked_blocks,
        };
        let unused_properties = self
            .node
            .properties
            .iter()
            .zip(&self.used_properties)
            .filter(|(_, used)| !**used)
            .map(|(property, _)| (property.name.text.as_str(), property.name.span, ""));
        let unused_blocks: Vec<(&str, Span, String)> = self
            .node
            .blocks
            .iter()
            .zip(&self.used_blocks)
            .filter(|(_, used)| !**used)
            .map(|(block, _)| {
                let words: Vec<&str> = block.words.iter().map(|word| word.text.as_str()).collect();
                (block.kind.text.as_str(), block.kind.span, words.join(" "))
            })
            .collect();
        let unused = unused_properties
            .map(|(name, span, words)| (Item::Property, name, span, words.to_owned()))
            .chain(
                unused_blocks
                    .into_iter()
                    .map(|(name, span, words)| (Item::Block, name, span, words)),
            );
        for (item, name, span, words) in unused {
            let (diagnostic, suggestion) = unknown_item(&header, name, span, item, allowed);
            if let Some(suggestion) = suggestion {
                context.suggested(self.missing_key(&suggestion));
                if !words.is_empty() {
                    context.suggested(format!("{suggestion} {words}"));
                }
            }
            context.report(diagnostic);
        }
    }
}

/// What a block holds that nobody asked for.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Item {
    Property,
    Block,
}

/// The property and block names a block allows (those its lowering asked for).
#[derive(Clone, Copy)]
struct Allowed<'a> {
    properties: &'a [&'static str],
    blocks: &'a [&'static str],
}

/// The diagnostic of a property or block `name` at `span` that the block `header` does not
/// have, with a "did you mean" among the names of its kind (returned too), or the lists of
/// what the block does have.
fn unknown_item(
    header: &str,
    name: &str,
    span: Span,
    item: Item,
    allowed: Allowed<'_>,
) -> (Diagnostic, Option<String>) {
    let (code, message, label, same_kind, other_kind) = match item {
        Item::Property => (
            codes::UNKNOWN_PROPERTY,
            format!("`{header}` has no property `{name}`"),
            "unknown property",
            allowed.properties,
            allowed.blocks,
        ),
        Item::Block => (
            codes::UNKNOWN_BLOCK,
            format!("`{header}` has no block kind `{name}`"),
            "unknown block",
            allowed.blocks,
            allowed.properties,
        ),
    };
    let diagnostic = Diagnostic::error(code, message, span).with_label(label);
    if let Some(suggestion) = did_you_mean(name, same_kind) {
        let help = format!("did you mean `{suggestion}`?");
        return (diagnostic.with_help(help), Some(suggestion));
    }
    if other_kind.contains(&name) {
        // Written as the other kind of item: the block (property) is there, in the wrong form.
        let help = match item {
            Item::Property => format!("`{name}` is a block here: write `{name} {{ ... }}`"),
            Item::Block => format!("`{name}` is a property here: write `{name} = ...;`"),
        };
        return (diagnostic.with_help(help), Some(name.to_owned()));
    }
    let diagnostic = diagnostic.with_help(listing(allowed));
    if matches!(name, "parent" | "child" | "parent_link" | "child_link") {
        let note = "the order of the blocks is the structure: a joint is mounted on the link of \
                    the joint written before it (the first on the base), and a mass is coupled \
                    to the mass before it (the first to the actuator)";
        return (diagnostic.with_note(note), None);
    }
    (diagnostic, None)
}

/// `allowed properties here: a, b; allowed blocks here: c, d`, leaving out an empty list.
fn listing(allowed: Allowed<'_>) -> String {
    let sorted = |names: &[&'static str]| {
        let mut names = names.to_vec();
        names.sort_unstable();
        names.dedup();
        names.join(", ")
    };
    let properties = sorted(allowed.properties);
    let blocks = sorted(allowed.blocks);
    match (properties.is_empty(), blocks.is_empty()) {
        (true, true) => "no properties or blocks are allowed in this block".to_owned(),
        (false, true) => format!("allowed properties here: {properties}; no blocks"),
        (true, false) => format!("no properties here; allowed blocks here: {blocks}"),
        (false, false) => {
            format!("allowed properties here: {properties}; allowed blocks here: {blocks}")
        }
    }
}

/// An error for a word that is not one of `choices`.
pub fn unknown_word(word: &str, span: Span, choices: &[&str], what: &str) -> Diagnostic {
    let diagnostic = Diagnostic::error(
        codes::UNKNOWN_WORD,
        format!("`{word}` is not a valid {what}"),
        span,
    )
    .with_label("unknown choice");
    match did_you_mean(word, choices) {
        Some(suggestion) => diagnostic.with_help(format!(
            "did you mean `{suggestion}`? Choices: {}",
            choices.join(", ")
        )),
        None => diagnostic.with_help(format!("choices: {}", choices.join(", "))),
    }
}

fn shape_error(property: &Property, found: &Value, wanted: &str) -> Diagnostic {
    Diagnostic::error(
        codes::WRONG_SHAPE,
        format!(
            "`{}` expects {wanted}, found {}",
            property.name.text,
            describe(found)
        ),
        property.value_span,
    )
    .with_label(describe(found))
    .with_secondary(
        property.name.span,
        format!("`{}` expects {wanted}", property.name.text),
    )
}

/// The one error for a list whose elements do not carry the unit `expected` asks for, as a
/// class: plain numbers next to elements with a unit (`[l1, 0, 0]`), or a list of plain
/// numbers without a unit after `]` (`[0.3, 0, 0]`). Either way the help rewrites the list.
fn list_unit_problem(
    property: &Property,
    elements: &[Element],
    expected: Expected,
) -> Option<Diagnostic> {
    if expected.dimension.is_dimensionless() {
        return None;
    }
    let is_plain = |element: &Element| {
        matches!(&element.value, Value::Scalar(quantity) if quantity.dimension.is_dimensionless())
            && element.written.unit.is_none()
    };
    let plain: Vec<&Element> = elements
        .iter()
        .filter(|element| is_plain(element))
        .collect();
    if plain.is_empty() {
        return None;
    }
    let name = &property.name.text;
    let spelling = expected.spelling;
    let with_units: Vec<String> = elements
        .iter()
        .map(|element| {
            if is_plain(element) {
                format!("{} {spelling}", element.written.text)
            } else {
                element.written.text.clone()
            }
        })
        .collect();
    let each = format!("[{}]", with_units.join(", "));
    let first = plain[0];
    let diagnostic = if plain.len() == elements.len() {
        let numbers: Vec<&str> = elements.iter().map(|e| e.written.text.as_str()).collect();
        Diagnostic::error(
            codes::WRONG_UNIT,
            format!("`{name}` expects {spelling}, found a list of plain numbers"),
            property.value_span,
        )
        .with_label("no unit")
        .with_help(format!(
            "put the unit after `]`, where it applies to every element: `{name} = [{}] {spelling};`",
            numbers.join(", ")
        ))
    } else {
        let mut diagnostic = Diagnostic::error(
            codes::WRONG_UNIT,
            format!("`{name}` expects {spelling}, but some elements of the list are plain numbers"),
            first.span,
        )
        .with_label("a plain number, no unit");
        for element in &plain[1..] {
            diagnostic = diagnostic.with_secondary(element.span, "a plain number, no unit");
        }
        diagnostic.with_help(format!(
            "a list takes one unit after `]` for plain numbers, or a unit on every element: \
             write `{name} = {each};`"
        ))
    };
    Some(diagnostic.with_secondary(property.name.span, format!("`{name}` expects {spelling}")))
}

/// Converts one value (a property's or a list element's, written as `written`) to a checked
/// SI number.
pub fn scalar_value(
    property: &Property,
    value: &Value,
    span: Span,
    written: &Written,
    expected: Expected,
    range: Range,
    context: &mut Context,
) -> Option<f64> {
    let quantity = match value {
        Value::Scalar(quantity) => *quantity,
        Value::Invalid => return None,
        Value::Word(word) => {
            context.report(
                Diagnostic::error(
                    codes::UNKNOWN_CONSTANT,
                    format!("`{word}` is not a constant"),
                    span,
                )
                .with_label(format!(
                    "`{}` expects a value in {}",
                    property.name.text, expected.spelling
                ))
                .with_help(format!(
                    "write a number with a unit, or define `let {word} = ...;` before this block"
                )),
            );
            return None;
        }
        other => {
            context.report(shape_error(
                property,
                other,
                &format!("a single value in {}", expected.spelling),
            ));
            return None;
        }
    };
    if quantity.dimension != expected.dimension {
        context.report(wrong_unit(
            property,
            written,
            quantity,
            span,
            expected,
            context.torque_constant,
        ));
        return None;
    }
    let value = quantity.value;
    if value != 0.0 && value.abs() < f64::MIN_POSITIVE {
        context.report(
            Diagnostic::error(
                codes::SUBNORMAL,
                format!(
                    "`{}` is {value:e} {} in SI, below the smallest normal float (2.2e-308)",
                    property.name.text, expected.spelling
                ),
                span,
            )
            .with_label(
                "too small to compute with: its precision is lost and its reciprocal is infinite",
            )
            .with_help("check the exponent and the unit; write 0 if zero is meant"),
        );
        return None;
    }
    let problem = match range {
        Range::Positive if value <= 0.0 => Some(("must be positive", codes::NOT_POSITIVE)),
        Range::NonNegative if value < 0.0 => Some(("must not be negative", codes::NEGATIVE)),
        _ => None,
    };
    if let Some((requirement, code)) = problem {
        context.report(
            Diagnostic::error(
                code,
                format!(
                    "`{}` {requirement}, found {}",
                    property.name.text,
                    pretty(value)
                ),
                span,
            )
            .with_label(format!("{} {} in SI", pretty(value), expected.spelling))
            .with_secondary(
                property.name.span,
                format!("`{}` {requirement}", property.name.text),
            )
            .with_help(range_help(&property.name.text, range)),
        );
        return None;
    }
    if let Some(warning) = crate::plausible::magnitude_warning(property, value, span, expected) {
        context.report(warning);
    }
    Some(value)
}

fn range_help(name: &str, range: Range) -> String {
    match (name, range) {
        ("inertia" | "rotor_inertia" | "nominal_inertia", _) => {
            "a physical inertia is positive; check the sign and the exponent".to_owned()
        }
        ("mass", _) => "a mass is zero (a massless link) or positive; check the sign".to_owned(),
        ("sample_time", _) => "give the control period, e.g. `sample_time = 1 ms;`".to_owned(),
        (_, Range::NonNegative) => {
            format!("`{name}` is a magnitude; write it as zero or a positive value")
        }
        _ => format!("give `{name}` a value greater than zero"),
    }
}

/// The dimension-mismatch error, quoting the unit as written, with targeted advice for the
/// usual confusions: a translational coupling, Hz for rad/s, a rate for a period, a torque
/// gain for a current gain (converted with `torque_constant` when it is known), a number
/// without its unit.
pub fn wrong_unit(
    property: &Property,
    written: &Written,
    quantity: crate::units::Quantity,
    span: Span,
    expected: Expected,
    torque_constant: Option<f64>,
) -> Diagnostic {
    let name = &property.name.text;
    let (si_value, found) = (quantity.value, quantity.dimension);
    let found_text = written.unit.clone().unwrap_or_else(|| readable(found));
    let current_gains = [expect::PID_KP, expect::PID_KI, expect::PID_KD];
    let torque_gain = current_gains.contains(&expected)
        && Some(found) == expected.dimension.times(expect::TORQUE_CONSTANT.dimension);
    let per_second = expect::ANGULAR_RATE.dimension;
    let hertz = expect::RATE.dimension;
    // The value as written, ready to be multiplied: `spring`, `1.62 kN/m`, `(a + b)`.
    let factor = if written.text.contains(['+', '-']) && !written.text.starts_with('-') {
        format!("({})", written.text)
    } else {
        written.text.clone()
    };
    let help = if expected.dimension == expect::ROTARY_STIFFNESS.dimension
        && found == Dimension::mechanical(1, 0, -2, 0)
    {
        format!(
            "this is a translational stiffness (N/m); a rotary coupling needs N*m/rad: multiply \
             by the lever radius squared, e.g. `{name} = {factor} * (30 mm)^2;` for springs at 30 mm"
        )
    } else if expected.dimension == expect::ROTARY_DAMPING.dimension
        && found == Dimension::mechanical(1, 0, -1, 0)
    {
        format!(
            "this is a translational damping (N*s/m); a rotary coupling needs N*m*s/rad: multiply \
             by the lever radius squared, e.g. `{name} = {factor} * (30 mm)^2;` for dampers at 30 mm"
        )
    } else if expected.dimension == per_second && found == hertz {
        let rad_per_second = si_value * std::f64::consts::TAU;
        format!(
            "{} Hz = {} rad/s; write {} rad/s or 2*pi*{} rad/s",
            pretty(si_value),
            pretty(rad_per_second),
            pretty(rad_per_second),
            pretty(si_value)
        )
    } else if expected.dimension == Dimension::TIME && (found == hertz || found == per_second) {
        format!(
            "`{name}` is a period; a rate of {} Hz is a period of {} s: write `{name} = {} s;` or `sample_rate = {} Hz;`",
            pretty(si_value),
            pretty(1.0 / si_value),
            pretty(1.0 / si_value),
            pretty(si_value)
        )
    } else if expected.dimension == hertz && found == Dimension::TIME {
        format!(
            "`{name}` is a rate; for a period of {} s write `sample_time = {} s;`",
            pretty(si_value),
            pretty(si_value)
        )
    } else if torque_gain {
        let spelling = expected.spelling;
        match torque_constant {
            Some(torque_constant) => format!(
                "`{name}` is a current gain, in {spelling}; a torque gain becomes one by dividing by \
                 the torque constant: with the actuator's {} N*m/A this is {} {spelling}, so write \
                 `{name} = {} {spelling};`",
                pretty(torque_constant),
                pretty(si_value / torque_constant),
                pretty(si_value / torque_constant)
            ),
            None => format!(
                "`{name}` is a current gain, in {spelling}; a torque gain becomes one by dividing by \
                 the actuator's torque constant: `{name} = {} / (... N*m/A);`",
                written.text
            ),
        }
    } else if found.is_dimensionless() && written.unit.is_none() && is_number(&written.text) {
        format!(
            "a number needs its unit directly after it: `{name} = {} {};`",
            written.text, expected.spelling
        )
    } else {
        format!("write `{name}` in {}", expected.spelling)
    };
    let message = if written.unit.is_some() || written.text.is_empty() {
        format!(
            "`{name}` expects {}, found a value in {found_text}",
            expected.spelling
        )
    } else if found.is_dimensionless() {
        format!(
            "`{name}` expects {}, found `{}`, which has no unit",
            expected.spelling, written.text
        )
    } else {
        format!(
            "`{name}` expects {}, found `{}`, a value in {found_text}",
            expected.spelling, written.text
        )
    };
    let label = if found.is_dimensionless() {
        "this has no unit".to_owned()
    } else {
        format!("this is in {found_text}")
    };
    Diagnostic::error(codes::WRONG_UNIT, message, span)
        .with_label(label)
        .with_secondary(
            property.name.span,
            format!("`{name}` expects {}", expected.spelling),
        )
        .with_help(help)
}

/// True when `text` is a plain number literal (`5`, `0.5`, `1e-3`).
fn is_number(text: &str) -> bool {
    !text.is_empty() && text.parse::<f64>().is_ok()
}
