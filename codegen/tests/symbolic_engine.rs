//! Unit tests of the expression engine: hash-consing, folding, simplification, canonical
//! order, the interpreter, differentiation, operation counts and dead-code-free emission.

use plantc_codegen::Float;
use plantc_codegen::emit::OperationCount;
use plantc_codegen::symbolic::arena::{snapped_cos, snapped_sin};
use plantc_codegen::symbolic::{
    Arena, Differentiator, Evaluation, ExprId, Inputs, Node, Symbol, count_operations, emit_body,
    evaluate,
};

fn q(arena: &mut Arena, index: usize) -> ExprId {
    arena.symbol(Symbol::position(index))
}

fn value(arena: &Arena, id: ExprId, position: &[f64]) -> f64 {
    evaluate(
        arena,
        &[id],
        Inputs {
            position,
            velocity: &[],
            acceleration: &[],
        },
    )[0]
}

#[test]
fn structurally_equal_expressions_share_one_node() {
    let mut arena = Arena::new();
    let (x, y) = (q(&mut arena, 0), q(&mut arena, 1));
    let first = arena.mul(x, y);
    let second = arena.mul(y, x);
    assert_eq!(
        first, second,
        "commutative operands are ordered canonically"
    );
    let sin_first = arena.sin(x);
    let sin_second = arena.sin(x);
    assert_eq!(sin_first, sin_second, "one sine per angle");
    let before = arena.len();
    let sum_first = arena.add(first, sin_first);
    let sum_second = arena.add(sin_second, second);
    assert_eq!(sum_first, sum_second);
    assert_eq!(arena.len(), before + 1, "the second sum adds no node");
    assert_eq!(
        arena.constant(-0.0),
        arena.zero(),
        "both zeros are one constant"
    );
}

#[test]
fn every_operand_precedes_its_user() {
    let mut arena = Arena::new();
    let (x, y) = (q(&mut arena, 0), q(&mut arena, 1));
    let sin = arena.sin(y);
    let product = arena.mul(sin, x);
    let three = arena.constant(3.0);
    let quotient = arena.div(product, three);
    let _ = arena.sub(quotient, x);
    for (index, node) in arena.nodes().iter().enumerate() {
        assert!(
            node.operands().all(|operand| operand.index() < index),
            "node {index}: {node:?}"
        );
    }
}

#[test]
fn identities_with_exact_zeros_and_ones_fold_away() {
    let mut arena = Arena::new();
    let x = q(&mut arena, 0);
    let (zero, one) = (arena.zero(), arena.one());
    let minus_one = arena.constant(-1.0);
    assert_eq!(arena.mul(x, zero), zero);
    assert_eq!(arena.mul(one, x), x);
    assert_eq!(arena.add(x, zero), x);
    assert_eq!(arena.sub(x, zero), x);
    assert_eq!(arena.sub(x, x), zero);
    assert_eq!(arena.div(x, one), x);
    assert_eq!(arena.div(zero, x), zero);
    let negated = arena.mul(minus_one, x);
    assert_eq!(arena.node(negated), Node::Neg(x));
    assert_eq!(arena.neg(negated), x, "−(−x) = x");
    assert_eq!(arena.sub(zero, x), negated, "0 − x = −x");
    let two = arena.constant(2.0);
    let three = arena.constant(3.0);
    let six = arena.mul(two, three);
    assert_eq!(arena.constant_value(six), Some(6.0), "constant folding");
}

#[test]
fn negations_are_absorbed_into_sums_and_constants_merge() {
    let mut arena = Arena::new();
    let (x, y) = (q(&mut arena, 0), q(&mut arena, 1));
    let minus_y = arena.neg(y);
    let sum = arena.add(x, minus_y);
    assert_eq!(arena.node(sum), Node::Sub(x, y), "x + (−y) = x − y");
    let difference = arena.sub(x, minus_y);
    assert_eq!(arena.node(difference), Node::Add(x, y), "x − (−y) = x + y");
    let reversed = arena.neg(sum);
    assert_eq!(arena.node(reversed), Node::Sub(y, x), "−(x − y) = y − x");
    let half = arena.constant(0.5);
    let quarter = arena.constant(0.25);
    let half_x = arena.mul(half, x);
    let eighth_x = arena.mul(quarter, half_x);
    let eighth = arena.constant(0.125);
    assert_eq!(
        arena.node(eighth_x),
        Node::Mul(eighth, x),
        "c₁·(c₂·x) = (c₁c₂)·x"
    );
    let minus_half = arena.constant(-0.5);
    let scaled = arena.mul(x, minus_half);
    assert_eq!(
        arena.node(scaled),
        Node::Neg(half_x),
        "a negative factor becomes a negation"
    );
    let one = arena.one();
    let x_plus_one = arena.add(one, x);
    let two = arena.constant(2.0);
    let x_plus_three = arena.add(two, x_plus_one);
    let three = arena.constant(3.0);
    assert_eq!(
        arena.node(x_plus_three),
        Node::Add(three, x),
        "c₁ + (c₂ + x) = (c₁ + c₂) + x"
    );
    let back = arena.sub(x_plus_one, one);
    assert_eq!(back, x, "(x + 1) − 1 = x");
    let x_plus_y = arena.add(x, y);
    assert_eq!(arena.sub(x_plus_y, y), x, "(x + y) − y = x");
    assert_eq!(arena.sub(x_plus_y, x), y, "(x + y) − x = y");
    let doubled = arena.add(half_x, half_x);
    assert_eq!(
        arena.node(doubled),
        Node::Symbol(Symbol::position(0)),
        "x/2 + x/2 = 1·x = x"
    );
}

#[test]
fn sines_and_cosines_of_quarter_turns_are_exact() {
    use std::f64::consts::{FRAC_PI_2, PI};
    assert_eq!(snapped_sin(PI), 0.0);
    assert_eq!(snapped_cos(FRAC_PI_2), 0.0);
    assert_eq!(snapped_cos(-FRAC_PI_2), 0.0);
    assert_eq!(snapped_sin(-FRAC_PI_2), -1.0);
    assert_eq!(snapped_cos(PI), -1.0);
    assert_eq!(snapped_sin(3.0 * FRAC_PI_2), -1.0);
    assert_eq!(snapped_sin(0.3), 0.3f64.sin(), "other angles are untouched");
    // A model's rounded constant is an angle of its own, not a quarter turn to correct:
    // URDF's 3.14159265359 is π + 2.1e-13, its 1.57079632679 is π/2 − 4.9e-12.
    #[allow(
        clippy::approx_constant,
        reason = "the rounded constants are the point"
    )]
    let (rounded_pi, rounded_half_pi) = (3.14159265359_f64, 1.57079632679_f64);
    assert_eq!(snapped_sin(rounded_pi), rounded_pi.sin());
    assert_ne!(snapped_sin(rounded_pi), 0.0);
    assert_eq!(snapped_cos(rounded_half_pi), rounded_half_pi.cos());
    let entry = rounded_pi.sin();
    assert_eq!(
        plantc_codegen::symbolic::arena::snap_unit_entry(entry),
        entry
    );
    let mut arena = Arena::new();
    let angle = arena.constant(FRAC_PI_2);
    let cos = arena.cos(angle);
    assert!(
        arena.is_constant(cos, 0.0),
        "cos(π/2) folds to the exact zero"
    );
    // Plain floating point leaves a residue that would keep a whole product alive.
    assert_ne!(FRAC_PI_2.cos(), 0.0);
}

#[test]
fn interpreter_evaluates_in_topological_order() {
    let mut arena = Arena::new();
    let (x, y) = (q(&mut arena, 0), q(&mut arena, 1));
    let sin = arena.sin(x);
    let product = arena.mul(sin, y);
    let cosine = arena.cos(y);
    let quotient = arena.div(product, cosine);
    let result = arena.sub(quotient, x);
    let (a, b) = (0.7f64, 2.5f64);
    let expected = a.sin() * b / b.cos() - a;
    assert_eq!(value(&arena, result, &[a, b]), expected);
}

#[test]
fn derivatives_follow_the_rules_and_share_nodes() {
    let mut arena = Arena::new();
    let (x, y) = (q(&mut arena, 0), q(&mut arena, 1));
    // f = sin(x)·y / (x² + 1) + cos y
    let sin = arena.sin(x);
    let numerator = arena.mul(sin, y);
    let square = arena.mul(x, x);
    let one = arena.one();
    let denominator = arena.add(one, square);
    let quotient = arena.div(numerator, denominator);
    let cosine = arena.cos(y);
    let f = arena.add(quotient, cosine);
    let df_dx = Differentiator::new(Symbol::position(0)).derivative(&mut arena, f);
    let df_dy = Differentiator::new(Symbol::position(1)).derivative(&mut arena, f);
    let (a, b) = (0.4f64, 1.7f64);
    let d = a * a + 1.0;
    let expected_dx = (a.cos() * b * d - a.sin() * b * 2.0 * a) / (d * d);
    let expected_dy = a.sin() / d - b.sin();
    assert!((value(&arena, df_dx, &[a, b]) - expected_dx).abs() < 1e-14);
    assert!((value(&arena, df_dy, &[a, b]) - expected_dy).abs() < 1e-14);
    let cos = arena.cos(x);
    let d_sin = Differentiator::new(Symbol::position(0)).derivative(&mut arena, sin);
    assert_eq!(d_sin, cos, "∂ sin x/∂x is the node cos x itself");
    let independent = Differentiator::new(Symbol::position(2)).derivative(&mut arena, f);
    assert!(
        arena.is_constant(independent, 0.0),
        "no dependence gives the exact zero"
    );
}

#[test]
fn operation_counts_cover_each_shared_node_once() {
    let mut arena = Arena::new();
    let (x, y) = (q(&mut arena, 0), q(&mut arena, 1));
    let sin = arena.sin(x);
    let cos = arena.cos(x);
    let product = arena.mul(sin, y);
    let shared = arena.add(product, cos);
    let squared = arena.mul(shared, shared);
    let negated = arena.neg(squared);
    let two = arena.constant(2.0);
    let quotient = arena.div(negated, two);
    let unused = arena.mul(y, y);
    let count = count_operations(&arena, &[quotient, shared]);
    assert_eq!(
        count,
        OperationCount {
            multiplications: 2,
            additions: 2,
            divisions: 1,
            sines_cosines: 2,
            ..OperationCount::default()
        }
    );
    assert_eq!(count.flops(), 7);
    let with_unused = count_operations(&arena, &[quotient, unused]);
    assert_eq!(with_unused.multiplications, 3);
}

#[test]
fn emission_binds_only_reachable_nodes_in_order() {
    let mut arena = Arena::new();
    let (x, y) = (q(&mut arena, 0), q(&mut arena, 1));
    let sin = arena.sin(x);
    let _dead = arena.mul(x, y);
    let product = arena.mul(sin, y);
    let half = arena.constant(-0.5);
    let scaled = arena.mul(half, product);
    let body = emit_body(&arena, &[scaled, product], Float::F64, Evaluation::Scalar);
    let statements: Vec<String> = body
        .statements
        .iter()
        .map(|statement| statement.to_string())
        .collect();
    assert_eq!(
        statements,
        [
            "let (sines , _) = sin_cos_each ([q [0]]) ; let [sin_q0] = sines ;",
            "let t0 = q [1] * sin_q0 ;",
            "let t1 = 0.5_f64 * t0 ;",
            "let t2 = - t1 ;"
        ]
    );
    assert_eq!(
        body.outputs
            .iter()
            .map(|output| output.to_string())
            .collect::<Vec<_>>(),
        ["t2", "t0"]
    );
    let single = emit_body(&arena, &[half], Float::F32, Evaluation::Scalar);
    assert!(single.statements.is_empty(), "constants are inlined");
    assert_eq!(single.outputs[0].to_string(), "- 0.5_f32");
    let cos = arena.cos(x);
    let both = arena.mul(sin, cos);
    let paired = emit_body(&arena, &[both], Float::F32, Evaluation::Scalar);
    let paired: Vec<String> = paired
        .statements
        .iter()
        .map(|statement| statement.to_string())
        .collect();
    assert_eq!(
        paired,
        [
            "let (sines , cosines) = sin_cos_each ([q [0]]) ; let [sin_q0] = sines ; let [cos_q0] = cosines ;",
            "let t0 = sin_q0 * cos_q0 ;"
        ]
    );
}
