//! Grammar tests through small `check(input, expected)` helpers.

use super::*;

/// Parses `value` as the right-hand side of a property and renders it back compactly.
fn check(value: &str, expected: &str) {
    let source = format!("chain \"t\" {{ x = {value}; }}");
    let file = parse(&source).unwrap_or_else(|errors| panic!("{value}: {errors:?}"));
    let Item::Property(binding) = &file.items[0] else {
        panic!("not a property")
    };
    assert_eq!(show(&binding.value), expected, "for {value}");
}

fn check_error(source: &str, expected_message_part: &str) {
    let errors = parse(source).expect_err(source);
    assert!(
        errors[0].message.contains(expected_message_part),
        "{source}: {}",
        errors[0].message
    );
}

fn show_unit(unit: &UnitExpr) -> String {
    let mut out = String::new();
    for (index, (op, factor)) in unit.factors.iter().enumerate() {
        if index > 0 {
            out.push(if *op == Operator::Divide { '/' } else { '*' });
        }
        match &factor.base {
            UnitBase::Name(name) => out.push_str(name),
            UnitBase::Group(inner) => out.push_str(&format!("({})", show_unit(inner))),
            UnitBase::One => out.push('1'),
        }
        if factor.power != 1 {
            out.push_str(&format!("^{}", factor.power));
        }
    }
    out
}

fn show(expr: &Expr) -> String {
    let op = |op: &Operator| match op {
        Operator::Add => "+",
        Operator::Subtract => "-",
        Operator::Multiply => "*",
        Operator::Divide => "/",
    };
    match &expr.kind {
        ExprKind::Quantity {
            number, unit: None, ..
        } => number.clone(),
        ExprKind::Quantity {
            number,
            unit: Some(unit),
            ..
        } => format!("{number}<{}>", show_unit(unit)),
        ExprKind::Name(name) => name.clone(),
        ExprKind::Negate(inner) => format!("(-{})", show(inner)),
        ExprKind::Sum(first, rest) | ExprKind::Product(first, rest) => {
            let mut out = format!("({}", show(first));
            for (operator, operand) in rest {
                out.push_str(&format!(" {} {}", op(operator), show(operand)));
            }
            out.push(')');
            out
        }
        ExprKind::Power(base, exponent) => format!("({}^{})", show(base), show(exponent)),
        ExprKind::Bracket { entries, unit } => {
            let parts: Vec<String> = entries
                .iter()
                .map(|entry| match &entry.result {
                    Some(result) => format!("{} => {}", show(&entry.value), show(result)),
                    None => show(&entry.value),
                })
                .collect();
            let unit = unit
                .as_ref()
                .map(|unit| format!("<{}>", show_unit(unit)))
                .unwrap_or_default();
            format!("[{}]{unit}", parts.join(", "))
        }
    }
}

#[test]
fn numbers_and_quantities() {
    check("1e-3", "1e-3");
    check(".5", ".5");
    check("2.", "2.");
    check("30 mm", "30<mm>");
    check("30mm", "30<mm>");
    check("209 g*cm^2", "209<g*cm^2>");
    check("0.5 A/(rad*s)", "0.5<A/(rad*s)>");
    check("400 1/s^2", "400<1/s^2>");
    check("2 m/(s^2*N)", "2<m/(s^2*N)>");
    check("3 s^-1", "3<s^-1>");
    check("1 µs", "1<µs>");
}

#[test]
fn units_stop_at_spaces_so_arithmetic_follows() {
    check("1.62 kN/m * (30 mm)^2", "(1.62<kN/m> * (30<mm>^2))");
    check("spring * lever^2", "(spring * (lever^2))");
    check("0.5 kg * l1", "(0.5<kg> * l1)");
}

#[test]
fn precedence_and_associativity() {
    check("1 + 2 * 3", "(1 + (2 * 3))");
    check("1 - 2 - 3", "(1 - 2 - 3)");
    check("m1 * l1^2 / 12", "(m1 * (l1^2) / 12)");
    check("-x^2", "(-(x^2))");
    check("--x", "x");
    check("2^-1", "(2^(-1))");
    check("(1 + 2) * 3", "((1 + 2) * 3)");
    check("2*pi*100 rad/s", "(2 * pi * 100<rad/s>)");
}

#[test]
fn lists_and_tables() {
    check("[0, -9.81, 0] m/s^2", "[0, (-9.81), 0]<m/s^2>");
    check("[y]", "[y]");
    check("[]", "[]");
    check("[1, 2,]", "[1, 2]");
    check(
        "[ -1 rad/s => -0.2 mN*m, 0 rad/s => 0 N*m ]",
        "[(-1<rad/s>) => (-0.2<mN*m>), 0<rad/s> => 0<N*m>]",
    );
}

#[test]
fn blocks_lets_and_comments() {
    let source = "// c\nchain \"n\" { /* x */ let a = 1; joint j revolute { b = a; } }";
    let file = parse(source).expect("parses");
    assert_eq!(file.kind.text, "chain");
    assert_eq!(file.name, "n");
    assert!(matches!(&file.items[0], Item::Let(binding) if binding.name.text == "a"));
    let Item::Block(block) = &file.items[1] else {
        panic!("block")
    };
    assert_eq!(block.kind.text, "joint");
    assert_eq!(
        block
            .words
            .iter()
            .map(|w| w.text.as_str())
            .collect::<Vec<_>>(),
        ["j", "revolute"]
    );
    assert_eq!(&source[block.header_span.range()], "joint j revolute");
    // A property whose name starts with `let` is still a property.
    let file = parse("chain \"n\" { letter = 1; }").expect("parses");
    assert!(matches!(&file.items[0], Item::Property(_)));
}

#[test]
fn errors_name_what_was_expected() {
    check_error("chain \"n\" { x = 1 }", "expected `;`");
    check_error("chain \"n\" { x = ; }", "expected a value");
    check_error("chain n { }", "model name in double quotes");
    check_error("", "empty");
    check_error("chain \"n\" { x = 2^3^4; }", "syntax error");
    check_error("\u{0}\u{1}\u{2}", "U+0000");
}

#[test]
fn error_spans_point_at_the_offending_token() {
    let source = "chain \"n\" {\n  x = 1\n  y = 2;\n}";
    let errors = parse(source).expect_err("missing semicolon");
    assert_eq!(&source[errors[0].primary.span.range()], "y");
}

#[test]
fn deep_nesting_is_rejected_before_parsing() {
    let mut source = String::from("chain \"n\" { x = ");
    source.push_str(&"(".repeat(1 << 20));
    let errors = parse(&source).expect_err("too deep");
    assert_eq!(errors[0].code, codes::NESTING_TOO_DEEP);
    let mut braces = String::from("chain \"n\" ");
    braces.push_str(&"{".repeat(1 << 20));
    assert_eq!(
        parse(&braces).expect_err("too deep")[0].code,
        codes::NESTING_TOO_DEEP
    );
    // Exactly the limit is accepted by the pre-scan (and then parsed normally).
    let nested = format!(
        "chain \"n\" {{ x = {}1{}; }}",
        "(".repeat(MAX_NESTING_DEPTH - 1),
        ")".repeat(MAX_NESTING_DEPTH - 1)
    );
    assert!(parse(&nested).is_ok());
}

#[test]
fn long_flat_expressions_do_not_recurse() {
    let mut source = String::from("chain \"n\" { x = 1");
    for _ in 0..100_000 {
        source.push_str(" + 1");
    }
    source.push_str("; }");
    let file = parse(&source).expect("parses");
    let Item::Property(binding) = &file.items[0] else {
        panic!()
    };
    let ExprKind::Sum(_, rest) = &binding.value.kind else {
        panic!()
    };
    assert_eq!(rest.len(), 100_000);
}
