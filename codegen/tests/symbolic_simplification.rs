//! The expression arena's simplification rules (`codegen/src/symbolic/arena.rs`), one by one:
//! each rule must give the node its documentation names, and no rule may change a value.

use plantc_codegen::symbolic::arena::snap_unit_entry;
use plantc_codegen::symbolic::{Arena, ExprId, Inputs, Node, Symbol, evaluate_all};

fn q(arena: &mut Arena, index: usize) -> ExprId {
    arena.symbol(Symbol::position(index))
}

#[test]
fn constant_operands_fold() {
    let mut arena = Arena::new();
    let (two, three, zero) = (arena.constant(2.0), arena.constant(3.0), arena.zero());
    let cases = [
        (arena.add(two, three), 5.0),
        (arena.sub(two, three), -1.0),
        (arena.mul(two, three), 6.0),
        (arena.div(three, two), 1.5),
        (arena.neg(two), -2.0),
        (arena.sin(zero), 0.0),
        (arena.cos(zero), 1.0),
    ];
    for (index, (id, expected)) in cases.into_iter().enumerate() {
        assert_eq!(arena.constant_value(id), Some(expected), "case {index}");
    }
    // A constant divided by zero is not folded to a non-finite constant.
    let quotient = arena.div(three, zero);
    assert_eq!(arena.node(quotient), Node::Div(three, zero));
    assert_eq!(arena.constant_value(quotient), None);
}

#[test]
fn sums_absorb_negations_and_negative_constants() {
    let mut arena = Arena::new();
    let (x, y) = (q(&mut arena, 0), q(&mut arena, 1));
    let (minus_x, minus_y) = (arena.neg(x), arena.neg(y));
    let (two, minus_two) = (arena.constant(2.0), arena.constant(-2.0));
    let x_plus_y = arena.add(x, y);
    let y_minus_x = arena.sub(y, x);
    let x_minus_two = arena.sub(x, two);
    let x_plus_two = arena.add(two, x);
    let neg_sum = arena.neg(x_plus_y);
    let zero = arena.zero();
    let cases = [
        ("(−c) + x = x − c", arena.add(minus_two, x), x_minus_two),
        ("x + (−c) = x − c", arena.add(x, minus_two), x_minus_two),
        ("x − (−c) = x + c", arena.sub(x, minus_two), x_plus_two),
        (
            "(−a) + (−b) = −(a + b)",
            arena.add(minus_x, minus_y),
            neg_sum,
        ),
        ("(−a) + b = b − a", arena.add(minus_x, y), y_minus_x),
        (
            "(−a) − (−b) = b − a",
            arena.sub(minus_x, minus_y),
            y_minus_x,
        ),
        ("(−a) − b = −(a + b)", arena.sub(minus_x, y), neg_sum),
        ("0 + x = x", arena.add(zero, x), x),
    ];
    for (rule, built, expected) in cases {
        assert_eq!(built, expected, "{rule}");
    }
    assert_eq!(arena.node(x_minus_two), Node::Sub(x, two));
    assert_eq!(arena.node(neg_sum), Node::Neg(x_plus_y));
}

#[test]
fn sums_cancel_and_merge_constant_terms() {
    let mut arena = Arena::new();
    let (x, y) = (q(&mut arena, 0), q(&mut arena, 1));
    let (two, five) = (arena.constant(2.0), arena.constant(5.0));
    let x_plus_y = arena.add(x, y);
    let x_minus_y = arena.sub(x, y);
    let (minus_x, minus_y) = (arena.neg(x), arena.neg(y));
    let x_minus_two = arena.sub(x, two);
    let two_minus_x = arena.sub(two, x);
    let two_plus_x = arena.add(two, x);
    let three = arena.constant(3.0);
    let seven = arena.constant(7.0);
    let three_plus_x = arena.add(three, x);
    let seven_minus_x = arena.sub(seven, x);
    let three_minus_x = arena.sub(three, x);
    let doubled = arena.constant(2.0);
    let two_x = arena.mul(doubled, x);
    let five_plus_x = arena.add(five, x);
    let cases = [
        ("(x − y) + y = x", arena.add(x_minus_y, y), x),
        ("y + (x − y) = x", arena.add(y, x_minus_y), x),
        ("(x − y) − x = −y", arena.sub(x_minus_y, x), minus_y),
        ("x − (x + y) = −y", arena.sub(x, x_plus_y), minus_y),
        ("y − (x + y) = −x", arena.sub(y, x_plus_y), minus_x),
        ("x − (x − y) = y", arena.sub(x, x_minus_y), y),
        (
            "c + (x − c₂) = (c − c₂) + x",
            arena.add(five, x_minus_two),
            three_plus_x,
        ),
        (
            "c + (c₂ − x) = (c + c₂) − x",
            arena.add(five, two_minus_x),
            seven_minus_x,
        ),
        (
            "(c + x) − c₂ = (c − c₂) + x",
            arena.sub(five_plus_x, two),
            three_plus_x,
        ),
        (
            "c − (c₂ + x) = (c − c₂) − x",
            arena.sub(five, two_plus_x),
            three_minus_x,
        ),
        ("x + x = 2·x", arena.add(x, x), two_x),
    ];
    for (rule, built, expected) in cases {
        assert_eq!(built, expected, "{rule}");
    }
    assert_eq!(arena.node(three_plus_x), Node::Add(three, x));
    assert_eq!(arena.node(seven_minus_x), Node::Sub(seven, x));
    assert_eq!(arena.node(two_x), Node::Mul(doubled, x));
}

#[test]
fn products_pull_negations_outwards() {
    let mut arena = Arena::new();
    let (x, y) = (q(&mut arena, 0), q(&mut arena, 1));
    let (minus_x, minus_y) = (arena.neg(x), arena.neg(y));
    let product = arena.mul(x, y);
    let negated_product = arena.neg(product);
    let three = arena.constant(3.0);
    let three_x = arena.mul(three, x);
    let negated_three_x = arena.neg(three_x);
    let one = arena.one();
    let cases = [
        ("(−x)(−y) = x y", arena.mul(minus_x, minus_y), product),
        ("(−x) y = −(x y)", arena.mul(minus_x, y), negated_product),
        ("x (−y) = −(x y)", arena.mul(x, minus_y), negated_product),
        (
            "c (−x) = −(c x)",
            arena.mul(three, minus_x),
            negated_three_x,
        ),
        ("x · 1 = x", arena.mul(x, one), x),
    ];
    for (rule, built, expected) in cases {
        assert_eq!(built, expected, "{rule}");
    }
    assert_eq!(arena.node(product), Node::Mul(x, y));
    assert_eq!(arena.node(three_x), Node::Mul(three, x));
    let constant_first = arena.mul(y, three);
    assert_eq!(
        arena.node(constant_first),
        Node::Mul(three, y),
        "a constant first"
    );
    let sum = arena.add(y, x);
    assert_eq!(arena.node(sum), Node::Add(x, y), "the smaller id first");
}

/// Every operation on every pair from a pool of operand shapes (symbols, constants of each
/// sign, negations, sums, differences, products, quotients, sines) keeps the value that the
/// same arithmetic on `f64` gives, to rounding.
#[test]
fn no_simplification_changes_a_value() {
    let position = [0.7, -1.3];
    let mut arena = Arena::new();
    let (x, y) = (q(&mut arena, 0), q(&mut arena, 1));
    let mut pool = vec![x, y];
    for value in [0.0, 1.0, -1.0, 2.0, -0.5] {
        pool.push(arena.constant(value));
    }
    let leaves = pool.clone();
    for &a in &leaves {
        pool.push(arena.neg(a));
        pool.push(arena.sin(a));
        for &b in &leaves {
            pool.push(arena.add(a, b));
            pool.push(arena.sub(a, b));
            pool.push(arena.mul(a, b));
        }
    }
    pool.sort();
    pool.dedup();
    let mut built = Vec::new();
    for &a in &pool {
        for &b in &pool {
            built.push((
                a,
                b,
                arena.add(a, b),
                arena.sub(a, b),
                arena.mul(a, b),
                arena.div(a, b),
            ));
        }
    }
    let values = evaluate_all(
        &arena,
        Inputs {
            position: &position,
            velocity: &[],
            acceleration: &[],
        },
    );
    let value = |id: ExprId| values[id.index()];
    let close = |got: f64, want: f64, scale: f64| {
        (got - want).abs() <= 1e-14 * (scale + 1.0)
            || (got.is_nan() && want.is_nan())
            || got == want
    };
    for (a, b, sum, difference, product, quotient) in built {
        let (va, vb) = (value(a), value(b));
        let scale = va.abs() + vb.abs();
        assert!(close(value(sum), va + vb, scale), "{a:?} + {b:?}");
        assert!(close(value(difference), va - vb, scale), "{a:?} − {b:?}");
        assert!(
            close(value(product), va * vb, va.abs() * vb.abs()),
            "{a:?} · {b:?}"
        );
        if vb != 0.0 {
            let ratio = va / vb;
            assert!(close(value(quotient), ratio, ratio.abs()), "{a:?} / {b:?}");
        }
    }
}

#[test]
fn unit_entries_snap_within_the_tolerance_only() {
    assert_eq!(snap_unit_entry(1.0 + 4e-15), 1.0);
    assert_eq!(snap_unit_entry(-1.0 + 4e-15), -1.0);
    assert_eq!(snap_unit_entry(6.1e-17), 0.0);
    assert_eq!(snap_unit_entry(-6.1e-17), 0.0);
    assert_eq!(snap_unit_entry(1.0 + 1e-13), 1.0 + 1e-13);
    assert_eq!(snap_unit_entry(0.5), 0.5);
}

#[test]
fn the_arena_lists_every_node_it_stores() {
    let mut arena = Arena::new();
    assert!(arena.is_empty() && arena.nodes().is_empty());
    let x = q(&mut arena, 0);
    let sine = arena.sin(x);
    assert!(!arena.is_empty());
    assert_eq!(arena.len(), 2);
    assert_eq!(
        arena.nodes(),
        [Node::Symbol(Symbol::position(0)), Node::Sin(x)]
    );
    assert_eq!(arena.id_at(1), sine);
    assert_eq!(sine.index(), 1);
    let one = arena.one();
    assert!(arena.is_constant(one, 1.0));
    assert!(!arena.is_constant(one, 0.0) && !arena.is_constant(x, 1.0));
    // A positive constant term is stored as it is: `1 + x` adds its sum and nothing else.
    let before = arena.len();
    let sum = arena.add(one, x);
    assert_eq!(arena.len(), before + 1);
    assert_eq!(arena.node(sum), Node::Add(one, x));
}
