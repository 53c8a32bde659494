//! Evaluation: the syntax tree in, a tree of blocks whose properties are *values* out.
//!
//! Every property expression is evaluated here, with `let` constants, `pi`, units and
//! dimension-checked arithmetic, so the lowering only ever sees numbers in SI with their
//! dimension, words, lists and tables. Errors are collected; a property whose expression had
//! an error becomes [`Value::Invalid`], which the lowering skips silently so that one mistake
//! is reported once.
//!
//! Scoping: a `let` is visible after its definition, in its block and every block nested in
//! it; an inner `let` may shadow an outer one. A `let` that is never used is a warning. A
//! `let` whose value names itself, with no outer constant of that name to refer to
//! (`let lever = lever;`), is an error at the definition. Each scope indexes its names, so a
//! file of `n` constants is evaluated in `O(n)` lookups, not `O(n²)`.
//!
//! Arithmetic rules: `+`/`-` need equal dimensions; `*`/`/` combine dimensions; `a^b` needs a
//! dimensionless `b`, and an integer `b` when `a` has a dimension. Lists and tables take no
//! part in arithmetic. A unit after a list applies to every element, which must then be a
//! plain number.
//!
//! Every property and list element keeps how it was written ([`Written`]), so that a later
//! error can quote the user's own unit instead of SI base units. A unit written with spaces
//! around `*` or `/` (`0.05 A * s / rad`) parses as a product with names that are not
//! constants; when those names are units, that is reported as one [`codes::SPACED_UNIT`]
//! error for the whole product, with the product rewritten (`0.05 A*s/rad`).

use std::collections::HashMap;

use crate::codes;
use crate::diag::{Diagnostic, Span};
use crate::lower::common::Context;
use crate::suggest::did_you_mean;
use crate::syntax::{self, BracketEntry, Expr, ExprKind, Ident, Item, Operator};
use crate::units::{self, Dimension, Quantity};

/// An evaluated property value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number with a dimension, in SI.
    Scalar(Quantity),
    /// A bare word: an enum choice (`kalman`) or a reference to a name (`m3`).
    Word(String),
    /// `[a, b, c]`.
    List(Vec<Element>),
    /// `[v => f, ...]`.
    Table(Vec<TableRow>),
    /// The expression had an error, already reported.
    Invalid,
}

/// One element of a list.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// A scalar or a word.
    pub value: Value,
    /// Where it was written.
    pub span: Span,
    /// How it was written.
    pub written: Written,
}

/// How a value was written, for messages.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Written {
    /// The expression as written, white space collapsed to single spaces.
    pub text: String,
    /// The unit written with it, when the value is a number with its unit (`0.5 N*m/rad`,
    /// also negated) or a list element under a unit after `]`.
    pub unit: Option<String>,
}

/// One row of a friction table.
#[derive(Debug, Clone, PartialEq)]
pub struct TableRow {
    /// The velocity.
    pub velocity: Quantity,
    /// The friction at that velocity.
    pub torque: Quantity,
    /// Span of the velocity.
    pub velocity_span: Span,
    /// Span of the friction value.
    pub torque_span: Span,
}

/// An evaluated property.
#[derive(Debug, Clone, PartialEq)]
pub struct Property {
    /// Its name.
    pub name: Ident,
    /// Its value.
    pub value: Value,
    /// Span of the value expression.
    pub value_span: Span,
    /// How the value was written.
    pub written: Written,
    /// The `± width` written after the value, if any.
    pub uncertainty: Option<PropertyUncertainty>,
}

/// The `± width` (or `± width %`) of a property, evaluated; the lowering decides whether the
/// property may be uncertain and turns the width into bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct PropertyUncertainty {
    /// The width, in SI (a plain number for `%`); `None` when its expression had an error,
    /// already reported.
    pub width: Option<Quantity>,
    /// True for `± width %`: a width relative to the value, in percent.
    pub percent: bool,
    /// From the `±` to the end of the width.
    pub span: Span,
    /// How the width was written.
    pub written: Written,
}

/// An evaluated block.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// The first header word.
    pub kind: Ident,
    /// The other header words.
    pub words: Vec<Ident>,
    /// Span of the header.
    pub header_span: Span,
    /// Properties in source order.
    pub properties: Vec<Property>,
    /// Nested blocks in source order.
    pub blocks: Vec<Node>,
}

struct LetEntry {
    name: Ident,
    value: Value,
    used: bool,
}

/// The constants of one block, in definition order, indexed by name.
#[derive(Default)]
struct Scope {
    entries: Vec<LetEntry>,
    index: HashMap<String, usize>,
}

/// The evaluator's state: the source text, the `let` scopes and where diagnostics go.
struct Evaluator<'s, 'c> {
    source: &'s str,
    scopes: Vec<Scope>,
    context: &'c mut Context,
}

/// Evaluates a parsed file into its top-level [`Node`] (kind = the plant keyword); `source`
/// is the text `file` was parsed from.
pub fn evaluate(file: &syntax::File, source: &str, context: &mut Context) -> Node {
    let mut evaluator = Evaluator {
        source,
        scopes: Vec::new(),
        context,
    };
    let header_span = Span::new(file.kind.span.start, file.name_span.end);
    evaluator.block(file.kind.clone(), Vec::new(), header_span, &file.items)
}

impl Evaluator<'_, '_> {
    /// The source text of `span`, white space collapsed to single spaces.
    fn text(&self, span: Span) -> String {
        self.source
            .get(span.start..span.end)
            .unwrap_or_default()
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// How `expr` was written; `list_unit` is the unit after the `]` of the list it is in.
    fn written(&self, expr: &Expr, list_unit: Option<Span>) -> Written {
        let mut inner = expr;
        while let ExprKind::Negate(negated) = &inner.kind {
            inner = negated;
        }
        let unit = match &inner.kind {
            ExprKind::Quantity {
                unit: Some(unit), ..
            } => Some(unit.span),
            _ => list_unit,
        };
        Written {
            text: self.text(expr.span),
            unit: unit.map(|span| self.text(span)),
        }
    }

    fn block(&mut self, kind: Ident, words: Vec<Ident>, header_span: Span, items: &[Item]) -> Node {
        self.scopes.push(Scope::default());
        let mut node = Node {
            kind,
            words,
            header_span,
            properties: Vec::new(),
            blocks: Vec::new(),
        };
        for item in items {
            match item {
                Item::Let(binding) => {
                    let name = &binding.name;
                    let value = if self.lookup_quietly(&name.text).is_none()
                        && mentions(&binding.value, &name.text)
                    {
                        self.error(
                            Diagnostic::error(
                                codes::SELF_REFERENCE,
                                format!("`{}` is defined in terms of itself", name.text),
                                binding.value.span,
                            )
                            .with_label(format!("uses `{}`, which is being defined", name.text))
                            .with_secondary(name.span, "defined here")
                            .with_help(format!(
                                "give `{}` a value that does not use it, e.g. `let {} = 30 mm;`",
                                name.text, name.text
                            )),
                        );
                        Value::Invalid
                    } else {
                        self.value(&binding.value)
                    };
                    if let Some(uncertainty) = &binding.uncertainty {
                        self.error(uncertain_let(&name.text, uncertainty.span));
                    }
                    self.define(name, value);
                }
                Item::Property(binding) => {
                    let value = self.value(&binding.value);
                    let uncertainty =
                        binding
                            .uncertainty
                            .as_ref()
                            .map(|uncertainty| PropertyUncertainty {
                                width: self.scalar(&uncertainty.width),
                                percent: uncertainty.percent,
                                span: uncertainty.span,
                                written: self.written(&uncertainty.width, None),
                            });
                    node.properties.push(Property {
                        name: binding.name.clone(),
                        value,
                        value_span: binding.value.span,
                        written: self.written(&binding.value, None),
                        uncertainty,
                    });
                }
                Item::Block(block) => {
                    let child = self.block(
                        block.kind.clone(),
                        block.words.clone(),
                        block.header_span,
                        &block.items,
                    );
                    node.blocks.push(child);
                }
            }
        }
        for entry in self.scopes.pop().unwrap_or_default().entries {
            if !entry.used {
                self.error(
                    Diagnostic::warning(
                        codes::UNUSED_LET,
                        format!("the constant `{}` is never used", entry.name.text),
                        entry.name.span,
                    )
                    .with_label("defined here")
                    .with_help("remove it, or use it in a property"),
                );
            }
        }
        node
    }

    /// Adds a constant to the innermost scope, or reports that it is defined twice there.
    fn define(&mut self, name: &Ident, value: Value) {
        let Some(scope) = self.scopes.last_mut() else {
            return;
        };
        if let Some(&previous) = scope.index.get(&name.text) {
            let previous = scope.entries[previous].name.span;
            let diagnostic = Diagnostic::duplicate(
                format!("`{}` is defined twice in the same block", name.text),
                name.span,
                previous,
                "defined",
            )
            .with_help("rename one of the constants");
            self.error(diagnostic);
            return;
        }
        scope.index.insert(name.text.clone(), scope.entries.len());
        scope.entries.push(LetEntry {
            name: name.clone(),
            value,
            used: false,
        });
    }

    /// The constant `name` visible here, marked as used.
    fn lookup(&mut self, name: &str) -> Option<Value> {
        for scope in self.scopes.iter_mut().rev() {
            if let Some(&index) = scope.index.get(name) {
                let entry = &mut scope.entries[index];
                entry.used = true;
                return Some(entry.value.clone());
            }
        }
        None
    }

    /// Whether a constant `name` is visible here, without marking it used.
    fn lookup_quietly(&self, name: &str) -> Option<&Value> {
        self.scopes.iter().rev().find_map(|scope| {
            scope
                .index
                .get(name)
                .map(|&index| &scope.entries[index].value)
        })
    }

    /// True when `name` is a `let` constant in scope (without marking it used).
    fn is_constant(&self, name: &str) -> bool {
        self.lookup_quietly(name).is_some()
    }

    fn visible_constants(&self) -> Vec<&str> {
        let mut names: Vec<&str> = self
            .scopes
            .iter()
            .flat_map(|scope| &scope.entries)
            .map(|entry| entry.name.text.as_str())
            .collect();
        names.push("pi");
        names
    }

    fn error(&mut self, diagnostic: Diagnostic) {
        self.context.report(diagnostic);
    }

    /// Evaluates a property's right-hand side: any value shape.
    fn value(&mut self, expr: &Expr) -> Value {
        let value = match &expr.kind {
            ExprKind::Name(name) => match self.lookup(name) {
                Some(value) => value,
                None if name == "pi" => Value::Scalar(Quantity::number(std::f64::consts::PI)),
                None => Value::Word(name.clone()),
            },
            ExprKind::Bracket { entries, unit } => self.bracket(expr.span, entries, unit.as_ref()),
            _ => match self.scalar(expr) {
                Some(quantity) => Value::Scalar(quantity),
                None => Value::Invalid,
            },
        };
        if let Value::Scalar(quantity) = value {
            if !quantity.value.is_finite() {
                self.error(not_finite(expr.span, quantity.value));
                return Value::Invalid;
            }
        }
        value
    }

    fn bracket(
        &mut self,
        span: Span,
        entries: &[BracketEntry],
        unit: Option<&syntax::UnitExpr>,
    ) -> Value {
        let rows = entries
            .iter()
            .filter(|entry| entry.result.is_some())
            .count();
        if rows > 0 && rows < entries.len() {
            self.error(
                Diagnostic::error(
                    codes::WRONG_SHAPE,
                    "a bracket mixes list elements and `=>` table rows",
                    span,
                )
                .with_label("mixed list and table")
                .with_help(
                    "a friction table has `velocity => friction` in every row; a list has none",
                ),
            );
            return Value::Invalid;
        }
        let list_unit = match unit.map(units::evaluate_unit) {
            None => None,
            Some(Ok(unit_value)) => Some((unit_value, unit.map_or(span, |unit| unit.span))),
            Some(Err(error)) => {
                self.error(unit_error(error, self.context.keeps_errors()));
                return Value::Invalid;
            }
        };
        if rows > 0 {
            if let Some((_, unit_span)) = list_unit {
                self.error(
                    Diagnostic::error(codes::WRONG_SHAPE, "a unit after a friction table is not allowed", unit_span)
                        .with_label("unit after `]`")
                        .with_help("give each velocity and friction value its own unit: `[-1 rad/s => -0.2 N*m, ...]`"),
                );
                return Value::Invalid;
            }
            let mut table = Vec::new();
            let mut valid = true;
            for entry in entries {
                let velocity = self.finite_scalar(&entry.value);
                let torque = entry
                    .result
                    .as_ref()
                    .and_then(|result| self.finite_scalar(result));
                match (velocity, torque, &entry.result) {
                    (Some(velocity), Some(torque), Some(result)) => table.push(TableRow {
                        velocity,
                        torque,
                        velocity_span: entry.value.span,
                        torque_span: result.span,
                    }),
                    _ => valid = false,
                }
            }
            return if valid {
                Value::Table(table)
            } else {
                Value::Invalid
            };
        }
        let mut elements = Vec::new();
        let mut valid = true;
        for entry in entries {
            let element = match &entry.value.kind {
                ExprKind::Bracket { .. } => {
                    self.error(
                        Diagnostic::error(
                            codes::WRONG_SHAPE,
                            "lists cannot be nested",
                            entry.value.span,
                        )
                        .with_label("a list inside a list"),
                    );
                    Value::Invalid
                }
                _ => self.value(&entry.value),
            };
            let element = match (element, list_unit) {
                (Value::Scalar(quantity), Some((unit_value, unit_span))) => {
                    if quantity.dimension.is_dimensionless() {
                        // A plain literal takes the unit the way `30 mm` does, rounded once;
                        // a computed element is scaled.
                        let value = match &entry.value.kind {
                            ExprKind::Quantity {
                                number, unit: None, ..
                            } => unit_value.apply_to_literal(number),
                            _ => quantity.value * unit_value.scale(),
                        };
                        Value::Scalar(Quantity {
                            value,
                            dimension: unit_value.dimension,
                        })
                    } else {
                        let written = self.written(&entry.value, None);
                        let own = written
                            .unit
                            .unwrap_or_else(|| units::readable(quantity.dimension));
                        let fixed = self.list_with_units(entries, unit_span);
                        self.error(
                            Diagnostic::error(
                                codes::WRONG_UNIT,
                                "a list element has its own unit and the list has one too",
                                entry.value.span,
                            )
                            .with_label(format!("this is already in {own}"))
                            .with_secondary(unit_span, "this unit applies to every element")
                            .with_help(format!(
                                "give every element its own unit and none after `]`: `{fixed}`; \
                                 or write only plain numbers before the unit"
                            )),
                        );
                        Value::Invalid
                    }
                }
                (Value::Word(word), Some((_, unit_span))) => {
                    self.error(
                        Diagnostic::error(
                            codes::UNKNOWN_CONSTANT,
                            format!("`{word}` is not a constant"),
                            entry.value.span,
                        )
                        .with_label("not a number")
                        .with_secondary(unit_span, "a unit needs numbers")
                        .with_help(self.constant_help(&word)),
                    );
                    Value::Invalid
                }
                (element, _) => element,
            };
            if element == Value::Invalid {
                valid = false;
            }
            elements.push(Element {
                value: element,
                span: entry.value.span,
                written: self.written(&entry.value, list_unit.map(|(_, span)| span)),
            });
        }
        if valid {
            Value::List(elements)
        } else {
            Value::Invalid
        }
    }

    /// The list `entries` rewritten with the unit at `unit_span` moved onto each plain-number
    /// element: `[l1, 0, 0] m` becomes `[l1, 0 m, 0 m]`.
    fn list_with_units(&self, entries: &[BracketEntry], unit_span: Span) -> String {
        let unit = self.text(unit_span);
        let elements: Vec<String> = entries
            .iter()
            .map(|entry| {
                let text = self.text(entry.value.span);
                match &entry.value.kind {
                    ExprKind::Quantity { unit: None, .. } => format!("{text} {unit}"),
                    _ => text,
                }
            })
            .collect();
        format!("[{}]", elements.join(", "))
    }

    /// True when `expr` is a name that is not a `let` constant but is a unit (`s`), or such a
    /// name raised to a whole number (`s^2`).
    fn is_unit_not_constant(&self, expr: &Expr) -> bool {
        match &expr.kind {
            ExprKind::Name(name) => {
                name != "pi" && !self.is_constant(name) && units::lookup_unit(name).is_some()
            }
            ExprKind::Power(base, exponent) => {
                let whole = match &exponent.kind {
                    ExprKind::Quantity {
                        number, unit: None, ..
                    } => number.parse::<i32>().is_ok(),
                    ExprKind::Negate(inner) => matches!(
                        &inner.kind,
                        ExprKind::Quantity { number, unit: None, .. } if number.parse::<i32>().is_ok()
                    ),
                    _ => false,
                };
                whole && self.is_unit_not_constant(base)
            }
            _ => false,
        }
    }

    /// The units among the factors of a product that are read as constants because they were
    /// written after a space (`0.05 A * s / rad`, `1 kg*m / s^2`), as written.
    fn spaced_units(&self, rest: &[(Operator, Expr)]) -> Vec<(Operator, String, Span)> {
        rest.iter()
            .filter(|(_, operand)| self.is_unit_not_constant(operand))
            .map(|(operator, operand)| (*operator, self.text(operand.span), operand.span))
            .collect()
    }

    /// The error for a product whose unit was written with spaces, with the product rewritten
    /// so that the unit follows the number without spaces.
    fn spaced_unit_error(
        &self,
        first: &Expr,
        rest: &[(Operator, Expr)],
        spaced: &[(Operator, String, Span)],
    ) -> Diagnostic {
        let names: Vec<String> = spaced
            .iter()
            .map(|(_, name, _)| format!("`{name}`"))
            .collect();
        let mut diagnostic = Diagnostic::error(
            codes::SPACED_UNIT,
            format!(
                "units are written without spaces: {} here {} read as {}",
                names.join(" and "),
                if names.len() == 1 { "is" } else { "are" },
                if names.len() == 1 {
                    "a constant"
                } else {
                    "constants"
                }
            ),
            spaced[0].2,
        )
        .with_label("a unit after a space");
        for (_, _, span) in &spaced[1..] {
            diagnostic = diagnostic.with_secondary(*span, "a unit after a space");
        }
        let ExprKind::Quantity { number, unit, .. } = &first.kind else {
            return diagnostic.with_help(
                "write the unit directly after its number, without spaces: `2 N*m/rad`, not \
                 `2 * N * m / rad`",
            );
        };
        let mut unit_text = unit
            .as_ref()
            .map_or_else(String::new, |unit| self.text(unit.span));
        for (operator, name, _) in spaced {
            let symbol = if *operator == Operator::Divide {
                "/"
            } else {
                "*"
            };
            if unit_text.is_empty() {
                unit_text = if symbol == "/" {
                    format!("1/{name}")
                } else {
                    name.clone()
                };
            } else {
                unit_text = format!("{unit_text}{symbol}{name}");
            }
        }
        let mut fixed = format!("{number} {unit_text}");
        for (operator, operand) in rest {
            if spaced.iter().any(|(_, _, span)| *span == operand.span) {
                continue;
            }
            let symbol = if *operator == Operator::Divide {
                "/"
            } else {
                "*"
            };
            fixed = format!("{fixed} {symbol} {}", self.text(operand.span));
        }
        diagnostic.with_help(format!(
            "write `{fixed}`: a space ends a unit, so `*` and `/` with spaces multiply by constants"
        ))
    }

    fn constant_help(&self, word: &str) -> String {
        // Past the error limit the diagnostic is only counted: skip the search.
        let suggestion = if self.context.keeps_errors() {
            did_you_mean(word, &self.visible_constants())
        } else {
            None
        };
        match suggestion {
            Some(suggestion) => format!(
                "did you mean `{suggestion}`? Constants are defined with `let {word} = ...;` before use"
            ),
            None => format!("define it first with `let {word} = ...;`"),
        }
    }

    fn finite_scalar(&mut self, expr: &Expr) -> Option<Quantity> {
        let quantity = self.scalar(expr)?;
        if quantity.value.is_finite() {
            Some(quantity)
        } else {
            self.error(not_finite(expr.span, quantity.value));
            None
        }
    }

    /// Evaluates an expression that must be a single number.
    fn scalar(&mut self, expr: &Expr) -> Option<Quantity> {
        match &expr.kind {
            ExprKind::Quantity {
                number,
                number_span,
                unit,
            } => {
                let unit_value = match unit.as_ref().map(units::evaluate_unit) {
                    None => None,
                    Some(Ok(unit_value)) => Some(unit_value),
                    Some(Err(error)) => {
                        self.error(unit_error(error, self.context.keeps_errors()));
                        return None;
                    }
                };
                let value = match unit_value {
                    None => number.parse::<f64>().unwrap_or(f64::NAN),
                    Some(unit_value) => unit_value.apply_to_literal(number),
                };
                let dimension =
                    unit_value.map_or(Dimension::NONE, |unit_value| unit_value.dimension);
                match value {
                    value if value.is_finite() => Some(Quantity { value, dimension }),
                    _ => {
                        self.error(
                            Diagnostic::error(
                                codes::NOT_FINITE,
                                format!("the number `{number}` is too large to represent"),
                                *number_span,
                            )
                            .with_label("overflows to infinity")
                            .with_help(
                                "a 64-bit float holds at most about 1.8e308; check the exponent",
                            ),
                        );
                        None
                    }
                }
            }
            ExprKind::Name(name) => match self.lookup(name) {
                Some(Value::Scalar(quantity)) => Some(quantity),
                Some(Value::Invalid) => None,
                Some(other) => {
                    self.error(
                        Diagnostic::error(
                            codes::WRONG_SHAPE,
                            format!(
                                "`{name}` is {} and cannot be used in arithmetic",
                                describe(&other)
                            ),
                            expr.span,
                        )
                        .with_label("not a single number"),
                    );
                    None
                }
                None if name == "pi" => Some(Quantity::number(std::f64::consts::PI)),
                None => {
                    let help = self.constant_help(name);
                    self.error(
                        Diagnostic::error(
                            codes::UNKNOWN_CONSTANT,
                            format!("`{name}` is not a constant"),
                            expr.span,
                        )
                        .with_label("unknown name in arithmetic")
                        .with_help(help),
                    );
                    None
                }
            },
            ExprKind::Negate(inner) => {
                let quantity = self.scalar(inner)?;
                Some(Quantity {
                    value: -quantity.value,
                    dimension: quantity.dimension,
                })
            }
            ExprKind::Sum(first, rest) => {
                let mut total = self.scalar(first);
                for (operator, operand) in rest {
                    let right = self.scalar(operand);
                    total = match (total, right) {
                        (Some(left), Some(right)) if left.dimension == right.dimension => {
                            Some(Quantity {
                                value: if *operator == Operator::Add {
                                    left.value + right.value
                                } else {
                                    left.value - right.value
                                },
                                dimension: left.dimension,
                            })
                        }
                        (Some(left), Some(right)) => {
                            self.error(
                                Diagnostic::error(
                                    codes::INVALID_ARITHMETIC,
                                    "cannot add or subtract values of different dimensions",
                                    operand.span,
                                )
                                .with_label(format!("this is in {}", right.dimension))
                                .with_secondary(
                                    first.span,
                                    format!("the sum so far is in {}", left.dimension),
                                )
                                .with_help("check the units of both terms"),
                            );
                            None
                        }
                        _ => None,
                    };
                }
                total
            }
            ExprKind::Product(first, rest) => {
                let spaced = self.spaced_units(rest);
                if !spaced.is_empty() {
                    // The other factors are still evaluated, for their own errors and so that
                    // the constants among them count as used.
                    self.scalar(first);
                    for (_, operand) in rest {
                        if !self.is_unit_not_constant(operand) {
                            self.scalar(operand);
                        }
                    }
                    let diagnostic = self.spaced_unit_error(first, rest, &spaced);
                    self.error(diagnostic);
                    return None;
                }
                let mut total = self.scalar(first);
                for (operator, operand) in rest {
                    let right = self.scalar(operand);
                    total = match (total, right) {
                        (Some(left), Some(right)) => {
                            let (value, dimension) = if *operator == Operator::Divide {
                                (
                                    left.value / right.value,
                                    left.dimension.divided_by(right.dimension),
                                )
                            } else {
                                (
                                    left.value * right.value,
                                    left.dimension.times(right.dimension),
                                )
                            };
                            match dimension {
                                Some(dimension) => Some(Quantity { value, dimension }),
                                None => {
                                    self.error(exponent_out_of_range(
                                        Span::new(first.span.start, operand.span.end),
                                        "this product",
                                    ));
                                    None
                                }
                            }
                        }
                        _ => None,
                    };
                }
                total
            }
            ExprKind::Power(base, exponent) => {
                let base_value = self.scalar(base);
                let exponent_value = self.scalar(exponent);
                let (base_value, exponent_value) = (base_value?, exponent_value?);
                if !exponent_value.dimension.is_dimensionless() {
                    self.error(
                        Diagnostic::error(
                            codes::INVALID_ARITHMETIC,
                            "an exponent must be a plain number",
                            exponent.span,
                        )
                        .with_label(format!("this is in {}", exponent_value.dimension)),
                    );
                    return None;
                }
                if base_value.dimension.is_dimensionless() {
                    return Some(Quantity::number(
                        base_value.value.powf(exponent_value.value),
                    ));
                }
                let power = exponent_value.value;
                if power.fract() == 0.0 && power.abs() > f64::from(units::MAX_EXPONENT) {
                    self.error(exponent_out_of_range(expr.span, "this power"));
                    return None;
                }
                if power.fract() != 0.0 {
                    self.error(
                        Diagnostic::error(
                            codes::INVALID_ARITHMETIC,
                            "a value with a unit can only be raised to a whole power",
                            exponent.span,
                        )
                        .with_label(format!("`{power}` is not a whole number"))
                        .with_secondary(base.span, format!("this is in {}", base_value.dimension)),
                    );
                    return None;
                }
                // `power` is a whole number within ±MAX_EXPONENT, so the conversion is exact.
                let power = power as i32;
                let Some(dimension) = base_value.dimension.powi(power) else {
                    self.error(exponent_out_of_range(expr.span, "this power"));
                    return None;
                };
                Some(Quantity {
                    value: base_value.value.powi(power),
                    dimension,
                })
            }
            ExprKind::Bracket { .. } => {
                self.error(
                    Diagnostic::error(
                        codes::WRONG_SHAPE,
                        "a list cannot be used in arithmetic",
                        expr.span,
                    )
                    .with_label("list in an expression"),
                );
                None
            }
        }
    }
}

/// The error for `let name = value ± width;`: a constant has no uncertainty of its own.
fn uncertain_let(name: &str, span: Span) -> Diagnostic {
    Diagnostic::error(
        codes::UNCERTAINTY_ON_LET,
        format!("the constant `{name}` cannot carry an uncertainty"),
        span,
    )
    .with_label("an uncertainty on a `let`")
    .with_help(format!(
        "write the uncertainty on the property that uses `{name}`, e.g. `stiffness = {name} ± 20 %;`"
    ))
}

fn not_finite(span: Span, value: f64) -> Diagnostic {
    let what = if value.is_nan() {
        "not a number (NaN)"
    } else {
        "infinite"
    };
    Diagnostic::error(codes::NOT_FINITE, format!("this value is {what}"), span)
        .with_label(format!("evaluates to {value}"))
        .with_help("check for a division by zero or an overflowing power")
}

/// The diagnostic of a unit that cannot be evaluated; `suggest` selects the "did you mean"
/// search (skipped for an error past the limit, which is only counted).
pub(crate) fn unit_error(error: units::UnitError, suggest: bool) -> Diagnostic {
    match error {
        units::UnitError::Unknown(name, span) => unknown_unit(&name, span, suggest),
        units::UnitError::Exponent(span) => exponent_out_of_range(span, "this unit"),
    }
}

fn exponent_out_of_range(span: Span, what: &str) -> Diagnostic {
    let limit = units::MAX_EXPONENT;
    Diagnostic::error(
        codes::EXPONENT_OUT_OF_RANGE,
        format!("{what} has a dimension exponent beyond ±{limit}"),
        span,
    )
    .with_label(format!("an exponent outside -{limit}..{limit}"))
    .with_help("no physical quantity has such a power of a unit; check the `^` and the units")
}

fn unknown_unit(name: &str, span: Span, suggest: bool) -> Diagnostic {
    let suggestion = if suggest {
        did_you_mean(name, &units::unit_names())
    } else {
        None
    };
    let help = match suggestion {
        Some(suggestion) => format!("did you mean `{suggestion}`? Units are written without spaces, e.g. `N*m*s/rad`; put spaces around `*` when multiplying by a constant"),
        None => "known units: g m s min h A K N V J W Ohm Hz cycle rad deg rev rpm, with prefixes p n u µ m c k M G; put spaces around `*` when multiplying by a constant".to_owned(),
    };
    Diagnostic::error(codes::UNKNOWN_UNIT, format!("unknown unit `{name}`"), span)
        .with_label("not a unit")
        .with_help(help)
}

/// True when `expr` uses the name `name` anywhere.
fn mentions(expr: &Expr, name: &str) -> bool {
    match &expr.kind {
        ExprKind::Name(used) => used == name,
        ExprKind::Quantity { .. } => false,
        ExprKind::Negate(inner) => mentions(inner, name),
        ExprKind::Sum(first, rest) | ExprKind::Product(first, rest) => {
            mentions(first, name) || rest.iter().any(|(_, operand)| mentions(operand, name))
        }
        ExprKind::Power(base, exponent) => mentions(base, name) || mentions(exponent, name),
        ExprKind::Bracket { entries, .. } => entries.iter().any(|entry| {
            mentions(&entry.value, name)
                || entry
                    .result
                    .as_ref()
                    .is_some_and(|result| mentions(result, name))
        }),
    }
}

/// Returns the dimension of a value for error messages.
pub fn describe(value: &Value) -> String {
    match value {
        Value::Scalar(quantity) => format!("a value in {}", quantity.dimension),
        Value::Word(word) => format!("the word `{word}`"),
        Value::List(elements) => format!("a list of {} elements", elements.len()),
        Value::Table(rows) => format!("a table of {} rows", rows.len()),
        Value::Invalid => "an invalid value".to_owned(),
    }
}
