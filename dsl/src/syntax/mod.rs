//! Syntax: model text in, a spanned syntax tree (or syntax diagnostics) out.
//!
//! The grammar is in `grammar.pest` and is generic (see its header): the tree says nothing
//! about chains or manipulators. Before pest runs, [`check_nesting_depth`] scans the text once
//! and rejects more than [`MAX_NESTING_DEPTH`] open brackets, because pest's generated parser
//! recurses once per bracket level and deep input would otherwise overflow the stack.
//!
//! Invariants of the tree handed out:
//! * every node carries the byte span of its text;
//! * sums and products are flat lists (`a + b + c` is one [`ExprKind::Sum`]), so a long
//!   expression never makes the tree deep; only brackets nest, at most
//!   [`MAX_NESTING_DEPTH`] levels;
//! * number literals are stored as written; converting them (and noticing overflow) is the
//!   lowering's job.

use pest::Parser as _;
use pest::iterators::Pair;

use crate::codes;
use crate::diag::{Diagnostic, Span};

/// Deepest bracket nesting (`(`, `[`, `{` together) a model may use.
///
/// Real models need fewer than ten levels. The limit is low because the generated parser
/// recurses through several rules per level: 64 levels of parentheses overflowed the 2 MiB
/// stack of a test thread in a debug build, 32 leave a wide margin.
pub const MAX_NESTING_DEPTH: usize = 32;

/// The generated parser; its `Rule` enum is documented by `grammar.pest` itself.
mod grammar {
    #![allow(missing_docs)]
    #[derive(pest_derive::Parser)]
    #[grammar = "grammar.pest"]
    pub struct ModelParser;
}
use grammar::{ModelParser, Rule};

mod tree;
pub use tree::*;

/// Parses a model. Returns the tree, or the syntax diagnostics (never both empty).
pub fn parse(source: &str) -> Result<File, Vec<Diagnostic>> {
    if source.trim().is_empty() {
        return Err(vec![
            Diagnostic::error(
                codes::SYNTAX,
                "the model file is empty",
                Span::new(0, source.len()),
            )
            .with_label("nothing to compile")
            .with_help(
                "a model starts with `chain \"name\" { ... }` or `manipulator \"name\" { ... }`",
            ),
        ]);
    }
    if let Some(diagnostic) = check_nesting_depth(source) {
        return Err(vec![diagnostic]);
    }
    match ModelParser::parse(Rule::file, source) {
        Ok(mut pairs) => match pairs.next() {
            Some(file) => Ok(build_file(file)),
            None => Err(vec![Diagnostic::error(
                codes::SYNTAX,
                "expected a model",
                Span::new(0, 0),
            )]),
        },
        Err(error) => Err(vec![syntax_error(&error, source)]),
    }
}

/// Parses a unit written on its own, such as `mA` or `N*m/rad` (the text inside the brackets
/// of a CSV header), with the grammar of a model's units. Spans are relative to `text`.
///
/// Errors: a syntax diagnostic (code `E0001`) located in `text`, e.g. for `m A` or `N*`
/// (boxed: a diagnostic is large and this is the rare path).
pub fn parse_unit(text: &str) -> Result<UnitExpr, Box<Diagnostic>> {
    if text.len() > MAX_UNIT_LENGTH {
        return Err(Box::new(
            Diagnostic::error(
                codes::SYNTAX,
                format!("a unit of {} characters is too long", text.len()),
                Span::new(0, text.len()),
            )
            .with_label("not a unit")
            .with_help(format!(
                "units are at most {MAX_UNIT_LENGTH} characters, e.g. `N*m*s/rad`"
            )),
        ));
    }
    if let Some(diagnostic) = check_nesting_depth(text) {
        return Err(Box::new(diagnostic));
    }
    let mut pairs = ModelParser::parse(Rule::standalone_unit, text)
        .map_err(|error| Box::new(syntax_error(&error, text)))?;
    let unit = pairs.next().and_then(|standalone| {
        standalone
            .into_inner()
            .find(|pair| pair.as_rule() == Rule::unit)
    });
    unit.map(build_unit).ok_or_else(|| {
        Box::new(
            Diagnostic::error(codes::SYNTAX, "expected a unit", Span::new(0, text.len()))
                .with_label("not a unit"),
        )
    })
}

/// Longest text [`parse_unit`] accepts.
pub const MAX_UNIT_LENGTH: usize = 200;

/// Scans for brackets nested deeper than [`MAX_NESTING_DEPTH`], skipping comments and the
/// quoted name. Returns the error located at the first bracket that is too deep.
pub fn check_nesting_depth(source: &str) -> Option<Diagnostic> {
    let bytes = source.as_bytes();
    let mut depth = 0usize;
    let mut index = 0usize;
    while index < bytes.len() {
        match bytes[index] {
            b'/' if bytes.get(index + 1) == Some(&b'/') => {
                while index < bytes.len() && bytes[index] != b'\n' {
                    index += 1;
                }
                continue;
            }
            b'/' if bytes.get(index + 1) == Some(&b'*') => {
                index += 2;
                while index < bytes.len()
                    && !(bytes[index] == b'*' && bytes.get(index + 1) == Some(&b'/'))
                {
                    index += 1;
                }
                index += 2;
                continue;
            }
            b'"' => {
                index += 1;
                while index < bytes.len() && bytes[index] != b'"' && bytes[index] != b'\n' {
                    index += 1;
                }
            }
            b'(' | b'[' | b'{' => {
                depth += 1;
                if depth > MAX_NESTING_DEPTH {
                    return Some(
                        Diagnostic::error(
                            codes::NESTING_TOO_DEEP,
                            format!("brackets are nested more than {MAX_NESTING_DEPTH} levels deep"),
                            Span::new(index, index + 1),
                        )
                        .with_label(format!("level {depth} opens here"))
                        .with_help("a model needs only a few levels of blocks and parentheses; simplify the expression or use `let` constants"),
                    );
                }
            }
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        index += 1;
    }
    None
}

fn rule_description(rule: Rule) -> &'static str {
    match rule {
        Rule::EOI => "end of file",
        Rule::file | Rule::plant_keyword => "`chain` or `manipulator`",
        Rule::model_name => "the model name in double quotes",
        Rule::item | Rule::let_item | Rule::property | Rule::block => "an item",
        Rule::header_word | Rule::name => "a name",
        Rule::let_keyword => "`let`",
        Rule::open_brace => "`{`",
        Rule::close_brace => "`}`",
        Rule::equals => "`=`",
        Rule::semicolon => "`;`",
        Rule::expr | Rule::product | Rule::unary | Rule::power | Rule::exponent | Rule::primary => {
            "a value"
        }
        Rule::group => "`(`",
        Rule::close_paren => "`)`",
        Rule::caret => "`^`",
        Rule::negate | Rule::add_op => "`+` or `-`",
        Rule::mul_op => "`*` or `/`",
        Rule::quantity | Rule::number => "a number",
        Rule::bracket | Rule::bracket_entry => "a list `[...]`",
        Rule::close_bracket => "`]`",
        Rule::arrow => "`=>`",
        Rule::uncertainty | Rule::plus_minus => "`±`",
        Rule::percent => "`%`",
        Rule::bracket_unit
        | Rule::standalone_unit
        | Rule::unit
        | Rule::unit_tail
        | Rule::unit_op
        | Rule::unit_one
        | Rule::unit_factor
        | Rule::unit_power
        | Rule::unit_group
        | Rule::unit_name => "a unit",
        Rule::WHITESPACE | Rule::COMMENT | Rule::line_comment | Rule::block_comment => "a comment",
    }
}

fn syntax_error(error: &pest::error::Error<Rule>, source: &str) -> Diagnostic {
    let position = match error.location {
        pest::error::InputLocation::Pos(position) => position,
        pest::error::InputLocation::Span((start, _)) => start,
    };
    let end = source[position..]
        .chars()
        .next()
        .map_or(position, |c| position + c.len_utf8());
    let found = match source[position..].chars().next() {
        None => "the end of the file".to_owned(),
        Some(c) if c.is_control() || c == '\u{FFFD}' => format!("the character U+{:04X}", c as u32),
        Some(_) => {
            let token: String = source[position..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            let token = if token.is_empty() {
                source[position..end].to_owned()
            } else {
                token
            };
            format!("`{token}`")
        }
    };
    let mut expected: Vec<&'static str> = match &error.variant {
        pest::error::ErrorVariant::ParsingError { positives, .. } => positives
            .iter()
            .map(|rule| rule_description(*rule))
            .collect(),
        pest::error::ErrorVariant::CustomError { .. } => Vec::new(),
    };
    expected.sort_unstable();
    expected.dedup();
    // A missing `;` is by far the most common mistake; the operators that could also follow
    // a value only make the message longer.
    if expected.contains(&"`;`") {
        expected.retain(|description| *description == "`;`");
    }
    let expectation = match expected.as_slice() {
        [] => "a different token".to_owned(),
        [one] => (*one).to_owned(),
        [init @ .., last] => format!("{} or {}", init.join(", "), last),
    };
    let mut diagnostic = Diagnostic::error(
        codes::SYNTAX,
        format!("syntax error: expected {expectation}, found {found}"),
        Span::new(position, end),
    )
    .with_label(format!("expected {expectation}"));
    diagnostic = diagnostic.with_help(syntax_help(&expected, source, position));
    diagnostic
}

fn syntax_help(expected: &[&str], source: &str, position: usize) -> String {
    let before = source[..position].trim_end();
    if expected.contains(&"`;`") {
        "every property and `let` ends with `;`".to_owned()
    } else if before.ends_with('^') || source[position..].starts_with('^') {
        "`^` takes a number or a parenthesised value and does not chain; write `(a^b)^c`".to_owned()
    } else if position == 0 || expected.contains(&"`chain` or `manipulator`") {
        "a model starts with `chain \"name\" { ... }` or `manipulator \"name\" { ... }`".to_owned()
    } else {
        "items are `let name = value;`, `name = value;` or `kind name { ... }`; units follow a number without spaces inside, e.g. `2 N*m/A`".to_owned()
    }
}

fn span_of(pair: &Pair<'_, Rule>) -> Span {
    let span = pair.as_span();
    Span::new(span.start(), span.end())
}

fn ident(pair: Pair<'_, Rule>) -> Ident {
    Ident {
        text: pair.as_str().to_owned(),
        span: span_of(&pair),
    }
}

fn build_file(pair: Pair<'_, Rule>) -> File {
    let mut kind = Ident {
        text: String::new(),
        span: Span::new(0, 0),
    };
    let mut name = String::new();
    let mut name_span = Span::new(0, 0);
    let mut items = Vec::new();
    for child in pair.into_inner() {
        match child.as_rule() {
            Rule::plant_keyword => kind = ident(child),
            Rule::model_name => {
                name_span = span_of(&child);
                let text = child.as_str();
                name = text[1..text.len() - 1].to_owned();
            }
            Rule::let_item | Rule::property | Rule::block => items.push(build_item(child)),
            _ => {}
        }
    }
    File {
        kind,
        name,
        name_span,
        items,
    }
}

fn build_item(pair: Pair<'_, Rule>) -> Item {
    let span = span_of(&pair);
    let rule = pair.as_rule();
    let mut inner = pair.into_inner().filter(|child| {
        !matches!(
            child.as_rule(),
            Rule::let_keyword
                | Rule::equals
                | Rule::semicolon
                | Rule::open_brace
                | Rule::close_brace
        )
    });
    match rule {
        Rule::block => {
            let kind = inner.next().map(ident).unwrap_or(Ident {
                text: String::new(),
                span,
            });
            let mut words = Vec::new();
            let mut items = Vec::new();
            for child in inner {
                match child.as_rule() {
                    Rule::header_word => {
                        if let Some(word) = child.into_inner().next() {
                            words.push(ident(word));
                        }
                    }
                    _ => items.push(build_item(child)),
                }
            }
            let header_end = words.last().map_or(kind.span.end, |word| word.span.end);
            let header_span = Span::new(kind.span.start, header_end);
            Item::Block(Block {
                kind,
                words,
                items,
                header_span,
                span,
            })
        }
        _ => {
            let name = inner.next().map(ident).unwrap_or(Ident {
                text: String::new(),
                span,
            });
            let value = inner.next().map(build_expr).unwrap_or(Expr {
                kind: ExprKind::Name(String::new()),
                span,
            });
            let uncertainty = inner.next().map(build_uncertainty);
            let binding = Binding {
                name,
                value,
                uncertainty,
                span,
            };
            if rule == Rule::let_item {
                Item::Let(binding)
            } else {
                Item::Property(binding)
            }
        }
    }
}

/// Builds `± width` or `± width %`.
fn build_uncertainty(pair: Pair<'_, Rule>) -> Uncertainty {
    let span = span_of(&pair);
    let mut width = None;
    let mut percent = false;
    for child in pair.into_inner() {
        match child.as_rule() {
            Rule::expr => width = Some(build_expr(child)),
            Rule::percent => percent = true,
            _ => {}
        }
    }
    Uncertainty {
        width: width.unwrap_or(Expr {
            kind: ExprKind::Name(String::new()),
            span,
        }),
        percent,
        span,
    }
}

fn operator(pair: &Pair<'_, Rule>) -> Operator {
    match pair.as_str() {
        "+" => Operator::Add,
        "-" => Operator::Subtract,
        "*" => Operator::Multiply,
        _ => Operator::Divide,
    }
}

/// Builds `expr`, `product`, `unary`, `power`, `exponent` and the primaries.
fn build_expr(pair: Pair<'_, Rule>) -> Expr {
    let span = span_of(&pair);
    match pair.as_rule() {
        Rule::expr | Rule::product => {
            let is_sum = pair.as_rule() == Rule::expr;
            let mut inner = pair.into_inner();
            let first = inner.next().map(build_expr).unwrap_or(Expr {
                kind: ExprKind::Name(String::new()),
                span,
            });
            let mut rest = Vec::new();
            while let (Some(op), Some(operand)) = (inner.next(), inner.next()) {
                rest.push((operator(&op), build_expr(operand)));
            }
            if rest.is_empty() {
                first
            } else if is_sum {
                Expr {
                    kind: ExprKind::Sum(Box::new(first), rest),
                    span,
                }
            } else {
                Expr {
                    kind: ExprKind::Product(Box::new(first), rest),
                    span,
                }
            }
        }
        Rule::unary | Rule::exponent => {
            let mut negations = 0usize;
            let mut operand = None;
            for child in pair.into_inner() {
                if child.as_rule() == Rule::negate {
                    negations += 1;
                } else {
                    operand = Some(build_expr(child));
                }
            }
            let operand = operand.unwrap_or(Expr {
                kind: ExprKind::Name(String::new()),
                span,
            });
            if negations % 2 == 1 {
                Expr {
                    kind: ExprKind::Negate(Box::new(operand)),
                    span,
                }
            } else {
                operand
            }
        }
        Rule::power => {
            let mut inner = pair
                .into_inner()
                .filter(|child| child.as_rule() != Rule::caret);
            let base = inner.next().map(build_expr).unwrap_or(Expr {
                kind: ExprKind::Name(String::new()),
                span,
            });
            match inner.next() {
                Some(exponent) => Expr {
                    kind: ExprKind::Power(Box::new(base), Box::new(build_expr(exponent))),
                    span,
                },
                None => base,
            }
        }
        Rule::group => match pair
            .into_inner()
            .find(|child| child.as_rule() == Rule::expr)
        {
            // The parenthesised expression keeps the span including its parentheses.
            Some(inner) => Expr {
                kind: build_expr(inner).kind,
                span,
            },
            None => Expr {
                kind: ExprKind::Name(String::new()),
                span,
            },
        },
        Rule::quantity => {
            let mut number = String::new();
            let mut number_span = span;
            let mut unit = None;
            for child in pair.into_inner() {
                match child.as_rule() {
                    Rule::number => {
                        number = child.as_str().to_owned();
                        number_span = span_of(&child);
                    }
                    Rule::unit => unit = Some(build_unit(child)),
                    _ => {}
                }
            }
            Expr {
                kind: ExprKind::Quantity {
                    number,
                    number_span,
                    unit,
                },
                span,
            }
        }
        Rule::bracket => {
            let mut entries = Vec::new();
            let mut unit = None;
            for child in pair.into_inner() {
                match child.as_rule() {
                    Rule::bracket_entry => {
                        let mut parts = child
                            .into_inner()
                            .filter(|part| part.as_rule() == Rule::expr);
                        if let Some(value) = parts.next() {
                            entries.push(BracketEntry {
                                value: build_expr(value),
                                result: parts.next().map(build_expr),
                            });
                        }
                    }
                    Rule::bracket_unit => unit = child.into_inner().next().map(build_unit),
                    _ => {}
                }
            }
            Expr {
                kind: ExprKind::Bracket { entries, unit },
                span,
            }
        }
        _ => Expr {
            kind: ExprKind::Name(pair.as_str().to_owned()),
            span,
        },
    }
}

fn build_unit(pair: Pair<'_, Rule>) -> UnitExpr {
    let span = span_of(&pair);
    let mut factors = Vec::new();
    for child in pair.into_inner() {
        match child.as_rule() {
            Rule::unit_one => factors.push((
                Operator::Multiply,
                UnitFactor {
                    base: UnitBase::One,
                    power: 1,
                    span: span_of(&child),
                },
            )),
            Rule::unit_factor => factors.push((Operator::Multiply, build_unit_factor(child))),
            Rule::unit_tail => {
                let mut inner = child.into_inner();
                let op = inner.next().map_or(Operator::Multiply, |op| operator(&op));
                if let Some(factor) = inner.next() {
                    factors.push((op, build_unit_factor(factor)));
                }
            }
            _ => {}
        }
    }
    UnitExpr { factors, span }
}

fn build_unit_factor(pair: Pair<'_, Rule>) -> UnitFactor {
    let span = span_of(&pair);
    let mut base = UnitBase::One;
    let mut power = 1i32;
    for child in pair.into_inner() {
        match child.as_rule() {
            Rule::unit_name => base = UnitBase::Name(child.as_str().to_owned()),
            Rule::unit_group => {
                if let Some(inner) = child.into_inner().next() {
                    base = UnitBase::Group(Box::new(build_unit(inner)));
                }
            }
            // A power too long for an i32 is kept as i32::MAX (or MIN), far beyond the range
            // that unit evaluation reports as an error.
            Rule::unit_power => {
                let text = child.as_str();
                power = text.parse::<i32>().unwrap_or(if text.starts_with('-') {
                    i32::MIN
                } else {
                    i32::MAX
                });
            }
            _ => {}
        }
    }
    UnitFactor { base, power, span }
}

#[cfg(test)]
mod tests;
